"""Record the optimum of every benchmark case, and compare two records.

A change to the optimiser's search must not change any answer. This script
solves every case of the benchmark's families (``benchmarks/families.py``:
sizes, half-angles 10, 20 and 30 degrees, both criteria, the benchmark's
seeds) with ``certify=False`` and writes the values to a JSON file; ``compare``
checks two such files against each other, case by case.

Each shape runs in a fresh interpreter limited to ``--mem-gib`` of address
space and ``--timeout`` seconds per case (a MemoryError, a crash or a timeout
is recorded as such). ``--before PATH`` solves with an older checkout of
icropt (``PYTHONPATH=PATH``); ``--set MODULE.NAME=VALUE`` sets an integer or
boolean constant of ``icropt.MODULE`` in the child first (say
``two_finger.trims.PRUNE_TRIMS=0``: the search without its pruning of trims, for cases
the old code cannot finish).

Usage::

    .venv/bin/python benchmarks/values.py record before.json --before build/icropt-before
    .venv/bin/python benchmarks/values.py record after.json
    .venv/bin/python benchmarks/values.py compare before.json after.json

``from-bench RESULTS OUT`` takes the values of a benchmark run's JSON
(``benchmarks/run.py --json``) instead of solving again.

``compare`` prints every case whose values differ by more than ``--rtol``
(relative, 1e-9 by default), every case only one side solved, and exits with
status 1 when there is any difference.
"""

from __future__ import annotations

import argparse
import json
import os
import select
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import families  # noqa: E402

ANGLES = (10.0, 20.0, 30.0)
CRITERIA = ("area", "square")
RTOL = 1e-9

_CHILD = r"""
import json, resource, sys, time
spec = json.load(open(sys.argv[1]))
resource.setrlimit(resource.RLIMIT_AS, (spec["rlimit_as"],) * 2)
import importlib
import icropt
from shapely import wkb
for name, value in spec["set"].items():
    module, attr = name.rsplit(".", 1)
    mod = importlib.import_module("icropt." + module)
    setattr(mod, attr, type(getattr(mod, attr))(int(value)))
g = wkb.loads(open(spec["geometry"], "rb").read())
print(json.dumps({"icropt": icropt.__file__}), flush=True)
for angle, crit in spec["cases"]:
    t0 = time.perf_counter()
    try:
        r = icropt.optimal_icr(g, angle, criterion=crit, certify=False)
        out = {"value": float(r.value), "seconds": time.perf_counter() - t0}
    except Exception as exc:
        out = {"error": type(exc).__name__ + ": " + str(exc)[:200]}
    print(json.dumps({"angle": angle, "criterion": crit, **out}), flush=True)
"""


def _cases(args) -> list[tuple[str, int, int]]:
    out = []
    for name in args.families or list(families.FAMILIES):
        fam = families.family(name)
        seeds = args.seeds if fam.seeded else [0]
        for size in fam.sizes:
            if args.sizes and size not in args.sizes:
                continue
            out += [(name, size, seed) for seed in seeds]
    return out


def _run_shape(path: Path, cases, args) -> list[dict]:
    """Solve ``cases`` on the shape at ``path`` in one child; one result per case."""
    spec = {
        "geometry": str(path),
        "cases": cases,
        "rlimit_as": int(args.mem_gib * 1024**3),
        "set": dict(kv.split("=", 1) for kv in args.set),
    }
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as fh:
        json.dump(spec, fh)
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    if args.before:
        env["PYTHONPATH"] = str(Path(args.before).resolve())
    proc = subprocess.Popen(
        [sys.executable, "-c", _CHILD, fh.name], stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL, env=env, cwd=str(path.parent),
    )  # fmt: skip
    got: list[dict] = []
    buf = b""
    deadline = time.monotonic() + args.timeout + 30.0  # the imports first
    while len(got) < len(cases):
        left = deadline - time.monotonic()
        if left <= 0 or not select.select([proc.stdout], [], [], left)[0]:
            proc.kill()
            got.append({"error": f"timeout: no result within {args.timeout:g} s"})
            break
        chunk = os.read(proc.stdout.fileno(), 1 << 16)
        if not chunk:
            got.append({"error": f"crashed: exit status {proc.wait()}"})
            break
        buf += chunk
        while b"\n" in buf:
            line, buf = buf.split(b"\n", 1)
            msg = json.loads(line)
            if "icropt" in msg:  # which icropt the child imported
                args.imported = msg["icropt"]
            else:
                got.append(msg)
            deadline = time.monotonic() + args.timeout
    proc.wait()
    proc.stdout.close()
    os.unlink(fh.name)
    # a case that ended its child skips the rest of that child's cases: run them again
    if len(got) < len(cases):
        got += _run_shape(path, cases[len(got) :], args)
    return got


