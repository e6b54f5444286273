"""The one task a sweep runs, wherever it runs: a batch of one cell's seeds in lockstep.

A task is plain data (the training problem with its arrays, the seeds, the cell's key), so the same
function runs in a local worker process and on a Dask worker of another machine: the workers need the
workspace's Python packages, not the bags or the output directory.
"""

from __future__ import annotations

import os
import time
from typing import Any, Mapping

from acrl_lfd.training.loop import run_training


def run_task(task: Mapping[str, Any]) -> dict[str, Any]:
    """Train ``task["seeds"]`` of ``task["problem"]`` in lockstep; one JSON-able result per seed."""
    began = time.perf_counter()
    problem = task["problem"]
    seeds = list(task["seeds"])
    results = run_training(problem, seeds, runs=seeds)
    minutes = problem.total_steps * problem.period / 60.0
    per_seed = []
    for result in results:
        per_seed.append({
            "seed": int(result["seed"]),
            "simulated_minutes": minutes,
            "window_error": result["window_error"].tolist(),
            "test_error": result["test_error"].tolist(),
            "test_steps": result["test_steps"].tolist(),
            "final_sigma": result["final_sigma"].tolist(),
        })
    wall = time.perf_counter() - began
    return {"key": task["key"], "seeds": per_seed, "wall_seconds": wall, "batch": len(seeds),
            "host": os.uname().nodename, "pid": os.getpid()}
