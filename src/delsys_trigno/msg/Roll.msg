# Emulated roll of some Trigno sensors about their x axis, streamed to trigno_sim's ~roll (trigno_sim only).
# Each message holds until the next; when none arrives for stale_timeout, the sensors go back to the
# emulator's roll profile.
Header header
uint8[] sensors            # Trigno sensor numbers (1-16)
float64[] rolls            # [rad], one per sensor
