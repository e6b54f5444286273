"""Chapter 5's prediction core: GVF files, signals from messages, Hordes, weights, true returns, scoring."""

from __future__ import annotations

import copy
import json
import os

import numpy as np
import pytest
import yaml

from acrl_lfd.prediction.config import load_horde_spec, parse_horde_spec
from acrl_lfd.prediction.horde_set import PredictionSet
from acrl_lfd.prediction.returns import discounted_return, evaluate, scored_horizon
from acrl_lfd.prediction.runner import GvfRunner
from acrl_lfd.prediction.signals import SignalBoard
from bento_common.diagnostics import OK, STALE
from bento_common.validation import ConfigError

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "gvf.yaml")
LIMITS = {
    "elbow_flexion": (-0.4, 0.8),
    "wrist_rotation": (-1.5, 1.5),
    "wrist_flexion": (-1.9, 1.9),
    "hand": (-0.2, 1.2),
}
TARGETS = ["wrist_rotation", "wrist_flexion", "hand"]


@pytest.fixture()
def data():
    with open(CONFIG) as f:
        return yaml.safe_load(f)


@pytest.fixture()
def spec(data):
    return parse_horde_spec(data, "gvf.yaml", LIMITS)


def fill(board: SignalBoard, t: float, elbow=0.2, velocity=0.0, obj=1, targets=(0.1, 0.2, 0.5), emg=None):
    board.on_joint_state(
        "/bento/joint_states", t, ["shoulder_rotation", "elbow_flexion"], [0.0, elbow], [0.0, velocity]
    )
    board.on_joint_state("/lfd/targets", t, TARGETS, list(targets), [])
    board.on_object("/vision/object", t, obj)
    board.on_emg("/myo_emg", t, np.zeros((1, 8)) if emg is None else emg)


# The file ---------------------------------------------------------------------------------------------


def test_the_shipped_file_has_the_thesis_gvfs(spec):
    assert [g.name for g in spec.gvfs] == TARGETS
    for g in spec.gvfs:
        assert g.gamma == pytest.approx(0.99)  # a 1 s time scale at 100 updates/s
        assert (g.lambda_, g.alpha) == (0.7, 0.1)
        assert g.signals == ("elbow_angle", "elbow_velocity", "object", "emg_differential")
    assert spec.signals["elbow_angle"].range == LIMITS["elbow_flexion"]
    assert spec.signals["emg_differential"].channels == (3, 8)


def test_the_shipped_file_loads_with_the_arm_limits():
    spec = load_horde_spec(CONFIG)
    lo, hi = spec.signals["hand_target"].range
    assert lo < 0.0 < 1.0 < hi


def test_every_problem_of_a_gvf_file_is_reported_at_once(data):
    bad = copy.deepcopy(data)
    bad["signals"]["object"]["range"] = None
    bad["signals"]["emg_differential"].pop("tau")
    bad["signals"]["elbow_velocity"]["range"] = [2.0, -2.0]
    bad["gvfs"][1]["name"] = "wrist_rotation"
    bad["gvfs"][0]["signals"].append("heart_rate")
    bad["gvfs"][2]["gamma"] = 0.9
    bad["gvfs"][2]["cumulant"] = "nothing"
    _refused_saying(bad, "only joint_state signals can take the joint's limits", "needs 'tau'",
                    "lo 2.0 is not below", "name 'wrist_rotation' is used twice", "no signal 'heart_rate'",
                    "exactly one of gamma and", "no signal 'nothing'", "bad.yaml")


def _refused_saying(data, *fragments):
    """The GVF file ``data`` is refused with one message that holds every fragment."""
    with pytest.raises(ConfigError) as caught:
        parse_horde_spec(data, "bad.yaml", LIMITS)
    text = str(caught.value)
    for words in fragments:
        assert words in text, words


def test_a_timescale_shorter_than_the_update_period_is_refused(data):
    data["gvfs"][0]["timescale"] = 0.005
    with pytest.raises(ValueError, match="shorter than the update period"):
        parse_horde_spec(data, "short.yaml", LIMITS)


def test_without_adds_a_copy_of_every_gvf_without_the_signal(spec):
    both = spec.without("object")
    assert [g.name for g in both.gvfs][3:] == [f"{n}/no_object" for n in TARGETS]
    assert all("object" not in g.signals for g in both.gvfs[3:])
    with pytest.raises(KeyError, match="no signal 'colour'"):
        spec.without("colour")


