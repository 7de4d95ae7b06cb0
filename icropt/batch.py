"""Many objects at many frictions, in parallel on Dask.

:func:`solve_many` runs :func:`icropt.optimal_icr` for every (object,
friction, criterion) of a batch on a Dask cluster -- by default a
``LocalCluster`` on this machine's cores, started and closed here -- and yields
one :class:`BatchRecord` per row as the tasks finish. An object that cannot be
read or solved gives an error record; the batch goes on.

:func:`read_objects` turns files, directories, globs and GeoJSON
FeatureCollections into :class:`BatchItem` objects, and :func:`scan_output`
reads back a JSON-lines file written from :meth:`BatchRecord.to_dict` so that a
rerun can skip the rows already there (``icropt batch`` does both).

One Dask task solves one object at all its frictions and criteria (its rings
built once), or several small objects (see :data:`JOBS_PER_TASK`); the time
limit applies to each (object, friction). See ``docs/batch.md`` for the
measurements behind that choice, the time limit and the retries.
"""

from __future__ import annotations

import contextlib
import ctypes
import glob
import json
import logging
import math
import os
import signal
import threading
import time
import uuid
import warnings
from collections.abc import Callable, Container, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._version import __version__
from .errors import ICRError, InputWarning, ParameterError, ParseError
from .results import ICR, SCHEMA_VERSION

__all__ = [
    "BatchItem",
    "BatchRecord",
    "MissingExtraError",
    "OutputScan",
    "TaskTimeout",
    "read_objects",
    "record_key",
    "scan_output",
    "solve_many",
]

#: Times a task is retried when it raises (not when it gives an error record).
RETRIES = 2
#: Times a task may lose its worker (killed, out of memory) before it is given up
#: (``distributed.scheduler.allowed-failures`` of the embedded cluster).
ALLOWED_FAILURES = 3
#: Seconds past the time limit a solve may stay inside one C call before its
#: worker process is ended (its nanny starts a new one).
HARD_KILL_GRACE = 10.0
#: Tasks in flight per worker thread (the rest wait in the client, unread).
WINDOW_PER_THREAD = 4
#: A task takes consecutive objects (never part of one) until it holds this many
#: (object, friction) pairs ...
JOBS_PER_TASK = 8
#: ... or this many vertices times frictions.
VERTEX_JOBS_PER_TASK = 2000
#: Keys of a row that identify it for resuming (:func:`record_key`).
KEY_FIELDS = ("source", "feature", "criterion", "half_angle_deg", "mu", "mode", "certify")
#: The gripper's options: in a row (and its key) only when given.
GRIPPER_FIELDS = ("max_width", "finger_radius")


class MissingExtraError(ICRError, ImportError):
    """An optional dependency is not installed; the message names the extra."""


class TaskTimeout(BaseException):
    """Raised inside a solve that ran past its time limit (not an ``Exception``,
    so that no ``except Exception`` in the solver swallows it)."""


def _one_line(text: Any) -> str:
    return " ".join(str(text).split())


# ---------------------------------------------------------------- values


@dataclass(frozen=True)
class BatchItem:
    """One object of a batch, read and validated (or the reason it could not be).

    Attributes
    ----------
    source : str or None
        The file it came from (as found: a path, ``"-"`` or ``example:NAME``);
        None for objects given in memory.
    feature : int or None
        Its index in the source's FeatureCollection, or in the sequence given
        to :func:`solve_many`; None for a file holding one object.
    id : str or None
        The feature's ``id`` or ``properties.name``, or the key of a mapping
        given to :func:`solve_many`.
    geometry : shapely Polygon or MultiPolygon or None
        The validated object; None when it could not be read.
    error : str or None
        Why it could not be read (one line), else None.
    error_type : str or None
        The exception's class name, e.g. ``"SelfIntersectionError"``.
    read_seconds : float
        Time spent reading and validating it.
    """

    source: str | None
    feature: int | None
    id: str | None
    geometry: Any = field(default=None, repr=False)
    error: str | None = None
    error_type: str | None = None
    read_seconds: float = field(default=0.0, compare=False)


