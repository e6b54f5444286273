"""The emulator's faults by name, the ``kind[:id[:arg]]`` spelling of them on a command line, and
what each does to the bus.

The spelling is shared by ``--fault`` of the command line and ``~faults`` of the node.
"""

from __future__ import annotations

from typing import Any

from bento_controller.emulator.bus_emulator import EmulatedServoBus
from bento_controller.servo_errors import ALARMS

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


def apply_bus_fault(bus: EmulatedServoBus, fault: str, target: int | None, alarm: str, count: int,
                    value: float) -> str | None:
    """Apply a fault that lives on the bus (not on its port); its summary, or None for ``vanish``
    and ``clear``, which the port's owner handles. ``target`` None means every servo."""
    if target is not None:
        bus.servo(target)  # KeyError for an unknown ID
    if fault == "missing":
        bus.remove_servo(_need(target, fault))
        return f"servo {target} no longer answers"
    if fault == "restore":
        bus.restore_servo(_need(target, fault))
        return f"servo {target} answers again"
    if fault == "alarm":
        if alarm not in ALARMS:
            raise ValueError(f"alarm must be one of {', '.join(ALARMS)}, got {alarm!r}")
        bus.inject_alarm(_need(target, fault), alarm)
        return f"servo {target}: {alarm} alarm raised"
    if fault == "clear_alarm":
        ids = [s.id for s in bus.servos] if target is None else [target]
        for sid in ids:
            bus.clear_alarm(sid, alarm or None)
        return f"alarms {alarm or 'all'} cleared on servo(s) {ids}"
    if fault in ("drop", "corrupt"):
        (bus.drop_replies if fault == "drop" else bus.corrupt_replies)(target, count)
        verb = "dropping" if fault == "drop" else "corrupting"
        return f"{verb} {'all' if count < 0 else count} replies of {_who(target)}"
    if fault == "latency":
        bus.set_latency(value)
        return f"reply latency {value * 1000.0:.1f} ms"
    if fault == "clear":
        bus.clear_faults()
        return None
    if fault != "vanish":
        raise ValueError(f"unknown fault {fault!r} (known: {', '.join(FAULTS)})")
    return None


def _need(servo_id: int | None, fault: str) -> int:
    if servo_id is None:
        raise ValueError(f"fault {fault!r} needs a servo ID")
    return servo_id


def _who(servo_id: int | None) -> str:
    return "every servo" if servo_id is None else f"servo {servo_id}"
