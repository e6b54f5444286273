# trigno_sim: an emulated Trigno base station, set up like the thesis's study: two sensors over the
# biceps (1, 2) and two over the triceps (3, 4) of the control arm, one on the training wrist (5) in
# orientation mode, whose roll gives the target wrist rotation.
host: 127.0.0.1
command_port: 50040          # 0 for any free port (the bound ports are then in ~bound_ports)
emg_port: 50041
acc_port: 50042
im_emg_port: 50043
im_aux_port: 50044
stale_timeout: 0.5           # [s] ~activation / ~roll silent this long: back to the configured signal
start_delay: 0.0             # [s] between START and the first sample (a real TCU takes up to seconds)
sensors:                     # unlisted sensors are unpaired
  - {sensor: 1, type: D, mode: 40}   # biceps
  - {sensor: 2, type: D, mode: 40}   # biceps
  - {sensor: 3, type: D, mode: 40}   # triceps
  - {sensor: 4, type: D, mode: 40}   # triceps
  - {sensor: 5, type: L, mode: 66}   # training wrist, orientation mode
signal: synthetic            # synthetic, counter (sample index encoded in the values) or file
signal_file: ""              # for signal: file, an .npz (array "emg" [V], optional "acc" [g]) or a .csv
synthetic:
  band_hz: [20.0, 450.0]     # pass band of the EMG noise
  filter_order: 4
  rest_rms: 5.0e-6           # [V] at activation 0
  active_rms: 3.0e-3         # [V] at activation 1 (values are clipped to +-11 mV)
  activation: {}             # initial activation per sensor, e.g. {1: 0.5}
  profile: []                # steps [{at: s, levels: {sensor: level}}], repeating every profile_period
  profile_period: 0.0        # [s]; 0 = no repetition
  acc_noise: 0.005           # [g]
  gyro_noise: 0.5            # [deg/s]
  mag_field: [20.0, 0.0, -40.0]  # [uT] in the world frame
  roll: {sensors: [5], amplitude_deg: 45.0, period: 4.0, offset_deg: 0.0}
  seed: 0
