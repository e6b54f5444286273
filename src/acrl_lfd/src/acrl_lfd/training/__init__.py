"""Offline training: the simulated joints the learners act on and the training loop over a dataset."""
