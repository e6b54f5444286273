# The Chapter 5 Horde: GVFs predicting the target angles of the wrist and hand at a 1 s time scale from
# the elbow, the camera's object signal and the Myo's differential EMG. Read by the gvf node and by
# python -m acrl_lfd.cli.predict. Schema: acrl_lfd.prediction.config (docs/vision_gvf.md).
#
# update_period   the GVFs update on this fixed period [s], whatever the message rates
# preset          tile coder (and default td parameters) from learning.yaml; its num_signals is replaced
#                 by each GVF's number of signals
# signals         state signals: where each comes from and the range mapped to [0, 1] (clamped);
#                 range null = the joint's limits in the arm configuration
# gvfs            name, cumulant (a signal), gamma or timescale [s], lambda, alpha (times 1/m), signals;
#                 optional true_online (default false: accumulating traces; true: true online TD(lambda)).
#                 GVFs with the same signals and parameters share one tile coding per update.

update_period: 0.01
preset: gvf
arm_config: bento_arm.yaml          # joint limits for range null (a file in bento_controller's config/)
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
  - {name: wrist_rotation, cumulant: wrist_rotation_target, timescale: 1.0, lambda: 0.7, alpha: 0.1,
     signals: [elbow_angle, elbow_velocity, object, emg_differential]}
  - {name: wrist_flexion, cumulant: wrist_flexion_target, timescale: 1.0, lambda: 0.7, alpha: 0.1,
     signals: [elbow_angle, elbow_velocity, object, emg_differential]}
  - {name: hand, cumulant: hand_target, timescale: 1.0, lambda: 0.7, alpha: 0.1,
     signals: [elbow_angle, elbow_velocity, object, emg_differential]}
