"""Generate the transcripts and pictures of ``docs/gripper.md``.

``docs/gallery.py`` runs it (``make docs``); it also runs on its own from anywhere::

    .venv/bin/python docs/gripper_pages.py

Every command is a real run of the command line, in this process, from the
repository root; its output goes to ``docs/snippets/gripper-*.txt`` (with the
wall-clock times shown as ``…``) and its pictures, drawn by ``icropt solve
--plot`` itself, to ``docs/img/cli_gripper_*.png``. Every result shown is
checked here: its contact pairs by both force-closure tests, their distances
against ``--max-width``, and a disc fingertip at each sampled contact against
the object's edges. The same code and packages write the same bytes.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import sys
from pathlib import Path

import numpy as np

DOCS = Path(__file__).resolve().parent
if str(DOCS) not in sys.path:
    sys.path.insert(0, str(DOCS))

import gallery  # noqa: E402  (the gallery's command-line and picture helpers)

import icropt  # noqa: E402
from icropt.force_closure import geometric_force_closure, wrench_force_closure  # noqa: E402

COMB = "examples/comb.wkt"
WRENCH = "examples/wrench.wkt"
#: The comb's slots are 10 wide: a fingertip of radius 6 does not fit, one of 4 does.
COMB_RADIUS = "6"
#: The wrench is 411 long end to end; its handle is 40 wide.
WRENCH_OPENING = "100"
#: Sites of the wrench at least this far apart along the boundary: a 40 mm finger
#: pad, about 4 % of the outline's 1033 mm.
WRENCH_SEPARATION = "40"
#: Relative slack of the separation check (the regions' ends are floating point).
SEPARATION_RTOL = 1e-9


def check(res) -> None:
    """What a picture or transcript shows is what the options promise."""
    if not res.found:
        return
    alpha = np.deg2rad(res.half_angle_deg)
    obj = icropt.grasp_object(res.geometry)
    samples = []
    for reg in res.regions:
        ring = obj.rings[reg.ring]
        s = reg.start + reg.length * (np.arange(9) + 0.5) / 9
        p, n = ring.point_at(np.mod(s, ring.length))
        samples.append((obj.to_input(p), n))
    (p1, n1), (p2, n2) = samples
    P1, P2 = np.repeat(p1, len(p2), axis=0), np.tile(p2, (len(p1), 1))
    N1, N2 = np.repeat(n1, len(n2), axis=0), np.tile(n2, (len(n1), 1))
    if not (
        wrench_force_closure(P1, N1, P2, N2, alpha).all()
        and (geometric_force_closure(P1, N1, P2, N2, alpha) != 0).all()
    ):
        raise SystemExit(f"gripper docs: a region pair is not force closure: {res.regions}")
    if res.max_width is not None:
        a, b = (np.asarray(r.points) for r in res.regions)
        d = a[:, None, :] - b[None, :, :]
        if np.hypot(d[..., 0], d[..., 1]).max() > res.max_width:
            raise SystemExit("gripper docs: contacts farther apart than --max-width")
    if res.finger_radius:
        edges = np.concatenate(
            [
                np.stack([r, np.roll(r, -1, axis=0)], axis=1)
                for r in (np.asarray(ring.coords)[:-1] for ring in _rings(res.geometry))
            ]
        )
        for p, n in samples:
            centres = p - res.finger_radius * n
            a, b = edges[None, :, 0], edges[None, :, 1]
            t = np.einsum("kmd,kmd->km", centres[:, None] - a, b - a)
            t = np.clip(t / np.einsum("kmd,kmd->km", b - a, b - a), 0.0, 1.0)
            dist = np.hypot(*(centres[:, None] - (a + t[..., None] * (b - a))).transpose(2, 0, 1))
            if dist.min() < res.finger_radius * (1 - 1e-9):
                raise SystemExit("gripper docs: a fingertip at a contact enters the object")


def check_separation(results, d: float) -> None:
    """Every contact of each site at least ``d`` along its ring from the sites before it."""
    for k, res in enumerate(results):
        lengths = {int(r["ring"]): float(r["length"]) for r in res.rings}
        for reg in res.regions:
            u = reg.start + reg.length * np.linspace(0.0, 1.0, 41)
            for old in (r for s in results[:k] for r in s.regions if r.ring == reg.ring):
                v = old.start + old.length * np.linspace(0.0, 1.0, 41)
                gap = np.abs(np.mod(u[:, None] - v[None, :], lengths[reg.ring]))
                gap = np.minimum(gap, lengths[reg.ring] - gap).min()
                if gap < d * (1 - SEPARATION_RTOL):
                    raise SystemExit(f"gripper docs: site {k + 1} only {gap:g} < {d:g} apart")


def separated_shot() -> None:
    """``--top 3 --separation`` on the wrench: its transcript, picture and check."""
    args = [
        "solve", WRENCH, "--max-width", WRENCH_OPENING, "--top", "3",
        "--separation", WRENCH_SEPARATION, "--no-certify",
    ]  # fmt: skip
    shot("wrench-separated", args)
    check_separation(solve_checked(args), float(WRENCH_SEPARATION))


def _rings(geometry):
    polys = list(getattr(geometry, "geoms", [geometry]))
    return [ring for p in polys for ring in (p.exterior, *p.interiors)]


def solve_checked(args: list[str]):
    """The results ``icropt solve ARGS`` printed, read back from its JSON, and checked."""
    rc, out, err = gallery.run_cli([*args, "--format", "json"])
    if rc != 0:
        raise SystemExit(f"icropt {' '.join(args)}: exit status {rc}\n{err}")
    doc = json.loads(out)
    results = [icropt.ICR.from_dict(r) for r in doc.get("results", [doc])]
    for res in results:
        check(res)
    return results


def shot(name: str, args: list[str]) -> None:
    """A transcript of ``icropt ARGS`` with ``--plot`` into ``docs/img/cli_gripper_NAME.png``."""
    png = f"docs/img/cli_gripper_{name}.png"
    gallery.transcript(f"gripper-{name}.txt", [*args, "--plot", png])
    path = gallery.ROOT / png
    gallery.write_png(path.read_bytes(), path)
    solve_checked([a for a in args if a != "--plot"])


def api_example() -> None:
    """The page's Python example, run here from the repository root; its output to a snippet."""
    code = (gallery.SNIPPETS / "gripper-api.py").read_text(encoding="utf-8")
    out = io.StringIO()
    old = os.getcwd()
    try:
        os.chdir(gallery.ROOT)
        with contextlib.redirect_stdout(out):
            exec(compile(code, "gripper-api.py", "exec"), {"__name__": "__docs__"})
    finally:
        os.chdir(old)
    (gallery.SNIPPETS / "gripper-api-output.txt").write_text(out.getvalue(), encoding="utf-8")


