"""The servo-bus emulator: simulated MX servos behind a pseudo-terminal that ``dynamixel_sdk`` opens.

Start it with an arm configuration and point the driver (or any Dynamixel tool) at ``sim.port``::

    sim = DynamixelSim.from_arm_config("config/bento_arm.yaml", link="ttyBENTO")
    sim.start()
    ...                      # PortHandler("ttyBENTO") talks to five servos
    sim.inject("alarm", servo_id=2, alarm="overload")
    sim.stop()

or from a shell: ``rosrun bento_controller dynamixel_sim_cli --config config/bento_arm.yaml``
(:mod:`bento_controller.cli.dynamixel_sim`).

Wire time. Replies are held back until they would have finished arriving on a real half-duplex
bus (:mod:`bento_controller.emulator.wire_time`): sync write + bulk read of five servos at 1 Mbps
takes the ~1.4 ms it takes on the wire, not the ~0.2 ms of the pty. USB adapter latency is not
modelled (add it with the ``latency`` fault).

Faults: ``missing`` (a servo stops answering), ``alarm`` (overload, overheat, voltage, angle, ...),
``drop`` and ``corrupt`` (the next replies are lost or fail their checksum), ``latency`` (extra
delay before every reply) and ``vanish`` (the port disappears as an unplugged adapter does: the
pty is closed, so the client's next read or write fails with EIO, and the link is removed; with a
reappear delay a fresh pty shows up behind the same link). ``clear`` undoes them all.
"""

from __future__ import annotations

import contextlib
import ctypes
import errno
import logging
import os
import select
import sys
import threading
import time
from typing import Any, Callable, Sequence

from bento_controller.emulator import protocol as pr
from bento_controller.emulator.bus_emulator import EmulatedServoBus
from bento_controller.emulator.faults import apply_bus_fault
from bento_controller.emulator.pty_port import (
    EmulatedPort,
    close_quietly,
    make_link,
    open_raw_pty,
    remove_link,
)
from bento_controller.emulator.wire_time import ReplySchedule

LOG = logging.getLogger(__name__)

ADVANCE_PERIOD_S = 0.002  # moving servos are moved forward at least this often
IDLE_PERIOD_S = 0.02  # and resting ones (temperature, realtime tick) at least this often
DISPATCH_ADVANCE_S = 0.001  # state older than this is brought up to date before answering
IDLE_RESYNC_S = 0.003  # held bytes this old with no new input are rescanned as garbage
PR_SET_TIMERSLACK = 29  # prctl option (linux/prctl.h)
TIMER_SLACK_NS = 1000


