"""Why a node or a command refuses to start, and the exit status of each cause, the same in every package.

roslaunch itself exits 0 when a required node dies; its log names the node's status
("process has died [pid ..., exit code 2, ...]"), and an offline check gives the same answer, so a
script tells the causes apart by the status alone.
"""

from __future__ import annotations

from typing import Iterable

from bento_common.validation import ConfigError

EXIT_BAD_CONFIG = 2  # the configuration is invalid: fix the file (every problem is listed)
EXIT_STARTUP_FAILED = 3  # the configuration is valid but the hardware is not there as configured


class StartupError(RuntimeError):
    """The configuration is valid, but what it names is not there (no port, no device, a wrong model)."""


def exit_status(error: BaseException, errors: Iterable[type] = (),
                startup_errors: Iterable[type] = ()) -> int | None:
    """The exit status ``error`` gives a program that could not start, or None when it is not a refusal.

    ``errors`` are a package's own exception types that mean a bad configuration besides ConfigError
    (a calibration file, a policy file), ``startup_errors`` those that mean missing hardware besides
    StartupError.
    """
    if isinstance(error, (ConfigError, *errors)):
        return EXIT_BAD_CONFIG
    if isinstance(error, (StartupError, *startup_errors)):
        return EXIT_STARTUP_FAILED
    return None