@dataclass(frozen=True)
class BatchRecord:
    """One row of a batch: an object at one friction for one criterion.

    Attributes
    ----------
    source, feature, id : str or None, int or None, str or None
        Where the object came from (see :class:`BatchItem`).
    criterion : {"area", "square"}
    half_angle_deg : float
        Friction-cone half-angle in degrees (as asked for, or ``atan(mu)``).
    mu : float
        Friction coefficient (as asked for, or ``tan(half_angle)``).
    mode : {"both", "squeeze", "stretch"}
    certify : bool
        Whether the optimum was cross-checked by its convex program.
    result : ICR or None
        The optimal ICR; None when the row is an error.
    error : str or None
        None, or the one-line reason the row failed (bad object, time limit,
        solver trouble, a worker that kept dying).
    error_type : str or None
        The exception's class name, or ``"TaskTimeout"``, ``"KilledWorker"``.
    max_width, finger_radius : float or None
        The gripper's options (:func:`icropt.optimal_icr`), None when not given.
    timings : dict of str to float
        Seconds: the result's stages (``geometry``, ``cells``, ``optimise``,
        ``certificate``, ``total``), ``worker`` (this object at this friction
        on its worker, all criteria) and ``read`` (reading and validating the
        object).
        Not part of the value.
    """

    source: str | None
    feature: int | None
    id: str | None
    criterion: str
    half_angle_deg: float
    mu: float
    mode: str
    certify: bool
    result: ICR | None = None
    error: str | None = None
    error_type: str | None = None
    max_width: float | None = None
    finger_radius: float | None = None
    timings: dict[str, float] = field(default_factory=dict, compare=False, repr=False)

    @property
    def ok(self) -> bool:
        """Whether the row holds a result (``error`` is None)."""
        return self.error is None

    @property
    def value(self) -> float | None:
        """The optimal value, or None for an error row."""
        return None if self.result is None else float(self.result.value)

    @property
    def key(self) -> tuple:
        """What identifies the row for resuming: source, feature, criterion,
        friction, mode, certify and the gripper's options (see :func:`record_key`)."""
        return record_key(self.to_dict(with_result=False))

    def to_dict(self, with_result: bool = True) -> dict[str, Any]:
        """The row as written by ``icropt batch`` (one JSON line).

        Parameters
        ----------
        with_result : bool
            Include ``value``, ``kind`` and ``regions`` (else only the
            identifying fields and the parameters).

        Returns
        -------
        dict
            ``schema_version``, ``icropt_version``, ``source``, ``feature``,
            ``id``, ``criterion``, ``half_angle_deg``, ``mu``, ``mode``,
            ``certify`` (then ``max_width`` and ``finger_radius`` when given),
            ``value``, ``kind``, ``regions`` (each
            :meth:`ContactRegion.to_dict`, or None), ``timings``, ``error``
            and ``error_type``. Plain Python values, strict JSON.
        """
        d: dict[str, Any] = {
            "schema_version": SCHEMA_VERSION,
            "icropt_version": __version__,
            "source": self.source,
            "feature": None if self.feature is None else int(self.feature),
            "id": self.id,
            "criterion": self.criterion,
            "half_angle_deg": float(self.half_angle_deg),
            "mu": float(self.mu),
            "mode": self.mode,
            "certify": bool(self.certify),
        }
        for name in GRIPPER_FIELDS:
            if getattr(self, name) is not None:
                d[name] = float(getattr(self, name))
        if not with_result:
            return d
        res = self.result
        d["value"] = None if res is None else float(res.value)
        d["kind"] = None if res is None else res.kind
        d["regions"] = (
            None if res is None or res.regions is None else [r.to_dict() for r in res.regions]
        )
        d["timings"] = {k: float(v) for k, v in self.timings.items() if math.isfinite(v)}
        d["error"] = self.error
        d["error_type"] = self.error_type
        return d


