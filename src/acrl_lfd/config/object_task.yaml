# Chapter 5's task for the virtual subject: in each trial it reaches for one of three objects (a large
# blue ball, a red sponge, a small yellow "smiley" ball) with the same elbow movement and EMG, and the
# wrist and hand take a grasp posture that depends on the object. A camera on the arm sees the object
# from shortly before the reach until it is put down. Read by python -m acrl_lfd.cli.synthesize_objects,
# which writes the session as a bag (docs/vision_gvf.md); subject keys override config/subject.yaml.

sessions:                           # the fixture bags: learning, and a held-out session
  train: {duration: 600.0, seed: 11}
  test: {duration: 120.0, seed: 12}

subject:                            # merged over config/subject.yaml
  session: {lead_in: 2.0}
  task:
    tempo: 6.0                      # one trial: reach, hold, return, rest [s]
    flexion: 0.3
    top_hold: 0.2
    extension: 0.3
    bottom_hold: 0.3
  sensors:
    joint_state_rate: 25.0          # /bento/joint_states in the fixture [Hz] (the arm publishes 50)
    glove_rate: 25.0

objects:
  names: [blue_ball, red_sponge, yellow_ball]   # object signal 1, 2, 3 (as config/vision.yaml)
  visible_before: 0.8               # the object comes into view this long before the reach [s]
  # The grasp posture of each learned joint per object [rad]; the rest posture is subject.yaml's
  # "extended" one for every object.
  postures:
    blue_ball: {wrist_rotation: -0.1, wrist_flexion: 0.1, hand: 0.35}    # a large ball: hand half open
    red_sponge: {wrist_rotation: 0.8, wrist_flexion: 0.7, hand: 0.95}    # squeeze the sponge
    yellow_ball: {wrist_rotation: -1.1, wrist_flexion: -0.2, hand: 0.75} # a small ball, palm up

myo:                                # the Myo armband on the residual limb: raw EMG of 8 pods
  rate: 200.0                       # [Hz]
  pods: 8
  sources: {3: 1, 8: 3}             # pod: the subject's EMG sensor it picks up (biceps 1, triceps 3)
  volts_per_count: 1.5e-5           # [V per raw count]; counts are clipped to -128..127
  crosstalk: 0.15                   # every other pod: this share of the mean of the source pods
  noise: 1.0                        # electrode noise of every pod [counts std]

camera:                             # scene states and the vision node's answers in the bag
  rate: 10.0                        # [Hz]
  width: 320                        # frames rendered for the recorded /vision/object [px]
  height: 240

topics:
  myo_emg: /myo_emg                 # myo_ros/EmgArray
  joint_states: /bento/joint_states # sensor_msgs/JointState
  targets: /lfd/targets             # sensor_msgs/JointState
  scene: /camera_sim/scene          # acrl_lfd/SceneState (the ground truth camera_sim renders)
  vision: /vision/object            # acrl_lfd/VisionObject
