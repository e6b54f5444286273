"""Errors that mean the same thing in every package, so one place can map each to its exit status."""

from __future__ import annotations


class StartupError(RuntimeError):
    """The configuration is valid, but what it names is not there (no port, no device, a wrong model).

    A node that cannot start for this reason exits with ``EXIT_STARTUP_FAILED``; a ConfigError (fix
    the file) exits with ``EXIT_BAD_CONFIG``.
    """