# Signals ----------------------------------------------------------------------------------------------


def test_the_board_keeps_the_latest_values_by_joint_name_and_field(spec):
    board = SignalBoard(spec)
    assert board.missing(["elbow_angle"]) == ["elbow_angle"]
    board.on_joint_state("/bento/joint_states", 1.0, ["elbow_flexion"], [0.5], [-1.0])
    assert board.value["elbow_angle"] == 0.5 and board.value["elbow_velocity"] == -1.0
    board.on_joint_state("/bento/joint_states", 2.0, ["hand"], [0.3], [0.0])  # no elbow in it
    assert board.value["elbow_angle"] == 0.5 and board.rejected == 2
    board.on_joint_state("/bento/joint_states", 3.0, ["elbow_flexion"], [float("nan")], [0.0])
    assert board.value["elbow_angle"] == 0.5 and board.stamp["elbow_angle"] == 1.0
    assert board.value["elbow_velocity"] == 0.0  # that message's velocity was fine
    assert board.normalized(["elbow_angle", "elbow_velocity"]).tolist() == pytest.approx([0.75, 0.5])


def test_the_emg_differential_smooths_each_pod_and_subtracts(spec):
    board = SignalBoard(spec)
    tau = spec.signals["emg_differential"].tau
    samples = np.zeros((3, 8))
    samples[:, 2] = [10.0, -20.0, 30.0]  # pod 3
    samples[:, 7] = [-4.0, 4.0, -4.0]  # pod 8
    board.on_emg("/myo_emg", 0.0, samples)
    s3 = 10.0
    s3 = (1 - tau) * s3 + tau * 20.0
    s3 = (1 - tau) * s3 + tau * 30.0
    assert board.value["emg_differential"] == pytest.approx(s3 - 4.0)
    board.on_emg("/myo_emg", 0.1, np.array([[np.inf] * 8]))
    assert board.rejected == 1 and board.value["emg_differential"] == pytest.approx(s3 - 4.0)


def test_normalized_signals_are_clamped_to_the_unit_range(spec):
    board = SignalBoard(spec)
    board.on_joint_state("/bento/joint_states", 0.0, ["elbow_flexion"], [5.0], [-9.0])
    assert board.normalized(["elbow_angle", "elbow_velocity"]).tolist() == [1.0, 0.0]


# Hordes -----------------------------------------------------------------------------------------------


def test_gvfs_with_the_same_signals_and_parameters_share_one_horde(spec):
    both = PredictionSet(spec.without("object"))
    assert len(both.groups) == 2
    assert [both.names[i] for i in both.groups[0][3]] == TARGETS
    assert both.groups[1][2].coder.num_signals == 3
    assert both.groups[0][2].coder.num_active == 33  # 32 tilings + bias, as in the thesis


def test_true_online_is_a_learner_of_its_own_and_defaults_to_accumulating_traces(data):
    assert not any(g.true_online for g in parse_horde_spec(data, "gvf.yaml", LIMITS).gvfs)
    data = copy.deepcopy(data)
    data["gvfs"][0]["true_online"] = True
    horde = PredictionSet(parse_horde_spec(data, "gvf.yaml", LIMITS))
    assert [[horde.names[i] for i in g[3]] for g in horde.groups] == [TARGETS[:1], TARGETS[1:]]
    assert [g[2].td.true_online for g in horde.groups] == [True, False]
    data["gvfs"][1]["true_online"] = "yes"
    with pytest.raises(ConfigError, match=r"gvfs\[1\] \(wrist_flexion\)\.true_online: must be true or false"):
        parse_horde_spec(data, "gvf.yaml", LIMITS)


TWO_LEVELS = [
    {"tilings": 4, "resolution": {"object": 10}},
    {"tilings": 2, "resolution": {"object": 10, "elbow_angle": 5}},
]


def with_tilings(data, levels):
    data = copy.deepcopy(data)
    data["tilings"] = levels
    return parse_horde_spec(data, "tilings.yaml", LIMITS)


