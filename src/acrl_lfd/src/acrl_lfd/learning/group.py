"""What every learner shares: parameter checks, feature checks, and the base of the fast learner groups.

Features are arrays of active indices (from :class:`~acrl_lfd.learning.tiles.TileCoder`); a repeated
index (a hash collision) is a feature of value 2. Step sizes are passed as they are used; the
``from_config`` constructors divide a preset's numerators by the number of active features ``m``, so that
one update moves a prediction by about ``alpha * delta``.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.learning.traces import ActiveTraces

# Defaults for presets that do not say.
DEFAULT_TRACE_CUTOFF = 1e-6
DEFAULT_CULL_INTERVAL = 8
DEFAULT_SIGMA_MAX = 1e3


def positive(name: str, value: float) -> float:
    """``value`` as a float > 0, or a ValueError naming the parameter."""
    v = float(value)
    if not v > 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return v


def unit_interval(name: str, value: float) -> float:
    """``value`` as a float in [0, 1], or a ValueError naming the parameter."""
    v = float(value)
    if not 0.0 <= v <= 1.0:
        raise ValueError(f"{name} must be in [0, 1], got {value!r}")
    return v


def checked_interval(value: int) -> int:
    """How often traces are culled, as an int >= 1."""
    v = int(value)
    if v < 1:
        raise ValueError("cull_interval must be >= 1")
    return v


def finite_vector(name: str, values: Any, n: int) -> np.ndarray:
    """``values`` as ``n`` finite floats, or a ValueError naming what they are."""
    v = np.array(values, dtype=float, ndmin=1)
    if v.shape != (n,):
        v = v.reshape(-1)
        if v.size != n:
            raise ValueError(f"expected {n} {name} value(s), got {v.size}")
    if not math.isfinite(v.sum()) and not np.isfinite(v).all():
        raise ValueError(f"{name} must be finite, got {v.tolist()}")
    return v


def finite_scalar(name: str, value: Any) -> float:
    """``value`` as a finite float, or a ValueError naming what it is."""
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return v


def active_features(x: Any, num_features: int) -> np.ndarray:
    """``x`` checked as a non-empty 1-D integer array of active indices in [0, num_features)."""
    ids = np.asarray(x)
    if ids.ndim != 1 or ids.size == 0 or ids.dtype.kind not in "iu":
        raise ValueError("features must be a non-empty integer array of active indices, shape (m,)")
    if ids.min() < 0 or ids.max() >= num_features:
        raise ValueError(f"feature index out of range [0, {num_features})")
    return ids


def weight_vector(arrays: Mapping[str, Any], key: str, num_features: int) -> np.ndarray:
    """A stored weight vector, checked for its shape and for non-finite values."""
    a = np.array(arrays[key], dtype=float)
    if a.shape != (num_features,):
        raise ValueError(f"{key} has shape {a.shape}, expected ({num_features},)")
    if not np.isfinite(a).all():
        raise ValueError(f"{key} contains non-finite values")
    return a


def lambda_renamed(config: Mapping[str, Any]) -> dict:
    """A stored ``config()`` mapping as constructor arguments (``lambda`` is ``lambda_`` in Python)."""
    out = dict(config)
    out["lambda_"] = out.pop("lambda")
    return out


def preset_section(config: Mapping[str, Any], section: str, required: tuple, optional: tuple) -> Mapping:
    """A preset's ``acrl`` or ``td`` mapping, checked for missing and unknown keys."""
    missing = [k for k in required if k not in config]
    unknown = sorted(set(config) - set(required) - set(optional))
    if missing or unknown:
        raise ValueError(f"the {section!r} preset section lacks {missing} / has unknown keys {unknown}")
    return config


class BlockNoise:
    """Standard normal draws for learners split into equal blocks, one generator per block.

    The blocks are the seeds of a batch of independent runs: each block draws exactly what one generator
    with its seed draws for that many learners alone, so a batch's run equals the run alone. One seed (or
    None, for fresh entropy) makes one block of every learner.
    """

    def __init__(self, seed: int | Sequence[int] | None, learners: int) -> None:
        seeds = [seed] if seed is None or isinstance(seed, (int, np.integer)) else list(seed)
        if not seeds or learners % len(seeds):
            raise ValueError(f"{len(seeds)} seed(s) do not split {learners} learners into equal blocks")
        self._rngs = [np.random.default_rng(s) for s in seeds]
        self.block = learners // len(seeds)
        self._values = np.zeros(learners)
        k = self.block
        self._blocks = [self._values[b * k : (b + 1) * k] for b in range(len(seeds))]

    def draw(self) -> np.ndarray:
        """One draw per learner (the noise's own array, overwritten by the next draw)."""
        for rng, block in zip(self._rngs, self._blocks):
            rng.standard_normal(out=block)
        return self._values


