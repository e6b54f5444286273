# A batch of consecutive auxiliary samples (accelerometer, gyroscope, magnetometer or orientation) from
# the Trigno base station (data ports 50042 or 50044).
Header header              # stamp = time of the first sample, from the sample counter anchored to arrival time
float64 rate               # sample rate [Hz] (148.148 by default)
uint64 first_sample        # index of the first sample since streaming started [samples]
uint8[] sensor_ids         # Trigno sensor number (1-16) of each channel, in column order
string[] channel_names     # per channel, e.g. "acc_x", "gyro_z", "quat_w"
string[] units             # per channel unit, e.g. "g", "deg/s", "uT", "1"
uint32 samples             # number of samples (rows) in `data`
float32[] data             # samples x channels, row-major [per-channel units]
