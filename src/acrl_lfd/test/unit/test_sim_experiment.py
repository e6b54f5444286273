"""The experiment in simulation, in parts: scoring a deployment trial, holding out the end of a recording,
the launch file of the trial, and the phases' failure paths (the private master and its children are
bento_common.launcher's, tested there)."""

from __future__ import annotations

import hashlib
import os

import numpy as np
import pytest

from acrl_lfd.agent.features import EmgDifferential
from acrl_lfd.config import load_config
from acrl_lfd.experiments.simulated import ExperimentError, Settings, SimExperiment, chunks, remove_outputs
from bento_common.launcher import Child
from bento_common.testing.launch_files import load_launch

BAGS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "..", "tests", "bags")
LAUNCH = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "launch")
JOINTS = ["wrist_rotation", "wrist_flexion", "hand"]
ELBOW = "elbow_flexion"
OFFSETS = np.array([0.1, -0.05, 0.2])  # [rad] how far the trial's arm stays from the intended angles
T0 = 1000.0


def intended(t: float) -> np.ndarray:
    return np.array([0.4 * np.sin(0.9 * t), 0.3 * np.sin(1.3 * t + 1.0), 0.5 + 0.4 * np.sin(0.7 * t)])


def write_trial(path: str, seconds: float = 8.0, joint_gap: tuple = (), emg: bool = True) -> None:
    """A deployment trial as deploy_trial.launch records it: EMG batches, the arm at OFFSETS from the
    subject's intended angles, and the intent (joint states and intent at the same 50 Hz stamps)."""
    import genpy
    import rosbag
    from sensor_msgs.msg import JointState

    from delsys_trigno.msg import EmgBatch

    sensors = EmgDifferential.from_config(load_config("lfd.yaml")).sensors
    rng = np.random.default_rng(0)
    with rosbag.Bag(path, "w") as bag:
        for b in range(int(seconds * 2000 / 27) if emg else 0):
            msg = EmgBatch(rate=2000.0, first_sample=27 * b, sensor_ids=bytes(sensors), units="V", samples=27,
                           data=rng.normal(0.0, 2e-4, 27 * len(sensors)).tolist())
            msg.header.stamp = genpy.Time.from_sec(T0 + 27 * b / 2000.0)
            bag.write("/trigno/emg", msg, msg.header.stamp)
        for k in range(int(seconds * 50)):
            t = k / 50.0
            stamp = genpy.Time.from_sec(T0 + t)
            wanted = intended(t)
            elbow = 0.6 + 0.5 * np.sin(1.1 * t)
            if not (joint_gap and joint_gap[0] <= t < joint_gap[1]):
                arm = JointState(name=[ELBOW, *JOINTS], position=[elbow, *(wanted + OFFSETS)],
                                 velocity=[0.55 * np.cos(1.1 * t), 0.0, 0.0, 0.0])
                arm.header.stamp = stamp
                bag.write("/bento/joint_states", arm, stamp)
            intent = JointState(name=[ELBOW, *JOINTS], position=[elbow, *wanted])
            intent.header.stamp = stamp
            bag.write("/live_subject/intent", intent, stamp)


@pytest.fixture(scope="module")
def policy():
    from acrl_lfd.agent.policy import Policy

    return Policy.load(os.path.join(BAGS, "demo_policy.npz"))


def trial_of(paths: list, policy):
    from acrl_lfd.scoring.deployment import read_trial, trial_config

    config = trial_config(policy.metadata["config"], "/live_subject/intent")
    return read_trial(paths, config, EmgDifferential.from_settings(policy.metadata["emg"]))


# -- scoring ---------------------------------------------------------------------------------------------


