# The learning-from-demonstration pipeline: what the learners observe, the simulated arm they act on in
# offline training, and how they are scored. Learner parameters (tile coding, step sizes) are presets in
# learning.yaml; the virtual subject that synthesizes demonstrations is configured in subject.yaml.
# Keys: docs/acrl_lfd.md; checked against acrl_lfd.schemas when loaded.

learned_joints: [wrist_rotation, wrist_flexion, hand]
elbow_joint: elbow_flexion
# The arm whose joint limits bound the simulated plant (a file in bento_controller's config/).
arm_config: bento_arm.yaml
# The elbow's proportional EMG control (a file in bento_controller's config/). The learner's EMG features
# are smoothed with its filter (its `filter` section), and its group that drives elbow_joint gives
# the biceps (positive side) and triceps (negative side) sensors: one home for both, so the features
# always match the control that moved the elbow.
proportional_control: bento_trigno.yaml

topics:                                   # the record phase's topics, as they appear in a bag
  emg: /trigno/emg                        # delsys_trigno/EmgBatch
  imu: /trigno/imu                        # delsys_trigno/AuxBatch, orientation mode (quat_w..z)
  glove: /cyberglove/calibrated/joint_states   # sensor_msgs/JointState, 18 G_* joints [rad]
  joint_states: /bento/joint_states       # sensor_msgs/JointState [rad, rad/s]
  targets: /lfd/targets                   # sensor_msgs/JointState, demonstrated learned-joint angles [rad]

# The demonstration mapping: how the training arm's glove and wrist IMU give the learned joints' target
# angles, in the arm's joint frame (0 rad at servo tick 2048).
demonstration:
  # wrist_rotation = 2 pi - roll in servo angles (tick 0 = 0 rad), shifted into the joint frame.
  servo_center_angle: 3.141592653589793   # servo angle of tick 2048 [rad]
  imu_sensor: 5                           # Trigno sensor number on the training wrist
  wrist_pitch_joint: G_WristPitch         # wrist_flexion = sign * glove wrist pitch
  wrist_pitch_sign: 1.0
  finger_joints: [G_IndexMPJ, G_IndexPIJ, G_MiddleMPJ, G_MiddlePIJ, G_RingMPJ, G_RingPIJ,
                  G_PinkieMPJ, G_PinkiePIJ]
  finger_flexion_open: 0.15               # mean finger flexion of an open hand [rad]
  finger_flexion_closed: 1.25             # mean finger flexion of a closed fist [rad]
  hand_open: 0.0                          # hand joint angle when open [rad]
  hand_closed: 1.0                        # hand joint angle when closed [rad]

# State signals, each mapped linearly from [lo, hi] to [0, 1] and clamped. null = the joint's limits
# from the arm configuration.
normalization:
  emg_differential: [-0.0005, 0.0005]     # s_BI - s_TRI [V]
  elbow_angle: null                       # [rad]
  elbow_velocity: [-2.0, 2.0]             # [rad/s]
  joint_angle: null                       # each learned joint's own angle [rad]

plant:
  update_period: 0.04                     # one learning update [s]
  action_period: 0.075                    # a sampled action is held at least this long [s]
  velocity_bound: 2.0                     # |joint velocity| bound of every action [rad/s]
  servo_lag: 0.0                          # first-order velocity response time constant [s]; 0 = none
  start: target                           # learned joints start at: target (the first target) | center
  # Ceiling on every learned joint's policy deviation [rad/s] (in place of the preset's sigma_max when
  # lower). Wider, the Gaussian's samples fall mostly beyond the velocity bound, where they all give the
  # same command, while its deviation update grows with sigma^2: in study 2 that diverged (docs/results.md,
  # "The study-2 drift").
  policy_sigma_max: 2.0
  # The limit guard (acrl_lfd.agent.limit_guard, docs/results.md "The study-2 drift"): a safety rule on every
  # command to a learned joint, in training, online learning and deployment alike. Outward commands at a
  # limit are not passed on; a joint pushed against a limit for `dwell` s is moved back `retreat_distance`
  # at `retreat_speed`, and a learning policy is told that move was the action taken.
  limit_guard:
    enabled: true
    margin: 0.02                          # within this of a limit [rad] a joint is at the limit
    dwell: 1.0                            # pushing against a limit this long [s] starts a move back
    retreat_speed: 0.5                    # [rad/s]
    retreat_distance: 0.2                 # how far inside the limit the move back ends [rad]
    long_at_limit: 0.1                    # metrics flag a run whose joint spent more than this fraction
                                          # of the last training window or of the test session at a limit

alignment:
  max_gap: 0.5                            # a stream silent longer than this [s] is reported as a gap
  elbow_velocity: joint_states            # joint_states (its velocity field) | differentiate
  min_duration: 300.0                     # check_demonstration warns below this much learning data [s]
                                          # (the study records at least 5 minutes); 0: no warning

training:
  preset: study1
  duration_minutes: 45.0                  # simulated training time, by repeated cycles of the data
  runs: 10                                # independent seeds
  seed: 0                                 # run k uses seed + k
  window_minutes: 2.0                     # error averaging window
  test_checkpoints: 6                     # held-out evaluations spread over training (plus the end)
  test_action: mean                       # mean | sample: the action a frozen policy takes on test data
  trajectory_seconds: 20.0                # length of the early/late/test trajectory excerpts
