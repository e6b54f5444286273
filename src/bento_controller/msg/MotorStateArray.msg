# The state of every servo on the bus, from one bus cycle.
Header header              # stamp = time of the state read
MotorState[] motors
