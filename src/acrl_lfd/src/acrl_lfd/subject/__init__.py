"""The virtual subject: a synthesized bicep-curl demonstration session, with the elbow moved by
bento_teleop's proportional EMG control through its simulated servo, written as a bag."""
