# myo_raw: one Myo armband on one BLED112 dongle.
port: ""              # serial device of the dongle; empty: the first BLED112 plugged in (USB 2458:0001)
mac: ""               # the armband's address (e.g. FA:3A:9A:16:C4:12); empty: the first Myo advertising
emg_mode: raw         # raw (200 Hz, ADC -128..127), filtered (200 Hz), preprocessed (50 Hz envelope, 0..1023)
# Topic names are relative: in a namespace per armband they do not collide.
emg_topic: myo_emg
imu_topic: myo_imu
arm_topic: myo_arm
gest_topic: myo_gest
vibrate_topic: "~vibrate"
frame_id: myo
# Every wait on the dongle has a deadline [s].
command_timeout: 1.0
scan_timeout: 10.0
connect_timeout: 5.0
attribute_timeout: 2.0
stall_timeout: 1.0    # no notification for this long: the link is dead, reconnect
backoff_initial: 0.5  # first wait before reconnecting, doubled per failure
backoff_max: 5.0
# Stamps: sample k at t0 + k / rate, t0 the lower envelope of arrival times.
gap_threshold: 0.25   # data this much later than the clock predicts was lost
clock_window: 5.0
max_slew: 0.0005      # [s/s]
catch_up_slew: 0.02   # [s/s]
min_rate_fraction: 0.9
low_battery: 10       # [%]
# The armband's orientation is a unit quaternion (myohw.h; sent as int16 / 16384): an IMU sample whose
# quaternion norm is off 1 by more than this is rejected, counted and reported (WARN), never published.
# Accelerometer (int16 / 2048 g) and gyroscope (int16 / 16 deg/s) cannot leave their range on the wire.
quaternion_tolerance: 0.1
diagnostics_period: 1.0
queue_size: 400
