"""The emulated glove's side of the serial protocol: commands in (any split), replies out.

Commands: ``G`` (one record), ``S`` (stream), ``^C`` or the two characters ``^ c`` (stop), ``?`` and
a letter (query: ``?S`` sensor count, ``?W`` wrist toggle), ``F`` and a byte (filter), and ASCII
lines ending in CR that start with a lower-case letter (``t a b`` sample period, ``u 0|1`` status
byte), which the glove echoes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

CTRL_C = 0x03


@dataclass(frozen=True)
class Command:
    kind: str  # "read", "stream", "stop", "query", "filter", "line", "unknown"
    arg: bytes = b""


class CommandParser:
    """Splits the host's bytes into commands; a partial command waits for the rest."""

    def __init__(self, max_line: int = 64) -> None:
        self._buf = bytearray()
        self._max_line = max_line

    def feed(self, data: bytes) -> list[Command]:
        self._buf.extend(data)
        out: list[Command] = []
        while self._buf:
            first = self._buf[0]
            if first in (ord("G"), ord("S"), CTRL_C):
                del self._buf[:1]
                out.append(Command({ord("G"): "read", ord("S"): "stream", CTRL_C: "stop"}[first]))
            elif first in (ord("^"), ord("?"), ord("F")):
                if len(self._buf) < 2:
                    break
                second = bytes(self._buf[1:2])
                del self._buf[:2]
                if first == ord("^"):
                    out.append(Command("stop" if second in (b"c", b"C") else "unknown", second))
                else:
                    out.append(Command("query" if first == ord("?") else "filter", second))
            elif ord("a") <= first <= ord("z"):
                end = self._buf.find(b"\r")
                if end < 0:
                    if len(self._buf) > self._max_line:
                        out.append(Command("unknown", bytes(self._buf)))
                        self._buf.clear()
                    break
                line = bytes(self._buf[:end + 1])
                del self._buf[:end + 1]
                out.append(Command("line", line))
            elif first in (ord("\r"), ord("\n"), ord(" ")):
                del self._buf[:1]
            else:
                del self._buf[:1]
                out.append(Command("unknown", bytes([first])))
        return out


def sensor_bytes(levels: Sequence[float]) -> bytes:
    """Readings 0..1 as the glove's sensor bytes 1..254 (0 is never sent in data)."""
    return bytes(min(254, max(1, round(1 + 254 * level))) for level in levels)


def record(letter: bytes, data: bytes, status: int | None) -> bytes:
    tail = b"" if status is None else bytes([status & 0xFF])
    return letter + data + tail + b"\x00"


def error_record(letter: bytes, data: bytes, status: int | None, code: bytes) -> bytes:
    """A record whose NUL is replaced by ``e`` and the error code (``s`` sample error, ``g`` unplugged)."""
    tail = b"" if status is None else bytes([status & 0xFF])
    return letter + data + tail + b"e" + code


def query_reply(letter: bytes, value: int) -> bytes:
    if letter == b"W":
        return b"?W" + bytes([value])
    return b"?" + letter + bytes([value]) + b"\x00"


def period_from_line(line: bytes, clock_hz: float = 115200.0) -> float | None:
    """The period [s] a ``t a b`` line sets, or None when it is not one."""
    parts = line.decode("ascii", "replace").split()
    if len(parts) != 3 or parts[0] != "t":
        return None
    try:
        a, b = int(parts[1]), int(parts[2])
    except ValueError:
        return None
    if a <= 0 or b <= 0:
        return None
    return a * b / clock_hz
