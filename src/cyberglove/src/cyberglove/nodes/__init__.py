"""One module per ROS node of the package: each wires the core to ROS and has a main()."""