def record_key(row: Mapping[str, Any]) -> tuple:
    """The resume key of a row (a dict from :meth:`BatchRecord.to_dict` or a parsed line).

    Parameters
    ----------
    row : mapping
        Holds at least :data:`KEY_FIELDS`.

    Returns
    -------
    tuple
        ``(source, feature, criterion, half_angle_deg, mu, mode, certify,
        max_width, finger_radius)``, the last two None when absent; floats
        compare exactly, which JSON's shortest round-trip form keeps.

    Raises
    ------
    KeyError
        When a field is missing.
    """
    src, feat, crit, deg, mu, mode, cert = (row[k] for k in KEY_FIELDS)
    return (
        None if src is None else str(src),
        None if feat is None else int(feat),
        str(crit),
        float(deg),
        float(mu),
        str(mode),
        bool(cert),
        *(None if row.get(k) is None else float(row[k]) for k in GRIPPER_FIELDS),
    )


# ---------------------------------------------------------------- reading inputs


def _listed(paths: list[str], limit: int = 5) -> str:
    shown = ", ".join(repr(p) for p in paths[:limit])
    return shown + (f" and {len(paths) - limit} more" if len(paths) > limit else "")


def _expand(inputs: Sequence[str | os.PathLike]) -> list[str]:
    """Input files in order: files as given, directories walked, globs matched.

    A directory is searched for every registered input format
    (:func:`icropt.readers.registry.extensions`, ``searched``); the other
    files it holds, and its hidden files, are skipped and listed in one
    :class:`~icropt.errors.InputWarning` per directory.
    """
    from .readers import EXAMPLE_PREFIX, registry

    exts = registry.extensions(searched=True)
    out: list[str] = []
    seen: set[str] = set()

    def add(path: str) -> None:
        key = os.path.normpath(path) if path != "-" else path
        if key not in seen:
            seen.add(key)
            out.append(key)

    for raw in inputs:
        if not isinstance(raw, (str, os.PathLike)):
            raise ParameterError(f"inputs must be paths, got {type(raw).__name__} {raw!r}")
        spec = os.fspath(raw)
        if spec == "-" or spec.startswith(EXAMPLE_PREFIX):
            add(spec)
        elif os.path.isdir(spec):
            found, skipped, hidden = [], [], 0
            for root, dirs, files in os.walk(spec):
                hidden += sum(1 for d in dirs if d.startswith("."))
                dirs[:] = sorted(d for d in dirs if not d.startswith("."))
                for f in files:
                    path = os.path.join(root, f)
                    if f.startswith("."):
                        hidden += 1
                    elif os.path.splitext(f)[1].lower() in exts:
                        found.append(path)
                    else:
                        skipped.append(path)
            if not found:
                raise ParseError(
                    f"directory {spec!r} holds no input files ({', '.join(exts)})"
                    + (f"; it holds {_listed(sorted(skipped))}" if skipped else "")
                )
            what = []
            if skipped:
                s = "s" if len(skipped) != 1 else ""
                what.append(
                    f"{len(skipped)} file{s} of another format ({_listed(sorted(skipped))})"
                )
            if hidden:
                s = "s" if hidden != 1 else ""
                what.append(f"{hidden} hidden file{s} or folder{s}")
            if what:
                warnings.warn(
                    f"directory {spec!r}: skipped {' and '.join(what)}; from a directory batch "
                    f"reads {', '.join(exts)}",
                    InputWarning,
                    stacklevel=3,
                )
            for f in sorted(found):
                add(f)
        elif os.path.exists(spec):
            add(spec)
        elif glob.has_magic(spec):
            matches = sorted(p for p in glob.glob(spec, recursive=True) if os.path.isfile(p))
            if not matches:
                raise ParseError(f"no file matches {spec!r}")
            for f in matches:
                add(f)
        else:
            raise ParseError(f"cannot read {spec!r}: no such file or directory")
    return out


def _error_item(source, feature, fid, e: BaseException, t0: float) -> BatchItem:
    return BatchItem(
        source=source,
        feature=feature,
        id=fid,
        error=_one_line(e),
        error_type=type(e).__name__,
        read_seconds=time.perf_counter() - t0,
    )


