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
from functools import lru_cache
from typing import Any, Mapping

import numpy as np

from acrl_lfd.files import atomic_output
from acrl_lfd.learners import ACRLGroup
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
    """The learners of every learned joint plus the tile coder and normalization they were trained with."""

    def __init__(self, metadata: Mapping[str, Any], coder: TileCoder, learners: ACRLGroup) -> None:
        self.metadata = dict(metadata)
        self.coder = coder
        self.learners = learners
        if learners.learners != len(self.joints):
            raise PolicyError(f"{learners.learners} learners for {len(self.joints)} joints")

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
            raise PolicyError(f"{path}: format {metadata.get('format')!r}, expected {FORMAT!r}")
        coder = TileCoder.from_config(metadata["tiles"])
        weights = {}
        for key in _WEIGHTS:
            missing = [j for j in metadata["joints"] if f"{j}/{key}" not in arrays]
            if missing:
                raise PolicyError(f"{path}: joints {missing} lack {key}")
            weights[key] = np.stack([arrays[f"{j}/{key}"] for j in metadata["joints"]])
        try:
            learners = ACRLGroup.from_arrays(metadata["learners"], weights, seed=seed)
        except (KeyError, TypeError, ValueError) as error:
            raise PolicyError(f"{path}: learner settings do not fit the weights: {error}") from error
        return cls(metadata, coder, learners)
