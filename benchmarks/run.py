"""Benchmarks: icropt on the shapes users bring, against the N x N raster baseline.

Every shape family of ``benchmarks/families.py`` (circles, ellipses of aspect
1.05 to 3, superellipses, random stars, smooth blobs, raw pixel silhouettes,
combs, plates with many holes, filleted CAD outlines, near-symmetric circles)
at n = 250 ... 4000 vertices, half-angles 10,
20 and 30 degrees, both criteria. For each case, in a fresh interpreter
(``benchmarks/_child.py``) limited to ``--mem-gib`` of address space
(``RLIMIT_AS``) and ``--timeout`` seconds per call:

* icropt's time: ``optimal_icr(..., certify=False)``, median of R calls after
  one warm-up call (R = 5 under 0.5 s, 3 under 5 s, 1 under 30 s, else the
  warm-up alone), with the per-stage medians of ``ICR.timings``;
* its peak memory: the child's peak RSS after those calls (``VmHWM``; see
  ``_child.peak_kib``), minus the
  floor (the same child solving a 2 x 1 rectangle: interpreter and imports);
* the raster baseline (``benchmarks/baseline.py``) at N = 1000 and 2000 on the
  same shape in the same child, timed in rounds alternating with icropt's
  calls (so that the load's drifts fall on both), its value's error against
  icropt's exact one, and the ratio icropt / baseline of the medians;
* on subsets: the certificate (``certify=True``), the gripper options
  (``max_width``, ``finger_radius``, ``top_icrs``), and, with ``--before PATH``,
  the same solve by an older checkout of icropt (``PYTHONPATH=PATH``, same
  limits), run right after the current one;
* a MemoryError, a crash or a timeout is recorded as such, never hangs the
  run; a case that failed skips the larger sizes of its series.

Then ``import icropt`` and ``icropt solve --no-certify examples/letter-a.wkt``
in fresh processes, and cProfile over the slowest cases.

Usage::

    .venv/bin/python benchmarks/run.py --quick       # a few minutes
    nice .venv/bin/python benchmarks/run.py --before /tmp/icropt-before   # full, hours
    .venv/bin/python benchmarks/run.py --from-json benchmarks/results.json  # report again

It writes the markdown report (``--out``, default ``docs/benchmarks.md``), its
pictures (``docs/img/bench_*.png``) and the raw figures (``--json``, default
``benchmarks/results.json``, rewritten after every family so that an
interrupted run keeps what it measured).
"""

from __future__ import annotations

import argparse
import datetime
import fnmatch
import hashlib
import json
import os
import platform
import select
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

import families  # noqa: E402

import icropt  # noqa: E402

CHILD = HERE / "_child.py"
CRITERIA = ("area", "square")
ANGLES = (10.0, 20.0, 30.0)
GRIDS = (1000, 2000)
STAGES = ("geometry", "cells", "optimise", "certificate", "total")
FIT_RANGE = (500, 4000)  # nominal sizes of the growth fit
TIMEOUT = 120.0
MEM_GIB = 8.0
MIB = 1024.0

# the targets of the performance issue
T_RATIO_N, T_RATIO, T_RATIO_FLOOR = 1000, 1.0, 2.0
T_BIG_N, T_BIG_SECONDS, T_BIG_MIB = 4000, 3.0, 1024.0
T_EXPONENT = 2.0
T_IMPORT = 0.3
T_CLI = 0.5
#: Near-symmetric circles (no rotation maps them onto themselves) at n = T_BIG_N: at
#: most T_NEAR times the exact circle's worst case of the same run.
NEAR_SYMMETRIC = ("circle-jit1e-9", "circle-jit1e-6", "circle-uneven", "regular-moved")
T_NEAR = 1.5
STARTUP_RUNS = 7

# the subsets (nominal sizes, half-angle) for the certificate, options and profiles
CERT_SIZES = (1000, 4000)
OPTION_SIZES = (1000,)
SUBSET_ANGLE = 20.0
PROFILE_CASES = 8


# ----------------------------------------------------------------------------- helpers


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _load() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def _median(xs):
    xs = [x for x in xs if x is not None]
    return float(statistics.median(xs)) if xs else None


def source_fingerprint(root: Path) -> str:
    """Short sha256 of the Python sources of the icropt package under ``root``."""
    h = hashlib.sha256()
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:12]


def _git(*args: str, cwd: Path = ROOT) -> str | None:
    try:
        out = subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def machine_info() -> dict:
    cpu = platform.processor() or "unknown"
    mem = None
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemTotal:"):
                    mem = int(line.split()[1]) / 1024.0**2
                    break
    except OSError:
        pass
    import scipy
    import shapely

    return {
        "platform": platform.platform(),
        "cpu": cpu,
        "cpu_count": os.cpu_count(),
        "mem_total_gib": mem,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "shapely": shapely.__version__,
        "icropt": icropt.__version__,
        "threads": {
            k: os.environ.get(k)
            for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")
            if k in os.environ
        },
    }


# ------------------------------------------------------------------------------ shapes


def _diameter(poly) -> float:
    hull = np.asarray(poly.convex_hull.exterior.coords)
    d = hull[:, None, :] - hull[None, :, :]
    return float(np.sqrt((d**2).sum(-1)).max())


def build_shape(name: str, size: int, seed: int, workdir: Path) -> dict:
    """Make one shape, write its WKB for the children, describe it."""
    poly = families.make(name, size, seed)
    sid = f"{name}/{size}/{seed}"
    path = workdir / (sid.replace("/", "_") + ".wkb")
    path.write_bytes(poly.wkb)
    obj = icropt.grasp_object(poly)
    return {
        "id": sid,
        "family": name,
        "size": size,
        "seed": seed,
        "n": int(obj.n_vertices),
        "edges": int(obj.n_edges),
        "rings": len(obj.rings),
        "diameter": _diameter(poly),
        "path": str(path),
    }


# ------------------------------------------------------------------------ the children


def _child_env(before: str | None) -> dict:
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    if before:
        env["PYTHONPATH"] = before
    return env


def _describe_exit(status: int) -> str:
    if os.WIFSIGNALED(status):
        sig = os.WTERMSIG(status)
        try:
            name = signal.Signals(sig).name
        except ValueError:
            name = str(sig)
        return f"crashed: killed by {name}"
    return f"crashed: exit status {os.WEXITSTATUS(status)}"


