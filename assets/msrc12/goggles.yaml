# goggles (MSRC-12 G4). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: goggles
description: "Both hands, thumb and fingers curled into rings, are brought up in front of the eyes and held."
ja: "-"
hands: 2
duration_s: 1.8
confidence: medium (the data set's name and figure)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.35, both: {p: [0.25, -0.20, 0.38], n: [-1, 0, 0], f: [0, 0, 1], hs: CLAW}}
  - {t: 0.70, both: {p: [0.25, -0.20, 0.38], n: [-1, 0, 0], f: [0, 0, 1], hs: CLAW}}
  - {t: 1.00, L: REST, R: REST}
