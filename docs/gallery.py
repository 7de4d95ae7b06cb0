"""Generate the documentation's pictures, command-line transcripts and gallery page.

Run from anywhere (``make docs`` runs it before ``mkdocs build --strict``)::

    .venv/bin/python docs/gallery.py

It writes

* ``docs/img/demo.png``: the README's picture, drawn by the very command
  ``make demo`` runs (``icropt solve examples/letter-a.wkt --half-angle 20
  --plot ...``);
* ``docs/img/concept_*.png``: the figures of ``docs/concepts.md``;
* ``docs/img/gallery_*.png`` and ``docs/gallery.md``: the gallery (objects in
  the style of the paper's Fig. 5 and 6, both criteria at 20 degrees), every
  picture drawn by ``icropt solve --plot`` itself;
* ``docs/img/cli_*.png`` and ``docs/snippets/*.txt``: real command-line runs
  that ``docs/getting-started.md``, ``docs/cli.md`` and ``docs/three-finger.md``
  include verbatim (those of ``docs/gripper.md`` by ``docs/gripper_pages.py``,
  run from here);
* ``docs/benchmarks.md``, a placeholder, only when it does not exist yet.

Every number on the pages comes from a run made here, and every region drawn is
checked on a grid of contact pairs with both force-closure tests, so the pages
cannot drift away from the code. It uses icropt's public functions and its
command line only.

The files it writes are tracked by git, so they must not change when nothing
changed: the same code and the same package versions write the same bytes.
Hence the pictures carry no dates (``icropt solve --plot`` writes none) and are
reduced to a 256-colour palette without dithering; wall-clock times, which
differ on every run, are shown as ``…`` in the transcripts and not at all on the
gallery page (see ``docs/benchmarks.md`` for timings). ``make docs`` then leaves
``git status`` clean. The whole run takes well under a minute.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import os
import re
import shlex
import sys
import tempfile
import time
import types
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import shapely.plotting  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Wedge  # noqa: E402
from shapely.geometry import Point, Polygon, box  # noqa: E402
from shapely.ops import unary_union  # noqa: E402

import icropt  # noqa: E402
from icropt import ContactRegion, grasp_object, shapes  # noqa: E402
from icropt.cells import graspable_cells  # noqa: E402
from icropt.cli import main as cli_main  # noqa: E402
from icropt.force_closure import (  # noqa: E402
    NONE,
    SQUEEZE,
    STRETCH,
    geometric_force_closure,
    wrench_force_closure,
)
from icropt.plotting import FINGER_COLOURS, plot_configuration_space, plot_icr  # noqa: E402
from icropt.two_finger.closed_form import solve_ranges  # noqa: E402

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
IMG = DOCS / "img"
SNIPPETS = DOCS / "snippets"
DPI = 100
HALF_ANGLE = 20.0
ALPHA = float(np.deg2rad(HALF_ANGLE))
OBJECT_FACE, OBJECT_EDGE = "#d9d9d9", "#303030"


# ---------------------------------------------------------------------------
# output helpers


def save(fig: Figure, name: str) -> str:
    """Write ``fig`` to ``docs/img/name`` as a small palette PNG; return the page link."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI, bbox_inches="tight", metadata={"Software": None})
    write_png(buf.getvalue(), IMG / name)
    return f"img/{name}"


def write_png(data: bytes, path: Path) -> None:
    """Write PNG bytes, reduced to 256 colours when Pillow is available."""
    try:
        from PIL import Image
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib
        path.write_bytes(data)
        return
    img = Image.open(io.BytesIO(data)).convert("RGB")
    img = img.quantize(colors=256, dither=Image.Dither.NONE)
    img.save(path, format="PNG", optimize=True)


def new_figure(nrows: int, ncols: int, size: tuple[float, float], **kw):
    """An off-screen figure (no pyplot) and its axes as a 2D array."""
    fig = Figure(figsize=size, layout="constrained")
    if nrows > 1:
        # room for plot_icr's legend, which sits below its axes
        fig.get_layout_engine().set(h_pad=0.12, hspace=0.04)
    axes = fig.subplots(nrows, ncols, squeeze=False, **kw)
    return fig, axes


def run_cli(args: list[str], stdin: str | None = None, cwd: Path = ROOT) -> tuple[int, str, str]:
    """Run ``icropt ARGS`` in this process from ``cwd`` (default the repository root)."""
    out, err = io.StringIO(), io.StringIO()
    old_cwd, old_stdin, old_columns = os.getcwd(), sys.stdin, os.environ.get("COLUMNS")
    try:
        os.chdir(cwd)
        os.environ["COLUMNS"] = "80"  # argparse wraps --help to the terminal's width
        if stdin is not None:
            sys.stdin = io.TextIOWrapper(io.BytesIO(stdin.encode()), encoding="utf-8")
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli_main(args)
    finally:
        os.chdir(old_cwd)
        sys.stdin = old_stdin
        if old_columns is None:
            os.environ.pop("COLUMNS", None)
        else:
            os.environ["COLUMNS"] = old_columns
    return rc, out.getvalue(), err.getvalue()