def run_jobs(
    geometry: str, jobs: list[dict], *, before: str | None, timeout: float, mem_gib: float,
    max_repeats: int,
) -> tuple[list[dict], dict]:  # fmt: skip
    """Run jobs in fresh children; a job that times out or crashes ends its child.

    Returns the job results (``{"error": ...}`` for failures) and facts about
    the first child (its import time, its peak RSS after the imports, ``icropt.__file__``).
    """
    results: list[dict | None] = [None] * len(jobs)
    first: dict = {}
    start = 0
    while start < len(jobs):
        spec = {
            "geometry": geometry,
            "jobs": jobs[start:],
            "rlimit_as": int(mem_gib * 1024**3),
            "max_repeats": max_repeats,
        }
        with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
            json.dump(spec, fh)
            spec_path = fh.name
        err = tempfile.TemporaryFile()
        proc = subprocess.Popen(
            [sys.executable, str(CHILD), spec_path],
            stdout=subprocess.PIPE,
            stderr=err,
            env=_child_env(before),
            cwd=str(ROOT),
        )
        fd = proc.stdout.fileno()
        buf, current, hello, failure = b"", start, None, None
        deadline = time.monotonic() + timeout + 60.0  # imports first
        while True:
            left = deadline - time.monotonic()
            ready = select.select([fd], [], [], max(left, 0.0))[0] if left > 0 else []
            if not ready:
                proc.kill()
                failure = f"timeout: no result within {timeout:g} s"
                break
            chunk = os.read(fd, 1 << 16)
            if not chunk:
                break
            buf += chunk
            while b"\n" in buf:
                line, buf = buf.split(b"\n", 1)
                msg = json.loads(line)
                deadline = time.monotonic() + timeout
                if "hello" in msg:
                    hello = msg
                elif "done" in msg:
                    k = start + int(msg["done"])
                    results[k] = msg.get("result") or {"error": msg.get("error", "?")}
                    current = k + 1
        _, status, _usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
        proc.stdout.close()
        os.unlink(spec_path)
        err.seek(0)
        tail = [ln for ln in err.read().decode(errors="replace").splitlines() if ln.strip()]
        err.close()
        if start == 0:
            first = {
                "import_seconds": hello and hello.get("import_seconds"),
                "icropt_file": hello and hello.get("icropt_file"),
                "import_peak_kib": hello and hello.get("peak_kib"),
            }
        if current >= len(jobs):
            break
        if failure is None:
            failure = _describe_exit(status)
            if tail:
                failure += f" ({tail[-1][:200]})"
        results[current] = {"error": failure}
        start = current + 1
    return [r if r is not None else {"error": "not run"} for r in results], first


def is_failure(job: dict | None) -> bool:
    """Timeouts, memory errors and crashes: what skips the larger sizes of a series."""
    if not job or "error" not in job:
        return False
    e = job["error"]
    return e.startswith(("timeout", "crashed", "MemoryError", "skipped"))


# ------------------------------------------------------------------------------ plan


def first_seed(family: str, args) -> int:
    """The seed of the subsets: the first of ``--seeds``, 0 for the analytic families."""
    return args.seeds[0] if families.FAMILIES[family].seeded else 0


def plan_jobs(shape: dict, angle: float, crit: str, args) -> list[dict]:
    """The jobs of one case in the current code, the main solve first (its peak)."""
    base = {"angle": angle, "criterion": crit}
    jobs = [{"label": "main", "kind": "main", "grids": list(args.grids), **base}]
    subset = angle == SUBSET_ANGLE and shape["seed"] == first_seed(shape["family"], args)
    if subset and shape["size"] in args.cert_sizes:
        jobs.append({"label": "certify", "kind": "solve", "certify": True, **base})
    if subset and shape["size"] in args.option_sizes:
        D = shape["diameter"]
        for tag, opts in (
            ("max_width 0.8 D", {"max_width": 0.8 * D}),
            ("max_width 1.5 D", {"max_width": 1.5 * D}),
            ("finger_radius 1% D", {"finger_radius": 0.01 * D}),
            ("finger_radius 5% D", {"finger_radius": 0.05 * D}),
        ):
            jobs.append({"label": tag, "kind": "solve", "certify": False, "options": opts, **base})
        jobs.append({"label": "top_icrs 3", "kind": "top", "k": 3, **base})
    return jobs


def expand(jobs: list[dict], results: list[dict], grids) -> dict:
    """Job results by label; the main job's parts under their own labels."""
    out = {}
    for job, res in zip(jobs, results, strict=True):
        if job["kind"] == "main":
            if "parts" in res:
                out.update(res["parts"])
            else:  # the main job failed: so did its parts
                out.update({k: dict(res) for k in ["plain", *(f"baseline {N}" for N in grids)]})
        else:
            out[job["label"]] = res
    return out


def wanted_families(patterns: list[str] | None) -> list[str]:
    names = list(families.FAMILIES)
    if not patterns:
        return names
    out = [n for n in names if any(fnmatch.fnmatchcase(n, p) for p in patterns)]
    unknown = [p for p in patterns if not any(fnmatch.fnmatchcase(n, p) for n in names)]
    if unknown:
        raise SystemExit(f"run.py: error: no family matches {', '.join(unknown)}")
    return out


# ------------------------------------------------------------------------------ startup


_IMPORT_CODE = "import time; t = time.perf_counter(); import icropt; print(time.perf_counter() - t)"


def time_startup(before: str | None, runs: int) -> dict:
    """``import icropt`` (in-process clock) and the CLI solve (wall clock), fresh processes."""
    env = _child_env(before)
    out: dict = {"import": [], "cli": [], "cli_error": None}
    for _ in range(runs):
        p = subprocess.run(
            [sys.executable, "-c", _IMPORT_CODE], capture_output=True, text=True, env=env,
            cwd=str(ROOT if before is None else Path(before)), timeout=120,
        )  # fmt: skip
        if p.returncode == 0:
            out["import"].append(float(p.stdout.split()[-1]))
    example = (ROOT if before is None else Path(before)) / "examples" / "letter-a.wkt"
    if before is None:
        cmd = [str(Path(sys.executable).with_name("icropt"))]
    else:
        cmd = [sys.executable, "-m", "icropt"]
    cmd += ["solve", "--no-certify", str(example)]
    out["cli_command"] = " ".join(["icropt" if before is None else "python -m icropt", *cmd[-3:]])
    for _ in range(runs):
        t0 = time.perf_counter()
        p = subprocess.run(
            cmd, capture_output=True, text=True, env=env, timeout=120,
            cwd=str(ROOT if before is None else Path(before)),
        )  # fmt: skip
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            out["cli_error"] = (p.stderr.strip().splitlines() or ["?"])[-1][:200]
            break
        out["cli"].append(wall)
    return out


# ------------------------------------------------------------------------------ running


def _summary_line(case: dict) -> str:
    j = case["jobs"]
    p = j.get("plain", {})
    bits = []
    if "seconds" in p:
        bits.append(f"{p['seconds']:.3g} s, value {p['value']:.6g}")
    else:
        bits.append(p.get("error", "?"))
    for N in GRIDS:
        b = j.get(f"baseline {N}")
        if b and "seconds" in b and "seconds" in p:
            bits.append(f"N={N} x{p['seconds'] / b['seconds']:.2f}")
    bf = case.get("before")
    if bf:
        bits.append(f"before {bf['seconds']:.3g} s" if "seconds" in bf else f"before {bf['error']}")
    return ", ".join(bits)


