"""Sparse eligibility traces: the plain form of one learner, and the fast form of a group of learners.

:class:`SparseTraces` is what the single-joint learners (:class:`~acrl_lfd.learning.acrl.ACRL`,
:class:`~acrl_lfd.learning.td.TDLambda`) use: the traced features and their trace values, decayed,
added to and culled in plain numpy, next to dense weight vectors. :class:`ActiveTraces` is the same
bookkeeping tuned for :class:`~acrl_lfd.learning.acrl_group.ACRLGroup` and its TD sibling, which update
several learners in the same numpy calls; the tests check the two against each other.

With 1.2 million features a dense trace update costs milliseconds, yet only the features seen in the last few
dozen steps carry a trace that matters: an entry decays by ``gamma * lambda`` every step and is dropped once
all of its traces are below ``cutoff`` (RLPark's ``clearBelowThreshold``). The result equals dense traces
except that entries below the cutoff are zero.

How the work is kept small:

* The weights of the features in the set are mirrored into compact arrays next to their traces, so the
  per-step ``w += alpha delta e`` runs over contiguous memory of the set's size; the full weight arrays are
  only read when a feature enters the set and written when it leaves (or on :meth:`sync`).
* All traces share one scale factor: decaying them is one multiplication of a float, and stored values are
  brought back to unit scale before the factor underflows.
* Learners (one per joint, or one per prediction) share one set, each entry tagged with its learner, so one
  numpy call serves all of them: a feature entering the set is appended, and the weight step multiplies
  each entry's traces by its own learner's coefficient.
* Entries below the cutoff are removed every ``cull_interval`` steps (they are then a little smaller still).
* Fancy indexing is done on flat 1-D views (several times faster than on 2-D arrays in numpy 1.x).

A repeated index within one feature vector (a hash collision) counts as a feature of value 2: sums over the
positions count it twice, and trace additions are applied once per occurrence.
"""

from __future__ import annotations

from typing import Any

import numpy as np

