# bento_trigno on a Thalmic Myo armband (the thesis's Chapter 5): raw EMG of the 8 pods, 200 Hz, in
# the armband's ADC units (-128..127). Pod 3 lies over the biceps, pod 8 over the triceps; their
# smoothed difference drives the elbow. Same chain and keys as bento_trigno.yaml; `sensor` is the pod.
rate: 50.0                # JointCommand VELOCITY publish rate [Hz]
stale_timeout: 0.1        # no EMG for this long [s] -> zero velocity, filters reset (20 samples)
source:
  type: myo
  topic: /myo_emg         # myo_ros myo_raw's EmgArray, one sample per message
  rate: 200.0             # [Hz] raw/filtered EMG (use 50.0 with myo_raw emg_mode preprocessed)
filter:
  type: exponential
  tau: 0.05               # per 200 Hz sample: time constant ~20 samples (100 ms); 200 Hz needs more
                          # smoothing per sample than the Trigno's 2 kHz for a steady MAV
channels:
  - {name: biceps, sensor: 3, gain: 1.0, threshold: 8.0, max: 40.0}    # amplified = mean |ADC units|
  - {name: triceps, sensor: 8, gain: 1.0, threshold: 8.0, max: 40.0}
groups:
  - name: elbow
    positive: [biceps]     # biceps flexes the elbow (+)
    negative: [triceps]    # triceps extends it (-)
    combine: mean
    joints:
      - {name: elbow_flexion, scale: 1.0, bound: 1.79}   # [rad/s] at full output; bound = the joint's max_velocity
