"""Fixtures shared by the framing tests of the client's and the emulator's codecs."""

from __future__ import annotations

from typing import Callable, Iterable

import pytest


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
