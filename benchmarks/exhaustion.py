"""Inputs that once exhausted time or memory: what each costs now.

Each case runs in a fresh interpreter limited to ``--mem-gib`` of address space
(``RLIMIT_AS``) and ``--timeout`` seconds, and reports its wall time, its peak
resident memory (``VmHWM``, the interpreter and imports included) and how it
ended: a value, or the error a user sees. The cases:

* a comb of 1450 teeth (``families.comb``) at 20 degrees, both criteria;
* a regular 3000-gon at 80 degrees;
* 11 000-vertex polygons (an ellipse and a random star) at 20 degrees: the
  size limit's own example;
* a plate with 20 x 20 holes at 20 degrees (401 rings);
* filleted CAD outlines of 4000 vertices (a stadium at 30 degrees, an
  L-bracket at 20 degrees: their trims once took 5.5 to 7 GiB) and a circle
  with radial noise 1e-9 of 8000 vertices at 20 degrees (once over a minute);
* ``icropt solve`` on a JSON file of 10 million vertices, on ``/dev/zero`` and
  on ``/dev/urandom`` (refused early: the input size cap and binary input).

Usage::

    .venv/bin/python benchmarks/exhaustion.py          # about two minutes

It writes a markdown table to ``--out`` (default
``docs/snippets/exhaustion.md``, included by ``docs/performance.md``).
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

#: Solve cases: (label, family, n, half-angle, criterion).
SOLVES = [
    ("comb, 1450 teeth", "comb", 4 + 4 * 1450, 20.0, "area"),
    ("comb, 1450 teeth", "comb", 4 + 4 * 1450, 20.0, "square"),
    ("regular 3000-gon", "circle", 3000, 80.0, "area"),
    ("ellipse 2:1, 11 000 vertices", "ellipse-2", 11_000, 20.0, "area"),
    ("random star, 11 000 vertices", "star", 11_000, 20.0, "area"),
    ("plate with 20 x 20 holes", "plate", 4 + 4 * 400, 20.0, "area"),
    ("stadium, 4000 vertices", "stadium", 4000, 30.0, "area"),
    ("filleted L-bracket, 4000 vertices", "lbracket", 4000, 20.0, "area"),
    ("circle, radial noise 1e-9, 8000 vertices", "circle-jit1e-9", 8000, 20.0, "area"),
]

_SOLVE = """
import json, sys, time
sys.path.insert(0, {here!r})
import families, icropt
from _child import peak_kib
g = families.make({family!r}, {n}, 1)
t = time.perf_counter()
try:
    r = icropt.optimal_icr(g, {angle}, criterion={criterion!r}, certify=False)
    out = {{"value": r.value, "pieces": int(r.stats.get("n_explicit_pieces", -1))}}
except icropt.errors.ICRError as e:
    out = {{"error": type(e).__name__ + ": " + str(e)}}
except MemoryError:
    out = {{"error": "MemoryError"}}