def _items_from_file(
    path: str, options: Mapping[str, Any], names: Mapping[str, str] | None
) -> Iterator[BatchItem]:
    """The objects of one input, read as ``icropt solve`` reads it
    (:func:`icropt.readers.read_features`), each option where it fits the format."""
    from .readers import read_features

    t0 = time.perf_counter()
    n = 0
    try:
        for f in read_features(path, fitting_options=True, option_names=names, **options):
            fid = None if f.name is None else str(f.name)
            if f.error is not None:
                yield _error_item(path, f.index, fid, f.error, t0)
            else:
                seconds = time.perf_counter() - t0
                yield BatchItem(path, f.index, fid, f.geometry, read_seconds=seconds)
            n += 1
            t0 = time.perf_counter()
    except ICRError as e:  # the input as a whole does not read: one error row
        yield _error_item(path, None, None, e, t0)
        return
    if n == 0:  # an empty FeatureCollection: said, not skipped
        label = "standard input" if path == "-" else repr(path)
        e = ParseError(f"{label}: the GeoJSON FeatureCollection holds no features")
        yield _error_item(path, None, None, e, t0)


def read_objects(
    inputs: Sequence[str | os.PathLike],
    *,
    option_names: Mapping[str, str] | None = None,
    **options: Any,
) -> Iterator[BatchItem]:
    """The objects of files, directories, globs and FeatureCollections, one by one.

    Parameters
    ----------
    inputs : sequence of str or os.PathLike
        Each a file (any format :func:`icropt.readers.read_outline` reads), a
        directory (walked recursively for files of every input format, by
        extension, hidden ones skipped, in sorted order; what it skips is
        listed in an :class:`~icropt.errors.InputWarning`), a glob pattern
        (``**`` allowed), ``"-"`` (standard input) or ``example:NAME``. A
        GeoJSON FeatureCollection gives one object per feature, with its
        index as ``feature`` and its ``id`` or ``properties.name`` as ``id``.
    option_names : mapping, optional
        How messages and warnings name the options (the command line passes
        its flags), as for :func:`icropt.readers.read_outline`.
    **options
        Reader options (``pixel_size``, ``simplify_px``, ``flatten_tolerance``,
        ...; see :func:`icropt.readers.read_outline`), each applied to the
        files of the formats it fits, left out for the others.

    Returns
    -------
    iterator of BatchItem
        In input order, read lazily; an object that cannot be read or is
        invalid gives an item with ``error`` set instead of a geometry.

    Raises
    ------
    icropt.errors.ParseError
        Before anything is read, when an input does not exist, a glob matches
        no file or a directory holds no input file.
    icropt.errors.ParameterError
        When an input is not a path, or an option is unknown.

    Notes
    -----
    Every file is read as ``icropt solve`` reads it (the same strict JSON:
    duplicate keys refused, huge integers an error row; the same input cap,
    also for a symlink to ``/dev/zero`` or ``-``), then each object is
    validated by :func:`icropt.readers.load_geometry`, in O(n log n) for n
    vertices.
    """
    from .readers import registry

    known = {o for f in registry.formats().values() for o in f.options}
    unknown = sorted(k for k in options if k not in known)
    if unknown:
        raise ParameterError(
            f"unknown reader option {unknown[0]!r}; known: {', '.join(sorted(known))}"
        )
    if isinstance(inputs, (str, os.PathLike)):
        inputs = [inputs]
    paths = _expand(inputs)
    return (item for path in paths for item in _items_from_file(path, options, option_names))


def _items_from_objects(objects) -> Iterator[BatchItem]:
    """:class:`BatchItem` objects from what :func:`solve_many` was given (checked now,
    read lazily)."""
    if isinstance(objects, Mapping):
        pairs: Iterable = ((k, str(name), g) for k, (name, g) in enumerate(objects.items()))
    else:
        if isinstance(objects, (str, bytes)) or not isinstance(objects, Iterable):
            raise ParameterError(
                "objects must be an iterable of objects, BatchItems or a mapping of names "
                f"to objects; got {type(objects).__name__}"
            )
        pairs = ((k, None, g) for k, g in enumerate(objects))
    return _load_items(pairs)