#: What stands for a wall-clock time in the transcripts.
ELIDED = "…"


#: In a certificate, the convex solvers' values and gaps: what differs from machine to
#: machine (their last digits depend on the floating-point library); ``combinatorial``,
#: the exact optimum, stays.
SOLVER_FIGURE = re.compile(r"\b(geo_mean|log|lp) -?[0-9][0-9.e+-]* \(gap [0-9][0-9.e+-]*,")


def steady(out: str) -> str:
    """Command output with what changes from run to run or machine to machine replaced
    by :data:`ELIDED`, so that ``make docs`` rewrites a snippet only when icropt changed.

    That is: the wall-clock times (the ``time:`` line of ``solve``'s text, and in
    JSON the values under ``timings`` and ``certificate.solve_seconds``) and the
    convex solvers' values and gaps of a certificate (:data:`SOLVER_FIGURE`; in
    JSON under ``certificate.values`` but ``combinatorial``, ``certificate.gaps``
    and ``certificate.max_gap``).
    """
    lines = out.splitlines(keepends=True)
    number = r"-?[0-9][0-9.e+-]*"
    if out.lstrip().startswith("{"):
        doc = json.loads(out)
        keys = "|".join(map(re.escape, doc.get("timings") or {}))
        timing = re.compile(rf'^(\s*"(?:{keys})": ){number}(,?)$')
        seconds = re.compile(rf'^(\s*"(?:solve_seconds|max_gap)": ){number}(,?)$')
        solver = re.compile(rf'^(\s*"(?!combinatorial")[a-z_]+": ){number}(,?)$')
        inside = None  # the flat object the line is in: "timings", "values" or "gaps"
        for k, line in enumerate(lines):
            text = line.rstrip("\n")
            opened = re.match(r'^\s*"(timings|values|gaps)": \{$', text)
            if opened:
                inside = opened[1]
            elif inside and re.match(r"^\s*\}", text):
                inside = None
            elif inside == "timings" and keys:
                text = timing.sub(rf"\g<1>{ELIDED}\g<2>", text)
            elif inside in ("values", "gaps"):
                text = solver.sub(rf"\g<1>{ELIDED}\g<2>", text)
            text = seconds.sub(rf"\g<1>{ELIDED}\g<2>", text)
            lines[k] = text + "\n"
        return "".join(lines)
    return "".join(
        re.sub(number, ELIDED, line)
        if line.startswith("time: ")
        else SOLVER_FIGURE.sub(rf"\g<1> {ELIDED} (gap {ELIDED},", line)
        for line in lines
    )


def transcript(
    name: str,
    args: list[str],
    *,
    stdin: str | None = None,
    expect: int = 0,
    pipe: str = "",
    cwd: Path = ROOT,
    write: bool = True,
) -> str:
    """Run the CLI; write ``$ command``, its output and exit status to a snippet; return it."""
    rc, out, err = run_cli(args, stdin, cwd)
    if rc != expect:
        raise SystemExit(f"icropt {' '.join(args)}: exit status {rc}, expected {expect}\n{err}")
    cmd = "icropt " + " ".join(shlex.quote(a) for a in args)
    if pipe:
        cmd = f"{pipe} | {cmd}"
    text = f"$ {cmd}\n{steady(out)}{batch_summary(err)}"
    if not text.endswith("\n"):
        text += "\n"
    if expect != 0:
        text += f"$ echo $?\n{rc}\n"
    if write:
        (SNIPPETS / name).write_text(text, encoding="utf-8")
    return text


# ---------------------------------------------------------------------------
# checks: what is drawn is what the code claims


def contacts(reg: ContactRegion, ring, k: int = 7):
    """Points and inward normals at ``k`` arc lengths strictly inside a region."""
    s = reg.start + reg.length * (np.arange(k) + 0.5) / k
    return ring.point_at(s)


def check_regions(geometry, regions, alpha: float = ALPHA, mode: str = "both") -> None:
    """Every sampled contact pair of two regions is force closure, by both tests."""
    obj = grasp_object(geometry)
    (p1, n1), (p2, n2) = (contacts(r, obj.rings[r.ring]) for r in regions)
    P1, P2 = np.repeat(p1, len(p2), axis=0), np.tile(p2, (len(p1), 1))
    N1, N2 = np.repeat(n1, len(n2), axis=0), np.tile(n2, (len(n1), 1))
    kind = geometric_force_closure(P1, N1, P2, N2, alpha)
    wrench = wrench_force_closure(P1, N1, P2, N2, alpha)
    allowed = {"both": (SQUEEZE, STRETCH), "squeeze": (SQUEEZE,), "stretch": (STRETCH,)}[mode]
    if not (np.isin(kind, allowed).all() and wrench.all()):
        raise SystemExit(f"a drawn region is not force closure: {regions}")


