""":func:`solve_many`: the batch's options checked, its rows planned into tasks
(skipping rows already done), the tasks run on the cluster within a window, their
results turned into :class:`~icropt.batch.BatchRecord` rows as they finish.
"""

from __future__ import annotations

import contextlib
import uuid
from collections.abc import Callable, Container, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._messages import one_line
from .._typing import Criterion, Mode, ThreeFingerCriterion
from ..errors import ParameterError
from ._cluster import dask_client, import_distributed, worker_count
from ._inputs import items_from_objects
from ._rows import GRIPPER_FIELDS, BatchItem, BatchRecord, record_key
from ._task import solve_task
from ._watchdog import MAX_TASK_TIMEOUT, check_seconds

#: Times a task is retried when it raises (not when it gives an error record).
RETRIES = 2


#: Tasks in flight per worker thread (the rest wait in the client, unread).
WINDOW_PER_THREAD = 4
#: A task takes consecutive objects (never part of one) until it holds this many
#: (object, friction) pairs ...
JOBS_PER_TASK = 8
#: ... or this many vertices times frictions.
VERTEX_JOBS_PER_TASK = 2000


@dataclass(frozen=True)
class _Task:
    """Objects solved in one Dask task: ``[(item, [(half, mu, criteria), ...]), ...]``."""

    parts: tuple


@dataclass(frozen=True)
class _BatchOptions:
    """What every row of one :func:`solve_many` shares, checked.

    ``gripper`` holds every field of the rows past ``certify`` (the gripper's
    options, and the three-finger ones); ``three`` the keywords of the
    three-finger search (None for two fingers); ``given_mu`` whether the
    frictions were given as ``mu`` (the worker is then passed ``mu``).
    """

    criteria: tuple
    mode: str | None
    certify: bool
    gripper: dict
    three: dict | None
    given_mu: bool
    timeout: float | None
    retries: int

    @property
    def fingers(self) -> int:
        return self.gripper.get("fingers", 2)


def _records(item: BatchItem, half, mu, criteria, opts: _BatchOptions, entries=None, seconds=None):
    """Records of one (object, friction) from worker entries, or the item's error."""
    out = []
    by_crit = {e[0]: e for e in entries or ()}
    for c in criteria:
        timings = {"read": item.read_seconds}
        if c in by_crit:
            _, res, etype, err = by_crit[c]
        else:
            res, etype, err = None, item.error_type, item.error
        if res is not None:
            timings = {**res.timings, **timings}
        if seconds is not None:
            timings["worker"] = seconds
        out.append(
            BatchRecord(
                source=item.source,
                feature=item.feature,
                id=item.id,
                criterion=c,
                half_angle_deg=half,
                mu=mu,
                mode=opts.mode,
                certify=opts.certify,
                result=res,
                error=err,
                error_type=etype,
                timings=timings,
                **opts.gripper,
            )
        )
    return out


def _check_frictions(half_angles, mu) -> tuple[list[tuple[float, float]], bool]:
    from ..force_closure import friction_half_angle

    if half_angles is not None and mu is not None:
        raise ParameterError("give half_angles or mu, not both")
    given_mu = mu is not None
    values = mu if given_mu else (half_angles if half_angles is not None else 20.0)
    name = "mu" if given_mu else "half_angles"
    if np.ndim(values) == 0:
        values = [values]
    try:
        values = list(values)
    except TypeError:
        raise ParameterError(f"{name} must be a number or a sequence of numbers") from None
    if not values:
        raise ParameterError(f"{name} is empty: give at least one friction")
    out = []
    for v in values:
        try:
            alpha = friction_half_angle(None, v) if given_mu else friction_half_angle(v)
        except ParameterError as e:
            raise ParameterError(f"{name}: {e}") from None
        if given_mu:
            out.append((float(np.rad2deg(alpha)), float(v)))
        else:
            out.append((float(v), float(np.tan(np.deg2rad(float(v))))))
    return list(dict.fromkeys(out)), given_mu


