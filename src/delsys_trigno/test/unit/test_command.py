"""The client's command-port framing and reply interpretation, under every way the byte stream can be cut."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from delsys_trigno.client import command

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


def test_encode_command_appends_the_packet_terminator() -> None:
    assert command.encode_command("START") == b"START\r\n\r\n"
    assert command.encode_command("  SENSOR 1 MODE?  ") == b"SENSOR 1 MODE?\r\n\r\n"


@pytest.mark.parametrize("bad", ["", "   ", "START\r\nSTOP", "SENSOR\n1", "D\u00e9marrer"])
def test_encode_command_rejects_what_the_server_cannot_parse(bad: str) -> None:
    with pytest.raises(ValueError):
        command.encode_command(bad)


def test_replies_survive_every_single_cut(feed_pieces) -> None:
    for cut in range(len(STREAM) + 1):
        assert feed_pieces(command.ReplyFramer(), STREAM, [cut]) == EXPECTED, cut


def test_replies_survive_every_pair_of_cuts(feed_pieces) -> None:
    for cuts in itertools.combinations(range(1, len(STREAM)), 2):
        assert feed_pieces(command.ReplyFramer(), STREAM, cuts) == EXPECTED, cuts


def test_replies_survive_byte_by_byte_and_random_cuts(feed_pieces) -> None:
    assert feed_pieces(command.ReplyFramer(), STREAM, range(1, len(STREAM))) == EXPECTED
    rng = np.random.default_rng(7)
    for _ in range(300):
        cuts = rng.choice(np.arange(1, len(STREAM)), size=int(rng.integers(1, 20)), replace=False)
        assert feed_pieces(command.ReplyFramer(), STREAM, cuts.tolist()) == EXPECTED


def test_pending_bytes_are_kept_until_the_terminator() -> None:
    framer = command.ReplyFramer()
    assert framer.feed(b"O") == []
    assert framer.feed(b"K\r\n") == []
    assert framer.pending == b"OK\r\n"
    assert framer.feed(b"\r\n") == [("reply", "OK")]


def test_non_ascii_and_control_bytes_are_protocol_errors() -> None:
    with pytest.raises(command.TrignoProtocolError, match="non-ASCII"):
        command.ReplyFramer().feed(b"\xff\xfe\r\n\r\n")
    with pytest.raises(command.TrignoProtocolError, match="control characters"):
        command.ReplyFramer().feed(b"O\x00K\r\n\r\n")


def test_a_reply_without_terminator_cannot_grow_without_bound() -> None:
    framer = command.ReplyFramer(max_reply_bytes=64)
    framer.feed(b"x" * 64)
    with pytest.raises(command.TrignoProtocolError, match="without a reply terminator"):
        framer.feed(b"y")


def test_refusals_raise_their_own_errors() -> None:
    assert command.check_reply("SENSOR 1 MODE?", "40") == "40"
    with pytest.raises(command.InvalidCommandError, match="does not know"):
        command.check_reply("FOO", "INVALID COMMAND")
    with pytest.raises(command.CannotCompleteError, match="current state"):
        command.check_reply("SENSOR 9 TYPE?", "CANNOT COMPLETE")
    command.expect_ok("START", "OK")
    with pytest.raises(command.UnexpectedReplyError, match="expected OK"):
        command.expect_ok("START", "accepted")


@pytest.mark.parametrize(
    ("reply", "value"),
    [("YES", True), ("NO", False), ("UPSAMPLING ON", True), ("UPSAMPLING OFF", False), ("on", True)],
)
def test_flags(reply: str, value: bool) -> None:
    assert command.parse_flag("UPSAMPLING?", reply) is value


def test_flag_and_number_errors_name_the_command() -> None:
    with pytest.raises(command.UnexpectedReplyError, match="UPSAMPLING"):
        command.parse_flag("UPSAMPLING?", "MAYBE")
    with pytest.raises(command.UnexpectedReplyError, match="a number"):
        command.parse_number("FRAME INTERVAL?", "soon")
    assert command.parse_number("FRAME INTERVAL?", "0.0135") == pytest.approx(0.0135)
