# wind it up (MSRC-12 G5). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: wind_it_up
description: "Both fists circle forward in front of the body, as if winding a crank."
ja: "-"
hands: 2
duration_s: 2.4
confidence: low-medium (inferred from the name)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.18, both: {p: [0.50, -0.10, -0.35], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.32, both: {p: [0.75, -0.10, -0.10], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.46, both: {p: [0.50, -0.10, 0.15], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.60, both: {p: [0.25, -0.10, -0.10], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.74, both: {p: [0.50, -0.10, -0.35], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.86, both: {p: [0.75, -0.10, -0.10], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 1.00, L: REST, R: REST}
