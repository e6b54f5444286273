"""Stand-ins for the devices acrl_lfd reads directly: the camera on the arm (:mod:`.camera`)."""
