"""The learning core: tile coding, sparse eligibility traces, ACRL (continuous actor-critic), TD(lambda) and
Horde, and the named presets of config/learning.yaml. Nothing here knows about bags, ROS or the arm."""
