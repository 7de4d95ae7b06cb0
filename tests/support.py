"""Shared test shapes, tolerances and independent checks (defined once, used everywhere)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from shapely import affinity
from shapely.geometry import LineString, MultiPolygon, Point, Polygon, box

import icropt
from icropt import shapes
from icropt.force_closure import wrench_force_closure

# ---------------------------------------------------------------- tolerances
#: Exact optimum versus reference (closed form or convex program).
VALUE_RTOL = 1e-9
#: Combinatorial optimum versus its convex certificate.
CERT_RTOL = 1e-6
#: Values of transformed copies of one object.
INVARIANCE_RTOL = 1e-9
#: Samples closer than this (times object scale) to G's boundary are not judged.
BOUNDARY_RTOL = 1e-9

# ---------------------------------------------------------------- shapes
RECT_2x1 = "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"
#: The repository's examples; RECT_FILE holds RECT_2x1, the file the command-line
#: tests solve.
EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
RECT_FILE = str(EXAMPLES / "rectangle.wkt")
#: The 2 x 1 rectangle's optima at 20 degrees as optimal_icr returns them: (2 tan 20 deg)^2
#: for the area and 2 tan 20 deg for the square, each side a relative 2e-10 shorter (the
#: inset at both ends).
RECT_AREA_20 = 0.5298973255152184
RECT_SQUARE_20 = 0.7279404683868166
#: The 2 x 1 rectangle, its first vertex half-way up the left edge: the region on
#: that edge runs past the ring's start (edges 4 and then 0), so its rectangle wraps past L.
RECT_WRAPPED = "POLYGON ((0 0.5, 0 0, 2 0, 2 1, 0 1, 0 0.5))"
#: A U: 3 wide, 2 high, a slot 1 wide and 1 deep; its arms, the base under the
#: slot and the slot's walls are four pairs of facing sides 1 apart.
U_SHAPE = "POLYGON ((0 0, 3 0, 3 2, 2 2, 2 1, 1 1, 1 2, 0 2, 0 0))"
#: An L: arms 0.7 wide and 2 long; its two arms are the pairs of facing sides
#: 0.7 apart, overlapping by 1.3.
L_SHAPE = "POLYGON ((0 0, 2 0, 2 0.7, 0.7 0.7, 0.7 2, 0 2, 0 0))"


def far_rtol(res: icropt.ICR, far: float, base: float = INVARIANCE_RTOL) -> float:
    """How far a value may move when the object's largest coordinate becomes ``far``.

    Not at all beyond ``base``: far from the origin icropt subtracts a point
    near the object exactly and solves in those local coordinates, its inset
    included (``docs/certificates.md``), so an exactly translated object has
    the value it has at the origin. (Until the inset's floor was taken in local
    coordinates, it grew with ``far``: -0.6 % at 1.2e12, -33 % at 1e14.)
    ``res`` (the result near the origin) and ``far`` are kept for the callers.
    """
    return base


def largest_coordinate(geometry) -> float:
    """The largest absolute coordinate of a shapely geometry."""
    return float(np.max(np.abs(geometry.bounds)))


def random_polygon_with_holes(seed: int, n_outer: int = 14, n_holes: int = 1) -> Polygon:
    """A seeded star polygon with small star-shaped holes well inside it."""
    rng = np.random.default_rng(seed)
    outer = shapes.star(n_outer, seed=seed, r_min=0.7, r_max=1.0)
    holes = []
    if n_holes:
        angles = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(n_holes) / n_holes
        for k in range(n_holes):
            h = shapes.star(int(rng.integers(3, 7)), seed=seed * 31 + k, r_min=0.5, r_max=1.0)
            off = 0.0 if n_holes == 1 else 0.4
            h = affinity.scale(h, 0.18, 0.18, origin=(0, 0))
            h = affinity.translate(h, off * np.cos(angles[k]), off * np.sin(angles[k]))
            holes.append(list(h.exterior.coords))
    return Polygon(outer.exterior.coords, holes)


def small_objects() -> list:
    """Small objects for brute-force comparisons (a few seconds in total)."""
    objs: list = [shapes.rectangle(), shapes.letter_a(), shapes.two_parts(), shapes.letter_o(12)]
    objs += [shapes.star(n, seed=s, r_min=0.3) for s, n in enumerate([5, 6, 7, 8, 9, 10])]
    objs += [random_polygon_with_holes(s, n_outer=10) for s in range(3)]
    return objs


def filleted_objects(quad_segs: int = 2) -> dict:
    """Filleted CAD outlines (shapely buffers: long edges joined by arcs of short ones).

    ``quad_segs`` edges per quarter circle: 1 or 2 give grids small enough for
    the exhaustive references, 6 to 12 staircases of maximal rectangles.
    """
    from shapely.geometry import MultiLineString, box

    q = quad_segs
    bracket = LineString([(0, 2), (0, 0), (3, 0)])
    return {
        "lbracket": bracket.buffer(0.3, quad_segs=q),
        "tbracket": MultiLineString([[(-1.5, 0), (1.5, 0)], [(0, 0), (0, -2)]]).buffer(
            0.3, quad_segs=q
        ),
        "stadium": LineString([(0, 0), (2, 0)]).buffer(0.5, quad_segs=q),
        "roundrect": box(0, 0, 3, 1.6).buffer(0.2, quad_segs=q),
        "bracket-hole": bracket.buffer(0.35, quad_segs=q).difference(
            Point(2.4, 0).buffer(0.15, quad_segs=q)
        ),
        "tilted-lbracket": affinity.rotate(bracket.buffer(0.3, quad_segs=q), 17),
    }


def plate_with_holes(k: int, side: float = 0.6) -> Polygon:
    """A square plate of side 2k + 1 with k x k small square holes of the given side."""
    holes = [
        box(1 + 2 * i, 1 + 2 * j, 1 + side + 2 * i, 1 + side + 2 * j).exterior.coords[::-1]
        for i in range(k)
        for j in range(k)
    ]
    return Polygon(box(0, 0, 2 * k + 1, 2 * k + 1).exterior.coords, holes)


def two_part_object() -> MultiPolygon:
    return shapes.two_parts()


# ---------------------------------------------------------------- checks
def region_samples(res: icropt.ICR, n: int = 25, rng=None):
    """Contact points and normals sampled from both regions of a result.

    Returns ``(p1, n1, p2, n2)`` for all ``n * n`` pairs of ``n`` points per
    region, ends included.
    """
    obj = icropt.grasp_object(res.geometry)
    pts = []
    for reg in res.regions:
        ring = obj.rings[reg.ring]
        t = np.linspace(0.0, 1.0, n)
        if rng is not None:
            t = np.sort(np.concatenate([t, rng.uniform(0, 1, n)]))
        s = reg.start + t * reg.length
        # a point exactly on a vertex belongs to the edge the region runs along there
        p, nrm = ring.point_at(np.minimum(s, reg.start + reg.length * (1 - 1e-12)))
        pts.append((p, nrm))
    (p1, n1), (p2, n2) = pts
    i, j = np.meshgrid(np.arange(len(p1)), np.arange(len(p2)), indexing="ij")
    i, j = i.ravel(), j.ravel()
    return p1[i], n1[i], p2[j], n2[j]


def assert_regions_force_closure(res: icropt.ICR, n: int = 25, seed: int = 0) -> None:
    """Every sampled pair of contacts from the two regions is force closure (wrench test)."""
    assert res.regions is not None
    alpha = np.deg2rad(res.half_angle_deg)
    p1, n1, p2, n2 = region_samples(res, n, np.random.default_rng(seed))
    ok = wrench_force_closure(p1, n1, p2, n2, alpha)
    assert ok.all(), f"{(~ok).sum()} of {ok.size} sampled contact pairs are not force closure"


def input_rings(geometry) -> list[np.ndarray]:
    """Input coordinates of every ring, in shapely order, without the closing vertex."""
    polys = list(geometry.geoms) if isinstance(geometry, MultiPolygon) else [geometry]
    out = []
    for poly in polys:
        for lr in [poly.exterior, *poly.interiors]:
            out.append(np.asarray(lr.coords)[:-1, :2])
    return out


def implied_value(res: icropt.ICR) -> float:
    a, b = (r.length for r in res.regions)
    return a * b if res.criterion == "area" else min(a, b)


# ---------------------------------------------------------------- helpers for the G tests
#: Exact geometric quantities (arc lengths, piece vertices and areas), times object scale.
EXACT_RTOL = 1e-12
#: How far (times object scale) a probe point is moved off the boundary along a normal.
PROBE_RTOL = 1e-6
#: Friction half-angles (degrees) at which G is compared against sampling.
SAMPLED_HALF_ANGLES = (10.0, 20.0, 35.0)


def shoelace_area(pts) -> float:
    """Signed area of a closed polygon given without its closing vertex (CCW > 0)."""
    p = np.asarray(pts, dtype=float)
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def contacts_on_edges(ring, i, s):
    """Points at local arc length ``s`` along edges ``i`` of ``ring``, and their normals.

    Unlike ``Ring.point_at`` the edge is given, so ``s == 0`` and ``s == l_i``
    (the edge's end vertices) are contacts on edge ``i``.
    """
    i = np.asarray(i, dtype=np.intp)
    s = np.asarray(s, dtype=float)
    v = np.asarray(ring.vertices)[i]
    e = np.asarray(ring.vertices)[(i + 1) % ring.n] - v
    t = e / np.hypot(e[:, 0], e[:, 1])[:, None]
    n = np.column_stack([-t[:, 1], t[:, 0]])
    return v + s[:, None] * t, n


def in_g_by_wrench(ring1, i, s, ring2, j, s2, alpha: float, mode: str = "both") -> np.ndarray:
    """Independent membership in G: the wrench test, filtered by grasp kind for a mode.

    Finger 1 at local arc length ``s`` on edge ``i`` of ``ring1``, finger 2 at
    ``s2`` on edge ``j`` of ``ring2``. Modes "squeeze" and "stretch" keep the
    grasps that :func:`icropt.geometric_force_closure` classifies so.
    """
    from icropt.force_closure import SQUEEZE, STRETCH, geometric_force_closure

    p1, n1 = contacts_on_edges(ring1, i, s)
    p2, n2 = contacts_on_edges(ring2, j, s2)
    ok = wrench_force_closure(p1, n1, p2, n2, alpha)
    if mode != "both":
        want = SQUEEZE if mode == "squeeze" else STRETCH
        ok &= geometric_force_closure(p1, n1, p2, n2, alpha) == want
    return ok


def in_g_at_arc(obj, rings, alpha: float, u, u2, mode: str = "both") -> np.ndarray:
    """:func:`in_g_by_wrench` at arc lengths ``u`` (ring ``rings[0]``) and ``u2``.

    Arc lengths are taken modulo the ring lengths; a vertex belongs to the
    edge that starts there.
    """
    r1, r2 = (obj.rings[r] for r in rings)
    u = np.mod(np.asarray(u, dtype=float), r1.length)
    u2 = np.mod(np.asarray(u2, dtype=float), r2.length)
    i = np.searchsorted(r1.arc, u, side="right") - 1
    j = np.searchsorted(r2.arc, u2, side="right") - 1
    i, j = np.clip(i, 0, r1.n - 1), np.clip(j, 0, r2.n - 1)
    return in_g_by_wrench(r1, i, u - r1.arc[i], r2, j, u2 - r2.arc[j], alpha, mode)


def objects_with_holes() -> dict:
    """Objects with holes and several parts for the G tests, by name."""
    return {
        "random0": random_polygon_with_holes(0),
        "random1": random_polygon_with_holes(1, n_outer=18),
        "random2": random_polygon_with_holes(2, n_outer=12, n_holes=2),
        "letter_a": shapes.letter_a(),
        "letter_o": shapes.letter_o(),
        "two_parts": shapes.two_parts(),
    }


# ---------------------------------------------------------------- added helpers
# (brute forces and generators for test_optimize / test_invariance / test_fuzz)


def config_space(geometry, rings=(0, 0), half_angle_deg: float = 20.0, mode: str = "both"):
    """The extended configuration space of one ring pair, built from the pieces."""
    from icropt.cells import graspable_cells
    from icropt.cspace import configuration_space

    obj = icropt.grasp_object(geometry)
    cells = graspable_cells(obj, tuple(rings), float(np.deg2rad(half_angle_deg)), mode)
    return configuration_space(cells)


def reference_value(
    geometry, half_angle_deg: float, criterion: str, mode: str = "both", rings=None
) -> float:
    """Exhaustive closed-form optimum (icropt.testing.reference), maximised over ring pairs."""
    from icropt.testing.reference import exhaustive_optimum

    obj = icropt.grasp_object(geometry)
    pairs = obj.ring_pairs() if rings is None else [tuple(rings)]
    best = 0.0
    for pair in pairs:
        sp = config_space(obj, pair, half_angle_deg, mode)
        best = max(best, exhaustive_optimum(sp, criterion)[0])
    return best


def best_single_cell_value(geometry, half_angle_deg: float, criterion: str, mode="both") -> float:
    """Best rectangle inside one piece G_ij (one edge per finger), over all ring pairs.

    The exhaustive reference restricted to the ranges with ``a == b`` and
    ``c == d``: what a single-edge-pair method finds.
    """
    from icropt.two_finger.closed_form import Thresholds, range_bounds, solve_ranges

    obj = icropt.grasp_object(geometry)
    best = 0.0
    for pair in obj.ring_pairs():
        sp = config_space(obj, pair, half_angle_deg, mode)
        if sp.n_laid == 0:
            continue
        cols, rows = np.nonzero(sp.occupancy())
        ll, lo, ur, up, shift, ok = range_bounds(sp, Thresholds(sp), cols, cols, rows, rows)
        val, _ = solve_ranges(ll, lo, ur, up, criterion, shift)
        val = np.where(ok, val, -np.inf)
        best = max(best, float(val.max()))
    return best


def _histogram_best(ok: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> dict[str, float]:
    """Best all-True rectangle (area and square) of a boolean grid, cell edges ``xs`` x ``ys``.

    ``ok[i, j]`` is cell ``[xs[i], xs[i+1]] x [ys[j], ys[j+1]]``. Histogram
    method over rows ``j`` (run heights in real length), so every all-True
    rectangle lies in one of the rectangles examined.
    """
    nx, ny = ok.shape
    run = np.zeros(nx, dtype=np.int64)  # run length in cells ending at row j
    best = {"area": 0.0, "square": 0.0}
    for j in range(ny):
        run = np.where(ok[:, j], run + 1, 0)
        height = ys[j + 1] - ys[j + 1 - np.maximum(run, 0)]
        height = np.where(run > 0, height, 0.0)
        # nearest strictly lower bar to the left / right (stack method)
        left = np.empty(nx, dtype=np.int64)
        stack: list[int] = []
        for i in range(nx):
            while stack and height[stack[-1]] >= height[i]:
                stack.pop()
            left[i] = stack[-1] + 1 if stack else 0
            stack.append(i)
        right = np.empty(nx, dtype=np.int64)
        stack = []
        for i in range(nx - 1, -1, -1):
            while stack and height[stack[-1]] >= height[i]:
                stack.pop()
            right[i] = stack[-1] if stack else nx
            stack.append(i)
        width = xs[right] - xs[left]
        best["area"] = max(best["area"], float((width * height).max()))
        best["square"] = max(best["square"], float(np.minimum(width, height).max()))
    return best


def raster_lower_bounds(
    geometry, half_angle_deg: float, ring: int = 0, n: int = 160
) -> dict[str, float]:
    """Conservative raster lower bounds of the optima, both fingers on one ring.

    G of the ring pair ``(ring, ring)`` is sampled with the wrench test on a
    grid of ``n`` steps per period, refined at every vertex so that each raster
    cell lies in one edge cell (where G's piece is convex), and tiled over two
    periods per axis. A raster cell is kept only when its four corners (with
    the normals of the cell's own edges) and its centre are force closure, so
    the kept cells lie in G's closure, and the largest all-kept rectangle is a
    lower bound of the exact optimum. Returns ``{"area": ..., "square": ...}``.
    """
    from icropt.force_closure import wrench_force_closure

    obj = icropt.grasp_object(geometry)
    rg = obj.rings[ring]
    L = rg.length
    alpha = np.deg2rad(half_angle_deg)
    base = np.unique(np.concatenate([np.linspace(0.0, L, n + 1), rg.arc]))
    xs = np.concatenate([base[:-1], base + L])  # two periods: 0 .. 2L
    lo, hi = xs[:-1], xs[1:]
    mid = 0.5 * (lo + hi)
    edge = rg.edge_at(mid)  # the edge each raster column lies on
    nrm = rg.normals[edge]

    def pts(s):
        e = edge
        local = np.mod(s, L) - rg.arc[e]
        local = np.where(local < -0.5 * L, local + L, local)  # s == L at the period end
        return rg.vertices[e] + local[:, None] * rg.tangents[e]

    plo, phi, pmid = pts(lo), pts(hi), pts(mid)
    ok = np.ones((len(lo), len(lo)), dtype=bool)
    for pa, pb in ((plo, plo), (plo, phi), (phi, plo), (phi, phi), (pmid, pmid)):
        p1 = np.broadcast_to(pa[:, None, :], (len(lo), len(lo), 2))
        p2 = np.broadcast_to(pb[None, :, :], (len(lo), len(lo), 2))
        n1 = np.broadcast_to(nrm[:, None, :], p1.shape)
        n2 = np.broadcast_to(nrm[None, :, :], p2.shape)
        ok &= wrench_force_closure(p1, n1, p2, n2, alpha)
    return _histogram_best(ok, xs, xs)


def star_with_holes(seed: int, n_outer: int, hole_sizes=()) -> Polygon:
    """A seeded star polygon with disjoint scaled/translated star holes inside it.

    The holes are placed in a disc of 0.85 times the distance from the star's
    centre (or, when outside it, its pole of inaccessibility) to its boundary,
    on a circle, each inside its own disc, so the result is valid for any sizes.
    """
    from shapely.ops import polylabel

    outer = shapes.star(n_outer, seed=seed, r_min=0.4)
    # a star of 3 vertices need not contain its centre: use the pole instead
    centre = Point(0.0, 0.0) if outer.contains(Point(0.0, 0.0)) else polylabel(outer, 1e-3)
    d = outer.exterior.distance(centre)
    k = len(hole_sizes)
    rng = np.random.default_rng(seed + 7919)
    holes = []
    if k == 1:
        c, rho = 0.15 * d * rng.uniform(), 0.6 * d
    elif k > 1:
        s = np.sin(np.pi / k)
        c = 0.85 * d / (1.0 + 0.9 * s)
        rho = 0.9 * c * s
    phase = rng.uniform(0.0, 2.0 * np.pi)
    for h, m in enumerate(hole_sizes):
        hole = shapes.star(int(m), seed=seed * 101 + h, r_min=0.4)
        hole = affinity.scale(hole, rho, rho, origin=(0, 0))
        ang = phase + 2.0 * np.pi * h / k
        hole = affinity.translate(hole, centre.x + c * np.cos(ang), centre.y + c * np.sin(ang))
        holes.append(list(hole.exterior.coords))
    poly = Polygon(outer.exterior.coords, holes)
    assert poly.is_valid, "star_with_holes built an invalid polygon"
    return poly


def snap_to_grid(geometry, quantum: float = 2.0**-30):
    """The geometry with every coordinate rounded to a multiple of ``quantum``.

    With a power-of-two quantum, translating the result by a multiple of the
    quantum (up to about ``2**52 * quantum``) is exact in floating point.
    """
    import shapely

    return shapely.transform(geometry, lambda c: np.round(c / quantum) * quantum)


def assert_result_consistent(res: icropt.ICR, n: int = 25, seed: int = 0) -> None:
    """Every check a found result must pass, independent of how it was computed.

    Sampled contact pairs are force closure (wrench test) and of the mode's
    kind (geometric test); the value is the product / minimum of the region
    lengths and matches the rectangle; each region's points start and end at
    ``ring.point_at(start)`` / ``point_at(start + length)``, pass exactly the
    ring's vertices in between, lie on the boundary, and their LineString is
    as long as the region; the certificate, when present, agrees.
    """

    from icropt.force_closure import geometric_force_closure

    assert res.found and res.regions is not None and len(res.regions) == 2
    assert res.value > 0
    assert_regions_force_closure(res, n=n, seed=seed)
    if res.mode != "both":
        p1, n1, p2, n2 = region_samples(res, n, np.random.default_rng(seed + 1))
        kind = geometric_force_closure(p1, n1, p2, n2, np.deg2rad(res.half_angle_deg))
        want = 1 if res.mode == "squeeze" else -1
        # the cosine test cannot resolve pairs within the 1e-10 inset of G's
        # boundary for tiny half-angles (< ~0.06 deg): those may come out as 0,
        # never as the other kind
        assert not np.any(kind == -want), (
            f"{np.sum(kind == -want)} sampled pairs are not {res.mode}"
        )
        assert np.mean(kind == want) > 0.5
        assert res.kind == res.mode
    assert res.kind in ("squeeze", "stretch")
    assert np.isclose(res.value, implied_value(res), rtol=1e-12, atol=0)
    obj = icropt.grasp_object(res.geometry)
    tol = 1e-9 * obj.scale
    x0, y0, x1, y1 = res.rectangle
    for reg, lo, hi in zip(res.regions, (x0, y0), (x1, y1), strict=True):
        ring = obj.rings[reg.ring]
        L = ring.length
        assert 0.0 <= reg.start < L
        assert 0.0 < reg.length <= L
        assert np.isclose(hi - lo, reg.length, rtol=1e-12, atol=1e-12 * L)
        assert np.isclose(np.mod(lo, L), reg.start, rtol=0, atol=1e-9 * L) or np.isclose(
            abs(np.mod(lo, L) - reg.start), L, rtol=0, atol=1e-9 * L
        )
        pts = np.asarray(reg.points)
        assert pts.ndim == 2 and pts.shape[1] == 2 and len(pts) >= 2
        start_pt = obj.to_input(ring.point_at(reg.start)[0])[0]
        end_pt = obj.to_input(ring.point_at(reg.start + reg.length)[0])[0]
        assert np.allclose(pts[0], start_pt, rtol=0, atol=tol)
        assert np.allclose(pts[-1], end_pt, rtol=0, atol=tol)
        # every point in between is an input vertex of the ring, in boundary order
        coords = input_rings(res.geometry)[reg.ring]
        for p in pts[1:-1]:
            assert np.min(np.hypot(*(coords - p).T)) <= tol
        # on the boundary
        line = LineString(np.vstack([coords, coords[:1]]))
        assert max(line.distance(Point(p)) for p in pts) <= tol
        assert np.isclose(reg.linestring.length, reg.length, rtol=1e-9, atol=0)
        assert np.isclose(reg.end, reg.start + reg.length)
        # the input edges it runs along, one per path segment: each segment lies on its edge
        assert len(reg.edges) == len(pts) - 1
        n_in = len(coords)
        for k, e in enumerate(reg.edges):
            edge = LineString([coords[e], coords[(e + 1) % n_in]])
            assert edge.length > 0
            assert edge.distance(Point(pts[k])) <= tol and edge.distance(Point(pts[k + 1])) <= tol
    if res.certificate is not None:
        assert res.certificate.max_gap <= CERT_RTOL, res.certificate.gaps
