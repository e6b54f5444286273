"""Bento Arm driver core: servo bus, arm configuration and the servo-bus emulator."""
