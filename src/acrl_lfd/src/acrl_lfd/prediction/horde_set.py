"""The GVFs of a file as Hordes: one per set of state signals and parameters, stepped together.

GVFs that read the same signals with the same gamma, lambda and alpha are one
:class:`~acrl_lfd.learning.td.Horde` (one tile coding per update for all of them, one
:class:`~acrl_lfd.learning.td.TDLambdaGroup`); the tile coder is the preset's with its ``num_signals``
set to the group's. Weights are saved as npz (arrays only) beside a JSON of everything else, so a
file can be loaded without pickle.
"""

from __future__ import annotations

import copy
import json
import os
from typing import Any, Mapping

import numpy as np

from acrl_lfd.learning.presets import load_preset
from acrl_lfd.learning.td import Horde
from acrl_lfd.prediction.config import GvfSpec, HordeSpec
from acrl_lfd.prediction.signals import SignalBoard
from bento_common.files import atomic_output, not_an_npz_archive

FORMAT = "acrl_lfd.gvf_weights/2"
#: Format 1 stored the learners' step size (already divided by m) as ``alpha``, the configuration's name
#: for the numerator; it is read with the step size renamed.
_FORMAT_1 = "acrl_lfd.gvf_weights/1"


def group_preset(preset: Mapping[str, Any], gvf: GvfSpec, spec: HordeSpec | None = None) -> dict:
    """The preset with the group's number of signals, the file's tile levels if it has them, and the
    group's td parameters."""
    out = copy.deepcopy(dict(preset))
    out["tiles"]["num_signals"] = len(gvf.signals)
    levels = spec.levels(gvf.signals) if spec is not None else None
    if levels is not None:
        out["tiles"]["levels"] = levels
    out["td"].update(
        {"alpha": gvf.alpha, "gamma": gvf.gamma, "lambda": gvf.lambda_, "true_online": gvf.true_online}
    )
    return out


