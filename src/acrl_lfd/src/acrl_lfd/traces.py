"""Sparse eligibility traces over an active set of features, for a group of independent linear learners.

With 1.2 million features a dense trace update costs milliseconds, yet only the features seen in the last few
dozen steps carry a trace that matters: an entry decays by ``gamma * lambda`` every step and is dropped once
all of its traces are below ``cutoff`` (RLPark's ``clearBelowThreshold``). The result equals dense traces
except that entries below the cutoff are zero.

How the work is kept small:

* The weights of the features in the set are mirrored into compact arrays next to their traces, so the
  per-step ``w += alpha delta e`` runs over contiguous memory of the set's size (one BLAS axpy per weight
  vector); the full weight arrays are only read when a feature enters the set and written when it leaves
  (or on :meth:`sync`).
* All traces share one scale factor: decaying them is one multiplication of a float, and stored values are
  brought back to unit scale before the factor underflows.
* Learners (one per joint, or one per prediction) are stacked, each with its own segment of the compact
  arrays, so one numpy call serves all of them.
* Entries below the cutoff are removed every ``cull_interval`` steps (they are then a little smaller still).
* Fancy indexing is done on flat 1-D views (several times faster than on 2-D arrays in numpy 1.x).

A repeated index within one feature vector (a hash collision) counts as a feature of value 2: sums over the
positions count it twice, and trace additions are applied once per occurrence.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import blas

# Stored traces are rescaled to their true values when the shared decay factor falls below this.
_RESCALE_BELOW = 1e-120

_axpy = blas.daxpy


def repeat_chain(positions: np.ndarray, marks: np.ndarray) -> list:
    """Element indices of ``positions`` that a fancy ``a[positions] += v`` leaves out, level by level.

    Numpy applies one occurrence per repeated index (the last); the first list entry holds the others, the
    next the ones that list still repeats, and so on. Empty when no index repeats. ``marks`` is scratch
    space indexable by every position.
    """
    chain = []
    sel = np.arange(positions.size)
    p = positions
    while sel.size > 1:
        marks[p] = sel
        lost = sel[marks[p] != sel]
        if lost.size == 0:
            break
        chain.append(lost)
        sel = lost
        p = positions[sel]
    return chain


class ActiveTraces:
    """Weights and sparse traces of ``learners`` independent learners over ``num_features`` each.

    Row ``r`` of the weights pairs with row ``r`` of the traces (critic w / e_v, mean u_mu / e_mu, ...).
    A feature ``i`` of learner ``j`` has the global id ``j * num_features + i``; its entry in the set has a
    flat position ``j * capacity + slot``.

    Args:
        rows: weight vectors (and traces) per learner.
        learners: number of independent learners.
        num_features: length of each weight vector.
        cutoff: an entry leaves the set when its traces (as a vector over the rows) are below this in norm, so
            when every one of them is below it.
        cull_interval: remove such entries every this many steps.
        repeats: whether a feature vector can repeat an index (hashed tile coders).
        capacity: initial entries per learner (the compact arrays grow by doubling).
    """

    def __init__(
        self,
        rows: int,
        learners: int,
        num_features: int,
        cutoff: float,
        cull_interval: int = 8,
        repeats: bool = True,
        capacity: int = 512,
    ) -> None:
        if not cutoff > 0.0:
            raise ValueError("the trace cutoff must be > 0")
        if int(cull_interval) < 1:
            raise ValueError("cull_interval must be >= 1")
        self.rows, self.learners, self.num_features = int(rows), int(learners), int(num_features)
        self.cutoff = float(cutoff)
        self.cull_interval = int(cull_interval)
        self.repeats = bool(repeats)
        total = self.learners * self.num_features
        # feature-major, so the weights of one feature share a cache line: features enter and leave the set
        # at random places in this large array
        self.full = np.empty((total, self.rows))
        self.full.fill(0.0)  # touch every page now rather than fault them in one by one during learning
        self.pos = np.full(total, -1, dtype=np.intp)
        self.count = np.zeros(self.learners, dtype=np.intp)
        self.width = 0
        self.scale = 1.0
        self.steps = 0
        self.layout = 0  # changes whenever entries move: positions handed out before are then stale
        self.offsets = (np.arange(self.learners) * self.num_features).astype(np.intp)
        self._allocate(max(int(capacity), 16))

    def _allocate(self, capacity: int) -> None:
        r, j = self.rows, self.learners
        self.capacity = capacity
        self.ids = np.zeros((j, capacity), dtype=np.intp)
        self.ids_flat = self.ids.reshape(-1)
        # weights (rows 0..r-1) and traces (rows r..2r-1) side by side, so one gather reads both
        self.both = np.zeros((2 * r, j, capacity))
        self.w = self.both[:r]
        self.e = self.both[r:]
        self.both_flat = self.both.reshape(2 * r, -1)
        self.w_flat = self.both_flat[:r]
        self.e_flat = self.both_flat[r:]
        self._all = self.both.reshape(-1)
        stride = j * capacity
        self._w_rows = (np.arange(r) * stride).astype(np.intp)[:, None]
        self._w_cols = self._w_rows.T
        self._e_rows = self._w_rows + r * stride
        self._both_rows = (np.arange(2 * r) * stride).astype(np.intp)[:, None]
        self._marks = np.zeros(j * capacity, dtype=np.intp)
        self._base = (np.arange(j) * capacity).astype(np.intp)
        self._slots = np.arange(capacity)
        self._pairs = [(self.w[a, b], self.e[a, b]) for a in range(r) for b in range(j)]

    def _grow(self, needed: int) -> None:
        capacity = self.capacity
        while capacity < needed:
            capacity *= 2
        width = self.width
        ids, both = self.ids[:, :width].copy(), self.both[:, :, :width].copy()
        self._allocate(capacity)
        self.layout += 1
        self.ids[:, :width], self.both[:, :, :width] = ids, both
        valid = self._valid_flat()
        self.pos[self.ids_flat[valid]] = valid

    def _valid_flat(self) -> np.ndarray:
        mask = self._slots[None, : self.width] < self.count[:, None]
        j, k = np.nonzero(mask)
        return self._base[j] + k

    def _fetch(self, flat: np.ndarray, ids: np.ndarray) -> None:
        """Copy the full weights of ``ids`` into the compact entries at ``flat`` (both (n, rows) blocks)."""
        self._all[flat[:, None] + self._w_cols] = self.full[ids]

    def _store(self, ids: np.ndarray, flat: np.ndarray) -> None:
        """Write the compact weights at ``flat`` back to the full weights of ``ids``."""
        self.full[ids] = self._all[flat[:, None] + self._w_cols]

    # -- membership ---------------------------------------------------------------------------------------

    def insert(self, ids: np.ndarray) -> np.ndarray:
        """Make sure the global ``ids`` (grouped by learner) are in the set; return their flat positions.

        New entries get zero traces and their weights from the full arrays.
        """
        p = self.pos[ids]
        missing = p < 0
        if not missing.any():
            return p
        new = ids[missing]
        if self.repeats:  # keep one of each repeated id, in order (pos is overwritten below anyway)
            order = np.arange(new.size)
            self.pos[new] = order
            new = new[self.pos[new] == order]
        learner = new // self.num_features
        added = np.bincount(learner, minlength=self.learners)
        total = self.count + added
        top = int(total.max())
        grown = top > self.capacity
        if grown:
            self._grow(top)
        # learner j's new entries go to its slots count_j, count_j + 1, ...
        shift = self._base + total - np.cumsum(added)
        flat = shift[learner] + np.arange(new.size)
        self.ids_flat[flat] = new
        self._fetch(flat, new)
        self.pos[new] = flat
        self.count = total
        self.width = max(top, self.width)
        if self.repeats or grown:
            return self.pos[ids]
        p[missing] = flat
        return p

    def chain(self, positions: np.ndarray) -> list:
        """The :func:`repeat_chain` of flat positions (empty unless an index repeats)."""
        return repeat_chain(positions, self._marks) if self.repeats else []

    def read(self, ids: np.ndarray) -> np.ndarray:
        """Current weights (rows, len(ids)) of any global ids, in the set or not (no learning)."""
        values = self.full[ids].T
        p = self.pos[ids]
        inside = p >= 0
        if inside.any():
            values[:, inside] = self.w_flat.take(p[inside], axis=1)
        return values

    # -- per-step operations ------------------------------------------------------------------------------

    def sums(self, positions: np.ndarray, m: int, row: int | None = None) -> np.ndarray:
        """Per-learner weight sums at ``positions`` (``m`` per learner): (rows, learners), or one row."""
        if row is None:
            return self.w_flat.take(positions, axis=1).reshape(self.rows, self.learners, m).sum(axis=2)
        return self.w_flat[row].take(positions).reshape(self.learners, m).sum(axis=1)

    def both_sums(self, positions: np.ndarray, m: int) -> np.ndarray:
        """Per-learner sums at ``positions`` of the weights and the stored traces: (2 rows, learners).

        Rows ``rows..2 rows-1`` are in stored units: multiply by :attr:`scale` for the true traces.
        """
        return self.both_flat.take(positions, axis=1).reshape(2 * self.rows, self.learners, m).sum(axis=2)

    def trace_sums(self, positions: np.ndarray, m: int, row: int = 0) -> np.ndarray:
        """Per-learner sums of the (true) traces of one row at ``positions``."""
        return self.e_flat[row].take(positions).reshape(self.learners, m).sum(axis=1) * self.scale

    def decay(self, factor: float) -> None:
        """Multiply every trace by ``factor`` (a change of the shared scale)."""
        self.scale *= factor
        self.steps += 1
        if self.scale < _RESCALE_BELOW:
            self.e[:, :, : self.width] *= self.scale
            self.scale = 1.0

    def add_traces(self, positions: np.ndarray, amounts: np.ndarray, m: int, chain: list) -> None:
        """Add ``amounts`` (rows, learners) to the traces at ``positions`` (``m`` per learner).

        Every occurrence of a repeated position counts.
        """
        stored = np.repeat(amounts * (1.0 / self.scale), m, axis=1)
        where = positions + self._e_rows
        self._all[where] += stored
        for lost in chain:
            self._all[where[:, lost]] += stored[:, lost]

    def add_weights(self, row: int, positions: np.ndarray, amounts: np.ndarray, chain: list) -> None:
        """Add ``amounts`` (len(positions),) to one weight row at ``positions``, every occurrence counted."""
        w = self.w_flat[row]
        w[positions] += amounts
        for lost in chain:
            w[positions[lost]] += amounts[lost]

    def step_weights(self, coefficients: np.ndarray) -> np.ndarray:
        """``w[r, j] += coefficients[r, j] * e[r, j]`` over the set, for every row and learner.

        Returns the coefficients times :attr:`scale` (what multiplies the stored traces), a new array.
        """
        counts = self.count.tolist() * self.rows
        scaled = coefficients * self.scale
        for (w, e), k, a in zip(self._pairs, counts, scaled.ravel().tolist()):
            if k:
                _axpy(e[:k], w[:k], a=a)
        return scaled

    def due(self) -> bool:
        """True on the steps when entries below the cutoff are to be removed."""
        return self.steps % self.cull_interval == 0

    def cull(self) -> int:
        """Remove the entries whose traces are all below the cutoff; return how many were removed."""
        width = self.width
        if width == 0:
            return 0
        # keep an entry while the norm of its traces reaches the cutoff: every entry with a trace at or above
        # the cutoff stays, and an entry goes only when all of its traces are below it
        e = self.e[:, :, :width]
        threshold = self.cutoff / self.scale
        keep = np.einsum("rjk,rjk->jk", e, e) >= threshold * threshold
        valid = self._slots[None, :width] < self.count[:, None]
        gone_j, gone_k = np.nonzero(valid & ~keep)
        if gone_j.size == 0:
            return 0
        gone = self._base[gone_j] + gone_k
        gone_ids = self.ids_flat[gone]
        self._store(gone_ids, gone)
        self.pos[gone_ids] = -1
        self._all[gone + self._e_rows] = 0.0
        # fill the holes below each learner's new count with its entries above it (swap-remove): only as
        # many entries move as were removed
        count = keep.sum(axis=1)
        below = self._slots[None, :width] < count[:, None]
        hole_j, hole_k = np.nonzero(valid & ~keep & below)
        if hole_j.size:
            self.layout += 1
            mover_j, mover_k = np.nonzero(keep & ~below)
            src = self._base[mover_j] + mover_k
            dst = self._base[hole_j] + hole_k
            moving = self.ids_flat[src]
            self.ids_flat[dst] = moving
            values = self._all[src + self._both_rows]
            self._all[src + self._e_rows] = 0.0
            self._all[dst + self._both_rows] = values
            self.pos[moving] = dst
        self.count = count.astype(np.intp)
        self.width = int(self.count.max())
        return int(gone.size)

    # -- whole-set operations -----------------------------------------------------------------------------

    def sync(self) -> None:
        """Write the compact weights back into the full arrays (the set is kept)."""
        valid = self._valid_flat()
        self._store(self.ids_flat[valid], valid)

    def clear(self) -> None:
        """Write the weights back and drop every entry (all traces become zero)."""
        valid = self._valid_flat()
        ids = self.ids_flat[valid]
        self._store(ids, valid)
        self.pos[ids] = -1
        self.e[:, :, : self.width] = 0.0
        self.count[:] = 0
        self.width = 0
        self.scale = 1.0

    @property
    def size(self) -> int:
        """Entries in the set, over all learners."""
        return int(self.count.sum())

    def dense_traces(self, learner: int = 0) -> np.ndarray:
        """One learner's true traces as dense arrays (rows, num_features), for tests and inspection."""
        out = np.zeros((self.rows, self.num_features))
        k = int(self.count[learner])
        ids = self.ids[learner, :k] - self.offsets[learner]
        out[:, ids] = self.e[:, learner, :k] * self.scale
        return out
