"""Sparse eligibility traces over an active set of features, with the weights they touch kept compact.

With 1.2 million features a dense trace update costs milliseconds, yet only the features seen in the last few
dozen steps carry a trace that matters: an entry decays by ``gamma * lambda`` every step and is dropped once
all of its traces are below ``cutoff`` (RLPark's ``clearBelowThreshold``). The result equals dense traces
except that entries below the cutoff are zero.

The weights of the features in the set are mirrored into compact arrays next to their traces, so the
per-step work (decay, ``w += alpha delta e``) runs over contiguous memory of the set's size; the full weight
arrays are only read when a feature enters the set and written when it leaves (or on :meth:`sync`).
Removal moves entries from the end of the set into the holes, so its cost is that of the entries removed.
"""

from __future__ import annotations

import numpy as np


class ActiveSet:
    """Features with live traces: ids, their traces and a compact copy of their weights.

    Args:
        weights: full weight arrays, shape (num_weights, num_features); updated in place on eviction/sync.
        num_traces: number of traces per feature (the critic's, the mean's, the deviation's, ...).
        cutoff: an entry leaves the set when every one of its traces is below this in magnitude.
        capacity: initial number of entries the compact arrays hold (they grow by doubling).
    """

    def __init__(self, weights: np.ndarray, num_traces: int, cutoff: float, capacity: int = 4096) -> None:
        if weights.ndim != 2:
            raise ValueError("weights must be a 2-D array (num_weights, num_features)")
        if not cutoff > 0.0:
            raise ValueError("the trace cutoff must be > 0")
        self.full = weights
        self.num_features = int(weights.shape[1])
        self.cutoff = float(cutoff)
        self.num_traces = int(num_traces)
        self.size = 0
        self.pos = np.full(self.num_features, -1, dtype=np.intp)
        self._allocate(max(int(capacity), 16))

    def _allocate(self, capacity: int) -> None:
        self.capacity = capacity
        self.ids = np.zeros(capacity, dtype=np.intp)
        self.w = np.zeros((self.full.shape[0], capacity))
        self.e = np.zeros((self.num_traces, capacity))
        self._mag = np.empty((self.num_traces, capacity))
        self._keep = np.empty(capacity, dtype=bool)
        self._mark = np.zeros(capacity, dtype=np.intp)

    def _grow(self, needed: int) -> None:
        capacity = self.capacity
        while capacity < needed:
            capacity *= 2
        k = self.size
        ids, w, e = self.ids[:k].copy(), self.w[:, :k].copy(), self.e[:, :k].copy()
        self._allocate(capacity)
        self.ids[:k], self.w[:, :k], self.e[:, :k] = ids, w, e

    def insert(self, features: np.ndarray) -> np.ndarray:
        """Make sure ``features`` are in the set (new ones with zero traces); return their positions."""
        p = self.pos[features]
        missing = p < 0
        if missing.any():
            new = np.unique(features[missing])
            k, n = self.size, new.size
            if k + n > self.capacity:
                self._grow(k + n)
            self.ids[k : k + n] = new
            self.w[:, k : k + n] = self.full[:, new]
            self.e[:, k : k + n] = 0.0
            self.pos[new] = np.arange(k, k + n)
            self.size = k + n
            p = self.pos[features]
        return p

    def has_duplicates(self, positions: np.ndarray) -> bool:
        """True when some position repeats (a hash collision inside one feature vector)."""
        m = positions.size
        order = np.arange(m)
        self._mark[positions] = order
        return not np.array_equal(self._mark[positions], order)

    def read(self, features: np.ndarray) -> np.ndarray:
        """Current weights (num_weights, len(features)) of any features, in the set or not."""
        values = self.full[:, features]
        p = self.pos[features]
        inside = p >= 0
        if inside.any():
            values[:, inside] = self.w[:, p[inside]]
        return values

    def add(self, positions: np.ndarray, amounts: np.ndarray, duplicates: bool) -> None:
        """Add ``amounts`` (one per trace) to the traces at ``positions``, each repeat counting once more."""
        if duplicates:
            unique, counts = np.unique(positions, return_counts=True)
            self.e[:, unique] += amounts[:, None] * counts
        else:
            self.e[:, positions] += amounts[:, None]

    def step_weights(self, coefficients: np.ndarray) -> None:
        """``w_i += coefficients_i * e_i`` over the set (weight vector i paired with trace i)."""
        k = self.size
        tmp = self._mag[:, :k]
        np.multiply(self.e[:, :k], coefficients[:, None], out=tmp)
        self.w[:, :k] += tmp

    def decay(self, factor: float) -> None:
        """Multiply every trace by ``factor``."""
        self.e[:, : self.size] *= factor

    def cull(self) -> int:
        """Drop the entries whose traces are all below the cutoff; return how many were dropped."""
        k = self.size
        if k == 0:
            return 0
        mag = self._mag[:, :k]
        np.abs(self.e[:, :k], out=mag)
        keep = self._keep[:k]
        if self.num_traces == 1:
            np.greater_equal(mag[0], self.cutoff, out=keep)
        else:
            np.greater_equal(mag.max(axis=0), self.cutoff, out=keep)
        gone = np.flatnonzero(~keep)
        r = gone.size
        if r == 0:
            return 0
        gone_ids = self.ids[gone]
        self.full[:, gone_ids] = self.w[:, gone]
        self.pos[gone_ids] = -1
        kept = k - r
        holes = gone[gone < kept]
        if holes.size:
            movers = np.flatnonzero(keep[kept:]) + kept
            self.ids[holes] = self.ids[movers]
            self.w[:, holes] = self.w[:, movers]
            self.e[:, holes] = self.e[:, movers]
            self.pos[self.ids[holes]] = holes
        self.size = kept
        return r

    def sync(self) -> None:
        """Write the compact weights back into the full arrays (the set is kept)."""
        k = self.size
        self.full[:, self.ids[:k]] = self.w[:, :k]

    def clear(self) -> None:
        """Write the weights back and drop every entry (traces reset to zero)."""
        self.sync()
        self.pos[self.ids[: self.size]] = -1
        self.size = 0

    def dense_traces(self) -> np.ndarray:
        """The traces as dense arrays (num_traces, num_features), for tests and inspection."""
        out = np.zeros((self.num_traces, self.num_features))
        k = self.size
        out[:, self.ids[:k]] = self.e[:, :k]
        return out
