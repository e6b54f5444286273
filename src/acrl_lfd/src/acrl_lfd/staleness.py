"""The stale-input rule of the live parts (the policy node, the GVF node, the demonstration mapping).

An input that has not arrived for longer than its ``stale_timeout`` [s] is stale: what depends on it
stops (zero velocity, learning paused, no target) rather than acting on its last value held forever.
Every part names the setting ``stale_timeout`` and checks it and applies the rule here, so that the rule
reads the same wherever it holds.
"""

from __future__ import annotations

import math
from typing import Any, Iterable, Mapping


def checked_stale_timeout(value: Any) -> float:
    """``value`` as a stale timeout [s]: a finite number > 0, or a ValueError naming the setting."""
    try:
        timeout = float(value)
    except (TypeError, ValueError):
        timeout = math.nan
    if not (timeout > 0.0 and math.isfinite(timeout)):
        raise ValueError(f"stale_timeout must be a number of seconds > 0, got {value!r}")
    return timeout


def is_stale(arrived: float, now: float, timeout: float) -> bool:
    """Whether an input that last arrived at ``arrived`` [s] (-inf: never) is stale at ``now``."""
    return now - arrived > timeout


def stale_inputs(arrived: Mapping[str, float], now: float, timeout: float, names: Iterable[str]) -> list[str]:
    """The ``names`` whose input (last arrival in ``arrived`` [s]) is stale at ``now``."""
    return [name for name in names if is_stale(arrived[name], now, timeout)]
