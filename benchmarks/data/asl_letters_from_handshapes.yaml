# the simulator's handshapes (jsl_signs.md vocabulary) -> the nearest ASL letters
FLAT: b      # flat hand, fingers together
FIST: s      # fist, thumb across the fingers
INDEX: d     # index up, the other fingers curled
THUMB: a     # fist, thumb up beside it
PINKY: i     # little finger up
L: l         # thumb and index out at a right angle
