"""One module per ROS node of acrl_lfd: a class wiring the core to ROS, and main()."""
