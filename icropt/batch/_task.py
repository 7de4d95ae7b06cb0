"""One Dask task, as it runs on a worker: :func:`solve_task` (some objects, each at
some frictions) and :func:`_solve_one` (one object at one friction, within the time
limit).
"""

from __future__ import annotations

import time

from .._messages import one_line
from ..errors import ICRError
from ._watchdog import TaskTimeout, time_limit


def _timed_out(criterion: str, timeout: float) -> tuple:
    msg = f"timed out after {timeout:g} s (the time limit of one object at one friction)"
    return (criterion, None, "TaskTimeout", msg)


def _solve_one(obj, half, mu, criteria, mode, certify, timeout, gripper=None, three=None):
    """Solve one object at one friction for each criterion, within the time limit.

    With ``three`` (the keywords of :func:`icropt.three_finger_icr` besides
    the fingertip's radius), three fingers instead of two.

    Returns ``([(criterion, ICR or None, error_type, error), ...], seconds)``;
    invalid objects, solver trouble and the time limit give error entries.
    Every criterion whose entry was made past the limit is a ``TaskTimeout``
    entry, whether or not the watchdog's raise arrived in time (it may land in
    a garbage-collector callback, which swallows it): the elapsed time decides.
    """
    from ..api import optimal_icr
    from ..geometry import grasp_object

    t0 = time.perf_counter()
    out: list[tuple] = []
    at: list[float] = []  # seconds after t0 at which each entry of out was made

    def add(entries) -> None:
        out.extend(entries)
        at.extend([time.perf_counter() - t0] * len(entries))

    try:
        with time_limit(timeout):
            try:
                obj = grasp_object(obj)
            except ICRError as e:
                add([(c, None, type(e).__name__, one_line(e)) for c in criteria])
            else:
                for c in criteria:
                    try:
                        if three is not None:
                            from ..three_finger import three_finger_icr

                            radius = (gripper or {}).get("finger_radius")
                            res = three_finger_icr(
                                obj, half if mu is None else None, mu=mu, criterion=c,
                                finger_radius=radius, **three,
                            )  # fmt: skip
                        else:
                            res = optimal_icr(
                                obj,
                                half if mu is None else None,
                                mu=mu,
                                criterion=c,
                                mode=mode,
                                certify=certify,
                                **(gripper or {}),
                            )
                        add([(c, res, None, None)])
                    except ICRError as e:
                        add([(c, None, type(e).__name__, one_line(e))])
    except TaskTimeout:
        pass
    seconds = time.perf_counter() - t0
    if timeout is None:
        return out, seconds
    kept = {e[0]: e for e, t in zip(out, at, strict=True) if t <= timeout}
    return [kept.get(c) or _timed_out(c, timeout) for c in criteria], seconds


def solve_task(objects, mode, certify, timeout, gripper=None, three=None):
    """One Dask task: some objects, each at some frictions (runs on a worker).

    ``objects`` is ``[(geometry, [(half, mu or None, criteria), ...]), ...]``;
    the result has the same shape, with :func:`_solve_one`'s output per
    friction. The rings of each object are built once, within the time limit:
    when that alone takes longer, every friction of the object is a timeout.
    """
    from ..geometry import grasp_object

    out = []
    for geometry, jobs in objects:
        obj = geometry
        if timeout is not None or len(jobs) > 1:
            t0 = time.perf_counter()
            over = False
            try:
                with time_limit(timeout):
                    obj = grasp_object(geometry)
            except ICRError:
                obj = geometry  # each friction below reports it
            except TaskTimeout:
                over = True
            seconds = time.perf_counter() - t0
            if over or (timeout is not None and seconds > timeout):
                out.append([([_timed_out(c, timeout) for c in cr], seconds) for _, _, cr in jobs])
                continue
        out.append(
            [_solve_one(obj, h, m, c, mode, certify, timeout, gripper, three) for h, m, c in jobs]
        )
    return out
