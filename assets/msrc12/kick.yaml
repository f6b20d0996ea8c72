# kick (MSRC-12 G12). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
# Shape and timing measured on the development people p01-p10 (benchmarks/msrc12_trajectories.py).
name: kick
description: "The right knee comes up high and the foot kicks forward, the arms swinging out to the sides for balance."
ja: "-"
hands: 2
duration_s: 1.8
confidence: medium (measured on the development people p01-p10)
notes: "An MSRC-12 instance runs from halfway after the previous action point to halfway to the next, so the script covers the same stretch of the movement."
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.25, body: {lift_R_deg: 40, knee_R_deg: 50}}
  - {t: 0.45, both: {p: [0.40, 0.45, -0.55], n: [0, -1, 0], f: [0.3, 0, -0.954], hs: RELAXED}, body: {lift_R_deg: 95, knee_R_deg: 80, drop_L: 0.08}}
  - {t: 0.70, L: REST, R: REST, body: {lift_R_deg: 0, knee_R_deg: 0}}
  - {t: 1.00, L: REST, R: REST}