out["seconds"] = time.perf_counter() - t
out["vertices"] = families._vertex_count(g)
out["peak_kib"] = peak_kib()
print(json.dumps(out))
"""


def _limits(mem_gib: float):
    def apply():
        lim = int(mem_gib * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (lim, lim))

    return apply


def _run(argv, mem_gib: float, timeout: float, stdin=None, cwd=ROOT) -> dict:
    t = time.perf_counter()
    try:
        proc = subprocess.run(
            argv,
            stdin=stdin,
            capture_output=True,
            text=True,
            timeout=timeout,
            preexec_fn=_limits(mem_gib),
            cwd=cwd,
        )
    except subprocess.TimeoutExpired:
        return {"error": f"timeout after {timeout:g} s", "wall": time.perf_counter() - t}
    return {"proc": proc, "wall": time.perf_counter() - t}


def solve_case(family: str, n: int, angle: float, criterion: str, args) -> dict:
    code = _SOLVE.format(here=str(HERE), family=family, n=n, angle=angle, criterion=criterion)
    res = _run([sys.executable, "-c", code], args.mem_gib, args.timeout)
    if "proc" not in res:
        return res
    proc = res["proc"]
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["?"])[-1]
        return {"error": f"exit {proc.returncode}: {tail}", "wall": res["wall"]}
    return {**json.loads(proc.stdout.strip().splitlines()[-1]), "wall": res["wall"]}


def cli_case(path: str, args, cwd=ROOT) -> dict:
    """``icropt solve PATH --no-certify`` with its wall time, peak memory and stderr."""
    code = (
        "import sys, runpy\n"
        f"sys.path.append({str(HERE)!r})\n"
        "from _child import peak_kib\n"
        "sys.argv = ['icropt', 'solve', sys.argv[1], '--no-certify']\n"
        "try:\n"
        "    runpy.run_module('icropt', run_name='__main__')\n"
        "finally:\n"
        "    sys.stderr.write(f'\\nPEAK {peak_kib()}\\n')\n"
    )
    res = _run([sys.executable, "-c", code, path], args.mem_gib, args.timeout, cwd=cwd)
    if "proc" not in res:
        return res
    proc = res["proc"]
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    peak = next((int(x.split()[1]) for x in lines if x.startswith("PEAK ")), None)
    shown = [x for x in lines if not x.startswith("PEAK ")]
    return {
        "exit": proc.returncode,
        "message": shown[-1] if shown else "",
        "seconds": res["wall"],
        "wall": res["wall"],
        "peak_kib": peak,
    }


def _mib(kib) -> str:
    return "-" if kib is None else f"{kib / 1024:.0f} MiB"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("--out", default=str(ROOT / "docs" / "snippets" / "exhaustion.md"))
    ap.add_argument("--mem-gib", type=float, default=8.0)
    ap.add_argument("--timeout", type=float, default=300.0)
    args = ap.parse_args(argv)

    rows = []
    for label, family, n, angle, criterion in SOLVES:
        r = solve_case(family, n, angle, criterion, args)
        outcome = f"value {r['value']:.6g}" if "value" in r else r["error"]
        verts = r.get("vertices", n)
        rows.append(
            [f"{label} ({verts} vertices)", f"{angle:g} deg, {criterion}",
             f"{r.get('seconds', r['wall']):.2f} s", _mib(r.get("peak_kib")), outcome]
        )  # fmt: skip
        print(" | ".join(rows[-1]), file=sys.stderr, flush=True)

    with tempfile.TemporaryDirectory() as tmp:
        big = Path(tmp) / "ten-million.json"
        with big.open("w") as fh:
            fh.write('{"type": "Polygon", "coordinates": [[')
            fh.write(", ".join(f"[{i}, {i % 7}]" for i in range(10_000_000)))
            fh.write("]]}")
        size = big.stat().st_size
        for label, path in (
            (f"JSON of 10 million vertices ({size / 2**20:.0f} MiB)", big.name),
            ("/dev/zero", "/dev/zero"),
            ("/dev/urandom", "/dev/urandom"),
        ):
            r = cli_case(path, args, cwd=tmp)
            outcome = r.get("message") or r.get("error", "")
            if "exit" in r:
                outcome = f"exit {r['exit']}: `{outcome}`"
            rows.append(
                [f"`icropt solve` on {label}", "", f"{r['seconds']:.2f} s",
                 _mib(r.get("peak_kib")), outcome]
            )  # fmt: skip
            print(" | ".join(rows[-1]), file=sys.stderr, flush=True)

    load = os.getloadavg()[0]
    head = (
        f"Measured by `benchmarks/exhaustion.py` on {datetime.date.today()}: "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}; load average {load:.1f} at the end. Each case in a fresh "
        f"process limited to {args.mem_gib:g} GiB of address space; peak memory is the "
        "process's resident high-water mark, interpreter and imports included; time is the "
        "solve's own for the solves, the whole command's (start-up included) for `icropt solve`.\n"
    )
    table = [
        "| input | problem | time | peak memory | outcome |",
        "| --- | --- | ---: | ---: | --- |",
    ]
    table += ["| " + " | ".join(r) + " |" for r in rows]
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(head + "\n" + "\n".join(table) + "\n", encoding="utf-8")
    print(f"wrote {out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