def test_tilings_tile_only_the_signals_each_level_names(data):
    spec = with_tilings(data, TWO_LEVELS)
    coder = PredictionSet(spec).groups[0][2].coder
    assert [(n, list(r)) for n, r in coder.levels] == [(4, [1, 1, 10, 1]), (2, [5, 1, 10, 1])]
    assert coder.num_active == 7  # 4 + 2 tilings + bias
    board = SignalBoard(spec)
    horde = PredictionSet(spec)
    active = {}
    for elbow, velocity, emg, obj in ((0.0, 0.0, 0.0, 1), (0.6, 1.5, 40.0, 1), (0.0, 0.0, 0.0, 2)):
        fill(board, 0.0, elbow=elbow, velocity=velocity, obj=obj, emg=np.full((1, 8), emg))
        state = board.normalized(horde.groups[0][0])
        active[(elbow, obj)] = coder.active(state)
    # the object-only level sees neither the elbow, its velocity nor the EMG; it does see the object
    assert list(active[(0.0, 1)][:4]) == list(active[(0.6, 1)][:4])
    assert not set(active[(0.0, 1)][:4]) & set(active[(0.0, 2)][:4])
    assert list(active[(0.0, 1)][4:6]) != list(active[(0.6, 1)][4:6])


def test_without_a_signal_its_levels_lose_it_and_a_level_of_it_alone_goes(data):
    spec = with_tilings(data, TWO_LEVELS)
    both = PredictionSet(spec.without("object"))
    coder = both.groups[1][2].coder
    assert coder.num_signals == 3
    assert [(n, list(r)) for n, r in coder.levels] == [(2, [5, 1, 1])]


def test_tilings_must_name_signals_the_gvfs_read(data):
    data = copy.deepcopy(data)
    data["tilings"] = [
        {"tilings": 4, "resolution": {"colour": 10}},
        {"tilings": 2, "resolution": {"hand_target": 4}},
        {"tilings": 0, "resolution": {"object": 10}},
        {"tilings": 2, "resolution": {"object": 0}},
        {"tilings": 2, "resolution": {}},
    ]
    _refused_saying(data, "no signal 'colour'", "no GVF reads signal 'hand_target'", "tilings[2].tilings",
                    "tilings[3]", "tilings[4]")


def test_weights_learned_with_other_tilings_are_refused(data, spec, tmp_path):
    horde = PredictionSet(spec)
    board = SignalBoard(spec)
    fill(board, 0.0)
    horde.update(board)
    horde.save(str(tmp_path / "thesis"))
    other = PredictionSet(with_tilings(data, [{"tilings": 4, "resolution": {"object": 10}}]))
    with pytest.raises(ValueError, match="another tile coder"):
        other.load(str(tmp_path / "thesis"))


def test_no_update_is_made_until_every_signal_has_come(spec):
    horde = PredictionSet(spec)
    board = SignalBoard(spec)
    board.on_joint_state("/bento/joint_states", 0.0, ["elbow_flexion"], [0.1], [0.0])
    assert not horde.update(board) and horde.updates == 0
    fill(board, 0.0)
    assert horde.update(board) and horde.updates == 1


def test_a_constant_cumulant_is_predicted_as_itself_normalized(spec):
    horde = PredictionSet(spec)
    board = SignalBoard(spec)
    fill(board, 0.0, targets=(0.4, -0.3, 0.9))
    for _ in range(3000):
        horde.update(board)
    np.testing.assert_allclose(horde.normalized(), [0.4, -0.3, 0.9], atol=0.02)
    np.testing.assert_allclose(horde.predictions(), np.array([0.4, -0.3, 0.9]) * 100, atol=2.0)


