"""The servo-bus emulator: simulated MX servos behind a pseudo-terminal that ``dynamixel_sdk`` opens.

Start it with an arm configuration and point the driver (or any Dynamixel tool) at ``sim.port``::

    sim = DynamixelSim.from_arm_config("config/bento_arm.yaml", link="ttyBENTO")
    sim.start()
    ...                      # PortHandler("ttyBENTO") talks to five servos
    sim.inject("alarm", servo_id=2, alarm="overload")
    sim.stop()

or from a shell: ``python -m bento_controller.emulator.dynamixel_sim --config config/bento_arm.yaml``.

Wire time. A pseudo-terminal moves bytes instantly, so the emulator holds the replies back until
the moment they would have finished arriving on a real half-duplex bus: the instruction's bytes,
then per replying servo its Return Delay Time and its status packet, at 10 bits per byte at the
configured baud rate, each transfer starting when the bus is free. The replies to one instruction
are written together when the last one is complete. Sync write + bulk read of five
servos at 1 Mbps therefore takes the ~1.4 ms it takes on the wire, not the ~0.2 ms of the pty.
USB adapter latency is not modelled (add it with the ``latency`` fault).

Faults: ``missing`` (a servo stops answering), ``alarm`` (overload, overheat, voltage, angle, ...),
``drop`` and ``corrupt`` (the next replies are lost or fail their checksum), ``latency`` (extra
delay before every reply) and ``vanish`` (the port disappears as an unplugged adapter does: the
pty is closed, so the client's next read or write fails with EIO, and the link is removed; with a
reappear delay a fresh pty shows up behind the same link). ``clear`` undoes them all.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import errno
import logging
import os
import select
import signal
import sys
import threading
import time
import tty
from collections import deque
from typing import Any, Callable, Sequence, TypeVar

from bento_controller.emulator import protocol as pr
from bento_controller.emulator.bus_emulator import EmulatedServoBus
from bento_controller.emulator.faults import FAULTS, parse_fault
from bento_controller.servo_errors import ALARMS

LOG = logging.getLogger(__name__)

BITS_PER_BYTE = 10  # start + 8 data + stop
ADVANCE_PERIOD_S = 0.002  # moving servos are moved forward at least this often
IDLE_PERIOD_S = 0.02  # and resting ones (temperature, realtime tick) at least this often
DISPATCH_ADVANCE_S = 0.001  # state older than this is brought up to date before answering
IDLE_RESYNC_S = 0.003  # held bytes this old with no new input are rescanned as garbage
PR_SET_TIMERSLACK = 29  # prctl option (linux/prctl.h)
TIMER_SLACK_NS = 1000


_Port = TypeVar("_Port", bound="EmulatedPort")


class EmulatedPort:
    """What the thread and the process forms of the emulator share: the path a client opens, and
    ``with`` use. Subclasses set ``link`` and ``slave_path`` and define ``start``/``stop``."""

    link: str | None
    slave_path: str | None

    @property
    def port(self) -> str:
        """The path a client opens: the link if there is one, else the pty's own name."""
        if self.link:
            return self.link
        if self.slave_path is None:
            raise RuntimeError("the emulator is not started")
        return self.slave_path

    def __enter__(self: _Port) -> _Port:
        self.start()  # type: ignore[attr-defined]
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()  # type: ignore[attr-defined]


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
        # How late replies left against their modelled wire time (scheduling, load) [s].
        # longest_gap_s: the longest the serving thread went without running (descheduled) [s].
        self.lateness = {"count": 0, "total_s": 0.0, "max_s": 0.0, "longest_gap_s": 0.0}
        self._last_loop = 0.0
        self._master: int | None = None
        self._slave: int | None = None
        self._wake_r, self._wake_w = os.pipe()
        self._thread: threading.Thread | None = None
        self._running = False
        self._parser = pr.PacketParser(bus.protocol)
        self._outbox: deque[tuple[float, bytes]] = deque()
        self._bus_free_at = 0.0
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
        protocol: object | None = None,
        return_delay_us: int | None = None,
        wire_time: bool = True,
    ) -> DynamixelSim:
        """Servos for every joint of an arm configuration (path, mapping or ``ArmConfig``)."""
        bus = EmulatedServoBus.from_arm_config(config, protocol=protocol, return_delay_us=return_delay_us)
        return cls(bus, link=link, wire_time=wire_time)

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
            self._bus_free_at = now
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
            self._remove_link()
        for fd in (self._wake_r, self._wake_w):
            with contextlib.suppress(OSError):
                os.close(fd)
        self._wake_r = self._wake_w = -1

    def _open_pty(self) -> None:
        master, slave = os.openpty()
        tty.setraw(master)
        tty.setraw(slave)
        os.set_blocking(master, False)
        self._master, self._slave = master, slave
        self.slave_path = os.ttyname(slave)
        self._parser.clear()
        self._outbox.clear()
        self.vanished = False
        if self.link:
            self._make_link(self.slave_path)
        LOG.info("servo bus on %s%s", self.slave_path, f" (linked as {self.link})" if self.link else "")
        for callback in self._listeners:
            callback(self.slave_path)

    def _close_pty(self) -> None:
        for fd in (self._master, self._slave):
            if fd is not None:
                with contextlib.suppress(OSError):
                    os.close(fd)
        self._master = self._slave = None

    def _make_link(self, target: str) -> None:
        assert self.link is not None
        if os.path.lexists(self.link) and not os.path.islink(self.link):
            raise FileExistsError(f"{self.link} exists and is not a symlink; not replacing it")
        tmp = f"{self.link}.{os.getpid()}.tmp"
        if os.path.lexists(tmp):
            os.unlink(tmp)
        os.symlink(target, tmp)
        os.replace(tmp, self.link)

    def _remove_link(self) -> None:
        if self.link and os.path.islink(self.link):
            with contextlib.suppress(OSError):
                os.unlink(self.link)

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
        self._remove_link()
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
            if target is not None:
                self.bus.servo(target)  # KeyError for an unknown ID
            if fault == "missing":
                self.bus.remove_servo(_need(target, fault))
                return f"servo {target} no longer answers"
            if fault == "restore":
                self.bus.restore_servo(_need(target, fault))
                return f"servo {target} answers again"
            if fault == "alarm":
                if alarm not in ALARMS:
                    raise ValueError(f"alarm must be one of {', '.join(ALARMS)}, got {alarm!r}")
                self.bus.inject_alarm(_need(target, fault), alarm)
                return f"servo {target}: {alarm} alarm raised"
            if fault == "clear_alarm":
                ids = [s.id for s in self.bus.servos] if target is None else [target]
                for sid in ids:
                    self.bus.clear_alarm(sid, alarm or None)
                return f"alarms {alarm or 'all'} cleared on servo(s) {ids}"
            if fault == "drop":
                self.bus.drop_replies(target, count)
                return f"dropping {_count(count)} replies of {_who(target)}"
            if fault == "corrupt":
                self.bus.corrupt_replies(target, count)
                return f"corrupting {_count(count)} replies of {_who(target)}"
            if fault == "latency":
                self.bus.set_latency(value)
                return f"reply latency {value * 1000.0:.1f} ms"
            if fault == "clear":
                self.bus.clear_faults()
                reopen = self._master is None
            elif fault != "vanish":
                raise ValueError(f"unknown fault {fault!r} (known: {', '.join(FAULTS)})")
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
                    gap = now - self._last_loop
                    if gap > self.lateness["longest_gap_s"]:
                        self.lateness["longest_gap_s"] = gap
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
                "pending_replies": len(self._outbox),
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
            n = self.lateness["count"]
            mean = self.lateness["total_s"] / n if n else 0.0
            return (
                f"{self.stats['packets']} packets, {self.stats['replies']} replies; reply lateness "
                f"mean {mean * 1e6:.0f} us, max {self.lateness['max_s'] * 1e6:.0f} us over {n} bursts"
            )

    def _next_timeout(self, now: float) -> float:
        busy = self._parser.pending or any(s.moving for s in self.bus.servos)
        timeout = ADVANCE_PERIOD_S if busy else IDLE_PERIOD_S
        if self._outbox:
            timeout = min(timeout, max(0.0, self._outbox[0][0] - now))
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
        while self._outbox and self._outbox[0][0] <= now:
            due, data = self._outbox.popleft()
            self._write(data)
            late = time.monotonic() - due
            self.lateness["count"] += 1
            self.lateness["total_s"] += late
            self.lateness["max_s"] = max(self.lateness["max_s"], late)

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
        per_byte = BITS_PER_BYTE / float(self.bus.baud)
        for packet in packets:
            self.stats["packets"] += 1
            replies = self.bus.handle(packet)
            if not self.wire_time:
                for reply in replies:
                    self._write(reply.data)
                    self.stats["replies"] += 1
                continue
            t = max(now, self._bus_free_at) + packet.size * per_byte
            for reply in replies:
                t += reply.delay_s + len(reply.data) * per_byte
                self.stats["replies"] += 1
            if replies:
                # One write when the last reply is complete: the host adapter hands over
                # received bytes in USB-sized chunks anyway, and one wake-up per instruction
                # keeps the emulator's own scheduling out of the timing.
                self._outbox.append((t, b"".join(r.data for r in replies)))
            self._bus_free_at = t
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