def run_cases(args, data: dict, workdir: Path, json_path: Path | None) -> None:
    fams = wanted_families(args.families)
    shapes = data["shapes"]
    failed: dict[tuple, str] = {}  # series -> first failure, per environment
    total = 0
    for name in fams:
        fam = families.FAMILIES[name]
        sizes = [s for s in fam.sizes if not args.sizes or s in args.sizes]
        seeds = args.seeds if fam.seeded else [0]
        for size in sizes:
            for seed in seeds:
                try:
                    sh = build_shape(name, size, seed, workdir)
                except Exception as exc:
                    _log(f"{name} n={size} seed={seed}: cannot build: {exc}")
                    continue
                shapes[sh["id"]] = sh
                for angle in args.angles:
                    for crit in args.criteria:
                        total += 1
                        series = (name, seed, angle, crit)
                        case = {
                            "shape": sh["id"],
                            "family": name,
                            "size": size,
                            "seed": seed,
                            "n": sh["n"],
                            "angle": angle,
                            "criterion": crit,
                            "load": _load(),
                            "jobs": {},
                            "before": None,
                        }
                        jobs = plan_jobs(sh, angle, crit, args)
                        if ("after", *series) in failed:
                            why = f"skipped: {failed[('after', *series)]}"
                            res = [{"error": why} for _ in jobs]
                            case["jobs"] = expand(jobs, res, args.grids)
                        else:
                            res, first = run_jobs(
                                sh["path"], jobs, before=None, timeout=args.timeout,
                                mem_gib=args.mem_gib, max_repeats=args.max_repeats,
                            )  # fmt: skip
                            case["jobs"] = expand(jobs, res, args.grids)
                            case["child"] = first
                            if is_failure(case["jobs"]["plain"]):
                                failed[("after", *series)] = (
                                    f"{case['jobs']['plain']['error'].split(':')[0]} at n={size}"
                                )
                        if (
                            args.before
                            and angle in args.before_angles
                            and seed == first_seed(name, args)
                        ):
                            if ("before", *series) in failed:
                                case["before"] = {
                                    "error": f"skipped: {failed[('before', *series)]}"
                                }
                            else:
                                plain = {"label": "plain", "kind": "solve", "angle": angle,
                                         "criterion": crit, "certify": False}  # fmt: skip
                                res, first = run_jobs(
                                    sh["path"], [plain], before=args.before,
                                    timeout=args.timeout, mem_gib=args.mem_gib,
                                    max_repeats=args.max_repeats,
                                )  # fmt: skip
                                case["before"] = res[0]
                                case["before_child"] = first
                                if is_failure(res[0]):
                                    failed[("before", *series)] = (
                                        f"{res[0]['error'].split(':')[0]} at n={size}"
                                    )
                        data["cases"].append(case)
                        _log(
                            f"[{total}] {name} n={sh['n']} seed={seed} {angle:g} deg {crit}: "
                            + _summary_line(case)
                        )
        if json_path is not None:
            save(data, json_path)


def profile_slowest(args, data: dict) -> None:
    """cProfile over the slowest case of each family at its largest size (then overall)."""
    ok = [c for c in data["cases"] if "seconds" in c["jobs"].get("plain", {})]
    best: dict[str, dict] = {}
    for c in ok:
        b = best.get(c["family"])
        key = (c["size"], c["jobs"]["plain"]["seconds"])
        if b is None or key > (b["size"], b["jobs"]["plain"]["seconds"]):
            best[c["family"]] = c
    chosen = sorted(best.values(), key=lambda c: -c["jobs"]["plain"]["seconds"])
    chosen = chosen[: args.profiles]
    for c in chosen:
        sh = data["shapes"][c["shape"]]
        job = {"kind": "profile", "angle": c["angle"], "criterion": c["criterion"], "top": 12}
        res, _ = run_jobs(
            sh["path"], [job], before=None, timeout=args.timeout, mem_gib=args.mem_gib,
            max_repeats=1,
        )  # fmt: skip
        data["profiles"].append(
            {
                "shape": c["shape"],
                "family": c["family"],
                "n": c["n"],
                "angle": c["angle"],
                "criterion": c["criterion"],
                "result": res[0],
            }
        )
        top = res[0].get("tottime", [{}])[0].get("function", res[0].get("error"))
        _log(f"profile {c['shape']} {c['angle']:g} deg {c['criterion']}: {top}")


def save(data: dict, path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, separators=(",", ":")))
    tmp.replace(path)


# ------------------------------------------------------------------------------ analysis


def secs(job: dict | None) -> float | None:
    return job.get("seconds") if job and "seconds" in job else None


def _fail_word(job: dict | None) -> str:
    if not job:
        return "-"
    e = job.get("error", "?")
    if e.startswith("skipped"):
        return "skipped"
    if e.startswith("timeout"):
        return "timeout"
    if e.startswith("crashed"):
        return "crash"
    return e.split(":")[0]


def series_groups(cases, family: str, criterion: str | None = None) -> dict[int, list[dict]]:
    out: dict[int, list[dict]] = {}
    for c in cases:
        if c["family"] == family and (criterion is None or c["criterion"] == criterion):
            out.setdefault(c["size"], []).append(c)
    return dict(sorted(out.items()))


def worst(cs: list[dict], key=lambda c: c["jobs"].get("plain")):
    """The slowest case of a group: (seconds or None, case, failure word or None)."""
    bad = [c for c in cs if not secs(key(c))]
    if bad:
        return None, bad[0], _fail_word(key(bad[0]))
    c = max(cs, key=lambda c: secs(key(c)))
    return secs(key(c)), c, None


def fit_exponent(ns, ts) -> float | None:
    pts = [(n, t) for n, t in zip(ns, ts, strict=True) if t is not None and t > 0]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def exponent(cases, family: str, criterion: str | None) -> tuple[float | None, str]:
    """Growth exponent on the worst case per size over FIT_RANGE, and a note."""
    lo, hi = FIT_RANGE
    groups = {s: cs for s, cs in series_groups(cases, family, criterion).items() if lo <= s <= hi}
    ns, ts, notes = [], [], []
    for s, cs in groups.items():
        t, c, why = worst(cs)
        if why:
            notes.append(f"{why} at n={s}")
            continue
        ns.append(float(np.mean([x["n"] for x in cs])))
        ts.append(t)
    e = fit_exponent(ns, ts)
    if len(ns) < len(groups) or len(groups) < 2:
        notes.append(f"fit on {len(ns)} of the sizes in {lo}..{hi}")
    return e, "; ".join(notes)


def net_mib(case: dict, floor_kib: float | None) -> float | None:
    p = case["jobs"].get("plain", {})
    if "peak_kib" not in p or floor_kib is None:
        return None
    return max(p["peak_kib"] - floor_kib, 0.0) / 1024.0


def ratio(case: dict, N: int) -> float | None:
    p, b = secs(case["jobs"].get("plain")), secs(case["jobs"].get(f"baseline {N}"))
    return p / b if p and b else None


def rel_error(case: dict, N: int) -> float | None:
    p, b = case["jobs"].get("plain", {}), case["jobs"].get(f"baseline {N}", {})
    if "value" not in p or "value" not in b or p["value"] <= 0:
        return None
    return b["value"] / p["value"] - 1.0


# ------------------------------------------------------------------------------ report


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


def _where(c: dict) -> str:
    s = f"{c['angle']:g}°"
    if families.FAMILIES[c["family"]].seeded:
        s += f" s{c['seed']}"
    return s


def _verdict(ok: bool) -> str:
    return "**PASS**" if ok else "**FAIL**"


def family_names(data) -> list[str]:
    present = {c["family"] for c in data["cases"]}
    return [f for f in families.FAMILIES if f in present]


def sizes_of(data) -> list[int]:
    return sorted({c["size"] for c in data["cases"]})