class ArrayCopy:
    """A read-only attribute that gives a copy of a private array, so that what a caller does with a
    read-out cannot change the learners."""

    def __init__(self, private: str, doc: str) -> None:
        self.private, self.__doc__ = private, doc

    def __get__(self, obj: Any, owner: Any = None) -> Any:
        return self if obj is None else getattr(obj, self.private).copy()


class LearnerGroup:
    """The base of the fast groups: feature checking, the shared trace store, read-outs of any features.

    Learner ``j``'s feature ``i`` has the global id ``j * num_features + i`` in the store, so one numpy
    call serves every learner.
    """

    ROWS = 1
    TRACES: type = ActiveTraces  # the trace store

    def __init__(
        self, learners: int, num_features: int, trace_cutoff: float, cull_interval: int, repeats: bool
    ) -> None:
        self.learners = int(learners)
        if self.learners < 1:
            raise ValueError("learners must be >= 1")
        self.num_features = int(num_features)
        if self.num_features < 1:
            raise ValueError("num_features must be >= 1")
        self.trace_cutoff = positive("trace_cutoff", trace_cutoff)
        self.cull_interval = checked_interval(cull_interval)
        self.repeats = bool(repeats)
        self._traces = self.TRACES(
            self.ROWS, self.learners, self.num_features, self.trace_cutoff, self.cull_interval, self.repeats
        )
        self._column_offsets = self._traces.offsets[:, None]
        self._g: np.ndarray | None = None
        self._p = np.zeros(0, dtype=np.intp)
        self._m = 0
        self._chain: list = []
        self._layout = -1
        self._value = np.zeros(self.learners)  # w . x of the current state
        self._delta = np.zeros(self.learners)  # the last update's TD errors

    def _global(self, x: Any) -> tuple[np.ndarray, int]:
        ids = np.asarray(x)
        if ids.ndim == 1 and self.learners == 1:
            ids = ids[None, :]
        if ids.ndim != 2 or ids.shape[0] != self.learners or ids.shape[1] == 0 or ids.dtype.kind not in "iu":
            raise ValueError(
                f"features must be a non-empty integer array of active indices, shape ({self.learners}, m)"
            )
        # one reduction checks both ends: as unsigned integers, negative indices are huge
        unsigned = ids.view(np.uint64) if ids.dtype == np.int64 else ids.astype(np.int64).view(np.uint64)
        if np.maximum.reduce(unsigned, axis=None) >= self.num_features:
            raise ValueError(f"feature index out of range [0, {self.num_features})")
        return (ids + self._column_offsets).reshape(-1), int(ids.shape[1])

    def _begin(self, x: Any) -> None:
        s = self._traces
        g, m = self._global(x)
        s.clear()
        self._g, self._m = g, m
        self._chain = s.chain(g)
        self._p = s.insert(g, self._chain)
        self._layout = s.layout

    def _advance(self, g_next: np.ndarray) -> tuple[np.ndarray, list]:
        """Cull if due, bring the next state's ids in; returns their positions and repeat chain (and
        refreshes the current state's positions)."""
        s = self._traces
        if s.due():
            s.cull()
        chain = s.chain(g_next)
        p_next = s.insert(g_next, chain)
        if s.layout != self._layout:
            self._p = s.pos[self._g]
            self._layout = s.layout
        return p_next, chain

    def _read(self, x: Any) -> np.ndarray:
        g, m = self._global(x)
        return self._traces.read(g).reshape(self.ROWS, self.learners, m).sum(axis=2)

    def predict(self, x: Any) -> np.ndarray:
        """The (critics') value estimates w . x of any features (learners, m), no learning."""
        return self._read(x)[0]

    value = ArrayCopy("_value", "The value estimates w . x of the current state, after the last update.")
    td_error = ArrayCopy("_delta", "The TD errors of the last update.")

    @property
    def num_traced(self) -> int:
        """How many features carry a trace, over all learners."""
        return self._traces.size

    def _weights(self) -> np.ndarray:
        self._traces.sync()
        return self._traces.full.T.reshape(self.ROWS, self.learners, self.num_features)

    def _load(self, arrays: Mapping[str, np.ndarray], keys: tuple) -> None:
        full = self._traces.full
        for row, key in enumerate(keys):
            a = np.asarray(arrays[key], dtype=float)
            if a.ndim == 1 and self.learners == 1:
                a = a[None, :]
            if a.shape != (self.learners, self.num_features):
                raise ValueError(
                    f"{key} has shape {a.shape}, expected ({self.learners}, {self.num_features})"
                )
            if not np.isfinite(a).all():
                raise ValueError(f"{key} contains non-finite values")
            full[:, row] = a.reshape(-1)
