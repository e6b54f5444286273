"""The experiments end to end: training with a held-out score, the offline experiment on the fixture
sessions, and the simulated experiment through the real nodes on a private ROS master."""
