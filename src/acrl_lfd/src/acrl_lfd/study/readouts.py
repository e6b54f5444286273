"""Read-outs of a sweep's cells: held-out error curves against simulated minutes, the medians at chosen
checkpoints, and whether one cell's medians differ from another's by more than its seeds' spread.

A cell's runs are its seeds; a difference between the medians of two cells is judged with a bootstrap
over the seeds of both, because near the error floor the settings differ by about as much as the seeds.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from acrl_lfd.study.store import read_cells


def cell_curves(out_dir: str, want: Mapping, update_period: float) -> list:
    """(setting, minutes, errors seeds x checkpoints x joints) of every cell with results whose setting
    holds ``want``; ``update_period`` [s] turns the checkpoints' steps into simulated minutes."""
    out = []
    for cell, results in read_cells(out_dir):
        if not results or any(cell["setting"].get(k) != v for k, v in want.items()):
            continue
        errors = np.array([np.array(result["test_error"]) for result in results])
        steps = np.array(results[-1]["test_steps"])
        out.append((cell["setting"], steps * update_period / 60.0, errors))
    return out


def errors_at(minutes: np.ndarray, errors: np.ndarray, minute: float, name: str) -> np.ndarray:
    """A cell's errors (seeds x joints) at its checkpoint ``minute``; a ValueError naming ``name`` if the
    cell has no checkpoint there."""
    hit = np.flatnonzero(np.isclose(minutes, minute, atol=1e-6))
    if hit.size == 0:
        raise ValueError(f"{name}: no checkpoint at {minute} min (have {np.round(minutes, 2).tolist()})")
    return errors[:, hit[0], :]


def median_difference(a: np.ndarray, b: np.ndarray, draws: int, rng: np.random.Generator) -> tuple:
    """Median(a) - median(b) per joint and its 5th and 95th bootstrap percentiles."""
    ia = rng.integers(0, len(a), size=(draws, len(a)))
    ib = rng.integers(0, len(b), size=(draws, len(b)))
    boot = np.median(a[ia], axis=1) - np.median(b[ib], axis=1)
    return np.median(a, axis=0) - np.median(b, axis=0), np.percentile(boot, [5, 95], axis=0)


def medians_at(out_dir: str, want: Mapping, minutes: list, update_period: float) -> list:
    """(setting, seeds, {minute: per-joint medians over the seeds}) of every matching cell."""
    out = []
    for setting, at, errors in cell_curves(out_dir, want, update_period):
        medians = {minute: np.median(errors_at(at, errors, minute, out_dir), axis=0) for minute in minutes}
        out.append((setting, len(errors), medians))
    return out
