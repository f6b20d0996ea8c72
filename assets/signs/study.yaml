# study (勉強): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: study
description: "Both flat hands held like an open book in front of the lower chest, little-finger edges near the midline, beat forward-down twice."
ja: 勉強
hands: 2
duration_s: 1.8
confidence: medium-high
keys:
  - {t: 0.00, both: REST}
  - {t: 0.25, both: {p: [0.42, -0.22, -0.28], n: [-0.707, 0, 0.707], f: [0.707, 0, 0.707], hs: FLAT}}  # open book, little-finger edges near midline
  - {t: 0.40, both: {p: [0.47, -0.22, -0.33], n: [-0.707, 0, 0.707], f: [0.707, 0, 0.707], hs: FLAT}}  # beat 1
  - {t: 0.52, both: {p: [0.42, -0.22, -0.28], n: [-0.707, 0, 0.707], f: [0.707, 0, 0.707], hs: FLAT}}
  - {t: 0.64, both: {p: [0.47, -0.22, -0.33], n: [-0.707, 0, 0.707], f: [0.707, 0, 0.707], hs: FLAT}}  # beat 2
  - {t: 0.76, both: {p: [0.42, -0.22, -0.28], n: [-0.707, 0, 0.707], f: [0.707, 0, 0.707], hs: FLAT}}
  - {t: 1.00, both: REST}