def _plan(items, frictions, opts: _BatchOptions, skip, on_plan):
    """Tasks and ready-made error records, object by object, skipping done rows.

    A task holds one object at all its frictions, or consecutive small objects
    until it has :data:`JOBS_PER_TASK` (object, friction) pairs or
    :data:`VERTEX_JOBS_PER_TASK` vertices times frictions; with three fingers
    (a search of up to its time limit each) one object at one friction.
    """
    import shapely

    parts: list = []
    jobs = weight = 0
    for item in items:
        n_rows = 0
        skipped = []
        todo_jobs = []
        for half, mu in frictions:
            todo = []
            for c in opts.criteria:
                n_rows += 1
                key = record_key(
                    {"source": item.source, "feature": item.feature, "criterion": c,
                     "half_angle_deg": half, "mu": mu, "mode": opts.mode, "certify": opts.certify,
                     **opts.gripper}
                )  # fmt: skip
                if skip is not None and key in skip:
                    skipped.append(key)
                else:
                    todo.append(c)
            if not todo:
                continue
            if item.geometry is None:
                yield from _records(item, half, mu, todo, opts)
            else:
                todo_jobs.append((half, mu, tuple(todo)))
        if on_plan is not None:
            on_plan(n_rows, skipped)
        if not todo_jobs:
            continue
        if opts.fingers == 3:
            for one in todo_jobs:
                yield _Task(((item, [one]),))
            continue
        parts.append((item, todo_jobs))
        jobs += len(todo_jobs)
        weight += len(todo_jobs) * int(shapely.get_num_coordinates(item.geometry))
        if jobs >= JOBS_PER_TASK or weight >= VERTEX_JOBS_PER_TASK:
            yield _Task(tuple(parts))
            parts, jobs, weight = [], 0, 0
    if parts:
        yield _Task(tuple(parts))