def check_result(geometry, res) -> None:
    if res.regions is not None:
        check_regions(geometry, res.regions, np.deg2rad(res.half_angle_deg), res.mode)
    if res.certificate is not None and not res.certificate.max_gap < 1e-6:
        raise SystemExit(f"certificate gap {res.certificate.max_gap} above 1e-6")


# ---------------------------------------------------------------------------
# the README's picture


def demo() -> None:
    """docs/img/demo.png exactly as ``make demo`` draws it, plus its transcript."""
    tmp = IMG / "_demo_full.png"
    args = ["solve", "examples/letter-a.wkt", "--half-angle", "20", "--plot", str(tmp)]
    rc, out, err = run_cli(args)
    if rc != 0:
        raise SystemExit(f"make demo's command failed: {err}")
    write_png(tmp.read_bytes(), IMG / "demo.png")
    tmp.unlink()
    res = icropt.optimal_icr(shapes.letter_a(), 20)
    check_result(shapes.letter_a(), res)
    if f"value: {res.value:.10g}" not in out:
        raise SystemExit("the CLI and icropt.optimal_icr disagree on the letter A")
    err = err.replace(str(tmp), "demo.png")
    text = "$ icropt solve examples/letter-a.wkt --half-angle 20 --plot demo.png\n"
    text += steady(out) + err
    (SNIPPETS / "solve-letter-a.txt").write_text(text, encoding="utf-8")


# ---------------------------------------------------------------------------
# concept figures


def draw_object(ax, geometry, title: str, margin: float, height: float) -> None:
    """The object alone, without axes, centred in a window ``height`` high."""
    geom = grasp_object(geometry).geometry
    ax.add_patch(
        shapely.plotting.patch_from_polygon(
            geom, facecolor=OBJECT_FACE, edgecolor=OBJECT_EDGE, zorder=1
        )
    )
    x0, y0, x1, y1 = geom.bounds
    ax.set_xlim(x0 - margin, x1 + margin)
    ax.set_ylim(0.5 * (y0 + y1 - height), 0.5 * (y0 + y1 + height))
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(title, fontsize="medium")


def arrow(ax, tail, head, colour) -> None:
    ax.annotate(
        "",
        xy=head,
        xytext=tail,
        arrowprops=dict(arrowstyle="-|>", color=colour, lw=2, shrinkA=0, shrinkB=0),
        zorder=5,
    )


def cone(ax, apex, normal, size: float, colour) -> None:
    """A friction cone of half-angle ALPHA at ``apex`` around ``normal``, as plot_icr draws it."""
    theta = np.degrees(np.arctan2(normal[1], normal[0]))
    da = np.degrees(ALPHA)
    ax.add_patch(
        Wedge(
            (float(apex[0]), float(apex[1])),
            size,
            theta - da,
            theta + da,
            facecolor=colour,
            edgecolor=colour,
            alpha=0.35,
            linewidth=1.0,
            zorder=3,
        )
    )


def draw_grasp(ax, geometry, p1, p2, size: float) -> int:
    """Two point contacts, their friction cones, the finger forces and the line through them.

    Returns the kind found by :func:`icropt.geometric_force_closure`, after
    checking that the wrench-space test agrees.
    """
    obj = grasp_object(geometry)
    normals = []
    for p in (p1, p2):
        ring = min(obj.rings, key=lambda r: r.as_linestring().distance(Point(p)))
        s = ring.as_linestring().project(Point(p))
        normals.append(ring.point_at(s + 1e-9)[1][0])
    p1, p2 = np.asarray(p1, float), np.asarray(p2, float)
    kind = int(geometric_force_closure(p1, normals[0], p2, normals[1], ALPHA))
    wrench = bool(wrench_force_closure(p1, normals[0], p2, normals[1], ALPHA))
    if wrench != (kind != NONE):
        raise SystemExit("the two force-closure tests disagree on a concept figure")
    ax.plot(*np.column_stack([p1, p2]), ls="--", color="black", lw=1, zorder=4)
    for k, (p, n) in enumerate(zip((p1, p2), normals, strict=True)):
        colour = FINGER_COLOURS[k]
        cone(ax, p, n, size, colour)
        # each finger pushes along its inward normal (from inside the hole when stretching)
        f = 0.6 * size * n
        arrow(ax, p - f, p, colour)
        ax.plot(*p, "o", color=colour, ms=6, zorder=6)
        # the label beside the contact, along the edge, upwards or to the right
        t = np.array([-n[1], n[0]])
        if t[1] < -1e-9 or (abs(t[1]) <= 1e-9 and t[0] < 0):
            t = -t
        off = 0.3 * size * t - 0.12 * size * n
        ax.text(*(p + off), f"p{k + 1}", fontsize="small", ha="center", va="center")
    return kind


