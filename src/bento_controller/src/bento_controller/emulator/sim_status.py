"""The emulator's /diagnostics entry: WARN while any fault is injected, so a test run shows it."""

from __future__ import annotations

from typing import Any, Mapping

from bento_common.diagnostics import OK, WARN, Status

STATS = ("packets", "replies", "bytes_in", "bytes_out", "resyncs", "reopens")


def sim_status(snapshot: Mapping[str, Any], hardware_id: str) -> Status:
    """One status from a :meth:`DynamixelSim.snapshot`: its counters and the faults in force."""
    alarms = {servo_id: s["alarms"] for servo_id, s in snapshot["servos"].items() if s["alarms"]}
    faulty = bool(snapshot["missing"] or alarms or snapshot["latency_s"] or snapshot["vanished"])
    status = Status("dynamixel_sim: servo bus", WARN if faulty else OK,
                    "faults injected" if faulty else "emulating", hardware_id)
    for key in STATS:
        status.add(key, snapshot["stats"][key])
    status.add("missing", str(snapshot["missing"]))
    status.add("alarms", str(alarms))
    status.add("latency_ms", f"{snapshot['latency_s'] * 1000.0:.1f}")
    status.add("vanished", str(snapshot["vanished"]))
    return status
