"""How low can a held-out error go? A nearest-neighbour estimate of what the learners' signals leave
unexplained in the demonstrated targets.

The learners see the normalized EMG differential, elbow angle and elbow velocity (and their own joint's
angle, which follows its target); the target angles also depend on what those signals do not show, such
as each curl's drawn postures. Every held-out row's targets are predicted, with hindsight, as the median
targets of the k training rows nearest to it in those three normalized signals. It is not a strict
bound (a policy also sees its joint's angle and acts through time), but a learner that reaches it has
little left to gain.
"""

from __future__ import annotations

import numpy as np

from acrl_lfd.agent.features import Normalizer
from acrl_lfd.demonstrations.dataset import Dataset

SIGNALS = ("emg_differential", "elbow_angle", "elbow_velocity")


def normalized(data: Dataset, normalizer: Normalizer) -> np.ndarray:
    """The dataset's rows of the three signals, normalized as the learners see them."""
    return np.stack([normalizer(name, getattr(data, name)) for name in SIGNALS], axis=1)


def neighbour_error(
    train_x: np.ndarray, train_y: np.ndarray, test_x: np.ndarray, test_y: np.ndarray, k: int,
    chunk: int = 512,
) -> np.ndarray:
    """Mean absolute error per joint of the k-nearest-neighbour median prediction."""
    total = np.zeros(test_y.shape[1])
    for start in range(0, len(test_x), chunk):
        part = test_x[start : start + chunk]
        distance = ((part[:, None, :] - train_x[None, :, :]) ** 2).sum(axis=-1)
        nearest = np.argpartition(distance, k - 1, axis=1)[:, :k]
        total += np.abs(np.median(train_y[nearest], axis=1) - test_y[start : start + chunk]).sum(axis=0)
    return total / len(test_x)
