# throw (MSRC-12 G8). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: throw
description: "The right hand goes back above the shoulder and is thrown forward overarm, following through downward."
ja: "-"
hands: 1
duration_s: 1.6
confidence: medium (the data set's name and figure)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.30, R: {p: [0.00, 0.30, 0.30], n: [1, 0, 0], f: [0, 0, 1], hs: FIST}}
  - {t: 0.55, R: {p: [0.85, 0.00, 0.20], n: [0, 0, -1], f: [1, 0, 0], hs: FLAT}}
  - {t: 0.70, R: {p: [0.75, 0.05, -0.35], n: [0, 0, -1], f: [1, 0, 0], hs: FLAT}}
  - {t: 1.00, L: REST, R: REST}