def _need(servo_id: int | None, fault: str) -> int:
    if servo_id is None:
        raise ValueError(f"fault {fault!r} needs a servo ID")
    return servo_id


def _count(count: int) -> str:
    return "all" if count < 0 else str(count)


def _who(servo_id: int | None) -> str:
    return "every servo" if servo_id is None else f"servo {servo_id}"


def build_arg_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m bento_controller.emulator.dynamixel_sim",
        description="Emulate the Dynamixel MX servos of an arm configuration on a pseudo-terminal.",
    )
    parser.add_argument("--config", required=True, help="arm configuration YAML (bus + joints)")
    parser.add_argument("--link", default=None, help="symlink the pty to this path (e.g. ~/.ros/ttyBENTO)")
    parser.add_argument("--protocol", type=float, default=None, help="override the protocol (1.0 or 2.0)")
    parser.add_argument(
        "--return-delay-us",
        type=int,
        default=None,
        help="Return Delay Time of every servo [us]; default: the factory 500 us",
    )
    parser.add_argument("--no-wire-time", action="store_true", help="answer at pty speed, no bus timing")
    parser.add_argument(
        "--fault",
        action="append",
        default=[],
        metavar="KIND[:ID[:ARG]]",
        help="inject a fault at start-up (repeatable): missing:ID, alarm:ID:KIND, drop:ID:COUNT, "
        "corrupt:ID:COUNT (ID 0 = any, COUNT -1 = all), latency:SECONDS, vanish:REAPPEAR_S",
    )
    parser.add_argument("--verbose", action="store_true")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_arg_parser().parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.INFO, format="%(levelname)s %(message)s"
    )
    try:
        sim = DynamixelSim.from_arm_config(
            args.config,
            link=args.link,
            protocol=args.protocol,
            return_delay_us=args.return_delay_us,
            wire_time=not args.no_wire_time,
        )
        faults = [parse_fault(spec) for spec in args.fault]
    except (ValueError, OSError, KeyError) as exc:
        print(f"dynamixel_sim: {exc}", file=sys.stderr)
        return 2
    # The handlers only record the signal: taking a lock in a handler (Event.set) can deadlock
    # against the very wait it interrupts.
    signals: list[int] = []
    signal.signal(signal.SIGINT, lambda signum, _frame: signals.append(signum))
    signal.signal(signal.SIGTERM, lambda signum, _frame: signals.append(signum))
    try:
        port = sim.start()
    except OSError as exc:
        print(f"dynamixel_sim: {exc}", file=sys.stderr)
        return 2
    ids = ", ".join(f"{s.id}:{s.model}" for s in sim.bus.servos)
    print(f"dynamixel_sim: Protocol {sim.bus.protocol:.1f} at {sim.bus.baud} bps, servos {ids}", flush=True)
    for fault in faults:  # in effect before PORT is printed, so a script waiting for it can rely on them
        print(f"dynamixel_sim: {sim.inject(**fault)}", flush=True)
    print(f"PORT {port}", flush=True)
    try:
        while not signals:
            time.sleep(0.2)
    finally:
        sim.stop()
        print(f"dynamixel_sim: {sim.timing_report()}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
