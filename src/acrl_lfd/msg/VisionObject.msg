# The object in the camera's view, as the context signal of the GVFs, and the counts behind the decision.
Header header              # stamp and frame_id of the camera frame it was computed from
string object              # name of the object seen, or "none"
uint8 id                   # its signal value (1, 2, 3, ... in configuration order), 0 for none
string[] name              # every configured object, in signal order
float64[] fraction         # share of the frame's pixels inside each object's HSV range [1]