def record(args) -> int:
    from shapely import wkb  # noqa: F401  (the children read WKB)

    out = {"meta": {"before": args.before, "set": args.set, "started": time.ctime()}, "cases": {}}
    target = Path(args.out)
    if target.is_file() and args.resume:
        out = json.loads(target.read_text())
    cases = [(a, c) for a in args.angles for c in CRITERIA]
    with tempfile.TemporaryDirectory(prefix="icropt-values-") as tmp:
        for name, size, seed in _cases(args):
            keys = [f"{name}/{size}/{seed}/{a:g}/{c}" for a, c in cases]
            if all(k in out["cases"] and "value" in out["cases"][k] for k in keys):
                continue
            path = Path(tmp) / "shape.wkb"
            path.write_bytes(families.make(name, size, seed).wkb)
            for key, res in zip(keys, _run_shape(path, cases, args), strict=True):
                out["cases"][key] = res
                what = f"{res['value']:.12g} in {res['seconds']:.3g} s" if "value" in res else res
                print(f"{key}: {what}", file=sys.stderr, flush=True)
            out["meta"]["icropt"] = getattr(args, "imported", None)
            target.write_text(json.dumps(out, indent=0))
    return 0


def from_bench(args) -> int:
    data = json.loads(Path(args.results).read_text())
    out = {"meta": {"from": args.results, "started": data["meta"].get("started")}, "cases": {}}
    for c in data["cases"]:
        p = c["jobs"].get("plain", {})
        key = f"{c['family']}/{c['size']}/{c['seed']}/{c['angle']:g}/{c['criterion']}"
        out["cases"][key] = {"value": p["value"]} if "value" in p else {"error": p.get("error")}
    Path(args.out).write_text(json.dumps(out, indent=0))
    print(f"{len(out['cases'])} cases", file=sys.stderr)
    return 0


def compare(args) -> int:
    a = json.loads(Path(args.a).read_text())["cases"]
    b = json.loads(Path(args.b).read_text())["cases"]
    bad = same = 0
    worst = 0.0
    for key in sorted(set(a) | set(b)):
        va, vb = a.get(key, {}).get("value"), b.get(key, {}).get("value")
        if va is None or vb is None:
            if va is not None or vb is not None:
                ea, eb = a.get(key, {}).get("error", "-"), b.get(key, {}).get("error", "-")
                print(f"{key}: only one side solved ({va if va is not None else ea} / "
                      f"{vb if vb is not None else eb})")  # fmt: skip
                bad += 1
            continue
        rel = abs(va - vb) / max(abs(va), abs(vb), 1e-300)
        worst = max(worst, rel)
        if rel > args.rtol:
            print(f"{key}: {va!r} / {vb!r} (relative difference {rel:.3g})")
            bad += 1
        else:
            same += 1
    print(f"{same} cases agree within {args.rtol:g} (largest difference {worst:.3g}); {bad} differ")
    return 1 if bad else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    sub = ap.add_subparsers(dest="command", required=True)
    rec = sub.add_parser("record", help="solve every case, write the values")
    rec.add_argument("out")
    rec.add_argument("--before", metavar="PATH", help="directory holding an older icropt/")
    rec.add_argument("--families", nargs="+", metavar="NAME")
    rec.add_argument("--sizes", nargs="+", type=int, metavar="N")
    rec.add_argument("--angles", nargs="+", type=float, default=list(ANGLES))
    rec.add_argument("--seeds", nargs="+", type=int, default=[1])
    rec.add_argument("--timeout", type=float, default=150.0, help="seconds per case")
    rec.add_argument("--mem-gib", type=float, default=8.0, help="RLIMIT_AS of each child")
    rec.add_argument("--set", nargs="+", default=[], metavar="MODULE.NAME=VALUE")
    rec.add_argument("--resume", action="store_true", help="keep the cases already in OUT")
    fb = sub.add_parser("from-bench", help="the values of a benchmark run's JSON")
    fb.add_argument("results")
    fb.add_argument("out")
    cmp_ = sub.add_parser("compare", help="compare two records")
    cmp_.add_argument("a")
    cmp_.add_argument("b")
    cmp_.add_argument("--rtol", type=float, default=RTOL)
    args = ap.parse_args(argv)
    return {"record": record, "from-bench": from_bench, "compare": compare}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