def solve_many(
    objects,
    half_angles: float | Sequence[float] | None = None,
    *,
    mu: float | Sequence[float] | None = None,
    criterion: Criterion
    | ThreeFingerCriterion
    | Sequence[Criterion | ThreeFingerCriterion]
    | None = None,
    mode: Mode = "both",
    certify: bool = True,
    max_width: float | None = None,
    finger_radius: float | None = None,
    fingers: int = 2,
    gap_tol: float | None = None,
    time_limit: float | None = None,
    min_separation: float | None = None,
    client=None,
    workers: int | None = None,
    task_timeout: float | None = None,
    retries: int = RETRIES,
    window: int | None = None,
    skip: Container | None = None,
    on_plan: Callable[[int, list[tuple]], None] | None = None,
) -> Iterator[BatchRecord]:
    """Optimal ICRs of many objects at many frictions, on Dask, as they finish.

    Parameters
    ----------
    objects : iterable or mapping
        The objects: :class:`BatchItem` objects (e.g. from :func:`read_objects`),
        anything :func:`icropt.load_geometry` reads (then ``feature`` is the
        position and ``source`` None), or a mapping of names (``id``) to such
        objects. Read lazily, as tasks are submitted.
    half_angles : float or sequence of float, optional
        Friction-cone half-angles in degrees, each in [0, 90). Default 20.
    mu : float or sequence of float, optional
        Friction coefficients, each >= 0, instead of ``half_angles`` (give one
        of the two).
    criterion : {"area", "square"} or sequence of them, optional
        Criteria to optimise; each gives its own row. Default ``"area"``; with
        three fingers ``"cube"``, the only one.
    mode : {"both", "squeeze", "stretch"}
        Which grasps count (see :func:`icropt.optimal_icr`); two fingers only.
    certify : bool
        Cross-check every optimum with its convex program; two fingers only
        (three-finger regions are always certified).
    max_width, finger_radius : float, optional
        The gripper, as for :func:`icropt.optimal_icr`: every row uses them
        (``max_width`` two fingers only).
    fingers : {2, 3}
        Two fingers (:func:`icropt.optimal_icr`, the exact optimum) or three
        (:func:`icropt.three_finger_icr`: certified regions, an upper bound
        and the gap; rows carry ``fingers``, ``lower``, ``upper``, ``gap``,
        ``rel_gap`` and ``status``, and ``value`` is ``lower``).
    gap_tol, time_limit, min_separation : float, optional
        Three fingers only: the search's options (defaults 0.02, none and 0),
        as for :func:`icropt.three_finger_icr`; each row records them, and
        its key holds them.
    client : distributed.Client, str or None
        Where to run: an existing client, a scheduler address or scheduler
        file, or None for a ``LocalCluster`` (one process of one thread per
        worker) started and closed here.
    workers : int, optional
        Worker processes of that local cluster; default the number of cores.
    task_timeout : float, optional
        Seconds one object may take at one friction (all its criteria); past
        it those rows are errors (``error_type`` ``"TaskTimeout"``).
    retries : int
        Times Dask retries a task that raises (lost workers are retried by the
        scheduler, see :data:`ALLOWED_FAILURES`).
    window : int, optional
        Tasks in flight at once; default :data:`WINDOW_PER_THREAD` per worker
        thread (at least 8). The client holds only these, so memory stays
        bounded whatever the batch's size.
    skip : container of tuple, optional
        Keys (:attr:`BatchRecord.key`) of rows not to compute, e.g. those
        already in an output file (:func:`scan_output`).
    on_plan : callable, optional
        Called as ``on_plan(n_rows, skipped_keys)`` after each object is read,
        with the rows planned for it and the keys of those skipped (for
        progress bars and summaries).

    Returns
    -------
    iterator of BatchRecord
        One per (object, friction, criterion) not skipped, in the order they
        finish. Closing the iterator early (or Ctrl-C) cancels what is left
        and closes the local cluster.

    Raises
    ------
    icropt.errors.ParameterError
        For a bad option, before anything runs; or when the scheduler cannot
        be reached.
    MissingExtraError
        When dask.distributed is not installed (``pip install 'icropt[batch]'``).

    Notes
    -----
    An object that cannot be read, is invalid or too large, whose certificate
    fails, or that runs past ``task_timeout`` gives error records; the batch
    goes on. With three fingers a task is one object at one friction (each a
    search of up to ``time_limit``), and ``time_limit`` ends a search with
    the bounds it reached (a row with ``status`` ``"time_limit"``), where
    ``task_timeout`` would end it with an error row. A two-finger task solves
    one object at all its frictions (or several small objects), calling
    :func:`icropt.optimal_icr` on the validated geometry once per friction
    and criterion, on rings built once. The overhead is a
    few milliseconds per (object, friction) on a local cluster (see
    ``docs/batch.md``), so the running time is about the sum of the solves
    divided by the number of workers. The client holds O(window) tasks.

    Examples
    --------
    >>> import icropt
    >>> rows = icropt.solve_many(
    ...     {"rect": "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"}, [10, 20], certify=False, workers=1
    ... )
    >>> sorted((r.id, r.half_angle_deg, round(r.value, 6)) for r in rows)
    [('rect', 10.0, 0.124365), ('rect', 20.0, 0.529897)]
    """
    from ..options import CRITERIA, MODES

    frictions, given_mu = _check_frictions(half_angles, mu)
    if isinstance(fingers, (bool, np.bool_)) or fingers not in (2, 3):
        raise ParameterError(f"fingers must be 2 or 3; got {fingers!r}")
    fingers = int(fingers)
    if criterion is None:
        criterion = "area" if fingers == 2 else "cube"
    criteria = (criterion,) if isinstance(criterion, str) else tuple(criterion)
    if not criteria:
        raise ParameterError("criterion is empty: give 'area', 'square' or both")
    if fingers == 3:
        from ..three_finger._api import CRITERIA as THREE_CRITERIA

        allowed_criteria = THREE_CRITERIA
    else:
        allowed_criteria = CRITERIA
    for c in criteria:
        if not isinstance(c, str) or c not in allowed_criteria:
            raise ParameterError(
                f"criterion must be one of {', '.join(allowed_criteria)}"
                f"{' with fingers=3' if fingers == 3 else ''}; got {c!r}"
            )
    criteria = tuple(dict.fromkeys(criteria))
    if not isinstance(mode, str) or mode not in MODES:
        raise ParameterError(f"mode must be one of {', '.join(MODES)}; got {mode!r}")
    if not isinstance(certify, (bool, np.bool_)):
        raise ParameterError(f"certify must be True or False; got {certify!r}")
    certify = bool(certify)
    from ..options import check_gripper

    radius, width = check_gripper(finger_radius, max_width)
    gripper: dict[str, Any] = {"max_width": width, "finger_radius": radius}
    three = None
    searched = {"gap_tol": gap_tol, "time_limit": time_limit, "min_separation": min_separation}
    if fingers == 2:
        for name, v in searched.items():
            if v is not None:
                raise ParameterError(f"{name} is for fingers=3; got {name}={v!r} with two fingers")
    else:
        from ..three_finger._api import check_parameters

        for name, bad in (("mode", mode != "both"), ("certify", not certify),
                          ("max_width", max_width is not None)):  # fmt: skip
            if bad:
                raise ParameterError(
                    f"{name} is for two fingers; with fingers=3 leave it at its default"
                )
        g, tl, sep, _ = check_parameters(
            0.02 if gap_tol is None else gap_tol, time_limit,
            0.0 if min_separation is None else min_separation, None, criteria[0],
        )  # fmt: skip
        three = {"gap_tol": g, "time_limit": tl, "min_separation": sep}
        gripper = {**gripper, "fingers": 3, **three}
        mode = None
    if task_timeout is not None:
        task_timeout = check_seconds("task_timeout", task_timeout, MAX_TASK_TIMEOUT)
    for name, v, lo in (("retries", retries, 0), ("window", window, 1), ("workers", workers, 1)):
        if v is None and name != "retries":
            continue
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ParameterError(f"{name} must be an integer >= {lo}; got {v!r}")
    if client is None:
        worker_count(workers)
    items = items_from_objects(objects)
    import_distributed()
    opts = _BatchOptions(
        criteria=criteria,
        mode=mode,
        certify=certify,
        gripper=gripper,
        three=three,
        given_mu=given_mu,
        timeout=task_timeout,
        retries=int(retries),
    )
    return _run(_plan(items, frictions, opts, skip, on_plan), client, workers, window, opts)


