"""Benchmark of ``icropt sweep``: what a sweep costs beyond its solves.

A sweep solves one object at many frictions, both criteria at each. What
depends on neither the friction nor the criterion (the object, the fingertip's
reach, the allowed boundary) is prepared once, and at each friction the pieces
of G and the configuration space are built once for both criteria
(:func:`icropt.api.solve_criteria`). For each case this measures, in this
process, as CPU seconds (``time.process_time``) of rounds alternating between
the three so that the load's drifts fall on all of them:

* **sweep**: the loop ``icropt sweep`` runs (:func:`icropt.cli.sweep._values`
  at every half-angle, on the object prepared once), without printing;
* **solves**: only the work that depends on the friction, for every ring pair
  of the object: its pieces (``graspable_cells``) and configuration space once,
  and the optimiser (``optimise``) once per criterion, at every half-angle;
* **before**: what the sweep did before the reuse, ``icropt.optimal_icr`` twice
  (area, square) per half-angle, each from the object on.

``sweep / solves`` is what a sweep costs beyond its solves (the results, the
regions, the ring pairs' bounds), ``before / sweep`` what the reuse saves. The
cases have one ring (a multi-ring object's search skips ring pairs that the
"solves" column would count). Then the whole command, ``icropt sweep`` of a
rectangle over ``--angles`` half-angles (10 000 by default, the most a sweep
takes), in a fresh process, against the same command of an older checkout
(``--before PATH``, ``PYTHONPATH=PATH``) if given, as CPU seconds of the child
(user + system) and wall seconds (medians of two runs each, alternating), with
the load average.

Usage::

    .venv/bin/python benchmarks/sweep.py                 # about 5 minutes on 2 cores
    .venv/bin/python benchmarks/sweep.py --quick         # about a minute
    .venv/bin/python benchmarks/sweep.py --before /tmp/icropt-main

It prints a markdown report (and writes it to ``--out`` when given).
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import icropt  # noqa: E402
from icropt.cells import graspable_cells  # noqa: E402
from icropt.cli.sweep import CRITERIA, _values  # noqa: E402
from icropt.cspace import configuration_space  # noqa: E402
from icropt.geometry import grasp_object  # noqa: E402
from icropt.pipeline import check_options, fingertip_reach, prepare  # noqa: E402
from icropt.two_finger.optimum import optimise  # noqa: E402

#: (name, input, gripper keywords): single-ring objects, with and without the gripper.
CASES = (
    ("rectangle", "examples/rectangle.wkt", {}),
    ("star, 62 vertices", "examples/star-62.wkt", {}),
    ("comb, fingertip 0.6", "examples/comb.wkt", {"finger_radius": 0.6}),
    ("wrench, opening 100", "examples/wrench.wkt", {"max_width": 100.0}),
)


def _setup(path: str, gripper: dict):
    obj = grasp_object((ROOT / path).read_text())
    first = check_options(20.0, **gripper)
    reach = fingertip_reach(obj, first.finger_radius) if first.finger_radius else None
    return obj, reach, prepare(obj, first, reach=reach)


def sweep_loop(obj, reach, prep, angles, gripper) -> None:
    args = argparse.Namespace(mode="both", certify=False, top=None)
    for a in angles:
        _values(prep, reach, float(a), args, gripper)


def solves_loop(obj, reach, prep, angles, gripper) -> None:
    solver_obj = prep.solver_obj
    width = gripper.get("max_width")
    for a in angles:
        alpha = float(np.deg2rad(a))
        for pair in solver_obj.ring_pairs():
            sp = configuration_space(
                graspable_cells(solver_obj, pair, alpha, "both", max_width=width)
            )
            for c in CRITERIA:
                optimise(sp, c)


def before_loop(obj, reach, prep, angles, gripper) -> None:
    for a in angles:
        for c in CRITERIA:
            icropt.optimal_icr(obj, float(a), criterion=c, certify=False, **gripper)


def measure(case, n_angles: int, rounds: int) -> dict:
    name, path, gripper = case
    obj, reach, prep = _setup(path, gripper)
    angles = np.linspace(5.0, 45.0, n_angles)
    loops = {"sweep": sweep_loop, "solves": solves_loop, "before": before_loop}
    for f in loops.values():  # warm-up: imports, first-call costs
        f(obj, reach, prep, angles[:2], gripper)
    cpu: dict[str, list[float]] = {k: [] for k in loops}
    for _ in range(rounds):
        for key, f in loops.items():
            t0 = time.process_time()
            f(obj, reach, prep, angles, gripper)
            cpu[key].append(time.process_time() - t0)
    med = {k: statistics.median(v) for k, v in cpu.items()}
    return {"name": name, "angles": n_angles, **med}


def command(pythonpath: str | None, n_angles: int) -> dict:
    """``icropt sweep`` of the rectangle in a fresh process: CPU and wall seconds."""
    step = 80.0 / n_angles
    argv = [
        sys.executable, "-m", "icropt", "sweep", str(ROOT / "examples/rectangle.wkt"),
        "--half-angle", f"5:{5 + step * (n_angles - 1):.12g}:{step:.12g}",
        "--format", "csv", "--quiet",
    ]  # fmt: skip
    env = dict(os.environ)
    if pythonpath:
        env["PYTHONPATH"] = pythonpath
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(argv, env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise SystemExit(f"icropt sweep failed: {proc.stderr.strip()}")
    rows = proc.stdout.count("\n") - 1
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"cpu": cpu, "wall": wall, "rows": rows}


def report(results: list[dict], commands: dict, n_angles: int) -> str:
    load = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    lines = [
        "| case | half-angles | sweep (s) | solves (s) | before (s) | sweep / solves "
        "| before / sweep |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for r in results:
        lines.append(
            f"| {r['name']} | {r['angles']} | {r['sweep']:.2f} | {r['solves']:.2f} "
            f"| {r['before']:.2f} | {r['sweep'] / r['solves']:.2f} "
            f"| {r['before'] / r['sweep']:.2f} |"
        )
    lines += ["", f"`icropt sweep` of the 2 x 1 rectangle over {n_angles} half-angles:", ""]
    lines += ["| code | rows | CPU (s) | wall (s) |", "| --- | ---: | ---: | ---: |"]
    for key, c in commands.items():
        lines.append(f"| {key} | {c['rows']:.0f} | {c['cpu']:.1f} | {c['wall']:.1f} |")
    if "before" in commands:
        ratio = commands["before"]["cpu"] / commands["now"]["cpu"]
        lines += ["", f"CPU before / now: {ratio:.2f}."]
    lines += ["", f"CPU seconds, medians of rounds; load average at the end: {load} (2 cores)."]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer angles and rounds")
    parser.add_argument("--angles", type=int, default=None, help="half-angles of the command")
    parser.add_argument("--before", default=None, help="an older checkout to compare with")
    parser.add_argument("--out", default=None, help="also write the report to this file")
    args = parser.parse_args()
    n_loop, rounds = (40, 3) if args.quick else (200, 5)
    n_cmd = args.angles or (1000 if args.quick else 10_000)
    results = [measure(case, n_loop, rounds) for case in CASES]
    # the commands alternate, so that the load's drifts fall on both
    runs: dict[str, list[dict]] = {"now": []}
    if args.before:
        runs["before"] = []
    for _ in range(1 if args.quick else 2):
        for key in runs:
            runs[key].append(command(args.before if key == "before" else None, n_cmd))
    commands = {
        key: {k: statistics.median(r[k] for r in rs) for k in ("cpu", "wall", "rows")}
        for key, rs in runs.items()
    }
    text = report(results, commands, n_cmd)
    print(text)
    if args.out:
        Path(args.out).write_text(text)


if __name__ == "__main__":
    main()
