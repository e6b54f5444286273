# The virtual subject: a synthesized bicep-curl demonstration session, recorded with the record phase's
# topics and types. During elbow flexion the training wrist supinates, the hand closes and the wrist
# flexes; during extension it pronates, opens and extends. The elbow is moved by proportional EMG control
# (lfd.yaml's proportional_control, a bento_teleop bento_trigno mapping) through bento_controller's
# simulated MX servo; the Bento's wrist and hand mirror the training arm by position control. The arm
# (joints, limits, speeds) is lfd.yaml's arm_config. A YAML file given to synthesize_demonstration
# --config overrides the keys it holds; the common ones also have their own options.
# Keys: docs/acrl_lfd.md; checked against acrl_lfd.schemas when loaded.

session:
  duration: 150.0             # [s]
  seed: 0
  start_time: 1500000000.0    # bag clock at the first sample [s since the epoch]
  lead_in: 1.0                # rest before the first curl [s]

task:
  tempo: 5.0                  # one curl: flexion, hold, extension, rest [s]
  flexion: 0.35               # fractions of a curl
  top_hold: 0.15
  extension: 0.35
  bottom_hold: 0.15
  elbow_extended: -0.3        # elbow angle at rest [rad, joint frame]
  amplitude: 0.8              # elbow flexion per curl [rad]
  variability: 0.1            # trial-to-trial relative std of tempo, amplitude and postures
  period_range: [0.5, 1.5]    # per-curl tempo and transition-length draws are truncated to these factors,
  amplitude_range: [0.3, 1.7] # ... and amplitude draws to these, so a rare draw cannot make a curl vanish
  posture_variation: 0.5      # posture extremes and transition onsets vary by this times variability
  # Target angles of the learned joints at the end of extension and at the end of flexion, and when
  # their transitions start and how long they take (fractions of the elbow movement's duration).
  postures:
    wrist_rotation: {extended: -0.7, flexed: 0.7, delay: 0.0, duration: 0.8}   # pronated -> supinated
    wrist_flexion: {extended: -0.5, flexed: 0.6, delay: 0.2, duration: 0.7}    # extended -> flexed
    hand: {extended: 0.05, flexed: 0.95, delay: 0.3, duration: 0.6}             # open -> closed

glove:                        # how the training hand's glove angles follow its closure
  mpj_share: 0.9              # knuckle (MPJ) and middle (PIJ) joints' shares of the finger flexion;
  pij_share: 1.1              # the finger joints' mean is the flexion the demonstration mapping reads
  other_joints:               # [open, closed] angles [rad] of the joints the mapping does not read
    G_ThumbRotate: [0.3, 0.8]
    G_ThumbMPJ: [0.1, 0.6]
    G_ThumbIJ: [0.1, 0.7]
    G_ThumbAb: [0.4, 0.2]
    G_MiddleIndexAb: [0.15, 0.0]
    G_RingMiddleAb: [0.12, 0.0]
    G_PinkieRingAb: [0.15, 0.02]
    G_PalmArch: [0.05, 0.3]
    G_WristYaw: [0.0, 0.0]

subject_control:              # how the subject drives the elbow: feedforward + visual feedback
  feedback_gain: 4.0          # [1/s] correction of the elbow angle error
  rest_tone: 0.3              # resting muscle activity, as a fraction of the control threshold
  deadband: 0.02              # |drive| below this: both muscles at rest

live:                         # the live subject node (live_subject), stepped in real time against the arm
  rate: 50.0                  # steps per second [Hz]: EMG activation, wrist roll and glove hand each step
  horizon: 3600.0             # [s] of curls drawn at start-up; after that the subject rests

noise:
  glove: 0.01                 # glove angle noise std [rad]
  roll: 0.01                  # wrist roll noise std [rad]
  pitch_yaw: 0.02             # training-wrist pitch and yaw wobble std [rad]
  emg_baseline: 0.000003      # electrode noise std [V]

sensors:
  gain: 1.0                   # EMG amplitude factor of the day (electrode placement, skin): "another day"
  retune_control: true        # the experimenter re-tunes the proportional-control gains by 1/gain
  emg_rate: 2000.0            # [Hz]
  emg_frame_samples: 27       # samples per Trigno frame (13.5 ms)
  emg_sensors: 16             # columns of every EMG batch; sensors without an electrode read 0
  emg_lsb: 0.000000336        # ADC resolution [V] (16 bits over +/- 11 mV)
  electrodes: [1, 2, 3, 4, 5] # sensors in use; 1-4 are the biceps/triceps of the mapping, 5 the wrist
  upper_arm_roll: 0.1         # the still upper-arm sensors' orientation: roll = this x sensor number [rad]
  aux_rate: 148.148           # orientation samples [Hz]
  aux_frame_samples: 2        # per 13.5 ms frame
  glove_rate: 25.0            # [Hz]
  glove_resolution: 0.005     # calibrated glove angle resolution [rad] (8-bit sensors)
  joint_state_rate: 50.0      # /bento/joint_states [Hz]; positions come in encoder ticks
  joint_velocity_resolution: 0.0119381   # one Moving Speed unit (0.114 rpm) [rad/s]
