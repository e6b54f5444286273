"""How low can a held-out error go? A nearest-neighbour estimate of the demonstration's error floor.

    tools/env.sh python tools/error_floor.py [--k 10,20,40] TRAIN.bag TEST.bag

The learners see the normalized EMG differential, elbow angle and elbow velocity (and their own joint's
angle, which follows its target); the target angles also depend on what those signals do not show, such
as each curl's drawn postures. This estimates what that leaves: every held-out row's targets are
predicted, with hindsight, as the median targets of the k training rows nearest to it in those three
normalized signals (exactly as config/lfd.yaml normalizes them for the learners), and the mean absolute
error of that prediction is printed per learned joint. It is not a strict bound (a policy also sees its
joint's angle and acts through time), but a learner that reaches it has little left to gain.
"""

from __future__ import annotations

import sys

import numpy as np

from acrl_lfd.agent.features import Normalizer
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.dataset import Dataset, load_dataset

SIGNALS = ("emg_differential", "elbow_angle", "elbow_velocity")


def normalized(data: Dataset, normalizer: Normalizer) -> np.ndarray:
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


def main(argv: list | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ks = [10, 20, 40]
    if argv[:1] == ["--k"]:
        ks, argv = [int(k) for k in argv[1].split(",")], argv[2:]
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    config = load_config("lfd.yaml")
    joints = list(config["learned_joints"])
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *joints])
    normalizer = Normalizer.from_config(config, limits)
    train, test = load_dataset([argv[0]], config), load_dataset([argv[1]], config)
    train_x, test_x = normalized(train, normalizer), normalized(test, normalizer)
    print(f"{argv[0]} -> {argv[1]}: {len(train)} training rows, {len(test)} held-out rows")
    for k in ks:
        error = neighbour_error(train_x, train.targets, test_x, test.targets, k)
        joined = " / ".join(f"{e:.4f}" for e in error)
        print(f"  k = {k:3d}: {' / '.join(joints)} {joined} (mean {error.mean():.4f}) rad")
    return 0


if __name__ == "__main__":
    sys.exit(main())
