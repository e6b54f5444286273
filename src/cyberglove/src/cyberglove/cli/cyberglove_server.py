"""cyberglove_server: read the glove, calibrate, and serve the bridge protocol (default port 5050).

Runs where the glove is plugged in (in the lab, a Windows laptop) with Python 3.8+ and pyserial only:
    python -m cyberglove.cli.cyberglove_server --glove COM3 --calibration right_hand.cal
(``rosrun cyberglove cyberglove_server`` where ROS is).
Settings come from the command line, or from a JSON file (``--config``) whose keys are the long
option names with underscores; the command line wins.
"""

from __future__ import annotations

import argparse
import json
import logging
import signal
import sys
import threading
from typing import Any

from cyberglove.bridge import protocol
from cyberglove.bridge.glove_server import GloveServer, log
from cyberglove.calibration import CalibrationError

DEFAULTS: dict[str, Any] = {
    "glove": None, "baud_rate": 115200, "glove_rate": 100.0, "glove_mode": "stream", "status_byte": True,
    "glove_timeout": 0.5, "calibration": None, "host": "0.0.0.0", "port": protocol.DEFAULT_PORT,
    "rate": 25.0, "allow": [], "max_clients": 8, "idle_timeout": 30.0, "stall_timeout": 10.0,
    "max_queued": 25, "send_buffer": 8192,
    "port_file": None, "log_level": "info",
}


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="cyberglove_server", description=__doc__.split("\n")[0],
                                argument_default=argparse.SUPPRESS)
    p.add_argument("--config", help="JSON file with any of the settings below")
    p.add_argument("--glove", help="the glove's serial port (COM3, /dev/ttyUSB0, or a pyserial URL)")
    p.add_argument("--baud-rate", type=int, help="serial baud rate (default 115200)")
    p.add_argument("--glove-rate", type=float, help="glove sample rate [Hz] (default 100)")
    p.add_argument("--glove-mode", choices=("stream", "poll"), help="S streaming (default) or G polling")
    p.add_argument("--no-status-byte", dest="status_byte", action="store_false",
                   help="do not ask the glove for its status byte")
    p.add_argument("--glove-timeout", type=float, help="[s] a glove reply slower than this is missing")
    p.add_argument("--calibration", help="sr_cyberglove .cal/.xml or gain/offset .json calibration file")
    p.add_argument("--host", help="address to listen on (default 0.0.0.0: every interface)")
    p.add_argument("--port", type=int, help="TCP port (default 5050; 0 picks a free one)")
    p.add_argument("--rate", type=float, help="records per second to each client [Hz] (default 25)")
    p.add_argument("--allow", action="append", help="client address or network allowed (repeatable)")
    p.add_argument("--max-clients", type=int, help="clients served at once (default 8)")
    p.add_argument("--idle-timeout", type=float, help="[s] close a connection with no command this long")
    p.add_argument("--stall-timeout", type=float, help="[s] close a client that reads nothing this long")
    p.add_argument("--max-queued", type=int, help="records queued per client before its samples drop (25)")
    p.add_argument("--send-buffer", type=int, help="[bytes] kernel send buffer per client (default 8192)")
    p.add_argument("--port-file", help="write the bound port to this file once listening")
    p.add_argument("--log-level", choices=("debug", "info", "warning", "error"))
    return p


def settings_from(argv: list[str]) -> dict[str, Any]:
    # roslaunch appends __name:= and __log:= arguments; they are not ours.
    args = vars(build_parser().parse_args([a for a in argv if not a.startswith("__")]))
    settings = dict(DEFAULTS)
    config = args.pop("config", None)
    if config:
        try:
            with open(config) as stream:
                data = json.load(stream)
        except (OSError, ValueError) as error:
            raise SystemExit(f"cyberglove_server: cannot read --config {config}: {error}") from None
        unknown = sorted(set(data) - set(DEFAULTS)) if isinstance(data, dict) else ["(not a mapping)"]
        if unknown:
            raise SystemExit(f"cyberglove_server: {config}: unknown settings {', '.join(unknown)}")
        settings.update(data)
    settings.update(args)
    for required in ("glove", "calibration"):
        if not settings[required]:
            raise SystemExit(f"cyberglove_server: --{required} is required")
    return settings


def main(argv: list[str] | None = None) -> int:
    settings = settings_from(sys.argv[1:] if argv is None else argv)
    logging.basicConfig(level=getattr(logging, settings["log_level"].upper()),
                        format="%(asctime)s %(name)s %(levelname)s: %(message)s")
    try:
        glove_server = GloveServer(settings)
        glove_server.start()
    except CalibrationError as error:
        log.error("%s", error)
        return 2
    except (ValueError, OSError) as error:
        log.error("cannot start: %s", error)
        return 2
    done = threading.Event()

    def request_stop(signum: int, _frame: Any) -> None:
        log.info("signal %d: stopping", signum)
        done.set()

    signal.signal(signal.SIGINT, request_stop)
    signal.signal(signal.SIGTERM, request_stop)
    while not done.wait(0.5):
        pass
    glove_server.stop()
    log.info("stopped")
    return 0


if __name__ == "__main__":
    sys.exit(main())