def targets(data) -> list[str]:
    cases, fams = data["cases"], family_names(data)
    floor = data.get("floor", {}).get("after")
    lines = []

    # 1. ratio to the baseline at n = 1000
    per, missing = {}, []
    for f in fams:
        cs = series_groups(cases, f).get(T_RATIO_N, [])
        rs = [(ratio(c, T_RATIO_N), c) for c in cs]
        if not cs or any(r is None for r, _ in rs):
            missing.append(f)
            continue
        per[f] = max(rs, key=lambda rc: rc[0])
    title = f"every family at n={T_RATIO_N} at most {T_RATIO:g}x the baseline at N={T_RATIO_N}"
    if per and not missing:
        bad = {f: rc for f, rc in per.items() if rc[0] > T_RATIO}
        detail = ", ".join(
            f"{f} {r:.2f}x ({_where(c)}, {c['criterion']})" for f, (r, c) in bad.items()
        ) or "worst " + ", ".join(f"{f} {r:.2f}x" for f, (r, _c) in per.items())
        lines.append(
            f"{_verdict(not bad)} {title}: {len(per) - len(bad)} of {len(per)} families pass"
            + (f"; over {T_RATIO:g}x: {detail}" if bad else "")
        )
        bad2 = {f: rc for f, rc in per.items() if rc[0] > T_RATIO_FLOOR}
        lines.append(
            f"{_verdict(not bad2)} the same within the {T_RATIO_FLOOR:g}x floor: "
            f"{len(per) - len(bad2)} of {len(per)} families"
            + (
                "; over: " + ", ".join(f"{f} {r:.2f}x" for f, (r, _c) in bad2.items())
                if bad2
                else ""
            )
        )
    else:
        what = f"no icropt or baseline time for {', '.join(missing)}" if missing else "no case"
        lines.append(f"**NOT MEASURED** {title} ({what})")

    # 2. n = 4000 under 3 s and 1 GiB
    title = (
        f"every family at n={T_BIG_N} under {T_BIG_SECONDS:g} s and under {T_BIG_MIB / MIB:g} GiB "
        "peak RSS (net of the floor), both criteria, 10-30 degrees"
    )
    rows, missing = [], []
    for f in fams:
        cs = series_groups(cases, f).get(T_BIG_N, [])
        if not cs:
            missing.append(f)
            continue
        t, c, why = worst(cs)
        mem = [net_mib(x, floor) for x in cs]
        m = max((x for x in mem if x is not None), default=None)
        ok = why is None and t < T_BIG_SECONDS and m is not None and m < T_BIG_MIB
        rows.append((f, ok, t, c, why, m))
    if rows:
        bad = [r for r in rows if not r[1]]
        detail = ", ".join(
            f"{f} {why or f'{t:.2f} s'} ({_where(c)}, {c['criterion']}), {_f(m, '.0f')} MiB"
            for f, _ok, t, c, why, m in bad
        )
        lines.append(
            f"{_verdict(not bad and not missing)} {title}: {len(rows) - len(bad)} of "
            f"{len(rows)} families pass"
            + (f"; failing: {detail}" if bad else "")
            + (f"; not measured: {', '.join(missing)}" if missing else "")
        )
    else:
        lines.append(f"**NOT MEASURED** {title} (no case at n={T_BIG_N})")

    # 3. growth exponents
    lo, hi = FIT_RANGE
    title = f"growth exponent at most {T_EXPONENT:g} on every family (worst case per n, {lo}..{hi})"
    exps = []
    for f in fams:
        for crit in CRITERIA:
            e, note = exponent(cases, f, crit)
            if e is not None or note:
                exps.append((f, crit, e, note))
    measured = [x for x in exps if x[2] is not None]
    if measured:
        bad = [x for x in exps if x[2] is None or x[2] > T_EXPONENT or x[3]]
        detail = ", ".join(
            f"{f} {crit} {_f(e, '.2f')}" + (f" ({note})" if note else "")
            for f, crit, e, note in bad
        )
        lines.append(
            f"{_verdict(not bad)} {title}: {len(exps) - len(bad)} of {len(exps)} series pass"
            + (f"; failing or incomplete: {detail}" if bad else "")
        )
    else:
        lines.append(f"**NOT MEASURED** {title} (needs at least two sizes in {lo}..{hi})")

    # 4. near-symmetric circles against the exact one
    title = (
        f"near-symmetric circles at n={T_BIG_N} within {T_NEAR:g}x the exact circle's worst "
        "case of the same run"
    )
    ref = series_groups(cases, "circle").get(T_BIG_N, [])
    t_ref, _c, why_ref = worst(ref) if ref else (None, None, "not measured")
    near = [f for f in fams if f in NEAR_SYMMETRIC]
    if near and t_ref and not why_ref:
        rows = []
        for f in near:
            cs = series_groups(cases, f).get(T_BIG_N, [])
            t, c, why = worst(cs) if cs else (None, None, "not measured")
            rows.append((f, t, c, why))
        bad = [r for r in rows if r[3] or r[1] / t_ref > T_NEAR]
        detail = ", ".join(
            f"{f} {why}" if why else f"{f} {t / t_ref:.2f}x ({_where(c)}, {c['criterion']})"
            for f, t, c, why in rows
        )
        lines.append(
            f"{_verdict(not bad)} {title}: {len(rows) - len(bad)} of {len(rows)} families "
            f"pass (circle {t_ref:.3g} s); {detail}"
        )
    else:
        lines.append(f"**NOT MEASURED** {title}")

    # 5, 6. import and CLI
    st = data.get("startup", {}).get("after")
    if st:
        t = _median(st["import"])
        lines.append(
            f"{_verdict(t is not None and t < T_IMPORT)} `import icropt` under {T_IMPORT:g} s: "
            f"{_f(t)} s (median of {len(st['import'])} fresh processes at the start and the end of "
            f"the run; fastest {_f(min(st['import'], default=None))} s)"
        )
        t = _median(st["cli"])
        lines.append(
            f"{_verdict(t is not None and t < T_CLI and not st['cli_error'])} "
            f"`{st['cli_command']}` under {T_CLI:g} s wall: {_f(t)} s (median of "
            f"{len(st['cli'])} fresh processes; fastest {_f(min(st['cli'], default=None))} s)"
            + (f"; {st['cli_error']}" if st["cli_error"] else "")
        )
    else:
        lines.append("**NOT MEASURED** `import icropt` and the CLI solve (startup not timed)")
    return lines


def run_section(data) -> list[str]:
    m = data["meta"]
    mach = m["machine"]
    load = [c["load"][0] for c in data["cases"] if c.get("load")]
    out = ["## Run\n"]
    out += [
        f"- command: `{m['command']}`" + (" (quick subset)" if m["args"]["quick"] else ""),
        f"- date: {m['started']}; wall time of the whole run "
        + (f"{m['elapsed'] / 60:.1f} min" if m.get("elapsed") else "? (interrupted)"),
        f"- machine: {mach['cpu']}, {mach['cpu_count']} CPUs, "
        + (f"{mach['mem_total_gib']:.1f} GiB memory" if mach["mem_total_gib"] else "memory ?")
        + f"; {mach['platform']}",
        f"- load average (1, 5, 15 min) at the start {m['load_start']}, at the end "
        f"{m.get('load_end')}; 1-minute load when each case started: median "
        f"{_f(_median(load), '.2f')}, "
        f"range {_f(min(load, default=None), '.2f')} .. {_f(max(load, default=None), '.2f')} "
        "(other engineers' jobs share the 2 CPUs: compare the ratios, measured seconds apart in "
        "one child, rather than raw seconds)",
        f"- python {mach['python']}, numpy {mach['numpy']}, scipy {mach['scipy']}, shapely "
        f"{mach['shapely']}, icropt {mach['icropt']}",
        f"- icropt sources: commit {m['git_head']}{' (modified)' if m['git_dirty'] else ''}, "
        f"fingerprint {m['fingerprint_start']} at the start, {m.get('fingerprint_end')} at the end"
        + (
            ""
            if m["fingerprint_start"] == m.get("fingerprint_end")
            else " (**changed during the run**)"
        ),
        f"- limits per case: address space {m['args']['mem_gib']:g} GiB (`RLIMIT_AS`), "
        f"{m['args']['timeout']:g} s per call; a timeout, MemoryError or crash skips the larger "
        "sizes of its series",
        f"- cases: half-angles {', '.join(f'{a:g}' for a in m['args']['angles'])} deg, criteria "
        f"{', '.join(m['args']['criteria'])}, mode both, seeds {m['args']['seeds']} of the seeded "
        f"families (seed 0 of the analytic ones); baseline N = "
        f"{', '.join(map(str, m['args']['grids']))}",
        "- times: `optimal_icr(..., certify=False)`, median of R calls after one warm-up (R = 5 "
        "under 0.5 s, 3 under 5 s, 1 under 30 s, else the warm-up alone); the baseline likewise, "
        "in the same child, its calls alternating with icropt's (after every warm-up, rounds of "
        "one call of each)",
    ]
    floor = data.get("floor", {})
    out.append(
        "- memory: the child's peak RSS after the timed calls (`VmHWM` of /proc/self/status: "
        "`ru_maxrss` would carry the parent's size over `execve`), minus the floor "
        f"(the same child solving a 2 x 1 rectangle): {_f((floor.get('after') or 0) / MIB, '.0f')}"
        " MiB"
        + (
            f" ({_f(floor['before'] / MIB, '.0f')} MiB for the old code)"
            if floor.get("before")
            else ""
        )
    )
    if m.get("before"):
        b = m["before"]
        out.append(
            f"- before: `{b['path']}`, icropt sources fingerprint {b['fingerprint']}"
            + (f" (commit {b['commit']})" if b.get("commit") else "")
            + f", imported from `{b['icropt_file']}`; measured with the same limits right after "
            f"each current case, half-angles {', '.join(f'{a:g}' for a in b['angles'])} deg, "
            "seed of the first run"
        )
    out.append("")
    return out


