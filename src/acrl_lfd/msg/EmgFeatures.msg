# Processed EMG features that the learners and mappings see; the arrays are parallel.
Header header              # stamp = time of the newest raw sample used
string[] name              # feature names, e.g. "biceps_mav", "triceps_mav", "biceps_minus_triceps"
float64[] value            # rectified, smoothed (and differenced) EMG [V]
float64[] normalized       # the same scaled to [0, 1] by the configured ranges [1]