class PredictionSet:
    """Every GVF of a :class:`HordeSpec`, in file order, updated from a :class:`SignalBoard`."""

    def __init__(self, spec: HordeSpec, preset: Mapping[str, Any] | None = None) -> None:
        self.spec = spec
        self.preset = dict(preset) if preset is not None else load_preset(spec.preset)
        groups: dict = {}
        for index, gvf in enumerate(spec.gvfs):
            groups.setdefault(gvf.group_key(), []).append(index)
        self.groups = []  # (signals, cumulant signals, horde, indices into spec.gvfs)
        for indices in groups.values():
            first = spec.gvfs[indices[0]]
            members = [spec.gvfs[i] for i in indices]
            names, cumulants = [g.name for g in members], [g.cumulant for g in members]
            horde = Horde.from_preset(group_preset(self.preset, first, spec), names, cumulants)
            self.groups.append((first.signals, cumulants, horde, indices))
        self.names = [g.name for g in spec.gvfs]
        self.cumulant_names = [g.cumulant for g in spec.gvfs]
        self.gamma = np.array([g.gamma for g in spec.gvfs])
        self.updates = 0
        self._raw = np.zeros(len(self.names))

    def needed(self) -> list:
        """Every signal some GVF reads, as state or cumulant."""
        names = {s for g in self.spec.gvfs for s in (*g.signals, g.cumulant)}
        return sorted(names)

    def update(self, board: SignalBoard) -> bool:
        """One update of every GVF from the board's latest values; False (nothing done) while a signal is
        still missing."""
        if board.missing(self.needed()):
            return False
        for signals, cumulants, horde, indices in self.groups:
            horde.update(board.normalized(signals), board.raw(cumulants))
            self._raw[indices] = horde.predictions()
        self.updates += 1
        return True

    def reset(self) -> None:
        """Start new episodes: the next update only sets the state (after a gap in the signals)."""
        for _, _, horde, _ in self.groups:
            horde.reset()

    def predictions(self) -> np.ndarray:
        """Raw predictions P, in file order."""
        return self._raw.copy()

    def normalized(self) -> np.ndarray:
        """P (1 - gamma), in each cumulant's units."""
        return self._raw * (1.0 - self.gamma)

    def timescales(self) -> np.ndarray:
        return self.spec.update_period / (1.0 - self.gamma)

    # -- weights -------------------------------------------------------------------------------------------

    def save(self, path: str) -> tuple:
        """Write ``<path>.npz`` (weights) and ``<path>.json`` (coders, learners, names); returns both."""
        base = path[:-4] if path.endswith((".npz", ".json")) else path
        base = base[:-1] if base.endswith(".") else base
        meta = {
            "format": FORMAT,
            "update_period": self.spec.update_period,
            "updates": self.updates,
            "groups": [
                {"gvfs": [self.names[i] for i in indices], "signals": list(signals), "horde": horde.config()}
                for signals, _, horde, indices in self.groups
            ],
        }
        arrays = {
            f"group{k}_{key}": value
            for k, (_, _, horde, _) in enumerate(self.groups)
            for key, value in horde.state_dict().items()
        }
        with atomic_output(base + ".npz", ".npz") as partial, open(partial, "wb") as out:
            np.savez_compressed(out, **arrays)
        with atomic_output(base + ".json", ".json") as partial, open(partial, "w") as out:
            json.dump(meta, out, indent=1)
        return base + ".npz", base + ".json"

    def load(self, path: str) -> None:
        """Take the weights saved by :meth:`save` for the same GVFs (same names, signals and coders)."""
        base = path[:-4] if path.endswith(".npz") else (path[:-5] if path.endswith(".json") else path)
        problem = not_an_npz_archive(base + ".npz")
        if problem:
            raise ValueError(f"{base}.npz is not a GVF weights file: {problem}")
        try:
            with open(base + ".json") as f:
                meta = json.load(f)
            with np.load(base + ".npz", allow_pickle=False) as data:
                arrays = {k: data[k] for k in data.files}
        except (OSError, ValueError) as error:
            raise ValueError(f"cannot read GVF weights {base}.json/.npz: {error}") from error
        if meta.get("format") == _FORMAT_1:
            meta = _from_format_1(meta)
        if meta.get("format") != FORMAT:
            raise ValueError(f"{base}.json is not a GVF weights file (format {meta.get('format')!r})")
        if len(meta["groups"]) != len(self.groups):
            raise ValueError(
                f"{base}: {len(meta['groups'])} groups saved, the configuration has {len(self.groups)}"
            )
        loaded = []
        for k, (saved, (signals, cumulants, horde, indices)) in enumerate(zip(meta["groups"], self.groups)):
            names = [self.names[i] for i in indices]
            if saved["gvfs"] != names or saved["signals"] != list(signals):
                raise ValueError(
                    f"{base}: group {k} holds {saved['gvfs']} on {saved['signals']}, the "
                    f"configuration {names} on {list(signals)}"
                )
            if saved["horde"]["tiles"] != horde.coder.config():
                raise ValueError(f"{base}: group {k} was learned with another tile coder")
            prefix = f"group{k}_"
            group_arrays = {key[len(prefix) :]: v for key, v in arrays.items() if key.startswith(prefix)}
            loaded.append((signals, cumulants, Horde.from_arrays(saved["horde"], group_arrays), indices))
        self.groups = loaded
        self.updates = int(meta.get("updates", 0))


def _from_format_1(meta: dict) -> dict:
    """A format-1 file's contents as this format's: only the learners' step size was named otherwise."""
    groups = []
    for group in meta.get("groups", []):
        td = dict(group["horde"]["td"])
        td["step"] = td.pop("alpha")
        groups.append(dict(group, horde=dict(group["horde"], td=td)))
    return dict(meta, format=FORMAT, groups=groups)


def weights_exist(path: str) -> bool:
    base = path[:-4] if path.endswith(".npz") else path
    return os.path.isfile(base + ".npz") and os.path.isfile(base + ".json")
