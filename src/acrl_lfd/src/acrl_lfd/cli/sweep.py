"""sweep: a grid or random search over learning-preset parameters x seeds x training bags.

    sweep [SPEC.yaml] [--param acrl.alpha_mu=0.01,0.02,0.04 ...] [--preset study1] [--train BAG ...]
          [--test BAG] [--seeds 10] [--minutes 45] [--search grid|random] [--samples N]
          [--batch 10] [--workers N | --scheduler tcp://HOST:8786] [--out DIR] [--quiet]

The seeds of a cell run in lockstep batches; each batch is one task on the executor: local processes by
default, or the workers of a Dask distributed cluster with ``--scheduler``. A re-run with the same --out
skips the cells (and seeds) it has finished. Writes ``sweep.csv`` and ``sweep.json`` (one row per cell
and seed), ``error_vs_<parameter>.png`` and ``best_learning_curves.png``. Spec format: docs/sweep.md.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

import yaml

from acrl_lfd.demonstrations.bags import BagError
from acrl_lfd.study.executors import make_executor
from acrl_lfd.study.runner import run_sweep
from acrl_lfd.study.spec import read_spec


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="sweep", description=__doc__.split("\n\n")[0])
    parser.add_argument("spec", nargs="?", help="sweep spec (YAML); options below override its keys")
    parser.add_argument("--param", action="append", default=[], metavar="PATH=V1,V2,...",
                        help="a swept parameter and its values (YAML values, comma-separated)")
    parser.add_argument("--preset", help="base learning preset (config/learning.yaml)")
    parser.add_argument("--train", nargs="+", help="training bag(s): each bag is one training set")
    parser.add_argument("--test", help="held-out bag")
    parser.add_argument("--seeds", type=int, help="seeds per cell (first_seed, first_seed + 1, ...)")
    parser.add_argument("--minutes", type=float, help="simulated training minutes per run")
    parser.add_argument("--search", choices=("grid", "random"))
    parser.add_argument("--samples", type=int, help="settings drawn by a random search")
    parser.add_argument("--batch", type=int, help="seeds run in lockstep per task")
    parser.add_argument("--config", help="YAML merged over config/lfd.yaml")
    parser.add_argument("--workers", type=int, default=os.cpu_count() or 1, help="local processes")
    parser.add_argument("--scheduler", help="Dask scheduler address (tcp://host:8786): run on its workers")
    parser.add_argument("--out", default=os.path.join("out", "sweep"), help="output directory")
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    return parser


def _param(text: str) -> tuple[str, list]:
    name, sep, values = text.partition("=")
    if not sep or not name or not values:
        raise ValueError(f"--param {text!r}: expected PATH=V1,V2,... (e.g. acrl.alpha_mu=0.01,0.02)")
    try:
        parsed = yaml.safe_load(f"[{values}]")
    except yaml.YAMLError as error:
        raise ValueError(f"--param {text!r}: the values are not YAML: {error}") from error
    return name.strip(), parsed


def overrides_from_args(args: argparse.Namespace) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key in ("preset", "test", "seeds", "minutes", "search", "samples", "batch", "config"):
        value = getattr(args, key)
        if value is not None:
            out[key] = value
    if args.train:
        out["train"] = list(args.train)
    if args.param:
        out["parameters"] = dict(_param(p) for p in args.param)
    return out


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    executor = None
    try:
        spec = read_spec(args.spec, overrides_from_args(args))
        executor = make_executor(args.scheduler, args.workers)
        summary = run_sweep(spec, args.out, executor, quiet=args.quiet)
    except (BagError, ValueError, OSError, KeyError, RuntimeError) as error:  # ConfigError is a ValueError
        print(f"sweep: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sweep: interrupted; the finished runs are kept in {args.out}, a re-run resumes",
              file=sys.stderr)
        return 130
    finally:
        if executor is not None:
            executor.close()
    print(f"{len(summary['cells'])} cell(s) x {len(spec.seeds)} seed(s) on {summary['executor']}: "
          f"{summary['ran']} run(s) now, {summary['skipped']} finished before, "
          f"{summary['wall_seconds']:.1f} s")
    best = sorted((c for c in summary["cells"] if c["median"] is not None), key=lambda c: c["median"])
    for c in best[:5]:
        setting = ", ".join(f"{k}={v}" for k, v in c["setting"].items())
        print(f"  {c['median']:.4f} rad ({c['q25']:.4f}-{c['q75']:.4f}) {c['score']}: {setting} "
              f"[{'+'.join(os.path.basename(b) for b in c['train'])}]")
    for path in summary["files"]:
        print(f"wrote {path}")
    for failure in summary["failures"]:
        print(f"sweep: failed: {failure}", file=sys.stderr)
    return 1 if summary["failures"] else 0


if __name__ == "__main__":
    sys.exit(main())
