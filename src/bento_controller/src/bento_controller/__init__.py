"""Bento Arm driver core: servo bus, arm configuration and the input mappings to joint commands."""
