"""The client's side of the command port: command packets, reply framing and interpretation, errors.

Replies are found only by their terminator, never by `recv` boundaries: the TCU (or a network in
between) may deliver a reply in pieces or several replies in one read.
"""

from __future__ import annotations

from delsys_trigno.protocol import (
    ASYNC_STOPPED,
    LINE_END,
    REPLY_CANNOT_COMPLETE,
    REPLY_INVALID,
    REPLY_OK,
    TERMINATOR,
)

MAX_REPLY_BYTES = 4096


class TrignoError(Exception):
    """Base of every error raised by the Trigno client."""


class TrignoProtocolError(TrignoError):
    """The base station sent something the SDK protocol does not allow (bad banner, bad bytes)."""


class TrignoTimeoutError(TrignoError):
    """No complete reply or data within the allowed time."""


class TrignoConnectionError(TrignoError):
    """A socket could not be opened, or was closed by the other end."""


class TrignoCommandError(TrignoError):
    """The base station refused a command."""

    def __init__(self, command: str, reply: str, explanation: str) -> None:
        super().__init__(f"{command!r} was refused: {reply} ({explanation})")
        self.command = command
        self.reply = reply


class InvalidCommandError(TrignoCommandError):
    def __init__(self, command: str, reply: str = REPLY_INVALID) -> None:
        super().__init__(command, reply, "the base station does not know this command or its arguments")


class CannotCompleteError(TrignoCommandError):
    def __init__(self, command: str, reply: str = REPLY_CANNOT_COMPLETE) -> None:
        super().__init__(
            command, reply, "valid, but not possible in the current state (sensor unpaired, streaming, ...)"
        )


class UnexpectedReplyError(TrignoCommandError):
    def __init__(self, command: str, reply: str, expected: str) -> None:
        super().__init__(command, reply, f"expected {expected}")


def encode_command(command: str) -> bytes:
    """One command as a complete packet: the text, then the two CR/LF pairs that make the server act."""
    text = command.strip()
    if not text:
        raise ValueError("empty Trigno command")
    if any(c in text for c in "\r\n"):
        raise ValueError(f"a Trigno command must be one line: {command!r}")
    try:
        raw = text.encode("ascii")
    except UnicodeEncodeError:
        raise ValueError(f"a Trigno command must be ASCII: {command!r}") from None
    return raw + TERMINATOR


def check_reply(command: str, reply: str) -> str:
    """Return the reply, or raise the error it stands for."""
    if reply == REPLY_INVALID:
        raise InvalidCommandError(command, reply)
    if reply == REPLY_CANNOT_COMPLETE:
        raise CannotCompleteError(command, reply)
    return reply


def expect_ok(command: str, reply: str) -> None:
    if check_reply(command, reply) != REPLY_OK:
        raise UnexpectedReplyError(command, reply, REPLY_OK)


def parse_flag(command: str, reply: str) -> bool:
    """YES/NO and ON/OFF replies; also the `UPSAMPLING ON` form some servers give."""
    words = check_reply(command, reply).upper().split()
    if words and words[-1] in ("YES", "ON"):
        return True
    if words and words[-1] in ("NO", "OFF"):
        return False
    raise UnexpectedReplyError(command, reply, "YES/NO or ON/OFF")


def parse_number(command: str, reply: str) -> float:
    text = check_reply(command, reply)
    try:
        return float(text)
    except ValueError:
        raise UnexpectedReplyError(command, reply, "a number") from None


class ReplyFramer:
    """Splits the command-port byte stream into replies (terminated by CR/LF CR/LF) and async messages.

    The asynchronous `STOPPED` may arrive with a single CR/LF, between replies; it is reported apart
    from replies so that it is never taken as the answer to a command.
    """

    def __init__(self, max_reply_bytes: int = MAX_REPLY_BYTES) -> None:
        self._buffer = bytearray()
        self._max = max_reply_bytes

    @property
    def pending(self) -> bytes:
        return bytes(self._buffer)

    def feed(self, data: bytes) -> list[tuple[str, str]]:
        """Add bytes; return the complete messages as ("reply" | "async", text) in arrival order."""
        self._buffer.extend(data)
        messages: list[tuple[str, str]] = []
        stopped_line = ASYNC_STOPPED.encode("ascii") + LINE_END
        while True:
            while self._buffer.startswith(LINE_END):
                del self._buffer[:2]
            if self._buffer.startswith(stopped_line):
                del self._buffer[: len(stopped_line)]
                messages.append(("async", ASYNC_STOPPED))
                continue
            end = self._buffer.find(TERMINATOR)
            if end < 0:
                break
            raw = bytes(self._buffer[:end])
            del self._buffer[: end + len(TERMINATOR)]
            messages.append(("reply", _decode(raw)))
        if len(self._buffer) > self._max:
            head = bytes(self._buffer[:64])
            self._buffer.clear()
            raise TrignoProtocolError(
                f"more than {self._max} bytes on the command port without a reply terminator; starts {head!r}"
            )
        return messages


def _decode(raw: bytes) -> str:
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError:
        raise TrignoProtocolError(f"non-ASCII reply from the base station: {raw[:64]!r}") from None
    if any((ord(c) < 32 and c not in "\r\n\t") for c in text):
        raise TrignoProtocolError(f"control characters in a reply from the base station: {raw[:64]!r}")
    return text.strip()
