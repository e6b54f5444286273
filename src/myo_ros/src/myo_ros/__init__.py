"""Thalmic Myo armband core: BGAPI framing and the Myo's GATT data formats."""
