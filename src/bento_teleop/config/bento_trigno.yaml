# bento_trigno: Delsys Trigno EMG -> proportional Bento Arm joint velocity (the thesis's mapping).
# Per channel: smoothed = MAV(|emg|) [V]; amplified = gain x smoothed; output = amplified scaled to
# [0, 1] between threshold and max (capped). Per group: velocity = scale x (out+ - out-) [rad/s] within
# +/- bound. gain/threshold/max are tuned live with rqt_reconfigure and written back with
# `rosservice call /bento_trigno/save_config`. Schema: docs/bento_trigno.md.
rate: 50.0                # JointCommand VELOCITY publish rate [Hz] (the driver's command watchdog is 0.25 s)
stale_timeout: 0.1        # no EMG for this long [s] -> zero velocity, filters reset
filter:
  type: exponential       # exponential (the thesis: s = (1 - tau) s + tau |x|) | window (sliding MAV)
  tau: 0.037              # per 2 kHz sample: time constant ~27 samples (13.5 ms)
channels:                 # the thesis's placement: two sensors over the biceps, two over the triceps
  - {name: biceps_1, sensor: 1, gain: 1000.0, threshold: 0.05, max: 1.0}    # amplified = mV at gain 1000
  - {name: biceps_2, sensor: 2, gain: 1000.0, threshold: 0.05, max: 1.0}
  - {name: triceps_1, sensor: 3, gain: 1000.0, threshold: 0.05, max: 1.0}
  - {name: triceps_2, sensor: 4, gain: 1000.0, threshold: 0.05, max: 1.0}
groups:
  - name: elbow
    positive: [biceps_1, biceps_2]     # biceps flexes the elbow (+)
    negative: [triceps_1, triceps_2]   # triceps extends it (-)
    combine: mean                      # a side's output: mean | max of its channels
    joints:
      - {name: elbow_flexion, scale: 1.0, bound: 1.79}   # [rad/s] at full output; bound = the joint's max_velocity