def concept_cones() -> None:
    """Friction cones at two contacts: squeeze, stretch, and no force closure."""
    rect = shapes.rectangle(2.0, 1.0)
    hole = [(0.6, 0.5), (0.6, 1.5), (2.4, 1.5), (2.4, 0.5)]
    frame = Polygon([(0, 0), (3, 0), (3, 2), (0, 2)], [hole])
    fig, axes = new_figure(1, 3, (12.0, 3.6), width_ratios=[2.6, 3, 2.6])
    cases = [
        (rect, (0.0, 0.42), (2.0, 0.6), "squeeze: the fingers push\ntowards each other", SQUEEZE),
        (frame, (0.6, 0.95), (2.4, 1.1), "stretch: fingers in a hole\npush apart", STRETCH),
        (rect, (0.0, 0.35), (1.3, 1.0), "not force closure: the line\nleaves both cones", NONE),
    ]
    for ax, (geom, p1, p2, title, want) in zip(axes[0], cases, strict=True):
        draw_object(ax, geom, title, margin=0.4, height=2.6)
        kind = draw_grasp(ax, geom, p1, p2, size=0.55)
        if kind != want:
            raise SystemExit(f"concept figure: expected kind {want}, got {kind}")
    ax = axes[0, 0]
    ax.text(0.66, 0.42, "2α", fontsize="medium", ha="center", va="center", color="#8b0000")
    fig.suptitle(
        f"friction cones of half-angle α = {HALF_ANGLE:g}°, μ = tan α = {np.tan(ALPHA):.3f}",
        fontsize="medium",
    )
    save(fig, "concept_cones.png")


def edge_names(ax, ring, axis: str) -> None:
    """Label the edges E0, E1, ... at their middles along one axis of a G plot."""
    mids = 0.5 * (ring.arc[:-1] + ring.arc[1:])
    labels = [f"E{i}" for i in range(ring.n)]
    if axis == "x":
        sec = ax.secondary_xaxis("top")
    else:
        sec = ax.secondary_yaxis("right")
    sec.set_ticks(mids, labels=labels, fontsize="small")
    sec.tick_params(length=0)


def label_pieces(ax, geometry, G, rings=(0, 0)) -> None:
    """Write G_ij at every non-empty piece of a (small) ring pair, G cut by its edge grid."""
    obj = grasp_object(geometry)
    a1, a2 = obj.rings[rings[0]].arc, obj.rings[rings[1]].arc
    for i in range(len(a1) - 1):
        for j in range(len(a2) - 1):
            piece = G.intersection(box(a1[i], a2[j], a1[i + 1], a2[j + 1]))
            if piece.area <= 0:
                continue
            c = piece.representative_point()
            ax.text(
                c.x, c.y, f"$G_{{{i}{j}}}$", ha="center", va="center", fontsize="small", zorder=5
            )


def concept_rectangle_space() -> None:
    """The rectangle, its arc-length parametrisation, and G with the edge grid."""
    rect = shapes.rectangle(2.0, 1.0)
    res = icropt.optimal_icr(rect, HALF_ANGLE)
    check_result(rect, res)
    ring = grasp_object(rect).rings[0]
    fig, axes = new_figure(1, 2, (10.5, 4.6), width_ratios=[1.1, 1])
    ax = axes[0, 0]
    plot_icr(res, ax=ax)
    ax.set_title("a 2 x 1 rectangle, arc length u from v0", fontsize="medium")
    for k, (x, y) in enumerate(ring.vertices):
        ax.annotate(
            f"v{k}  (u = {ring.arc[k]:g})",
            (x, y),
            xytext=(-10 if x > 1 else 4, -13 if y < 0.5 else 6),
            textcoords="offset points",
            fontsize="small",
            ha="right" if x > 1 else "left",
        )
    for k in range(ring.n):
        m = ring.vertices[k] + 0.5 * ring.edge_lengths[k] * ring.tangents[k]
        m = m + 0.09 * ring.normals[k]
        ax.text(*m, f"E{k}", ha="center", va="center", fontsize="small", color="#555555")
    ax.set_xlim(-0.35, 2.35)
    ax.set_ylim(-0.3, 1.3)
    ax = axes[0, 1]
    drawn = plot_configuration_space(rect, result=res, ax=ax)
    label_pieces(ax, rect, drawn.graspable_set)
    edge_names(ax, ring, "x")
    edge_names(ax, ring, "y")
    ax.legend(loc="upper left", fontsize="small")
    save(fig, "concept_rectangle_space.png")


def concept_criteria() -> tuple[dict, dict]:
    """An object whose area and square optima differ: both, on the object and in G."""
    geom = shapes.star(20, seed=7)
    results = {}
    fig, axes = new_figure(2, 2, (10.0, 9.0), width_ratios=[1, 1.25])
    for row, criterion in enumerate(("area", "square")):
        res = icropt.optimal_icr(geom, HALF_ANGLE, criterion=criterion)
        check_result(geom, res)
        results[criterion] = res
        plot_icr(res, axes[row, 0])
        plot_configuration_space(geom, result=res, ax=axes[row, 1])
        a, b = (r.length for r in res.regions)
        what = f"a·b = {a:.3f} × {b:.3f} = {a * b:.4f}"
        if criterion == "square":
            what = f"min(a, b) = min({a:.3f}, {b:.3f}) = {min(a, b):.4f}"
        axes[row, 0].set_title(f"{criterion} criterion: {what}", fontsize="medium")
    save(fig, "concept_criteria.png")
    return results["area"], results["square"]


