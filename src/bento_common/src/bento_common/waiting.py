"""Waiting on positive evidence, for tests and benchmarks of every package.

A test waits until something it can see has happened, never for a fixed time: ``wait_for`` polls a
condition and fails with what it was waiting for. "Nothing happened" is checked after something
*later* did: send the command that must be ignored, then one that must be applied, wait for the
second to show (``Inbox.wait_for``), and only then look for the first.

``Inbox`` collects messages from any thread (use it as a subscriber callback) and wakes a waiter on
every arrival rather than on a polling tick. Nothing here imports ROS.
"""

from __future__ import annotations

import threading
import time
from typing import Any, Callable, TypeVar

T = TypeVar("T")
DEFAULT_TIMEOUT = 30.0  # [s] generous: a loaded 2-core CI machine is slow, a correct driver is not absent
POLL_BACKOFF = 1.25  # each unmet poll waits this much longer than the last ...
MAX_POLL_INTERVAL = 0.05  # [s] ... up to this: 20 polls a second, not 200, once a wait has lasted ~0.1 s


class WaitTimeoutError(AssertionError):
    """The awaited evidence did not appear; the message says what was awaited and for how long."""


def wait_for(condition: Callable[[], T], what: str, timeout: float = DEFAULT_TIMEOUT,
             interval: float = 0.005) -> T:
    """The first truthy value of ``condition()``; WaitTimeoutError naming ``what`` after ``timeout`` s.

    Polls every ``interval`` s at first, then ever less often, up to every ``MAX_POLL_INTERVAL`` s: a
    long wait (a recording, a launch starting) must not take the CPU that the nodes it waits on need.
    """
    deadline = time.monotonic() + timeout
    pause = interval
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() >= deadline:
            raise WaitTimeoutError(f"timed out after {timeout:g} s waiting for {what}")
        time.sleep(pause)
        pause = min(pause * POLL_BACKOFF, max(interval, MAX_POLL_INTERVAL))


class Inbox:
    """Messages in arrival order, safe to fill from callback threads and to wait on."""

    def __init__(self) -> None:
        self._items: list[Any] = []
        self._changed = threading.Condition()

    def put(self, item: Any) -> None:
        with self._changed:
            self._items.append(item)
            self._changed.notify_all()

    __call__ = put

    def items(self, since: int = 0) -> list[Any]:
        """A copy of the messages from index ``since`` on (a ``mark()`` taken earlier)."""
        with self._changed:
            return list(self._items[since:])

    def mark(self) -> int:
        """The index the next message will have, to wait for or inspect only what comes after it."""
        with self._changed:
            return len(self._items)

    def latest(self) -> Any | None:
        with self._changed:
            return self._items[-1] if self._items else None

    def clear(self) -> None:
        with self._changed:
            self._items.clear()

    def __len__(self) -> int:
        with self._changed:
            return len(self._items)

    def wait_for(self, condition: Callable[[list[Any]], T], what: str, timeout: float = DEFAULT_TIMEOUT,
                 since: int = 0, recheck: float = 0.05) -> T:
        """The first truthy ``condition(messages since the mark)``, re-evaluated on every arrival.

        ``recheck`` also re-evaluates on a timer, for conditions that read state beyond the messages.
        """
        deadline = time.monotonic() + timeout
        with self._changed:
            while True:
                value = condition(self._items[since:])
                if value:
                    return value
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise WaitTimeoutError(f"timed out after {timeout:g} s waiting for {what} "
                                      f"({len(self._items) - since} messages seen)")
                self._changed.wait(min(remaining, recheck))

    def wait_message(self, match: Callable[[Any], bool], what: str, timeout: float = DEFAULT_TIMEOUT,
                     since: int = 0) -> Any:
        """The first message from ``since`` on for which ``match`` holds."""
        def found(messages: list[Any]) -> Any:
            return next((m for m in messages if match(m)), None)

        return self.wait_for(found, what, timeout, since)

    def wait_count(self, count: int, what: str, timeout: float = DEFAULT_TIMEOUT,
                   since: int = 0) -> list[Any]:
        """The first ``count`` messages from ``since`` on, once that many have come."""
        return self.wait_for(lambda m: m[:count] if len(m) >= count else None, what, timeout, since)
