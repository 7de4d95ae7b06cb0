"""Benchmarks: icropt against the N x N grid baseline (DESIGN.md, "Performance protocol").

For each shape and criterion (half-angle 20 degrees) this measures

* icropt's time: median of R in-process runs of ``icropt.optimal_icr`` after one
  warm-up call, with ``certify=True`` and with ``certify=False`` (R = 5 when a
  call takes under a second, else 3);
* icropt's peak memory: the case runs alone in a fresh interpreter, started by a
  fresh intermediate process that reads ``getrusage(RUSAGE_CHILDREN).ru_maxrss``
  (so every figure covers that one case); the same measurement on a 2 x 1
  rectangle gives the interpreter-plus-imports floor, shown and subtracted;
* where icropt's time goes: the per-stage ``ICR.timings``, and per shape the
  pieces G_ij, their lay-out on the periodic grid, and (not on the solver's path)
  the shapely union of G;
* the baseline of ``benchmarks/baseline.py`` at N = 500, 1000, 2000: its time
  (median as above), value, relative error against icropt's exact value, and
  the ratio icropt time / baseline time, measured in the same run.

Usage::

    .venv/bin/python benchmarks/run.py            # full run, several minutes
    .venv/bin/python benchmarks/run.py --quick    # a small subset, under a minute

It prints a markdown report and writes it to ``--out`` (default
``docs/benchmarks.md``), with a log-log plot of time against n in ``img/`` next
to it.
"""

from __future__ import annotations

import argparse
import datetime
import hashlib
import json
import os
import platform
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from baseline import baseline  # noqa: E402

import icropt  # noqa: E402
from icropt import shapes  # noqa: E402
from icropt.cells import graspable_cells  # noqa: E402
from icropt.cspace import configuration_space  # noqa: E402

HALF_ANGLE = 20.0
CRITERIA = ("area", "square")
STAGES = ("geometry", "cells", "optimise", "certificate", "total")
GIB = 1024.0

FULL_SIZES = {
    "star": (62, 128, 256, 512, 1024),
    "ellipse": (250, 500, 1000, 2000, 4000),
    "superellipse": (250, 500, 1000, 2000, 4000),
}
QUICK_SIZES = {"star": (62, 256), "ellipse": (250, 500, 1000), "superellipse": (250,)}
FULL_GRIDS = (500, 1000, 2000)
QUICK_GRIDS = (500, 1000)
FIT_RANGE = (500, 4000)  # ellipse sizes of the growth target


# --------------------------------------------------------------------------- cases


@dataclass
class Shape:
    """One benchmark object: ``shapes.<call>`` builds it."""

    family: str
    call: str
    name: str
    n: int = 0
    geometry: object = None
    split: dict = field(default_factory=dict)

    def build(self):
        if self.geometry is None:
            self.geometry = eval("shapes." + self.call, {"shapes": shapes})  # our own strings
            self.n = icropt.grasp_object(self.geometry).n_vertices
        return self.geometry


@dataclass
class Case:
    """One shape and criterion, and everything measured on it."""

    shape: Shape
    criterion: str
    value: float | None = None
    repeats: int = 0
    seconds: float | None = None
    seconds_min: float | None = None
    seconds_max: float | None = None
    seconds_nocert: float | None = None
    seconds_nocert_min: float | None = None
    stages_nocert: bool = False  # stages taken from certify=False runs
    stages: dict = field(default_factory=dict)
    stats: dict = field(default_factory=dict)
    max_gap: float | None = None
    peak_mib: float | None = None
    peak_nocert: bool = False  # peak measured with certify=False
    baseline: dict = field(default_factory=dict)  # N -> dict or error string
    interleaved: dict = field(default_factory=dict)  # ratio target: alternating calls
    errors: dict = field(default_factory=dict)  # part -> message


def shape_list(quick: bool, seed: int) -> list[Shape]:
    sizes = QUICK_SIZES if quick else FULL_SIZES
    out = [Shape("star", f"star({n}, seed={seed})", f"star-{n}") for n in sizes["star"]]
    out += [Shape("ellipse", f"ellipse({n})", f"ellipse-{n}") for n in sizes["ellipse"]]
    out += [
        Shape("superellipse", f"superellipse({n})", f"superellipse-{n}")
        for n in sizes["superellipse"]
    ]
    out += [Shape("letter", "letter_a()", "letter-A"), Shape("letter", "letter_o()", "letter-O")]
    return out


