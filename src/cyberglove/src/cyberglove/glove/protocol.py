"""The CyberGlove serial command set as the reader speaks it: commands out, records and replies in.

Binary commands are single letters (``G`` read one record, ``S`` stream records, ``^C`` stop); queries
are ``?`` and a letter; the sample period and the status byte are set with ASCII lines (``t 1152 1\\r``,
``u 1\\r``) as CyberGlove drivers for ROS send them. A record is the command letter, one byte per
sensor in 1..254 (0 never occurs in data), an optional status byte and a terminating NUL; a glove that
cannot give the record ends it with ``e s`` (sample error) or ``e g`` (glove unplugged) in place of the
NUL. Nothing here touches a port: the reader feeds bytes in and gets samples or exceptions out.
"""

from __future__ import annotations

from dataclasses import dataclass

BAUD_RATE = 115200
#: ``t a b`` sets a sample period of ``a * b`` ticks of this clock [Hz] (``t 1152 1`` is 100 Hz).
PERIOD_CLOCK_HZ = 115200
SENSOR_COUNTS = (18, 22)

READ_ONCE = b"G"
STREAM = b"S"
STOP = b"\x03"  # ^C
QUERY_SENSORS = b"?S"
QUERY_WRIST = b"?W"
NUL = 0
ERROR_MARK = ord("e")
SAMPLE_ERROR_CODE = ord("s")
UNPLUGGED_CODE = ord("g")
#: A status byte's bits (sr_cyberglove): the wrist button and the wrist light.
STATUS_BUTTON = 0x02
STATUS_LIGHT = 0x04


class GloveError(Exception):
    """The glove answered, but not with a sample."""


class SampleError(GloveError):
    """``e s``: the glove could not take this sample; the next one may well succeed."""


class GloveUnpluggedError(GloveError):
    """``e g``: the glove is not plugged into its control box."""


class ProtocolError(GloveError):
    """Bytes that are not a valid reply: a corrupted or misaligned record. The reader re-synchronises."""


class NoReplyError(GloveError):
    """The glove did not answer within the read timeout: a silent or disconnected port."""


@dataclass(frozen=True)
class Record:
    """One record of sensor bytes (1..254 each) and the status byte, when the glove sends one."""

    values: tuple[int, ...]
    status: int | None = None

    def normalized(self) -> tuple[float, ...]:
        """Each sensor byte as ``(v - 1) / 254``, the normalisation sr_cyberglove calibrations assume."""
        return tuple((v - 1) / 254.0 for v in self.values)


def record_length(sensors: int, with_status: bool) -> int:
    """Bytes of a well-formed record: letter, sensors, optional status, NUL."""
    return 1 + sensors + (1 if with_status else 0) + 1


def parse_record(frame: bytes, letter: bytes, sensors: int, with_status: bool) -> Record:
    """The Record in ``frame`` (exactly ``record_length`` bytes), or the glove's error as an exception.

    A frame whose last byte is ``e`` is an error reply; its code is the one byte after it, which the
    caller reads and passes with ``error_code``.
    """
    expected = record_length(sensors, with_status)
    if len(frame) != expected:
        raise ProtocolError(f"a record is {expected} bytes, got {len(frame)}")
    if frame[0:1] != letter:
        raise ProtocolError(f"a record starts with {letter!r}, got {frame[0:1]!r}")
    values = tuple(frame[1:1 + sensors])
    if NUL in values:
        raise ProtocolError(f"sensor {values.index(NUL)} reads 0, which never occurs in a valid record")
    status = frame[1 + sensors] if with_status else None
    if frame[-1] != NUL:
        raise ProtocolError(f"a record ends with NUL, got {frame[-1]:#04x}")
    return Record(values, status)


def error_for(code: int) -> GloveError:
    """The exception for the error reply ``e <code>``."""
    if code == SAMPLE_ERROR_CODE:
        return SampleError("the glove reported a sample error (e s)")
    if code == UNPLUGGED_CODE:
        return GloveUnpluggedError("the glove reported that it is unplugged (e g)")
    return ProtocolError(f"unknown error reply e {code:#04x}")


def period_command(rate_hz: float) -> bytes:
    """The ASCII command that sets the sample period closest to ``rate_hz``."""
    if not 0.1 <= rate_hz <= 1000.0:
        raise ValueError(f"glove sample rate must be within 0.1-1000 Hz, got {rate_hz!r}")
    ticks = max(1, round(PERIOD_CLOCK_HZ / rate_hz))
    factor = 1
    while ticks // factor > 65535:
        factor *= 2
    return f"t {ticks // factor} {factor}\r".encode("ascii")


def period_of(command: bytes) -> float:
    """The sample period [s] that a ``t a b`` command sets."""
    parts = command.strip().split()
    return int(parts[1]) * int(parts[2]) / PERIOD_CLOCK_HZ


def status_command(enabled: bool) -> bytes:
    return b"u 1\r" if enabled else b"u 0\r"


def parse_sensor_count(reply: bytes) -> int:
    """The sensor count in the ``?S`` reply ``? S <n> NUL``."""
    if len(reply) != 4 or reply[:2] != QUERY_SENSORS or reply[3] != NUL:
        raise ProtocolError(f"?S expects '?' 'S' <count> NUL, got {reply!r}")
    if reply[2] not in SENSOR_COUNTS:
        raise ProtocolError(f"the glove reports {reply[2]} sensors; a CyberGlove has 18 or 22")
    return reply[2]


def parse_wrist(reply: bytes) -> bool:
    """The wrist toggle in the ``?W`` reply ``? W <0|1>``."""
    if len(reply) != 3 or reply[:2] != QUERY_WRIST or reply[2] not in (0, 1):
        raise ProtocolError(f"?W expects '?' 'W' <0|1>, got {reply!r}")
    return bool(reply[2])
