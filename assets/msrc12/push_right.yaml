# push right (MSRC-12 G3). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: push_right
description: "The right hand, palm out, pushes from in front of the chest out to the right."
ja: "-"
hands: 1
duration_s: 1.6
confidence: medium (the data set's name and figure)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.30, R: {p: [0.35, -0.15, -0.15], n: [0, 1, 0], f: [0, 0, 1], hs: FLAT}}
  - {t: 0.60, R: {p: [0.35, 0.75, -0.10], n: [0, 1, 0], f: [0, 0, 1], hs: FLAT}}
  - {t: 0.72, R: {p: [0.35, 0.75, -0.10], n: [0, 1, 0], f: [0, 0, 1], hs: FLAT}}
  - {t: 1.00, L: REST, R: REST}
