# Emulated muscle activity under the 8 pods, streamed to myo_sim's ~activation (myo_sim only). Each message
# holds until the next; when none arrives for stale_timeout, the synthetic bursts take over again.
Header header
float32[] levels           # activation per pod 1..8, 0 (rest) to 1 (strong contraction)
