"""The learned GVFs on the held-out fixture session, scored through ``python -m acrl_lfd.cli.predict``.

The weights were learned on the 10-minute training session with the configuration of config/gvf_fast.yaml
(the Chapter 5 signals and discount, the object tiled together with each subset of the other signals, true
online TD(lambda) at lambda 0.99; docs/vision_gvf.md says why), so these are the numbers a user gets from
the documented command, not a re-implementation of the scoring. Measured: NRMSE 0.22-0.29 per window with
vision, 0.64-1.05 without; the thesis's setting scores 0.50-0.61 there, and the best linear predictor on
the file's features 0.21-0.25.
"""

from __future__ import annotations

import json
import os

import pytest

pytest.importorskip("rosbag")

from acrl_lfd.cli import predict

pytestmark = pytest.mark.ros
HERE = os.path.dirname(os.path.abspath(__file__))
CONFIG = os.path.join(HERE, "..", "..", "config", "gvf_fast.yaml")
BAGS = os.path.join(HERE, "..", "..", "..", "..", "tests", "bags")
TARGETS = ["wrist_rotation", "wrist_flexion", "hand"]
@pytest.fixture(scope="module")
def metrics(tmp_path_factory):
    out = tmp_path_factory.mktemp("predict")
    code = predict.main(
        [
            os.path.join(BAGS, "objects_test.bag"),
            "--config",
            CONFIG,
            "--without",
            "object",
            "--load-weights",
            os.path.join(BAGS, "objects_gvf_fast_weights"),
            "--out",
            str(out),
            "--no-plots",
        ]
    )
    assert code == 0
    with open(os.path.join(str(out), "metrics.json")) as f:
        return json.load(f)


def test_every_gvf_with_vision_is_accurate_in_every_window_of_the_held_out_session(metrics):
    bound = metrics["accurate_nrmse"]
    assert bound == 0.3  # the GVF file's "accurate"
    for name in TARGETS:
        gvf = metrics["gvfs"][name]
        assert len(gvf["nrmse"]) == 2  # two 60 s windows, the second cut where the return runs out
        assert max(gvf["nrmse"]) < bound, f"{name}: NRMSE per window {gvf['nrmse']}"
        assert gvf["time_to_accurate_s"] == pytest.approx(60.0, abs=0.01)  # from the first window on


def test_without_the_camera_the_grasps_cannot_be_told_apart(metrics):
    for name in TARGETS:
        with_vision = metrics["gvfs"][name]["final_nrmse"]
        without = metrics["gvfs"][name + "/no_object"]["final_nrmse"]
        assert with_vision < 0.75 * without, f"{name}: {with_vision} with vision, {without} without"
