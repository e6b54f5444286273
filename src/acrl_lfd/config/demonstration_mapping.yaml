# demonstration_mapping (record phase): the glove and the training wrist's IMU -> /lfd/targets, and the
# Bento's wrist rotation mirroring the training wrist's roll by POSITION commands. The mapping itself is
# lfd.yaml's `demonstration` section (the one the offline pipeline uses).
stale_timeout: 0.5         # [s] a glove sample with no orientation received this recently gives no target
                           # (lfd.yaml's alignment.max_gap: train would drop those steps too)
wrist_joint: wrist_rotation
max_rate: 2.0              # [rad/s] the wrist command's largest change per second (the velocity bound)
