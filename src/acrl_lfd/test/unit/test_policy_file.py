"""Policy files: a malformed one is refused with a message naming the file and what is wrong, never a crash.

Each case is a policy written correctly and then damaged the way a truncated copy, a hand edit, another
program or an older version would damage it. ``evaluate`` must exit with status 2 and say which file and
what; ``Policy.load`` must raise PolicyError (and nothing else) for every one of them.
"""

from __future__ import annotations

import copy
import json
import os

import numpy as np
import pytest

from acrl_lfd.agent.policy import FORMAT, Policy, PolicyError
from acrl_lfd.cli import evaluate as evaluate_cli
from acrl_lfd.config import load_config
from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.tiles import TileCoder
from bento_teleop.mapping.emg_mapping import DEFAULT_TAU

JOINTS = ["wrist_rotation", "wrist_flexion", "hand"]
BAGS = os.path.join(os.path.dirname(__file__), "..", "..", "..", "..", "tests", "bags")


def _metadata() -> dict:
    config = load_config("lfd.yaml")
    ranges = {"emg_differential": [-5e-4, 5e-4], "elbow_angle": [-0.4, 0.8], "elbow_velocity": [-2.0, 2.0]}
    ranges.update({j: [-1.5, 1.5] for j in JOINTS})
    return {
        "config": config,
        "preset": "study1",
        "joints": list(JOINTS),
        "normalization": ranges,
        "joint_limits": {j: [-1.5, 1.5] for j in JOINTS},
        "emg": {"biceps_sensors": [1, 2], "triceps_sensors": [3, 4],
                "filter": {"type": "exponential", "tau": DEFAULT_TAU}},
        "final_test_error": [0.1, 0.08, 0.05],
        "run": 0,
    }


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """A valid policy file and its arrays, with trained-looking (non-zero) weights."""
    preset = load_preset("study1")
    coder = TileCoder.from_config(preset["tiles"])
    learners = ACRLGroup.for_coder(preset["acrl"], coder, len(JOINTS), seed=0)
    rng = np.random.default_rng(0)
    weights = {k: rng.normal(0.0, 0.01, (len(JOINTS), coder.size)) for k in ("w", "u_mu", "u_sigma")}
    learners = ACRLGroup.from_arrays(learners.config(), weights)
    path = str(tmp_path_factory.mktemp("policy") / "good.npz")
    Policy(_metadata(), coder, learners).save(path)
    with np.load(path, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    return path, arrays


def _write(tmp_path, name, arrays) -> str:
    path = str(tmp_path / f"{name}.npz")
    np.savez(path, **arrays)
    return path


def _with_metadata(arrays, metadata) -> dict:
    out = dict(arrays)
    out["metadata"] = np.array(metadata if isinstance(metadata, str) else json.dumps(metadata))
    return out


def _meta(arrays) -> dict:
    return json.loads(str(arrays["metadata"]))


def _edit(arrays, change) -> dict:
    metadata = _meta(arrays)
    change(metadata)
    return _with_metadata(arrays, metadata)


def _set(keys, value):
    def change(metadata):
        node = metadata
        for key in keys[:-1]:
            node = node[key]
        node[keys[-1]] = value
    return change


def _delete(keys):
    def change(metadata):
        node = metadata
        for key in keys[:-1]:
            node = node[key]
        del node[keys[-1]]
    return change


def _replace_array(name, value):
    def damage(arrays):
        out = dict(arrays)
        out[name] = value(arrays[name]) if callable(value) else value
        return out
    return damage


def _drop_array(name):
    def damage(arrays):
        return {k: v for k, v in arrays.items() if k != name}
    return damage


def _nan_at_3(a):
    b = a.copy()
    b[3] = np.nan
    return b


# (name, damage, a fragment the message must hold)
CASES = [
    ("metadata_is_a_list", lambda a: _with_metadata(a, "[1, 2]"), "metadata must be a JSON object, got list"),
    ("metadata_is_a_number", lambda a: _with_metadata(a, "3.5"), "metadata must be a JSON object, got float"),
    ("metadata_is_not_json", lambda a: _with_metadata(a, "{oops"), "metadata is not JSON"),
    ("metadata_is_an_array", _replace_array("metadata", np.zeros(3)), "metadata must be one JSON string"),
    ("no_metadata", _drop_array("metadata"), "has no metadata"),
    ("old_format", lambda a: _edit(a, _set(["format"], "acrl_lfd.policy/1")),
     "format 'acrl_lfd.policy/1' is not supported"),
    ("no_format", lambda a: _edit(a, _delete(["format"])), "format None is not supported"),
    ("no_tiles", lambda a: _edit(a, _delete(["tiles"])), "metadata.tiles: missing"),
    ("no_joints", lambda a: _edit(a, _delete(["joints"])), "metadata.joints: missing"),
    ("joints_not_a_list", lambda a: _edit(a, _set(["joints"], "hand")), "metadata.joints: must be a list"),
    ("gamma_a_string", lambda a: _edit(a, _set(["learners", "gamma"], "high")),
     "metadata.learners.gamma: must be a number, got 'high'"),
    ("gamma_nan", lambda a: _edit(a, _set(["learners", "gamma"], float("nan"))),
     "metadata.learners.gamma: must be a finite number"),
    ("sigma_min_negative", lambda a: _edit(a, _set(["learners", "sigma_min"], -1.0)),
     "metadata.learners.sigma_min: must be above 0, got -1.0"),
    ("learners_for_other_joints", lambda a: _edit(a, _set(["learners", "learners"], 2)),
     "metadata.learners.learners: 2 learners for 3 joints"),
    ("features_do_not_fit_the_coder", lambda a: _edit(a, _set(["learners", "num_features"], 99)),
     "metadata.learners.num_features: 99, but the tile coder has 2049 features"),
    ("tilings_a_string", lambda a: _edit(a, _set(["tiles", "levels", 0, "tilings"], "25")),
     "metadata.tiles.levels[0].tilings: must be an integer, got '25'"),
    ("normalization_lacks_a_joint", lambda a: _edit(a, _delete(["normalization", "hand"])),
     "metadata.normalization: lacks hand"),
    ("normalization_not_a_pair", lambda a: _edit(a, _set(["normalization", "hand"], [0.0])),
     "metadata.normalization.hand: must be a [lo, hi] pair"),
    ("no_emg_settings", lambda a: _edit(a, _delete(["emg"])), "metadata.emg: missing"),
    ("config_has_a_bad_plant", lambda a: _edit(a, _set(["config", "plant", "update_period"], 0)),
     "metadata.config.plant.update_period: must be above 0, got 0"),
    ("config_lacks_a_section", lambda a: _edit(a, _delete(["config", "training"])),
     "metadata.config.training: missing"),
    ("reference_errors_for_other_joints", lambda a: _edit(a, _set(["final_test_error"], [0.1])),
     "metadata.final_test_error: has 1 entries for 3 joints"),
    ("weights_missing", _drop_array("hand/u_sigma"), "hand/u_sigma: missing"),
    ("weights_of_the_wrong_shape", _replace_array("hand/w", np.zeros(5)),
     "hand/w: must be 2049 floats, got a float64 array of shape (5,)"),
    ("weights_two_dimensional", _replace_array("hand/w", np.zeros((2049, 1))), "shape (2049, 1)"),
    ("weights_of_text", _replace_array("hand/w", np.array(["a"] * 2049)), "hand/w: must be 2049 floats"),
    ("weights_with_nan", _replace_array("hand/u_mu", _nan_at_3), "hand/u_mu: 1 non-finite values"),
]


@pytest.mark.parametrize("name,damage,fragment", CASES, ids=[c[0] for c in CASES])
def test_a_malformed_policy_is_refused_naming_the_file_and_what_is_wrong(
    good, tmp_path, name, damage, fragment
):
    path = _write(tmp_path, name, damage(good[1]))
    with pytest.raises(PolicyError) as caught:
        Policy.load(path)
    assert path in str(caught.value)
    assert fragment in str(caught.value)


@pytest.mark.parametrize("name,damage,fragment", CASES[:3] + CASES[7:8] + CASES[23:24],
                         ids=[c[0] for c in CASES[:3] + CASES[7:8] + CASES[23:24]])
def test_evaluate_exits_2_on_a_malformed_policy(good, tmp_path, capsys, name, damage, fragment):
    path = _write(tmp_path, name, damage(good[1]))
    status = evaluate_cli.main([path, "--bag", str(tmp_path / "later.bag"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2
    assert err.startswith("evaluate: ") and path in err and fragment in err
    assert "Traceback" not in err


def test_files_that_are_not_policies_are_refused(tmp_path):
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"junk")
    truncated = tmp_path / "truncated.npz"
    np.savez(str(truncated), metadata=np.array("{}"), w=np.zeros(1000))
    truncated.write_bytes(truncated.read_bytes()[:200])
    npy = tmp_path / "plain.npz"
    with open(npy, "wb") as stream:
        np.save(stream, np.zeros(3))
    for path in (junk, truncated, npy, tmp_path / "missing.npz"):
        with pytest.raises(PolicyError, match=r"not a (readable )?policy file") as caught:
            Policy.load(str(path))
        assert str(path) in str(caught.value)


def test_random_bytes_and_an_empty_file_are_not_policy_files(tmp_path):
    noise = tmp_path / "noise.npz"
    noise.write_bytes(np.random.default_rng(3).integers(0, 256, 4096, dtype=np.uint8).tobytes())
    empty = tmp_path / "empty.npz"
    empty.write_bytes(b"")
    for path, says in ((noise, "not an .npz archive"), (empty, "an empty file")):
        with pytest.raises(PolicyError, match="not a policy file") as caught:
            Policy.load(str(path))
        assert str(path) in str(caught.value) and says in str(caught.value)
        assert "pickled" not in str(caught.value)


def test_a_good_policy_loads_and_the_format_is_current(good):
    path, arrays = good
    policy = Policy.load(path)
    assert policy.joints == JOINTS and _meta(arrays)["format"] == FORMAT
    np.testing.assert_array_equal(policy.learners.state_dict()["u_mu"][2], arrays["hand/u_mu"])


def test_format_2_files_are_read_with_their_step_sizes_renamed(good, tmp_path):
    """Format 2 stored the divided step sizes as alpha_v, alpha_mu, alpha_sigma (the presets' names for
    the numerators); such files, the fixtures among them, still load, to the same learners."""
    path, arrays = good
    old_names = {"step_v": "alpha_v", "step_mu": "alpha_mu", "step_sigma": "alpha_sigma"}

    def to_format_2(metadata):
        metadata["format"] = "acrl_lfd.policy/2"
        metadata["learners"] = {old_names.get(k, k): v for k, v in metadata["learners"].items()}

    old = Policy.load(_write(tmp_path, "format2", _edit(arrays, to_format_2)))
    new = Policy.load(path)
    assert old.learners.config() == new.learners.config()
    for key, value in new.learners.state_dict().items():
        np.testing.assert_array_equal(old.learners.state_dict()[key], value)
    for fixture in ("demo_policy.npz", "demo_policy_early.npz"):
        with np.load(os.path.join(BAGS, fixture), allow_pickle=False) as data:
            stored = _meta({"metadata": data["metadata"]})
        assert stored["format"] == "acrl_lfd.policy/2"
        policy = Policy.load(os.path.join(BAGS, fixture))
        settings = policy.learners.config()
        for key, old_key in old_names.items():
            assert settings[key] == stored["learners"][old_key]


def _leaves(node, path=()):
    if isinstance(node, dict):
        for key, value in node.items():
            yield from _leaves(value, (*path, key))
    elif isinstance(node, list) and node:
        for index, value in enumerate(node):
            yield from _leaves(value, (*path, index))
    yield path


def test_fuzzed_metadata_gives_a_policy_error_or_a_policy_never_a_crash(good, tmp_path):
    """Every key deleted, and every value replaced by a value of each other kind: only PolicyError."""
    _, arrays = good
    metadata = _meta(arrays)
    replacements = [None, "text", -1, 0, 2.5, float("nan"), float("inf"), True, [], [1, "a"], {}, {"x": 1}]
    rng = np.random.default_rng(0)
    paths = [p for p in _leaves(metadata) if p and p[0] != "config"]  # config is checked by its schema
    paths += [p for p in _leaves(metadata) if p and p[0] == "config" and rng.random() < 0.2]
    refused = 0
    for k, path in enumerate(paths):
        variants = [None] + [replacements[i] for i in rng.choice(len(replacements), 3, replace=False)]
        for j, value in enumerate(variants):
            damaged = copy.deepcopy(metadata)
            (_delete(list(path)) if j == 0 else _set(list(path), value))(damaged)
            file = _write(tmp_path, f"fuzz{k}_{j}", _with_metadata(arrays, json.dumps(damaged)))
            try:
                Policy.load(file)
            except PolicyError as error:
                assert file in str(error)
                refused += 1
    assert refused > len(paths)  # most damage is refused (informative keys such as "run" may change)
