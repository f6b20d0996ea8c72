# lift outstretched arms (MSRC-12 G1). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: lift_outstretched_arms
description: "Both arms, straight, rise sideways from the hips to above the head and come back down."
ja: "-"
hands: 2
duration_s: 2.2
confidence: medium (the data set's name and figure)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.30, both: {p: [0.05, 0.95, -0.15], n: [0, 0, -1], f: [0, 1, 0], hs: FLAT}}
  - {t: 0.55, both: {p: [0.05, 0.45, 0.85], n: [0, -1, 0], f: [0, 0, 1], hs: FLAT}}
  - {t: 0.70, both: {p: [0.05, 0.45, 0.85], n: [0, -1, 0], f: [0, 0, 1], hs: FLAT}}
  - {t: 1.00, L: REST, R: REST}
