"""ROS nodes of myo_ros: each wires the ROS-free core to topics, parameters and diagnostics."""
