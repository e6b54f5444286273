# trigno node: the Trigno Control Utility's SDK server and what to publish from it.
host: 127.0.0.1              # the TCU laptop
command_port: 50040
emg_port: 50041              # legacy / backwards-compatible EMG, 16 floats per sample
acc_port: 50042              # legacy ACC, 48 floats per sample
im_emg_port: 50043           # IM / Avanti EMG
im_aux_port: 50044           # IM / Avanti AUX, 144 floats per sample
ports_param: ""              # if set, wait for this parameter (a dict of the *_port keys) and take the ports from it
ports_timeout: 30.0          # [s] how long to wait for ports_param
sensors: []                  # sensors to publish (1-16); empty = every paired sensor
emg_stream: emg              # emg (port 50041) or im_emg (port 50043)
acc: true                    # publish /trigno/acc from port 50042
imu: auto                    # /trigno/imu from port 50044: auto (when a sensor is in IMU/orientation mode), on, off
backwards_compatibility: true  # BACKWARDS COMPATIBILITY ON|OFF at connect; null leaves the TCU setting
upsample: true               # UPSAMPLE ON|OFF at connect; with either on, EMG is 27 samples per frame (2000 Hz)
little_endian: true          # ENDIAN LITTLE|BIG at connect
emg_batch_size: 27           # EMG samples per /trigno/emg message (27 = one 13.5 ms frame)
aux_batch_size: 2            # AUX samples per /trigno/acc and /trigno/imu message (2 = one frame)
frame_id: trigno
# connection handling [s]
connect_timeout: 3.0
command_timeout: 3.0
start_timeout: 10.0          # START can take seconds on a real TCU
stop_timeout: 1.0
stall_timeout: 0.5           # no data this long: diagnostics WARN "stalled"
reconnect_after_stall: 3.0   # no data this long: drop the session and reconnect
backoff_initial: 0.5         # reconnect delays double from this ...
backoff_max: 5.0             # ... up to this
# sample accounting and time stamps
gap_threshold: 0.25          # reads later than predicted by this much [s] are held: a backlog or lost frames
gap_confirm: 0.05            # still late after this long [s]: those frames were lost (a gap), else a backlog
clock_window: 5.0            # window of the arrival-time minimum filter [s]
max_slew: 0.0005             # how fast the time anchor may move later [s per s of data]
catch_up_slew: 0.02          # how fast it may move earlier, when data arrives before predicted [s per s]
latency: 0.0                 # known fixed transport latency subtracted from arrival times [s]
emg_range: 0.011             # [V] a Trigno EMG sensor's input range (+-11 mV; +-5.5 mV at RANGE LOW): a read
                             # with |EMG| beyond it is withheld and counted, never published
aux_limit: 10000.0           # |AUX| beyond this (g, deg/s, uT) no accelerometer, gyroscope or magnetometer reads
realign_after: 2             # consecutive misaligned reads (NaN, absurdly tiny values) before the session restarts
resume_after_stopped: true   # restart streaming when the TCU reports STOPPED
diagnostics_period: 1.0      # [s]
