# compare (比べる): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: compare
description: "Both flat hands, palms up, side by side in front of the chest move alternately up and down like the pans of a balance."
ja: 比べる
hands: 2
duration_s: 2.0
pair: size
confidence: medium-low (inferred)
keys:
  - {t: 0.00, both: REST}
  - {t: 0.20, both: {p: [0.52, -0.06, -0.28], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}
  - {t: 0.34, L: {p: [0.52, -0.06, -0.16], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT},
              R: {p: [0.52, -0.06, -0.40], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}
  - {t: 0.48, L: {p: [0.52, -0.06, -0.40], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT},
              R: {p: [0.52, -0.06, -0.16], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}
  - {t: 0.62, L: {p: [0.52, -0.06, -0.16], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT},
              R: {p: [0.52, -0.06, -0.40], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}
  - {t: 0.76, both: {p: [0.52, -0.06, -0.28], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}
  - {t: 1.00, both: REST}
