"""error_floor: a nearest-neighbour estimate of the demonstration's error floor.

    error_floor [--k 10,20,40] TRAIN.bag TEST.bag

Every held-out row's targets are predicted, with hindsight, as the median targets of the k training rows
nearest to it in the normalized EMG differential, elbow angle and elbow velocity (exactly as
config/lfd.yaml normalizes them for the learners), and the mean absolute error of that prediction is
printed per learned joint (:mod:`acrl_lfd.study.error_floor` says what it estimates).
"""

from __future__ import annotations

import sys

from acrl_lfd.agent.features import Normalizer
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.cli import REFUSALS, print_lines
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.bags import BagError
from acrl_lfd.demonstrations.dataset import load_dataset
from acrl_lfd.study.error_floor import neighbour_error, normalized


def floor_lines(train_bag: str, test_bag: str, ks: list) -> list:
    """The lines error_floor prints: the rows read, then per k the error per learned joint."""
    config = load_config("lfd.yaml")
    joints = list(config["learned_joints"])
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *joints])
    normalizer = Normalizer.from_config(config, limits)
    train, test = load_dataset([train_bag], config), load_dataset([test_bag], config)
    train_x, test_x = normalized(train, normalizer), normalized(test, normalizer)
    lines = [f"{train_bag} -> {test_bag}: {len(train)} training rows, {len(test)} held-out rows"]
    for k in ks:
        error = neighbour_error(train_x, train.targets, test_x, test.targets, k)
        joined = " / ".join(f"{e:.4f}" for e in error)
        lines.append(f"  k = {k:3d}: {' / '.join(joints)} {joined} (mean {error.mean():.4f}) rad")
    return lines


def main(argv: list | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    ks = [10, 20, 40]
    if argv[:1] == ["--k"]:
        ks, argv = [int(k) for k in argv[1].split(",")], argv[2:]
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    return print_lines("error_floor", lambda: floor_lines(argv[0], argv[1], ks), (BagError, *REFUSALS))


if __name__ == "__main__":
    sys.exit(main())