# Stored traces are rescaled to their true values when the shared decay factor falls below this.
_RESCALE_BELOW = 1e-120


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
    A feature ``i`` of learner ``j`` has the global id ``j * num_features + i``. The learners share one set:
    its entries (slots ``0 .. size-1`` of the compact arrays, in order of arrival) carry their global id and
    their learner, so entering the set is a single append and the weight step gathers each entry's
    learner's coefficient, whatever the number of learners.

    Args:
        rows: weight vectors (and traces) per learner.
        learners: number of independent learners.
        num_features: length of each weight vector.
        cutoff: an entry leaves the set when its traces (as a vector over the rows) are below this in norm, so
            when every one of them is below it.
        cull_interval: remove such entries every this many steps.
        repeats: whether a feature vector can repeat an index (hashed tile coders).
        capacity: initial entries (the compact arrays grow by doubling).
    """

    def __init__(
        self,
        rows: int,
        learners: int,
        num_features: int,
        cutoff: float,
        cull_interval: int = 8,
        repeats: bool = True,
        capacity: int = 1024,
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
        self.size = 0
        self.scale = 1.0
        self.steps = 0
        self.layout = 0  # changes whenever entries move: positions handed out before are then stale
        self.offsets = (np.arange(self.learners) * self.num_features).astype(np.intp)
        # scratch for repeat_chain over global ids; it holds element indices of one feature vector
        self._marks = np.zeros(total if self.repeats else 0, dtype=np.int32)
        self._allocate(max(int(capacity), 16))

    def _allocate(self, capacity: int) -> None:
        r = self.rows
        self.capacity = capacity
        self.ids = np.zeros(capacity, dtype=np.intp)
        self.owner = np.zeros(capacity, dtype=np.intp)  # the learner of each entry
        # weights (rows 0..r-1) and traces (rows r..2r-1) side by side, so one gather reads both
        self.both = np.zeros((2 * r, capacity))
        self.w = self.both[:r]
        self.e = self.both[r:]
        self._all = self.both.reshape(-1)
        self._e_rows = ((np.arange(r) + r) * capacity).astype(np.intp)[:, None]
        self._slots = np.arange(capacity, dtype=np.intp)
        self._step = np.empty((r, capacity))

    def _grow(self, needed: int) -> None:
        """Double the compact arrays until ``needed`` entries fit; positions stay valid."""
        capacity = self.capacity
        while capacity < needed:
            capacity *= 2
        n = self.size
        ids, owner, both = self.ids[:n].copy(), self.owner[:n].copy(), self.both[:, :n].copy()
        self._allocate(capacity)
        self.ids[:n], self.owner[:n], self.both[:, :n] = ids, owner, both

    # -- membership ---------------------------------------------------------------------------------------

    def insert(self, ids: np.ndarray, chain: list) -> np.ndarray:
        """Make sure the global ``ids`` are in the set; return their positions.

        ``chain`` is :meth:`chain` of ``ids``: its first level lists every repeat of an id but one, which
        must not enter twice. New entries get zero traces and their weights from the full arrays.
        """
        p = self.pos[ids]
        missing = p < 0
        if not missing.any():
            return p
        if chain:
            missing[chain[0]] = False
        new = ids[missing]
        start, end = self.size, self.size + new.size
        if end > self.capacity:
            self._grow(end)
        self.ids[start:end] = new
        np.floor_divide(new, self.num_features, out=self.owner[start:end])
        self.w[:, start:end] = self.full[new].T
        slots = self._slots[start:end]
        self.pos[new] = slots
        self.size = end
        if chain:  # the repeats left out above have positions now too
            return self.pos[ids]
        p[missing] = slots
        return p

    def chain(self, ids: np.ndarray) -> list:
        """The :func:`repeat_chain` of global ids (empty unless an index repeats)."""
        return repeat_chain(ids, self._marks) if self.repeats else []

    def read(self, ids: np.ndarray) -> np.ndarray:
        """Current weights (rows, len(ids)) of any global ids, in the set or not (no learning)."""
        values = self.full[ids].T
        p = self.pos[ids]
        inside = p >= 0
        if inside.any():
            values[:, inside] = self.w.take(p[inside], axis=1)
        return values

    # -- per-step operations ------------------------------------------------------------------------------

    def sums(self, positions: np.ndarray, m: int, row: int | None = None) -> np.ndarray:
        """Per-learner weight sums at ``positions`` (``m`` per learner): (rows, learners), or one row."""
        if row is None:
            return np.add.reduce(self.w.take(positions, axis=1).reshape(self.rows, self.learners, m), axis=2)
        return np.add.reduce(self.w[row].take(positions).reshape(self.learners, m), axis=1)

    def both_sums(self, positions: np.ndarray, m: int) -> np.ndarray:
        """Per-learner sums at ``positions`` of the weights and the stored traces: (2 rows, learners).

        Rows ``rows..2 rows-1`` are in stored units: multiply by :attr:`scale` for the true traces.
        """
        gathered = self.both.take(positions, axis=1).reshape(2 * self.rows, self.learners, m)
        return np.add.reduce(gathered, axis=2)

    def trace_sums(self, positions: np.ndarray, m: int, row: int = 0) -> np.ndarray:
        """Per-learner sums of the (true) traces of one row at ``positions``."""
        return self.e[row].take(positions).reshape(self.learners, m).sum(axis=1) * self.scale

    def decay(self, factor: float) -> None:
        """Multiply every trace by ``factor`` (a change of the shared scale)."""
        self.scale *= factor
        self.steps += 1
        if self.scale < _RESCALE_BELOW:
            self.e[:, : self.size] *= self.scale
            self.scale = 1.0

    def add_traces(self, positions: np.ndarray, amounts: np.ndarray, m: int, chain: list) -> None:
        """Add ``amounts`` (rows, learners) to the traces at ``positions`` (``m`` per learner).

        Every occurrence of a repeated position counts.
        """
        stored = (amounts * (1.0 / self.scale))[:, :, None]  # broadcast over each learner's m positions
        where = positions + self._e_rows
        shaped = where.reshape(self.rows, self.learners, m)
        self._all[shaped] += stored
        for lost in chain:  # element indices into positions: learner lost // m
            self._all[where[:, lost]] += stored.reshape(self.rows, self.learners)[:, lost // m]

    def add_weights(self, row: int, positions: np.ndarray, amounts: np.ndarray, chain: list) -> None:
        """Add ``amounts`` (len(positions),) to one weight row at ``positions``, every occurrence counted."""
        w = self.w[row]
        w[positions] += amounts
        for lost in chain:
            w[positions[lost]] += amounts[lost]

    def step_weights(self, coefficients: np.ndarray) -> np.ndarray:
        """``w[r] += coefficients[r, j] * e[r]`` over the set, j being each entry's learner.

        Returns the coefficients times :attr:`scale` (what multiplies the stored traces), a new array.
        """
        scaled = coefficients * self.scale
        # Over the whole capacity rather than the first `size` entries: whole rows are contiguous blocks,
        # which numpy runs several times faster than a strided prefix, and the slots past `size` have zero
        # traces (owner 0), so they do not change.
        step = self._step
        scaled.take(self.owner, axis=1, out=step, mode="clip")
        step *= self.e
        self.w += step
        return scaled

    def due(self) -> bool:
        """True on the steps when entries below the cutoff are to be removed."""
        return self.steps % self.cull_interval == 0

    def cull(self) -> int:
        """Remove the entries whose traces are all below the cutoff; return how many were removed."""
        n = self.size
        if n == 0:
            return 0
        # keep an entry while the norm of its traces reaches the cutoff: every entry with a trace at or above
        # the cutoff stays, and an entry goes only when all of its traces are below it
        e = self.e[:, :n]
        threshold = self.cutoff / self.scale
        keep = np.einsum("rk,rk->k", e, e) >= threshold * threshold
        gone = np.flatnonzero(~keep)
        if gone.size == 0:
            return 0
        gone_ids = self.ids[gone]
        self.full[gone_ids] = self.w[:, gone].T
        self.pos[gone_ids] = -1
        # fill the holes below the new size with the entries kept above it (swap-remove): only as many
        # entries move as were removed
        count = n - gone.size
        holes = gone[gone < count]
        if holes.size:
            self.layout += 1
            movers = count + np.flatnonzero(keep[count:])
            self.ids[holes] = self.ids[movers]
            self.owner[holes] = self.owner[movers]
            self.both[:, holes] = self.both[:, movers]
            self.pos[self.ids[holes]] = holes
        self.e[:, count:n] = 0.0
        self.size = count
        return int(gone.size)

    # -- whole-set operations -----------------------------------------------------------------------------

    def sync(self) -> None:
        """Write the compact weights back into the full arrays (the set is kept)."""
        n = self.size
        self.full[self.ids[:n]] = self.w[:, :n].T

    def clear(self) -> None:
        """Write the weights back and drop every entry (all traces become zero)."""
        self.sync()
        n = self.size
        self.pos[self.ids[:n]] = -1
        self.e[:, :n] = 0.0
        self.size = 0
        self.scale = 1.0

    def dense_traces(self, learner: int = 0) -> np.ndarray:
        """One learner's true traces as dense arrays (rows, num_features), for tests and inspection."""
        out = np.zeros((self.rows, self.num_features))
        mine = np.flatnonzero(self.owner[: self.size] == learner)
        out[:, self.ids[mine] - self.offsets[learner]] = self.e[:, mine] * self.scale
        return out


