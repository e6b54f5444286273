"""Offline learning end to end on the fixture bags: training reduces the error, policies round-trip."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from acrl_lfd.agent.features import Normalizer
from acrl_lfd.agent.policy import Policy, PolicyError
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.dataset import load_dataset
from acrl_lfd.experiments.held_out import train_and_report
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.scoring.evaluation import evaluate
from acrl_lfd.training.loop import play_policy, run_training
from acrl_lfd.training.problem import build_problem

# Bag reading and writing go through rosbag and the generated message classes.
pytestmark = pytest.mark.ros

BAGS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "..", "tests", "bags")


def fixture(name):
    path = os.path.normpath(os.path.join(BAGS, name))
    assert os.path.isfile(path), f"fixture bag {path} is missing (see tests/bags/README.md)"
    return path


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = str(tmp_path_factory.mktemp("train"))
    config = load_config(
        "lfd.yaml",
        None,
        {
            "training": {
                "duration_minutes": 3.0,
                "runs": 2,
                "seed": 11,
                "test_checkpoints": 1,
                "window_minutes": 1.0,
            }
        },
    )
    summary = train_and_report(
        [fixture("demo_train.bag")], fixture("demo_test.bag"), out, config, workers=2, quiet=True
    )
    return out, config, summary


def test_training_reduces_the_error_on_training_and_held_out_data(trained):
    _, _, summary = trained
    for joint in summary["joints"]:
        train = summary["train"][joint]["median"]
        assert train[-1] < 0.95 * train[0]
        test = summary["test"][joint]
        assert test["final"]["median"] < 0.7 * test["untrained_median"]
        assert test["reactive"] > 0 and test["ratio_to_reactive"] > 0
    assert summary["throughput"]["simulated_minutes_per_wall_second_per_run"] > 0


def test_outputs_are_written(trained):
    out, _, summary = trained
    for name in (
        "metrics.json",
        "metrics.csv",
        "learning.png",
        "trajectories.png",
        "policy_run00.npz",
        "policy_run01.npz",
    ):
        assert os.path.getsize(os.path.join(out, name)) > 0
    with open(os.path.join(out, "metrics.json")) as stream:
        stored = json.load(stream)
    assert stored["test"]["hand"]["final"] == summary["test"]["hand"]["final"]
    with open(os.path.join(out, "metrics.csv")) as stream:
        header = stream.readline().strip()
    assert header == "phase,minutes,joint,q25,median,q75,reactive"


def test_policy_round_trips_through_its_file(trained):
    out, config, _ = trained
    path = os.path.join(out, "policy_run00.npz")
    with np.load(path, allow_pickle=False) as data:  # plain arrays only
        assert "hand/u_mu" in data.files
    policy = Policy.load(path)
    meta = policy.metadata
    assert meta["preset"] == "study1" and meta["hash_seed"] == policy.coder.hash_seed
    assert meta["code_version"] and meta["normalization"]["emg_differential"]
    test = load_dataset([fixture("demo_test.bag")], config)
    normalizer = Normalizer(meta["normalization"])
    limits = {j: tuple(v) for j, v in meta["joint_limits"].items()}
    problem = build_problem(config, "study1", {}, test, test, normalizer, limits)
    angles = play_policy(
        problem,
        policy.coder,
        policy.learners,
        problem.test_signals,
        problem.test_targets,
    )
    np.testing.assert_allclose(
        np.abs(problem.test_targets - angles).mean(axis=0), meta["final_test_error"], rtol=1e-12
    )


def test_a_run_in_a_worker_process_equals_the_same_run_in_this_process(trained, tmp_path):
    out, config, _ = trained
    worker = Policy.load(os.path.join(out, "policy_run01.npz"))
    meta = worker.metadata
    train = load_dataset([fixture("demo_train.bag")], config)
    normalizer = Normalizer(meta["normalization"])
    limits = {j: tuple(v) for j, v in meta["joint_limits"].items()}
    problem = build_problem(config, "study1", load_preset("study1"), train, None, normalizer, limits)
    here = str(tmp_path / "here.npz")
    run_training(problem, [meta["seed"]], [1], [here])
    local = Policy.load(here)
    for key, value in worker.learners.state_dict().items():
        np.testing.assert_array_equal(local.learners.state_dict()[key], value)
    assert (np.abs(worker.learners.state_dict()["u_mu"]).sum(axis=1) > 0).all()


def test_evaluate_scores_stored_policies_on_a_later_day(trained, tmp_path):
    out, _, _ = trained
    policies = [os.path.join(out, "policy_run00.npz"), os.path.join(out, "policy_run01.npz")]
    result = evaluate(policies, [fixture("demo_later_day.bag")], str(tmp_path), quiet=True)
    for joint, row in result["joints"].items():
        assert 0 < row["median"] < 1.0, joint
        assert row["reactive"] > 0 and row["training_day_test_median"] is not None
    for path in result["files"] + result["plots"]:
        assert os.path.getsize(path) > 0
    sampled = evaluate(
        policies[:1], [fixture("demo_later_day.bag")], str(tmp_path / "sampled"), action="sample", quiet=True
    )
    for joint, row in sampled["joints"].items():  # sampled actions: the policy's exploration noise acts
        mean_action_error = result["joints"][joint]["per_policy"][0]
        assert np.isfinite(row["median"]) and row["median"] != mean_action_error


def test_a_file_that_is_not_a_policy_is_refused(tmp_path):
    path = tmp_path / "weights.npz"
    np.savez(str(path), w=np.zeros(3))
    with pytest.raises(PolicyError, match="no metadata"):
        Policy.load(str(path))
    (tmp_path / "junk.npz").write_bytes(b"junk")
    with pytest.raises(PolicyError, match=r"not a policy file: not an \.npz archive"):
        Policy.load(str(tmp_path / "junk.npz"))


def test_runs_report_time_at_limit_and_cap_the_policy_deviation(trained):
    _, config, summary = trained
    report = summary["time_at_limit"]
    assert report["long_at_limit"] == config["plant"]["limit_guard"]["long_at_limit"]
    for joint in summary["joints"]:
        entry = report["joints"][joint]
        for key in ("per_run_training", "per_run_last_window", "per_run_test", "guard_seconds_per_run"):
            assert len(entry[key]) == 2 and all(v >= 0.0 for v in entry[key])
        assert all(0.0 <= v <= 1.0 for v in entry["per_run_training"] + entry["per_run_test"])
    for path in summary["policies"]:
        policy = Policy.load(path)
        # the plant's ceiling replaces the preset's numerical one: the deviation stays inside the bound
        assert policy.learners.sigma_max == config["plant"]["policy_sigma_max"] == 2.0
        assert load_preset("study1")["acrl"]["sigma_max"] == 1000.0
