"""One benchmark case in a fresh interpreter (started by ``benchmarks/run.py``).

Usage: ``python benchmarks/_child.py SPEC.json``. The spec holds the limits,
the path of the object (WKB) and a list of jobs; each job is run in turn and
reported on the original standard output as JSON lines:

* ``{"tick": i, "call": k, "seconds": t}`` after every timed call of job i
  (the parent kills the child when no line comes within its time limit);
* ``{"done": i, "result": {...}}`` or ``{"done": i, "error": "..."}`` when
  job i ends; an exception (MemoryError included) ends only its job.

Anything else written to standard output (by C extensions, say) goes to
standard error instead. Only numpy, shapely, resource and the ``icropt`` on the
path are imported, so the same script measures an older checkout of icropt
(``--before``) when ``PYTHONPATH`` points at it; the baseline jobs import
``benchmarks/baseline.py``.

Jobs
----
``main``: ``optimal_icr(certify=False)`` and the N x N grid baselines, timed in
alternating rounds (:func:`_interleaved`), with icropt's peak memory after its
first call; ``solve``: ``icropt.optimal_icr(g, angle, criterion=...,
certify=..., **options)``; ``top``: ``icropt.top_icrs(g, k, angle, ...)``;
``baseline``: one grid baseline; ``profile``: cProfile over one call. Every
timing is one warm-up call, then R timed calls (R = 5 under 0.5 s, 3 under
5 s, 1 under 30 s, else none: the warm-up time is the figure).
"""

from __future__ import annotations

import json
import os
import resource
import sys
import time

_OUT = None


def _emit(obj) -> None:
    _OUT.write(json.dumps(obj) + "\n")
    _OUT.flush()


def peak_kib() -> int:
    """Peak resident memory of this process (KiB) since it started running this script.

    Linux's ``VmHWM``: the high-water mark of this address space. Not
    ``ru_maxrss``, which Linux carries over ``execve`` from the process that
    forked us, so that a child started by a large parent would report the
    parent's size. Elsewhere ``ru_maxrss`` is the best there is.
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)


def _repeats(first: float, max_repeats: int) -> int:
    if first < 0.5:
        r = 5
    elif first < 5.0:
        r = 3
    elif first < 30.0:
        r = 1
    else:
        r = 0
    return min(r, max_repeats)


def _median(xs):
    xs = sorted(xs)
    k = len(xs)
    return xs[k // 2] if k % 2 else 0.5 * (xs[k // 2 - 1] + xs[k // 2])


def _short(exc: BaseException) -> str:
    msg = str(exc).strip().splitlines()
    return type(exc).__name__ + (f": {msg[0][:300]}" if msg else "")


def _timed(i: int, call, max_repeats: int):
    """Warm-up, then R timed calls: (times, results, warm-up time, R)."""
    t0, c0 = time.perf_counter(), time.process_time()
    first = call()
    warm = time.perf_counter() - t0
    warm_cpu = time.process_time() - c0
    _emit({"tick": i, "call": 0, "seconds": warm})
    R = _repeats(warm, max_repeats)
    times, results, cpu = [], [], []
    for k in range(R):
        t0, c0 = time.perf_counter(), time.process_time()
        results.append(call())
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        _emit({"tick": i, "call": k + 1, "seconds": times[-1]})
    if not times:  # too slow to repeat: the warm-up is the measurement
        times, results, cpu = [warm], [first], [warm_cpu]
    return _Times(times, cpu), results, warm, R


def _interleaved(i: int, calls: dict, max_repeats: int, after_first=None) -> dict:
    """Warm up every call in turn, then time them in alternating rounds.

    Each call gets its own R (from its warm-up time); round k runs, in order,
    every call that still needs a k-th timing, so that slow drifts of the
    machine's load fall on all of them alike and their ratios stay fair.
    ``after_first()`` runs right after the first call's warm-up (the peak
    memory of that call alone). Returns label -> (times, results, warm-up, R).
    """
    warm, first, extra = {}, {}, None
    warm_cpu = {}
    for label, call in calls.items():
        t0, c0 = time.perf_counter(), time.process_time()
        first[label] = call()
        warm[label] = time.perf_counter() - t0
        warm_cpu[label] = time.process_time() - c0
        _emit({"tick": i, "call": f"{label} warm-up", "seconds": warm[label]})
        if extra is None and after_first is not None:
            extra = after_first()
    R = {label: _repeats(w, max_repeats) for label, w in warm.items()}
    times = {label: [] for label in calls}
    results = {label: [] for label in calls}
    cpu = {label: [] for label in calls}
    for k in range(max(R.values(), default=0)):
        for label, call in calls.items():
            if k < R[label]:
                t0, c0 = time.perf_counter(), time.process_time()
                results[label].append(call())
                times[label].append(time.perf_counter() - t0)
                cpu[label].append(time.process_time() - c0)
                _emit({"tick": i, "call": f"{label} {k + 1}", "seconds": times[label][-1]})
    out = {}
    for label in calls:
        if not times[label]:  # too slow to repeat: the warm-up is the measurement
            times[label], results[label] = [warm[label]], [first[label]]
            cpu[label] = [warm_cpu[label]]
        out[label] = (_Times(times[label], cpu[label]), results[label], warm[label], R[label])
    return out, extra


class _Times(list):
    """Wall seconds of timed calls, with the processor seconds of each as ``cpu``."""

    def __init__(self, wall, cpu) -> None:
        super().__init__(wall)
        self.cpu = list(cpu)


def _timing(times, warm: float, R: int) -> dict:
    cpu = getattr(times, "cpu", None)
    return {
        "seconds": _median(times),
        **({"cpu_seconds": _median(cpu)} if cpu else {}),
        "seconds_min": min(times),
        "seconds_max": max(times),
        "warmup": warm,
        "repeats": R,
    }


def _baseline_summary(b) -> dict:
    return {
        "value": float(b.value),
        "samples": int(b.samples),
        "cells": list(b.cells),
        "seconds_test": float(b.seconds_test),
        "seconds_search": float(b.seconds_search),
    }


def _main_job(i: int, job: dict, geometry, max_repeats: int) -> dict:
    """icropt (certify=False) and the baselines, interleaved; icropt's peak after its warm-up."""
    from baseline import baseline

    import icropt

    angle, crit = job["angle"], job["criterion"]
    calls = {"plain": lambda: icropt.optimal_icr(geometry, angle, criterion=crit, certify=False)}
    for N in job.get("grids", []):
        calls[f"baseline {N}"] = lambda N=N: baseline(geometry, angle, crit, int(N))
    got, peak = _interleaved(i, calls, max_repeats, after_first=peak_kib)
    parts = {}
    for label, (times, runs, warm, R) in got.items():
        summary = _icr_summary(runs) if label == "plain" else _baseline_summary(runs[-1])
        parts[label] = {**summary, **_timing(times, warm, R)}
    parts["plain"]["peak_kib"] = peak
    return {"parts": parts}


