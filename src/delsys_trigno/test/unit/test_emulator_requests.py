"""The emulator node's logic without ROS: its settings, the fault dispatch and the signal-control requests."""

from __future__ import annotations

import pytest

from delsys_trigno.config import preset_path
from delsys_trigno.emulator import control, faults
from delsys_trigno.emulator.settings import DEFAULTS, read_file, settings_from_params, sim_from_settings
from delsys_trigno.emulator.trigno_sim import TrignoSim


class RecordingSim:
    """Stands in for TrignoSim where only the calls a request makes matter."""

    def __init__(self) -> None:
        self.calls: list = []
        self.sensors = [None] * 16

    def __getattr__(self, name: str):
        return lambda *args, **kwargs: self.calls.append((name, args, kwargs))


@pytest.mark.parametrize(
    ("request_", "call"),
    [
        (faults.FaultRequest("close"), ("close_connections", (), {})),
        (faults.FaultRequest("stall", duration=1.5), ("stall", (1.5,), {"drop": False})),
        (faults.FaultRequest("stall_drop", duration=0.5), ("stall", (0.5,), {"drop": True})),
        (faults.FaultRequest("split", size=37), ("split_writes", (37,), {})),
        (faults.FaultRequest("split", size=-3), ("split_writes", (0,), {})),
        (faults.FaultRequest("short_write", stream="acc"), ("short_write", ("acc",), {})),
        (faults.FaultRequest("corrupt", size=0), ("corrupt", ("emg", 1), {})),
        (faults.FaultRequest("malformed_reply", reply="\u00ff"), ("inject_reply", ("\u00ff".encode(),), {})),
        (faults.FaultRequest("trigger_stop"), ("trigger_stop", (), {})),
    ],
)
def test_each_fault_reaches_the_emulator(request_: faults.FaultRequest, call: tuple) -> None:
    sim = RecordingSim()
    success, message = faults.inject(sim, request_)
    assert success, message
    assert message.startswith(f"{request_.fault} injected")
    assert sim.calls == [call]


@pytest.mark.parametrize(
    ("request_", "why"),
    [
        (faults.FaultRequest("explode"), "unknown fault 'explode' (one of close, stall"),
        (faults.FaultRequest("corrupt", stream="optical"), "unknown stream 'optical' (one of emg, acc"),
        (faults.FaultRequest("stall", duration=0.0), "a stall needs a positive duration"),
        (faults.FaultRequest("stall_drop", duration=-1.0), "a stall needs a positive duration"),
    ],
)
def test_wrong_fault_requests_are_refused_and_change_nothing(request_: faults.FaultRequest, why: str) -> None:
    sim = RecordingSim()
    success, message = faults.inject(sim, request_)
    assert not success and message.startswith(why)
    assert sim.calls == []


def test_every_fault_name_is_a_method_of_the_real_emulator() -> None:
    sim = TrignoSim()
    for name in faults.FAULTS:
        assert faults.inject(sim, faults.FaultRequest(name, duration=0.1, size=2, reply="x"))[0], name


def test_signal_control_requests() -> None:
    sim = TrignoSim()
    assert control.set_activation(sim, [3, 4], [1.0, 0.5]) == (True, "activation set for sensors [3, 4]")
    assert control.set_activation(sim, [3], [0.2, 0.4]) == (False, "sensors and levels differ in length")
    success, message = control.set_activation(sim, [3], [2.0])
    assert not success and "within [0, 1]" in message
    assert control.set_roll(sim, 5, 0.4, False) == (True, "roll held at 0.400 rad")
    assert control.set_roll(sim, 5, 0.0, True) == (True, "roll released")
    assert control.set_roll(sim, 17, 0.0, False) == (False, "sensor 17 out of 1..16")


def test_the_shipped_preset_describes_the_thesis_set_up() -> None:
    assert read_file(preset_path("trigno_sim.yaml")) == DEFAULTS
    sim = sim_from_settings(settings_from_params({"command_port": 0}))
    assert [n for n, s in enumerate(sim.sensors, 1) if s.paired] == [1, 2, 3, 4, 5]
    assert sim.sensors[4].mode == 66
    assert sim._requested["command"] == 0 and sim._requested["emg"] == DEFAULTS["emg_port"]


def test_parameters_left_out_take_the_preset_value() -> None:
    values = settings_from_params({"signal": "counter"})
    assert values["signal"] == "counter" and values["command_port"] == DEFAULTS["command_port"]
    assert values["sensors"] == DEFAULTS["sensors"]


def test_every_problem_is_named_in_the_order_of_the_parameters(refusal) -> None:
    params = {
        "command_port": -1,
        "sensors": [{"sensor": 1, "mode": 41}, {"sensor": 1, "type": "Q"}],
        "signal": "file",
        "synthetic": {"band_hz": [450.0, 20.0], "activation": {1: 1.5, 20: 0.5}, "rest_rmss": 1e-6},
    }
    lines = refusal(settings_from_params, params, "/trigno_sim").splitlines()
    assert lines[0] == "invalid trigno_sim parameters /trigno_sim:"
    assert lines[1:] == [
        "  ~command_port: -1 is not a TCP port number (0-65535, 0 = any free port)",
        "  ~sensors[0].mode: 41 is not a sensor mode (3, 7, 40, 65, 66, 609)",
        "  ~sensors[1].sensor: sensor 1 is listed twice",
        "  ~sensors[1].type: 'Q' is not a sensor type (A, D, K, L, O)",
        "  ~signal_file: signal: file needs the path of an .npz or .csv",
        "  ~synthetic.band_hz: the low edge must be below the high one, got [450.0, 20.0]",
        "  ~synthetic.activation.1: an activation is a number in [0, 1], got 1.5",
        "  ~synthetic.activation.20: 20 is not a sensor number (1-16)",
        "  ~synthetic.rest_rmss: unknown key",
    ]


def test_a_wrong_preset_file_is_named(preset_problems) -> None:
    path, message = preset_problems("sim.yaml", "start_delay: -0.5\nsignal: noise\n", read_file)
    assert f"invalid trigno_sim preset {path}:" in message
    assert "start_delay: must be at least 0, got -0.5" in message
    assert "signal: 'noise' is not one of 'synthetic', 'counter', 'file'" in message
