# heavy (重い): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: heavy
description: "Both hands, palms up in front of the chest, sink together toward the belly as if under a heavy weight."
ja: 重い
hands: 2
duration_s: 1.8
confidence: medium-low (inferred)
keys:
  - {t: 0.00, both: REST}
  - {t: 0.25, both: {p: [0.50, -0.06, -0.14], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}
  - {t: 0.35, both: {p: [0.50, -0.06, -0.14], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}
  - {t: 0.65, both: {p: [0.46, -0.04, -0.42], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}   # sink, decelerating
  - {t: 0.75, both: {p: [0.46, -0.04, -0.42], n: [0, 0, 1], f: [1, 0, 0], hs: FLAT}}
  - {t: 1.00, both: REST}