def families_section(data) -> list[str]:
    out = ["## Families\n"]
    sizes = sizes_of(data)
    head = ["family", "what", *[f"n={s}" for s in sizes]]
    rows = []
    for f in family_names(data):
        fam = families.FAMILIES[f]
        cells = []
        for s in sizes:
            shs = [sh for sh in data["shapes"].values() if sh["family"] == f and sh["size"] == s]
            if not shs:
                cells.append("")
                continue
            sh = shs[0]
            txt = f"{sh['n']}"
            if sh["edges"] != sh["n"]:
                txt += f" ({sh['edges']} edges)"
            if sh["rings"] > 1:
                txt += f", {sh['rings']} rings"
            cells.append(txt)
        rows.append([f, fam.description, *cells])
    out += [
        "Vertices of each size (the first seed); in brackets the solver's edges after merging "
        "collinear ones where that differs.\n",
        _table(head, rows),
        "",
    ]
    return out


def worst_section(data) -> list[str]:
    cases, sizes = data["cases"], sizes_of(data)
    out = ["## Worst case per n\n"]
    out.append(
        "Seconds of `optimal_icr(certify=False)`: the worst case over seeds and half-angles, "
        "then (in brackets) the median of the same cases. The exponent is the least-squares "
        f"slope of log(worst time) on log(n) over n = {FIT_RANGE[0]}..{FIT_RANGE[1]}.\n"
    )
    head = ["family", "criterion", *[f"n={s}" for s in sizes], "exponent"]
    rows = []
    for f in family_names(data):
        for crit in CRITERIA:
            groups = series_groups(cases, f, crit)
            if not groups:
                continue
            cells = []
            for s in sizes:
                cs = groups.get(s)
                if not cs:
                    cells.append("")
                    continue
                t, c, why = worst(cs)
                med = _median([secs(x["jobs"].get("plain")) for x in cs])
                if why:
                    cells.append(f"{why} ({_where(c)})")
                else:
                    cells.append(f"{t:.3g} ({_f(med)}) {_where(c)}")
            e, note = exponent(cases, f, crit)
            rows.append([f, crit, *cells, _f(e, ".2f") + (f" ({note})" if note else "")])
    out += [_table(head, rows), ""]
    out.append("Per n and criterion, the family with the slowest worst case:\n")
    head = ["criterion", *[f"n={s}" for s in sizes]]
    rows = []
    for crit in CRITERIA:
        cells = []
        for s in sizes:
            best = None
            for f in family_names(data):
                cs = series_groups(cases, f, crit).get(s)
                if not cs:
                    continue
                t, c, why = worst(cs)
                key = float("inf") if why else t
                if best is None or key > best[0]:
                    best = (key, f, why or f"{t:.3g} s")
            cells.append(f"{best[1]} ({best[2]})" if best else "")
        rows.append([crit, *cells])
    out += [_table(head, rows), ""]
    return out


def baseline_section(data) -> list[str]:
    cases = data["cases"]
    grids = data["meta"]["args"]["grids"]
    out = ["## Against the raster baseline\n"]
    out.append(
        "Ratio: icropt's time over the baseline's, both medians of alternating calls in one "
        "child; below 1 "
        "icropt is faster. Worst and median over seeds, half-angles and criteria. Error: "
        "(baseline value - exact value) / exact value, median and largest in size; a positive "
        "error claims more than exists (the grid's rectangle is not all force closure between "
        "its samples). The baseline samples N points in all (small rings at least 4: a plate "
        "with 1024 holes gets about 4100 samples at N = 1000).\n"
    )
    sizes = sizes_of(data)
    for N in grids:
        head = ["family", *[f"n={s}" for s in sizes]]
        rows = []
        for f in family_names(data):
            cells = []
            for s in sizes:
                cs = series_groups(cases, f).get(s, [])
                rs = [ratio(c, N) for c in cs]
                rs = [r for r in rs if r is not None]
                cells.append(f"{max(rs):.2f} ({_median(rs):.2f})" if rs else "")
            rows.append([f, *cells])
        out += [f"Ratio icropt / baseline at N = {N}, worst (median):\n", _table(head, rows), ""]
    head = ["family"] + [h for N in grids for h in (f"N={N} median", f"N={N} largest")]
    head += [f"N={grids[-1]} s (median)"]
    rows = []
    for f in family_names(data):
        cs = [c for c in cases if c["family"] == f]
        row = [f]
        for N in grids:
            es = [e for e in (rel_error(c, N) for c in cs) if e is not None]
            big = max(es, key=abs) if es else None
            row += [_pct(_median(es)), _pct(big)]
        row.append(_f(_median([secs(c["jobs"].get(f"baseline {grids[-1]}")) for c in cs])))
        rows.append(row)
    out += ["The baseline's error against the exact value, over every case:\n", _table(head, rows)]
    out.append("")
    return out


def memory_section(data) -> list[str]:
    cases, sizes = data["cases"], sizes_of(data)
    floor = data.get("floor", {}).get("after")
    out = ["## Memory\n", "Largest net peak RSS per n (MiB, over seeds, half-angles, criteria).\n"]
    head = ["family", *[f"n={s}" for s in sizes]]
    rows = []
    for f in family_names(data):
        cells = []
        for s in sizes:
            ms = [net_mib(c, floor) for c in series_groups(cases, f).get(s, [])]
            ms = [m for m in ms if m is not None]
            cells.append(_f(max(ms), ".0f") if ms else "")
        rows.append([f, *cells])
    out += [_table(head, rows), ""]
    return out


_WRAPPERS = ("icropt/api.py", "icropt/pipeline.py")


