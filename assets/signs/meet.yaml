# meet (会う): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: meet
description: "Both index fingers held up with the finger pads facing each other move in from left and right and meet at the chest midline."
ja: 会う
hands: 2
duration_s: 1.6
pair: marry
confidence: high
keys:
  - {t: 0.00, both: REST}
  - {t: 0.22, both: {p: [0.50, -0.05, -0.22], n: [0, -1, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 0.30, both: {p: [0.50, -0.05, -0.22], n: [0, -1, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 0.58, both: {p: [0.52, -0.26, -0.22], n: [0, -1, 0], f: [0, 0, 1], hs: INDEX}}   # index fingers meet at midline
  - {t: 0.72, both: {p: [0.52, -0.26, -0.22], n: [0, -1, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 1.00, both: REST}
variants:
  sagittal: "L stays at [0.36,-0.27,-0.22] with n=[1,0,0]; R starts at [0.70,-0.27,-0.22] with n=[-1,0,0] and moves to [0.42,-0.27,-0.22] (front-back approach, sources [1][5])"
