"""The cyberglove bridge protocol, version 1 (docs/cyberglove.md is its specification).

The client sends ASCII lines (``connect <seconds>``, ``stop``); the server answers ``OK <json>`` or
``ERR <text>`` lines, and streams binary records between an ``OK`` and the end record. Every record
is framed by a magic, a version, a type, a length and a CRC-32, so a record split over reads is
reassembled and a corrupted one is detected and skipped, never mis-parsed.
"""

from __future__ import annotations

import json
import struct
import zlib
from dataclasses import dataclass
from typing import Any, Sequence, Union

PROTOCOL_NAME = "cyberglove-bridge"
VERSION = 1
DEFAULT_PORT = 5050
MAX_LINE = 256  # bytes of a command line, newline included

MAGIC = b"\xc7G"
HEADER = struct.Struct("<2sBBH")  # magic, version, type, payload length
CRC = struct.Struct("<I")
MAX_PAYLOAD = 1024

SAMPLE, END, STATUS = 1, 2, 3
SAMPLE_HEAD = struct.Struct("<IIdBB")  # seq, glove sample index, glove time, flags, joint count
END_BODY = struct.Struct("<IBI")  # seq, reason, sample records sent
STATUS_HEAD = struct.Struct("<IB")  # seq, condition; UTF-8 text follows

FLAG_OUT_OF_RANGE = 0x01

END_DURATION, END_STOPPED, END_SHUTDOWN = 0, 1, 2
END_REASONS = {END_DURATION: "experiment time elapsed", END_STOPPED: "stopped by the client",
               END_SHUTDOWN: "server shutting down"}


@dataclass(frozen=True)
class SampleRecord:
    seq: int
    index: int
    glove_time: float
    flags: int
    raw: tuple[float, ...]
    angles: tuple[float, ...]


@dataclass(frozen=True)
class EndRecord:
    seq: int
    reason: int
    samples_sent: int


@dataclass(frozen=True)
class StatusRecord:
    seq: int
    condition: int
    text: str


AnyRecord = Union[SampleRecord, EndRecord, StatusRecord]


# -- records ----------------------------------------------------------------------------------------------

def _frame(kind: int, payload: bytes) -> bytes:
    head = HEADER.pack(MAGIC, VERSION, kind, len(payload))
    return head + payload + CRC.pack(zlib.crc32(head[2:] + payload) & 0xFFFFFFFF)


def encode_sample(seq: int, index: int, glove_time: float, raw: Sequence[float], angles: Sequence[float],
                  flags: int = 0) -> bytes:
    count = len(raw)
    if len(angles) != count:
        raise ValueError("raw and angles differ in length")
    body = SAMPLE_HEAD.pack(seq & 0xFFFFFFFF, index & 0xFFFFFFFF, glove_time, flags, count)
    return _frame(SAMPLE, body + struct.pack(f"<{2 * count}f", *raw, *angles))


def encode_end(seq: int, reason: int, samples_sent: int) -> bytes:
    return _frame(END, END_BODY.pack(seq & 0xFFFFFFFF, reason, samples_sent & 0xFFFFFFFF))


def encode_status(seq: int, condition: int, text: str) -> bytes:
    return _frame(STATUS, STATUS_HEAD.pack(seq & 0xFFFFFFFF, condition) + text.encode("utf-8")[:512])


def _decode_payload(kind: int, payload: bytes) -> AnyRecord | None:
    """The record in a payload whose CRC matched, or None when its layout is wrong for its type."""
    if kind == SAMPLE and len(payload) >= SAMPLE_HEAD.size:
        seq, index, glove_time, flags, count = SAMPLE_HEAD.unpack_from(payload)
        if len(payload) != SAMPLE_HEAD.size + 8 * count:
            return None
        values = struct.unpack_from(f"<{2 * count}f", payload, SAMPLE_HEAD.size)
        return SampleRecord(seq, index, glove_time, flags, values[:count], values[count:])
    if kind == END and len(payload) == END_BODY.size:
        return EndRecord(*END_BODY.unpack(payload))
    if kind == STATUS and len(payload) >= STATUS_HEAD.size:
        seq, condition = STATUS_HEAD.unpack_from(payload)
        return StatusRecord(seq, condition, payload[STATUS_HEAD.size:].decode("utf-8", "replace"))
    return None