def _load_items(pairs) -> Iterator[BatchItem]:
    from .readers import load_geometry

    for k, name, g in pairs:
        if isinstance(g, BatchItem):
            yield g
            continue
        t0 = time.perf_counter()
        try:
            geom = load_geometry(g)
        except ICRError as e:
            yield _error_item(None, k, name, type(e)(f"object {k}: {e}"), t0)
            continue
        yield BatchItem(None, k, name, geom, read_seconds=time.perf_counter() - t0)


# ---------------------------------------------------------------- the task


def _async_raise(thread_id: int, exc: type[BaseException] | None) -> None:
    ctypes.pythonapi.PyThreadState_SetAsyncExc(
        ctypes.c_ulong(thread_id), ctypes.py_object(exc) if exc is not None else None
    )


class _Watchdog:
    """One thread per process that raises :class:`TaskTimeout` in threads past their limit.

    Starting a thread per task costs milliseconds on a loaded machine (the new
    thread must be scheduled before ``start()`` returns); registering a
    deadline with this one costs microseconds.
    """

    #: Seconds between repeated raises in a thread that is still inside its block.
    REPEAT = 0.05

    def __init__(self) -> None:
        self.pid = os.getpid()
        self.cond = threading.Condition()
        self.entries: dict[int, dict] = {}
        self.count = 0
        threading.Thread(target=self._loop, name="icropt-time-limit", daemon=True).start()

    def add(self, seconds: float, grace: float) -> int:
        now = time.monotonic()
        with self.cond:
            self.count += 1
            self.entries[self.count] = {
                "tid": threading.get_ident(),
                "due": now + seconds,
                "hard": now + seconds + grace,
                "fired": False,
            }
            self.cond.notify()
            return self.count

    def remove(self, token: int) -> None:
        """Forget a deadline (again without harm, should a raise land in here)."""
        with self.cond:
            entry = self.entries.pop(token, None)
            if entry is not None and entry["fired"]:
                _async_raise(entry["tid"], None)  # drop an exception not yet delivered

    def _loop(self) -> None:
        while True:
            with self.cond:
                now = time.monotonic()
                for entry in self.entries.values():
                    if now >= entry["hard"]:
                        os._exit(70)  # stuck in a C call: let the nanny start a fresh worker
                    if now >= entry["due"]:
                        _async_raise(entry["tid"], TaskTimeout)
                        entry["fired"] = True
                        entry["due"] = now + self.REPEAT
                wake = min((e["due"] for e in self.entries.values()), default=now + 3600.0)
                self.cond.wait(max(wake - now, 0.0))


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
        The time limit; None for none.
    grace : float
        Seconds after the limit before the process is ended.
    """
    if seconds is None:
        yield
        return
    dog = _get_watchdog()
    token = dog.add(seconds, grace)
    try:
        yield
    finally:
        late = False
        while True:  # a raise may land while the deadline is being removed: remove again
            try:
                dog.remove(token)
                break
            except TaskTimeout:
                late = True
        if late:
            raise TaskTimeout


def _solve_one(obj, half, mu, criteria, mode, certify, timeout, gripper=None):
    """Solve one object at one friction for each criterion, within the time limit.

    Returns ``([(criterion, ICR or None, error_type, error), ...], seconds)``;
    invalid objects, solver trouble and the time limit give error entries.
    """
    from .api import optimal_icr
    from .geometry import grasp_object

    t0 = time.perf_counter()
    out: list[tuple] = []
    try:
        with time_limit(timeout):
            try:
                obj = grasp_object(obj)
            except ICRError as e:
                out = [(c, None, type(e).__name__, _one_line(e)) for c in criteria]
            else:
                for c in criteria:
                    try:
                        res = optimal_icr(
                            obj,
                            half if mu is None else None,
                            mu=mu,
                            criterion=c,
                            mode=mode,
                            certify=certify,
                            **(gripper or {}),
                        )
                        out.append((c, res, None, None))
                    except ICRError as e:
                        out.append((c, None, type(e).__name__, _one_line(e)))
    except TaskTimeout:
        done = {o[0] for o in out}
        msg = f"timed out after {timeout:g} s (the time limit of one object at one friction)"
        out += [(c, None, "TaskTimeout", msg) for c in criteria if c not in done]
    return out, time.perf_counter() - t0


def _solve_task(objects, mode, certify, timeout, gripper=None):
    """One Dask task: some objects, each at some frictions (runs on a worker).

    ``objects`` is ``[(geometry, [(half, mu or None, criteria), ...]), ...]``;
    the result has the same shape, with :func:`_solve_one`'s output per
    friction. The rings of each object are built once, within the time limit.
    """
    from .geometry import grasp_object

    out = []
    for geometry, jobs in objects:
        obj = geometry
        if timeout is not None or len(jobs) > 1:
            try:
                with time_limit(timeout):
                    obj = grasp_object(geometry)
            except (ICRError, TaskTimeout):
                obj = geometry  # each friction below reports it
        out.append([_solve_one(obj, h, m, c, mode, certify, timeout, gripper) for h, m, c in jobs])
    return out


# ---------------------------------------------------------------- the engine


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise MissingExtraError(
            "batches run on dask.distributed, which is not installed; pip install 'icropt[batch]'"
        ) from None
    return distributed


@contextlib.contextmanager
def _sigint_ignored():
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _ignore_sigint_plugin(distributed):
    """A worker plugin making the worker process ignore SIGINT (Ctrl-C is the client's)."""

    class IgnoreSigint(distributed.WorkerPlugin):  # defined here: distributed loads lazily
        def setup(self, worker) -> None:
            with contextlib.suppress(ValueError):  # not the main thread: nothing to do
                signal.signal(signal.SIGINT, signal.SIG_IGN)

    return IgnoreSigint()


@contextlib.contextmanager
def dask_client(client=None, workers: int | None = None):
    """A ``distributed.Client`` for a batch, closed afterwards if made here.

    Parameters
    ----------
    client : distributed.Client, str or None
        An existing client (kept open), a scheduler address such as
        ``"tcp://10.0.0.5:8786"`` or the path of a scheduler file
        (``dask scheduler --scheduler-file``), or None for a ``LocalCluster``
        of ``workers`` processes with one thread each, started here and
        closed afterwards.
    workers : int, optional
        Worker processes of the local cluster; default the number of cores.
    """
    distributed = _import_distributed()
    if isinstance(client, distributed.Client):
        yield client
        return
    if client is not None and not isinstance(client, (str, os.PathLike)):
        raise ParameterError(
            "client must be a distributed.Client, a scheduler address or a scheduler "
            f"file; got {type(client).__name__}"
        )
    with contextlib.ExitStack() as stack:
        if client is None:
            import dask

            n = workers or os.cpu_count() or 1
            # Ctrl-C is the client's to handle: the workers ignore SIGINT (inherited
            # by the processes spawned now, set by a plugin in any started later)
            with (
                _sigint_ignored(),
                dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}),
            ):
                cluster = stack.enter_context(
                    distributed.LocalCluster(
                        n_workers=n,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=None,
                        # no dashboard; its HTTP routes on a free port, never a taken 8787
                        scheduler_kwargs={"dashboard_address": ":0"},
                        silence_logs=logging.ERROR,
                    )
                )
            c = stack.enter_context(distributed.Client(cluster, set_as_default=False))
            c.register_plugin(_ignore_sigint_plugin(distributed), name="icropt-ignore-sigint")
        else:
            spec = os.fspath(client)
            try:
                if os.path.isfile(spec):
                    c = distributed.Client(scheduler_file=spec, timeout=10, set_as_default=False)
                else:
                    c = distributed.Client(spec, timeout=10, set_as_default=False)
            except (OSError, ValueError, TypeError) as e:
                raise ParameterError(
                    f"cannot connect to the Dask scheduler at {spec!r}: {_one_line(e)}"
                ) from None
            stack.enter_context(c)
        yield c