def main() -> None:
    # a part with narrow slots, and a fingertip too wide for them
    shot("comb", ["solve", COMB, "--finger-radius", COMB_RADIUS])
    gallery.transcript("gripper-comb-top-point.txt", ["solve", COMB, "--top", "3", "--no-certify"])
    shot("comb-top", ["solve", COMB, "--top", "3", "--finger-radius", COMB_RADIUS, "--no-certify"])
    gallery.transcript(
        "gripper-comb-stretch.txt",
        ["solve", COMB, "--mode", "stretch", "--finger-radius", COMB_RADIUS, "--no-certify"],
    )
    # a large part and a gripper that opens less than its length
    gallery.transcript("gripper-wrench-open.txt", ["solve", WRENCH, "--no-certify"])
    shot("wrench", ["solve", WRENCH, "--max-width", WRENCH_OPENING])
    shot(
        "wrench-top",
        ["solve", WRENCH, "--max-width", WRENCH_OPENING, "--top", "3", "--no-certify"],
    )
    separated_shot()
    gallery.transcript(
        "gripper-gspace.txt",
        ["gspace", COMB, "--rings", "0", "0", "--max-width", "40", "--finger-radius", "6"],
    )
    gallery.transcript(
        "gripper-errors.txt", ["solve", COMB, "--finger-radius", "-1"], expect=2
    )
    gallery.transcript("gripper-errors-top.txt", ["solve", COMB, "--top", "0"], expect=2)
    api_example()


if __name__ == "__main__":
    main()
    print("docs/gripper_pages.py: transcripts and pictures written")