def test_the_object_signal_lets_the_gvfs_tell_the_objects_apart(data):
    """Same elbow and EMG, a different target per object: only the GVFs with vision can learn it."""
    for gvf in data["gvfs"]:
        gvf["timescale"] = 0.1  # gamma 0.9: blocks of 100 updates are mostly their own future
    both = PredictionSet(parse_horde_spec(data, "gvf.yaml", LIMITS).without("object"))
    board = SignalBoard(both.spec)
    rng = np.random.default_rng(0)
    targets = {1: (-0.1, 0.1, 0.35), 2: (0.8, 0.7, 0.95), 3: (-1.1, -0.2, 0.75)}
    for _ in range(30):
        obj = int(rng.integers(1, 4))
        for _ in range(100):
            fill(board, 0.0, obj=obj, targets=targets[obj])
            both.update(board)
    # Right after the object changes, only the GVFs that see it know what is coming.
    with_vision, without = [], []
    for before, after in [(a, b) for a in targets for b in targets if a != b]:
        for _ in range(100):
            fill(board, 0.0, obj=before, targets=targets[before])
            both.update(board)
        fill(board, 0.0, obj=after, targets=targets[after])
        both.update(board)
        error = np.abs(both.normalized() - np.tile(targets[after], 2))
        with_vision.append(error[:3].max())
        without.append(error[3:].max())
    # (The shared bias feature carries some of the last object's value over, hence not zero.)
    assert np.mean(with_vision) < 0.4 * np.mean(without)
    assert all(w < o for w, o in zip(with_vision, without))


def _learned(spec, updates: int) -> tuple:
    """GVFs after ``updates`` updates on steady signals, and their board."""
    horde = PredictionSet(spec)
    board = SignalBoard(spec)
    fill(board, 0.0, targets=(0.4, -0.3, 0.9))
    for _ in range(updates):
        horde.update(board)
    return horde, board


def test_saved_weights_load_into_the_same_gvfs_and_predict_the_same(spec, tmp_path):
    horde, board = _learned(spec, 200)
    npz, meta = horde.save(str(tmp_path / "weights"))
    assert npz.endswith("weights.npz") and meta.endswith("weights.json")
    fresh = PredictionSet(spec)
    fresh.load(str(tmp_path / "weights"))
    fresh.update(board)
    horde.update(board)
    np.testing.assert_allclose(fresh.normalized(), horde.normalized(), rtol=0.05)
    other = PredictionSet(spec.without("object"))
    with pytest.raises(ValueError, match="groups saved"):
        other.load(str(tmp_path / "weights"))
    (tmp_path / "weights.json").write_text('{"format": "something else"}')
    with pytest.raises(ValueError, match="not a GVF weights file"):
        fresh.load(str(tmp_path / "weights"))
    with pytest.raises(ValueError, match="cannot read"):
        fresh.load(str(tmp_path / "missing"))
    for name, content, says in (("noise", bytes(range(256)) * 8, "not an .npz archive"),
                                ("empty", b"", "an empty file")):
        (tmp_path / f"{name}.json").write_text((tmp_path / "weights.json").read_text())
        (tmp_path / f"{name}.npz").write_bytes(content)
        with pytest.raises(ValueError, match=f"not a GVF weights file: {says}"):
            fresh.load(str(tmp_path / name))


def test_format_1_weights_load_with_their_step_size_renamed(spec, tmp_path):
    """Format 1 stored the learners' divided step size as ``alpha`` (the configuration's name for the
    numerator); such files still load, to the same learners."""
    horde, _ = _learned(spec, 50)
    _, meta_path = horde.save(str(tmp_path / "weights"))
    with open(meta_path) as f:
        meta = json.load(f)
    assert meta["format"] == "acrl_lfd.gvf_weights/2"
    meta["format"] = "acrl_lfd.gvf_weights/1"
    for group in meta["groups"]:
        group["horde"]["td"]["alpha"] = group["horde"]["td"].pop("step")
    with open(meta_path, "w") as f:
        json.dump(meta, f)
    old = PredictionSet(spec)
    old.load(str(tmp_path / "weights"))
    for (_, _, mine, _), (_, _, theirs, _) in zip(old.groups, horde.groups):
        assert mine.config() == theirs.config()
        np.testing.assert_array_equal(mine.state_dict()["w"], theirs.state_dict()["w"])


def test_the_runner_pauses_on_stale_signals_and_resumes(spec):
    horde = PredictionSet(spec)
    board = SignalBoard(spec)
    runner = GvfRunner(horde, board, stale_timeout=0.5)
    assert not runner.step(0.0) and runner.status(0.0).level == STALE
    fill(board, 1.0)
    assert runner.step(1.1) and runner.step(1.2)
    assert not runner.step(1.2)  # the clock did not move: no second update at the same time
    runner.took(0.001)
    assert runner.status(1.2).level == OK
    board.on_joint_state("/lfd/targets", 1.9, TARGETS, [0.1, 0.2, 0.5], [])
    assert not runner.step(1.9)  # the arm, the camera and the EMG went quiet
    status = runner.status(1.9)
    assert status.level == STALE and "elbow_angle" in status.message and "hand_target" not in status.message
    fill(board, 2.0)
    assert runner.step(2.05)


