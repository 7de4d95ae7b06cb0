"""Benchmark of the image reader on photo-like masks, and of what the input path refuses.

Three parts, printed as markdown (``--json PATH`` writes the figures too):

* **accuracy**: rotated 80 x 40 mm plates with a 10 mm bore
  (``tests/support_images.py``: anti-aliased, blurred, noisy, unevenly lit) at
  several angles, pixel sizes and seeds, read with the defaults and solved at
  20 degrees; the value's error against the true polygon's, whether the
  fingers are on the same faces, and the targets: within 1 % where the
  contact faces span 100 pixels or more, else within a pixel at each end of
  both regions. The same for the issue's edge-speck plate, and for the plate
  read as a 0/1 mask the old way (threshold, trace, no simplification);
* **refusals**: how fast a checkerboard, an image over the pixel limit, a
  link to ``/dev/zero``, a pipe of more than 256 MiB and bad JSON are
  refused, each in a fresh interpreter (``--timeout`` seconds at most);
* **memory**: peak RSS (``VmHWM``) of reading a photo-like image at the pixel
  limit, less the floor (the same child reading a small image), and its time
  as a ratio to the floor's.

``--before PATH`` runs the refusals and the memory case also with an older
checkout of icropt (``PYTHONPATH=PATH``), right after the current one.

Usage::

    .venv/bin/python benchmarks/masks.py                 # about a minute
    .venv/bin/python benchmarks/masks.py --quick         # a few seconds
    .venv/bin/python benchmarks/masks.py --before /tmp/icropt-before --json masks.json
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from support_images import (  # noqa: E402
    faces,
    photo,
    rotated_plate,
    speck_plate,
    write_photo,
)

import icropt  # noqa: E402
from icropt.readers.image import MAX_IMAGE_PIXELS, level_of, outline_of_mask  # noqa: E402
from icropt.readers.validate import validate  # noqa: E402

#: Angles (degrees), pixel sizes (mm) and seeds of the accuracy grid.
ANGLES = (0, 5, 12, 30, 45, 60, 85)
PIXEL_SIZES = (0.1, 0.2, 0.3, 0.4, 0.5)
SEEDS = (1, 2)
#: Renderings: name -> photo() keywords.
RENDERINGS = {
    "default (blur 0.5 px, noise 2 %, lighting 10 %)": {},
    "even lighting": {"lighting": 0.0},
    "blur 1 px": {"blur_px": 1.0},
    "noise 5 %, lighting 20 %": {"noise": 0.05, "lighting": 0.2},
}
#: The short (contact) faces of the plate, in mm.
FACE_MM = 40.0
#: Targets: 1 % where the faces span this many pixels, else a pixel at each end.
TARGET_RTOL, TARGET_FACE_PX, CORNER_PX = 0.01, 100, 1.0


def solve(geom) -> icropt.ICR:
    return icropt.optimal_icr(geom, 20, certify=False)


def read(path: Path, pixel_size: float):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", icropt.InputWarning)
        return icropt.readers.read_outline(path, pixel_size=pixel_size).geometry


def old_way(image: np.ndarray, pixel_size: float):
    """The reader before: threshold at one half, trace the 0/1 mask, merge runs only."""
    mask = image / 255.0 > level_of(0.5, 255)
    raw = outline_of_mask(mask, pixel_size=pixel_size, simplify_px=0, min_feature_px=0)
    return validate(raw.parts, raw.multi)


def accuracy(quick: bool, work: Path) -> dict:
    angles = (12, 85) if quick else ANGLES
    sizes = (0.2, 0.5) if quick else PIXEL_SIZES
    out = {}
    for name, kw in RENDERINGS.items():
        if quick and kw:
            continue
        rows = []
        for size in sizes:
            errors, same = [], 0
            for angle in angles:
                poly = rotated_plate(angle)
                true = solve(poly)
                for seed in SEEDS:
                    path = write_photo(work / "plate.png", photo(poly, size, seed=seed, **kw))
                    res = solve(read(path, size))
                    errors.append(res.value / true.value - 1)
                    same += faces(res, poly) == faces(true, poly)
            face_px = FACE_MM / size
            bound = (
                TARGET_RTOL
                if face_px >= TARGET_FACE_PX
                else 2 * CORNER_PX * size / np.sqrt(true.value)
            )
            worst = float(max(errors, key=abs))
            rows.append(
                {
                    "pixel_size": size,
                    "face_px": face_px,
                    "cases": len(errors),
                    "worst": worst,
                    "median_abs": float(np.median(np.abs(errors))),
                    "same_faces": same,
                    "bound": bound,
                    "pass": bool(abs(worst) <= bound),
                }
            )
        out[name] = rows
    poly = rotated_plate(12)
    true = solve(poly).value
    image = photo(poly, 0.2, seed=1)
    path = write_photo(work / "plate.png", image)
    out["issue_plate"] = {
        "true": true,
        "default": solve(read(path, 0.2)).value,
        "old_way": solve(old_way(image, 0.2)).value,
    }
    poly, speck = speck_plate()
    clean = write_photo(work / "clean.png", photo(poly, 0.2, seed=1))
    dirty_image = photo(poly, 0.2, seed=1, specks=(speck,))
    dirty = write_photo(work / "dirty.png", dirty_image)
    out["speck_plate"] = {
        "true": solve(poly).value,
        "clean": solve(read(clean, 0.2)).value,
        "speck": solve(read(dirty, 0.2)).value,
        "speck_old_way": solve(old_way(dirty_image, 0.2)).value,
    }
    return out


# ---------------------------------------------------------------- children

CHILD = r"""
import json, os, sys, time, warnings
t0 = time.perf_counter()
from icropt.readers import read_outline
t1 = time.perf_counter()
spec, options = sys.argv[1], json.loads(sys.argv[2])
warnings.simplefilter("ignore")
try:
    out = read_outline(spec, max_vertices=None, **options)
    result = out.note or "read"
