# cheer_up (頑張る): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: cheer_up
description: "Both fists, elbows bent, in front of the chest pump downward twice."
ja: 頑張る
hands: 2
duration_s: 1.8
confidence: medium-high
keys:
  - {t: 0.00, both: REST}
  - {t: 0.22, both: {p: [0.40, 0.02, -0.20], n: [0, -1, 0], f: [0.259, 0, 0.966], hs: FIST}}
  - {t: 0.36, both: {p: [0.42, 0.02, -0.36], n: [0, -1, 0], f: [0.259, 0, 0.966], hs: FIST}}   # pump 1 (down)
  - {t: 0.48, both: {p: [0.40, 0.02, -0.20], n: [0, -1, 0], f: [0.259, 0, 0.966], hs: FIST}}
  - {t: 0.60, both: {p: [0.42, 0.02, -0.36], n: [0, -1, 0], f: [0.259, 0, 0.966], hs: FIST}}   # pump 2
  - {t: 0.72, both: {p: [0.40, 0.02, -0.24], n: [0, -1, 0], f: [0.259, 0, 0.966], hs: FIST}}
  - {t: 1.00, both: REST}
variants:
  ouen_応援_inferred: "fists stacked (L at [0.45,-0.20,-0.30], R at [0.45,-0.20,-0.12], f up), both swung together out/in by +-0.12 L in 'out' twice (flag waving)"