@dataclass(frozen=True)
class _Task:
    """Objects solved in one Dask task: ``[(item, [(half, mu, criteria), ...]), ...]``."""

    parts: tuple


def _records(item: BatchItem, half, mu, criteria, mode, certify, gripper, entries=None,
             seconds=None):  # fmt: skip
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
                mode=mode,
                certify=certify,
                result=res,
                error=err,
                error_type=etype,
                timings=timings,
                **gripper,
            )
        )
    return out


def _check_frictions(half_angles, mu) -> tuple[list[tuple[float, float]], bool]:
    from .force_closure import friction_half_angle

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


def _plan(items, frictions, given_mu, criteria, mode, certify, gripper, skip, on_plan):
    """Tasks and ready-made error records, object by object, skipping done rows.

    A task holds one object at all its frictions, or consecutive small objects
    until it has :data:`JOBS_PER_TASK` (object, friction) pairs or
    :data:`VERTEX_JOBS_PER_TASK` vertices times frictions.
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
            for c in criteria:
                n_rows += 1
                key = (
                    item.source, item.feature, c, half, mu, mode, bool(certify),
                    *(gripper[k] for k in GRIPPER_FIELDS),
                )  # fmt: skip
                if skip is not None and key in skip:
                    skipped.append(key)
                else:
                    todo.append(c)
            if not todo:
                continue
            if item.geometry is None:
                yield from _records(item, half, mu, todo, mode, certify, gripper)
            else:
                todo_jobs.append((half, mu, tuple(todo)))
        if on_plan is not None:
            on_plan(n_rows, skipped)
        if not todo_jobs:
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
    criterion: str | Sequence[str] = "area",
    mode: str = "both",
    certify: bool = True,
    max_width: float | None = None,
    finger_radius: float | None = None,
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
    criterion : {"area", "square"} or sequence of them
        Criteria to optimise; each gives its own row.
    mode : {"both", "squeeze", "stretch"}
        Which grasps count (see :func:`icropt.optimal_icr`).
    certify : bool
        Cross-check every optimum with its convex program.
    max_width, finger_radius : float, optional
        The gripper, as for :func:`icropt.optimal_icr`: every row uses them.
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
    goes on. A task solves one object at all its frictions (or several small
    objects), calling :func:`icropt.optimal_icr` on the validated geometry
    once per friction and criterion, on rings built once. The overhead is a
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
    from .cells import MODES
    from .optimize import CRITERIA

    frictions, given_mu = _check_frictions(half_angles, mu)
    criteria = (criterion,) if isinstance(criterion, str) else tuple(criterion)
    if not criteria:
        raise ParameterError("criterion is empty: give 'area', 'square' or both")
    for c in criteria:
        if not isinstance(c, str) or c not in CRITERIA:
            raise ParameterError(f"criterion must be one of {', '.join(CRITERIA)}; got {c!r}")
    criteria = tuple(dict.fromkeys(criteria))
    if not isinstance(mode, str) or mode not in MODES:
        raise ParameterError(f"mode must be one of {', '.join(MODES)}; got {mode!r}")
    if not isinstance(certify, (bool, np.bool_)):
        raise ParameterError(f"certify must be True or False; got {certify!r}")
    certify = bool(certify)
    from .pipeline import check_options

    checked = check_options(20.0, None, max_width=max_width, finger_radius=finger_radius)
    gripper = {"max_width": checked.max_width, "finger_radius": checked.finger_radius}
    if task_timeout is not None:
        if isinstance(task_timeout, bool) or not isinstance(task_timeout, (int, float)):
            raise ParameterError(f"task_timeout must be a number of seconds; got {task_timeout!r}")
        if not (math.isfinite(task_timeout) and task_timeout > 0):
            raise ParameterError(f"task_timeout must be finite and > 0; got {task_timeout!r}")
        task_timeout = float(task_timeout)
    for name, v, lo in (("retries", retries, 0), ("window", window, 1), ("workers", workers, 1)):
        if v is None and name != "retries":
            continue
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ParameterError(f"{name} must be an integer >= {lo}; got {v!r}")
    items = _items_from_objects(objects)
    _import_distributed()
    plan = _plan(items, frictions, given_mu, criteria, mode, certify, gripper, skip, on_plan)
    run = dict(
        mode=mode,
        certify=certify,
        gripper=gripper,
        timeout=task_timeout,
        retries=int(retries),
        given_mu=given_mu,
    )
    return _run(plan, client, workers, window, **run)


def _run(plan, client, workers, window, *, mode, certify, gripper, timeout, retries, given_mu):
    distributed = _import_distributed()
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
                            (item.geometry, [(h, m if given_mu else None, cr) for h, m, cr in js])
                            for item, js in t.parts
                        ]
                        fut = c.submit(
                            _solve_task,
                            payload,
                            mode,
                            certify,
                            timeout,
                            gripper,
                            key=f"icropt-solve-{batch}-{count}",
                            retries=retries,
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
                    msg = _one_line(f"{kind}: {e}")
                    results = [
                        [([(c, None, kind, msg) for c in cr], None) for _, _, cr in js]
                        for _, js in t.parts
                    ]
                fut.release()
                del fut
                for (item, js), per_friction in zip(t.parts, results, strict=True):
                    for (h, m, cr), (entries, seconds) in zip(js, per_friction, strict=True):
                        ready += _records(item, h, m, cr, mode, certify, gripper, entries, seconds)
        finally:
            if inflight:
                with contextlib.suppress(Exception):
                    c.cancel([f for f, _ in inflight.values()])
            inflight.clear()


# ---------------------------------------------------------------- output files


@dataclass(frozen=True)
class OutputScan:
    """What an existing JSON-lines batch output holds (see :func:`scan_output`).

    Attributes
    ----------
    keys : dict of tuple to bool
        Each complete row's :func:`record_key`, and whether it succeeded.
    valid_bytes : int
        Length of the file's complete rows: a rerun truncates the file to it
        and appends.
    dropped : int
        Bytes of an incomplete last line (from a crash) that will be rewritten.
    """

    keys: dict[tuple, bool]
    valid_bytes: int
    dropped: int


def scan_output(path: str | os.PathLike) -> OutputScan:
    """Read an output file of ``icropt batch`` for resuming.

    Parameters
    ----------
    path : str or os.PathLike
        A JSON-lines file written from :meth:`BatchRecord.to_dict`; a missing
        or empty file holds nothing.

    Returns
    -------
    OutputScan
        The keys already there and where the complete rows end. A last line
        without its newline (a write cut short) is not counted.

    Raises
    ------
    icropt.errors.ParseError
        When a complete line is not a batch row (another file, or a row of
        another major schema version): the message names the line.

    Notes
    -----
    One pass over the file, O(size).
    """
    name = os.fspath(path)
    if not os.path.exists(name):
        return OutputScan({}, 0, 0)
    if os.path.isdir(name):
        raise ParseError(f"cannot use {name!r} as the output: it is a directory")
    keys: dict[tuple, bool] = {}
    pos = 0
    major = SCHEMA_VERSION.split(".")[0]
    try:
        fh = open(name, "rb")
    except OSError as e:
        raise ParseError(f"cannot read {name!r}: {_one_line(e.strerror or e)}") from None
    with fh:
        for n, raw in enumerate(fh, start=1):
            if not raw.endswith(b"\n"):
                return OutputScan(keys, pos, len(raw))
            try:
                row = json.loads(raw)
                if not isinstance(row, dict):
                    raise TypeError("not a JSON object")
                version = str(row.get("schema_version", ""))
                if version.split(".")[0] != major:
                    raise ValueError(f"schema_version {version!r}, expected {major}.x")
                key = record_key(row)
            except (ValueError, TypeError, KeyError) as e:
                what = f"no {e}" if isinstance(e, KeyError) else _one_line(e)
                raise ParseError(
                    f"{name!r} line {n} is not a row of icropt batch ({what}); "
                    "use another --output or remove the file"
                ) from None
            keys[key] = row.get("error") is None
            pos += len(raw)
    return OutputScan(keys, pos, 0)
