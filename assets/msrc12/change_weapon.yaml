# change weapon (MSRC-12 G10). Per-arm frame [fwd, out, up], L units; see _vocabulary.yaml.
name: change_weapon
description: "The right hand reaches across to behind the left shoulder, as if drawing a weapon, then comes forward."
ja: "-"
hands: 1
duration_s: 1.8
confidence: low (inferred from the name)
keys:
  - {t: 0.00, L: REST, R: REST}
  - {t: 0.35, R: {p: [0.10, -0.45, 0.15], n: [-1, 0, 0], f: [0, 0, 1], hs: FIST}}
  - {t: 0.50, R: {p: [0.10, -0.45, 0.15], n: [-1, 0, 0], f: [0, 0, 1], hs: FIST}}
  - {t: 0.72, R: {p: [0.70, -0.15, -0.10], n: [0, -1, 0], f: [1, 0, 0], hs: FIST}}
  - {t: 1.00, L: REST, R: REST}
