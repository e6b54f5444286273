"""The bridge server: several TCP clients, each streaming the newest glove samples for its experiment time.

One thread runs a selector over the listening socket and every client; the glove feed hands samples
in from its own thread through ``publish`` and a wake-up socket, so a sample goes out as soon as it
is read. Clients never block each other: sockets are non-blocking, each client's unsent records wait
in its own bounded queue (a full queue drops new samples for that client, which sees the gap in the
sequence numbers), and a client that sends no valid command before ``connect`` (invalid lines do not
count), sends an over-long line or accepts nothing for ``stall_timeout`` is closed on its own.
"""

from __future__ import annotations

import collections
import contextlib
import ipaddress
import logging
import selectors
import socket
import threading
import time
from dataclasses import dataclass, field
from typing import Any, Callable

from cyberglove.bridge import protocol
from cyberglove.sample import BAD_CALIBRATION, CONDITION_NAMES, NO_GLOVE, GloveSample

log = logging.getLogger("cyberglove_server")


@dataclass(frozen=True)
class ServerSettings:
    host: str = "0.0.0.0"
    port: int = protocol.DEFAULT_PORT
    rate: float = 25.0  # records per second sent to each client [Hz]
    allow: tuple[str, ...] = ()  # client addresses or networks allowed; empty allows everyone
    max_clients: int = 8
    idle_timeout: float = 30.0  # [s] a connection that sends no valid command for this long is closed
    stall_timeout: float = 10.0  # [s] a client that accepts no bytes for this long while data waits is closed
    max_queued: int = 25  # records waiting for one client before its new samples are dropped (1 s at 25 Hz)
    # [bytes] the kernel's send buffer per client (SO_SNDBUF; Linux doubles it). Small, so that what a
    # reader does not take waits in the bounded queue above, where the stall timer sees it, not in a
    # send buffer the kernel would grow to megabytes (minutes of records) first.
    send_buffer: int = 8192
    heartbeat: float = 1.0  # [s] a streaming client gets a status record after this long without a record

    def __post_init__(self) -> None:
        if not 0 <= self.port <= 65535:
            raise ValueError(f"port must be 0-65535, got {self.port}")
        if not 0.1 <= self.rate <= 1000.0:
            raise ValueError(f"rate must be within 0.1-1000 Hz, got {self.rate}")
        for entry in self.allow:
            ipaddress.ip_network(entry, strict=False)  # raises ValueError naming a bad entry
        if self.max_clients < 1 or self.max_queued < 1:
            raise ValueError("max_clients and max_queued must be at least 1")
        if not 1024 <= self.send_buffer <= 4 * 1024 * 1024:
            raise ValueError(f"send_buffer must be within 1024 B-4 MiB, got {self.send_buffer}")
        if not (self.idle_timeout > 0 and self.stall_timeout > 0 and 0 < self.heartbeat <= 1.0):
            raise ValueError("idle_timeout and stall_timeout must be positive, heartbeat within 0-1 s")


@dataclass
class _Client:
    sock: socket.socket
    address: tuple[Any, ...]
    connected_at: float
    inbox: bytearray = field(default_factory=bytearray)
    outbox: collections.deque[bytes] = field(default_factory=collections.deque)
    sent_offset: int = 0
    streaming: bool = False
    stream_end: float = 0.0  # monotonic; 0 streams until stop
    seq: int = 0
    samples_sent: int = 0
    samples_dropped: int = 0
    next_due: float = 0.0  # glove time from which the next sample is due
    last_line: float = 0.0
    last_progress: float = 0.0
    last_record: float = 0.0
    closing: bool = False

    @property
    def name(self) -> str:
        return f"{self.address[0]}:{self.address[1]}"


