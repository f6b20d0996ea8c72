# push right (MSRC-12 G3). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
# Shape and timing measured on the development people p01-p10 (benchmarks/msrc12_trajectories.py).
name: push_right
description: "The right hand, palm out, comes up in front of the chest and sweeps out to the right."
ja: "-"
hands: 1
duration_s: 2.8
confidence: medium (measured on the development people p01-p10)
notes: "An MSRC-12 instance runs from halfway after the previous action point to halfway to the next, so the script covers the same stretch of the movement: the hand comes across the body low, pushes forward and out, and is held out to the side at waist height."
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.25, R: {p: [0.43, -0.38, -0.44], n: [0, 1, 0], f: [0, 0, 1], hs: FLAT}, L: REST}
  - {t: 0.40, R: {p: [0.58, 0.06, -0.42], n: [0, 1, 0], f: [0, 0, 1], hs: FLAT}, L: REST}
  - {t: 0.53, R: {p: [0.14, 0.66, -0.46], n: [0, 1, 0], f: [0, 0, 1], hs: FLAT}, L: REST}
  - {t: 0.65, R: {p: [0.14, 0.66, -0.46], n: [0, 1, 0], f: [0, 0, 1], hs: FLAT}, L: REST}
  - {t: 0.90, L: REST, R: REST}
  - {t: 1.00, L: REST, R: REST}