def best_single_edge_pair(geometry, criterion: str = "area"):
    """The best ICR whose two regions each stay on one edge (the pre-2007 methods)."""
    obj = grasp_object(geometry)
    best = None
    for pair in obj.ring_pairs():
        cells = graspable_cells(obj, pair, ALPHA, "both")
        if len(cells) == 0:
            continue
        l1, l2 = cells.sizes
        cell = np.column_stack([np.zeros_like(l1), np.zeros_like(l1), l1, l2])
        # one cell: lower line on the lower-left corner, upper on the upper-right
        value, rect = solve_ranges(cell, cells.lower, cell, cells.upper, criterion)
        k = int(np.argmax(value))
        if best is None or value[k] > best[0]:
            best = (float(value[k]), cells, k, rect[k])
    value, cells, k, (x0, y0, x1, y1) = best
    regions = []
    for ring, edge, s0, s1 in (
        (cells.ring1, cells.i[k], x0, x1),
        (cells.ring2, cells.j[k], y0, y1),
    ):
        start, length = float(ring.arc[edge] + s0), float(s1 - s0)
        regions.append(
            ContactRegion(
                ring=ring.index,
                start=start,
                length=length,
                points=ring.path(start, length),
                edges=(int(edge),),
            )
        )
    return value, tuple(regions)


def concept_across_edges() -> tuple[float, float, int]:
    """Regions across vertices against the best single-edge-pair regions."""
    n = 40
    geom = shapes.ellipse(n)
    res = icropt.optimal_icr(geom, HALF_ANGLE)
    check_result(geom, res)
    value, regions = best_single_edge_pair(geom)
    check_regions(geom, regions)
    single = dataclasses.replace(
        res,
        value=value,
        regions=regions,
        rectangle=np.array(
            [regions[0].start, regions[1].start, regions[0].end, regions[1].end], float
        ),
        certificate=None,
    )
    if not value <= res.value * (1 + 1e-9):
        raise SystemExit("the single-edge-pair optimum beats the global one")
    fig, axes = new_figure(2, 2, (10.0, 8.6), width_ratios=[1.5, 1])
    for row, (r, what) in enumerate(((res, "across edges (icropt)"), (single, "one edge pair"))):
        plot_icr(r, axes[row, 0])
        plot_configuration_space(geom, result=r, ax=axes[row, 1])
        axes[row, 0].set_title(f"{what}: a·b = {r.value:.4f}", fontsize="medium")
        axes[row, 0].set_xlabel("")  # the legend below this short panel would hide it
        axes[row, 1].set_title(f"{what}: G with the rectangle", fontsize="medium")
    fig.suptitle(
        f"ellipse, {n} vertices, {HALF_ANGLE:g}°: regions across vertices are "
        f"{res.value / value:.1f} times larger",
        fontsize="medium",
    )
    save(fig, "concept_across_edges.png")
    return res.value, value, n


def concept_two_rings() -> dict:
    """G of an object with a hole: the ring pairs (0, 1) and (1, 1)."""
    geom = shapes.letter_o()
    out = {}
    fig, axes = new_figure(2, 2, (10.0, 9.4), width_ratios=[1, 1.3])
    for row, rings in enumerate(((0, 1), (1, 1))):
        res = icropt.optimal_icr(geom, HALF_ANGLE, rings=rings)
        check_result(geom, res)
        out[rings] = res
        plot_icr(res, axes[row, 0])
        plot_configuration_space(geom, rings=rings, result=res, ax=axes[row, 1], inset="auto")
        axes[row, 0].set_title(
            f"rings {rings}: {res.kind} grasps, a·b = {res.value:.4f}", fontsize="medium"
        )
    save(fig, "concept_two_rings.png")
    return out


# ---------------------------------------------------------------------------
# gallery


def ellipse_at(cx: float, cy: float, rx: float, ry: float, n: int = 40) -> Polygon:
    t = 2 * np.pi * np.arange(n) / n
    return Polygon(np.column_stack([cx + rx * np.cos(t), cy + ry * np.sin(t)]))


def letter_b() -> Polygon:
    """A letter "B" with two holes and about ninety vertices (compare the paper's Fig. 5(d))."""

    def bowl(cx: float, cy: float, rx: float, ry: float, x_left: float):
        return unary_union([box(x_left, cy - ry, cx, cy + ry), ellipse_at(cx, cy, rx, ry)])

    outer = unary_union(
        [box(0, 0, 1.2, 4.0), bowl(1.2, 3.0, 0.95, 1.0, 0.0), bowl(1.3, 1.05, 1.15, 1.05, 0.0)]
    )
    holes = unary_union([bowl(1.2, 3.0, 0.45, 0.5, 0.6), bowl(1.3, 1.05, 0.6, 0.5, 0.6)])
    return icropt.load_geometry(outer.difference(holes).simplify(1e-3))


