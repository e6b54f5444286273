"""The CyberGlove's stand-in: a glove on a pseudo-terminal speaking the serial command set.

Written from the protocol facts alone, independently of the reader in ``cyberglove.glove``, so that a
misreading of the protocol cannot hide in both.
"""
