"""icropt.memory: numpy's huge-page advice is off while the solver runs, and only then."""

from __future__ import annotations

import threading
import warnings

import pytest
from support import RECT_2x1

import icropt
from icropt import memory, pipeline
from icropt.memory import NUMPY_SWITCH, solver_memory

setter = memory._advice_setter()
pytestmark = pytest.mark.skipif(setter is None, reason="this numpy gives no huge-page advice")


def advice() -> bool:
    """numpy's current advice, read by setting it to what it is."""
    now = setter(True)
    setter(now)
    return bool(now)


@pytest.fixture
def numpy_advice(monkeypatch):
    """The advice on, no user choice in the environment; numpy's state restored after."""
    monkeypatch.delenv(NUMPY_SWITCH, raising=False)
    before = setter(True)
    yield
    setter(before)


def test_off_during_a_solve_and_restored_after(numpy_advice, monkeypatch):
    seen = []
    real = pipeline.optimise

    def spy(*args, **kwargs):
        seen.append(advice())
        return real(*args, **kwargs)

    monkeypatch.setattr(pipeline, "optimise", spy)
    res = icropt.optimal_icr(RECT_2x1, 20, certify=False)
    assert res.found
    assert seen and not any(seen)
    assert advice() is True


def test_restored_after_an_exception(numpy_advice):
    with pytest.raises(RuntimeError, match="inside"):
        with solver_memory():
            assert advice() is False
            raise RuntimeError("inside")
    assert advice() is True


def test_a_user_who_turned_it_off_keeps_it_off(numpy_advice):
    setter(False)
    with solver_memory():
        assert advice() is False
    assert advice() is False


def test_nested_solves_restore_once_at_the_outermost_end(numpy_advice):
    with solver_memory():
        with solver_memory():
            assert advice() is False
        assert advice() is False
    assert advice() is True


def test_the_environment_switch_wins(numpy_advice, monkeypatch):
    monkeypatch.setenv(NUMPY_SWITCH, "1")
    with solver_memory():
        assert advice() is True
    setter(False)
    with solver_memory():
        assert advice() is False
    assert advice() is False


def test_overlapping_threads_share_one_switch(numpy_advice):
    # thread A enters, B enters, A leaves (still off: B is running), B leaves
    a_in, b_in, a_out = threading.Event(), threading.Event(), threading.Event()
    seen: dict[str, bool] = {}

    def a():
        with solver_memory():
            a_in.set()
            b_in.wait(5)
        seen["after A"] = advice()
        a_out.set()

    def b():
        a_in.wait(5)
        with solver_memory():
            b_in.set()
            a_out.wait(5)
            seen["B after A left"] = advice()

    threads = [threading.Thread(target=a), threading.Thread(target=b)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(10)
    assert seen == {"after A": False, "B after A left": False}
    assert advice() is True


def test_a_child_forked_during_a_solve_restores_the_advice(numpy_advice):
    import os

    if not hasattr(os, "fork"):
        pytest.skip("no fork on this platform")
    with solver_memory():
        with warnings.catch_warnings():
            # Python 3.12+ warns about forking a process with threads
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
        if pid == 0:  # the child: no solve is running here
            ok = advice() is True and memory._depth == 0
            with solver_memory():
                ok = ok and advice() is False
            ok = ok and advice() is True
            os._exit(0 if ok else 1)
        _, status = os.waitpid(pid, 0)
        assert advice() is False
    assert os.waitstatus_to_exitcode(status) == 0
    assert advice() is True
