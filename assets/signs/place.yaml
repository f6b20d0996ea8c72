# place (場所): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: place
description: "The right hand with five loosely bent fingers, fingertips down, presses a short way down in front of the lower chest."
ja: 場所
hands: 1
duration_s: 1.4
confidence: high
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.30, R: {p: [0.52, -0.06, -0.16], n: [0, 0, -1], f: [1, 0, 0], hs: CLAW}}
  - {t: 0.55, R: {p: [0.52, -0.06, -0.30], n: [0, 0, -1], f: [1, 0, 0], hs: CLAW}}   # short press down
  - {t: 0.70, R: {p: [0.52, -0.06, -0.30], n: [0, 0, -1], f: [1, 0, 0], hs: CLAW}}
  - {t: 1.00, L: REST, R: REST}