#: (slug, title, object, INPUT of the command line, Python expression of a written input).
#: Objects without an examples/ file or an example: name are written to NAME.json
#: (icropt's JSON form, every float exact) in a temporary folder, and solved there.
GALLERY = [
    ("star-62", "star polygon, 62 vertices", lambda: shapes.star(62, seed=1), "example:star", ""),
    (
        "star-128",
        "star polygon, 128 vertices",
        lambda: shapes.star(128, seed=1),
        "star-128.json",
        "icropt.shapes.star(128, seed=1)",
    ),
    (
        "star-256",
        "star polygon, 256 vertices",
        lambda: shapes.star(256, seed=1),
        "star-256.json",
        "icropt.shapes.star(256, seed=1)",
    ),
    ("letter-a", 'letter "A" with a hole', shapes.letter_a, "examples/letter-a.wkt", ""),
    (
        "letter-b",
        'letter "B" with two holes',
        letter_b,
        "letter-b.json",
        "runpy.run_path('docs/gallery.py')['letter_b']()",
    ),
]
CRITERIA = ("area", "square")


def plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def how_to(slug: str, source: str, expression: str, n: int, n_rings: int) -> list[str]:
    """Markdown lines saying how to reproduce one gallery object's pictures."""
    lines = []
    if slug == "letter-b":
        lines = [
            f"The object ({n} vertices, {plural(n_rings, 'ring')}) is built by `letter_b()` "
            "in `docs/gallery.py`.",
            "",
        ]
    lines.append("```sh")
    if expression:
        imports = "json, runpy, icropt" if "runpy" in expression else "json, icropt"
        lines.append(
            f'python -c "import {imports}; '
            f'print(json.dumps(icropt.readers.geometry_to_json({expression})))" > {source}'
        )
    for criterion in CRITERIA:
        lines.append(f"icropt solve {source} --criterion {criterion} --plot {slug}-{criterion}.png")
    return lines + ["```"]


def solve_by_cli(geom, source: str, criterion: str, cwd: Path, picture: Path):
    """``icropt solve SOURCE --criterion C --format json --plot PICTURE``, read back as an ICR."""
    args = ["solve", source, "--criterion", criterion, "--format", "json", "--plot", str(picture)]
    rc, out, err = run_cli(args, cwd=cwd)
    if rc != 0:
        raise SystemExit(f"icropt {' '.join(args)}: exit status {rc}\n{err}")
    res = icropt.ICR.from_dict(json.loads(out))
    if not res.geometry.equals_exact(icropt.load_geometry(geom), tolerance=0):
        raise SystemExit(f"{source} is not the gallery's object")
    check_result(geom, res)
    return res


def gallery(work: Path) -> tuple[list[str], list[str]]:
    rows, sections = [], []
    for slug, title, make, source, expression in GALLERY:
        geom = make()
        n = grasp_object(geom).n_vertices
        n_rings = len(grasp_object(geom).rings)
        cwd = ROOT
        if expression:
            cwd = work
            (work / source).write_text(json.dumps(icropt.readers.geometry_to_json(geom)))
        heading = f"## {title[0].upper()}{title[1:]}"
        sec = [heading, ""] + how_to(slug, source, expression, n, n_rings) + [""]
        table = [
            "| criterion | value | a | b | kind | certificate gap |",
            "| --- | ---: | ---: | ---: | --- | ---: |",
        ]
        runs = []
        for criterion in CRITERIA:
            picture = work / f"{slug}-{criterion}.png"
            res = solve_by_cli(geom, source, criterion, cwd, picture)
            write_png(picture.read_bytes(), IMG / f"gallery_{slug}_{criterion}.png")
            a, b = (r.length for r in res.regions)
            gap = res.certificate.max_gap
            table.append(
                f"| {criterion} | {res.value:.6g} | {a:.4g} | {b:.4g} | {res.kind} | {gap:.1e} |"
            )
            rows.append(
                f"| [{title}](#{anchor(title)}) | {n} | {criterion} | {res.value:.6g} | "
                f"{a:.4g} × {b:.4g} | {res.kind} |"
            )
            sec.append(
                f"![{title}, {criterion} criterion at {HALF_ANGLE:g}°]"
                f"(img/gallery_{slug}_{criterion}.png)"
            )
            sec.append("")
            runs.append(
                transcript("", ["solve", source, "--criterion", criterion], cwd=cwd, write=False)
            )
        sec += table + ["", '??? example "What `icropt solve` prints"', "", "    ```text"]
        sec += ["    " + line if line else "" for line in "".join(runs).splitlines()]
        sections += sec + ["    ```", ""]
    return rows, sections


def anchor(title: str) -> str:
    """The anchor mkdocs gives a heading (lower case, punctuation dropped, spaces to '-')."""
    keep = "".join(c for c in title.lower() if c.isalnum() or c in " -")
    return "-".join(keep.split())


