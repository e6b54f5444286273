"""A BLED112 dongle with a Myo armband behind it, on a pseudo-terminal.

It has its own BGAPI codec and its own table of the Myo's attributes, written from the protocol
description rather than shared with the client, so a mistake in one cannot hide in both; an
independent client (pyomyo) checks it too.
"""
