# Raw EMG from the 8 pods of one Thalmic Myo armband (one sample per message).
Header header              # stamp = arrival time of the notification
int16[] data               # 8 pod values [raw ADC units, -128..127 raw mode; 0..1023 filtered mode]
int16 moving               # the armband's "moving" flag (filtered mode), 0 otherwise
