"""A sweep from start to table: read the data once, build every cell, run the missing seeds, collect.

The driver (this process) reads the bags, builds each cell's training problem and its key, and hands
the executor one task per lockstep batch of the seeds a cell still lacks; it stores each seed's result
as it arrives, so an interrupted sweep keeps what finished. The table and the plots are made from the
store, so a re-run that has nothing left to do writes the same table again.
"""

from __future__ import annotations

import concurrent.futures
import os
import sys
import time
from typing import Any, Callable

from acrl_lfd.agent.features import EmgDifferential, Normalizer
from acrl_lfd.arm import arm_joint_limits
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.dataset import load_dataset
from acrl_lfd.progress import ProgressBar
from acrl_lfd.study import plots
from acrl_lfd.study.spec import Spec, batches, resolved_preset, settings
from acrl_lfd.study.store import CellStore, digest, file_digest
from acrl_lfd.study.table import cell_rows, write_table
from acrl_lfd.study.tasks import run_task
from acrl_lfd.training.problem import build_problem

#: Changes whenever a change of the code changes what a cell's results mean (part of every key).
RESULT_FORMAT = 1


def _log(quiet: bool, message: str) -> None:
    if not quiet:
        print(message, file=sys.stderr)


def plan(spec: Spec, quiet: bool = True) -> tuple[list[dict], dict]:
    """Every cell of the spec with its key and training problem, and the pipeline configuration."""
    config = load_config("lfd.yaml", spec.config, {"training": {"duration_minutes": spec.minutes}})
    emg = EmgDifferential.from_config(config)
    joints = list(config["learned_joints"])
    limits = arm_joint_limits(config["arm_config"], [config["elbow_joint"], *joints])
    normalizer = Normalizer.from_config(config, limits)
    test = None
    test_digest = None
    if spec.test:
        _log(quiet, f"reading held-out {spec.test}")
        test = load_dataset([spec.test], config, emg)
        test_digest = file_digest(spec.test)
    cells = []
    for t, bags in enumerate(spec.train):
        _log(quiet, "reading " + ", ".join(bags))
        train = load_dataset(bags, config, emg)
        train_digests = [file_digest(b) for b in bags]
        metadata = {"training_bags": [os.path.basename(b) for b in bags],
                    "test_bag": os.path.basename(spec.test) if spec.test else None}
        for setting in settings(spec):
            preset = resolved_preset(spec.preset, setting)
            problem = build_problem(config, spec.preset, preset, train, test, normalizer, limits, metadata)
            key = digest({"format": RESULT_FORMAT, "preset": preset, "train": train_digests,
                          "test": test_digest, "config": config})
            cells.append({"key": key, "setting": setting, "train": bags, "train_index": t,
                          "problem": problem})
    return cells, config


def run_sweep(
    spec: Spec,
    out_dir: str,
    executor: Any,
    quiet: bool = False,
    on_result: Callable[[dict], None] | None = None,
) -> dict[str, Any]:
    """Run every missing (cell, seed) of ``spec`` on ``executor``; write and return the table."""
    started = time.time()
    cells, config = plan(spec, quiet)
    store = CellStore(out_dir)
    tasks = []
    skipped = 0
    for cell in cells:
        store.describe(cell["key"], {"setting": cell["setting"], "preset": cell["problem"].preset,
                                     "train": cell["train"], "test": spec.test, "minutes": spec.minutes})
        missing = [s for s in spec.seeds if store.finished(cell["key"], s) is None]
        skipped += len(spec.seeds) - len(missing)
        for seeds in batches(missing, spec.batch):
            tasks.append({"key": cell["key"], "problem": cell["problem"], "seeds": seeds})
    todo = sum(len(t["seeds"]) for t in tasks)
    _log(quiet, f"{len(cells)} cell(s) x {len(spec.seeds)} seed(s): {skipped} run(s) already finished, "
                f"{todo} to run in {len(tasks)} lockstep batch(es) on {executor.description}")
    bar = ProgressBar(max(todo, 1), label="sweep", enabled=not quiet and todo > 0)
    futures = {executor.submit(run_task, task): task for task in tasks}
    timings = []
    failures = []
    ran = 0
    try:
        for future in concurrent.futures.as_completed(futures):
            task = futures[future]
            try:
                result = future.result()
            except Exception as error:  # one failed batch must not lose the others' results
                failures.append(f"cell {task['key']} seeds {task['seeds']}: {type(error).__name__}: {error}")
                continue
            for seed_result in result["seeds"]:
                store.save(result["key"], seed_result)
            timings.append({k: result[k] for k in ("key", "wall_seconds", "batch", "host")})
            ran += len(result["seeds"])
            bar.update(len(result["seeds"]))
            if on_result is not None:
                on_result(result)
    except BaseException:  # interrupted: what is stored stays; the batches not started are dropped
        for future in futures:
            future.cancel()
        raise
    bar.close()
    rows, curves = cell_rows(cells, spec, store, list(config["learned_joints"]))
    table = {
        "spec": spec.to_dict(),
        "joints": list(config["learned_joints"]),
        "parameters": list(spec.parameters),
        "rows": rows,
        "cells": curves,
    }
    files = write_table(table, out_dir)
    figures = [*plots.parameter_plots(table, out_dir), plots.best_learning_curves(table, out_dir)]
    summary = dict(table, files=files + [f for f in figures if f], failures=failures, timings=timings,
                   wall_seconds=time.time() - started, executor=executor.description, skipped=skipped,
                   ran=ran)
    return summary