def _short(exc: BaseException) -> str:
    msg = str(exc).strip().splitlines()
    return f"error: {type(exc).__name__}" + (f": {msg[0][:300]}" if msg else "")


def _repeats(first: float, quick: bool) -> int:
    if quick:
        return 3 if first < 0.5 else 1
    return 5 if first < 1.0 else 3


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ----------------------------------------------------------------------- measuring


def _timed_runs(g, crit: str, certify: bool, quick: bool):
    """One warm-up call, then R timed calls: (wall times, results)."""
    t0 = time.perf_counter()
    icropt.optimal_icr(g, HALF_ANGLE, criterion=crit, certify=certify)  # warm-up
    R = _repeats(time.perf_counter() - t0, quick)
    walls, runs = [], []
    for _ in range(R):
        t0 = time.perf_counter()
        runs.append(icropt.optimal_icr(g, HALF_ANGLE, criterion=crit, certify=certify))
        walls.append(time.perf_counter() - t0)
    return walls, runs


def time_icropt(case: Case, quick: bool) -> None:
    """certify=True and certify=False timings; a failure of one keeps the other."""
    g = case.shape.build()
    crit = case.criterion
    try:
        walls, runs = _timed_runs(g, crit, True, quick)
        case.repeats = len(walls)
        case.seconds = float(statistics.median(walls))
        case.seconds_min, case.seconds_max = float(min(walls)), float(max(walls))
        cert = runs[0].certificate
        case.max_gap = None if cert is None else float(cert.max_gap)
    except Exception as exc:  # record and go on with certify=False
        case.errors["certify"] = _short(exc)
        runs = []
    try:
        walls, runs2 = _timed_runs(g, crit, False, quick)
        case.seconds_nocert = float(statistics.median(walls))
        case.seconds_nocert_min = float(min(walls))
        if not runs:
            runs = runs2
            case.repeats = len(walls)
            case.stages_nocert = True
    except Exception as exc:
        case.errors["no certify"] = _short(exc)
    if runs:
        case.value = float(runs[0].value)
        case.stages = {k: float(statistics.median(r.timings[k] for r in runs)) for k in STAGES}
        case.stats = {k: int(v) for k, v in runs[0].stats.items()}


def time_split(shape: Shape, quick: bool) -> None:
    """Pieces, lay-out and shapely union per shape (criterion-independent)."""
    obj = icropt.grasp_object(shape.build())
    alpha = float(np.deg2rad(HALF_ANGLE))
    pairs = obj.ring_pairs()

    def pieces_and_layout():
        tp = tl = 0.0
        for pair in pairs:
            t0 = time.perf_counter()
            cells = graspable_cells(obj, pair, alpha)
            t1 = time.perf_counter()
            configuration_space(cells)
            tl += time.perf_counter() - t1
            tp += t1 - t0
        return tp, tl

    def union():
        t0 = time.perf_counter()
        for pair in pairs:
            icropt.graspable_set(obj, HALF_ANGLE, rings=pair)
        return time.perf_counter() - t0

    first = pieces_and_layout()
    R = _repeats(sum(first), quick)
    pl = [pieces_and_layout() for _ in range(R)]
    shape.split["pieces"] = float(statistics.median(p for p, _ in pl))
    shape.split["layout"] = float(statistics.median(q for _, q in pl))
    first = union()
    R = min(3, _repeats(first, quick))
    shape.split["union"] = float(statistics.median(union() for _ in range(R)))


_WRAPPER = """
import resource, subprocess, sys
r = subprocess.run([sys.executable, "-c", sys.argv[1]])
print(r.returncode, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
"""

_CHILD = """
import icropt
from icropt import shapes
icropt.optimal_icr(shapes.{call}, {angle!r}, criterion={crit!r}, certify={certify!r})
"""


def peak_mib(call: str, criterion: str, certify: bool = True) -> float:
    """Peak resident memory (MiB) of one icropt call in a fresh interpreter."""
    code = _CHILD.format(call=call, angle=HALF_ANGLE, crit=criterion, certify=certify)
    proc = subprocess.run(
        [sys.executable, "-c", _WRAPPER, code], capture_output=True, text=True, timeout=1800
    )
    try:
        rc, kib = proc.stdout.split()[-2:]
    except ValueError:
        rc, kib = "?", "0"
    if proc.returncode != 0 or rc != "0":
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        raise RuntimeError(f"child exited with {rc}: {last}")
    return int(kib) / 1024.0