def _run(plan, client, workers, window, opts: _BatchOptions):
    distributed = import_distributed()
    with dask_client(client, workers) as c:
        if window is None:
            threads = sum(c.nthreads().values()) or 1
            window = max(8, WINDOW_PER_THREAD * threads)
        batch = uuid.uuid4().hex[:8]
        ac = distributed.as_completed(loop=c.loop)
        inflight: dict[str, tuple[Any, _Task]] = {}
        ready: list[BatchRecord] = []
        exhausted = False
        count = 0
        try:
            while True:
                while not exhausted and len(inflight) < window and not ready:
                    t = next(plan, None)
                    if t is None:
                        exhausted = True
                    elif isinstance(t, BatchRecord):
                        ready.append(t)
                    else:
                        count += 1
                        payload = [
                            (
                                item.geometry,
                                [(h, m if opts.given_mu else None, cr) for h, m, cr in js],
                            )
                            for item, js in t.parts
                        ]
                        # the worker takes the gripper's options alone (the three-finger
                        # ones go in ``three``)
                        worker_gripper = {k: opts.gripper[k] for k in GRIPPER_FIELDS}
                        fut = c.submit(
                            solve_task,
                            payload,
                            opts.mode,
                            opts.certify,
                            opts.timeout,
                            worker_gripper,
                            *(() if opts.three is None else (opts.three,)),
                            key=f"icropt-solve-{batch}-{count}",
                            retries=opts.retries,
                            pure=False,
                        )
                        inflight[fut.key] = (fut, t)
                        ac.add(fut)
                if ready:
                    yield ready.pop(0)
                    continue
                if not inflight:
                    if exhausted:
                        return
                    continue
                fut = next(ac)
                _, t = inflight.pop(fut.key)
                try:
                    results = fut.result()
                except Exception as e:  # lost workers, errors past the retries
                    kind = type(e).__name__
                    msg = one_line(f"{kind}: {e}")
                    results = [
                        [([(c, None, kind, msg) for c in cr], None) for _, _, cr in js]
                        for _, js in t.parts
                    ]
                fut.release()
                del fut
                for (item, js), per_friction in zip(t.parts, results, strict=True):
                    for (h, m, cr), (entries, seconds) in zip(js, per_friction, strict=True):
                        ready += _records(item, h, m, cr, opts, entries, seconds)
        finally:
            if inflight:
                with contextlib.suppress(Exception):
                    c.cancel([f for f, _ in inflight.values()])
            inflight.clear()
