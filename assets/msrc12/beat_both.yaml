# beat both (MSRC-12 G11). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: beat_both
description: "Both fists beat up and down together in front of the chest, twice, as if drumming."
ja: "-"
hands: 2
duration_s: 2.0
confidence: low-medium (inferred from the name)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.20, both: {p: [0.45, -0.05, 0.05], n: [0, 0, -1], f: [1, 0, 0], hs: FIST}}
  - {t: 0.35, both: {p: [0.50, -0.05, -0.25], n: [0, 0, -1], f: [1, 0, 0], hs: FIST}}
  - {t: 0.50, both: {p: [0.45, -0.05, 0.05], n: [0, 0, -1], f: [1, 0, 0], hs: FIST}}
  - {t: 0.65, both: {p: [0.50, -0.05, -0.25], n: [0, 0, -1], f: [1, 0, 0], hs: FIST}}
  - {t: 0.78, both: {p: [0.45, -0.05, 0.05], n: [0, 0, -1], f: [1, 0, 0], hs: FIST}}
  - {t: 1.00, L: REST, R: REST}
