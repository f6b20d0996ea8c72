# change weapon (MSRC-12 G10). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
# Shape and timing measured on the development people p01-p10 (benchmarks/msrc12_trajectories.py).
name: change_weapon
description: "The right hand reaches over the left shoulder for a weapon and brings it down to the waist, where the left hand holds it too."
ja: "-"
hands: 2
duration_s: 3.1
confidence: medium (measured on the development people p01-p10)
notes: "An MSRC-12 instance runs from halfway after the previous action point to halfway to the next, so the script covers the same stretch of the movement: the reach over the shoulder comes early."
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.10, R: {p: [0.05, -0.45, 0.02], n: [-1, 0, 0], f: [0, 0, 1], hs: FIST}}
  - {t: 0.26, R: {p: [0.05, -0.45, 0.02], n: [-1, 0, 0], f: [0, 0, 1], hs: FIST}}
  - {t: 0.45, R: {p: [0.40, -0.18, -0.65], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}, L: {p: [0.44, -0.10, -0.69], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.80, R: {p: [0.36, -0.13, -0.72], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}, L: {p: [0.44, -0.10, -0.69], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 1.00, L: REST, R: REST}
