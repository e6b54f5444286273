# The Bento Arm with its servos flashed to MX(2.0) firmware: Protocol 2.0 at 1 Mbps, Model Numbers
# 311 (MX-64), 321 (MX-106) and 30 (MX-28), velocity unit 0.229 rpm. The state is one sync read per
# cycle. Limits and speeds in joint units are the same as the Protocol 1.0 arm.
bus:
  port: /dev/bento_arm
  baud: 1000000
  protocol: 2.0
  loop_rate: 200
  publish_rate: 50
  return_delay_us: 0
  shutdown: hold
  watchdog_timeout: 0.25
  velocity_horizon: 0.1
joints:
  - {name: shoulder_rotation, id: 1, model: MX-64, min: 1028, max: 3073, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 0.80, tolerance: 0.02}
  - {name: elbow_flexion, id: 2, model: MX-106, min: 1784, max: 2570, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 0.54, tolerance: 0.02}
  - {name: wrist_rotation, id: 3, model: MX-28, min: 1028, max: 3073, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 1.07, tolerance: 0.02}
  - {name: wrist_flexion, id: 4, model: MX-28, min: 790, max: 3328, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 0.80, tolerance: 0.02}
  - {name: hand, id: 5, model: MX-28, min: 1928, max: 2800, direction: 1, offset: 0.0,
     max_velocity: 2.0, default_speed: 1.07, tolerance: 0.02}
