"""Fixtures shared by the client's and the emulator's tests: cut byte streams, refused preset files."""

from __future__ import annotations

from typing import Callable, Iterable

import pytest

from bento_common.validation import ConfigError


def _feed_pieces(framer, data: bytes, cuts: Iterable[int]) -> list:
    out = []
    bounds = [0, *sorted(cuts), len(data)]
    for a, b in zip(bounds, bounds[1:]):
        out += framer.feed(data[a:b])
    return out


@pytest.fixture
def feed_pieces() -> Callable[..., list]:
    """What a framer makes of `data` when it arrives cut at `cuts`: a byte stream may be cut anywhere."""
    return _feed_pieces


def _refusal(call: Callable[..., object], *args: object) -> str:
    with pytest.raises(ConfigError) as raised:
        call(*args)
    return str(raised.value)


@pytest.fixture
def refusal() -> Callable[..., str]:
    """The message of the ConfigError that `call(*args)` refuses with: one refusal names every problem."""
    return _refusal


@pytest.fixture
def preset_problems(tmp_path) -> Callable[..., tuple]:
    """A preset file `name` holding `text`, and the message of the ConfigError that `read` refuses it with."""

    def problems(name: str, text: str, read: Callable[[str], object]) -> tuple:
        path = tmp_path / name
        path.write_text(text)
        return path, _refusal(read, str(path))

    return problems
