"""Demonstrations: the bags of the record phase, their check right after recording, the mapping from
sensors to target angles, and the dataset on the learning-update grid that training and scoring read."""
