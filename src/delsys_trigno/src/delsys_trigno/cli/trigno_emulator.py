"""trigno_emulator: a Trigno base station on this computer, without ROS.

    rosrun delsys_trigno trigno_emulator --help
    python -m delsys_trigno.cli.trigno_emulator --help     (the same, where the workspace is on PYTHONPATH)

Ports, the start delay and the roll profile default to those of the shipped preset
(config/trigno_sim.yaml); the sensors are all paired, in EMG mode unless named as IMU or
orientation sensors.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

from bento_common.launcher import serve_until_stop_signal
from delsys_trigno.emulator.sensors import sensors_from_config
from delsys_trigno.emulator.settings import DEFAULTS
from delsys_trigno.emulator.trigno_sim import TrignoSim
from delsys_trigno.protocol import SENSOR_COUNT, STREAMS


def _parse_levels(items: Sequence[str]) -> dict[int, float]:
    levels = {}
    for item in items:
        sensor, _, level = item.partition("=")
        levels[int(sensor)] = float(level)
    return levels


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="trigno_emulator",
        description="Emulate a Trigno base station (TCU SDK server).",
    )
    parser.add_argument("--host", default=DEFAULTS["host"])
    parser.add_argument("--command-port", type=int, default=DEFAULTS["command_port"])
    for name in STREAMS:
        option = "--{}-port".format(name.replace("_", "-"))
        parser.add_argument(option, type=int, default=DEFAULTS[f"{name}_port"])
    parser.add_argument("--signal", default="synthetic", choices=["synthetic", "counter", "file"])
    parser.add_argument("--file", default="", help=".npz (array 'emg', volts) or .csv of EMG channels")
    parser.add_argument("--activation", nargs="*", default=[], metavar="SENSOR=LEVEL")
    parser.add_argument("--imu-sensor", type=int, action="append", default=[], help="sensor in EMG+IMU mode")
    parser.add_argument("--orientation-sensor", type=int, action="append", default=[])
    roll = DEFAULTS["synthetic"]["roll"]
    parser.add_argument(
        "--roll-amplitude", type=float, default=roll["amplitude_deg"], help="deg, for orientation/IMU sensors"
    )
    parser.add_argument("--roll-period", type=float, default=roll["period"], help="s")
    parser.add_argument("--split-writes", type=int, default=0, metavar="BYTES", help="fault: write in pieces")
    parser.add_argument(
        "--start-delay", type=float, default=DEFAULTS["start_delay"], help="s from START to the first sample"
    )
    args = parser.parse_args(argv)
    entries = []
    for n in range(1, SENSOR_COUNT + 1):
        if n in args.orientation_sensor:
            entries.append({"sensor": n, "type": "L", "mode": 66})
        elif n in args.imu_sensor:
            entries.append({"sensor": n, "type": "L", "mode": 65})
        else:
            entries.append({"sensor": n, "type": "D", "mode": 40})
    rolled = list(args.imu_sensor) + list(args.orientation_sensor)
    config = {
        "activation": _parse_levels(args.activation),
        "roll": {"sensors": rolled, "amplitude_deg": args.roll_amplitude, "period": args.roll_period},
    }
    ports = {name: getattr(args, f"{name}_port") for name in STREAMS}
    sim = TrignoSim(
        args.host, args.command_port, ports, sensors_from_config(entries), args.signal, config, args.file
    )
    sim.start_delay = args.start_delay
    sim.split_writes(args.split_writes)
    sim.start()
    listening = ", ".join(f"{name} {port}" for name, port in sim.ports.items())
    serve_until_stop_signal(f"trigno_sim listening on {listening}", sim.stop)
    return 0


if __name__ == "__main__":
    sys.exit(main())