# Returns and scoring ----------------------------------------------------------------------------------


def test_the_discounted_return_sums_the_future_cumulants():
    c = np.array([[1.0], [2.0], [3.0], [4.0]])
    g = discounted_return(c, np.array([0.5]))
    assert g[:, 0].tolist() == [2.0 + 0.5 * 3.0 + 0.25 * 4.0, 3.0 + 0.5 * 4.0, 4.0, 0.0]
    assert scored_horizon(np.array([0.99]), 0.01) == 459


def test_evaluation_scores_windows_and_finds_when_predictions_became_accurate():
    period, gamma = 0.01, np.array([0.99, 0.99])
    t = np.arange(0, 300.0, period)
    c = np.stack([np.sin(t), np.cos(0.5 * t)], axis=1)
    truth = discounted_return(c, gamma) * (1 - gamma)
    noise = np.random.default_rng(0).normal(0, 1, truth.shape)
    decay = np.exp(-t / 60.0)[:, None]  # errors that shrink over five minutes
    pred = truth + decay * noise * truth.std(axis=0)
    ev, true_norm, scored = evaluate(t, pred, c, gamma, ["a", "b"], 60.0, 0.3, 0.01)
    np.testing.assert_allclose(true_norm, truth)
    assert not scored[-459:].any() and scored[:-460].all()
    assert ev.window_end.tolist() == pytest.approx([60.0, 120.0, 180.0, 240.0, 299.99 - 4.6], abs=0.02)
    assert (np.diff(ev.nrmse, axis=0) < 0).all()
    # RMS of exp(-t/60) over 60-120 s is sqrt(0.5 (e^-2 - e^-4)) = 0.24: accurate from the second window.
    assert ev.time_to_accurate == [pytest.approx(120.0, abs=0.02), pytest.approx(120.0, abs=0.02)]
    never, _, _ = evaluate(t, truth + noise, c, gamma, ["a", "b"], 60.0, 0.3, 0.01)
    assert never.time_to_accurate == [None, None]
    assert set(ev.to_dict()["gvfs"]) == {"a", "b"}


def test_a_recording_shorter_than_the_return_cannot_be_scored():
    with pytest.raises(ValueError, match="too short to score"):
        evaluate(
            np.arange(100) * 0.01,
            np.zeros((100, 1)),
            np.zeros((100, 1)),
            np.array([0.99]),
            ["a"],
            60.0,
            0.3,
            0.01,
        )


def test_the_bound_fits_any_linear_function_of_the_features_and_nothing_else():
    from acrl_lfd.prediction.bound import best_linear_fit

    rng = np.random.default_rng(3)
    active = rng.integers(0, 50, size=(2000, 4))
    w = rng.normal(size=50)
    linear = w[active].sum(axis=1)
    noise = rng.normal(size=2000)  # independent of the features: nothing to fit
    rows = np.arange(2000) < 1500
    fit = best_linear_fit(active, 50, np.stack([linear, noise], axis=1), rows, damp=1e-6)
    assert np.sqrt(np.mean((fit[:, 0] - linear) ** 2)) < 1e-3 * linear.std()
    held_out = ~rows
    assert np.sqrt(np.mean((fit[held_out, 1] - noise[held_out]) ** 2)) > 0.95 * noise[held_out].std()


def test_the_bound_of_a_recording_is_scored_per_gvf_in_file_order(spec):
    from acrl_lfd.prediction.bound import bound_predictions

    horde = PredictionSet(spec.without("object"))
    rng = np.random.default_rng(4)
    states = [rng.uniform(0, 1, size=(600, len(signals))) for signals, _, _, _ in horde.groups]
    truth = np.zeros((600, len(horde.names)))
    for (_, _, _, indices), state in zip(horde.groups, states):
        truth[:, indices] = state[:, :1] + 0.1 * np.arange(len(indices))  # depends on the state
    best = bound_predictions(horde.groups, states, truth, np.ones(600, dtype=bool))
    assert best.shape == truth.shape
    assert np.sqrt(np.mean((best - truth) ** 2)) < 0.1 * truth.std()
