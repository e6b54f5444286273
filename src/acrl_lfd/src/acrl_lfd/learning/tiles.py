"""Tile coding of a few normalized signals into sparse binary features.

The construction is the bounded grid of RLPark's ``BoundedBigPartitionFactory``: every tiling has exactly
``R_i`` tiles along signal ``i``, inputs are normalized to [0, 1] and clamped, and the ``n`` tilings of a
level are displaced from one another by one "offset" ``o_i = 1 / (R_i n - n + 1)``. A tile is ``n`` offsets
wide, so ``R_i`` tiles span ``1 + (n - 1) o_i`` and every displaced tiling still covers [0, 1]. In integer
units of the offset, the tile coordinate of input ``x_i`` in tiling ``t`` is::

    q_i = floor(x_i (R_i n - n + 1))
    c_i = min((q_i + d_{t,i}) // n, R_i - 1)

with displacement ``d_{t,i} = t`` (uniform, RLPark) or ``d_{t,i} = t (2i + 1) mod n`` (the asymmetric
displacement of tiles3). The ``min`` only bites at ``x_i = 1`` in the last tiling.

A level (``n`` tilings at resolutions ``R``) has ``n * prod(R)`` tiles; a coder is one or more levels over the
same signals, repeated for each of the last ``history`` observations, plus one always-active bias feature.
Every tile has a unique integer id (level, lag and tiling act as integer tags), so the thesis's counts come
out exactly: 25 x (4^4 + 8^4) + 1 = 108,801 and 5 x 64 x (10*4*8*12) + 1 = 1,228,801.

Optionally the tile ids are hashed into a memory of ``memory_size`` slots with a fixed 64-bit integer mixing
function (splitmix64) and a seed: the indices are the same in every process, run and Python version, and do
not depend on the order in which tiles are visited. The bias feature is never hashed: it has its own slot
after the hashed memory.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

# Tables of hashed indices are precomputed when the unhashed space is at most this large (int64 entries);
# beyond it, indices are hashed on the fly.
_HASH_TABLE_LIMIT = 1 << 22

OFFSET_KINDS = ("uniform", "asymmetric")

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)


def hash_indices(ids: np.ndarray, memory_size: int, seed: int) -> np.ndarray:
    """Map tile ids to ``[0, memory_size)`` with the splitmix64 finalizer.

    Pure unsigned 64-bit arithmetic, so the result is identical across processes, machines, numpy and
    Python versions (unlike ``hash()``, which is salted per process for strings and collides -1 with -2).
    """
    z = np.asarray(ids).astype(np.uint64)
    with np.errstate(over="ignore"):
        z = z + _GOLDEN * np.uint64((int(seed) + 1) & 0xFFFFFFFFFFFFFFFF)
        z = (z ^ (z >> _S30)) * _MIX1
        z = (z ^ (z >> _S27)) * _MIX2
        z = z ^ (z >> _S31)
    return (z % np.uint64(memory_size)).astype(np.intp)


def tiles3_coordinates(num_tilings: int, floats: Sequence[float], ints: Sequence[int] = ()) -> np.ndarray:
    """Tile coordinates exactly as Sutton's tiles3 ``tiles()`` builds them before hashing.

    Row ``t`` is ``[t, (q_0 + t) // n, (q_1 + 3t) // n, ..., *ints]`` with ``q_i = floor(f_i n)``: the
    unbounded grid with one-unit tiles and the asymmetric (1, 3, 5, ...) displacement. Used to check the
    asymmetric option of :class:`TileCoder` against tiles3's documented behaviour.
    """
    n = int(num_tilings)
    q = np.floor(np.asarray(floats, dtype=float) * n).astype(np.int64)
    t = np.arange(n, dtype=np.int64)[:, None]
    odd = 2 * np.arange(q.size, dtype=np.int64)[None, :] + 1
    coords = (q[None, :] + t * odd) // n
    tags = np.broadcast_to(np.asarray(ints, dtype=np.int64), (n, len(ints)))
    return np.hstack([t, coords, tags])


def _displacements(num_tilings: int, num_signals: int, offsets: str) -> np.ndarray:
    t = np.arange(num_tilings)[:, None]
    if offsets == "uniform":
        return np.repeat(t, num_signals, axis=1)
    if offsets == "asymmetric":
        return (t * (2 * np.arange(num_signals)[None, :] + 1)) % num_tilings
    raise ValueError(f"offsets must be one of {OFFSET_KINDS}, not {offsets!r}")


class TileCoder:
    """Bounded-grid tile coder with tilings at several resolutions, history lags, hashing and a bias.

    Args:
        num_signals: number of normalized input signals ``d``.
        levels: one ``(num_tilings, resolution)`` pair per resolution level; ``resolution`` is an int
            (the same for every signal) or a sequence of ``d`` ints (tiles per signal).
        history: how many of the most recent observations are coded (each lag gets its own tiles).
        memory_size: number of hash slots, or ``None`` to use the tile ids unhashed.
        hash_seed: seed of the hash (part of a stored policy: other seeds give other indices).
        offsets: ``"uniform"`` (RLPark) or ``"asymmetric"`` (tiles3's 1, 3, 5, ... displacement).
        bias: add the always-active bias feature.
    """

    def __init__(
        self,
        num_signals: int,
        levels: Sequence[Sequence[Any]],
        history: int = 1,
        memory_size: int | None = None,
        hash_seed: int = 0,
        offsets: str = "uniform",
        bias: bool = True,
    ) -> None:
        d = int(num_signals)
        if d < 1:
            raise ValueError("num_signals must be >= 1")
        if int(history) < 1:
            raise ValueError("history must be >= 1")
        if not levels:
            raise ValueError("at least one (num_tilings, resolution) level is needed")
        if offsets not in OFFSET_KINDS:
            raise ValueError(f"offsets must be one of {OFFSET_KINDS}, not {offsets!r}")
        self.num_signals = d
        self.history = int(history)
        self.offsets = offsets
        self.bias = bool(bias)
        self.hash_seed = int(hash_seed)
        self.levels: list[tuple[int, tuple[int, ...]]] = []

        scale, disp, divisor, top, strides, base = [], [], [], [], [], []
        start = 0
        for level in levels:
            n, res = int(level[0]), level[1]
            r = np.broadcast_to(np.asarray(res, dtype=np.int64), (d,)).copy()
            if n < 1 or (r < 1).any():
                raise ValueError(f"bad level {level!r}: tilings and resolutions must be >= 1")
            self.levels.append((n, tuple(int(v) for v in r)))
            per_tiling = int(np.prod(r))
            scale.append(np.broadcast_to(r * n - n + 1, (n, d)))
            disp.append(_displacements(n, d, offsets))
            divisor.append(np.full((n, 1), n))
            top.append(np.broadcast_to(r - 1, (n, d)))
            stride = np.cumprod(np.concatenate([[1], r[:0:-1]]))[::-1]
            strides.append(np.broadcast_to(stride, (n, d)))
            base.append(start + per_tiling * np.arange(n))
            start += n * per_tiling
        self._scale = np.vstack(scale).astype(float)
        self._disp = np.vstack(disp).astype(float)
        self._disp_half = self._disp + 0.5
        self._inverse = 1.0 / np.vstack(divisor).astype(float)
        self._top = np.vstack(top).astype(float)
        self._strides = np.vstack(strides).astype(float)
        self._tiling_base = np.concatenate(base).astype(float)
        self.tiles_per_observation = start
        self.tilings_per_observation = int(self._scale.shape[0])
        self._lag_base = (np.arange(self.history) * start).astype(float)[:, None]
        self._base = self._tiling_base + self._lag_base
        self._tabulate()
        self.num_tiles = start * self.history
        self.num_features = self.num_tiles + (1 if self.bias else 0)
        self.num_active = self.tilings_per_observation * self.history + (1 if self.bias else 0)

        self.memory_size = None if memory_size is None else int(memory_size)
        if self.memory_size is not None and self.memory_size < 1:
            raise ValueError("memory_size must be >= 1 (or None for no hashing)")
        slots = self.num_tiles if self.memory_size is None else self.memory_size
        self.size = slots + (1 if self.bias else 0)
        self.bias_index = slots if self.bias else None
        self._table = None
        if self.memory_size is not None and self.num_tiles <= _HASH_TABLE_LIMIT:
            self._table = hash_indices(np.arange(self.num_tiles), self.memory_size, self.hash_seed)

    def _tabulate(self) -> None:
        """Tabulate each signal's share of the tile ids, per level, for every quantized input value.

        A tile id is ``base_t + sum_i c_i stride_i`` and ``c_i`` depends only on the level's quantized
        ``q_i`` (at most ``R_i n - n + 2`` values), so one row per (level, signal, q_i) holding
        ``c_i stride_i`` for every tiling (zero outside the level) turns coding into a gather and a sum:
        a handful of numpy calls per step instead of a dozen passes over (tilings, signals) arrays. The
        rows come from :meth:`_tile_coordinates`, the definition.
        """
        d = self.num_signals
        units = self._scale  # (tilings, d): q runs over 0 .. units (x = 1 gives units)
        grid = np.minimum(np.arange(int(units.max()) + 1, dtype=float)[:, None, None], units)
        coords = self._tile_coordinates(grid)  # (q, tilings, d)
        shares = coords * self._strides
        steps, starts, rows = [], [], []
        first = 0
        for n, _ in self.levels:
            level = slice(first, first + n)
            for i in range(d):
                top = int(units[first, i])
                row = np.zeros((top + 1, self.tilings_per_observation), dtype=np.intp)
                row[:, level] = shares[: top + 1, level, i]
                steps.append(top)
                starts.append(sum(r.shape[0] for r in rows))
                rows.append(row)
            first += n
        self._units = np.array(steps, dtype=float).reshape(len(self.levels), d)
        self._row_start = np.array(starts, dtype=np.intp)
        self._share = np.vstack(rows)
        self._base_ids = self._base.astype(np.intp)
        self._tiling_base_ids = self._tiling_base.astype(np.intp)

    def _fast_ids(self, obs: np.ndarray) -> np.ndarray:
        """Tile ids (..., tilings) of observations (..., d), through the tables of :meth:`_tabulate`."""
        q = obs[..., None, :] * self._units  # (..., levels, d)
        np.maximum(q, 0.0, out=q)  # clamping the input to [0, 1] clamps q to [0, units]
        np.minimum(q, self._units, out=q)
        keys = q.astype(np.intp).reshape(*obs.shape[:-1], -1)  # truncation = floor for q >= 0
        keys += self._row_start
        return np.add.reduce(self._share.take(keys, axis=0), axis=-2)

    @classmethod
    def from_config(cls, config: Mapping[str, Any]) -> TileCoder:
        """Build from a preset's ``tiles`` mapping (see ``config/learning.yaml``)."""
        known = {"num_signals", "levels", "history", "memory_size", "hash_seed", "offsets", "bias"}
        unknown = set(config) - known
        if unknown:
            raise ValueError(f"unknown tile coder keys: {sorted(unknown)}")
        levels = [(lv["tilings"], lv["resolution"]) for lv in config["levels"]]
        return cls(
            num_signals=config["num_signals"],
            levels=levels,
            history=config.get("history", 1),
            memory_size=config.get("memory_size"),
            hash_seed=config.get("hash_seed", 0),
            offsets=config.get("offsets", "uniform"),
            bias=config.get("bias", True),
        )

    def config(self) -> dict:
        """The JSON-compatible mapping that :meth:`from_config` turns back into an identical coder."""
        return {
            "num_signals": self.num_signals,
            "levels": [{"tilings": n, "resolution": list(r)} for n, r in self.levels],
            "history": self.history,
            "memory_size": self.memory_size,
            "hash_seed": self.hash_seed,
            "offsets": self.offsets,
            "bias": self.bias,
        }

    def _window(self, x: Any, batch: bool) -> np.ndarray:
        obs = np.asarray(x, dtype=float)
        batch_shape = obs.shape[:1] if batch else ()
        if self.history == 1 and obs.shape == (*batch_shape, self.num_signals):
            obs = obs[..., None, :]
        if obs.ndim != len(batch_shape) + 2 or obs.shape[-2:] != (self.history, self.num_signals):
            want = f"{self.history} observation(s) of {self.num_signals} signals"
            raise ValueError(f"expected {'a batch of ' if batch else ''}{want}, got shape {obs.shape}")
        return self._check(obs)

    @staticmethod
    def _check(obs: np.ndarray) -> np.ndarray:
        # Inputs are clamped to [0, 1] later, at the quantized level (the same tiles, fewer steps). A finite
        # sum means finite values (NaN and inf propagate); only an overflowing sum needs the full check.
        if not math.isfinite(np.add.reduce(obs, axis=None)) and not np.isfinite(obs).all():
            raise ValueError(f"non-finite input to the tile coder: {obs.tolist()}")
        return obs

    def _coords(self, obs: np.ndarray) -> np.ndarray:
        # Clamping q to >= 0 (and c to <= R - 1 in _tile_coordinates) gives the tiles of the input clamped
        # to [0, 1].
        q = obs[..., None, :] * self._scale
        np.floor(q, out=q)
        np.maximum(q, 0.0, out=q)
        return self._tile_coordinates(q)

    def _tile_coordinates(self, q: np.ndarray) -> np.ndarray:
        """c = min((q + d) // n, R - 1) of quantized inputs q (..., tilings, d) >= 0, in place."""
        # floor((q + d) / n) for integers q + d, as floor((q + d + 1/2) * (1/n)): the half keeps the product
        # clear of rounding at exact multiples of n, and multiplying is much cheaper than floor_divide.
        q += self._disp_half
        q *= self._inverse
        np.floor(q, out=q)
        return np.minimum(q, self._top, out=q)

    def coordinates(self, x: Any) -> np.ndarray:
        """Integer tile coordinates, shape (history, tilings per observation, signals); rows newest first."""
        return self._coords(self._window(x, False)).astype(np.int64)

    def _ids(self, obs: np.ndarray, lags: bool = True) -> np.ndarray:
        ids = self._fast_ids(obs)
        ids += self._base_ids if lags else self._tiling_base_ids
        return ids.reshape(*obs.shape[:-2], -1)

    def _finish(self, ids: np.ndarray) -> np.ndarray:
        if self.memory_size is not None:
            ids = (
                self._table[ids]
                if self._table is not None
                else hash_indices(ids, self.memory_size, self.hash_seed)
            )
        if not self.bias:
            return ids
        out = np.empty((*ids.shape[:-1], ids.shape[-1] + 1), dtype=np.intp)
        out[..., :-1] = ids
        out[..., -1] = self.bias_index
        return out

    def tile_ids(self, x: Any) -> np.ndarray:
        """Unhashed ids of the active tiles (no bias), shape (history * tilings per observation,)."""
        return self._ids(self._window(x, False))

    def _features(self, obs: np.ndarray) -> np.ndarray:
        return self._finish(self._ids(obs))

    def active(self, x: Any) -> np.ndarray:
        """Indices of the active features, shape (num_active,), each in ``[0, size)``.

        ``x`` is one observation of ``num_signals`` values in [0, 1] (clamped), or, with ``history > 1``, an
        array (history, num_signals) of the latest observations, newest first (see :class:`History`).
        Hash collisions can repeat an index; learners then treat that feature as having the value 2.
        """
        return self._features(self._window(x, False))

    def active_batch(self, x: Any) -> np.ndarray:
        """:meth:`active` of several inputs at once (one per learner): (batch, ...) -> (batch, num_active)."""
        return self._features(self._window(x, True))


class History:
    """The last ``k`` observations as a (k, d) window, newest first, for a coder with ``history = k``.

    Until ``k`` observations have been pushed, the oldest rows repeat the first observation, so the first
    feature vector of a recording is already complete. ``num_signals`` defaults to the first observation's.
    """

    def __init__(self, k: int, num_signals: int | None = None) -> None:
        if int(k) < 1:
            raise ValueError("k must be >= 1")
        self.k = int(k)
        self.num_signals = None if num_signals is None else int(num_signals)
        self._window = None if num_signals is None else np.zeros((self.k, self.num_signals))
        self._count = 0

    def reset(self) -> None:
        """Forget all observations (start of a new recording)."""
        self._count = 0

    def push(self, obs: Any) -> np.ndarray:
        """Add the newest observation and return the window (a view; copy it to keep it)."""
        o = np.asarray(obs, dtype=float)
        if self._window is None:
            if o.ndim != 1 or o.size == 0:
                raise ValueError(f"an observation is a 1-D array of signals, got shape {o.shape}")
            self.num_signals = o.size
            self._window = np.zeros((self.k, o.size))
        if o.shape != (self.num_signals,):
            raise ValueError(f"expected {self.num_signals} signals, got shape {o.shape}")
        if self._count == 0:
            self._window[:] = o
        else:
            self._window[1:] = self._window[:-1]
            self._window[0] = o
        self._count += 1
        return self._window

    @property
    def window(self) -> np.ndarray:
        """The current (k, d) window, newest first."""
        if self._window is None:
            raise RuntimeError("no observation has been pushed yet")
        return self._window


class HistoryCoder:
    """Feeds a coder with ``history = k`` one observation at a time, coding each observation only once.

    The tiles of the older lags are kept from when their observation was new, so a step costs one
    observation's coding whatever ``k`` is. ``push`` returns exactly ``coder.active`` of the window that
    :class:`History` would hold (the first observation fills every lag).

    Args:
        coder: the tile coder.
        batch: code this many independent streams at once (one per learner), or None for one stream.
    """

    def __init__(self, coder: TileCoder, batch: int | None = None) -> None:
        self.coder = coder
        self.batch = None if batch is None else int(batch)
        batch_shape = () if self.batch is None else (self.batch,)
        self._batch_shape = batch_shape
        self._ring = np.zeros((*batch_shape, coder.history, coder.tilings_per_observation), dtype=np.intp)
        self._lag_base = (np.arange(coder.history) * coder.tiles_per_observation).astype(np.intp)[:, None]
        self._count = 0

    def reset(self) -> None:
        """Forget all observations (start of a new recording)."""
        self._count = 0

    def push(self, obs: Any) -> np.ndarray:
        """Add the newest observation(s), (num_signals,) or (batch, num_signals); return the features."""
        c = self.coder
        o = np.asarray(obs, dtype=float)
        want = (*self._batch_shape, c.num_signals)
        if o.shape != want:
            raise ValueError(f"expected observations of shape {want}, got {o.shape}")
        newest = c._ids(c._check(o)[..., None, :], lags=False)
        ring = self._ring
        if self._count == 0:
            ring[...] = newest[..., None, :]
        else:
            ring[..., 1:, :] = ring[..., :-1, :]
            ring[..., 0, :] = newest
        self._count += 1
        ids = ring + self._lag_base
        return c._finish(ids.reshape(*self._batch_shape, -1))
