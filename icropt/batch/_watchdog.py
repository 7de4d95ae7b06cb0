"""The time limit of a solve: :func:`time_limit` and the one watchdog thread per
process that raises :class:`TaskTimeout` (``PyThreadState_SetAsyncExc``) in a thread
past its limit, and ends the process when a C call holds it past the grace.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import os
import sys
import threading
import time
from typing import Any

import numpy as np

from ..errors import ParameterError

#: Seconds past the time limit a solve may stay inside one C call before its
#: worker process is ended (its nanny starts a new one).
HARD_KILL_GRACE = 10.0
#: Longest time limit of a task, in seconds (about 11.6 days; far longer ones
#: overflow the watchdog's timer).
MAX_TASK_TIMEOUT = 1e6


class TaskTimeout(BaseException):
    """Raised inside a solve that ran past its time limit (not an ``Exception``,
    so that no ``except Exception`` in the solver swallows it)."""


def _async_raise(thread_id: int, exc: type[BaseException] | None) -> None:
    ctypes.pythonapi.PyThreadState_SetAsyncExc(
        ctypes.c_ulong(thread_id), ctypes.py_object(exc) if exc is not None else None
    )


class _Watchdog:
    """One thread per process that raises :class:`TaskTimeout` in threads past their limit.

    Starting a thread per task costs milliseconds on a loaded machine (the new
    thread must be scheduled before ``start()`` returns); registering a
    deadline with this one costs microseconds.

    An asynchronous raise lands at the target thread's next check point, which
    may be inside this class's own code. Hence the one lock is a plain
    ``threading.Lock`` taken only by ``with`` (for a C lock, CPython leaves no
    check point between the acquisition and the block's own clean-up, so a raise
    landing there still releases it; ``threading.Condition``'s own ``__enter__``
    is Python code, and a raise landing inside it left its reentrant lock owned by
    the task's thread, so that the watchdog never woke again), and a thread
    leaving its block clears any raise not yet delivered while it holds the lock,
    when the watchdog cannot issue another.
    """

    #: Seconds between repeated raises in a thread that is still inside its block.
    REPEAT = 0.05
    #: Longest sleep of the watchdog thread (its timer takes no longer waits).
    LONGEST_WAIT = 3600.0

    def __init__(self) -> None:
        self.pid = os.getpid()
        self.lock = threading.Lock()
        self.cond = threading.Condition(self.lock)
        self.entries: dict[int, dict] = {}
        self.count = 0
        _quiet_unraisable_timeouts()
        threading.Thread(target=self._loop, name="icropt-time-limit", daemon=True).start()

    def entry(self, seconds: float, grace: float) -> dict:
        """A deadline for the calling thread, not yet watched (:meth:`arm` it)."""
        now = time.monotonic()
        return {
            "tid": threading.get_ident(),
            "due": now + seconds,
            "hard": now + seconds + grace,
            "fired": False,
            "token": None,
        }

    def arm(self, entry: dict) -> None:
        """Watch ``entry``; :meth:`disarm` it afterwards even if this raises."""
        with self.lock:
            self.count += 1
            entry["token"] = self.count
            self.entries[self.count] = entry
            self.cond.notify()

    def disarm(self, entry: dict) -> None:
        """Forget ``entry`` and drop a raise of it not yet delivered (again without
        harm, should a raise land in here: call it until it returns)."""
        with self.lock:
            self.entries.pop(entry["token"], None)
            if entry["fired"]:
                _async_raise(entry["tid"], None)

    def add(self, seconds: float, grace: float) -> int:
        """Watch a deadline of the calling thread; its token for :meth:`remove`."""
        entry = self.entry(seconds, grace)
        self.arm(entry)
        return entry["token"]

    def remove(self, token: int) -> None:
        """Forget the deadline of ``token`` (:meth:`add`)."""
        with self.lock:
            entry = self.entries.get(token)
        if entry is not None:
            self.disarm(entry)

    def _loop(self) -> None:
        while True:
            with self.lock:
                now = time.monotonic()
                for entry in self.entries.values():
                    if now >= entry["hard"]:
                        os._exit(70)  # stuck in a C call: let the nanny start a fresh worker
                    if now >= entry["due"]:
                        _async_raise(entry["tid"], TaskTimeout)
                        entry["fired"] = True
                        entry["due"] = now + self.REPEAT
                wake = min((e["due"] for e in self.entries.values()), default=math.inf)
                self.cond.wait(min(max(wake - now, 0.0), self.LONGEST_WAIT))


def check_seconds(name: str, value: Any, upper: float) -> float:
    """``value`` as a float of seconds in (0, upper], or a ParameterError naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.number)):
        raise ParameterError(f"{name} must be a number of seconds; got {value!r}")
    if not (math.isfinite(value) and 0 < value <= upper):
        raise ParameterError(f"{name} must be > 0 and at most {upper:g} s; got {value!r}")
    return float(value)


