# west (西): transcribed from /work/shared/reference/jsl_signs.md §3.6 (keys verbatim).
# Frame: per-arm [fwd, out, up] in L units; see _vocabulary.yaml meta. Research notes: §2.
name: west
description: "Both hands with thumb and index extended, palms forward and thumbs toward each other, move down from chin height to the chest (the setting sun)."
ja: 西
hands: 2
duration_s: 1.6
confidence: medium
keys:
  - {t: 0.00, both: REST}
  - {t: 0.25, both: {p: [0.45, -0.14, 0.08], n: [1, 0, 0], f: [0, 0, 1], hs: L}}   # thumbs point toward each other
  - {t: 0.32, both: {p: [0.45, -0.14, 0.08], n: [1, 0, 0], f: [0, 0, 1], hs: L}}
  - {t: 0.65, both: {p: [0.48, -0.14, -0.30], n: [1, 0, 0], f: [0, 0, 1], hs: L}}  # sun sets
  - {t: 0.75, both: {p: [0.48, -0.14, -0.30], n: [1, 0, 0], f: [0, 0, 1], hs: L}}
  - {t: 1.00, both: REST}