def stages_section(data) -> list[str]:
    cases = data["cases"]
    big = max(sizes_of(data))
    out = [
        "## Where the time goes\n",
        f"The worst case of each family at n={big} (both criteria): its stages (`ICR.timings`, "
        "seconds) and counts (`ICR.stats`).\n",
    ]
    head = ["family", "case", "total s", "geometry", "cells", "optimise", "pieces", "explicit",
            "ranges", "ring pairs searched"]  # fmt: skip
    rows = []
    for f in family_names(data):
        cs = series_groups(cases, f).get(big, [])
        ok = [c for c in cs if secs(c["jobs"].get("plain"))]
        if not ok:
            continue
        c = max(ok, key=lambda c: c["jobs"]["plain"]["seconds"])
        p = c["jobs"]["plain"]
        st, ss = p.get("stages", {}), p.get("stats", {})
        tot = st.get("total") or float("nan")
        rows.append(
            [
                f,
                f"n={c['n']} {_where(c)} {c['criterion']}",
                _f(p["seconds"]),
                *[f"{_f(st.get(k))} ({100 * st.get(k, 0) / tot:.0f}%)" for k in
                  ("geometry", "cells", "optimise")],
                str(ss.get("n_pieces", "-")),
                str(ss.get("n_explicit_pieces", "-")),
                str(ss.get("n_candidate_ranges", "-")),
                f"{ss.get('n_ring_pairs_searched', '-')} of {ss.get('n_ring_pairs', '-')}",
            ]
        )  # fmt: skip
    out += [_table(head, rows), ""]
    slow = sorted(
        (c for c in cases if secs(c["jobs"].get("plain"))),
        key=lambda c: -c["jobs"]["plain"]["seconds"],
    )[:15]
    out.append("The slowest cases of the run:\n")
    head = ["family", "n", "case", "seconds", "cells s", "optimise s", "net MiB"]
    floor = data.get("floor", {}).get("after")
    rows = [
        [
            c["family"],
            str(c["n"]),
            f"{_where(c)} {c['criterion']}",
            _f(c["jobs"]["plain"]["seconds"]),
            _f(c["jobs"]["plain"]["stages"].get("cells")),
            _f(c["jobs"]["plain"]["stages"].get("optimise")),
            _f(net_mib(c, floor), ".0f"),
        ]
        for c in slow
    ]
    out += [_table(head, rows), ""]
    if data.get("profiles"):
        out.append(
            "cProfile of one call (after a warm-up) on the slowest case of the families with "
            "the slowest largest cases. Cumulative: the icropt functions outside `api.py` and "
            "`pipeline.py` (the entry points and stages) with the most time including their "
            "callees; own: the icropt functions with the most time in their own lines (numpy "
            "calls count for numpy, not for them).\n"
        )
        head = ["case", "s (profiled)", "stages", "cumulative: top 3", "own: top 2"]
        rows = []
        for p in data["profiles"]:
            r = p["result"]
            name = f"{p['family']} n={p['n']} {p['angle']:g}° {p['criterion']}"
            if "tottime" not in r:
                rows.append([name, "-", "", r["error"], ""])
                continue
            cum = [x for x in r["cumtime"] if not x["function"].startswith(_WRAPPERS)]
            own = [x for x in r["tottime"] if x["function"].startswith("icropt/")]
            st = r.get("stages", {})
            rows.append(
                [
                    name,
                    _f(r["seconds"]),
                    ", ".join(f"{k} {_f(st.get(k))}" for k in ("geometry", "cells", "optimise")),
                    "; ".join(f"`{x['function']}` {x['cumtime']:.2f} s" for x in cum[:3]),
                    "; ".join(f"`{x['function']}` {x['tottime']:.2f} s" for x in own[:2]),
                ]
            )
        out += [_table(head, rows), ""]
    return out


def certificate_section(data) -> list[str]:
    rows = []
    for c in data["cases"]:
        j = c["jobs"].get("certify")
        if j is None:
            continue
        p = c["jobs"].get("plain", {})
        if "seconds" not in j:
            rows.append([c["family"], str(c["n"]), c["criterion"], _fail_word(j), "", "", "", ""])
            continue
        cert = j["stages"].get("certificate")
        rows.append(
            [
                c["family"],
                str(c["n"]),
                c["criterion"],
                _f(j["seconds"]),
                _f(secs(p)),
                _f(cert),
                f"{100 * (cert or 0) / j['seconds']:.0f}%",
                _f(j.get("max_gap"), ".1e"),
            ]
        )
    if not rows:
        return []
    out = [
        "## The certificate\n",
        f"`certify=True` at {SUBSET_ANGLE:g} degrees on the subset: the whole call, the same "
        "call without the certificate, the certificate stage and its share, and the "
        "certificate's largest gap.\n",
    ]
    head = ["family", "n", "criterion", "certify=True s", "certify=False s", "certificate s",
            "share", "gap"]  # fmt: skip
    out += [_table(head, rows), ""]
    return out


def options_section(data) -> list[str]:
    labels = ["max_width 0.8 D", "max_width 1.5 D", "finger_radius 1% D", "finger_radius 5% D",
              "top_icrs 3"]  # fmt: skip
    rows = []
    for c in data["cases"]:
        j = c["jobs"]
        if not any(k in j for k in labels):
            continue
        base = secs(j.get("plain"))
        row = [c["family"], str(c["n"]), c["criterion"], _f(base)]
        for k in labels:
            t = secs(j.get(k))
            if t is None:
                row.append(_fail_word(j.get(k)))
            else:
                row.append(f"{t:.3g} s ({t / base:.1f}x)" if base else f"{t:.3g} s")
        rows.append(row)
    if not rows:
        return []
    out = [
        "## Cost of the gripper options\n",
        f"At {SUBSET_ANGLE:g} degrees, certify=False, in the same child as the plain solve: "
        "seconds and the ratio to the plain solve. D is the object's diameter (the longest "
        "distance between two of its points): a 0.8 D opening limits the grasps, 1.5 D never "
        "binds (its cost is the machinery's); the fingertip radii are 1 % and 5 % of D; "
        "`top_icrs(g, 3)` is the best grasp and two alternatives.\n",
    ]
    out += [_table(["family", "n", "criterion", "plain s", *labels], rows), ""]
    return out


def before_section(data) -> list[str]:
    cs = [c for c in data["cases"] if c.get("before")]
    if not cs:
        return []
    sizes = sorted({c["size"] for c in cs})
    m = data["meta"]["before"]
    out = [
        "## Before and after\n",
        f"The same solve (`certify=False`, {', '.join(f'{a:g}' for a in m['angles'])} degrees, "
        f"same limits) by the previous solver ({m.get('commit') or m['path']}), run right after "
        "the current one on the same shape. Each cell: worst before / worst after over both "
        "criteria, and their ratio (the speed-up). 'timeout' means "
        f"no answer within {data['meta']['args']['timeout']:g} s.\n",
    ]
    head = ["family", *[f"n={s}" for s in sizes]]
    rows = []
    disagree = []
    for f in family_names(data):
        cells = []
        for s in sizes:
            g = [c for c in cs if c["family"] == f and c["size"] == s]
            if not g:
                cells.append("")
                continue
            tb, cb, wb = worst(g, key=lambda c: c["before"])
            ta, ca, wa = worst(g)
            b = wb or f"{tb:.3g}"
            a = wa or f"{ta:.3g}"
            sp = f" ({tb / ta:.1f}x)" if tb and ta else ""
            if wb in ("timeout",) and ta:
                sp = f" (>{data['meta']['args']['timeout'] / ta:.0f}x)"
            cells.append(f"{b} / {a}{sp}")
            for c in g:
                vb, va = c["before"].get("value"), c["jobs"].get("plain", {}).get("value")
                if vb is not None and va is not None and abs(vb - va) > 1e-6 * max(abs(va), 1e-300):
                    disagree.append((c, vb, va))
        rows.append([f, *cells])
    out += [_table(head, rows), ""]
    fa, fb = data.get("floor", {}).get("after"), data.get("floor", {}).get("before")
    rows = []
    for f in family_names(data):
        cells = []
        for s in sizes:
            g = [c for c in cs if c["family"] == f and c["size"] == s]
            mb = [c["before"].get("peak_kib") for c in g]
            mb = [max(x - fb, 0) / MIB for x in mb if x is not None and fb is not None]
            ma = [x for x in (net_mib(c, fa) for c in g) if x is not None]
            cells.append(
                f"{_f(max(mb), '.0f') if mb else '-'} / {_f(max(ma), '.0f') if ma else '-'}"
                if g
                else ""
            )
        rows.append([f, *cells])
    out += [
        "Largest net peak RSS (MiB, each code's own floor subtracted), before / after:\n",
        _table(head, rows),
        "",
    ]
    if disagree:
        out.append("Values that differ between the two solvers (relative difference over 1e-6):\n")
        out += [
            f"- {c['family']} n={c['n']} {_where(c)} {c['criterion']}: before {vb:.10g}, "
            f"after {va:.10g} ({_pct(vb / va - 1 if va else None)})"
            for c, vb, va in disagree[:30]
        ]
        out.append("")
    else:
        out += ["Every value the old solver found agrees with the new one within 1e-6.", ""]
    st = data.get("startup", {})
    if st.get("before"):
        a, b = st["after"], st["before"]
        out.append(
            f"Start-up: `import icropt` {_f(_median(b['import']))} s before, "
            f"{_f(_median(a['import']))} s now; the letter-A CLI solve "
            f"{_f(_median(b['cli']))} s before, {_f(_median(a['cli']))} s now "
            "(medians of fresh processes).\n"
        )
    return out


