"""The fixture recorded through the real nodes in sim (tests/bags/recorded_sim_*.bag) is what train reads."""

from __future__ import annotations

import glob
import json
import os

import numpy as np
import pytest

from acrl_lfd.cli.train import main as train_main
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.dataset import load_dataset

pytestmark = pytest.mark.ros

BAGS = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "..",
                                     "tests", "bags"))


@pytest.fixture(scope="module")
def chunks():
    paths = sorted(glob.glob(os.path.join(BAGS, "recorded_sim_*.bag")))
    assert len(paths) >= 2, "the recorded fixture's chunks are missing (see tests/bags/README.md)"
    return paths


def test_its_chunks_align_as_one_recording(chunks):
    data = load_dataset(chunks, load_config("lfd.yaml"))
    assert data.duration > 25.0
    assert any(" + ".join(chunks) in note for note in data.notes)  # read as one recording
    assert np.ptp(data.elbow_angle) > 0.5  # the subject curled the emulated elbow through the EMG
    assert np.ptp(data.targets, axis=0).min() > 0.5  # and demonstrated every learned joint
    # the elbow moves with the biceps-minus-triceps EMG (proportional control)
    velocity = np.gradient(data.elbow_angle, data.period)
    assert np.corrcoef(data.emg_differential, velocity)[0, 1] > 0.3


def test_train_learns_from_it(chunks, tmp_path, capsys):
    out = str(tmp_path / "train")
    # the split recording is also the held-out one, its chunks read as one recording there too
    code = train_main([*chunks, "--test", *chunks, "--minutes", "0.2", "--runs", "1", "--workers", "1",
                       "--out", out, "--quiet"])
    assert code == 0, capsys.readouterr().err
    with open(os.path.join(out, "metrics.json")) as stream:
        metrics = json.load(stream)
    assert metrics["runs"] == 1
    assert metrics["test_bag"] == ", ".join(chunks)
    assert os.path.isfile(os.path.join(out, "policy_run00.npz"))
