# size (大きさ): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: size
description: "Both clawed hands, palms up, in front of the chest move alternately up and down like a balance (the compare path with a claw handshape)."
ja: 大きさ
hands: 2
duration_s: 2.0
pair: compare
confidence: low (inferred; trajectory copied from compare per the paper's pairing)
keys:
  - {t: 0.00, both: REST}
  - {t: 0.20, both: {p: [0.52, -0.06, -0.28], n: [0, 0, 1], f: [1, 0, 0], hs: CLAW}}
  - {t: 0.34, L: {p: [0.52, -0.06, -0.16], n: [0, 0, 1], f: [1, 0, 0], hs: CLAW},
              R: {p: [0.52, -0.06, -0.40], n: [0, 0, 1], f: [1, 0, 0], hs: CLAW}}
  - {t: 0.48, L: {p: [0.52, -0.06, -0.40], n: [0, 0, 1], f: [1, 0, 0], hs: CLAW},
              R: {p: [0.52, -0.06, -0.16], n: [0, 0, 1], f: [1, 0, 0], hs: CLAW}}
  - {t: 0.62, L: {p: [0.52, -0.06, -0.16], n: [0, 0, 1], f: [1, 0, 0], hs: CLAW},
              R: {p: [0.52, -0.06, -0.40], n: [0, 0, 1], f: [1, 0, 0], hs: CLAW}}
  - {t: 0.76, both: {p: [0.52, -0.06, -0.28], n: [0, 0, 1], f: [1, 0, 0], hs: CLAW}}
  - {t: 1.00, both: REST}
variants:
  size_alt: "CLAW, n=[0,-1,0] (palms facing), f=[1,0,0]; both start at [0.50,-0.18,-0.25] and move apart to [0.50,0.05,-0.25] (from 大きい, source [10]); NOT paired with compare"
