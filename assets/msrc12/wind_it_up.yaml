# wind it up (MSRC-12 G5). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
# Shape and timing measured on the development people p01-p10 (benchmarks/msrc12_trajectories.py).
name: wind_it_up
description: "From the waist, both fists swing round together in one large circle, up in front, out over the top and down at the sides, then sink to the waist."
ja: "-"
hands: 2
duration_s: 2.3
confidence: medium (measured on the development people p01-p10)
notes: "An MSRC-12 instance runs from halfway after the previous action point to halfway to the next, so the script covers the same stretch of the movement: p01-p10 make about one large circle (0.6 torso lengths across, both arms in phase, up in front and down at the sides) in the first half of an instance and rest in the second."
keys:
  - {t: 0.00, both: {p: [0.28, 0.00, -0.84], n: [0, -1, 0], f: [0, 0, -1], hs: RELAXED}}
  - {t: 0.12, both: {p: [0.56, -0.12, -0.05], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.22, both: {p: [0.40, 0.10, 0.42], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.31, both: {p: [0.22, 0.60, 0.10], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.40, both: {p: [0.25, 0.40, -0.55], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.52, both: {p: [0.22, -0.02, -0.88], n: [0, -1, 0], f: [0, 0, -1], hs: RELAXED}}
  - {t: 1.00, both: {p: [0.22, -0.02, -0.88], n: [0, -1, 0], f: [0, 0, -1], hs: RELAXED}}
