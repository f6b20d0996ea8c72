# shougatsu (正月): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: shougatsu
description: "Both index fingers held horizontally, palms toward the signer, are drawn up and set one above the other (1st month, 1st day), on the same path as tanabata."
ja: 正月
hands: 2
duration_s: 1.8
pair: tanabata
confidence: high (form) / medium (movement)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.25, L: {p: [0.50, -0.12, -0.18], n: [-1, 0, 0], f: [0, -1, 0], hs: INDEX},
              R: {p: [0.50, -0.12, -0.32], n: [-1, 0, 0], f: [0, -1, 0], hs: INDEX}}
  - {t: 0.50, L: {p: [0.42, -0.20, 0.00], n: [-1, 0, 0], f: [0, -1, 0], hs: INDEX},
              R: {p: [0.42, -0.20, -0.18], n: [-1, 0, 0], f: [0, -1, 0], hs: INDEX}}
  - {t: 0.58, L: {p: [0.42, -0.20, -0.03], n: [-1, 0, 0], f: [0, -1, 0], hs: INDEX},
              R: {p: [0.42, -0.20, -0.21], n: [-1, 0, 0], f: [0, -1, 0], hs: INDEX}}
  - {t: 0.75, L: {p: [0.42, -0.20, -0.03], n: [-1, 0, 0], f: [0, -1, 0], hs: INDEX},
              R: {p: [0.42, -0.20, -0.21], n: [-1, 0, 0], f: [0, -1, 0], hs: INDEX}}
  - {t: 1.00, L: REST, R: REST}
