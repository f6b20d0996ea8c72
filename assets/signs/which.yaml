# which (どちら): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: which
description: "Both index fingers up, a little apart in front of the chest, move alternately up and down twice."
ja: どちら
hands: 2
duration_s: 2.0
confidence: medium-low (inferred)
keys:
  - {t: 0.00, both: REST}
  - {t: 0.20, both: {p: [0.48, -0.08, -0.18], n: [0.707, -0.707, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 0.34, L: {p: [0.48, -0.08, -0.08], n: [0.707, -0.707, 0], f: [0, 0, 1], hs: INDEX},
              R: {p: [0.48, -0.08, -0.28], n: [0.707, -0.707, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 0.48, L: {p: [0.48, -0.08, -0.28], n: [0.707, -0.707, 0], f: [0, 0, 1], hs: INDEX},
              R: {p: [0.48, -0.08, -0.08], n: [0.707, -0.707, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 0.62, L: {p: [0.48, -0.08, -0.08], n: [0.707, -0.707, 0], f: [0, 0, 1], hs: INDEX},
              R: {p: [0.48, -0.08, -0.28], n: [0.707, -0.707, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 0.76, both: {p: [0.48, -0.08, -0.18], n: [0.707, -0.707, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 1.00, both: REST}
