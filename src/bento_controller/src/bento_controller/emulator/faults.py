"""The emulator's faults by name, and the ``kind[:id[:arg]]`` spelling of them on a command line.

The spelling is shared by ``--fault`` of the command line and ``~faults`` of the node.
"""

from __future__ import annotations

from typing import Any

FAULTS = ("missing", "restore", "alarm", "clear_alarm", "drop", "corrupt", "latency", "vanish", "clear")


def parse_fault(spec: str) -> dict[str, Any]:
    """``kind[:id[:arg]]`` as given to ``--fault``, into :meth:`DynamixelSim.inject` arguments.

    Examples: ``missing:3``, ``alarm:2:overload``, ``drop:1:5``, ``corrupt:0:-1``,
    ``latency:0.004``, ``vanish:2.5``, ``clear``.
    """
    parts = [p.strip() for p in spec.split(":")]
    kind = parts[0].lower()
    args: dict[str, Any] = {"fault": kind}
    try:
        if kind in ("latency", "vanish"):
            if len(parts) > 1:
                args["value"] = float(parts[1])
        else:
            if len(parts) > 1 and parts[1] not in ("", "*"):
                args["servo_id"] = int(parts[1])
            if len(parts) > 2:
                if kind in ("alarm", "clear_alarm"):
                    args["alarm"] = parts[2]
                else:
                    args["count"] = int(parts[2])
    except ValueError:
        raise ValueError(f"cannot parse fault {spec!r}; see --help for the syntax") from None
    if kind not in FAULTS:
        raise ValueError(f"unknown fault {kind!r} (known: {', '.join(FAULTS)})")
    return args
