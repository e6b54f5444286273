# bento_cyberglove: CyberTouch II glove angles -> Bento Arm joint positions (POSITION commands), the
# thesis's record-phase teleoperation of wrist flexion and hand. Per channel: target = scale x glove +
# offset [rad], where glove is one G_* joint or the weighted mean of several; clamped to [min, max] and
# the joint's limits in the arm configuration; moving at most max_rate [rad/s]. scale, offset and
# max_rate are tunable live with rqt_reconfigure. Schema: docs/bento_cyberglove.md.
glove_topic: /cyberglove/calibrated/joint_states
rate: 25.0                # at most this many JointCommands per second [Hz]: the glove server's rate
stale_timeout: 0.25       # [s] a glove sample older than this, or none for this long: stop commanding
channels:
  # The values follow acrl_lfd's demonstration mapping (config/lfd.yaml, demonstration), so the arm
  # mirrors what the learners will be taught: wrist_flexion = wrist_pitch_sign x G_WristPitch, and the
  # hand closes from hand_open to hand_closed as the mean finger flexion goes from 0.15 to 1.25 rad.
  - joint: wrist_flexion
    glove: G_WristPitch
    scale: 1.0
    offset: 0.0
    min: -1.5
    max: 1.5
    max_rate: 2.0
  - joint: hand
    glove: {G_IndexMPJ: 1, G_IndexPIJ: 1, G_MiddleMPJ: 1, G_MiddlePIJ: 1,
            G_RingMPJ: 1, G_RingPIJ: 1, G_PinkieMPJ: 1, G_PinkiePIJ: 1}
    scale: 0.9090909      # (hand_closed - hand_open) / (1.25 - 0.15)
    offset: -0.1363636    # hand_open - scale x 0.15
    min: 0.0              # hand_open
    max: 1.0              # hand_closed
    max_rate: 2.0
