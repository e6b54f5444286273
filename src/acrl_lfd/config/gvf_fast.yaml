# The Chapter 5 Horde of config/gvf.yaml: the same signals, discount (1 s at 100 updates/s) and hashed
# memory (8192 + bias), with other tilings and true online TD(lambda) at lambda 0.99.
# The thesis tiles all four signals jointly (32 tilings at resolution 10): in a 10-minute session each
# joint tile is visited too rarely for one pass to learn from, and the last minute scores NRMSE 0.57-0.63.
# Here every level joins the object (whose tiles keep the three objects apart) with one subset of the
# other three signals at 5 tiles each (8 tilings a level, 8 levels + bias, m = 65): the object alone, the
# object with the elbow angle, with its velocity, with the EMG, with two of them, and with all three. What
# does not matter at a moment is generalized over, the full conjunction keeps the detail.
# True online TD(lambda) at lambda 0.99 is all but the Monte Carlo return, stable where accumulating
# traces overshoot; what sets the speed with slowly changing features is alpha / (1 - gamma lambda), the
# step times the trace's length: 0.006/m x 50 = 0.3/m. Measured (docs/vision_gvf.md): every 60 s window
# from minute 6 under NRMSE 0.3 for the wrist rotation, from minute 8 for the hand, the wrist flexion at
# 0.26-0.32; the held-out session 0.24-0.29.
# Use it with gvf.launch config:=$(find acrl_lfd)/config/gvf_fast.yaml or python -m acrl_lfd.cli.predict
# --config. Keys: config/gvf.yaml; tilings: levels of tilings over the signals they name (a signal a
# level does not name gets one tile), replacing the preset's levels.

update_period: 0.01
preset: gvf
arm_config: bento_arm.yaml          # joint limits for range null (a file in bento_controller's config/)
tilings:
  - {tilings: 8, resolution: {object: 10}}
  - {tilings: 8, resolution: {object: 10, emg_differential: 5}}
  - {tilings: 8, resolution: {object: 10, elbow_velocity: 5}}
  - {tilings: 8, resolution: {object: 10, elbow_velocity: 5, emg_differential: 5}}
  - {tilings: 8, resolution: {object: 10, elbow_angle: 5}}
  - {tilings: 8, resolution: {object: 10, elbow_angle: 5, emg_differential: 5}}
  - {tilings: 8, resolution: {object: 10, elbow_angle: 5, elbow_velocity: 5}}
  - {tilings: 8, resolution: {object: 10, elbow_angle: 5, elbow_velocity: 5, emg_differential: 5}}
evaluation:                         # how python -m acrl_lfd.cli.predict scores a run against the true return
  window: 60.0                      # RMSE and NRMSE per window [s]
  accurate_nrmse: 0.3               # "accurate" from the first window on which every later NRMSE is below
  return_tolerance: 0.01            # the last updates, whose return the recording cuts by more, are not scored

signals:
  elbow_angle: {kind: joint_state, topic: /bento/joint_states, joint: elbow_flexion, field: position, range: null}
  elbow_velocity: {kind: joint_state, topic: /bento/joint_states, joint: elbow_flexion, field: velocity,
                   range: [-2.0, 2.0]}
  object: {kind: object, topic: /vision/object, range: [0, 3]}            # 0 none, 1-3 the objects
  emg_differential: {kind: emg_differential, topic: /myo_emg, channels: [3, 8], tau: 0.31,
                     range: [-60.0, 60.0]}   # smoothed |pod 3| - |pod 8| [Myo raw units]
  wrist_rotation_target: {kind: joint_state, topic: /lfd/targets, joint: wrist_rotation, field: position,
                          range: null}
  wrist_flexion_target: {kind: joint_state, topic: /lfd/targets, joint: wrist_flexion, field: position,
                         range: null}
  hand_target: {kind: joint_state, topic: /lfd/targets, joint: hand, field: position, range: null}

gvfs:
  - {name: wrist_rotation, cumulant: wrist_rotation_target, timescale: 1.0, lambda: 0.99, alpha: 0.006, true_online: true,
     signals: [elbow_angle, elbow_velocity, object, emg_differential]}
  - {name: wrist_flexion, cumulant: wrist_flexion_target, timescale: 1.0, lambda: 0.99, alpha: 0.006, true_online: true,
     signals: [elbow_angle, elbow_velocity, object, emg_differential]}
  - {name: hand, cumulant: hand_target, timescale: 1.0, lambda: 0.99, alpha: 0.006, true_online: true,
     signals: [elbow_angle, elbow_velocity, object, emg_differential]}
