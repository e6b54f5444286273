# A 3-joint wrist-and-hand arm: the Bento Arm's wrist rotation, wrist flexion and hand (MX-28) on their
# own bus, with the Bento limits and speeds. Schema: see docs/bento_controller.md.
bus:
  port: /dev/bento_arm
  baud: 1000000
  protocol: 1.0
  loop_rate: 200
  publish_rate: 50
  return_delay_us: 0
  shutdown: hold
  watchdog_timeout: 0.25
  velocity_horizon: 0.1
joints:
  - {name: wrist_rotation, id: 3, model: MX-28, min: 1028, max: 3073, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 1.07, tolerance: 0.02}
  - {name: wrist_flexion, id: 4, model: MX-28, min: 790, max: 3328, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 0.80, tolerance: 0.02}
  - {name: hand, id: 5, model: MX-28, min: 1928, max: 2800, direction: 1, offset: 0.0,
     max_velocity: 2.0, default_speed: 1.07, tolerance: 0.02}