def failures_section(data) -> list[str]:
    out = ["## Failures\n"]
    lines = []
    for c in data["cases"]:
        for label, j in [*c["jobs"].items(), ("before", c.get("before"))]:
            if j and "error" in j and not j["error"].startswith("skipped"):
                lines.append(
                    f"- {c['family']} n={c['n']} {_where(c)} {c['criterion']}, {label}: "
                    f"{j['error']}"
                )
    skipped = sum(
        1
        for c in data["cases"]
        for j in [*c["jobs"].values(), c.get("before")]
        if j and j.get("error", "").startswith("skipped")
    )
    out += lines or ["None: every job ran."]
    if skipped:
        out.append(f"\n{skipped} jobs were skipped after a failure at a smaller size.")
    out.append("")
    return out


def per_case_section(data, sizes=(1000, 4000)) -> list[str]:
    cs = [c for c in data["cases"] if c["size"] in sizes]
    if not cs:
        return []
    floor = data.get("floor", {}).get("after")
    grids = data["meta"]["args"]["grids"]
    out = [
        f'??? note "Every case at n = {" and ".join(map(str, sizes))} (the rest is in the JSON)"\n'
    ]
    head = ["family", "n", "case", "value", "s", "CPU s", "R", "net MiB"]
    head += [h for N in grids for h in (f"N={N} ratio", f"N={N} error")]
    rows = []
    for c in cs:
        p = c["jobs"].get("plain", {})
        row = [c["family"], str(c["n"]), f"{_where(c)} {c['criterion']}"]
        if "seconds" in p:
            cpu = _f(p["cpu_seconds"]) if "cpu_seconds" in p else ""
            row += [_f(p["value"], ".6g"), _f(p["seconds"]), cpu, str(p["repeats"])]
        else:
            row += [_fail_word(p), "", "", ""]
        row.append(_f(net_mib(c, floor), ".0f"))
        for N in grids:
            row += [_f(ratio(c, N), ".2f"), _pct(rel_error(c, N))]
        rows.append(row)
    table = _table(head, rows)
    out += ["    " + line for line in table.splitlines()]
    out.append("")
    return out


def report(data, img: dict[str, str]) -> str:
    out = [
        "# Benchmarks\n",
        "icropt's exact optimiser on the shapes users bring (`benchmarks/families.py`), against "
        "the raster baseline a practitioner would write (`benchmarks/baseline.py`: N samples of "
        "the boundary, a vectorised cone test of every pair, an exact largest-rectangle search "
        "of the periodic grids). Generated by `benchmarks/run.py` (protocol in its docstring), "
        "which keeps the page's last section, the [discussion](#discussion), written by hand "
        "for the run shown.\n",
    ]
    out += run_section(data)
    out += ["## Targets\n", *[f"- {t}" for t in targets(data)], ""]
    for key, alt in (("time", "worst time against n per family"), ("speedup", "before / after")):
        if key in img:
            out.append(f"![{alt}]({img[key]})\n")
    for part in (families_section, worst_section, baseline_section, memory_section,
                 stages_section, certificate_section, options_section, before_section,
                 failures_section, per_case_section, three_finger_section):  # fmt: skip
        out += part(data)
    return "\n".join(out)


def three_finger_section(data) -> list[str]:
    """The three-finger table, measured by its own script (``benchmarks/three_finger.py``)."""
    if not (ROOT / "docs" / "snippets" / "three-finger-benchmark.md").exists():
        return []
    return [
        "## Three fingers\n",
        "Certified lower and valid upper bounds of `three_finger_icr` (method and reading "
        "in [Three fingers](three-finger.md)); measured by `benchmarks/three_finger.py`, "
        "not by this script, so its run is its own.\n",
        '--8<-- "snippets/three-finger-benchmark.md"\n',
    ]


# ------------------------------------------------------------------------------ plots


def _colours(names):
    import matplotlib

    cmap = {
        "ellipse": matplotlib.colormaps["Blues"],
        "superellipse": matplotlib.colormaps["Greens"],
    }
    fixed = {"circle": "black", "star": "tab:red", "blob": "tab:orange", "pixel": "tab:purple",
             "comb": "tab:brown", "plate": "tab:pink", "lbracket": "tab:olive",
             "tbracket": "tab:cyan", "stadium": "gold", "slotted-plate": "teal",
             "roundrect": "sienna", "bracket-holes": "darkviolet", "circle-jit1e-9": "dimgray",
             "circle-jit1e-6": "darkgray", "circle-uneven": "slategray",
             "regular-moved": "rosybrown"}  # fmt: skip
    groups = {k: [n for n in names if n.startswith(k + "-")] for k in cmap}
    out = {}
    for n in names:
        for k, members in groups.items():
            if n in members:
                out[n] = cmap[k](0.35 + 0.65 * members.index(n) / max(len(members) - 1, 1))
        out.setdefault(n, fixed.get(n, "grey"))
    return out


