"""The faults the emulator injects on request, by name, as the node's ~inject_fault service offers them.

Each request is checked and answered here as (success, message), so a wrong request is refused with
a reason, and the dispatch is tested without ROS.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from delsys_trigno.emulator.trigno_sim import TrignoSim
from delsys_trigno.protocol import STREAMS


@dataclass(frozen=True)
class FaultRequest:
    """The fields of InjectFault.srv: which fault, on which stream, for how long or how many bytes."""

    fault: str
    stream: str = "emg"
    duration: float = 0.0
    size: int = 0
    reply: str = ""
    sensors: tuple = ()
    value: float = 0.0


# What out_of_range makes a sensor read when no value is given [V]: far beyond any Trigno's +-11 mV.
ABSURD_EMG = 1000.0


def _close(sim: TrignoSim, req: FaultRequest) -> str:
    sim.close_connections()
    return "every connection dropped"


def _stall(sim: TrignoSim, req: FaultRequest) -> str:
    if not req.duration > 0:
        raise ValueError("a stall needs a positive duration")
    drop = req.fault == "stall_drop"
    sim.stall(req.duration, drop=drop)
    return f"{'frames lost' if drop else 'data held back'} for {req.duration:g} s"


def _split(sim: TrignoSim, req: FaultRequest) -> str:
    size = max(0, req.size)
    sim.split_writes(size)
    return f"writes cut into pieces of up to {size} bytes" if size else "writes whole again"


def _short_write(sim: TrignoSim, req: FaultRequest) -> str:
    sim.short_write(req.stream)
    return f"the next {req.stream} write stops inside a sample"


def _corrupt(sim: TrignoSim, req: FaultRequest) -> str:
    size = max(1, req.size)
    sim.corrupt(req.stream, size)
    return f"{size} bytes lost from the next {req.stream} write"


def _malformed_reply(sim: TrignoSim, req: FaultRequest) -> str:
    sim.inject_reply(req.reply.encode("utf-8"))
    return "the next command is answered with the given bytes"


def _trigger_stop(sim: TrignoSim, req: FaultRequest) -> str:
    sim.trigger_stop()
    return "streaming stopped, STOPPED pushed"


def _out_of_range(sim: TrignoSim, req: FaultRequest) -> str:
    if not req.duration > 0:
        raise ValueError("out_of_range needs a positive duration")
    sensors = tuple(req.sensors) or (1,)
    bad = [s for s in sensors if not 1 <= s <= len(sim.sensors)]
    if bad:
        raise ValueError(f"sensors {bad} out of 1..{len(sim.sensors)}")
    volts = abs(req.value) or ABSURD_EMG
    sim.out_of_range(sensors, req.duration, volts)
    return f"EMG of sensors {list(sensors)} at +-{volts:g} V for {req.duration:g} s"


FAULTS: dict[str, Callable[[TrignoSim, FaultRequest], str]] = {
    "close": _close,
    "stall": _stall,
    "stall_drop": _stall,
    "split": _split,
    "short_write": _short_write,
    "corrupt": _corrupt,
    "malformed_reply": _malformed_reply,
    "trigger_stop": _trigger_stop,
    "out_of_range": _out_of_range,
}


def inject(sim: TrignoSim, req: FaultRequest) -> tuple[bool, str]:
    """Inject one fault; (False, why) for an unknown fault or stream, or a wrong argument."""
    if req.stream not in STREAMS:
        return False, f"unknown stream {req.stream!r} (one of {', '.join(STREAMS)})"
    action = FAULTS.get(req.fault)
    if action is None:
        return False, f"unknown fault {req.fault!r} (one of {', '.join(FAULTS)})"
    try:
        detail = action(sim, req)
    except ValueError as exc:
        return False, str(exc)
    return True, f"{req.fault} injected: {detail}"
