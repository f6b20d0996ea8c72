# had enough (MSRC-12 G9). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: had_enough
description: "Both hands are brought up to the sides of the head, elbows out, and held."
ja: "-"
hands: 2
duration_s: 2.0
confidence: low-medium (inferred from the name)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.35, both: {p: [0.12, -0.05, 0.50], n: [0, 0, -1], f: [0, -1, 0], hs: FLAT}}
  - {t: 0.70, both: {p: [0.12, -0.05, 0.50], n: [0, 0, -1], f: [0, -1, 0], hs: FLAT}}
  - {t: 1.00, L: REST, R: REST}