class RecordDecoder:
    """Bytes in any split, records out; bytes that are not a valid record are skipped and counted."""

    def __init__(self) -> None:
        self._buffer = bytearray()
        self.skipped_bytes = 0
        self.bad_records = 0

    def feed(self, data: bytes) -> list[AnyRecord]:
        self._buffer.extend(data)
        records: list[AnyRecord] = []
        buf = self._buffer
        while True:
            start = buf.find(MAGIC)
            if start < 0:
                keep = 1 if buf[-1:] == MAGIC[:1] else 0
                self.skipped_bytes += len(buf) - keep
                del buf[:len(buf) - keep]
                return records
            if start:
                self.skipped_bytes += start
                del buf[:start]
            if len(buf) < HEADER.size:
                return records
            _, version, kind, length = HEADER.unpack_from(buf)
            if version != VERSION or length > MAX_PAYLOAD:
                self._skip_one()
                continue
            total = HEADER.size + length + CRC.size
            if len(buf) < total:
                return records
            payload = bytes(buf[HEADER.size:HEADER.size + length])
            (crc,) = CRC.unpack_from(buf, HEADER.size + length)
            record = None
            if crc == zlib.crc32(bytes(buf[2:HEADER.size]) + payload) & 0xFFFFFFFF:
                record = _decode_payload(kind, payload)
            if record is None:
                self._skip_one()
                continue
            del buf[:total]
            records.append(record)

    def _skip_one(self) -> None:
        """Drop the first byte of a false or corrupted start and search on from the next."""
        self.bad_records += 1
        self.skipped_bytes += 1
        del self._buffer[:1]

    def take_rest(self) -> bytes:
        rest, self._buffer = bytes(self._buffer), bytearray()
        return rest


# -- command lines ----------------------------------------------------------------------------------------

class CommandError(ValueError):
    """A command line the server refuses; the text is what the ERR reply says."""


def parse_command(line: bytes) -> tuple[str, float | None]:
    """("connect", seconds) or ("stop", None) for one line without its newline."""
    try:
        text = line.decode("ascii").strip()
    except UnicodeDecodeError:
        raise CommandError("commands are ASCII") from None
    words = text.split()
    if not words:
        raise CommandError("empty command")
    verb = words[0].lower()
    if verb == "connect":
        if len(words) != 2:
            raise CommandError("usage: connect <seconds> (0 streams until stop)")
        try:
            seconds = float(words[1])
        except ValueError:
            raise CommandError(f"connect: {words[1]!r} is not a number of seconds") from None
        if not (seconds >= 0.0 and seconds < 1e7):
            raise CommandError(f"connect: the experiment time must be 0 or more seconds, got {words[1]}")
        return "connect", seconds
    if verb == "stop" and len(words) == 1:
        return "stop", None
    raise CommandError(f"unknown command {words[0][:32]!r} (commands: connect <seconds>, stop)")


def connect_line(seconds: float) -> bytes:
    return f"connect {seconds:g}\n".encode("ascii")


STOP_LINE = b"stop\n"


def ok_line(info: dict[str, Any]) -> bytes:
    return b"OK " + json.dumps(info, separators=(",", ":")).encode("ascii") + b"\n"


def err_line(text: str) -> bytes:
    return b"ERR " + text.encode("ascii", "replace")[:MAX_LINE - 5] + b"\n"


class ReplyError(Exception):
    """The server refused the command (an ``ERR`` line), or its reply is not of this protocol."""


def parse_reply(line: bytes) -> dict[str, Any]:
    """The session description of an ``OK`` line; ``ERR`` and anything else raise ReplyError."""
    text = line.decode("utf-8", "replace").rstrip("\r\n")
    if text.startswith("ERR"):
        raise ReplyError(f"the server refused: {text[4:]}")
    if not text.startswith("OK "):
        raise ReplyError(f"not a reply of the {PROTOCOL_NAME} protocol: {text[:80]!r}")
    try:
        info = json.loads(text[3:])
    except ValueError as error:
        raise ReplyError(f"the OK reply holds no valid JSON: {error}") from None
    if not isinstance(info, dict) or info.get("protocol") != PROTOCOL_NAME:
        raise ReplyError(f"the server does not speak {PROTOCOL_NAME}: {text[:80]!r}")
    if info.get("version") != VERSION:
        raise ReplyError(f"the server speaks {PROTOCOL_NAME} version {info.get('version')}, "
                         f"this client version {VERSION}")
    return info
