"""The runs of ``train``: one seed per run, in parallel processes.

Runs with different seeds are independent; each runs :func:`acrl_lfd.training.loop.run_training` for
its seed alone (spawn-safe: every input is plain arrays and dicts), and reports its progress on a queue.
"""

from __future__ import annotations

import multiprocessing
from typing import Any, Callable, Sequence

from acrl_lfd.training.loop import no_progress, run_training
from acrl_lfd.training.problem import Problem

_QUEUE: Any = None


def _init_worker(queue: Any) -> None:
    """Give a worker process the queue its runs report progress on."""
    global _QUEUE
    _QUEUE = queue


def _worker(args: tuple) -> dict[str, Any]:
    problem, run, seed, policy_path, progress_every = args

    def progress(done: int) -> None:
        if _QUEUE is not None and done:
            _QUEUE.put(done)

    return run_training(problem, [seed], [run], [policy_path], progress, progress_every)[0]


def run_all(
    problem: Problem,
    seeds: Sequence[int],
    policy_paths: Sequence[str | None],
    workers: int,
    progress: Callable[[int], None] = no_progress,
) -> list[dict[str, Any]]:
    """Every seed's run, in parallel processes when ``workers > 1``; results in seed order."""
    progress_every = max(1, problem.total_steps // 200)
    jobs = [
        (problem, run, seed, path, progress_every)
        for run, (seed, path) in enumerate(zip(seeds, policy_paths))
    ]
    if workers <= 1 or len(jobs) == 1:
        return [
            run_training(problem, [seed], [run], [path], progress, progress_every)[0]
            for problem, run, seed, path, _ in jobs
        ]
    context = multiprocessing.get_context("spawn")
    queue = context.Queue()
    results: dict[int, dict[str, Any]] = {}
    with context.Pool(processes=min(workers, len(jobs)), initializer=_init_worker, initargs=(queue,)) as pool:
        pending = pool.map_async(_worker, jobs, chunksize=1)
        while True:
            try:
                progress(queue.get(timeout=0.2))
            except Exception:  # queue.Empty: nothing new; check whether the runs are done
                if pending.ready():
                    break
        for result in pending.get():
            results[result["run"]] = result
        while not queue.empty():
            progress(queue.get())
    return [results[run] for run in sorted(results)]
