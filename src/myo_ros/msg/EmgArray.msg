# EMG from the 8 pods of one Thalmic Myo armband, one sample per message.
Header header              # stamp = the sample's time on the armband's sample clock (t0 + index / rate)
int16[] data               # 8 pod values: -128..127 ADC units (raw, filtered modes), 0..1023 (preprocessed)
int16 moving               # the armband's "moving" flag (preprocessed mode), 0 otherwise