class DeferredTraces(ActiveTraces):
    """:class:`ActiveTraces` whose weight step is deferred, so that a step touches only the active features.

    Between two changes of an entry's traces, every step adds that entry's (stored) traces times the step's
    coefficient to its weights. So the set keeps, per learner and row, the running sum ``acc`` of the
    coefficients (times the scale) since the last fold, and each entry a base ``b`` (held where
    :class:`ActiveTraces` holds the weights) with ``w = b + e acc``. A weight step adds to ``acc``, a few
    numbers per learner; a trace added at an entry moves its base by ``-amount acc`` so that its weight
    stays; and the weights are read as ``b + e acc`` where they are read. Folding (``b += e acc``, the
    stored traces brought to their true values, ``acc = 0``) before every cull keeps ``e acc`` within
    a few steps' worth of weight change, which bounds the rounding the deferral adds. The result equals
    :class:`ActiveTraces`' to rounding; it is how :class:`~acrl_lfd.learning.acrl_group.ACRLGroup` runs, and
    what makes a batch of seeds cost little more per learner than the learners' active features.
    """

    #: Entries are also folded when the shared scale falls below this between culls (long cull intervals).
    FOLD_BELOW = 1e-2

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.acc = np.zeros((self.rows, self.learners))

    def _allocate(self, capacity: int) -> None:
        super()._allocate(capacity)
        self._both_rows = (np.arange(2 * self.rows) * capacity).astype(np.intp)[:, None]

    def _weights_at(self, p: np.ndarray) -> np.ndarray:
        """The true weights (rows, len(p)) of the entries at positions ``p``."""
        return self.w.take(p, axis=1) + self.e.take(p, axis=1) * self.acc.take(self.owner[p], axis=1)

    def fold(self) -> None:
        """Bring every entry's weights into its base and its traces to their true values."""
        n = self.size
        if n:
            self.w[:, :n] += self.e[:, :n] * self.acc.take(self.owner[:n], axis=1)
            self.e[:, :n] *= self.scale
        self.scale = 1.0
        self.acc.fill(0.0)

    def read(self, ids: np.ndarray) -> np.ndarray:
        values = self.full[ids].T
        p = self.pos[ids]
        inside = p >= 0
        if inside.any():
            values[:, inside] = self._weights_at(p[inside])
        return values

    def sums(self, positions: np.ndarray, m: int, row: int | None = None) -> np.ndarray:
        if row is None:
            return self.both_sums(positions, m)[: self.rows]
        shape = (self.learners, m)
        base = np.add.reduce(self.w[row].take(positions).reshape(shape), axis=1)
        return base + self.acc[row] * np.add.reduce(self.e[row].take(positions).reshape(shape), axis=1)

    def both_sums(self, positions: np.ndarray, m: int) -> np.ndarray:
        """Per-learner sums at ``positions`` of the (true) weights and of the stored traces."""
        gathered = self.both.take(positions, axis=1).reshape(2 * self.rows, self.learners, m)
        sums = np.add.reduce(gathered, axis=2)
        sums[: self.rows] += self.acc * sums[self.rows :]
        return sums

    def decay(self, factor: float) -> None:
        self.scale *= factor
        self.steps += 1
        if self.scale < self.FOLD_BELOW:
            self.fold()

    def add_traces(self, positions: np.ndarray, amounts: np.ndarray, m: int, chain: list) -> None:
        """Add ``amounts`` (rows, learners) to the traces at ``positions``, moving the bases so that the
        weights stay; every occurrence of a repeated position counts."""
        stored = amounts * (1.0 / self.scale)
        both = np.concatenate([stored * -self.acc, stored])[:, :, None]
        where = positions + self._both_rows
        self._all[where.reshape(2 * self.rows, self.learners, m)] += both
        for lost in chain:
            self._all[where[:, lost]] += both.reshape(2 * self.rows, self.learners)[:, lost // m]

    def step_weights(self, coefficients: np.ndarray) -> np.ndarray:
        """``w[r] += coefficients[r, j] * e[r]`` for every entry of learner j, deferred into ``acc``.

        Returns the coefficients times :attr:`scale` (what multiplies the stored traces), a new array.
        """
        scaled = coefficients * self.scale
        self.acc += scaled
        return scaled

    def cull(self) -> int:
        self.fold()
        return super().cull()

    def sync(self) -> None:
        n = self.size
        if n:
            self.full[self.ids[:n]] = self._weights_at(np.arange(n)).T

    def clear(self) -> None:
        super().clear()
        self.acc.fill(0.0)


class SparseTraces:
    """Accumulating traces of ``rows`` vectors (e_v, e_mu, e_sigma, ...) on the features that carry one.

    ``ids`` are the traced features (in order of arrival) and ``values[r, k]`` the trace of row ``r`` at
    ``ids[k]``; every other feature's traces are zero. A feature leaves the set once all its traces are
    below ``cutoff`` (checked by :meth:`cull`), so the cost of a step follows the features seen in the last
    few dozen steps, not the length of the weight vectors.
    """

    def __init__(self, rows: int, num_features: int, cutoff: float) -> None:
        if not cutoff > 0.0:
            raise ValueError("the trace cutoff must be > 0")
        self.rows, self.cutoff = int(rows), float(cutoff)
        self.ids = np.zeros(0, dtype=np.intp)
        self.values = np.zeros((self.rows, 0))
        self._slot = np.full(int(num_features), -1, dtype=np.intp)  # feature -> column of values, or -1

    @property
    def size(self) -> int:
        """How many features carry a trace."""
        return int(self.ids.size)

    def clear(self) -> None:
        """All traces to zero (a new episode)."""
        self._slot[self.ids] = -1
        self.ids = np.zeros(0, dtype=np.intp)
        self.values = np.zeros((self.rows, 0))

    def decay(self, factor: float) -> None:
        """e <- factor e, for every row."""
        self.values *= factor

    def add(self, x: np.ndarray, amounts: np.ndarray) -> None:
        """e_r <- e_r + amounts[r] x for the binary features ``x`` (a repeated index counts twice)."""
        features, counts = np.unique(x, return_counts=True)
        new = features[self._slot[features] < 0]
        if new.size:
            self._slot[new] = self.ids.size + np.arange(new.size)
            self.ids = np.concatenate([self.ids, new])
            self.values = np.concatenate([self.values, np.zeros((self.rows, new.size))], axis=1)
        self.values[:, self._slot[features]] += np.outer(amounts, counts)

    def at(self, x: np.ndarray) -> np.ndarray:
        """The traces (rows, len(x)) at the features ``x``, zero where a feature carries none."""
        slots = self._slot[x]
        out = np.zeros((self.rows, x.size))
        inside = slots >= 0
        out[:, inside] = self.values[:, slots[inside]]
        return out

    def cull(self) -> None:
        """Drop the features whose traces are all below the cutoff (in norm over the rows)."""
        keep = np.einsum("rk,rk->k", self.values, self.values) >= self.cutoff * self.cutoff
        if keep.all():
            return
        self._slot[self.ids[~keep]] = -1
        self.ids, self.values = self.ids[keep], self.values[:, keep]
        self._slot[self.ids] = np.arange(self.ids.size)

    def dense(self, num_features: int) -> np.ndarray:
        """The traces as dense arrays (rows, num_features), for tests and inspection."""
        out = np.zeros((self.rows, int(num_features)))
        out[:, self.ids] = self.values
        return out
