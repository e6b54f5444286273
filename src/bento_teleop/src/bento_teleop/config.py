"""What the teleoperation presets share: the settings both mappings have, and the rules' building blocks.

Both presets (``config/bento_trigno.yaml``, ``config/bento_cyberglove.yaml``) say how often a command
is sent (``rate``) and when the input is too old to drive the arm (``stale_timeout``); each setting is
checked here, once, the same way for both. The rules of ``bento_common.validation`` also run on data
the schema refused, so the helpers below test types themselves.
"""

from __future__ import annotations

import math
from typing import Any, Iterator, Mapping

from bento_common.validation import POSITIVE, Problem

#: JointCommand publish rate [Hz].
RATE = {**POSITIVE, "message": "must be > 0 Hz, got {value!r}"}
#: Input older than this [s] is stale: the mapping stops driving the arm until fresh input comes.
STALE_TIMEOUT = {**POSITIVE, "message": "must be > 0 s, got {value!r}"}


def real(value: Any) -> bool:
    """A finite number (not a bool): a value a rule may compare."""
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def entries(data: Any, key: str) -> list[tuple[int, Mapping[str, Any]]]:
    """(index, entry) of each mapping in the list ``data[key]``; nothing when it is not a list."""
    found = data.get(key) if isinstance(data, Mapping) else None
    if not isinstance(found, list):
        return []
    return [(i, entry) for i, entry in enumerate(found) if isinstance(entry, Mapping)]


def ordered_pair(entry: Mapping[str, Any], path: tuple, low: str, high: str) -> Iterator[Problem]:
    """``entry[high]`` must exceed ``entry[low]`` (a max above its threshold or min)."""
    lo, hi = entry.get(low), entry.get(high)
    if real(lo) and real(hi) and not hi > lo:
        yield Problem((*path, high), f"{hi!r} must be greater than {low} {lo!r}")


class FirstUse:
    """Where a name was first seen, so its second use can say where the first one is."""

    def __init__(self) -> None:
        self._where: dict[str, str] = {}

    def again(self, name: Any, where: str) -> str | None:
        """Where ``name`` was seen before (None the first time; ``where`` is then remembered)."""
        if not isinstance(name, str):
            return None
        if name in self._where:
            return self._where[name]
        self._where[name] = where
        return None
