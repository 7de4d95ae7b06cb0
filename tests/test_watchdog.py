"""Tests of icropt.batch's time limit (icropt/batch/_watchdog.py): the watchdog thread
stops Python code past its limit, survives raises landing in its own code, and ends a
process stuck in a C call."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import pytest
from support_batch import STOP_SLACK

from icropt.batch import MAX_TASK_TIMEOUT, TaskTimeout, time_limit
from icropt.batch._watchdog import _get_watchdog
from icropt.errors import ParameterError

#: The interpreter's thread switch interval (seconds) while blocks race their limits.
SWITCH_INTERVAL = 5e-5


def test_time_limit_stops_python_code_and_leaves_nothing_behind():
    t0 = time.perf_counter()
    with pytest.raises(TaskTimeout):
        with time_limit(0.1):
            while True:
                pass
    assert time.perf_counter() - t0 < 0.1 + STOP_SLACK
    # a block that ends in time is not interrupted later
    with time_limit(0.05):
        pass
    t1 = time.perf_counter()
    while time.perf_counter() - t1 < 0.3:
        pass


def test_time_limit_races_leave_no_stray_exception():
    # a busy loop holds the GIL: the watchdog thread gets it only at the switch
    # interval (5 ms by default), after these 1 ms blocks are over, so under load
    # it might never fire in one; a 50 us interval lets the raise land anywhere
    stopped = 0
    interval = sys.getswitchinterval()
    sys.setswitchinterval(SWITCH_INTERVAL)
    try:
        for k in range(200):
            try:
                with time_limit(0.001 * (k % 3) + 0.0005):
                    t0 = time.perf_counter()
                    while time.perf_counter() - t0 < 0.001:
                        pass
            except TaskTimeout:
                stopped += 1
    finally:
        sys.setswitchinterval(interval)
    assert 0 < stopped <= 200
    t1 = time.perf_counter()
    while time.perf_counter() - t1 < 0.3:  # nothing arrives once every block is left
        pass


def test_time_limits_are_checked_and_the_watchdog_outlives_a_far_deadline():
    for bad in (1e308, MAX_TASK_TIMEOUT * 2, float("nan"), -1.0, 0, "1", True):
        with pytest.raises(ParameterError, match="seconds"):
            with time_limit(bad):
                pass
    with pytest.raises(ParameterError, match="grace"):
        with time_limit(1.0, grace=float("inf")):
            pass
    dog = _get_watchdog()
    token = dog.add(1e308, 1e308)  # past what a timer takes: the watchdog sleeps its longest
    try:
        time.sleep(0.1)
        alive = [t for t in threading.enumerate() if t.name == "icropt-time-limit"]
        assert alive and all(t.is_alive() for t in alive)
    finally:
        dog.remove(token)
    with pytest.raises(TaskTimeout):
        with time_limit(0.05):
            while True:
                pass


#: Blocks of the watchdog stress test, and the longest wait for the watchdog's lock.
WATCHDOG_ROUNDS = 600
WATCHDOG_WAIT = 5.0


def _spin(seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        pass


def test_raises_landing_in_the_watchdogs_own_code_never_leave_its_lock_held():
    # Limits just shorter than their blocks, so that raises (repeated every 50 ms)
    # often land while the thread registers or removes its deadline. With a
    # threading.Condition's reentrant lock, one landing inside Condition.__enter__
    # left the lock owned by this thread after a few hundred blocks, and the
    # watchdog never woke again (the next block spun for ever).
    dog = _get_watchdog()
    timeouts = 0
    for k in range(WATCHDOG_ROUNDS):
        try:
            with time_limit(0.0005):
                _spin(0.002)
        except TaskTimeout:
            timeouts += 1
        assert dog.lock.acquire(timeout=WATCHDOG_WAIT), f"lock held after block {k}"
        dog.lock.release()
    assert timeouts > 0
    t0 = time.monotonic()
    with pytest.raises(TaskTimeout):
        with time_limit(0.05):
            _spin(WATCHDOG_WAIT)  # returns (and the test fails) if the watchdog is stuck
    assert time.monotonic() - t0 < WATCHDOG_WAIT


def test_time_limit_ends_a_process_stuck_in_a_c_call():
    code = (
        "import time\nfrom icropt.batch import time_limit\n"
        "with time_limit(0.2, grace=0.3):\n    time.sleep(30)\n"
    )
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-c", code], timeout=20)
    assert proc.returncode == 70
    assert time.perf_counter() - t0 < 10