@pytest.mark.ros
def test_the_deployed_error_is_the_arms_distance_from_the_intended_angles(tmp_path, policy):
    from acrl_lfd.scoring.deployment import score_trial

    path = str(tmp_path / "trial_0.bag")
    write_trial(path)
    trial = trial_of([path], policy)
    assert trial.data.duration == pytest.approx(8.0, abs=0.1)
    np.testing.assert_allclose(trial.deployed - trial.data.targets, np.tile(OFFSETS, (len(trial.data), 1)),
                               atol=1e-9)
    score = score_trial(trial, policy)
    np.testing.assert_allclose(score.deployed, np.abs(OFFSETS), atol=1e-9)
    # reactive control sees the intended angles and follows these slow motions closely
    assert (score.reactive < 0.02).all(), score.reactive
    # the policy on the learner's plant is scored on the same steps (its value is the policy's business)
    assert np.isfinite(score.predicted).all() and score.angles["predicted"].shape == trial.deployed.shape
    row = score.to_dict()["joints"]["hand"]
    assert row["deployed"] == pytest.approx(0.2) and row["deployed_to_reactive"] == pytest.approx(
        0.2 / row["reactive"])


@pytest.mark.ros
def test_a_silent_arm_drops_its_steps_and_says_so(tmp_path, policy):
    path = str(tmp_path / "trial_0.bag")
    write_trial(path, joint_gap=(3.0, 4.5))
    trial = trial_of([path], policy)
    assert any("dropped" in note and "0.50 s" in note for note in trial.notes), trial.notes
    t = trial.data.time
    assert 6.5 < trial.data.duration < 7.5 and not ((t > 3.5) & (t < 4.5)).any()
    # up to max_gap into the silence the last angles are held (as an online learner would see them)
    kept = (t < 3.0) | (t >= 4.5)
    np.testing.assert_allclose(trial.deployed[kept] - trial.data.targets[kept],
                               np.tile(OFFSETS, (int(kept.sum()), 1)), atol=1e-9)


@pytest.mark.ros
def test_a_trial_without_emg_is_refused_naming_the_topic(tmp_path, policy):
    from acrl_lfd.demonstrations.bags import BagError

    path = str(tmp_path / "trial_0.bag")
    write_trial(path, emg=False)
    with pytest.raises(BagError, match="lacks /trigno/emg"):
        trial_of([path], policy)


# -- the held-out split ----------------------------------------------------------------------------------


def _digest(path: str) -> str:
    with open(path, "rb") as stream:
        return hashlib.sha256(stream.read()).hexdigest()


@pytest.mark.ros
def test_the_last_seconds_of_a_split_recording_are_held_out_unchanged(tmp_path):
    import genpy
    import rosbag
    from sensor_msgs.msg import JointState

    from acrl_lfd.demonstrations.bag_split import split_last

    parts = [str(tmp_path / f"rec_{i}.bag") for i in range(2)]
    for i, path in enumerate(parts):
        with rosbag.Bag(path, "w") as bag:
            for k in range(50 * i, 50 * i + 50):
                bag.write("/bento/joint_states", JointState(name=["hand"], position=[k]),
                          genpy.Time.from_sec(T0 + 0.1 * k))
    before = [_digest(p) for p in parts]
    first, second = str(tmp_path / "train.bag"), str(tmp_path / "held_out.bag")
    split = split_last(parts, 3.0, first, second)
    assert split.messages == (69, 31) and split.seconds == pytest.approx((6.9, 3.0))

    def read(path: str) -> list:
        with rosbag.Bag(path) as bag:
            return [(round(t.to_sec() - T0, 6), m.position[0]) for _, m, t in bag.read_messages()]

    assert read(first) == [(round(0.1 * k, 6), k) for k in range(69)]
    assert read(second) == [(round(0.1 * k, 6), k) for k in range(69, 100)]
    assert [_digest(p) for p in parts] == before
    with pytest.raises(ValueError, match=r"cannot hold out 10 s of a 9\.9 s recording"):
        split_last(parts, 10.0, first, second)


# -- the trial's launch file -----------------------------------------------------------------------------


