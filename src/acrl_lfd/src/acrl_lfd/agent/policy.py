"""Learned policies on disk: a ``.npz`` of plain arrays with the JSON metadata needed to use them.

The file holds, per learned joint, the critic and actor weights (``<joint>/w``, ``<joint>/u_mu``,
``<joint>/u_sigma``) and one ``metadata`` string: JSON with the preset (tile coder and learner settings,
including the hash seed), the state normalization, the EMG smoothing, the plant, the training data and
the code version. It is read with ``np.load(allow_pickle=False)``: no pickled objects, so loading a file
cannot run code. Everything in it is checked before it is used (:data:`METADATA_SCHEMA` and the weights'
shapes and values), so a damaged or foreign file is refused with a message naming the file and each
problem, never half-used.
"""

from __future__ import annotations

import json
import os
import re
import zipfile
from functools import lru_cache
from typing import Any, Iterator, Mapping

import numpy as np

from acrl_lfd.learning.acrl_group import ACRLGroup
from acrl_lfd.learning.tiles import TileCoder
from acrl_lfd.schemas import LFD_RULES, LFD_SCHEMA, TILES_SCHEMA
from bento_common.files import atomic_output, not_an_npz_archive
from bento_common.validation import (
    FLAG,
    FRACTION,
    NAME,
    NON_NEGATIVE,
    POSITIVE,
    POSITIVE_INT,
    RANGE,
    Problem,
    section,
    validate,
)

FORMAT = "acrl_lfd.policy/3"
#: Format 2 stored the learners' step sizes (already divided by m) under the presets' names for the
#: numerators; it is read with them renamed.
_FORMAT_2 = "acrl_lfd.policy/2"
_FORMAT_2_STEP_SIZES = {"alpha_v": "step_v", "alpha_mu": "step_mu", "alpha_sigma": "step_sigma"}
_WEIGHTS = ("w", "u_mu", "u_sigma")
_STATE_SIGNALS = ("emg_differential", "elbow_angle", "elbow_velocity")

_LEARNERS_SCHEMA = section({
    "learners": POSITIVE_INT,
    "num_features": POSITIVE_INT,
    "step_v": POSITIVE,
    "step_mu": POSITIVE,
    "step_sigma": POSITIVE,
    "gamma": FRACTION,
    "lambda": FRACTION,
    "sigma_c": POSITIVE,
    "sigma_min": POSITIVE,
    "sigma_max": POSITIVE,
    "trace_cutoff": POSITIVE,
    "cull_interval": POSITIVE_INT,
    "repeats": FLAG,
    "seed": {"type": ["integer", "null"]},
})

#: What the metadata of a policy file holds (other keys, such as the run and the training bags, are
#: informative and not checked).
METADATA_SCHEMA = {
    "type": "object",
    "required": ["format", "joints", "preset", "tiles", "learners", "normalization", "joint_limits",
                 "emg", "config"],
    "properties": {
        "format": {"type": "string"},
        "joints": {"type": "array", "items": NAME, "minItems": 1, "uniqueItems": True},
        "preset": NAME,
        "tiles": TILES_SCHEMA,
        "learners": _LEARNERS_SCHEMA,
        "normalization": {"type": "object", "additionalProperties": RANGE},
        "joint_limits": {"type": "object", "additionalProperties": RANGE},
        "emg": section({
            "biceps_sensors": {"type": "array", "items": POSITIVE_INT, "minItems": 1},
            "triceps_sensors": {"type": "array", "items": POSITIVE_INT, "minItems": 1},
            "filter": {"type": "object", "required": ["type"]},
        }),
        "config": LFD_SCHEMA,
        "final_test_error": {"anyOf": [{"type": "null"}, {"type": "array", "items": NON_NEGATIVE}],
                             "message": "must be null or a list of errors, got {value!r}"},
    },
}


def _per_joint(metadata: Any) -> Iterator[Problem]:
    """Every joint has its learner, its normalization and its limits; the state signals are normalized."""
    if not isinstance(metadata, dict) or not isinstance(metadata.get("joints"), list):
        return
    joints = [j for j in metadata["joints"] if isinstance(j, str)]
    learners = metadata.get("learners")
    if isinstance(learners, dict) and isinstance(learners.get("learners"), int) \
            and learners["learners"] != len(joints):
        yield Problem(("learners", "learners"),
                      f"{learners['learners']} learners for {len(metadata['joints'])} joints")
    for key, needed in (("normalization", [*_STATE_SIGNALS, *joints]), ("joint_limits", joints)):
        table = metadata.get(key)
        if isinstance(table, dict):
            missing = [str(n) for n in needed if n not in table]
            if missing:
                yield Problem((key,), f"lacks {', '.join(missing)}")
    errors = metadata.get("final_test_error")
    if isinstance(errors, list) and len(errors) != len(metadata["joints"]):
        yield Problem(("final_test_error",),
                      f"has {len(errors)} entries for {len(metadata['joints'])} joints")


def _config_rules(metadata: Any) -> Iterator[Problem]:
    config = metadata.get("config") if isinstance(metadata, dict) else None
    if isinstance(config, dict):
        for rule in LFD_RULES:
            for problem in rule(config):
                yield Problem(("config", *problem.path), problem.message)


class PolicyError(ValueError):
    """A file that is not a usable policy; the message names the file and says why."""

    def __init__(self, path: str, problems: Any) -> None:
        self.path = path
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        if len(self.problems) == 1:
            message = f"{path}: {self.problems[0]}"
        else:
            message = f"{path} is not a usable policy:\n  " + "\n  ".join(self.problems)
        super().__init__(message)


