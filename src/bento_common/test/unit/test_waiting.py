"""Waiting on evidence: a waiter wakes on the arrival it waits for and names what never came."""

from __future__ import annotations

import threading

import pytest

from bento_common.waiting import MAX_POLL_INTERVAL, Inbox, WaitTimeoutError, wait_for


def test_wait_for_returns_the_first_truthy_value():
    calls = []

    def condition():
        calls.append(1)
        return len(calls) if len(calls) >= 3 else 0

    assert wait_for(condition, "three calls", timeout=5, interval=0) == 3


def test_wait_for_names_what_it_waited_for():
    with pytest.raises(WaitTimeoutError, match="waiting for the servo to move"):
        wait_for(lambda: False, "the servo to move", timeout=0.05)


def test_inbox_wakes_on_arrival_from_another_thread():
    inbox = Inbox()
    mark = inbox.mark()
    release = threading.Event()

    def produce():
        release.wait()
        for value in range(5):
            inbox.put(value)

    thread = threading.Thread(target=produce)
    thread.start()
    release.set()
    assert inbox.wait_message(lambda v: v == 4, "the value 4", timeout=5, since=mark) == 4
    thread.join()
    assert inbox.items() == [0, 1, 2, 3, 4]
    assert inbox.wait_count(2, "two values", since=3) == [3, 4]


def test_inbox_timeout_counts_what_was_seen():
    inbox = Inbox()
    inbox(1)
    with pytest.raises(WaitTimeoutError, match=r"a 2 \(1 messages seen\)"):
        inbox.wait_message(lambda v: v == 2, "a 2", timeout=0.05)


def test_wait_for_polls_ever_less_often_up_to_its_ceiling(monkeypatch):
    pauses = []
    monkeypatch.setattr("bento_common.waiting.time.sleep", pauses.append)
    calls = []

    def condition():
        calls.append(1)
        return len(calls) >= 40

    assert wait_for(condition, "forty calls", timeout=60, interval=0.005)
    assert pauses[0] == 0.005
    assert all(later >= earlier for earlier, later in zip(pauses, pauses[1:]))
    assert pauses[-1] == MAX_POLL_INTERVAL and pauses.count(MAX_POLL_INTERVAL) > 20