def write_gallery() -> None:
    with tempfile.TemporaryDirectory(prefix="icropt-gallery-") as work:
        rows, sections = gallery(Path(work))
    head = f"""# Gallery

<!-- Written by docs/gallery.py: edit that script, not this page. -->

Objects like those of the paper's Fig. 5 (largest area `a * b`) and Fig. 6
(largest square `min(a, b)`), every one at a friction-cone half-angle of
{HALF_ANGLE:g}° (μ = {np.tan(ALPHA):.4f}), mode `both`. Every picture is the one
`icropt solve --plot` draws (reduced to 256 colours): the object with finger 1's
region in red and finger 2's in blue, their friction cones drawn at the regions'
ends; and the graspable set G of the regions' ring pair over `[0, L] x [0, L']`,
with the edge grid while its cells are wide enough to see and the optimal
rectangle (outlined in red, in pieces when it wraps past `L` or `L'`), magnified
in an inset when it is small. The star polygons are
`icropt.shapes.star(n, seed=1)`.

Every number below comes from the run of `docs/gallery.py` that drew the
pictures; each region drawn was checked on a grid of contact pairs with both
force-closure tests, and every optimum agrees with its convex certificate
within the gap shown. How long each took is on the [Benchmarks](benchmarks.md)
page (times change from run to run; this page does not).

| object | vertices | criterion | value | a × b | kind |
| --- | ---: | --- | ---: | --- | --- |
"""
    text = head + "\n".join(rows) + "\n\n" + "\n".join(sections)
    (DOCS / "gallery.md").write_text(text.rstrip() + "\n", encoding="utf-8")


# ---------------------------------------------------------------------------
# command-line transcripts and pictures


def cli_snippets() -> None:
    transcript("help.txt", ["--help"])
    for command in ("solve", "gspace", "sweep", "batch"):
        transcript(f"help-{command}.txt", [command, "--help"])
    transcript("solve-rectangle-json.txt", ["solve", "examples/rectangle.wkt", "--format", "json"])
    transcript(
        "solve-rectangle-geojson.txt",
        ["solve", "examples/rectangle.wkt", "--format", "geojson", "--no-certify"],
    )
    transcript(
        "gspace-rectangle-json.txt",
        ["gspace", "examples/rectangle.wkt", "--rings", "0", "0", "--format", "json"],
    )
    transcript(
        "solve-star-square.txt",
        ["solve", "example:star", "--criterion", "square", "--no-certify"],
    )
    transcript(
        "gspace-letter-a.txt",
        [
            "gspace",
            "examples/letter-a.wkt",
            "--rings",
            "0",
            "1",
            "--plot",
            "docs/img/cli_gspace.png",
        ],
    )
    write_png((IMG / "cli_gspace.png").read_bytes(), IMG / "cli_gspace.png")
    transcript(
        "sweep-rectangle.txt",
        ["sweep", "examples/rectangle.wkt", "--half-angle", "5:45:5"],
    )
    transcript(
        "sweep-rectangle-csv.txt",
        [
            "sweep",
            "examples/rectangle.wkt",
            "--half-angle",
            "10:30:10",
            "--format",
            "csv",
        ],
    )
    transcript(
        "sweep-rectangle-json.txt",
        ["sweep", "examples/rectangle.wkt", "--half-angle", "10:20:10", "--format", "json"],
    )
    transcript(
        "sweep-letter-a-plot.txt",
        [
            "sweep",
            "examples/letter-a.wkt",
            "--half-angle",
            "5:45:5",
            "--plot",
            "docs/img/cli_sweep.png",
        ],
    )
    write_png((IMG / "cli_sweep.png").read_bytes(), IMG / "cli_sweep.png")
    transcript("solve-triangle.txt", ["solve", "example:triangle"])
    # errors: one line on standard error, exit status 2
    bowtie = "POLYGON ((0 0, 2 2, 2 0, 0 2, 0 0))"
    transcript(
        "error-self-intersection.txt",
        ["solve", "-"],
        stdin=bowtie,
        expect=2,
        pipe=f"echo {shlex.quote(bowtie)}",
    )
    transcript(
        "error-angle.txt", ["solve", "examples/rectangle.wkt", "--half-angle", "95"], expect=2
    )
    transcript("error-missing.txt", ["solve", "no-such-file.wkt"], expect=2)
    transcript("error-example.txt", ["solve", "example:letter-z"], expect=2)
    three_finger_snippets()


#: ``solve --fingers 3`` of the transcripts: a gap the rectangle reaches in about a
#: second, with no time limit, so that the same code prints the same bounds every run.
THREE_FINGER_ARGS = ["solve", "examples/rectangle.wkt", "--fingers", "3", "--gap-tol", "0.1"]