def _icr_summary(runs) -> dict:
    res = runs[0]
    timings = getattr(res, "timings", {}) or {}
    stages = {k: _median([float(r.timings[k]) for r in runs]) for k in timings}
    cert = getattr(res, "certificate", None)
    return {
        "value": float(res.value),
        "stages": stages,
        "stats": {k: int(v) for k, v in (getattr(res, "stats", {}) or {}).items()},
        "max_gap": None if cert is None else float(cert.max_gap),
    }


def _profile(geometry, angle: float, crit: str, opts: dict, top: int) -> dict:
    """cProfile over one ``optimal_icr(certify=False)`` call after a warm-up call."""
    import cProfile
    import pstats

    import icropt

    def call():
        return icropt.optimal_icr(geometry, angle, criterion=crit, certify=False, **opts)

    call()
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    res = call()
    prof.disable()
    wall = time.perf_counter() - t0
    st = pstats.Stats(prof)
    rows = []
    for (file, line, name), (_cc, nc, tt, ct, _callers) in st.stats.items():
        where = file.replace("\\", "/")
        if "/icropt/" in where:
            where = "icropt/" + where.rsplit("/icropt/", 1)[1]
        elif where.startswith("~") or where.startswith("<"):
            where = "built-in"
        else:
            where = where.rsplit("/", 1)[-1]
        rows.append({"function": f"{where}:{line}({name})", "calls": nc, "tottime": tt,
                     "cumtime": ct})  # fmt: skip
    by_tot = sorted(rows, key=lambda r: -r["tottime"])[: 4 * top]
    own = [r for r in rows if r["function"].startswith("icropt/")]
    by_cum = sorted(own, key=lambda r: -r["cumtime"])[: 2 * top]
    return {"seconds": wall, "stages": dict(res.timings), "tottime": by_tot, "cumtime": by_cum}


def run_job(i: int, job: dict, geometry, max_repeats: int) -> dict:
    import icropt

    kind = job["kind"]
    if kind == "main":
        return _main_job(i, job, geometry, max_repeats)
    angle, crit = job.get("angle", 20.0), job.get("criterion", "area")
    opts = dict(job.get("options") or {})
    if kind == "solve":
        certify = bool(job.get("certify", False))

        def call():
            return icropt.optimal_icr(geometry, angle, criterion=crit, certify=certify, **opts)

        times, runs, warm, R = _timed(i, call, max_repeats)
        out = _icr_summary(runs)
    elif kind == "top":
        k = int(job.get("k", 3))

        def call():
            return icropt.top_icrs(geometry, k, angle, criterion=crit, certify=False, **opts)

        times, runs, warm, R = _timed(i, call, max_repeats)
        out = {"values": [float(r.value) for r in runs[0]], "value": float(runs[0][0].value)}
    elif kind == "baseline":
        from baseline import baseline

        N = int(job["N"])
        times, runs, warm, R = _timed(i, lambda: baseline(geometry, angle, crit, N), max_repeats)
        out = _baseline_summary(runs[-1])
    elif kind == "profile":
        return _profile(geometry, angle, crit, opts, int(job.get("top", 12)))
    else:
        raise ValueError(f"unknown job kind {kind!r}")
    return {**out, **_timing(times, warm, R), "peak_kib": peak_kib()}


def main(argv) -> int:
    global _OUT
    with open(argv[1]) as fh:
        spec = json.load(fh)
    _OUT = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)  # stray prints go to standard error
    limit = int(spec["rlimit_as"])
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    t0 = time.perf_counter()
    from shapely import wkb

    import icropt

    _emit(
        {
            "hello": True,
            "import_seconds": time.perf_counter() - t0,
            "icropt_file": icropt.__file__,
            "peak_kib": peak_kib(),
        }
    )
    with open(spec["geometry"], "rb") as fh:
        geometry = wkb.loads(fh.read())
    for i, job in enumerate(spec["jobs"]):
        try:
            _emit({"done": i, "result": run_job(i, job, geometry, int(spec["max_repeats"]))})
        except Exception as exc:  # MemoryError too: record it, go on with the next job
            _emit({"done": i, "error": _short(exc)})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
