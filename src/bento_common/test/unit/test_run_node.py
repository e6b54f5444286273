"""A node that cannot start says so once, naming itself, and exits with the status of the cause."""

from __future__ import annotations

import pytest

pytest.importorskip("rospy")
pytestmark = pytest.mark.ros

from bento_common.errors import EXIT_BAD_CONFIG, EXIT_STARTUP_FAILED, StartupError, exit_status  # noqa: E402
from bento_common.nodes import run  # noqa: E402
from bento_common.validation import ConfigError  # noqa: E402


class FakeRospy:
    def __init__(self) -> None:
        self.calls: list = []

    def init_node(self, name: str) -> None:
        self.calls.append(("init_node", name))

    def logfatal(self, text: str, *args) -> None:
        self.calls.append(("logfatal", text % args))

    def spin(self) -> None:
        self.calls.append(("spin",))


class CalibrationError(ValueError):
    pass


@pytest.fixture()
def rospy(monkeypatch):
    fake = FakeRospy()
    monkeypatch.setattr(run, "rospy", fake)
    return fake


def failing(error: BaseException):
    def factory():
        raise error

    return factory


def test_a_node_that_starts_spins(rospy):
    built = []
    run.run_node("trigno", lambda: built.append("node"))
    assert built == ["node"] and rospy.calls == [("init_node", "trigno"), ("spin",)]


@pytest.mark.parametrize(("error", "status"), [
    (ConfigError(["~port: missing"], "/trigno"), EXIT_BAD_CONFIG),
    (CalibrationError("bad calibration"), EXIT_BAD_CONFIG),
    (StartupError("no servo 3"), EXIT_STARTUP_FAILED),
    (OSError("no such device"), EXIT_STARTUP_FAILED),
])
def test_each_cause_has_its_status_and_one_fatal_line(rospy, error, status):
    with pytest.raises(SystemExit) as exit_:
        run.run_node("glove_sim", failing(error), errors=(CalibrationError,), startup_errors=(OSError,))
    assert exit_.value.code == status
    assert rospy.calls == [("init_node", "glove_sim"), ("logfatal", f"glove_sim: refusing to start: {error}")]


def test_a_bug_keeps_its_traceback(rospy):
    with pytest.raises(KeyError):
        run.run_node("gvf", failing(KeyError("weights")))
    assert [c[0] for c in rospy.calls] == ["init_node"]


def test_the_status_of_an_error_that_is_not_a_refusal_is_none():
    assert exit_status(ValueError("x")) is None
    assert exit_status(ValueError("x"), errors=(ValueError,)) == EXIT_BAD_CONFIG