def _quiet_unraisable_timeouts() -> None:
    """Print nothing for a :class:`TaskTimeout` that landed where it cannot propagate.

    The raise may land in a garbage-collector callback or a ``__del__`` (as
    distributed's worker installs); Python then prints "Exception ignored in"
    with a traceback and carries on. That is expected: the watchdog raises
    again :attr:`_Watchdog.REPEAT` seconds later, and the elapsed time decides
    the row anyway. Other unraisable exceptions are shown as before.
    """
    previous = sys.unraisablehook
    if getattr(previous, "_icropt_quiet", False):
        return

    def hook(unraisable) -> None:
        if not isinstance(unraisable.exc_value, TaskTimeout):
            previous(unraisable)

    hook._icropt_quiet = True  # type: ignore[attr-defined]
    sys.unraisablehook = hook


_watchdog: _Watchdog | None = None
_watchdog_lock = threading.Lock()


def _get_watchdog() -> _Watchdog:
    global _watchdog
    with _watchdog_lock:
        if _watchdog is None or _watchdog.pid != os.getpid():  # none yet, or forked
            _watchdog = _Watchdog()
        return _watchdog


@contextlib.contextmanager
def time_limit(seconds: float | None, grace: float = HARD_KILL_GRACE):
    """Raise :class:`TaskTimeout` in the current thread once ``seconds`` have passed.

    A watchdog thread (one per process) raises the exception asynchronously in
    the calling thread (``PyThreadState_SetAsyncExc``), again every 50 ms
    until the block is left; it takes effect at the next Python bytecode, so
    a single long C call finishes first. If the thread is still inside the
    block ``grace`` seconds after the limit, the process is ended
    (``os._exit(70)``): on a Dask worker its nanny then starts a fresh worker,
    and the task is retried elsewhere up to
    ``distributed.scheduler.allowed-failures`` times.

    Parameters
    ----------
    seconds : float or None
        The time limit, > 0 and at most :data:`MAX_TASK_TIMEOUT`; None for none.
    grace : float
        Seconds after the limit before the process is ended, >= 0 and at most
        :data:`MAX_TASK_TIMEOUT`.

    Raises
    ------
    icropt.errors.ParameterError
        For a limit or grace that is not a number in its range (before the
        block runs).
    """
    if seconds is None:
        yield
        return
    seconds = check_seconds("seconds", seconds, MAX_TASK_TIMEOUT)
    if grace != 0:
        grace = check_seconds("grace", grace, MAX_TASK_TIMEOUT)
    dog = _get_watchdog()
    entry = dog.entry(seconds, grace)
    try:
        dog.arm(entry)
        yield
    finally:
        late = False
        while True:  # a raise may land while the deadline is being removed: remove again
            try:
                dog.disarm(entry)
                break
            except TaskTimeout:
                late = True
        if late:
            raise TaskTimeout
