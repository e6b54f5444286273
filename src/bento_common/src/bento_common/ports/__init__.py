"""Device ports shared by the drivers: one driver per serial port."""