def time_interleaved(case: Case, N: int, pairs: int) -> None:
    """icropt (certify=True) and the baseline at N called alternately, ``pairs`` times each.

    Alternating the two cancels slow drifts of the machine's load, which the
    separate medians of the tables do not; used for the ratio target.
    """
    g = case.shape.build()
    crit = case.criterion
    icropt.optimal_icr(g, HALF_ANGLE, criterion=crit, certify=True)
    baseline(g, HALF_ANGLE, crit, N)
    a, b = [], []
    for _ in range(pairs):
        t0 = time.perf_counter()
        icropt.optimal_icr(g, HALF_ANGLE, criterion=crit, certify=True)
        a.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        baseline(g, HALF_ANGLE, crit, N)
        b.append(time.perf_counter() - t0)
    ma, mb = statistics.median(a), statistics.median(b)
    case.interleaved = {
        "N": N,
        "pairs": pairs,
        "icropt": float(ma),
        "baseline": float(mb),
        "ratio": float(ma / mb),
        "ratio_min": float(min(a) / min(b)),
    }


def time_baseline(case: Case, grids, quick: bool) -> None:
    g = case.shape.build()
    for N in grids:
        try:
            t0 = time.perf_counter()
            baseline(g, HALF_ANGLE, case.criterion, N)  # warm-up
            R = _repeats(time.perf_counter() - t0, quick)
            walls, res = [], None
            for _ in range(R):
                t0 = time.perf_counter()
                res = baseline(g, HALF_ANGLE, case.criterion, N)
                walls.append(time.perf_counter() - t0)
            entry = {
                "seconds": float(statistics.median(walls)),
                "seconds_min": float(min(walls)),
                "repeats": R,
                "value": float(res.value),
                "seconds_test": float(res.seconds_test),
                "seconds_search": float(res.seconds_search),
                "cells": list(res.cells),
            }
            if case.value:
                entry["rel_error"] = float(res.value / case.value - 1.0)
            if case.seconds is not None:
                entry["ratio"] = float(case.seconds / entry["seconds"])
                entry["ratio_min"] = float(case.seconds_min / entry["seconds_min"])
            elif case.seconds_nocert is not None:  # certify=True failed: compare without
                entry["ratio"] = float(case.seconds_nocert / entry["seconds"])
                entry["ratio_min"] = float(case.seconds_nocert_min / entry["seconds_min"])
                entry["ratio_nocert"] = True
            case.baseline[N] = entry
        except Exception as exc:  # record and go on
            case.baseline[N] = _short(exc)


# ------------------------------------------------------------------------ reporting


def _f(x, spec: str = ".3g", none: str = "-") -> str:
    if x is None:
        return none
    if isinstance(x, str):
        return x
    return format(float(x), spec)


def _pct(x) -> str:
    return "-" if x is None else f"{100.0 * float(x):+.2f}%"


def _table(head: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(head) + " |", "|" + "|".join("---" for _ in head) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def fit_exponent(ns, ts) -> float | None:
    pts = [(n, t) for n, t in zip(ns, ts, strict=True) if t is not None and t > 0]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def machine_info() -> dict:
    mem = None
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemTotal:"):
                    mem = int(line.split()[1]) / 1024.0**2
                    break
    except OSError:
        pass
    import scipy

    return {
        "platform": platform.platform(),
        "machine": platform.machine(),
        "processor": platform.processor() or "unknown",
        "python": platform.python_version(),
        "cpu_count": os.cpu_count(),
        "mem_total_gib": mem,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "icropt": icropt.__version__,
        "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
        "load_start": _load(),
        "load_end": None,
        "source_start": source_fingerprint(),
        "source_end": None,
    }


def source_fingerprint() -> str:
    """Short sha256 of icropt's Python sources, to see whether they changed mid-run."""
    root = Path(icropt.__file__).resolve().parent
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:12]


def _load() -> str:
    try:
        return f"{os.getloadavg()[0]:.2f}"
    except OSError:
        return "unknown"


def _case(cases, name, crit):
    for c in cases:
        if c.shape.name == name and c.criterion == crit:
            return c
    return None