class DynamixelSim(EmulatedPort):
    """A :class:`EmulatedServoBus` on a pseudo-terminal, served by one background thread.

    ``link``: a path to symlink to the pty (an existing symlink there is replaced; any other file
    is left alone and is an error). ``wire_time``: hold replies back for the modelled bus time
    (False answers as fast as the pty allows). All public methods are thread-safe.
    """

    def __init__(self, bus: EmulatedServoBus, link: str | None = None, wire_time: bool = True):
        self.bus = bus
        self.link = link
        self.wire_time = bool(wire_time)
        self.lock = threading.RLock()
        self.slave_path: str | None = None
        self.vanished = False
        self.stats = {"packets": 0, "replies": 0, "bytes_in": 0, "bytes_out": 0, "resyncs": 0, "reopens": 0}
        self.replies = ReplySchedule()
        self.lateness = self.replies.lateness
        self._last_loop = 0.0
        self._master: int | None = None
        self._slave: int | None = None
        self._wake_r, self._wake_w = os.pipe()
        self._thread: threading.Thread | None = None
        self._running = False
        self._parser = pr.PacketParser(bus.protocol)
        self._last_advance = 0.0
        self._last_rx = 0.0
        self._reappear_at: float | None = None
        self._vanish_request: tuple[float | None, threading.Event] | None = None
        self._listeners: list[Callable[[str], None]] = []

    @classmethod
    def from_arm_config(
        cls,
        config: Any,
        link: str | None = None,
        wire_time: bool = True,
        **bus_options: Any,
    ) -> DynamixelSim:
        """Servos for every joint of an arm configuration (path, mapping or ``ArmConfig``); the
        ``bus_options`` are :meth:`EmulatedServoBus.from_arm_config`'s ``protocol`` and
        ``return_delay_us``."""
        return cls(EmulatedServoBus.from_arm_config(config, **bus_options), link=link, wire_time=wire_time)

    # ------------------------------------------------------------------ lifecycle
    def wait_until_quiet(self, quiet_s: float, timeout_s: float) -> bool:
        """Block until no byte has arrived for ``quiet_s`` (True), or ``timeout_s`` has passed (False).

        A real adapter outlives the driver talking through it. roslaunch stops every node at once,
        so the node waits for its client to fall silent before it closes the pty: the driver's
        shutdown behaviour (hold or torque off) still reaches the servos, and the driver does not
        see its port vanish.
        """
        deadline = time.monotonic() + timeout_s
        while True:
            with self.lock:
                idle = time.monotonic() - self._last_rx
            remaining = deadline - time.monotonic()
            if idle >= quiet_s:
                return True
            if remaining <= 0:
                return False
            time.sleep(min(quiet_s - idle, remaining))

    def on_port_change(self, callback: Callable[[str], None]) -> None:
        """Call ``callback(slave_path)`` whenever a pty is (re)created ('' when the port vanishes)."""
        self._listeners.append(callback)

    def start(self) -> str:
        """Create the pty, start serving and return :attr:`port`."""
        with self.lock:
            if self._running:
                return self.port
            if self._wake_r < 0:  # started again after stop()
                self._wake_r, self._wake_w = os.pipe()
            self._open_pty()
            now = time.monotonic()
            self._last_advance = now
            self.replies.reset(now)
            self._running = True
        self._thread = threading.Thread(target=self._serve, name="dynamixel_sim", daemon=True)
        self._thread.start()
        return self.port

    def stop(self) -> None:
        """Stop serving, close the pty and remove the link."""
        with self.lock:
            self._running = False
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout=5.0)
            self._thread = None
        with self.lock:
            self._close_pty()
            remove_link(self.link)
        close_quietly(self._wake_r, self._wake_w)
        self._wake_r = self._wake_w = -1

    def _open_pty(self) -> None:
        self._master, self._slave, self.slave_path = open_raw_pty()
        self._parser.clear()
        self.replies.clear()
        self.vanished = False
        if self.link:
            make_link(self.link, self.slave_path)
        LOG.info("servo bus on %s%s", self.slave_path, f" (linked as {self.link})" if self.link else "")
        for callback in self._listeners:
            callback(self.slave_path)

    def _close_pty(self) -> None:
        close_quietly(self._master, self._slave)
        self._master = self._slave = None

    def _wake(self) -> None:
        if self._wake_w >= 0:
            with contextlib.suppress(OSError):
                os.write(self._wake_w, b"x")

    # ------------------------------------------------------------------ faults
    def vanish(self, reappear_after: float | None = None) -> None:
        """Close the pty (the client sees EIO) and remove the link; optionally come back later.

        The serving thread closes the descriptors itself, so it never reads a number the kernel has
        already handed to someone else; this call returns once the port is gone.
        """
        done = threading.Event()
        with self.lock:
            self._vanish_request = (reappear_after, done)
            serving = self._running and self._thread is not None
        if serving:
            self._wake()
            done.wait(timeout=5.0)
        else:
            self._do_vanish()

    def _do_vanish(self) -> None:
        request = self._vanish_request
        self._vanish_request = None
        if request is None:
            return
        reappear_after, done = request
        self._close_pty()
        remove_link(self.link)
        self.vanished = True
        self.slave_path = None
        self._reappear_at = None if reappear_after is None else time.monotonic() + max(0.0, reappear_after)
        done.set()
        LOG.warning(
            "servo bus port vanished%s",
            "" if reappear_after is None else f"; it reappears in {reappear_after:.2f} s",
        )
        for callback in self._listeners:
            callback("")

    def reappear(self) -> str:
        """Bring a vanished port back (a new pty behind the same link)."""
        with self.lock:
            self._reappear_at = None
            if self._master is None:
                self._open_pty()
                self.stats["reopens"] += 1
            port = self.port
        self._wake()
        return port

    def inject(
        self, fault: str, servo_id: int = 0, alarm: str = "", count: int = 1, value: float = 0.0
    ) -> str:
        """Apply one fault by name (the CLI ``--fault`` and the ROS service use this); returns a summary.

        ``servo_id`` 0 means every servo (``drop``, ``corrupt``, ``clear_alarm``); ``count`` is the
        number of replies to drop/corrupt (-1 = until cleared, 0 = 1); ``value`` is the latency [s]
        or the vanish reappear delay [s] (<= 0: stays gone). ValueError on a bad request.
        """
        fault = fault.strip().lower()
        target = None if servo_id == 0 else int(servo_id)
        count = 1 if count == 0 else int(count)
        with self.lock:
            summary = apply_bus_fault(self.bus, fault, target, alarm, count, value)
            reopen = fault == "clear" and self._master is None
        if summary is not None:
            return summary
        if fault == "vanish":
            self.vanish(value if value > 0 else None)
            return "port vanished" + (f", back in {value:.2f} s" if value > 0 else "")
        if reopen:
            self.reappear()
        return "all faults cleared"

    # ------------------------------------------------------------------ the serving thread
    def _serve(self) -> None:
        _tighten_timer_slack()
        while True:
            with self.lock:
                if not self._running:
                    return
                if self._vanish_request is not None:
                    self._do_vanish()
                master = self._master
                now = time.monotonic()
                if self._last_loop:
                    self.replies.awake(now - self._last_loop)
                self._last_loop = now
                if master is None and self._reappear_at is not None and now >= self._reappear_at:
                    self._reappear_at = None
                    self._open_pty()
                    self.stats["reopens"] += 1
                    master = self._master
                self._advance(now)
                self._flush_due(now)
                timeout = self._next_timeout(now)
            fds = [self._wake_r] if master is None else [self._wake_r, master]
            try:
                readable, _, _ = select.select(fds, [], [], timeout)
            except (OSError, ValueError):
                continue  # the pty was closed under us (vanish); loop and re-read the state
            if self._wake_r in readable:
                with contextlib.suppress(OSError):
                    os.read(self._wake_r, 512)
            if master is not None and master in readable:
                self._receive(master)

    def snapshot(self) -> dict[str, Any]:
        """What can be observed from outside: counters, injected faults and each servo's state."""
        with self.lock:
            bus = self.bus
            return {
                "port": self.slave_path or "",
                "vanished": self.vanished,
                "pending_replies": len(self.replies),
                "stats": dict(self.stats),
                "lateness": dict(self.lateness),
                "replies_dropped": bus.replies_dropped,
                "replies_corrupted": bus.replies_corrupted,
                "latency_s": bus.latency_s,
                "missing": sorted(bus.missing),
                "servos": {
                    s.id: {
                        "model": s.model,
                        "position": s.position,
                        "present_speed": s.present_speed,
                        "load": s.load,
                        "temperature": s.temperature,
                        "torque_enabled": s.torque_enabled,
                        "return_delay_s": s.return_delay_s,
                        "status_error": s.status_error(),
                        "alarms": sorted(s.forced_alarms),
                    }
                    for s in bus.servos
                },
            }

    def register(self, servo_id: int, name: str) -> int:
        """One register of one servo, by e-manual name or role (e.g. ``"torque_limit"``)."""
        with self.lock:
            return self.bus.servo(servo_id).get(name)

    def set_external_load(self, servo_id: int, fraction: float) -> None:
        """Torque the outside world demands of a servo [fraction of full torque, signed]."""
        with self.lock:
            self.bus.servo(servo_id).external_load = float(fraction)

    def timing_report(self) -> str:
        """Packets served and how late replies left against their wire time."""
        with self.lock:
            served = f"{self.stats['packets']} packets, {self.stats['replies']} replies"
            return f"{served}; {self.replies.report()}"

    def _next_timeout(self, now: float) -> float:
        busy = self._parser.pending or any(s.moving for s in self.bus.servos)
        timeout = ADVANCE_PERIOD_S if busy else IDLE_PERIOD_S
        due = self.replies.next_due
        if due is not None:
            timeout = min(timeout, max(0.0, due - now))
        if self._reappear_at is not None:
            timeout = min(timeout, max(0.0, self._reappear_at - now))
        return timeout

    def _advance(self, now: float) -> None:
        dt = now - self._last_advance
        if dt >= ADVANCE_PERIOD_S:
            self.bus.advance(dt)
            self._last_advance = now
        if self._parser.pending and now - self._last_rx > IDLE_RESYNC_S:
            self.stats["resyncs"] += 1
            self._dispatch(self._parser.resync(), now)

    def _flush_due(self, now: float) -> None:
        while True:
            data = self.replies.pop_due(now)
            if data is None:
                return
            self._write(data)
            self.replies.sent(time.monotonic())

    def _write(self, data: bytes) -> None:
        if self._master is None:
            return
        try:
            os.write(self._master, data)
            self.stats["bytes_out"] += len(data)
        except OSError as exc:
            if exc.errno not in (errno.EAGAIN, errno.EIO):
                raise

    def _receive(self, master: int) -> None:
        try:
            data = os.read(master, 4096)
        except OSError as exc:
            if exc.errno in (errno.EAGAIN, errno.EWOULDBLOCK):
                return
            if exc.errno == errno.EIO:
                # No process has the slave open right now (we hold it, so this is transient).
                time.sleep(ADVANCE_PERIOD_S)
                return
            if exc.errno == errno.EBADF:
                return
            raise
        if not data:
            return
        now = time.monotonic()
        with self.lock:
            if self._master != master:
                return
            self._last_rx = now
            self.stats["bytes_in"] += len(data)
            self._dispatch(self._parser.feed(data), now)

    def _dispatch(self, packets: Sequence[pr.Packet], now: float) -> None:
        if not packets:
            return
        if now - self._last_advance >= DISPATCH_ADVANCE_S:
            self.bus.advance(now - self._last_advance)
            self._last_advance = now
        for packet in packets:
            self.stats["packets"] += 1
            replies = self.bus.handle(packet)
            self.stats["replies"] += len(replies)
            if self.wire_time:
                self.replies.add(now, packet.size, replies, self.bus.baud)
            else:
                for reply in replies:
                    self._write(reply.data)
        self._flush_due(time.monotonic())


def _tighten_timer_slack() -> None:
    """Ask Linux for 1 us timer slack on this thread, so replies leave close to their wire time.

    The default 50 us slack lets each reply's wake-up drift; other systems keep their default.
    """
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_TIMERSLACK, TIMER_SLACK_NS, 0, 0, 0)
    except (OSError, AttributeError):
        LOG.debug("could not lower the timer slack; reply timing may drift by ~50 us")
