# Emulated muscle activation of some Trigno sensors, streamed to trigno_sim's ~activation (trigno_sim only).
# Each message holds until the next; when none arrives for stale_timeout, the sensors go back to the
# emulator's configured activation (a stopped subject does not leave a muscle contracted).
Header header
uint8[] sensors            # Trigno sensor numbers (1-16)
float32[] levels           # activation per sensor, 0 (rest) to 1 (strong contraction); same length as sensors
