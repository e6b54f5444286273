"""The glove feed wired to the bridge server: what cyberglove_server runs, settings in, records out.

Standard library and pyserial only, as the whole laptop side (it runs where the glove is plugged in).
"""

from __future__ import annotations

import logging
import os
from typing import Any

from cyberglove.bridge import protocol
from cyberglove.bridge.server import BridgeServer, ServerSettings
from cyberglove.calibration import load_calibration
from cyberglove.glove.feed import GloveFeed
from cyberglove.glove.reader import GloveInfo, ReaderSettings
from cyberglove.sample import CONDITION_NAMES, GLOVE_OK, SAMPLE_ERROR

log = logging.getLogger("cyberglove_server")


class GloveServer:
    """The glove feed wired to the bridge server."""

    def __init__(self, settings: dict[str, Any]) -> None:
        self.calibration = load_calibration(settings["calibration"])
        self.reader_settings = ReaderSettings(
            port=settings["glove"], baud_rate=int(settings["baud_rate"]), rate=float(settings["glove_rate"]),
            mode=settings["glove_mode"], status_byte=bool(settings["status_byte"]),
            timeout=float(settings["glove_timeout"]))
        self.server = BridgeServer(ServerSettings(
            host=settings["host"], port=int(settings["port"]), rate=float(settings["rate"]),
            allow=tuple(settings["allow"]), max_clients=int(settings["max_clients"]),
            idle_timeout=float(settings["idle_timeout"]), stall_timeout=float(settings["stall_timeout"]),
            max_queued=int(settings["max_queued"]), send_buffer=int(settings["send_buffer"]),
        ), self.describe)
        self.info: GloveInfo | None = None
        self.feed = GloveFeed(self.reader_settings, self.calibration, self.server.publish, self.on_condition,
                              self.on_open)
        self.port_file = settings["port_file"]

    def describe(self) -> dict[str, Any]:
        return {"sensors": list(self.feed.names), "glove_rate": self.reader_settings.rate,
                "calibration": self.calibration.id}

    def on_open(self, info: GloveInfo) -> None:
        self.info = info
        log.info("glove on %s: %d sensors, %g Hz, wrist toggle %s", self.reader_settings.port, info.sensors,
                 1.0 / info.period, "on" if info.wrist_toggle else "off")

    def on_condition(self, condition: int, text: str) -> None:
        if condition == SAMPLE_ERROR:
            log.debug("glove: %s", text)
        elif condition == GLOVE_OK:
            log.info("glove: %s", text)
        else:
            log.warning("glove: %s: %s", CONDITION_NAMES[condition], text)
        self.server.set_condition(condition, text)

    def start(self) -> None:
        host, port = self.server.start()
        log.info("serving %s version %d on %s:%d (calibration %s)", protocol.PROTOCOL_NAME, protocol.VERSION,
                 host, port, self.calibration.id)
        if host in ("0.0.0.0", "::"):
            log.info("listening on every interface: any computer on this network can read the glove")
        if self.port_file:
            tmp = self.port_file + ".tmp"
            with open(tmp, "w") as out:
                out.write(f"{port}\n")
            os.replace(tmp, self.port_file)
        self.feed.start()

    def stop(self) -> None:
        self.feed.stop()
        self.server.stop()
