"""The client's command-port framing and reply interpretation, under every way the byte stream can be cut."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from delsys_trigno.client.command import (
    CannotCompleteError,
    InvalidCommandError,
    ReplyFramer,
    TrignoProtocolError,
    UnexpectedReplyError,
    check_reply,
    encode_command,
    expect_ok,
    parse_flag,
    parse_number,
)

BANNER = b"Delsys Trigno System Digital Protocol Version 3.6.0 \r\n\r\n"
STREAM = (
    BANNER + b"OK\r\n\r\nSTOPPED\r\nINVALID COMMAND\r\n\r\n1925.92592592593\r\n\r\nSTOPPED\r\n\r\nYES\r\n\r\n"
)
EXPECTED = [
    ("reply", "Delsys Trigno System Digital Protocol Version 3.6.0"),
    ("reply", "OK"),
    ("async", "STOPPED"),
    ("reply", "INVALID COMMAND"),
    ("reply", "1925.92592592593"),
    ("async", "STOPPED"),
    ("reply", "YES"),
]


def feed_pieces(framer, data: bytes, cuts) -> list:
    out = []
    bounds = [0, *sorted(cuts), len(data)]
    for a, b in zip(bounds, bounds[1:]):
        out += framer.feed(data[a:b])
    return out


def test_encode_command_appends_the_packet_terminator() -> None:
    assert encode_command("START") == b"START\r\n\r\n"
    assert encode_command("  SENSOR 1 MODE?  ") == b"SENSOR 1 MODE?\r\n\r\n"


@pytest.mark.parametrize("bad", ["", "   ", "START\r\nSTOP", "SENSOR\n1", "D\u00e9marrer"])
def test_encode_command_rejects_what_the_server_cannot_parse(bad: str) -> None:
    with pytest.raises(ValueError):
        encode_command(bad)


def test_replies_survive_every_single_cut() -> None:
    for cut in range(len(STREAM) + 1):
        assert feed_pieces(ReplyFramer(), STREAM, [cut]) == EXPECTED, cut


def test_replies_survive_every_pair_of_cuts() -> None:
    for cuts in itertools.combinations(range(1, len(STREAM)), 2):
        assert feed_pieces(ReplyFramer(), STREAM, cuts) == EXPECTED, cuts


def test_replies_survive_byte_by_byte_and_random_cuts() -> None:
    assert feed_pieces(ReplyFramer(), STREAM, range(1, len(STREAM))) == EXPECTED
    rng = np.random.default_rng(7)
    for _ in range(300):
        cuts = rng.choice(np.arange(1, len(STREAM)), size=int(rng.integers(1, 20)), replace=False)
        assert feed_pieces(ReplyFramer(), STREAM, cuts.tolist()) == EXPECTED


def test_pending_bytes_are_kept_until_the_terminator() -> None:
    framer = ReplyFramer()
    assert framer.feed(b"O") == []
    assert framer.feed(b"K\r\n") == []
    assert framer.pending == b"OK\r\n"
    assert framer.feed(b"\r\n") == [("reply", "OK")]


def test_non_ascii_and_control_bytes_are_protocol_errors() -> None:
    with pytest.raises(TrignoProtocolError, match="non-ASCII"):
        ReplyFramer().feed(b"\xff\xfe\r\n\r\n")
    with pytest.raises(TrignoProtocolError, match="control characters"):
        ReplyFramer().feed(b"O\x00K\r\n\r\n")


def test_a_reply_without_terminator_cannot_grow_without_bound() -> None:
    framer = ReplyFramer(max_reply_bytes=64)
    framer.feed(b"x" * 64)
    with pytest.raises(TrignoProtocolError, match="without a reply terminator"):
        framer.feed(b"y")


def test_refusals_raise_their_own_errors() -> None:
    assert check_reply("SENSOR 1 MODE?", "40") == "40"
    with pytest.raises(InvalidCommandError, match="does not know"):
        check_reply("FOO", "INVALID COMMAND")
    with pytest.raises(CannotCompleteError, match="current state"):
        check_reply("SENSOR 9 TYPE?", "CANNOT COMPLETE")
    expect_ok("START", "OK")
    with pytest.raises(UnexpectedReplyError, match="expected OK"):
        expect_ok("START", "accepted")


@pytest.mark.parametrize(
    ("reply", "value"),
    [("YES", True), ("NO", False), ("UPSAMPLING ON", True), ("UPSAMPLING OFF", False), ("on", True)],
)
def test_flags(reply: str, value: bool) -> None:
    assert parse_flag("UPSAMPLING?", reply) is value


def test_flag_and_number_errors_name_the_command() -> None:
    with pytest.raises(UnexpectedReplyError, match="UPSAMPLING"):
        parse_flag("UPSAMPLING?", "MAYBE")
    with pytest.raises(UnexpectedReplyError, match="a number"):
        parse_number("FRAME INTERVAL?", "soon")
    assert parse_number("FRAME INTERVAL?", "0.0135") == pytest.approx(0.0135)
