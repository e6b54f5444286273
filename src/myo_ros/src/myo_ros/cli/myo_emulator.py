"""myo_emulator: an emulated BLED112 + Myo on a pseudo-terminal, until Ctrl-C.

    rosrun myo_ros myo_emulator [--signal synthetic|counter|file] [--signal-file F] [--link PATH]
    python -m myo_ros.cli.myo_emulator ...     (the same, where the workspace is on PYTHONPATH)

It prints the device path to give a client (``--link`` also makes a symbolic link to it).
"""

from __future__ import annotations

import argparse
import os

from bento_common.launcher import serve_until_stop_signal
from myo_ros.emulator.dongle_sim import DongleSim
from myo_ros.emulator.myo_model import MyoModel
from myo_ros.emulator.signals import make_source


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="myo_emulator", description=__doc__.splitlines()[0])
    parser.add_argument("--signal", default="synthetic", choices=("synthetic", "counter", "file"))
    parser.add_argument("--signal-file", default="", help="(n, 8) EMG samples at 200 Hz: .npy, .npz or .csv")
    parser.add_argument("--address", default="FA:3A:9A:16:C4:12", help="the armband's Bluetooth address")
    parser.add_argument("--firmware", default="1.5.1970.2", help="major.minor.patch.hardware (0.x: legacy)")
    parser.add_argument("--classifier-bytes", type=int, default=6, choices=(3, 6))
    parser.add_argument("--link", default="", help="also make this symbolic link to the device")
    args = parser.parse_args(argv)
    firmware = tuple(int(p) for p in args.firmware.split("."))
    if len(firmware) != 4:
        parser.error("--firmware has four numbers, e.g. 1.5.1970.2")
    try:
        source = make_source(args.signal, args.signal_file)
    except ValueError as error:
        parser.error(str(error))
    sim = DongleSim(source, address=args.address, model=MyoModel(firmware=firmware),
                    classifier_bytes=args.classifier_bytes)
    if args.link:
        if os.path.lexists(args.link):
            os.remove(args.link)
        os.symlink(sim.device, args.link)
    sim.start()
    link = f" (link {args.link})" if args.link else ""
    serve_until_stop_signal(f"myo_sim: BLED112 with a Myo {args.address} on {sim.device}{link}", sim.stop)
    if args.link and os.path.islink(args.link):
        os.remove(args.link)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
