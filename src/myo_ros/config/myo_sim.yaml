# myo_sim: an emulated BLED112 with one Myo armband in range.
signal: synthetic      # synthetic | file | counter
signal_file: ""        # for signal: file, an (n, 8) array of int8 EMG at 200 Hz (.npy, .npz 'emg', .csv)
address: FA:3A:9A:16:C4:12
name: Myo
firmware: [1, 5, 1970, 2]   # major.minor.patch.hardware; major 0 emulates the old firmware
battery: 87            # [%]
rssi: -57              # [dBm]
classifier_bytes: 6    # 6 as firmware 1.x sends, 3 as 0.x
pose_period: 2.0       # [s] between pose events
battery_period: 5.0    # [s] between battery notifications
sync_delay: 0.5        # [s] from the start of streaming to the arm-synced event
other_devices: 1       # other BLE devices advertising, which the node must pass over
stale_timeout: 0.5     # [s] ~activation silent this long: the synthetic bursts take over again
