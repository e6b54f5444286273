"""The glove side: the CyberGlove serial command set, the reader on a serial port, the read loop."""