except Exception as e:
    result = f"{type(e).__name__}: {e}"
t2 = time.perf_counter()
hwm = 0
with open("/proc/self/status") as fh:
    for line in fh:
        if line.startswith("VmHWM:"):
            hwm = int(line.split()[1])
print(json.dumps({"seconds": t2 - t1, "import": t1 - t0, "kib": hwm, "result": result[:160]}))
"""


def child(spec: str, options: dict, timeout: float, before: str | None = None, stdin=None):
    env = dict(os.environ)
    env["PYTHONPATH"] = before if before else str(ROOT)
    t = time.perf_counter()
    try:
        p = subprocess.run(
            [sys.executable, "-c", CHILD, spec, json.dumps(options)],
            capture_output=True,
            text=True,
            timeout=timeout,
            env=env,
            stdin=stdin,
            cwd=tempfile.gettempdir(),  # not the checkout: -c would import icropt from there
        )
    except subprocess.TimeoutExpired:
        return {"seconds": None, "result": f"still running after {timeout:g} s", "kib": None}
    wall = time.perf_counter() - t
    if p.returncode != 0 or not p.stdout.strip():
        return {"seconds": wall, "result": f"exit {p.returncode}: {p.stderr[-200:]}", "kib": None}
    return json.loads(p.stdout.strip().splitlines()[-1])


def big_photo(path: Path, side: int) -> None:
    """A photo-like plate of ``side`` x ``side`` pixels (anti-aliased, a bore, noise)."""
    from PIL import Image

    yy, xx = np.mgrid[:side, :side].astype(np.float32)
    c, s = np.cos(np.radians(12)), np.sin(np.radians(12))
    u = (xx - side / 2) * c + (yy - side / 2) * s
    v = -(xx - side / 2) * s + (yy - side / 2) * c
    del xx, yy
    inside = np.minimum(0.34 * side - np.abs(u), 0.17 * side - np.abs(v))
    del u, v
    yy, xx = np.mgrid[:side, :side].astype(np.float32)
    inside = np.minimum(inside, np.hypot(xx - side / 2, yy - side / 2) - 0.04 * side)
    del xx, yy
    grey = np.clip(0.5 + inside, 0, 1) * 0.76 + 0.12
    del inside
    grey += np.random.default_rng(0).normal(0, 0.02, grey.shape).astype(np.float32)
    Image.fromarray(np.clip(grey * 255, 0, 255).astype(np.uint8)).save(path)


def refusals(work: Path, timeout: float, before: str | None, quick: bool) -> list[dict]:
    from support_images import checkerboard

    write_photo(work / "board1.png", checkerboard(1000, 1))
    write_photo(work / "board4.png", checkerboard(1000, 4))
    from PIL import Image

    side = int(np.sqrt(MAX_IMAGE_PIXELS)) + 1
    Image.new("L", (side, side)).save(work / "huge.png")
    if not (work / "zero.json").exists():
        os.symlink("/dev/zero", work / "zero.json")
    (work / "dup.json").write_text('{"exterior": [[0, 0], [1, 0], [1, 1]], "exterior": []}')
    (work / "int.json").write_text("[[0, 0], [1, 0], [" + "1" * 4300 + ", 1]]")
    (work / "small.png").write_bytes((work / "board4.png").read_bytes())
    cases = [
        ("1000 x 1000 checkerboard of 1 px squares (2 KB)", str(work / "board1.png"), {}),
        ("the same, min_feature_px=0", str(work / "board1.png"), {"min_feature_px": 0}),
        ("1000 x 1000 checkerboard of 4 px squares", str(work / "board4.png"), {}),
        (f"{side} x {side} image (over MAX_IMAGE_PIXELS)", str(work / "huge.png"), {}),
        ("a .json link to /dev/zero", str(work / "zero.json"), {}),
        ("a duplicate JSON key", str(work / "dup.json"), {}),
        ("a 4300-digit integer", str(work / "int.json"), {}),
    ]
    out = []
    for name, spec, options in cases:
        row = {"case": name, "now": child(spec, options, timeout)}
        if before:
            row["before"] = child(spec, options, timeout, before)
        out.append(row)
    if not quick:
        big = work / "pipe.json"
        with open(big, "wb") as fh:
            chunk = b"[[0, 0], " * (2**20 // 9)
            while fh.tell() < 300 * 2**20:
                fh.write(chunk)
        for name, source in (("standard input of /dev/zero", "/dev/zero"), ("a 300 MB pipe", big)):
            with open(source, "rb") as fh:
                feeder = subprocess.Popen(["cat"], stdin=fh, stdout=subprocess.PIPE)
                row = {"case": name, "now": child("-", {}, timeout, stdin=feeder.stdout)}
                feeder.kill()
                feeder.wait()
            out.append(row)
        big.unlink()
    return out


def memory(work: Path, timeout: float, before: str | None) -> dict:
    side = int(np.sqrt(MAX_IMAGE_PIXELS))
    big_photo(work / "cap.png", side)
    write_photo(work / "floor.png", photo(rotated_plate(12), 0.5, seed=1))
    out = {"side": side}
    for who, path in (("now", None), ("before", before)):
        if who == "before" and not before:
            continue
        floor = child(str(work / "floor.png"), {}, timeout, path)
        cap = child(str(work / "cap.png"), {}, timeout, path)
        out[who] = {"floor": floor, "cap": cap}
    return out


# ---------------------------------------------------------------- report


def _pct(x: float) -> str:
    return f"{100 * x:+.2f} %"


def report(acc: dict | None, refused: list, mem: dict | None, load: tuple) -> str:
    lines = [f"load average at the start: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}", ""]
    if acc:
        for name in RENDERINGS:
            if name not in acc:
                continue
            lines += [
                f"**{name}**",
                "",
                "| mm per px | face px | cases | worst error | median abs | same faces | "
                "target | pass |",
                "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |",
            ]
            for r in acc[name]:
                lines.append(
                    f"| {r['pixel_size']:g} | {r['face_px']:.0f} | {r['cases']} | "
                    f"{_pct(r['worst'])} | {100 * r['median_abs']:.2f} % | "
                    f"{r['same_faces']}/{r['cases']} | {100 * r['bound']:.1f} % | "
                    f"{'yes' if r['pass'] else 'NO'} |"
                )
            lines.append("")
        p, s = acc["issue_plate"], acc["speck_plate"]
        lines += [
            f"issue's plate (12 deg, 0.2 mm/px): true {p['true']:.2f}, read {p['default']:.2f} "
            f"({_pct(p['default'] / p['true'] - 1)}), as a 0/1 mask the old way "
            f"{p['old_way']:.2f}",
            f"edge-speck plate: true {s['true']:.2f}, clean {s['clean']:.2f}, with the speck "
            f"{s['speck']:.2f} ({_pct(s['speck'] / s['clean'] - 1)} of clean), the old way "
            f"{s['speck_old_way']:.2f}",
            "",
        ]
    if refused:
        lines += ["| input | seconds | result |", "| --- | ---: | --- |"]
        for r in refused:
            for who in ("now", "before"):
                if who in r:
                    x = r[who]
                    secs = "-" if x["seconds"] is None else f"{x['seconds']:.2f}"
                    tag = "" if who == "now" else " (before)"
                    lines.append(f"| {r['case']}{tag} | {secs} | {x['result']} |")
        lines.append("")
    if mem:
        for who in ("now", "before"):
            if who in mem:
                f, c = mem[who]["floor"], mem[who]["cap"]
                if c["kib"] and f["kib"]:
                    lines.append(
                        f"pixel limit ({mem['side']} x {mem['side']}), {who}: peak RSS "
                        f"{c['kib'] / 1024:.0f} MiB ({(c['kib'] - f['kib']) / 1024:.0f} MiB over "
                        f"the floor of {f['kib'] / 1024:.0f} MiB), {c['seconds']:.2f} s "
                        f"({c['seconds'] / f['seconds']:.0f}x the floor's "
                        f"{f['seconds']:.3f} s): {c['result']}"
                    )
                else:
                    lines.append(f"pixel limit, {who}: {c['result']}")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="a small grid, no pipe, no memory case")
    ap.add_argument("--before", default=None, help="an older checkout of icropt to compare")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds per child (60)")
    ap.add_argument("--json", default=None, help="also write the figures to this file")
    ap.add_argument("--skip", nargs="*", default=(), choices=("accuracy", "refusals", "memory"))
    args = ap.parse_args(argv)
    load = os.getloadavg()
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        acc = None if "accuracy" in args.skip else accuracy(args.quick, work)
        refused = (
            [] if "refusals" in args.skip else refusals(work, args.timeout, args.before, args.quick)
        )
        mem = (
            None if args.quick or "memory" in args.skip else memory(work, args.timeout, args.before)
        )
    print(report(acc, refused, mem, load))
    if args.json:
        Path(args.json).write_text(
            json.dumps({"accuracy": acc, "refusals": refused, "memory": mem, "load": load})
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
