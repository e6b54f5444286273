"""Scoring predictions the way Chapter 5 did, and more strictly: against the true discounted return.

The prediction made on arriving in the state at update t is of ``G_t = sum_k gamma^k c_{t+1+k}``, the
cumulants still to come; offline, the recording gives that sum exactly by the backward recursion
``G_t = c_{t+1} + gamma G_{t+1}``. The last updates of a recording lack most of their future, so only
updates whose remaining horizon has gamma^h below ``tolerance`` are scored. Both are compared normalized
(times 1 - gamma, in the cumulant's units).

Errors are per window of the recording: RMSE, and NRMSE = RMSE / the standard deviation of the true
normalized return over the whole scored recording (1 means no better than always predicting its mean).
The time to "accurate" is the end of the first window from which on every window's NRMSE stays under
the bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def discounted_return(cumulants: np.ndarray, gamma: np.ndarray) -> np.ndarray:
    """(n, gvfs) ``G_t = c_{t+1} + gamma G_{t+1}``, with nothing after the last update (G_{n-1} = 0)."""
    c = np.asarray(cumulants, dtype=np.float64)
    g = np.asarray(gamma, dtype=np.float64)
    out = np.zeros_like(c)
    acc = np.zeros(c.shape[1])
    for t in range(c.shape[0] - 2, -1, -1):
        acc = c[t + 1] + g * acc
        out[t] = acc
    return out


def scored_horizon(gamma: np.ndarray, tolerance: float) -> int:
    """Updates of future a return needs before the untaken rest weighs less than ``tolerance``."""
    g = float(np.max(gamma))
    return 0 if g <= 0.0 else math.ceil(math.log(tolerance) / math.log(g))


@dataclass
class Evaluation:
    names: list
    window: float  # [s]
    bound: float  # NRMSE of "accurate"
    scale: np.ndarray  # per GVF: std of the true normalized return [cumulant units]
    window_end: np.ndarray  # (windows,) [s from the first update]
    rmse: np.ndarray  # (windows, gvfs)
    nrmse: np.ndarray  # (windows, gvfs)
    time_to_accurate: list = field(default_factory=list)  # per GVF [s], None if never
    final_rmse: np.ndarray | None = None  # over the last window
    final_nrmse: np.ndarray | None = None

    def to_dict(self) -> dict:
        return {
            "window_s": self.window,
            "accurate_nrmse": self.bound,
            "gvfs": {
                name: {
                    "return_std": float(self.scale[k]),
                    "window_end_s": [float(t) for t in self.window_end],
                    "rmse": [float(v) for v in self.rmse[:, k]],
                    "nrmse": [float(v) for v in self.nrmse[:, k]],
                    "final_rmse": float(self.final_rmse[k]),
                    "final_nrmse": float(self.final_nrmse[k]),
                    "time_to_accurate_s": self.time_to_accurate[k],
                }
                for k, name in enumerate(self.names)
            },
        }


def evaluate(
    time: np.ndarray,
    predictions: np.ndarray,
    cumulants: np.ndarray,
    gamma: np.ndarray,
    names: list,
    window: float,
    bound: float,
    tolerance: float,
) -> tuple:
    """Score normalized ``predictions`` (n, gvfs) against the true return of ``cumulants``.

    Returns (Evaluation, true normalized return (n, gvfs), mask of the scored updates).
    """
    time = np.asarray(time, dtype=np.float64)
    gamma = np.asarray(gamma, dtype=np.float64)
    truth = discounted_return(cumulants, gamma) * (1.0 - gamma)
    n = time.size
    scored = np.zeros(n, dtype=bool)
    scored[: max(0, n - 1 - scored_horizon(gamma, tolerance))] = True
    if not scored.any():
        raise ValueError(
            f"the recording is too short to score ({n} updates; the return needs "
            f"{scored_horizon(gamma, tolerance)})"
        )
    error = np.asarray(predictions, dtype=np.float64) - truth
    scale = truth[scored].std(axis=0)
    scale = np.where(scale > 0, scale, np.nan)
    start = time[0]
    edges = np.arange(start, time[scored][-1] + window, window)
    ends, rmse = [], []
    for lo in edges[:-1] if edges.size > 1 else edges:
        inside = scored & (time >= lo) & (time < lo + window)
        if inside.sum() < 2:
            continue
        ends.append(min(lo + window, time[inside][-1]) - start)
        rmse.append(np.sqrt(np.mean(error[inside] ** 2, axis=0)))
    rmse_a = np.array(rmse)
    nrmse = rmse_a / scale
    reached = []
    for k in range(len(names)):
        below = nrmse[:, k] < bound
        first = None
        for w in range(len(below)):
            if below[w:].all():
                first = float(ends[w])
                break
        reached.append(first)
    return (
        Evaluation(
            list(names), window, bound, scale, np.array(ends), rmse_a, nrmse, reached, rmse_a[-1], nrmse[-1]
        ),
        truth,
        scored,
    )