@pytest.mark.ros
def test_the_trial_launch_is_deploy_launch_in_sim_with_the_subject_on_free_ports():
    trial = load_launch(os.path.join(LAUNCH, "deploy_trial.launch"), "policy:=/p.npz", "bag:=/t/trial.bag",
                        "seed:=5")
    nodes = trial.nodes
    assert {"/dynamixel_sim", "/bento_controller", "/trigno_sim", "/trigno", "/bento_trigno", "/acrl_policy",
            "/live_subject", "/record_trial"} <= set(nodes)
    params = trial.params
    assert params["/acrl_policy/policy"] == "/p.npz" and params["/acrl_policy/learning"] is False
    assert params["/live_subject/seed"] == 5
    # the later values win over trigno.launch's standard ports
    assert [params[f"/trigno_sim/{p}_port"] for p in ("command", "emg", "acc", "im_emg", "im_aux")] == [0] * 5
    assert params["/trigno/ports_param"] == "/trigno_sim/bound_ports"
    assert ["/lfd/targets", "/live_subject/intent"] in [list(r) for r in nodes["/acrl_policy"].remap_args]
    assert nodes["/record_trial"].required
    assert "--duration 60 --wait-for /acrl/hand/step" in " ".join(nodes["/record_trial"].args.split())


# -- the phases' failure paths ---------------------------------------------------------------------------


class ScriptedMaster:
    """Stands in for roslaunch with a shell script that prints what a failing launch prints."""

    def __init__(self, log_dir: str, script: str) -> None:
        self.log_dir, self.script = log_dir, script

    def launch(self, name: str, _package: str, _launch_file: str, _args: dict) -> Child:
        log = os.path.join(self.log_dir, name + ".log")
        return Child(name, ["sh", "-c", self.script], log, dict(os.environ))


def test_a_refused_policy_stops_the_deployment_at_once_quoting_the_refusal(tmp_path):
    experiment = SimExperiment(Settings(out=str(tmp_path)), lambda _m: None)
    experiment.master = ScriptedMaster(str(tmp_path), "echo '[FATAL] acrl_policy: refusing to start: "
                                                      "normalization.emg_differential differs'; sleep 30; "
                                                      "echo 'the launch ran to its end'")
    with pytest.raises(ExperimentError, match=r"deploy: .*refusing to start: normalization\.emg"):
        experiment.deploy(str(tmp_path / "policy.npz"))
    # Had the phase waited for the launch to end, its last line would be in its log before the error.
    logs = [path.read_text() for path in tmp_path.glob("*.log")]
    refused = [text for text in logs if "refusing to start" in text]
    assert refused and not any("ran to its end" in text for text in refused)


def test_a_recording_that_never_closes_is_named(tmp_path):
    experiment = SimExperiment(Settings(out=str(tmp_path), record_seconds=1.0, held_out_seconds=0.5,
                                        startup_timeout=5.0), lambda _m: None)
    experiment.master = ScriptedMaster(str(tmp_path), f"touch {tmp_path}/demonstration_0.bag.active")
    with pytest.raises(ExperimentError, match="no closed recording"):
        experiment.record()


@pytest.mark.ros
def test_a_demonstration_check_refuses_stops_the_experiment_with_its_reasons(tmp_path):
    path = str(tmp_path / "demonstration_0.bag")
    write_trial(path, emg=False)
    experiment = SimExperiment(Settings(out=str(tmp_path)), lambda _m: None)
    with pytest.raises(ExperimentError, match=r"(?s)refuses the recording.*lacks /trigno/emg.*train: NO"):
        experiment.check([path])


def test_chunks_are_the_closed_ones_in_index_order_and_old_outputs_go(tmp_path):
    for name in ("demonstration_10.bag", "demonstration_2.bag", "demonstration_3.bag.active",
                 "demonstration_train.bag", "trial_0.bag", "other.bag"):
        (tmp_path / name).write_text("")
    prefix = str(tmp_path / "demonstration")
    assert chunks(prefix) == [prefix + "_2.bag", prefix + "_10.bag"]
    remove_outputs(str(tmp_path))
    assert sorted(os.listdir(tmp_path)) == ["other.bag"]


def test_settings_that_leave_nothing_to_train_on_are_refused():
    with pytest.raises(ValueError, match="held-out 120 s must be less than the 120 s recorded"):
        Settings(out="x", held_out_seconds=120.0).check()
