# MSRC-12's gestures as keyframe scripts (one <name>.yaml each; the 12 classes of the
# Microsoft Research Cambridge-12 Kinect gesture data set, Fothergill, Mentis, Kohli &
# Nowozin, CHI 2012). Same frames, units, handshapes and REST pose as the JSL signs
# (assets/signs/_vocabulary.yaml). _labels.yaml maps the script names to the labels of
# `jsl import --format msrc12` (G1..G12).
# All 12 are scripted; duck, bow and kick use the whole-body `body:` keys (jsl.sim.signs).
# The gestures' names come from the data set's description; their shape and timing were
# measured on the data set's development people p01-p10 only
# (benchmarks/msrc12_trajectories.py), never on p11-p30. Like an imported instance, each
# script covers the stretch from halfway after the previous action point to halfway to
# the next.
meta:
  units: "L (shoulder->palm centre, ref 0.60 m)"
  frame: "per-arm [fwd, out, up]; out>0 away from midline; midline at out=-W, W_ref=0.32"
  retarget: "scale negative 'out' by W/0.32; multiply all by L"
  target: "palm centre"
  orientation: "n = palm normal, f = finger direction, per-arm frame, unit, n.f=0"
  time: "normalised 0..1 over rest-to-rest clip; duration_s = nominal clip length"
  signer: right-handed
  source: "MSRC-12 (Fothergill et al., CHI 2012): gesture names from the data set's description, shape and timing measured on people p01-p10"

# Display order: the data set's gesture numbers.
order: [lift_outstretched_arms, duck, push_right, goggles, wind_it_up, shoot, bow, throw,
        had_enough, change_weapon, beat_both, kick,
        change_weapon_over]

# flex = [thumb, index, middle, ring, little], 0 = straight, 1 = fully curled.
# Suggested joints (§3.5): MCP = 90°·flex, PIP = 100°·flex, DIP = 70°·flex; thumb IP/MCP = 80°/60°·flex.
# spread 0..1: finger abduction, up to ~15° between neighbours.
# thumb: the CMC mode of §3.5 (adducted | abducted | over). sim/signs.py turns it into two
# continuous values (linearly interpolable):
#   thumb_abduction  0..1 = CMC abduction / 90°, in the palm plane away from the index:
#                    0 = alongside the index, 0.5 = ~45° (CLAW), 1 = ~90° (L, SEVEN: thumb up
#                    while the index points along f)
#   thumb_opposition 0..1: 1 = thumb folded across the palm / middle phalanges ('over')
# Mode defaults: adducted = (0, 0), abducted = (1, 0), over = (0, 1); an explicit
# thumb_abduction / thumb_opposition below overrides the default.
handshapes:
  RELAXED: {flex: [0.25, 0.25, 0.30, 0.35, 0.40], spread: 0.1, thumb: adducted}
  FLAT:    {flex: [0.15, 0.00, 0.00, 0.00, 0.00], spread: 0.0, thumb: adducted}
  FIST:    {flex: [0.60, 1.00, 1.00, 1.00, 1.00], spread: 0.0, thumb: over}
  INDEX:   {flex: [0.70, 0.00, 1.00, 1.00, 1.00], spread: 0.0, thumb: over}
  # THUMB: "abducted (points along f)": a straight thumb standing up beside the curled
  # fingers, along the metacarpals, so only a moderate abduction (~30°) to clear the index.
  THUMB:   {flex: [0.00, 1.00, 1.00, 1.00, 1.00], spread: 0.0, thumb: abducted, thumb_abduction: 0.35}
  PINKY:   {flex: [0.70, 1.00, 1.00, 1.00, 0.00], spread: 0.0, thumb: over}
  L:       {flex: [0.00, 0.00, 1.00, 1.00, 1.00], spread: 0.3, thumb: abducted}      # abducted ~90°
  SEVEN:   {flex: [0.00, 0.00, 0.00, 1.00, 1.00], spread: 0.0, thumb: abducted}      # abducted ~90°
  CLAW:    {flex: [0.35, 0.45, 0.45, 0.45, 0.45], spread: 0.5, thumb: abducted, thumb_abduction: 0.5}  # abducted ~45°

poses:
  REST: {p: [0.12, 0.06, -0.90], n: [0, -1, 0], f: [0, 0, -1], hs: RELAXED}   # measured: MSRC-12 people rest their hands a little forward

# §3.4 reference landmarks, per-arm frame, L units (rough anthropometric estimates).
# out = -0.32 is the midline for W_ref = 0.32 (retargeted to -W like any negative out).
landmarks:
  chest_midline: [0.18, -0.32, -0.28]   # chest surface, nipple level
  chin:          [0.20, -0.32, 0.18]
  mouth:         [0.22, -0.32, 0.27]
  forehead:      [0.20, -0.32, 0.50]
  neutral_space: [0.50, -0.15, -0.25]   # neutral signing space centre
