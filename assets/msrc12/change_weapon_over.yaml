# change weapon (MSRC-12 G10), a second performance style; labelled G10 like
# change_weapon.yaml (_labels.yaml). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
# Style seen on the development people p01-p10 (benchmarks/msrc12_trajectories.py).
name: change_weapon_over
description: "The right hand reaches up over the left shoulder, the left arm hanging, then both hands come together in front of the waist."
ja: "-"
hands: 2
duration_s: 2.5
confidence: low (one style of the development people p01-p10)
notes: "About half of the development people reach higher and further across than change_weapon.yaml, past the left shoulder and above it (0.4-0.8 shoulder widths above the shoulder centre), while the left hand stays down."
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.12, R: {p: [0.25, -0.62, 0.30], n: [-1, 0, 0], f: [0, 0, 1], hs: FIST}}
  - {t: 0.28, R: {p: [0.25, -0.62, 0.30], n: [-1, 0, 0], f: [0, 0, 1], hs: FIST}}
  - {t: 0.47, R: {p: [0.40, -0.18, -0.65], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}, L: {p: [0.44, -0.10, -0.69], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 0.80, R: {p: [0.36, -0.13, -0.72], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}, L: {p: [0.44, -0.10, -0.69], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 1.00, L: REST, R: REST}