class BridgeServer:
    def __init__(self, settings: ServerSettings, describe: Callable[[], dict[str, Any]],
                 clock: Callable[[], float] = time.monotonic) -> None:
        """``describe()`` gives the glove's part of the OK reply: sensors, glove_rate, calibration."""
        self.settings = settings
        self._describe = describe
        self._clock = clock
        self._allow = [ipaddress.ip_network(a, strict=False) for a in settings.allow]
        self._selector = selectors.DefaultSelector()
        self._listener: socket.socket | None = None
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._wake_w.setblocking(False)
        self._pending: collections.deque[tuple[str, Any]] = collections.deque()
        self._pending_lock = threading.Lock()
        self._clients: dict[int, _Client] = {}
        self._slack = 0.001  # [s] half a glove period, from the glove rate
        self._running = threading.Event()
        self._stopped = threading.Event()
        self._thread: threading.Thread | None = None
        self.condition = (NO_GLOVE, CONDITION_NAMES[NO_GLOVE])
        self.stats = {"accepted": 0, "refused": 0, "closed_idle": 0, "closed_stalled": 0, "bad_lines": 0}

    # -- life cycle ---------------------------------------------------------------------------------------

    def bind(self) -> tuple[str, int]:
        """Bind and listen; returns the bound address (port 0 picks a free port)."""
        family = socket.AF_INET6 if ":" in self.settings.host else socket.AF_INET
        listener = socket.socket(family, socket.SOCK_STREAM)
        listener.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        listener.bind((self.settings.host, self.settings.port))
        listener.listen(16)
        listener.setblocking(False)
        self._listener = listener
        self._selector.register(listener, selectors.EVENT_READ, "listen")
        self._selector.register(self._wake_r, selectors.EVENT_READ, "wake")
        return listener.getsockname()[:2]

    def start(self) -> tuple[str, int]:
        address = self.bind()
        self._running.set()
        self._thread = threading.Thread(target=self._loop, name="bridge-server", daemon=True)
        self._thread.start()
        return address

    def stop(self, timeout: float = 5.0) -> None:
        """End every stream with an end record (reason: shutdown), close all sockets."""
        self._running.clear()
        self._wake()
        if self._thread is not None:
            self._thread.join(timeout)
        self._stopped.set()

    # -- from the glove thread ----------------------------------------------------------------------------

    def publish(self, sample: GloveSample) -> None:
        self._post("sample", sample)

    def set_condition(self, condition: int, text: str) -> None:
        self._post("condition", (condition, text))

    def _post(self, kind: str, item: Any) -> None:
        with self._pending_lock:
            self._pending.append((kind, item))
        self._wake()

    def _wake(self) -> None:
        # A full socket means a wake-up is already pending; a closed one, that the server is closing.
        with contextlib.suppress(OSError):
            self._wake_w.send(b"\0")

    @property
    def client_count(self) -> int:
        return len(self._clients)

    def streaming_count(self) -> int:
        return sum(1 for c in list(self._clients.values()) if c.streaming)

    # -- the loop -----------------------------------------------------------------------------------------

    def _loop(self) -> None:
        try:
            while self._running.is_set():
                for key, mask in self._selector.select(timeout=0.1):
                    if key.data == "listen":
                        self._accept()
                    elif key.data == "wake":
                        self._drain_wake()
                    else:
                        client = self._clients.get(key.fd)
                        if client is None:
                            continue
                        if mask & selectors.EVENT_READ:
                            self._receive(client)
                        if mask & selectors.EVENT_WRITE and not client.closing:
                            self._flush(client)
                self._handle_pending()
                self._check_timers()
        finally:
            self._shutdown()

    def _accept(self) -> None:
        assert self._listener is not None
        try:
            sock, address = self._listener.accept()
        except (BlockingIOError, InterruptedError):
            return
        except OSError as error:
            log.warning("accept failed: %s", error)
            return
        host = address[0]
        if self._allow and not any(ipaddress.ip_address(host.split("%")[0]) in net for net in self._allow):
            log.warning("refused %s:%s: not in the allow list", host, address[1])
            self.stats["refused"] += 1
            self._refuse(sock, "this address is not allowed")
            return
        if len(self._clients) >= self.settings.max_clients:
            log.warning("refused %s:%s: %d clients already", host, address[1], len(self._clients))
            self.stats["refused"] += 1
            self._refuse(sock, f"the server already has {self.settings.max_clients} clients")
            return
        sock.setblocking(False)
        sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, self.settings.send_buffer)
        now = self._clock()
        client = _Client(sock, address, now, last_line=now, last_progress=now)
        self._clients[sock.fileno()] = client
        self._selector.register(sock, selectors.EVENT_READ, "client")
        self.stats["accepted"] += 1
        log.info("client %s connected (%d clients)", client.name, len(self._clients))

    @staticmethod
    def _refuse(sock: socket.socket, reason: str) -> None:
        try:
            sock.setblocking(False)
            sock.send(protocol.err_line(reason))
        except OSError:
            pass
        sock.close()

    def _drain_wake(self) -> None:
        try:
            while self._wake_r.recv(4096):
                pass
        except (BlockingIOError, InterruptedError):
            pass

    def _receive(self, client: _Client) -> None:
        try:
            data = client.sock.recv(4096)
        except (BlockingIOError, InterruptedError):
            return
        except OSError as error:
            self._close(client, f"receive failed: {error}")
            return
        if not data:
            self._close(client, "closed by the client")
            return
        client.inbox.extend(data)
        while True:
            end = client.inbox.find(b"\n")
            if end < 0:
                break
            line = bytes(client.inbox[:end + 1])
            del client.inbox[:end + 1]
            if len(line) > protocol.MAX_LINE:
                self._too_long(client)
                return
            self._command(client, line.rstrip(b"\r\n"))
        if len(client.inbox) > protocol.MAX_LINE:
            self._too_long(client)

    def _too_long(self, client: _Client) -> None:
        self.stats["bad_lines"] += 1
        if client.streaming:
            self._close(client, "sent a line longer than the protocol allows")
            return
        self._send(client, protocol.err_line(f"line longer than {protocol.MAX_LINE} bytes; closing"))
        client.closing = True
        self._flush(client)

    def _command(self, client: _Client, line: bytes) -> None:
        try:
            verb, seconds = protocol.parse_command(line)
        except protocol.CommandError as error:
            self.stats["bad_lines"] += 1
            log.warning("client %s: %s", client.name, error)
            if not client.streaming:  # a streaming connection carries records only
                self._send(client, protocol.err_line(str(error)))
            return
        client.last_line = self._clock()  # only a valid command is activity: garbage cannot hold a slot
        if verb == "stop":
            if client.streaming:
                self._end(client, protocol.END_STOPPED)
            else:
                self._send(client, protocol.err_line("not streaming"))
            return
        if client.streaming:
            log.warning("client %s: connect while streaming; ignored", client.name)
            return
        assert seconds is not None
        now = self._clock()
        info = dict(self._describe())
        self._slack = 0.5 / float(info.get("glove_rate") or 500.0)
        if not info.get("sensors"):
            condition, text = self.condition
            if condition == BAD_CALIBRATION:
                self._send(client, protocol.err_line(f"{CONDITION_NAMES[condition]}: {text}"))
            else:
                self._send(client, protocol.err_line(f"no glove yet ({text}); try again"))
            return
        info.update(protocol=protocol.PROTOCOL_NAME, version=protocol.VERSION, rate=self.settings.rate,
                    duration=seconds, units={"raw": "normalized 0-1", "angles": "rad", "glove_time": "s"})
        client.streaming = True
        client.stream_end = now + seconds if seconds > 0 else 0.0
        client.seq = 0
        client.samples_sent = 0
        client.next_due = 0.0
        self._send(client, protocol.ok_line(info))
        condition, text = self.condition
        self._send_record(client, protocol.encode_status(self._next_seq(client), condition, text))
        log.info("client %s: streaming for %s", client.name, f"{seconds:g} s" if seconds else "until stop")

    def _next_seq(self, client: _Client) -> int:
        seq = client.seq
        client.seq += 1
        return seq

    def _end(self, client: _Client, reason: int) -> None:
        self._send_record(client, protocol.encode_end(self._next_seq(client), reason, client.samples_sent),
                          force=True)
        client.streaming = False
        log.info("client %s: stream ended (%s) after %d samples, %d dropped", client.name,
                 protocol.END_REASONS[reason], client.samples_sent, client.samples_dropped)

    def _handle_pending(self) -> None:
        with self._pending_lock:
            pending = list(self._pending)
            self._pending.clear()
        for kind, item in pending:
            if kind == "condition":
                self.condition = item
                for client in list(self._clients.values()):
                    if client.streaming:
                        self._send_record(client, protocol.encode_status(self._next_seq(client), *item))
            else:
                self._fan_out(item)

    def _fan_out(self, sample: GloveSample) -> None:
        period = 1.0 / self.settings.rate
        flags = protocol.FLAG_OUT_OF_RANGE if sample.out_of_range else 0
        for client in list(self._clients.values()):
            if not client.streaming or sample.time < client.next_due - self._slack:
                continue
            # Due times advance on the glove's clock, so 100 Hz decimated to 25 Hz is every 4th sample;
            # half a glove period of slack keeps the glove's jitter from skipping one.
            client.next_due = client.next_due + period if client.next_due else sample.time + period
            if client.next_due <= sample.time - self._slack:  # after a pause in the glove's samples
                client.next_due = sample.time + period
            if len(client.outbox) >= self.settings.max_queued:
                client.samples_dropped += 1
                client.seq += 1  # the client sees the drop as a gap
                continue
            record = protocol.encode_sample(self._next_seq(client), sample.index, sample.time, sample.raw,
                                            sample.angles, flags)
            client.samples_sent += 1
            self._send_record(client, record)

    def _check_timers(self) -> None:
        now = self._clock()
        for client in list(self._clients.values()):
            if client.streaming and client.stream_end and now >= client.stream_end:
                self._end(client, protocol.END_DURATION)
            elif client.streaming and now - client.last_record >= self.settings.heartbeat:
                self._send_record(client, protocol.encode_status(self._next_seq(client), *self.condition))
            idle = now - client.last_line > self.settings.idle_timeout
            if not client.streaming and not client.outbox and idle:
                self.stats["closed_idle"] += 1
                self._close(client, f"no command for {self.settings.idle_timeout:g} s")
            elif client.outbox and now - client.last_progress > self.settings.stall_timeout:
                self.stats["closed_stalled"] += 1
                self._close(client, f"accepted nothing for {self.settings.stall_timeout:g} s")
            elif client.closing and not client.outbox:
                self._close(client, "closed after an error")

    # -- sending ------------------------------------------------------------------------------------------

    def _send(self, client: _Client, data: bytes) -> None:
        self._send_record(client, data, force=True)

    def _send_record(self, client: _Client, data: bytes, force: bool = False) -> None:
        if client.closing and not force:
            return
        now = self._clock()
        if not client.outbox:
            client.last_progress = now
        client.last_record = now
        client.outbox.append(data)
        self._flush(client)

    def _flush(self, client: _Client) -> None:
        while client.outbox:
            head = client.outbox[0]
            try:
                sent = client.sock.send(head[client.sent_offset:])
            except (BlockingIOError, InterruptedError):
                break
            except OSError as error:
                self._close(client, f"send failed: {error}")
                return
            client.last_progress = self._clock()
            client.sent_offset += sent
            if client.sent_offset < len(head):
                break
            client.outbox.popleft()
            client.sent_offset = 0
        events = selectors.EVENT_READ | (selectors.EVENT_WRITE if client.outbox else 0)
        with contextlib.suppress(KeyError, ValueError):
            self._selector.modify(client.sock, events, "client")

    def _close(self, client: _Client, reason: str) -> None:
        if self._clients.pop(client.sock.fileno(), None) is None:
            return
        client.closing = True
        with contextlib.suppress(KeyError, ValueError):
            self._selector.unregister(client.sock)
        client.sock.close()
        log.info("client %s: disconnected (%s); %d clients", client.name, reason, len(self._clients))

    def _shutdown(self) -> None:
        for client in list(self._clients.values()):
            if client.streaming:
                self._end(client, protocol.END_SHUTDOWN)
            if client.closing:  # sending the end record found the connection gone
                continue
            try:
                client.sock.settimeout(0.5)
                while client.outbox:
                    head = client.outbox.popleft()
                    client.sock.sendall(head[client.sent_offset:])
                    client.sent_offset = 0
            except OSError:
                pass
            self._close(client, "server shutting down")
        if self._listener is not None:
            self._selector.unregister(self._listener)
            self._listener.close()
        self._selector.close()
        self._wake_r.close()
        self._wake_w.close()

