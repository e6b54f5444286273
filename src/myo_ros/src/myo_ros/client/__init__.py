"""The host side of a BLED112 dongle and a Myo armband behind it: BGAPI framing, the dongle, the Myo."""
