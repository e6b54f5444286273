"""Delsys Trigno Wireless: a client of the Trigno Control Utility's SDK server, and an emulator of it."""