def targets(cases) -> list[str]:
    """One PASS / FAIL / NOT MEASURED line per target of the performance issue."""
    lines = []

    def verdict(ok):
        return "PASS" if ok else "FAIL"

    def get(name):
        """The cases of one shape, or a reason why the target cannot be judged."""
        cs = [_case(cases, name, k) for k in CRITERIA]
        if any(c is None for c in cs):
            return None, "NOT MEASURED (shape not in this run)"
        bad = [c for c in cs if c.seconds is None]
        if bad:
            why = "; ".join(f"{c.criterion}: {next(iter(c.errors.values()), '?')}" for c in bad)
            return None, f"FAIL (certify=True did not run: {why})"
        return cs, None

    # 1. star n=256 under 0.5 s
    title = "star n=256 under 0.5 s (median, certify=True)"
    cs, why = get("star-256")
    if cs:
        worst = max(c.seconds for c in cs)
        detail = ", ".join(f"{c.criterion} {c.seconds:.3f} s" for c in cs)
        lines.append(f"**{verdict(worst < 0.5)}** {title}: {detail}")
    else:
        lines.append(f"**{why}** {title}")
    # 2. ellipse n=1000 at most 2x the baseline at N=1000
    title = "ellipse n=1000 at most 2x the baseline at N=1000 (icropt / baseline)"
    cs, why = get("ellipse-1000")
    if cs and not all(c.interleaved and isinstance(c.baseline.get(1000), dict) for c in cs):
        cs, why = None, "NOT MEASURED (no baseline at N=1000)"
    if cs:
        ratios = [c.interleaved["ratio"] for c in cs]
        detail = "; ".join(
            f"{c.criterion} {c.interleaved['icropt']:.3f} s vs {c.interleaved['baseline']:.3f} s"
            f" = {c.interleaved['ratio']:.2f}x (fastest runs {c.interleaved['ratio_min']:.2f}x; "
            f"separate medians of the tables {c.baseline[1000]['ratio']:.2f}x)"
            for c in cs
        )
        lines.append(
            f"**{verdict(max(ratios) <= 2.0)}** {title}, medians of "
            f"{cs[0].interleaved['pairs']} alternating calls of each: {detail}"
        )
    else:
        lines.append(f"**{why}** {title}")
    # 3. ellipse n=4000 under 20 s and 2 GiB
    title = "ellipse n=4000 under 20 s and under 2 GiB peak RSS (interpreter included)"
    cs, why = get("ellipse-4000")
    if cs and any(c.peak_mib is None for c in cs):
        cs, why = None, "NOT MEASURED (peak memory failed)"
    if cs:
        ok = all(c.seconds < 20.0 and c.peak_mib < 2 * GIB for c in cs)
        detail = ", ".join(
            f"{c.criterion} {c.seconds:.2f} s, peak {c.peak_mib:.0f} MiB" for c in cs
        )
        lines.append(f"**{verdict(ok)}** {title}: {detail}")
    else:
        lines.append(f"**{why}** {title}")
    # 4. growth n=500..4000 on ellipses no steeper than n^2
    lo, hi = FIT_RANGE
    title = f"ellipse growth n={lo}..{hi} no steeper than n^2 (least squares on log-log)"
    exps, exps_nc = {}, {}
    for crit in CRITERIA:
        cs = [
            c
            for c in cases
            if c.shape.family == "ellipse" and c.criterion == crit and lo <= c.shape.n <= hi
        ]
        if {c.shape.n for c in cs} >= {lo, hi} and all(c.seconds for c in cs):
            ns = [c.shape.n for c in cs]
            exps[crit] = fit_exponent(ns, [c.seconds for c in cs])
            exps_nc[crit] = fit_exponent(ns, [c.seconds_nocert for c in cs])
    if len(exps) == len(CRITERIA) and all(e is not None for e in exps.values()):
        detail = ", ".join(
            f"{k} n^{e:.2f} (certify=False n^{_f(exps_nc[k], '.2f')})" for k, e in exps.items()
        )
        lines.append(f"**{verdict(max(exps.values()) <= 2.0)}** {title}: {detail}")
    else:
        lines.append(f"**NOT MEASURED** {title}")
    return lines


