"""Three-finger ICRs: time to a certified answer, the gap over time, final bounds, memory.

Each case runs :func:`icropt.three_finger_icr` in a fresh interpreter (peak
resident memory ``VmHWM``, imports included) with the target gap as
``gap_tol`` and twice the target time as ``time_limit``. The shapes, all of
circumradius about 1:

* a square and an equilateral triangle (circumradius 1);
* a random star 12-gon (``icropt.shapes.star(12, seed=7)``, radii 0.5 to 1);
* random convex polygons of 20, 100 and 1000 vertices: points at sorted
  seeded random angles on the ellipse ``x = cos t, y = 0.7 sin t``.

Targets: n <= 20 in 1 s at a 2 % gap, n = 100 in 5 s at 5 %, n = 1000 in 60 s
at 10 %, memory under 1 GiB. The table gives, per shape and half-angle, the
time of the first certified answer (the two-finger start or the first cube
found), the relative gap after 1 s and at the end, the final lower and upper
bounds, the time the target gap was reached (or "-"), and the peak memory.

Usage::

    .venv/bin/python benchmarks/three_finger.py            # about 10 minutes
    .venv/bin/python benchmarks/three_finger.py --quick    # 20 degrees only
    .venv/bin/python benchmarks/three_finger.py --before DIR   # also an older checkout

With ``--before DIR`` every case also runs with the icropt of the checkout
``DIR`` (``PYTHONPATH``), right after the current code's run, so that both meet
the same load; the table is the current code's, the JSON holds both. The
processor seconds of each run (``cpu (s)``, the solve's own process time) say
how much of the wall time the machine's other work took.

It writes ``docs/snippets/three-finger-benchmark.md`` (``--out``), included by
``docs/three-finger.md``, and the raw results as JSON next to it (``--json``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

#: (label, n, target seconds, target relative gap)
SHAPES = [
    ("square", 4, 1.0, 0.02),
    ("triangle", 3, 1.0, 0.02),
    ("star 12-gon", 12, 1.0, 0.02),
    ("convex 20-gon", 20, 1.0, 0.02),
    ("convex 100-gon", 100, 5.0, 0.05),
    ("convex 1000-gon", 1000, 60.0, 0.10),
]
ANGLES = (10.0, 20.0, 30.0)

_CHILD = """
import json, sys, time
sys.path.insert(0, {here!r})
from _child import peak_kib
import numpy as np
import icropt
from icropt import shapes

def shape(label, n):
    if label == "square":
        return shapes.regular_polygon(4)
    if label == "triangle":
        return shapes.regular_polygon(3)
    if label.startswith("star"):
        return shapes.star(12, seed=7)
    rng = np.random.default_rng(n)
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    return np.column_stack([np.cos(t), 0.7 * np.sin(t)])

g = shape({label!r}, {n})
t = time.perf_counter()
c = time.process_time()
r = icropt.three_finger_icr(g, {angle}, gap_tol={gap}, time_limit={limit})
wall = time.perf_counter() - t
print(json.dumps({{
    "lower": r.lower, "upper": r.upper, "rel_gap": r.rel_gap, "status": r.status,
    "incumbent": r.incumbent, "wall": wall, "cpu": time.process_time() - c,
    "history": r.history, "timings": dict(r.timings), "stats": dict(r.stats),
    "peak_kib": peak_kib(), "icropt": icropt.__file__,
}}))
"""


def run(label, n, angle, target_s, gap, before=None):
    code = _CHILD.format(
        here=str(HERE), label=label, n=n, angle=angle, gap=gap, limit=2.0 * target_s
    )
    env = dict(os.environ)
    if before is not None:
        env["PYTHONPATH"] = str(before)
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=before or ROOT,
        timeout=3600, env=env,
    )  # fmt: skip
    if proc.returncode != 0:
        raise SystemExit(f"{label} at {angle}: {proc.stderr.strip()[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def first_time(history, pred):
    for s, lo, up in history:
        if pred(lo, up):
            return s
    return None


def gap_at(history, t):
    best = None
    for s, lo, up in history:
        if s <= t:
            best = (up - lo) / up if up > 0 else 0.0
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="20 degrees only")
    ap.add_argument("--out", default=str(ROOT / "docs" / "snippets" / "three-finger-benchmark.md"))
    ap.add_argument("--json", default=None, help="raw results (default: next to --out)")
    ap.add_argument("--before", default=None, help="an older checkout to run after each case")
    args = ap.parse_args(argv)
    angles = (20.0,) if args.quick else ANGLES
    rows = []
    load = os.getloadavg()[0]
    t0 = time.time()
    for label, n, target_s, gap in SHAPES:
        for angle in angles:
            row = {}
            for which, where in (("now", None), ("before", args.before)):
                if which == "before" and where is None:
                    continue
                case_load = os.getloadavg()[0]
                r = run(label, n, angle, target_s, gap, where)
                hist = r["history"]
                first = first_time(hist, lambda lo, up: lo > 0)
                reached = first_time(hist, lambda lo, up, g=gap: up > 0 and (up - lo) <= g * up)
                res = {"first": first, "reached": reached, "load": case_load, **r}
                print(
                    f"{which:6s} {label:16s} {angle:4.0f}  lower {r['lower']:.4f} upper "
                    f"{r['upper']:.4f} gap {100 * r['rel_gap']:5.2f} %  {r['wall']:6.2f} s "
                    f"(cpu {r['cpu']:.2f} s, load {case_load:.1f})  {r['status']}",
                    flush=True,
                )
                if which == "now":
                    row.update(res)
                else:
                    row["before"] = res
            rows.append({"label": label, "n": n, "angle": angle, "target_s": target_s,
                         "target_gap": gap, **row})  # fmt: skip
    out = Path(args.out)
    lines = [
        f"Measured {datetime.date.today().isoformat()} on {platform.machine()} "
        f"({os.cpu_count()} cores, load average {load:.1f} at the start, "
        f"{time.time() - t0:.0f} s in all), Python {platform.python_version()}; "
        "each case in a fresh interpreter with `gap_tol` the target gap and "
        "`time_limit` twice the target time; `cpu` is the solve's processor time, "
        "`load` the load average when the case started.",
        "",
        "| shape | n | half-angle | first certified (s) | gap after 1 s | lower | upper "
        "| gap | status | time (s) | cpu (s) | load | target | reached at (s) | memory (MiB) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: | ---: | ---: | --- "
        "| ---: | ---: |",
    ]
    for r in rows:
        g1 = gap_at(r["history"], 1.0)
        target = f"{100 * r['target_gap']:.0f} % in {r['target_s']:.0f} s"
        reached = "-" if r["reached"] is None else f"{r['reached']:.2f}"
        met = r["reached"] is not None and r["reached"] <= r["target_s"]
        lines.append(
            f"| {r['label']} | {r['n']} | {r['angle']:.0f} | "
            f"{'-' if r['first'] is None else format(r['first'], '.2f')} | "
            f"{'-' if g1 is None else format(100 * g1, '.1f') + ' %'} | {r['lower']:.4f} | "
            f"{r['upper']:.4f} | {100 * r['rel_gap']:.2f} % | {r['status']} | {r['wall']:.2f} | "
            f"{r['cpu']:.2f} | {r['load']:.1f} | "
            f"{target}{' (met)' if met else ''} | {reached} | {r['peak_kib'] / 1024:.0f} |"
        )
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    raw = Path(args.json) if args.json else out.with_suffix(".json")
    raw.write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")
    print(f"wrote {out} and {raw}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
