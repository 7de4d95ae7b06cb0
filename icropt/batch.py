"""Many objects at many frictions, in parallel on Dask.

:func:`solve_many` runs :func:`icropt.optimal_icr` (or, with ``fingers=3``,
:func:`icropt.three_finger_icr`) for every (object, friction, criterion) of a
batch on a Dask cluster -- by default a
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
import itertools
import json
import logging
import math
import os
import signal
import sys
import threading
import time
import uuid
import warnings
from collections.abc import Callable, Container, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ._typing import Criterion, Mode, ThreeFingerCriterion
from ._version import __version__
from .errors import ICRError, InputWarning, MissingExtraError, ParameterError, ParseError
from .results import ICR, SCHEMA_VERSION

if TYPE_CHECKING:  # pragma: no cover
    from .three_finger import ThreeFingerICR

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
#: Longest time limit of a task, in seconds (about 11.6 days; far longer ones
#: overflow the watchdog's timer).
MAX_TASK_TIMEOUT = 1e6
#: Seconds a scheduler given by address has to answer (``connect_timeout``).
CONNECT_TIMEOUT = 10.0
#: Longest ``connect_timeout``, in seconds.
MAX_CONNECT_TIMEOUT = 3600.0
#: Port of a Dask scheduler's address given without one.
SCHEDULER_PORT = 8786
#: Where the dashboard listens when asked for without an address (loopback only).
DASHBOARD_ADDRESS = "127.0.0.1:8787"
#: Memory counted per worker process when bounding ``workers`` by the memory
#: available (an idle worker holds about 70 MiB, one solving glyphs 170 MiB).
WORKER_MEMORY = 200 * 2**20
#: Open files counted per worker when bounding ``workers`` by ``ulimit -n``
#: (connections and pipes in the client's process, which runs the scheduler and
#: the nannies), and those kept for everything else.
WORKER_FILES, OTHER_FILES = 12, 64
#: Tasks in flight per worker thread (the rest wait in the client, unread).
WINDOW_PER_THREAD = 4
#: A task takes consecutive objects (never part of one) until it holds this many
#: (object, friction) pairs ...
JOBS_PER_TASK = 8
#: ... or this many vertices times frictions.
VERTEX_JOBS_PER_TASK = 2000
#: Longest line :func:`scan_output` reads as a row, in bytes (rows are far
#: shorter; a longer line is not one).
MAX_ROW_BYTES = 2**26
#: Keys of a row that identify it for resuming (:func:`record_key`).
KEY_FIELDS = ("source", "feature", "criterion", "half_angle_deg", "mu", "mode", "certify")
#: The gripper's options: in a row (and its key) only when given.
GRIPPER_FIELDS = ("max_width", "finger_radius")
#: The three-finger search's options: in every three-finger row and its key, after
#: ``fingers`` (two-finger rows have none of them).
THREE_FINGER_FIELDS = ("gap_tol", "time_limit", "min_separation")
#: The bounds of a three-finger row's result (``value`` is ``lower``).
THREE_FINGER_BOUNDS = ("lower", "upper", "gap", "rel_gap", "status")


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
    criterion : {"area", "square", "cube"}
        ``"cube"`` for three fingers.
    half_angle_deg : float
        Friction-cone half-angle in degrees (as asked for, or ``atan(mu)``).
    mu : float
        Friction coefficient (as asked for, or ``tan(half_angle)``).
    mode : {"both", "squeeze", "stretch"} or None
        None for three fingers (every force-closure grasp counts).
    certify : bool
        Whether the optimum was cross-checked by its convex program; always
        True for three fingers (the regions are certified: that is ``lower``).
    result : ICR or ThreeFingerICR or None
        The optimal ICR (the three-finger result for ``fingers=3``); None when
        the row is an error.
    error : str or None
        None, or the one-line reason the row failed (bad object, time limit,
        solver trouble, a worker that kept dying).
    error_type : str or None
        The exception's class name, or ``"TaskTimeout"``, ``"KilledWorker"``.
    max_width, finger_radius : float or None
        The gripper's options (:func:`icropt.optimal_icr`), None when not given.
    fingers : {2, 3}
        Two fingers (:func:`icropt.optimal_icr`) or three
        (:func:`icropt.three_finger_icr`).
    gap_tol, time_limit, min_separation : float or None
        The three-finger search's options (``time_limit`` None: none); all
        None for two fingers.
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
    criterion: Criterion | ThreeFingerCriterion
    half_angle_deg: float
    mu: float
    mode: Mode | None
    certify: bool
    result: ICR | ThreeFingerICR | None = None
    error: str | None = None
    error_type: str | None = None
    max_width: float | None = None
    finger_radius: float | None = None
    fingers: int = 2
    gap_tol: float | None = None
    time_limit: float | None = None
    min_separation: float | None = None
    timings: dict[str, float] = field(default_factory=dict, compare=False, repr=False)

    @property
    def ok(self) -> bool:
        """Whether the row holds a result (``error`` is None)."""
        return self.error is None

    @property
    def value(self) -> float | None:
        """The optimal value (for three fingers the certified ``lower``), or None for an
        error row."""
        return None if self.result is None else float(self.result.value)

    @property
    def key(self) -> tuple:
        """What identifies the row for resuming: source, feature, criterion,
        friction, mode, certify, the gripper's options and, for three fingers,
        the finger count and the search's options (see :func:`record_key`)."""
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
            ``id`` (then ``fingers`` for three fingers), ``criterion``,
            ``half_angle_deg``, ``mu``, ``mode``, ``certify`` (then
            ``max_width`` and ``finger_radius`` when given; for three fingers
            ``gap_tol``, ``time_limit`` and ``min_separation``), ``value`` (for
            three fingers then ``lower``, ``upper``, ``gap``, ``rel_gap`` and
            ``status``), ``kind``, ``regions`` (each
            :meth:`ContactRegion.to_dict`, or None), ``timings``, ``error``
            and ``error_type``. Plain Python values, strict JSON. A
            two-finger row has no ``fingers`` key.
        """
        three = self.fingers == 3
        d: dict[str, Any] = {
            "schema_version": SCHEMA_VERSION,
            "icropt_version": __version__,
            "source": self.source,
            "feature": None if self.feature is None else int(self.feature),
            "id": self.id,
            **({"fingers": 3} if three else {}),
            "criterion": self.criterion,
            "half_angle_deg": float(self.half_angle_deg),
            "mu": float(self.mu),
            "mode": self.mode,
            "certify": bool(self.certify),
        }
        for name in GRIPPER_FIELDS:
            if getattr(self, name) is not None:
                d[name] = float(getattr(self, name))
        if three:
            for name in THREE_FINGER_FIELDS:
                v = getattr(self, name)
                d[name] = None if v is None else float(v)
        if not with_result:
            return d
        res = self.result
        d["value"] = None if res is None else float(res.value)
        if three:
            for name in THREE_FINGER_BOUNDS:
                v = None if res is None else getattr(res, name)
                d[name] = v if v is None or isinstance(v, str) else float(v)
        d["kind"] = None if res is None else getattr(res, "kind", None)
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
        max_width, finger_radius)``, the last two None when absent; for a
        three-finger row (``fingers`` 3) followed by ``(3, gap_tol,
        time_limit, min_separation)``, so that two- and three-finger rows
        never share a key. Floats compare exactly, which JSON's shortest
        round-trip form keeps.

    Raises
    ------
    KeyError
        When a field is missing.
    """
    src, feat, crit, deg, mu, mode, cert = (row[k] for k in KEY_FIELDS)
    key = (
        None if src is None else str(src),
        None if feat is None else int(feat),
        str(crit),
        float(deg),
        float(mu),
        None if mode is None else str(mode),
        bool(cert),
        *(None if row.get(k) is None else float(row[k]) for k in GRIPPER_FIELDS),
    )
    fingers = row.get("fingers", 2)
    if fingers == 2:
        return key
    return (
        *key,
        int(fingers),
        *(None if row[k] is None else float(row[k]) for k in THREE_FINGER_FIELDS),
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


def _check_seconds(name: str, value: Any, upper: float) -> float:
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
    seconds = _check_seconds("seconds", seconds, MAX_TASK_TIMEOUT)
    if grace != 0:
        grace = _check_seconds("grace", grace, MAX_TASK_TIMEOUT)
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
    from .api import optimal_icr
    from .geometry import grasp_object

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
                add([(c, None, type(e).__name__, _one_line(e)) for c in criteria])
            else:
                for c in criteria:
                    try:
                        if three is not None:
                            from .three_finger import three_finger_icr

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
                        add([(c, None, type(e).__name__, _one_line(e))])
    except TaskTimeout:
        pass
    seconds = time.perf_counter() - t0
    if timeout is None:
        return out, seconds
    kept = {e[0]: e for e, t in zip(out, at, strict=True) if t <= timeout}
    return [kept.get(c) or _timed_out(c, timeout) for c in criteria], seconds


def _solve_task(objects, mode, certify, timeout, gripper=None, three=None):
    """One Dask task: some objects, each at some frictions (runs on a worker).

    ``objects`` is ``[(geometry, [(half, mu or None, criteria), ...]), ...]``;
    the result has the same shape, with :func:`_solve_one`'s output per
    friction. The rings of each object are built once, within the time limit:
    when that alone takes longer, every friction of the object is a timeout.
    """
    from .geometry import grasp_object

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


def _worker_plugin(distributed):
    """A plugin for the local cluster's workers: the worker process ignores SIGINT (Ctrl-C
    is the client's), and a heartbeat that fails while the worker is closing (the
    scheduler went first, as at the end of a batch or on Ctrl-C) logs no traceback."""

    class ClosingHeartbeat(logging.Filter):
        def __init__(self, worker) -> None:
            super().__init__()
            self.worker = worker

        def filter(self, record: logging.LogRecord) -> bool:
            closing = str(getattr(self.worker.status, "name", "")).startswith("clos")
            return not (closing and "during heartbeat" in str(record.msg))

    class BatchWorker(distributed.WorkerPlugin):  # defined here: distributed loads lazily
        def setup(self, worker) -> None:
            with contextlib.suppress(ValueError):  # not the main thread: nothing to do
                signal.signal(signal.SIGINT, signal.SIG_IGN)
            logging.getLogger("distributed.worker").addFilter(ClosingHeartbeat(worker))

    return BatchWorker()


@contextlib.contextmanager
def dask_client(
    client=None,
    workers: int | None = None,
    *,
    security=None,
    connect_timeout: float = CONNECT_TIMEOUT,
    dashboard: str | bool | None = None,
):
    """A ``distributed.Client`` for a batch, closed afterwards if made here.

    Parameters
    ----------
    client : distributed.Client, str or None
        An existing client (kept open); a scheduler address such as
        ``"tcp://10.0.0.5:8786"`` or ``"tls://10.0.0.5:8786"`` (``HOST:PORT``
        alone is ``tcp://``, or ``tls://`` when ``security`` requires
        encryption), or the path of a scheduler file (``dask scheduler
        --scheduler-file``); or None for a local cluster of ``workers``
        processes with one thread each, started here and closed afterwards.
    workers : int, optional
        Worker processes of the local cluster; default the number of cores,
        at most what the memory available and ``ulimit -n`` allow (see
        :data:`WORKER_MEMORY`).
    security : distributed.Security, optional
        TLS settings for a scheduler given by address or file; default
        dask's configuration (``distributed.comm.tls.*``). The local cluster
        makes its own.
    connect_timeout : float
        Seconds a scheduler given by address or file has to answer, > 0.
    dashboard : str or bool, optional
        Serve the local cluster's dashboard on ``"HOST:PORT"`` (True: on
        :data:`DASHBOARD_ADDRESS`; a port alone or ``":PORT"`` listens on
        127.0.0.1 too); see ``client.dashboard_link``. Default: the local
        cluster opens no HTTP server.

    Raises
    ------
    icropt.errors.ParameterError
        For a bad option, a ``workers`` beyond what the machine can start, or
        a scheduler that cannot be reached; the message says what answered
        at the address, if anything did.
    MissingExtraError
        When dask.distributed or cryptography is not installed.

    Notes
    -----
    The local cluster accepts only this process: its scheduler, nannies and
    workers listen on 127.0.0.1 over TLS with credentials made for it
    (``distributed.Security.temporary()``), and connections without them are
    refused during the TLS handshake. No HTTP server runs unless
    ``dashboard`` asks for one (that one is not authenticated). See the
    "Security" section of ``docs/batch.md``.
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
    connect_timeout = _check_seconds("connect_timeout", connect_timeout, MAX_CONNECT_TIMEOUT)
    if security is not None and not isinstance(security, distributed.Security):
        raise ParameterError(
            f"security must be a distributed.Security; got {type(security).__name__}"
        )
    with contextlib.ExitStack() as stack:
        if client is None:
            if security is not None:
                raise ParameterError(
                    "security is for a scheduler given by address: the local cluster makes "
                    "its own credentials"
                )
            c = _local_client(stack, distributed, workers, dashboard)
        else:
            if dashboard not in (None, False):
                raise ParameterError(
                    "dashboard is for the local cluster: a scheduler given by address "
                    "serves its own"
                )
            c = _remote_client(distributed, os.fspath(client), security, connect_timeout)
            stack.enter_context(c)
        yield c


def _worker_limit() -> tuple[int, str]:
    """How many worker processes this machine can start now, and what sets the bound."""
    bounds = []
    try:
        import psutil  # a dependency of distributed

        free = psutil.virtual_memory().available
        bounds.append(
            (
                max(1, free // WORKER_MEMORY),
                f"{free / 2**30:.1f} GiB of memory available, {WORKER_MEMORY // 2**20} MiB "
                "counted per worker",
            )
        )
    except (ImportError, OSError):
        pass
    try:
        import resource
    except ImportError:  # Windows
        resource = None
    files = resource.getrlimit(resource.RLIMIT_NOFILE)[0] if resource else -1
    if resource and files != resource.RLIM_INFINITY:
        bounds.append(
            (
                max(1, (files - OTHER_FILES) // WORKER_FILES),
                f"{files} open files allowed (ulimit -n), {WORKER_FILES} counted per worker",
            )
        )
    return min(bounds) if bounds else (sys.maxsize, "no bound known")


def _worker_count(workers: int | None) -> int:
    """The local cluster's number of workers, or a ParameterError past :func:`_worker_limit`."""
    n = workers or os.cpu_count() or 1
    limit, why = _worker_limit()
    if n > limit:
        raise ParameterError(f"workers must be at most {limit} on this machine ({why}); got {n}")
    return n


def _temporary_security(distributed):
    """TLS credentials made now, in memory, for the local cluster alone."""
    try:
        return distributed.Security.temporary()
    except ImportError:
        raise MissingExtraError(
            "the local cluster's TLS credentials need the cryptography package, which is "
            "not installed; pip install 'icropt[batch]'"
        ) from None


def _host_port(text: str, default_port: int | None) -> tuple[str, int]:
    """``(host, port)`` of ``HOST:PORT``, ``[IPv6]:PORT`` or ``HOST``; ValueError says why not."""
    if text.startswith("["):
        host, sep, tail = text[1:].partition("]")
        if not sep:
            raise ValueError("an IPv6 address needs its closing ']'")
        if tail and not tail.startswith(":"):
            raise ValueError(f"{tail!r} after the host, where ':PORT' was expected")
        port_text = tail[1:] if tail else None
    elif text.count(":") > 1:
        raise ValueError("an IPv6 address goes in brackets, as [::1]:8786")
    else:
        host, sep, port_text = text.partition(":")
        port_text = port_text if sep else None
    if not host or any(ch.isspace() or ch in "/?#@[]" for ch in host):
        raise ValueError(f"{host!r} is not a host name or an IP address" if host else "no host")
    if port_text is None and default_port is not None:
        return host, default_port
    if port_text is None or not port_text.isdigit() or not 0 <= int(port_text) <= 65535:
        raise ValueError(f"the port {port_text or ''!r} is not a number in 0..65535")
    return host, int(port_text)


def _dashboard_address(dashboard: str | bool) -> str:
    """``HOST:PORT`` for the dashboard (127.0.0.1 unless a host is given)."""
    if dashboard is True:
        return DASHBOARD_ADDRESS
    if not isinstance(dashboard, str):
        raise ParameterError(f"dashboard must be 'HOST:PORT' or True; got {dashboard!r}")
    text = dashboard.strip()
    if text.isdigit() or text.startswith(":"):
        text = "127.0.0.1:" + text.lstrip(":")
    try:
        host, port = _host_port(text, None)
    except ValueError as e:
        raise ParameterError(f"dashboard {dashboard!r} is not HOST:PORT: {e}") from None
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def _local_client(stack: contextlib.ExitStack, distributed, workers, dashboard):
    """A client of a local cluster that accepts only this process (see :func:`dask_client`)."""
    import warnings

    import dask

    from . import _dask_servers

    n = _worker_count(workers)
    http = None if dashboard in (None, False) else _dashboard_address(dashboard)
    security = _temporary_security(distributed)
    common = {"host": "127.0.0.1", "protocol": "tls://", "security": security}
    scheduler = {
        "cls": _dask_servers.Scheduler if http is None else distributed.Scheduler,
        "options": {**common, "port": 0, "dashboard": http is not None, "dashboard_address": http},
    }
    worker = {
        "cls": distributed.Nanny,
        "options": {
            **common,
            "nthreads": 1,
            "worker_class": _dask_servers.Worker,
            "dashboard": False,
            "dashboard_address": None,
            "memory_limit": 1.0 / n,  # a share of the machine's memory, as LocalCluster's
            "silence_logs": logging.ERROR,
        },
    }
    # Ctrl-C is the client's to handle: the workers ignore SIGINT (inherited by
    # the processes spawned now, set by a plugin in any started later)
    with (
        _sigint_ignored(),
        dask.config.set({"distributed.scheduler.allowed-failures": ALLOWED_FAILURES}),
        warnings.catch_warnings(),
    ):
        # a dashboard port in use: distributed takes another, which the caller reads
        warnings.filterwarnings("ignore", message="Port .* is already in use")
        try:
            cluster = distributed.SpecCluster(
                scheduler=scheduler,
                workers=dict.fromkeys(range(n), worker),
                worker=worker,
                security=security,
                silence_logs=logging.ERROR,
                name="icropt-batch",
            )
        except (OSError, RuntimeError) as e:  # e.g. no listening on the dashboard's address
            where = f" (dashboard {http})" if http is not None else ""
            raise ParameterError(
                f"the local Dask cluster did not start{where}: {_one_line(e)}"
            ) from None
    stack.enter_context(cluster)
    c = stack.enter_context(distributed.Client(cluster, security=security, set_as_default=False))
    c.register_plugin(_worker_plugin(distributed), name="icropt-batch-worker")
    return c


#: Largest scheduler file read, in bytes.
_MAX_SCHEDULER_FILE = 2**20
#: Seconds a silent server has to answer the HTTP request that asks what it is.
_HTTP_PROBE_SECONDS = 2.0
#: A Dask greeting starts with the length of its message, well under this.
_DASK_GREETING_BYTES = 2**24
#: Seconds a ``tls://`` server is given to greet in plain text (as a Dask server
#: without TLS does at once) before the TLS handshake is sent.
_PLAIN_GREETING_SECONDS = 0.25


def _cannot(spec: str, why: str) -> ParameterError:
    return ParameterError(f"cannot connect to the Dask scheduler at {spec!r}: {why}")


def _scheduler_address(spec: str) -> str:
    """The address ``spec`` is, or the one the scheduler file ``spec`` holds."""
    if "://" in spec or not (os.path.exists(spec) or spec.endswith(".json") or os.sep in spec):
        return spec
    if not os.path.exists(spec):
        raise ParameterError(f"cannot read the scheduler file {spec!r}: no such file")
    if not os.path.isfile(spec):
        raise ParameterError(f"cannot use {spec!r} as a scheduler file: not a regular file")
    try:
        with open(spec, "rb") as fh:
            raw = fh.read(_MAX_SCHEDULER_FILE + 1)
    except OSError as e:
        raise ParameterError(
            f"cannot read the scheduler file {spec!r}: {_one_line(e.strerror or e)}"
        ) from None
    what = "a Dask scheduler file (as dask scheduler --scheduler-file writes)"
    try:
        data = json.loads(raw) if len(raw) <= _MAX_SCHEDULER_FILE else None
    except ValueError:
        raise ParameterError(f"{spec!r} is not {what}: it is not JSON") from None
    address = data.get("address") if isinstance(data, dict) else None
    if not isinstance(address, str) or not address:
        raise ParameterError(f"{spec!r} is not {what}: no 'address' in it")
    return address


def _remote_client(distributed, spec: str, security, timeout: float):
    """A client of the scheduler at ``spec``, checked first by :func:`_probe_scheduler`."""
    address = _scheduler_address(spec)
    if security is None:
        security = distributed.Security()  # dask's configuration
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = ("tls" if security.require_encryption else "tcp"), address
    scheme = scheme.lower()
    if scheme not in ("tcp", "tls"):
        raise _cannot(
            spec,
            f"icropt connects over tcp:// or tls://, not {scheme}:// (pass solve_many a "
            "distributed.Client for other protocols)",
        )
    if scheme == "tcp" and security.require_encryption:
        raise _cannot(
            spec, "TLS settings are given (or required by dask's configuration): use tls://"
        )
    try:
        host, port = _host_port(rest, SCHEDULER_PORT)
        if port == 0:
            raise ValueError("port 0 is no scheduler's port")
    except ValueError as e:
        raise _cannot(
            spec, f"not an address ({e}); give tcp://HOST:PORT, tls://HOST:PORT or a scheduler file"
        ) from None
    url = f"{scheme}://[{host}]:{port}" if ":" in host else f"{scheme}://{host}:{port}"
    _probe_scheduler(spec, scheme, host, port, security, timeout)
    try:
        return distributed.Client(url, security=security, timeout=timeout, set_as_default=False)
    except Exception as e:  # distributed raises many kinds; say which, on one line
        raise _cannot(spec, _one_line(f"{type(e).__name__}: {e}")) from None


def _read_some(sock, n: int, deadline: float) -> tuple[bytes, str]:
    """Up to ``n`` bytes from ``sock`` before ``deadline`` (``time.monotonic``), and why it
    stopped: ``"full"``, ``"closed"`` or ``"timeout"``. TLS errors propagate."""
    import ssl

    data = b""
    while len(data) < n:
        left = deadline - time.monotonic()
        if left <= 0:
            return data, "timeout"
        sock.settimeout(left)
        try:
            chunk = sock.recv(n - len(data))
        except TimeoutError:
            return data, "timeout"
        except ssl.SSLError:
            raise
        except OSError:  # reset by the peer
            return data, "closed"
        if not chunk:
            return data, "closed"
        data += chunk
    return data, "full"


def _tls_failure(e: BaseException) -> str:
    """What a TLS error from a scheduler means, in one line."""
    text = f"{getattr(e, 'reason', '') or ''} {e}".upper()
    if "CERTIFICATE_VERIFY_FAILED" in text:
        detail = getattr(e, "verify_message", "") or "verify failed"
        return f"its TLS certificate is not signed by the CA given ({detail})"
    if "ALERT" in text and ("CERTIFICATE" in text or "UNKNOWN_CA" in text or "HANDSHAKE" in text):
        return "it refused this client's TLS certificate (one not signed by the cluster's CA?)"
    if any(w in text for w in ("WRONG_VERSION_NUMBER", "RECORD_LAYER", "PACKET_LENGTH", "HTTP")):
        return "it does not speak TLS (a tcp:// scheduler? then give tcp:// and no TLS settings)"
    return f"TLS failed: {_one_line(e)}"


def _printable(data: bytes) -> str:
    text = data.split(b"\n", 1)[0].decode("ascii", "replace").strip()
    return "".join(ch if ch.isprintable() else "?" for ch in text)[:60]


def _greeting_says(data: bytes, why: str, scheme: str) -> str | None:
    """What a server's first bytes say it is, or None for a Dask server's greeting."""
    if why == "full" and 0 < int.from_bytes(data[:8], "little") < _DASK_GREETING_BYTES:
        return None  # the length of a Dask handshake message
    if data:
        return f"not a Dask scheduler: the server there greeted with {_printable(data)!r}"
    hint = " (a TLS scheduler? give tls:// and its TLS settings)" if scheme == "tcp" else ""
    return f"the server there closed the connection without a Dask greeting{hint}"


def _probe_scheduler(spec: str, scheme: str, host: str, port: int, security, timeout: float):
    """Connect to ``host:port`` as a Dask client would, within ``timeout`` seconds, and read
    its greeting; raise a ParameterError saying what answered unless it was a Dask scheduler.

    A Dask server speaks first: the length of its handshake message (8 bytes,
    little-endian). A server that greets otherwise (SSH sends its version) is
    named by its greeting; one that stays silent is sent an HTTP request to see
    whether it is a web server (a dashboard, say). Over ``tls://``, a server
    that greets in plain text within :data:`_PLAIN_GREETING_SECONDS` is not
    sent a TLS handshake (a plain Dask server would read it as the length of
    a message of petabytes). distributed itself would read an SSH greeting as
    a message of exabytes, or wait for an HTTP server's greeting until its own
    timeouts ran out.
    """
    import socket
    import ssl

    ctx = None
    if scheme == "tls":
        try:
            ctx = security.get_connection_args("client")["ssl_context"]
        except (OSError, ValueError) as e:  # ssl.SSLError is an OSError
            raise _cannot(spec, f"cannot load the TLS settings: {_one_line(e)}") from None
        if ctx is None:
            raise _cannot(
                spec,
                "tls:// needs the cluster's TLS settings: its CA file, this client's "
                "certificate and key (tls_ca_file, tls_client_cert, tls_client_key or "
                "dask's distributed.comm.tls configuration)",
            )
    deadline = time.monotonic() + timeout
    try:
        sock = socket.create_connection((host, port), timeout=timeout)
    except socket.gaierror as e:
        raise _cannot(spec, f"cannot resolve the host name {host!r} ({e.strerror})") from None
    except ConnectionRefusedError:
        why = f"nothing listens on port {port} of {host} (connection refused)"
        raise _cannot(spec, why) from None
    except TimeoutError:
        raise _cannot(spec, f"no answer within {timeout:g} s (connect_timeout)") from None
    except OSError as e:
        raise _cannot(spec, _one_line(e.strerror or e)) from None
    with contextlib.ExitStack() as stack:
        stack.callback(sock.close)
        try:
            if ctx is not None:
                early = time.monotonic() + min(_PLAIN_GREETING_SECONDS, timeout)
                data, why = _read_some(sock, 80, early)
                if data or why == "closed":
                    said = _greeting_says(data, "full" if len(data) >= 8 else why, scheme)
                    raise _cannot(
                        spec,
                        said
                        or "it does not speak TLS: a Dask scheduler without TLS answered "
                        "(give tcp:// and no TLS settings)",
                    )
                sock.settimeout(max(deadline - time.monotonic(), 0.001))
                sock = ctx.wrap_socket(sock)
                stack.callback(sock.close)
            data, why = _read_some(sock, 8, deadline)
        except ssl.SSLError as e:
            raise _cannot(spec, _tls_failure(e)) from None
        except TimeoutError:
            raise _cannot(spec, f"no TLS answer within {timeout:g} s (connect_timeout)") from None
        except OSError as e:
            raise _cannot(spec, f"the connection failed: {_one_line(e.strerror or e)}") from None
        if why != "timeout":
            if data and b"\n" not in data:  # show the greeting's whole first line
                more, _ = _read_some(sock, 72, time.monotonic() + 0.2)
                data += more
            said = _greeting_says(data, why, scheme)
            if said is None:
                return
            raise _cannot(spec, said)
        # silent for the whole timeout, unlike a Dask server: is it a web server?
        reply = b""
        with contextlib.suppress(OSError):
            sock.sendall(
                b"GET / HTTP/1.0\r\nHost: " + host.encode("ascii", "replace") + b"\r\n\r\n"
            )
            reply, _ = _read_some(sock, 80, time.monotonic() + _HTTP_PROBE_SECONDS)
        if reply.startswith(b"HTTP/"):
            raise _cannot(
                spec,
                f"an HTTP server answered ({_printable(reply)!r}), not a Dask scheduler (a "
                "dashboard's address? a scheduler's port is usually 8786)",
            )
        if reply[:1] == b"\x15":  # a TLS alert record
            raise _cannot(spec, "a TLS server answered: give tls:// and the cluster's TLS settings")
        hint = " (a TLS scheduler? give tls:// and its TLS settings)" if scheme == "tcp" else ""
        raise _cannot(
            spec,
            f"no Dask greeting within {timeout:g} s (connect_timeout): whatever listens there "
            f"does not speak first, as a Dask scheduler does{hint}",
        )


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
    :data:`VERTEX_JOBS_PER_TASK` vertices times frictions; with three fingers
    (``gripper["fingers"]`` 3, a search of up to its time limit each) one
    object at one friction. ``gripper`` holds every field of the rows past
    ``certify`` (the gripper's options, and the three-finger ones).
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
                key = record_key(
                    {"source": item.source, "feature": item.feature, "criterion": c,
                     "half_angle_deg": half, "mu": mu, "mode": mode, "certify": certify,
                     **gripper}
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
        if gripper.get("fingers", 2) == 3:
            for job in todo_jobs:
                yield _Task(((item, [job]),))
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
    from .cells import MODES
    from .optimize import CRITERIA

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
        from .three_finger._api import CRITERIA as THREE_CRITERIA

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
    from .pipeline import check_options

    checked = check_options(20.0, None, max_width=max_width, finger_radius=finger_radius)
    gripper: dict[str, Any] = {
        "max_width": checked.max_width,
        "finger_radius": checked.finger_radius,
    }
    three = None
    searched = {"gap_tol": gap_tol, "time_limit": time_limit, "min_separation": min_separation}
    if fingers == 2:
        for name, v in searched.items():
            if v is not None:
                raise ParameterError(f"{name} is for fingers=3; got {name}={v!r} with two fingers")
    else:
        from .three_finger._api import _check

        for name, bad in (("mode", mode != "both"), ("certify", not certify),
                          ("max_width", max_width is not None)):  # fmt: skip
            if bad:
                raise ParameterError(
                    f"{name} is for two fingers; with fingers=3 leave it at its default"
                )
        g, tl, sep, _ = _check(
            0.02 if gap_tol is None else gap_tol, time_limit,
            0.0 if min_separation is None else min_separation, None, criteria[0],
        )  # fmt: skip
        three = {"gap_tol": g, "time_limit": tl, "min_separation": sep}
        gripper = {**gripper, "fingers": 3, **three}
        mode = None
    if task_timeout is not None:
        task_timeout = _check_seconds("task_timeout", task_timeout, MAX_TASK_TIMEOUT)
    for name, v, lo in (("retries", retries, 0), ("window", window, 1), ("workers", workers, 1)):
        if v is None and name != "retries":
            continue
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise ParameterError(f"{name} must be an integer >= {lo}; got {v!r}")
    if client is None:
        _worker_count(workers)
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
        three=three,
    )
    return _run(plan, client, workers, window, **run)


def _run(plan, client, workers, window, *, mode, certify, gripper, timeout, retries, given_mu,
         three=None):  # fmt: skip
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
                        # the worker takes the gripper's options alone (the three-finger
                        # ones go in ``three``)
                        worker_gripper = {k: gripper[k] for k in GRIPPER_FIELDS}
                        fut = c.submit(
                            _solve_task,
                            payload,
                            mode,
                            certify,
                            timeout,
                            worker_gripper,
                            *(() if three is None else (three,)),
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
    if not os.path.isfile(name):
        raise ParseError(f"cannot use {name!r} as the output: it is not a regular file")
    try:
        fh = open(name, "rb")
    except OSError as e:
        raise ParseError(f"cannot read {name!r}: {_one_line(e.strerror or e)}") from None
    with fh:
        return _scan_lines(fh, name)


def _scan_lines(fh, name: str) -> OutputScan:
    """:func:`scan_output` of ``fh``, a file open for reading in binary (e.g. the output
    ``icropt batch`` holds locked), from where it stands; ``name`` is for messages."""
    keys: dict[tuple, bool] = {}
    pos = 0
    major = SCHEMA_VERSION.split(".")[0]
    for n in itertools.count(1):
        raw = fh.readline(MAX_ROW_BYTES + 1)
        if not raw:
            break
        if not raw.endswith(b"\n"):
            if len(raw) > MAX_ROW_BYTES:
                raise ParseError(
                    f"{name!r} line {n} is not a row of icropt batch (longer than "
                    f"{MAX_ROW_BYTES // 2**20} MiB); use another --output or remove the file"
                )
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
