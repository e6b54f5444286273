"""record_bag's command line, split recordings read as one, and check_demonstration's verdicts."""

from __future__ import annotations

import os

import numpy as np
import pytest

from acrl_lfd.cli.check_demonstration import main as check_main
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.bags import recordings
from acrl_lfd.demonstrations.check import check_demonstration
from acrl_lfd.demonstrations.dataset import load_dataset
from acrl_lfd.demonstrations.rosbag_record import parse_duration, rosbag_command
from acrl_lfd.subject.recording import write_session
from acrl_lfd.subject.virtual_subject import VirtualSubject


def test_a_bag_name_or_a_prefix(tmp_path):
    named = rosbag_command(str(tmp_path / "s01.bag"), ["/a", "/b"], 64)
    assert named[:4] == ["rosbag", "record", "-O", str(tmp_path / "s01.bag")]
    assert "--split" in named and "--size=64" in named and named[-2:] == ["/a", "/b"]
    prefixed = rosbag_command("~/lfd/s01", ["/a"], 8)
    assert prefixed[2:4] == ["-o", os.path.join(os.path.expanduser("~"), "lfd", "s01")]
    with pytest.raises(ValueError, match="at least 1 MB"):
        rosbag_command("x.bag", ["/a"], 0)


def test_durations():
    assert parse_duration("") is None
    assert parse_duration("30") == 30.0 and parse_duration("2m") == 120.0 and parse_duration("1h") == 3600.0
    for bad in ("soon", "-5", "0s", "nan"):
        with pytest.raises(ValueError):
            parse_duration(bad)


def test_split_chunks_form_one_recording():
    assert recordings(["a_0.bag", "a_1.bag", "a_2.bag", "b.bag", "c_3.bag", "c_5.bag", "a_3.bag"]) == [
        ["a_0.bag", "a_1.bag", "a_2.bag"], ["b.bag"], ["c_3.bag"], ["c_5.bag"], ["a_3.bag"]]


# -- on bags --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def lfd():
    return load_config("lfd.yaml")


@pytest.fixture(scope="module")
def whole(tmp_path_factory, lfd):
    session = VirtualSubject(load_config("subject.yaml", None, {"session": {"duration": 10.0, "seed": 2}}),
                             lfd).synthesize()
    path = str(tmp_path_factory.mktemp("whole") / "whole.bag")
    write_session(session, path, lfd["topics"])
    return path


def _split(source, prefix, at):
    """The bag's messages before and after ``at`` s from its start, as chunks prefix_0.bag, prefix_1.bag."""
    import rosbag

    paths = [f"{prefix}_0.bag", f"{prefix}_1.bag"]
    with rosbag.Bag(source) as bag, rosbag.Bag(paths[0], "w") as first, rosbag.Bag(paths[1], "w") as second:
        start = bag.get_start_time()
        for topic, msg, when in bag.read_messages(raw=True):
            (first if when.to_sec() - start < at else second).write(topic, msg, when, raw=True)
    return paths


@pytest.mark.ros
def test_chunks_read_together_as_the_whole_recording(whole, lfd, tmp_path):
    chunks = _split(whole, str(tmp_path / "rec"), 4.0)
    together = load_dataset(chunks, lfd)
    reference = load_dataset([whole], lfd)
    assert len(together) == len(reference)
    np.testing.assert_allclose(together.targets, reference.targets)
    np.testing.assert_allclose(together.emg_differential, reference.emg_differential)


@pytest.mark.ros
def test_check_accepts_a_complete_demonstration(whole, lfd, capsys):
    result = check_demonstration([whole], lfd)
    assert result.usable and result.duration > 9.0
    assert result.topics["/trigno/emg"].rate == pytest.approx(2000 / 27, rel=0.01)
    assert result.topics["/lfd/targets"].gaps(result.max_gap) == []
    assert check_main([whole]) == 0
    out = capsys.readouterr().out
    assert "usable by train: yes" in out and "/bento/joint_states" in out


@pytest.mark.ros
def test_a_short_demonstration_is_usable_with_a_warning(whole, lfd, tmp_path, capsys):
    result = check_demonstration([whole], lfd)  # about ten seconds, against the default five minutes
    assert lfd["alignment"]["min_duration"] == 300.0
    assert result.usable and len(result.warnings) == 1 and "alignment.min_duration" in result.warnings[0]
    assert check_main([whole]) == 0  # a warning, not a refusal
    out = capsys.readouterr().out
    assert "warning: only" in out and "less than the 300 s" in out
    enough = tmp_path / "enough.yaml"
    enough.write_text("alignment:\n  min_duration: 5.0\n")
    assert check_main([whole, "--config", str(enough)]) == 0
    assert "warning" not in capsys.readouterr().out


@pytest.mark.ros
def test_check_reports_a_gap_and_refuses_what_train_cannot_use(lfd, tmp_path, whole, capsys):
    import rosbag

    gapped, no_emg = str(tmp_path / "gapped.bag"), str(tmp_path / "no_emg.bag")
    with rosbag.Bag(whole) as bag, rosbag.Bag(gapped, "w") as out, rosbag.Bag(no_emg, "w") as lacking:
        start = bag.get_start_time()
        for topic, msg, when in bag.read_messages(raw=True):
            if not (topic == "/lfd/targets" and 3.0 < when.to_sec() - start < 4.5):
                out.write(topic, msg, when, raw=True)
            if topic != "/trigno/emg":
                lacking.write(topic, msg, when, raw=True)
    result = check_demonstration([gapped], lfd)
    gaps = result.topics["/lfd/targets"].gaps(result.max_gap)
    assert len(gaps) == 1 and gaps[0][1] == pytest.approx(1.5, abs=0.1)
    assert result.usable and any("dropped" in note for note in result.notes)
    assert check_main([no_emg]) == 1
    out = capsys.readouterr().out
    assert "usable by train: NO" in out and "lacks /trigno/emg" in out


@pytest.mark.ros
def test_a_missing_or_unreadable_bag_is_an_error(tmp_path, capsys):
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"not a bag" * 50)
    assert check_main([str(junk)]) == 2
    assert check_main([str(tmp_path / "missing.bag")]) == 2
    err = capsys.readouterr().err
    assert "junk.bag" in err and "does not exist" in err
