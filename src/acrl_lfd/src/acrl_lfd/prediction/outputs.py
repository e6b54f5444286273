"""What ``predict`` writes under ``--out``: the metrics, the trace of every update, and the figures."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Sequence

import numpy as np

from acrl_lfd.prediction.plots import nrmse_figure, prediction_figure
from acrl_lfd.prediction.returns import Evaluation
from bento_common.files import atomic_output


def write_metrics(out_dir: str, metrics: Mapping[str, Any]) -> str:
    """``metrics.json`` (atomically); returns its path."""
    path = os.path.join(out_dir, "metrics.json")
    with atomic_output(path, ".json") as partial, open(partial, "w") as f:
        json.dump(metrics, f, indent=1)
    return path


def write_trace(out_dir: str, trace: Any, truth: np.ndarray, scored: np.ndarray, names: Sequence[str]) -> str:
    """``trace.npz``: time, predictions, cumulants, true returns, the scored mask, the recorded signals."""
    path = os.path.join(out_dir, "trace.npz")
    with atomic_output(path, ".npz") as partial, open(partial, "wb") as f:
        np.savez_compressed(
            f,
            time=trace.time,
            predictions=trace.predictions,
            cumulants=trace.cumulants,
            truth=truth,
            scored=scored,
            names=np.array(names),
            **{f"signal_{k}": v for k, v in trace.signals.items()},
        )
    return path


def draw_figures(out_dir: str, trace: Any, truth: np.ndarray, names: Sequence[str], objects: Sequence[str],
                 without: str | None, evaluation: Evaluation) -> list[str]:
    """One ``gvf_<name>.png`` per GVF (beside its copy without ``without``, if learned) and ``nrmse.png``;
    returns their paths."""
    names = list(names)
    suffix = f"/no_{without}" if without else None
    base = [n for n in names if not (suffix and n.endswith(suffix))]
    pairs = [(n, n + suffix if suffix and n + suffix in names else None) for n in base]
    obj = trace.signals.get(objects[0]) if objects else None
    paths = []
    for name, other in pairs:
        k = names.index(name)
        lines = [("prediction" + (" with vision" if other else ""), trace.predictions[:, k])]
        if other:
            lines.append(("prediction without vision", trace.predictions[:, names.index(other)]))
        path = os.path.join(out_dir, f"gvf_{name.replace('/', '_')}.png")
        cumulant = trace.cumulants[:, k]
        paths.append(prediction_figure(path, name, trace.time, cumulant, truth[:, k], lines, obj))
    paths.append(nrmse_figure(os.path.join(out_dir, "nrmse.png"), evaluation, pairs))
    return paths