def three_finger_snippets() -> None:
    """``icropt solve --fingers 3``: text with its picture, and a refused option.

    The regions printed are read back from the JSON of the same command and
    checked on a grid of contact triples by an independent linear program
    (``docs/three_finger_pages.py``'s check), so the page cannot show regions
    that are not force closure.
    """
    import three_finger_pages

    picture = "docs/img/cli_three_finger.png"
    text = transcript("solve-three-finger.txt", [*THREE_FINGER_ARGS, "--plot", picture])
    write_png((IMG / "cli_three_finger.png").read_bytes(), IMG / "cli_three_finger.png")
    rc, out, err = run_cli([*THREE_FINGER_ARGS, "--format", "json"])
    if rc != 0:
        raise SystemExit(f"icropt {' '.join(THREE_FINGER_ARGS)} --format json: {err}")
    doc = json.loads(out)
    res = icropt.ThreeFingerICR.from_dict(
        {k: v for k, v in doc.items() if k not in ("input", "simplified", "source")}
    )
    three_finger_pages.check(res)
    if f"value: {res.lower:.10g}" not in text or not icropt.three_finger.check_certificate(res):
        raise SystemExit("solve --fingers 3: the text and the JSON disagree")
    transcript("error-three-finger-top.txt", [*THREE_FINGER_ARGS[:4], "--top", "2"], expect=2)
    three_finger_batch()


#: ``batch --fingers 3`` of the transcripts: two objects, one friction, no time limit.
THREE_FINGER_BATCH = ["batch", "example:rectangle", "example:triangle", "--fingers", "3"]
#: The columns of the rows' table under the batch transcript.
BATCH_COLUMNS = ("source", "fingers", "criterion", "value", "upper", "rel_gap", "status")


def batch_summary(text: str) -> str:
    """A batch transcript with the wall-clock seconds of its summary line elided."""
    return re.sub(r" in [0-9.]+ s; rows in ", f" in {ELIDED} s; rows in ", text)


def three_finger_batch() -> None:
    """``icropt batch --fingers 3``, its resume and a two-finger run into the same file.

    Writes ``batch-three-finger.txt`` (the three commands and what they print)
    and ``batch-three-finger-rows.md`` (the rows' main keys as a table). Every
    three-finger row's regions are checked by the independent linear program of
    ``docs/three_finger_pages.py``.
    """
    import three_finger_pages

    args = [*THREE_FINGER_BATCH, "--gap-tol", "0.1", "--workers", "1", "-o", "rows.jsonl"]
    two = ["batch", "example:rectangle", "--criterion", "square", "--workers", "1"]
    two += ["-o", "rows.jsonl"]
    with tempfile.TemporaryDirectory() as tmp:
        parts = [
            transcript("batch-three-finger.txt", args, cwd=Path(tmp), write=False),
            transcript("batch-three-finger.txt", args, cwd=Path(tmp), write=False),
            transcript("batch-three-finger.txt", two, cwd=Path(tmp), write=False),
        ]
        rows = [json.loads(line) for line in (Path(tmp) / "rows.jsonl").read_text().splitlines()]
    text = "".join(parts)
    if "2 skipped" not in text or len(rows) != 3:
        raise SystemExit(f"batch --fingers 3: a rerun did not skip its rows\n{text}")
    (SNIPPETS / "batch-three-finger.txt").write_text(text, encoding="utf-8")
    lines = ["| " + " | ".join(f"`{c}`" for c in BATCH_COLUMNS) + " |"]
    lines.append("|" + " --- |" * len(BATCH_COLUMNS))
    for row in sorted(rows, key=lambda r: (-r.get("fingers", 2), r["source"])):
        if row["error"] is not None:
            raise SystemExit(f"batch: {row['source']}: {row['error']}")
        if row.get("fingers") == 3:
            regions = [ContactRegion.from_dict(r) for r in row["regions"]]
            three_finger_pages.check(
                types.SimpleNamespace(regions=regions, half_angle_deg=row["half_angle_deg"])
            )
        cells = []
        for c in BATCH_COLUMNS:
            v = row.get(c)
            if isinstance(v, float):
                cells.append(f"{v:.4g}")
            elif v is None or c not in row:
                cells.append("—" if c not in row else "`null`")  # two-finger rows: no key
            else:
                cells.append(str(v))
        lines.append("| " + " | ".join(cells) + " |")
    (SNIPPETS / "batch-three-finger-rows.md").write_text("\n".join(lines) + "\n", encoding="utf-8")


def placeholder_benchmarks() -> None:
    path = DOCS / "benchmarks.md"
    if not path.exists():
        path.write_text(
            "# Benchmarks\n\nNot generated yet: run `make bench` to generate this page "
            "(`benchmarks/run.py` writes it, with its plots in `docs/img/`).\n",
            encoding="utf-8",
        )


def main() -> None:
    t0 = time.perf_counter()
    IMG.mkdir(exist_ok=True)
    SNIPPETS.mkdir(exist_ok=True)
    for old in list(IMG.glob("gallery_*.png")) + list(IMG.glob("concept_*.png")):
        old.unlink()
    demo()
    concept_cones()
    concept_rectangle_space()
    concept_criteria()
    concept_across_edges()
    concept_two_rings()
    write_gallery()
    cli_snippets()
    import gripper_pages  # docs/gripper.md's transcripts and pictures

    gripper_pages.main()
    placeholder_benchmarks()
    print(f"docs/gallery.py: pictures in {IMG.relative_to(ROOT)}, {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
