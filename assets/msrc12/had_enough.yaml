# had enough (MSRC-12 G9). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
# Shape and timing measured on the development people p01-p10 (benchmarks/msrc12_trajectories.py).
name: had_enough
description: "Both hands go up onto the top of the head, elbows out, and are held there."
ja: "-"
hands: 2
duration_s: 2.4
confidence: medium (measured on the development people p01-p10)
notes: "An MSRC-12 instance runs from halfway after the previous action point to halfway to the next, so the script covers the same stretch of the movement."
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.35, both: {p: [0.16, -0.10, 0.55], n: [0, 0, -1], f: [0, -1, 0], hs: FLAT}}
  - {t: 0.68, both: {p: [0.16, -0.10, 0.55], n: [0, 0, -1], f: [0, -1, 0], hs: FLAT}}
  - {t: 1.00, L: REST, R: REST}
