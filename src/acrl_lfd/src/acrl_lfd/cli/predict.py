"""predict: learn the GVFs of a GVF file over bags as fast as they can be read, and score them.

The bags' messages go through the gvf node's path (latest values, fixed update period on the
recording's clock). Every update's normalized predictions and cumulants are kept; the true discounted
return is computed from the recording and each GVF is scored per window (RMSE, NRMSE) with the time
until its predictions stay accurate. ``--without object`` adds a copy of every GVF without the vision
input, to show what the context adds. Writes under ``--out``: ``metrics.json``, ``trace.npz`` (time,
predictions, cumulants, true returns), one ``gvf_<name>.png`` per GVF and ``nrmse.png``.

Example::

    python -m acrl_lfd.cli.predict tests/bags/objects_train.bag --without object --out out/gvf
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from acrl_lfd.config import package_config_path
from acrl_lfd.demonstrations.bags import BagError
from acrl_lfd.prediction.bound import bound_predictions
from acrl_lfd.prediction.config import load_horde_spec
from acrl_lfd.prediction.horde_set import PredictionSet
from acrl_lfd.prediction.outputs import draw_figures, write_metrics, write_trace
from acrl_lfd.prediction.replay import replay
from acrl_lfd.prediction.returns import evaluate
from bento_common.validation import ConfigError


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="predict", description=__doc__.split("\n\n")[0],
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("bags", nargs="+", help="bags, learned in this order")
    parser.add_argument("--config", help="GVF file (default: the package's config/gvf.yaml)")
    parser.add_argument("--without", help="also learn every GVF without this signal (e.g. object)")
    parser.add_argument("--load-weights", help="start from these weights (npz + json base path)")
    parser.add_argument("--save-weights", help="write the final weights here (npz + json base path)")
    parser.add_argument("--out", help="folder for metrics.json, trace.npz and the figures")
    parser.add_argument(
        "--bound",
        action="store_true",
        help="also score the best linear predictor on the same features (least squares with hindsight)",
    )
    parser.add_argument("--no-plots", action="store_true")
    return parser


def summary_lines(evaluation, without: str | None) -> list:
    names = evaluation.names
    out = [f"{'GVF':<26} {'final RMSE':>11} {'final NRMSE':>12} {'accurate after':>15}"]
    for k, name in enumerate(names):
        reached = evaluation.time_to_accurate[k]
        when = "never" if reached is None else f"{reached / 60.0:.1f} min"
        out.append(
            f"{name:<26} {evaluation.final_rmse[k]:>11.4f} {evaluation.final_nrmse[k]:>12.3f} {when:>15}"
        )
    out.append(
        f"(NRMSE = RMSE / std of the true normalized return; accurate = every later "
        f"{evaluation.window:.0f} s window under {evaluation.bound:g})"
    )
    return out


def bound_lines(bound, best: np.ndarray, truth: np.ndarray, scored: np.ndarray) -> list:
    overall = np.sqrt(np.mean((best[scored] - truth[scored]) ** 2, axis=0)) / bound.scale
    out = [f"{'GVF':<26} {'NRMSE overall':>14} {'final NRMSE':>12}"]
    for k, name in enumerate(bound.names):
        out.append(f"{name:<26} {overall[k]:>14.3f} {bound.final_nrmse[k]:>12.3f}")
    return out


def main(argv: list | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        spec = load_horde_spec(args.config or package_config_path("acrl_lfd", "gvf.yaml"))
        if args.without:
            spec = spec.without(args.without)
        horde = PredictionSet(spec)
        if args.load_weights:
            horde.load(args.load_weights)
        start = time.monotonic()
        objects = [n for n, s in spec.signals.items() if s.kind == "object"]
        trace = replay(args.bags, horde, record_signals=objects[:1], record_states=args.bound)
        seconds = time.monotonic() - start
    except (BagError, ConfigError, KeyError, ValueError, OSError) as error:
        print(f"predict: {error}", file=sys.stderr)
        return 2
    for note in trace.notes:
        print(note)
    span = trace.time[-1] - trace.time[0]
    print(
        f"{len(trace.time)} updates ({span / 60.0:.1f} min of recording) of {len(horde.names)} GVFs in "
        f"{seconds:.1f} s ({span / max(seconds, 1e-9):.0f}x real time)"
    )
    ev = spec.evaluation

    def score(predictions):
        """(Evaluation, true return, scored mask) of ``predictions`` against this recording."""
        return evaluate(trace.time, predictions, trace.cumulants, horde.gamma, horde.names, ev["window"],
                        ev["accurate_nrmse"], ev["return_tolerance"])

    evaluation, truth, scored = score(trace.predictions)
    print("\n".join(summary_lines(evaluation, args.without)))
    bound = None
    if args.bound:
        best = bound_predictions(horde.groups, trace.states, truth, scored)
        bound, _, _ = score(best)
        print("the best linear predictor on the same features, fitted with hindsight:")
        print("\n".join(bound_lines(bound, best, truth, scored)))
    if args.save_weights:
        print("weights: " + " ".join(horde.save(args.save_weights)))
    if args.out:
        os.makedirs(args.out, exist_ok=True)
        metrics = {
            "bags": list(args.bags),
            "updates": len(trace.time),
            "update_period": spec.update_period,
            "seconds": seconds,
            "notes": trace.notes,
            **evaluation.to_dict(),
        }
        if bound is not None:
            metrics["bound"] = bound.to_dict()["gvfs"]
        path = write_metrics(args.out, metrics)
        write_trace(args.out, trace, truth, scored, horde.names)
        if not args.no_plots:
            figures = draw_figures(args.out, trace, truth, horde.names, objects, args.without, evaluation)
            for figure in figures:
                print("figure: " + figure)
        print(f"metrics: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