@lru_cache(maxsize=None)
def code_version() -> str:
    """The acrl_lfd package version (package.xml)."""
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    candidates = [os.path.join(here, "package.xml")]
    try:
        import rospkg

        candidates.append(os.path.join(rospkg.RosPack().get_path("acrl_lfd"), "package.xml"))
    except Exception:  # rospkg missing, or the package is not on ROS_PACKAGE_PATH
        pass
    for path in candidates:
        if os.path.isfile(path):
            with open(path) as stream:
                match = re.search(r"<version>\s*([^<\s]+)\s*</version>", stream.read())
            if match:
                return match.group(1)
    return "unknown"


class Policy:
    """The learners of every learned joint plus the tile coder and normalization they were trained with."""

    def __init__(self, metadata: Mapping[str, Any], coder: TileCoder, learners: ACRLGroup) -> None:
        self.metadata = dict(metadata)
        self.coder = coder
        self.learners = learners
        if learners.learners != len(self.joints):
            raise ValueError(f"{learners.learners} learners for {len(self.joints)} joints")

    @property
    def joints(self) -> list[str]:
        return list(self.metadata["joints"])

    def save(self, path: str) -> None:
        """Write the policy (atomically: a crash never leaves a half-written file at ``path``)."""
        arrays: dict[str, np.ndarray] = {}
        for key, value in self.learners.state_dict().items():
            for j, joint in enumerate(self.joints):
                arrays[f"{joint}/{key}"] = value[j]
        metadata = dict(
            self.metadata, format=FORMAT, tiles=self.coder.config(), learners=self.learners.config()
        )
        arrays["metadata"] = np.array(json.dumps(metadata, sort_keys=True))
        # Written to an open file: np.savez would append .npz to the temporary name.
        with atomic_output(path, suffix=".npz") as partial, open(partial, "wb") as stream:
            np.savez_compressed(stream, **arrays)

    @classmethod
    def load(cls, path: str, seed: int = 0) -> Policy:
        """Read and check a policy file; ``seed`` seeds the learners' action noise (for sampled actions)."""
        arrays = _read_arrays(path)
        metadata = _read_metadata(path, arrays)
        coder, weights = _checked_contents(path, metadata, arrays)
        try:
            learners = ACRLGroup.from_arrays(metadata["learners"], weights, seed=seed)
        except (TypeError, ValueError) as error:
            raise PolicyError(path, f"the learner settings do not fit the weights: {error}") from error
        return cls(metadata, coder, learners)


def _read_arrays(path: str) -> dict[str, np.ndarray]:
    problem = not_an_npz_archive(path)  # before np.load, which calls other bytes "pickled data"
    if problem:
        raise PolicyError(path, f"not a policy file: {problem}")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {key: data[key] for key in data.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as error:
        raise PolicyError(path, f"not a readable policy file: {error}") from error
    except (AttributeError, TypeError) as error:  # np.load gave a plain array (.npy), not an archive
        raise PolicyError(path, "not a readable policy file: an array, not an .npz archive") from error


def _read_metadata(path: str, arrays: Mapping[str, np.ndarray]) -> dict[str, Any]:
    if "metadata" not in arrays:
        raise PolicyError(path, "has no metadata: not an acrl_lfd policy")
    raw = arrays["metadata"]
    if raw.shape != () or raw.dtype.kind != "U":
        raise PolicyError(
            path, f"metadata must be one JSON string, got a {raw.dtype} array of shape {raw.shape}"
        )
    try:
        metadata = json.loads(str(raw))
    except ValueError as error:
        raise PolicyError(path, f"metadata is not JSON: {error}") from error
    if not isinstance(metadata, dict):
        raise PolicyError(path, f"metadata must be a JSON object, got {type(metadata).__name__}")
    if metadata.get("format") == _FORMAT_2:
        metadata = _from_format_2(metadata)
    if metadata.get("format") != FORMAT:
        raise PolicyError(
            path, f"format {metadata.get('format')!r} is not supported (this version reads {FORMAT!r})"
        )
    problems = validate(metadata, METADATA_SCHEMA, [_per_joint, _config_rules])
    if problems:
        raise PolicyError(path, ["metadata." + p for p in problems])
    return metadata


def _from_format_2(metadata: dict[str, Any]) -> dict[str, Any]:
    """A format-2 file's metadata as this format's: only the learners' step sizes were named otherwise."""
    learners = metadata.get("learners")
    if isinstance(learners, dict):
        learners = {_FORMAT_2_STEP_SIZES.get(key, key): value for key, value in learners.items()}
    return dict(metadata, format=FORMAT, learners=learners)


def _checked_contents(
    path: str, metadata: Mapping[str, Any], arrays: Mapping[str, np.ndarray]
) -> tuple[TileCoder, dict[str, np.ndarray]]:
    """The tile coder and the stacked weights, once every array is there with the right shape."""
    try:
        coder = TileCoder.from_config(metadata["tiles"])
    except (TypeError, ValueError) as error:
        raise PolicyError(path, f"metadata.tiles: {error}") from error
    n = int(metadata["learners"]["num_features"])
    problems = []
    if coder.size != n:
        problems.append(f"metadata.learners.num_features: {n}, but the tile coder has {coder.size} features")
    for joint in metadata["joints"]:
        for key in _WEIGHTS:
            name = f"{joint}/{key}"
            a = arrays.get(name)
            if a is None:
                problems.append(f"{name}: missing")
            elif a.dtype.kind != "f" or a.shape != (n,):
                problems.append(f"{name}: must be {n} floats, got a {a.dtype} array of shape {a.shape}")
            elif not np.isfinite(a).all():
                problems.append(f"{name}: {int((~np.isfinite(a)).sum())} non-finite values")
    if problems:
        raise PolicyError(path, problems)
    weights = {key: np.stack([arrays[f"{j}/{key}"] for j in metadata["joints"]]) for key in _WEIGHTS}
    return coder, weights
