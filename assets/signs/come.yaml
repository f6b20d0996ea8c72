# come (来る): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: come
description: "The right index finger, held up, moves in a shallow arc from far in front of the signer toward the chest."
ja: 来る
hands: 1
duration_s: 1.5
confidence: low-medium (inferred)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.25, R: {p: [0.80, -0.05, -0.15], n: [-1, 0, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 0.42, R: {p: [0.62, -0.07, -0.10], n: [-1, 0, 0], f: [0, 0, 1], hs: INDEX}}   # shallow arc apex
  - {t: 0.60, R: {p: [0.38, -0.10, -0.18], n: [-1, 0, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 0.72, R: {p: [0.38, -0.10, -0.18], n: [-1, 0, 0], f: [0, 0, 1], hs: INDEX}}
  - {t: 1.00, L: REST, R: REST}
