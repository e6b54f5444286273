# A batch of consecutive EMG samples from the Trigno base station (data port 50041 or 50043).
Header header              # stamp = time of the first sample, from the sample counter anchored to arrival time
float64 rate               # sample rate [Hz] (2000 by default, 1925.926 in legacy mode)
uint64 first_sample        # index of the first sample since streaming started [samples]
uint8[] sensor_ids         # Trigno sensor number (1-16) of each channel, in column order
string units               # unit of `data` ("V")
uint32 samples             # number of samples (rows) in `data`
float32[] data             # samples x channels, row-major [units]
