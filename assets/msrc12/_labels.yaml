# Script name -> the label `jsl import --format msrc12` gives its instances (G<n> of the
# data set's file names). Use with `jsl evaluate SYNTH --test-on REAL --label-map`.
lift_outstretched_arms: G1
duck: G2
push_right: G3
goggles: G4
wind_it_up: G5
shoot: G6
bow: G7
throw: G8
had_enough: G9
change_weapon: G10
beat_both: G11
kick: G12
# Performance styles: a further script of a gesture, trained under the gesture's label.
change_weapon_over: G10
