# What a rendered camera scene shows: the fixture's ground truth, from which frames are rendered on the fly.
Header header              # stamp of the frame this state is for
string object              # the object in view, or "none"
uint8 id                   # its signal value, 0 for none
float64 approach           # how near the hand is to it: 0 far, 1 grasping [1]
