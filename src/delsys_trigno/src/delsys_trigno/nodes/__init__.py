"""The ROS nodes of the package, one module each: a class wiring the core to ROS, and main()."""