def exponent_rows(cases) -> list[list[str]]:
    rows = []
    for fam in ("star", "ellipse", "superellipse"):
        for crit in CRITERIA:
            cs = sorted(
                (c for c in cases if c.shape.family == fam and c.criterion == crit),
                key=lambda c: c.shape.n,
            )
            spans = [(cs, "all")]
            if fam == "ellipse":
                lo, hi = FIT_RANGE
                spans.append(([c for c in cs if lo <= c.shape.n <= hi], "target"))
            for sub, _tag in spans:
                ns = [c.shape.n for c in sub]
                if len(ns) < 2:
                    continue
                e1 = fit_exponent(ns, [c.seconds for c in sub])
                e2 = fit_exponent(ns, [c.seconds_nocert for c in sub])
                e3 = fit_exponent(ns, [c.stats.get("n_pieces") for c in sub])
                rows.append(
                    [
                        fam,
                        crit,
                        f"{min(ns)}..{max(ns)}",
                        _f(e1, ".2f"),
                        _f(e2, ".2f"),
                        _f(e3, ".2f"),
                    ]
                )
    return rows


def plot(cases, grids, path: Path) -> str | None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except Exception as exc:
        return _short(exc)
    fig, ax = plt.subplots(figsize=(9.5, 5.0), dpi=120)
    colours = {"star": "tab:red", "ellipse": "tab:blue", "superellipse": "tab:green"}
    styles = {"area": ("-", "o"), "square": ("--", "s")}
    for fam, col in colours.items():
        for crit, (ls, mk) in styles.items():
            cs = sorted(
                (c for c in cases if c.shape.family == fam and c.criterion == crit and c.seconds),
                key=lambda c: c.shape.n,
            )
            if cs:
                ax.plot(
                    [c.shape.n for c in cs],
                    [c.seconds for c in cs],
                    ls=ls,
                    marker=mk,
                    color=col,
                    label=f"{fam}, {crit}",
                )
    for crit, (_ls, mk) in styles.items():
        cs = [c for c in cases if c.shape.family == "letter" and c.criterion == crit and c.seconds]
        if cs:
            ax.plot(
                [c.shape.n for c in cs],
                [c.seconds for c in cs],
                ls="none",
                marker=mk,
                color="tab:purple",
                label=f"letters A, O, {crit}",
            )
    for N in grids:
        ts = [
            c.baseline[N]["seconds"]
            for c in cases
            if isinstance(c.baseline.get(N), dict) and c.stats.get("n_ring_pairs") == 1
        ]
        if ts:
            t = float(statistics.median(ts))
            main = N == 1000
            ax.axhline(
                t,
                color="black" if main else "0.6",
                ls="-." if main else ":",
                lw=1.4 if main else 1.0,
                label=f"baseline N={N} ({t:.2g} s, median, one ring)",
            )
    lo, hi = FIT_RANGE
    ell = sorted(
        (
            c
            for c in cases
            if c.shape.family == "ellipse"
            and c.criterion == "area"
            and c.seconds
            and lo <= c.shape.n <= hi
        ),
        key=lambda c: c.shape.n,
    )
    if len(ell) >= 2:
        n0, t0 = ell[0].shape.n, ell[0].seconds
        ns = np.array([n0, ell[-1].shape.n], dtype=float)
        ax.plot(
            ns,
            t0 * (ns / n0) ** 2,
            color="0.75",
            lw=3,
            alpha=0.6,
            zorder=0,
            label=f"n^2 slope from ellipse n={n0}",
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("vertices n")
    ax.set_ylabel("icropt.optimal_icr time, certify=True (s, median)")
    ax.set_title(f"icropt time against n, half-angle {HALF_ANGLE:g} deg")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return None


def report(cases, shapes_, grids, floor_mib, info, args, started, elapsed, img_rel) -> str:
    out = []
    out.append("# Benchmarks\n")
    out.append(
        "icropt's exact optimiser against the grid baseline a practitioner would write "
        "(`benchmarks/baseline.py`: N x N samples of both fingers, a vectorised cone test, "
        "and an exact largest-rectangle / largest-square search of the periodic grid). "
        "Regenerate with `make bench` (or the command below); see `benchmarks/run.py` for "
        "the protocol.\n"
    )
    out.append("## Run\n")
    cmd = " ".join([".venv/bin/python", "benchmarks/run.py", *sys.argv[1:]])
    mem = info["mem_total_gib"]
    out += [
        f"- command: `{cmd}`" + (" (quick subset)" if args.quick else ""),
        f"- date: {started} (wall time of the whole run {elapsed / 60:.1f} min)",
        f"- machine: {info['platform']}, {info['machine']}, {info['cpu_count']} CPUs, "
        + (f"{mem:.1f} GiB memory" if mem else "memory unknown"),
        f"- 1-minute load average at start / end of the run: {info['load_start']} / "
        f"{info['load_end']} (anything else running shares the CPUs with the timings)",
        f"- python {info['python']}, numpy {info['numpy']}, scipy {info['scipy']}, "
        f"icropt {info['icropt']}",
        f"- icropt source fingerprint (sha256 of icropt/**/*.py): {info['source_start']} at the "
        f"start, {info['source_end']} at the end"
        + (
            ""
            if info["source_start"] == info["source_end"]
            else " -- **the sources changed during the run**: in-process timings use the code "
            "imported at the start, the memory subprocesses whatever was on disk when they ran"
        ),
        "- OPENBLAS_CORETYPE: "
        + (f"set (`{info['OPENBLAS_CORETYPE']}`)" if info["OPENBLAS_CORETYPE"] else "not set"),
        f"- half-angle {HALF_ANGLE:g} deg, mode both; star polygons `shapes.star(n, seed="
        f"{args.seed})`; baseline grids N = {', '.join(map(str, grids))}",
        "- times: median of R in-process runs after one warm-up call (R = 5 when a call takes "
        "under 1 s, else 3"
        + ("; --quick: 3 and 1" if args.quick else "")
        + "); every ratio is icropt / baseline from this run",
        "- memory: peak RSS of one `optimal_icr(..., certify=True)` call in a fresh "
        "interpreter (`getrusage(RUSAGE_CHILDREN).ru_maxrss` read by a fresh parent); "
        + (
            f"the floor (interpreter and imports, the same call on a 2x1 rectangle) is "
            f"{floor_mib:.0f} MiB, and 'net' subtracts it"
            if isinstance(floor_mib, float)
            else f"floor: {floor_mib}"
        ),
        "",
    ]
    out.append("## Targets\n")
    tlines = targets(cases)
    out += [f"- {t}" for t in tlines]
    out.append("")
    out.append(f"![icropt time against n, log-log]({img_rel})\n")

    out.append("## icropt\n")
    head = [
        "shape",
        "n",
        "criterion",
        "value",
        "pieces",
        "time s (certify)",
        "min..max s",
        "R",
        "time s (no certify)",
        "peak MiB",
        "net MiB",
        "cert. gap",
    ]
    rows = []
    for c in cases:
        if "icropt" in c.errors:
            rows.append([c.shape.name, str(c.shape.n), c.criterion, "error (see Failures)"])
            continue
        peak = "error" if c.peak_mib is None else _f(c.peak_mib, ".0f")
        if c.peak_nocert and c.peak_mib is not None:
            peak += " (no certify)"
        net = (
            _f(max(c.peak_mib - floor_mib, 0.0), ".0f")
            if c.peak_mib is not None and isinstance(floor_mib, float)
            else "-"
        )
        if "certify" in c.errors:
            tcert, spread, gap = "error (see Failures)", "-", "-"
        else:
            tcert = _f(c.seconds)
            spread = f"{_f(c.seconds_min)}..{_f(c.seconds_max)}"
            gap = _f(c.max_gap, ".1e")
        rows.append(
            [
                c.shape.name,
                str(c.shape.n),
                c.criterion,
                _f(c.value, ".6g"),
                str(c.stats.get("n_pieces", "-")),
                tcert,
                spread,
                str(c.repeats),
                "error" if "no certify" in c.errors else _f(c.seconds_nocert),
                peak,
                net,
                gap,
            ]
        )
    out += [_table(head, rows), ""]

    out.append("## Baseline (N x N grid) in the same run\n")
    out.append(
        "Error is (baseline value - exact value) / exact value. A positive error means the "
        "grid claims more than exists: no true ICR beats icropt's exact optimum, so the "
        "grid's rectangle is not all force closure between its samples (its corners stick "
        "out of G by up to half a cell, more where G's boundary zig-zags between "
        "vertices). Ratio is icropt's time (certify=True) over the baseline's; below 1 "
        "icropt is faster. A ratio marked * uses icropt's certify=False time, because "
        "certify=True failed for that case.\n"
    )
    head = ["shape", "n", "criterion", "exact"]
    for N in grids:
        head += [f"N={N} s", f"N={N} error", f"N={N} ratio"]
    rows = []
    for c in cases:
        row = [c.shape.name, str(c.shape.n), c.criterion, _f(c.value, ".6g")]
        for N in grids:
            b = c.baseline.get(N)
            if isinstance(b, dict):
                ratio = _f(b.get("ratio"), ".2f") + (" *" if b.get("ratio_nocert") else "")
                row += [_f(b["seconds"]), _pct(b.get("rel_error")), ratio]
            else:
                row += [b or "-", "", ""]
        rows.append(row)
    out += [_table(head, rows), ""]
    # baseline split, for the largest grid
    Nmax = max(grids)
    out.append(
        f"Baseline at N={Nmax}, split (last timed run): sampling and cone test vs grid "
        "search, and the size of its rectangle in cells.\n"
    )
    head = ["shape", "criterion", "test s", "search s", "cells", "value"]
    rows = []
    for c in cases:
        b = c.baseline.get(Nmax)
        if isinstance(b, dict):
            rows.append(
                [
                    c.shape.name,
                    c.criterion,
                    _f(b["seconds_test"]),
                    _f(b["seconds_search"]),
                    f"{b['cells'][0]}x{b['cells'][1]}",
                    _f(b["value"], ".6g"),
                ]
            )
    out += [_table(head, rows), ""]

    out.append("## Where icropt's time goes\n")
    out.append(
        "Per-stage medians of `ICR.timings` (seconds; certify=True). `cells` builds the "
        "pieces G_ij and lays them on the periodic grid, `optimise` is the exact search, "
        "`certificate` the convex cross-check (Clarabel). Shares are of `total`.\n"
    )
    head = ["shape", "n", "criterion", *STAGES, "cells %", "optimise %", "certificate %"]
    rows = []
    for c in cases:
        s = c.stages
        if not s:
            continue
        tot = s["total"] or float("nan")
        rows.append(
            [
                c.shape.name,
                str(c.shape.n),
                c.criterion + (" (no certify)" if c.stages_nocert else ""),
            ]
            + [_f(s[k]) for k in STAGES]
            + [f"{100 * s[k] / tot:.0f}" for k in ("cells", "optimise", "certificate")]
        )
    out += [_table(head, rows), ""]
    out.append(
        "The `cells` stage split per shape (medians, seconds): building the pieces G_ij "
        "(`cells.graspable_cells`) and laying them on the periodic, symmetry-reduced grid "
        "(`cspace.configuration_space`). `union` is the time of `icropt.graspable_set` for "
        "every ring pair, merging the pieces into one shapely geometry; `optimal_icr` never "
        "does this, it is shown for scale.\n"
    )
    head = ["shape", "n", "ring pairs", "pieces", "build G_ij s", "lay out s", "union s"]
    rows = []
    for sh in shapes_:
        c = next((c for c in cases if c.shape is sh and c.stats), None)
        pairs = str(c.stats.get("n_ring_pairs", "-")) if c else "-"
        npieces = str(c.stats.get("n_pieces", "-")) if c else "-"
        if "error" in sh.split:
            rows.append([sh.name, str(sh.n), pairs, npieces, sh.split["error"], "", ""])
            continue
        rows.append(
            [
                sh.name,
                str(sh.n),
                pairs,
                npieces,
                _f(sh.split.get("pieces")),
                _f(sh.split.get("layout")),
                _f(sh.split.get("union")),
            ]
        )
    out += [_table(head, rows), ""]

    out.append("## Growth\n")
    out.append(
        "Least-squares slope of log(time) against log(n) (median times), and of the number "
        "of non-empty pieces for comparison.\n"
    )
    head = ["family", "criterion", "n", "time (certify)", "time (no certify)", "pieces"]
    out += [_table(head, exponent_rows(cases)), ""]

    out.append("## Failures\n")
    fails = [
        f"- {c.shape.name} ({c.criterion}), {part}: {msg}"
        for c in cases
        for part, msg in c.errors.items()
    ]
    fails += [
        f"- {c.shape.name} ({c.criterion}), baseline N={N}: {b}"
        for c in cases
        for N, b in c.baseline.items()
        if isinstance(b, str)
    ]
    fails += [
        f"- {sh.name}, stage split: {sh.split['error']}" for sh in shapes_ if "error" in sh.split
    ]
    out += fails or ["None: every case ran."]
    out.append("")
    return "\n".join(out)


# ---------------------------------------------------------------------------- main


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--quick", action="store_true", help="a small subset (under a minute)")
    ap.add_argument("--out", default="docs/benchmarks.md", help="markdown report to write")
    ap.add_argument("--seed", type=int, default=0, help="seed of the star polygons")
    ap.add_argument("--json", default=None, help="also dump the raw figures to this file")
    args = ap.parse_args(argv)

    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    t_start = time.perf_counter()
    grids = QUICK_GRIDS if args.quick else FULL_GRIDS
    info = machine_info()
    shapes_ = shape_list(args.quick, args.seed)

    try:
        floor_mib: float | str = peak_mib("rectangle()", "area")
    except Exception as exc:
        floor_mib = _short(exc)

    # warm up the solver stack (cvxpy / Clarabel) and numpy before anything is timed
    rect = shapes.rectangle()
    for crit in CRITERIA:
        icropt.optimal_icr(rect, HALF_ANGLE, criterion=crit, certify=True)
        baseline(rect, HALF_ANGLE, crit, 200)

    cases: list[Case] = []
    for sh in shapes_:
        try:
            sh.build()
        except Exception as exc:
            for crit in CRITERIA:
                c = Case(sh, crit)
                c.errors["icropt"] = _short(exc)
                cases.append(c)
            sh.split["error"] = _short(exc)
            continue
        try:
            time_split(sh, args.quick)
        except Exception as exc:
            sh.split["error"] = _short(exc)
        for crit in CRITERIA:
            c = Case(sh, crit)
            cases.append(c)
            _log(f"{sh.name} (n={sh.n}) {crit}: icropt ...")
            try:
                time_icropt(c, args.quick)
            except Exception as exc:
                c.errors["icropt"] = _short(exc)
            try:
                c.peak_mib = peak_mib(sh.call, crit, certify="certify" not in c.errors)
                c.peak_nocert = "certify" in c.errors
            except Exception as exc:
                c.errors["memory"] = _short(exc)
                try:  # the certificate may fail alone: measure without it
                    c.peak_mib = peak_mib(sh.call, crit, certify=False)
                    c.peak_nocert = True
                except Exception as exc2:
                    c.errors["memory (no certify)"] = _short(exc2)
            _log(
                f"  value {_f(c.value, '.6g')}, {_f(c.seconds)} s "
                f"({_f(c.seconds_nocert)} s without certificate), "
                f"peak {_f(c.peak_mib, '.0f')} MiB; baseline ..."
                + "".join(f"\n  {k}: {v}" for k, v in c.errors.items())
            )
            time_baseline(c, grids, args.quick)
            if sh.name == "ellipse-1000" and c.seconds is not None:
                try:
                    time_interleaved(c, 1000, 5 if args.quick else 11)
                except Exception as exc:
                    c.errors["interleaved ratio"] = _short(exc)
            _log(
                "  "
                + ", ".join(
                    f"N={N}: {_f(b['seconds'])} s {_pct(b.get('rel_error'))}"
                    if isinstance(b, dict)
                    else f"N={N}: {b}"
                    for N, b in c.baseline.items()
                )
            )

    out = Path(args.out)
    img = out.parent / "img" / "bench_time.png"
    perr = plot(cases, grids, img)
    img_rel = os.path.relpath(img, out.parent)
    elapsed = time.perf_counter() - t_start
    info["load_end"] = _load()
    info["source_end"] = source_fingerprint()
    text = report(cases, shapes_, grids, floor_mib, info, args, started, elapsed, img_rel)
    if perr:
        text += f"\n(plot not written: {perr})\n"
    print(text)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text + "\n")
    _log(f"wrote {out} and {img}")
    if args.json:
        raw = {
            "machine": info,
            "floor_mib": floor_mib,
            "cases": [
                {
                    "shape": c.shape.name,
                    "family": c.shape.family,
                    "n": c.shape.n,
                    "criterion": c.criterion,
                    "value": c.value,
                    "seconds": c.seconds,
                    "seconds_nocert": c.seconds_nocert,
                    "repeats": c.repeats,
                    "stages": c.stages,
                    "stats": c.stats,
                    "max_gap": c.max_gap,
                    "peak_mib": c.peak_mib,
                    "baseline": {str(k): v for k, v in c.baseline.items()},
                    "interleaved": c.interleaved,
                    "errors": c.errors,
                    "split": c.shape.split,
                }
                for c in cases
            ],
        }
        Path(args.json).write_text(json.dumps(raw, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
