"""Delsys Trigno Wireless client core: the SDK command protocol and the data-stream readers."""
