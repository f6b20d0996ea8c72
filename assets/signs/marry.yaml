# marry (結婚): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: marry
description: "Left thumb-up fist (man) and right raised little finger (woman, palm toward the signer) move in from left and right and meet at the midline, on the same path as meet."
ja: 結婚
hands: 2
duration_s: 1.6
pair: meet
confidence: high
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.22, L: {p: [0.50, -0.05, -0.22], n: [0, -1, 0], f: [0, 0, 1], hs: THUMB},
              R: {p: [0.50, -0.05, -0.22], n: [-1, 0, 0], f: [0, 0, 1], hs: PINKY}}
  - {t: 0.30, L: {p: [0.50, -0.05, -0.22], n: [0, -1, 0], f: [0, 0, 1], hs: THUMB},
              R: {p: [0.50, -0.05, -0.22], n: [-1, 0, 0], f: [0, 0, 1], hs: PINKY}}
  - {t: 0.58, L: {p: [0.52, -0.26, -0.22], n: [0, -1, 0], f: [0, 0, 1], hs: THUMB},
              R: {p: [0.52, -0.26, -0.22], n: [-1, 0, 0], f: [0, 0, 1], hs: PINKY}}   # thumb meets little finger
  - {t: 0.72, L: {p: [0.52, -0.26, -0.22], n: [0, -1, 0], f: [0, 0, 1], hs: THUMB},
              R: {p: [0.52, -0.26, -0.22], n: [-1, 0, 0], f: [0, 0, 1], hs: PINKY}}
  - {t: 1.00, L: REST, R: REST}
options:
  same_orientation_as_meet: "set R n=[0,-1,0] so that ONLY handshape differs from meet"
