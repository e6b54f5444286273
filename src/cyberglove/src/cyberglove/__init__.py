"""CyberTouch II / CyberGlove data-glove bridge."""
