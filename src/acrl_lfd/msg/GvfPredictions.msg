# Predictions of a set of general value functions, one entry per GVF; the arrays are parallel.
Header header              # stamp = time the predictions were made
string[] name              # GVF names
string[] cumulant          # what each GVF predicts the discounted sum of, e.g. "wrist_flexion/angle"
float64[] gamma            # discount per update step [1]
float64[] timescale        # expected horizon 1/(1-gamma) [s], at the update period
float64[] prediction       # raw prediction P [cumulant units x steps]
float64[] normalized       # P (1 - gamma), in the cumulant's own units
