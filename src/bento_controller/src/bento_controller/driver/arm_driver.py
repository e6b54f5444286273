"""The running driver: the bus and the configuration it runs, replaced whole on a reload or not at all.

A reload that changes only limits, speeds or rates is applied on the running bus (every joint then
holds). One that changes the port, the protocol or the servos restarts the bus; if the new bus does
not start, the old configuration is started again, so a bad reload never leaves the arm without a
driver.
"""

from __future__ import annotations

import logging
import threading
from typing import Callable

import dynamixel_sdk as sdk

from bento_common.errors import StartupError
from bento_controller.config import ArmConfig
from bento_controller.driver.bus import ServoBusDriver
from bento_controller.driver.bus_state import BusSnapshot

LOG = logging.getLogger("bento_controller.driver")


class ArmDriver:
    """Owns the one :class:`ServoBusDriver` of the node; ``reload`` swaps it under a lock."""

    def __init__(self, arm: ArmConfig, connect_timeout: float,
                 on_publish: Callable[[BusSnapshot], None] | None = None,
                 port_factory: Callable[[str], sdk.PortHandler] = sdk.PortHandler):
        self.connect_timeout = connect_timeout
        self._on_publish = on_publish
        self._port_factory = port_factory
        self.lock = threading.Lock()
        self.arm = arm
        self.bus = self._start(arm)  # StartupError when the arm is not there as configured

    def _start(self, arm: ArmConfig) -> ServoBusDriver:
        bus = ServoBusDriver(arm, on_publish=self._on_publish, port_factory=self._port_factory)
        bus.connect(self.connect_timeout)
        bus.start()
        LOG.info("%d servos on %s (Protocol %.1f, %d bps), %.0f Hz bus loop, %.0f Hz state, "
                 "shutdown behaviour: %s", len(arm.joints), arm.bus.port, arm.bus.protocol, arm.bus.baud,
                 arm.bus.loop_rate, arm.bus.publish_rate, arm.bus.shutdown)
        return bus

    def reload(self, arm: ArmConfig) -> tuple[bool, str]:
        """Run ``arm`` instead of the current configuration; on failure the old one keeps running."""
        with self.lock:
            if self.bus.can_reconfigure(arm):
                ok, message = self.bus.reconfigure(arm)
            else:
                self.bus.stop(shutdown="hold")
                try:
                    self.bus = self._start(arm)
                    ok, message = True, "bus restarted with the new configuration"
                except StartupError as exc:
                    LOG.error("new configuration failed, back to the old one: %s", exc)
                    try:
                        self.bus = self._start(self.arm)
                    except StartupError as again:
                        return False, f"{exc}; the old configuration failed too: {again}"
                    return False, str(exc)
            if ok:
                self.arm = arm
            return ok, message

    def stop(self) -> str:
        return self.bus.stop()
