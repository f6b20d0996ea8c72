# cute (かわいい): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: cute
description: "The left little finger is raised as a base while the right palm, facing down, circles twice just above it as if patting a child's head."
ja: かわいい
hands: 2
duration_s: 2.2
confidence: low-medium (inferred)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.25, L: {p: [0.45, -0.18, -0.32], n: [0, -1, 0], f: [0, 0, 1], hs: PINKY},
              R: {p: [0.50, -0.46, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}   # R palm above L little-finger tip
  - {t: 0.30, R: {p: [0.45, -0.51, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}
  - {t: 0.35, R: {p: [0.40, -0.46, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}
  - {t: 0.40, R: {p: [0.45, -0.41, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}
  - {t: 0.45, R: {p: [0.50, -0.46, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}   # circle 1 done
  - {t: 0.50, R: {p: [0.45, -0.51, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}
  - {t: 0.55, R: {p: [0.40, -0.46, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}
  - {t: 0.60, R: {p: [0.45, -0.41, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}
  - {t: 0.65, R: {p: [0.50, -0.46, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}   # circle 2 done
  - {t: 0.80, L: {p: [0.45, -0.18, -0.32], n: [0, -1, 0], f: [0, 0, 1], hs: PINKY},
              R: {p: [0.50, -0.46, -0.08], n: [0, 0, -1], f: [0.707, -0.707, 0], hs: FLAT}}
  - {t: 1.00, L: REST, R: REST}
notes: "keys listing only R keep L at its last value (L is static 0.25..0.80). Circle radius 0.05 L in the horizontal plane; use Catmull-Rom without stops."
