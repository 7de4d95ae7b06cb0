"""How the solver asks the operating system for memory.

The solver makes many large, short-lived numpy arrays: on a star or a comb
of 4000 vertices, a few hundred MiB of temporaries per call, each used for
one vectorised pass and freed. On Linux, numpy advises the kernel to back
every array of 4 MiB or more with transparent huge pages
(``madvise(MADV_HUGEPAGE)``). Where ``/sys/kernel/mm/transparent_hugepage``
says ``madvise`` (the common default), the first touch of such an array
makes the kernel find, and zero, 2 MiB of contiguous memory at once; on a
virtual machine whose host has not yet backed that memory, or on a
fragmented host, that costs far more than the pass itself. On the
benchmark machine a comb of 4000 vertices took 6.8 to 8.0 s in a fresh
process (5 to 6 s of it in the kernel) with the advice, 1.8 to 1.9 s
without; warm calls, and every family that makes fewer explicit pieces,
were the same either way (``docs/performance.md``, "Huge pages").

:func:`solver_memory` turns numpy's advice off while the solver runs and
restores it afterwards. It leaves numpy alone when the user has chosen:
``NUMPY_MADVISE_HUGEPAGE`` set in the environment (numpy's own switch,
read when numpy is imported) wins. The setting is per process, so
overlapping solves in several threads share one switch: the first to enter
turns it off and the last to leave restores it. A process forked during a
solve starts with no solve running and numpy's advice restored.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager

#: numpy's environment switch for its huge-page advice; when set, icropt
#: leaves the advice as the user chose it.
NUMPY_SWITCH = "NUMPY_MADVISE_HUGEPAGE"

_lock = threading.Lock()
_depth = 0
_saved = True


def _advice_setter() -> Callable[[bool], bool] | None:
    """numpy's setter of its huge-page advice (returns the previous value), if any."""
    try:
        from numpy._core import multiarray  # numpy >= 2
    except ImportError:  # pragma: no cover - numpy 1.x
        from numpy.core import multiarray
    return getattr(multiarray, "_set_madvise_hugepage", None)


def _after_fork_in_child() -> None:
    # the child runs none of the parent's solves: forget them, restore the advice
    global _lock, _depth
    _lock = threading.Lock()
    if _depth:
        _depth = 0
        setter = _advice_setter()
        if setter is not None:
            setter(_saved)


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork_in_child)


@contextmanager
def solver_memory() -> Iterator[None]:
    """Run the enclosed solve without numpy's huge-page advice.

    Nothing changes when ``NUMPY_MADVISE_HUGEPAGE`` is set in the
    environment or when this numpy has no such advice. Re-entrant and
    thread-safe; the advice is restored when the last enclosing solve ends,
    exceptions included. Only the speed of the allocations changes, never
    an array's contents.
    """
    global _depth, _saved
    setter = _advice_setter()
    if setter is None or NUMPY_SWITCH in os.environ:
        yield
        return
    with _lock:
        if _depth == 0:
            _saved = bool(setter(False))
        _depth += 1
    try:
        yield
    finally:
        with _lock:
            _depth -= 1
            if _depth == 0:
                setter(_saved)
