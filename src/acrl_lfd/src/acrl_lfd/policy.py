"""Learned policies on disk: a ``.npz`` of plain arrays with the JSON metadata needed to use them.

The file holds, per learned joint, the critic and actor weights (``<joint>/w``, ``<joint>/u_mu``,
``<joint>/u_sigma``) and one ``metadata`` string: JSON with the preset (tile coder and learner settings,
including the hash seed), the state normalization, the plant, the training data and the code version.
It is read with ``np.load(allow_pickle=False)``: no pickled objects, so loading a file cannot run code.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from functools import lru_cache
from typing import Any, Mapping

import numpy as np

from acrl_lfd.learners import ACRL
from acrl_lfd.tiles import TileCoder

FORMAT = "acrl_lfd.policy/1"
_WEIGHTS = ("w", "u_mu", "u_sigma")


class PolicyError(ValueError):
    """A file that is not a usable policy; the message says why."""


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
    """One learner per joint plus the tile coder and normalization they were trained with."""

    def __init__(self, metadata: Mapping[str, Any], coder: TileCoder, learners: Mapping[str, ACRL]) -> None:
        self.metadata = dict(metadata)
        self.coder = coder
        self.learners = dict(learners)

    @property
    def joints(self) -> list[str]:
        return list(self.metadata["joints"])

    def save(self, path: str) -> None:
        """Write the policy (atomically: a crash never leaves a half-written file at ``path``)."""
        arrays: dict[str, np.ndarray] = {}
        learner_configs = {}
        for joint in self.joints:
            learner = self.learners[joint]
            for key, value in learner.state_dict().items():
                arrays[f"{joint}/{key}"] = value
            learner_configs[joint] = learner.config()
        metadata = dict(self.metadata, format=FORMAT, tiles=self.coder.config(), learners=learner_configs)
        arrays["metadata"] = np.array(json.dumps(metadata, sort_keys=True))
        directory = os.path.dirname(os.path.abspath(path))
        os.makedirs(directory, exist_ok=True)
        handle, partial = tempfile.mkstemp(suffix=".npz", dir=directory)
        os.close(handle)
        try:
            np.savez_compressed(partial, **arrays)
            os.replace(partial, path)
        finally:
            if os.path.exists(partial):
                os.remove(partial)

    @classmethod
    def load(cls, path: str, seed: int = 0) -> Policy:
        """Read a policy file; ``seed`` seeds the learners' action noise (for sampled actions)."""
        try:
            with np.load(path, allow_pickle=False) as data:
                arrays = {key: data[key] for key in data.files}
        except (OSError, ValueError) as error:
            raise PolicyError(f"{path} is not a readable policy file: {error}") from error
        if "metadata" not in arrays:
            raise PolicyError(f"{path} has no metadata: not an acrl_lfd policy")
        try:
            metadata = json.loads(str(arrays["metadata"]))
        except ValueError as error:
            raise PolicyError(f"{path}: metadata is not JSON: {error}") from error
        if metadata.get("format") != FORMAT:
            raise PolicyError("{}: format {!r}, expected {!r}".format(path, metadata.get("format"), FORMAT))
        coder = TileCoder.from_config(metadata["tiles"])
        learners = {}
        for k, joint in enumerate(metadata["joints"]):
            missing = [key for key in _WEIGHTS if f"{joint}/{key}" not in arrays]
            if missing:
                raise PolicyError(f"{path}: joint {joint} lacks {missing}")
            weights = {key: arrays[f"{joint}/{key}"] for key in _WEIGHTS}
            learners[joint] = ACRL.from_arrays(metadata["learners"][joint], weights, seed=seed * 1000 + k)
        return cls(metadata, coder, learners)
