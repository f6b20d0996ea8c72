# shoot (MSRC-12 G6). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: shoot
description: "Both arms point straight forward, hands together as if holding a pistol, and recoil up once."
ja: "-"
hands: 2
duration_s: 1.6
confidence: medium (the data set's name and figure)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.35, both: {p: [0.90, -0.28, -0.10], n: [0, -1, 0], f: [1, 0, 0], hs: INDEX}}
  - {t: 0.52, both: {p: [0.85, -0.28, 0.08], n: [0, -1, 0], f: [1, 0, 0], hs: INDEX}}
  - {t: 0.70, both: {p: [0.90, -0.28, -0.10], n: [0, -1, 0], f: [1, 0, 0], hs: INDEX}}
  - {t: 1.00, L: REST, R: REST}
