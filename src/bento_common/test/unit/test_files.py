"""An output file appears whole or not at all, with the permissions of a newly created file."""

from __future__ import annotations

import os

import pytest

from bento_common.files import atomic_output, write_text_atomically


def test_the_file_appears_only_once_written(tmp_path):
    target = tmp_path / "out" / "policy.npz"
    with atomic_output(str(target), ".npz") as partial:
        assert partial.endswith(".npz.partial") and os.path.dirname(partial) == str(target.parent)
        assert not target.exists()
        with open(partial, "w") as stream:
            stream.write("done")
    assert target.read_text() == "done"
    assert os.listdir(target.parent) == ["policy.npz"]


def test_an_error_leaves_the_old_file_and_no_partial_one(tmp_path):
    target = tmp_path / "metrics.json"
    target.write_text("old")
    with pytest.raises(RuntimeError, match="interrupted"), atomic_output(str(target)) as partial:
        with open(partial, "w") as stream:
            stream.write("half")
        raise RuntimeError("interrupted")
    assert target.read_text() == "old"
    assert os.listdir(tmp_path) == ["metrics.json"]


def test_the_file_gets_the_umask_permissions(tmp_path):
    previous = os.umask(0o022)
    try:
        write_text_atomically(str(tmp_path / "port"), "5050\n")
    finally:
        os.umask(previous)
    assert (tmp_path / "port").read_text() == "5050\n"
    assert (tmp_path / "port").stat().st_mode & 0o777 == 0o644
