"""Teleoperation of the Bento Arm: EMG and data-glove signals to joint commands, kept out of the arm
driver so that the driver depends on no sensor."""
