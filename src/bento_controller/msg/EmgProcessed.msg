# The bento_trigno mapping's per-channel signals, one entry per configured channel (the arrays are
# parallel), published with every command so that thresholds can be set while watching a plot, e.g.
#   rqt_plot /bento_trigno/processed/amplified[0] /bento_trigno/processed/threshold[0] /bento_trigno/processed/maximum[0]
Header header              # stamp = sample time of the newest EMG sample behind these values
string[] name              # channel names from the configuration
float64[] smoothed         # rectified, smoothed EMG [V]
float64[] amplified        # gain x smoothed: the signal the threshold and max are set against
float64[] threshold        # the channel's threshold now [amplified units]
float64[] maximum          # the channel's max now [amplified units]
float64[] output           # (amplified - threshold) / (max - threshold), capped to [0, 1]
