# The BLINC-lab Bento Arm: five Dynamixel MX servos on one TTL bus, Protocol 1.0 at 1 Mbps.
# Joint limits are the brachIOplexus defaults (ticks, 0.088 deg/tick, 2048 = 180 deg). default_speed is
# its default Vmax and max_velocity its control maximum, converted at 0.114 rpm per Moving Speed unit
# (units x 0.0119381 rad/s) and capped at 2 rad/s. The joint-to-model mapping follows the bill of
# materials' brackets; check it against the Model Number the driver reads at start-up.
# Schema: see the bento_controller.config module or docs/bento_controller.md.
bus:
  port: /dev/bento_arm          # the U2D2's stable name from config/udev/99-bento-arm.rules
  baud: 1000000
  protocol: 1.0
  loop_rate: 200                # bus cycles/s: one bulk read + one sync write each
  publish_rate: 50              # /bento/joint_states and /bento/motor_states [Hz]
  return_delay_us: 0            # factory 500 us caps the bus near 250 cycles/s; written only if different
  shutdown: hold                # hold | torque_off (torque_off drops the arm: support the gripper first)
  watchdog_timeout: 0.25        # VELOCITY commands expire after this [s]
  velocity_horizon: 0.1         # a VELOCITY goal leads the position by |v| x this: a stalled driver
                                # leaves goals the servos stop at within it (<= 0.18 rad at 1.79 rad/s)
  # At the defaults of bento_controller.config, so set only to change them: diagnostics_rate,
  # torque_on_start (a safe torque-on at start-up), torque_on_speed, temperature_warn,
  # temperature_error, comm_timeout (the SDK's own reply timeout, about 34 ms), reconnect_backoff.
joints:
  - {name: shoulder_rotation, id: 1, model: MX-64, min: 1028, max: 3073, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 0.80, tolerance: 0.02}   # Vmax 67 (default), 150 (max)
  - {name: elbow_flexion, id: 2, model: MX-106, min: 1784, max: 2570, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 0.54, tolerance: 0.02}   # Vmax 45, 150
  - {name: wrist_rotation, id: 3, model: MX-28, min: 1028, max: 3073, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 1.07, tolerance: 0.02}   # Vmax 90, 150
  - {name: wrist_flexion, id: 4, model: MX-28, min: 790, max: 3328, direction: 1, offset: 0.0,
     max_velocity: 1.79, default_speed: 0.80, tolerance: 0.02}   # Vmax 67, 150
  - {name: hand, id: 5, model: MX-28, min: 1928, max: 2800, direction: 1, offset: 0.0,
     max_velocity: 2.0, default_speed: 1.07, tolerance: 0.02}    # Vmax 90, 255 (3.04 rad/s, capped)
