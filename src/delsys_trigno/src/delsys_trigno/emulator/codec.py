"""The emulator's side of the SDK wire format, written apart from the client's codec.

Its own framing code means a framing bug cannot hide in the client and the emulator at once: each
is checked against the other, and the emulator also against a client written from the protocol
facts alone. Only the protocol facts (terminators, the float32 layout) are shared.
"""

from __future__ import annotations

import numpy as np

from delsys_trigno.protocol import ASYNC_STOPPED, LINE_END, TERMINATOR

MAX_PACKET_BYTES = 4096


class CommandFramer:
    """The SDK acts on the commands of a packet when the packet's CR/LF CR/LF arrives.

    A packet may carry several commands, each ending in one CR/LF.
    """

    def __init__(self, max_packet_bytes: int = MAX_PACKET_BYTES) -> None:
        self._buffer = bytearray()
        self._max = max_packet_bytes

    def feed(self, data: bytes) -> list[str]:
        self._buffer.extend(data)
        commands: list[str] = []
        while True:
            end = self._buffer.find(TERMINATOR)
            if end < 0:
                break
            packet = bytes(self._buffer[:end])
            del self._buffer[: end + len(TERMINATOR)]
            for line in packet.split(LINE_END):
                text = line.decode("ascii", errors="replace").strip()
                if text:
                    commands.append(text)
        if len(self._buffer) > self._max:
            self._buffer.clear()
            commands.append("")  # an overlong packet is answered like an unknown command
        return commands


def encode_reply(text: str) -> bytes:
    """A reply (or the banner) as the server writes it: ASCII text and the CR/LF CR/LF terminator."""
    return text.encode("ascii") + TERMINATOR


def encode_stopped() -> bytes:
    """The asynchronous STOPPED, which ends with a single CR/LF."""
    return ASYNC_STOPPED.encode("ascii") + LINE_END


def encode_samples(rows: np.ndarray, little_endian: bool) -> bytes:
    """Samples (rows x channels) as the data ports carry them: float32, sample-major."""
    return np.ascontiguousarray(rows, dtype="<f4" if little_endian else ">f4").tobytes()