def plot(data, outdir: Path) -> dict[str, str]:
    """bench_time.png (worst time against n) and bench_speedup.png (before / after)."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except Exception as exc:
        _log(f"no plots: {exc}")
        return {}
    outdir.mkdir(parents=True, exist_ok=True)
    names = family_names(data)
    col = _colours(names)
    cases = data["cases"]
    written = {}
    fig, ax = plt.subplots(figsize=(9.5, 5.5), dpi=100)
    for f in names:
        pts = []
        for _s, cs in series_groups(cases, f).items():
            t, _c, why = worst(cs)
            if not why:
                pts.append((np.mean([c["n"] for c in cs]), t))
        if pts:
            ls = "--" if f.startswith(("ellipse", "superellipse")) else "-"
            ax.plot(*zip(*pts, strict=True), ls=ls, marker="o", ms=3, color=col[f], label=f)
    for N, style in zip(data["meta"]["args"]["grids"], ("-.", ":"), strict=False):
        ts = [secs(c["jobs"].get(f"baseline {N}")) for c in cases if c["family"] != "plate"]
        t = _median(ts)
        if t:
            ax.axhline(t, color="0.3", ls=style, lw=1.2, label=f"baseline N={N} (median)")
    ax.axhline(T_BIG_SECONDS, color="red", lw=0.8, alpha=0.5, label=f"{T_BIG_SECONDS:g} s target")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("vertices n")
    ax.set_ylabel("optimal_icr, certify=False: worst case (s)")
    ax.set_title("icropt: worst case over seeds, half-angles and criteria")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    fig.savefig(outdir / "bench_time.png")
    plt.close(fig)
    written["time"] = "bench_time.png"

    cs = [c for c in cases if c.get("before")]
    if cs:
        fig, ax = plt.subplots(figsize=(9.5, 5.0), dpi=100)
        timeout = data["meta"]["args"]["timeout"]
        for f in names:
            pts, low = [], []
            for _s, g in series_groups(cs, f).items():
                ta, _c, wa = worst(g)
                tb, _c, wb = worst(g, key=lambda c: c["before"])
                if wa:
                    continue
                n = np.mean([c["n"] for c in g])
                if not wb:
                    pts.append((n, tb / ta))
                elif wb == "timeout":
                    low.append((n, timeout / ta))
            if pts:
                ax.plot(*zip(*pts, strict=True), marker="o", ms=3, color=col[f], label=f)
            if low:
                ax.plot(*zip(*low, strict=True), ls="none", marker="^", ms=6, color=col[f])
        ax.axhline(1.0, color="0.3", lw=0.8)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("vertices n")
        ax.set_ylabel("before / after (worst case)")
        ax.set_title("Speed-up over the previous solver (triangles: it timed out; lower bound)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5))
        fig.tight_layout()
        fig.savefig(outdir / "bench_speedup.png")
        plt.close(fig)
        written["speedup"] = "bench_speedup.png"
    return written


# ------------------------------------------------------------------------------ main


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--quick", action="store_true", help="a few minutes: n = 250 and 1000, 20 deg")
    ap.add_argument("--families", nargs="+", metavar="NAME", help="family names or patterns")
    ap.add_argument("--sizes", nargs="+", type=int, metavar="N", help="nominal sizes to run")
    ap.add_argument("--angles", nargs="+", type=float, metavar="DEG", help="half-angles")
    ap.add_argument("--criteria", nargs="+", choices=CRITERIA, help="criteria (default both)")
    ap.add_argument("--seeds", nargs="+", type=int, help="seeds of the seeded families")
    ap.add_argument("--grids", nargs="+", type=int, help="baseline sample counts N")
    ap.add_argument("--before", metavar="PATH", help="directory holding an older icropt/")
    ap.add_argument("--before-angles", nargs="+", type=float, default=[SUBSET_ANGLE])
    ap.add_argument("--timeout", type=float, default=TIMEOUT, help="seconds per call")
    ap.add_argument("--mem-gib", type=float, default=MEM_GIB, help="RLIMIT_AS of each child")
    ap.add_argument("--max-repeats", type=int, default=5)
    ap.add_argument("--profiles", type=int, default=PROFILE_CASES, help="cases to profile")
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"))
    ap.add_argument("--json", default=str(HERE / "results.json"))
    ap.add_argument("--from-json", metavar="PATH", help="only write the report from a JSON")
    args = ap.parse_args(argv)
    if args.quick:
        args.sizes = args.sizes or [250, 1000]
        args.angles = args.angles or [SUBSET_ANGLE]
        args.seeds = args.seeds or [1]
        args.grids = args.grids or [1000]
        args.max_repeats = min(args.max_repeats, 3)
        args.profiles = min(args.profiles, 2)
        args.cert_sizes, args.option_sizes = [1000], [1000]
    else:
        args.cert_sizes, args.option_sizes = list(CERT_SIZES), list(OPTION_SIZES)
    args.angles = args.angles or list(ANGLES)
    args.criteria = args.criteria or list(CRITERIA)
    args.seeds = args.seeds or [1, 2]
    args.grids = args.grids or list(GRIDS)
    if args.before:
        args.before = str(Path(args.before).resolve())
        if not (Path(args.before) / "icropt" / "__init__.py").is_file():
            ap.error(f"--before: no icropt/__init__.py under {args.before}")
    return args


DISCUSSION = "\n## Discussion\n"


def write_outputs(data: dict, out: Path) -> None:
    """The report, its pictures, and the hand-written discussion of the page kept as it was."""
    img = plot(data, out.parent / "img")
    text = report(data, {k: f"img/{v}" for k, v in img.items()})
    old = out.read_text() if out.is_file() else ""
    if DISCUSSION in old:
        text += "\n" + old[old.index(DISCUSSION) :].rstrip("\n")
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text + "\n")
    _log(f"wrote {out}" + "".join(f", {out.parent / 'img' / v}" for v in img.values()))


def main(argv=None) -> int:
    args = parse_args(sys.argv[1:] if argv is None else argv)
    out = Path(args.out)
    if args.from_json:
        write_outputs(json.loads(Path(args.from_json).read_text()), out)
        return 0
    json_path = Path(args.json) if args.json else None
    src = Path(icropt.__file__).resolve().parent
    t_start = time.perf_counter()
    data: dict = {
        "meta": {
            "command": " ".join([".venv/bin/python", "benchmarks/run.py", *sys.argv[1:]]),
            "started": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
            "machine": machine_info(),
            "load_start": _load(),
            "git_head": _git("rev-parse", "--short", "HEAD"),
            "git_dirty": bool(_git("status", "--porcelain", "--", "icropt")),
            "fingerprint_start": source_fingerprint(src),
            "args": {k: v for k, v in vars(args).items() if k not in ("out", "json", "from_json")},
        },
        "shapes": {},
        "cases": [],
        "floor": {},
        "startup": {},
        "profiles": [],
    }
    with tempfile.TemporaryDirectory(prefix="icropt-bench-") as tmp:
        workdir = Path(tmp)
        rect = workdir / "floor.wkb"
        rect.write_bytes(icropt.shapes.rectangle().wkb)
        floor_job = [{"label": "floor", "kind": "solve", "angle": 20.0, "criterion": "area"}]
        envs = [("after", None)] + ([("before", args.before)] if args.before else [])
        for tag, path in envs:
            res, first = run_jobs(
                str(rect), floor_job, before=path, timeout=args.timeout, mem_gib=args.mem_gib,
                max_repeats=1,
            )  # fmt: skip
            data["floor"][tag] = res[0].get("peak_kib")
            if tag == "before":
                data["meta"]["before"] = {
                    "path": args.before,
                    "fingerprint": source_fingerprint(Path(args.before) / "icropt"),
                    "commit": (Path(args.before) / "COMMIT").read_text().strip()
                    if (Path(args.before) / "COMMIT").is_file()
                    else None,
                    "icropt_file": first.get("icropt_file"),
                    "angles": args.before_angles,
                }
        _log(f"floor: {data['floor']}")
        for tag, path in envs:
            data["startup"][tag] = time_startup(path, STARTUP_RUNS)
            _log(f"startup {tag}: {data['startup'][tag]}")
        run_cases(args, data, workdir, json_path)
        for tag, path in envs:  # again at the end: the load changes over a long run
            again = time_startup(path, STARTUP_RUNS)
            for k in ("import", "cli"):
                data["startup"][tag][k] += again[k]
            data["startup"][tag]["cli_error"] = (
                data["startup"][tag]["cli_error"] or again["cli_error"]
            )
        if args.profiles:
            profile_slowest(args, data)
    data["meta"]["elapsed"] = time.perf_counter() - t_start
    data["meta"]["load_end"] = _load()
    data["meta"]["fingerprint_end"] = source_fingerprint(src)
    for sh in data["shapes"].values():
        sh.pop("path", None)
    if json_path is not None:
        save(data, json_path)
        _log(f"wrote {json_path}")
    write_outputs(data, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
