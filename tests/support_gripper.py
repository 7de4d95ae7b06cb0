"""Independent checks for the gripper options: force closure, opening width, fingertip reach.

Everything here is computed from a result's *output* (the regions' boundary
paths in input coordinates) and from the input polygon itself, not from the
solver's rings: the contacts are sampled along ``ContactRegion.points``, their
inward normals are the left normals of the path (checked against the polygon
with shapely), the widths are distances between the paths' points, and a
fingertip's reach is a brute-force distance from the disc's centre to every
edge of the input polygon.

::

    from support_gripper import assert_gripper_sound

    assert_gripper_sound(icropt.optimal_icr(obj, max_width=1.5, finger_radius=0.1))
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import MultiPolygon, Point
from support import input_rings

import icropt
from icropt.force_closure import SQUEEZE, STRETCH, geometric_force_closure, wrench_force_closure

# ---------------------------------------------------------------- shapes
#: A comb: a 5 x 1 base with three 1 x 2 teeth and two slots 1 wide, 2 deep.
#: Arc lengths from (0, 0): bottom 0-5, right face 5-8, tops of the teeth 8-9,
#: 14-15 and 20-21, slot walls and bottoms 9-14 and 15-20, left face 21-24.
COMB = "POLYGON ((0 0, 5 0, 5 3, 4 3, 4 1, 3 1, 3 3, 2 3, 2 1, 1 1, 1 3, 0 3, 0 0))"
COMB_SLOTS = ((9.0, 14.0), (15.0, 20.0))
COMB_OUTER = ((0.0, 9.0), (14.0, 15.0), (20.0, 24.0))
#: A fingertip wider than the slots (2 R > 1).
COMB_RADIUS = 0.6

# ---------------------------------------------------------------- tolerances
#: The exact width-limited optimisers and the exhaustive convex reference
#: (icropt.testing.reference.exhaustive_width_optimum, cvxpy) agree to this
#: (relative): the reference's own solver tolerance; the returned regions are
#: moved inwards by a relative 1e-10 per side besides.
WIDTH_REFERENCE_RTOL = 1e-7
#: Computed distances may exceed ``max_width`` by this fraction of it (rounding of
#: the test's own arithmetic; the solver promises no excess at all).
WIDTH_SLACK_RTOL = 1e-12
#: A fingertip may overlap the object by this fraction of its radius: the
#: regions' ends are moved inwards by a relative 1e-10 only, and the reach test
#: counts overlaps up to 1e-12 of the object's size as touching.
REACH_SLACK_RTOL = 1e-9
#: ... plus this fraction of the object's size (bounding-box diagonal).
REACH_SLACK_SCALE_RTOL = 1e-11
#: Arc-length overlaps of alternatives' regions up to this fraction of the ring's
#: length count as touching (rounding of starts and lengths).
OVERLAP_RTOL = 1e-12
#: How far, relative to the object's size, a probe point is moved off the
#: boundary to decide which side the material is on.
SIDE_PROBE_RTOL = 1e-7
#: A region's path points lie within this (times the object's size) of the
#: input edges the region names.
ON_EDGE_RTOL = 1e-9
#: Barycentric threshold of the wrench test: none. The regions are moved inside
#: G by a relative 1e-10 of their sides only, so a small region's corners are
#: force closure by a margin far below the test's default 1e-12; every pair is
#: also checked by the geometric (cone) test.
WRENCH_RTOL = 0.0


def object_scale(geometry) -> float:
    """Diagonal of the geometry's bounding box."""
    x0, y0, x1, y1 = geometry.bounds
    return float(np.hypot(x1 - x0, y1 - y0))


def input_edges(geometry) -> np.ndarray:
    """Every edge of every ring of the input polygon, as a (m, 2, 2) array."""
    out = []
    for ring in input_rings(geometry):
        out.append(np.stack([ring, np.roll(ring, -1, axis=0)], axis=1))
    edges = np.concatenate(out)
    keep = np.hypot(*(edges[:, 1] - edges[:, 0]).T) > 0
    return edges[keep]


def distance_to_edges(points: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Smallest distance from each point (k, 2) to the segments ``edges`` (m, 2, 2): (k,)."""
    p = np.asarray(points, dtype=float)[:, None, :]
    a, b = edges[None, :, 0, :], edges[None, :, 1, :]
    ab = b - a
    t = np.einsum("kmd,kmd->km", p - a, ab) / np.einsum("kmd,kmd->km", ab, ab)
    foot = a + np.clip(t, 0.0, 1.0)[..., None] * ab
    return np.hypot(*(p - foot).transpose(2, 0, 1)).min(axis=1)


def edge_inward_normals(geometry, ring: int) -> np.ndarray:
    """Unit inward normals of the input edges of one ring, (m, 2), in the input's numbering.

    The side the material is on is asked of shapely at each edge's midpoint,
    so the input's orientation does not matter. Edges of zero length get NaN.
    """
    coords = input_rings(geometry)[ring]
    seg = np.roll(coords, -1, axis=0) - coords
    length = np.hypot(seg[:, 0], seg[:, 1])
    out = np.full(seg.shape, np.nan)
    probe = SIDE_PROBE_RTOL * object_scale(geometry)
    for e in np.flatnonzero(length > 0):
        t = seg[e] / length[e]
        left = np.array([-t[1], t[0]])
        mid = coords[e] + 0.5 * seg[e]
        inside_left = geometry.contains(Point(*(mid + probe * left)))
        inside_right = geometry.contains(Point(*(mid - probe * left)))
        assert inside_left != inside_right, f"input edge {e} of ring {ring} is not on the boundary"
        out[e] = left if inside_left else -left
    return out


def path_contacts(region, geometry, n: int = 9):
    """Contacts along a region's boundary path with their inward normals.

    Parameters
    ----------
    region : ContactRegion
        Its ``points`` (the path, in boundary order) and ``edges`` (the input
        edge each path segment runs along) are read; every segment is checked
        to lie on the input edge it names.
    geometry : shapely Polygon or MultiPolygon
        The object as given.
    n : int
        Contacts per segment strictly inside it, besides its two ends.

    Returns
    -------
    p, nrm : (m, 2) ndarray
        Every path point with the normal of each segment it belongs to (an
        inner vertex appears twice, once per edge: a finger there may push
        along either normal), and ``n`` points strictly inside every segment;
        the normals are those of the input polygon's edges.
    """
    pts = np.asarray(region.points, dtype=float)
    edges = tuple(region.edges)
    assert len(edges) == len(pts) - 1 >= 1, "one input edge per path segment"
    coords = input_rings(geometry)[region.ring]
    normals = edge_inward_normals(geometry, region.ring)
    tol = ON_EDGE_RTOL * object_scale(geometry)
    m = len(coords)
    for k, e in enumerate(edges):
        a, b = coords[e], coords[(e + 1) % m]
        for q in (pts[k], pts[k + 1]):
            t = np.clip(np.dot(q - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
            assert np.hypot(*(q - (a + t * (b - a)))) <= tol, (
                f"path point {q.tolist()} is not on input edge {e} of ring {region.ring}"
            )
    t = np.concatenate([[0.0], (np.arange(n) + 0.5) / n, [1.0]])
    seg = pts[1:] - pts[:-1]
    p = (pts[:-1, None, :] + t[None, :, None] * seg[:, None, :]).reshape(-1, 2)
    nrm = np.repeat(normals[list(edges)], len(t), axis=0)
    return p, nrm


def region_contact_pairs(res: icropt.ICR, n: int = 9):
    """Every pair of sampled contacts (:func:`path_contacts`) of a result's two regions."""
    (p1, n1), (p2, n2) = (path_contacts(r, res.geometry, n) for r in res.regions)
    i, j = np.meshgrid(np.arange(len(p1)), np.arange(len(p2)), indexing="ij")
    i, j = i.ravel(), j.ravel()
    return p1[i], n1[i], p2[j], n2[j]


def widest(res: icropt.ICR) -> float:
    """Largest distance between a point of one region and a point of the other.

    The distance is a convex function of the two contacts on a pair of
    segments, so its maximum over two paths is at two of their points.
    """
    a, b = (np.asarray(r.points, dtype=float) for r in res.regions)
    d = a[:, None, :] - b[None, :, :]
    return float(np.hypot(d[..., 0], d[..., 1]).max())


def disc_clearance(contacts: np.ndarray, inward: np.ndarray, radius: float, geometry):
    """Distance from each fingertip centre ``c - R * inward`` to the object's edges, minus R."""
    centres = contacts - radius * inward
    return distance_to_edges(centres, input_edges(geometry)) - radius


def assert_force_closure(res: icropt.ICR, n: int = 9) -> None:
    """Every sampled contact pair is force closure (wrench test) and of the mode's kind."""
    alpha = np.deg2rad(res.half_angle_deg)
    p1, n1, p2, n2 = region_contact_pairs(res, n)
    ok = wrench_force_closure(p1, n1, p2, n2, alpha, rtol=WRENCH_RTOL)
    assert ok.all(), f"{(~ok).sum()} of {ok.size} sampled contact pairs are not force closure"
    kind = geometric_force_closure(p1, n1, p2, n2, alpha)
    assert np.all(kind != 0), f"{(kind == 0).sum()} sampled pairs fail the cone test"
    if res.mode != "both":
        want = SQUEEZE if res.mode == "squeeze" else STRETCH
        assert np.all(kind == want), f"sampled pairs of the other kind than {res.mode}"


def assert_within_width(res: icropt.ICR) -> None:
    """Every contact pair of the regions is at most ``res.max_width`` apart."""
    if res.max_width is None:
        return
    w = widest(res)
    assert w <= res.max_width * (1 + WIDTH_SLACK_RTOL), (
        f"contacts {w!r} apart, beyond max_width {res.max_width!r} (by {w - res.max_width:.3g})"
    )


def assert_reachable(res: icropt.ICR, n: int = 9) -> None:
    """A disc fingertip of ``res.finger_radius`` touching any sampled contact enters no material."""
    R = res.finger_radius
    if not R:
        return
    slack = REACH_SLACK_RTOL * R + REACH_SLACK_SCALE_RTOL * object_scale(res.geometry)
    for k, reg in enumerate(res.regions):
        p, nrm = path_contacts(reg, res.geometry, n)
        clear = disc_clearance(p, nrm, R, res.geometry)
        worst = int(np.argmin(clear))
        assert clear[worst] >= -slack, (
            f"finger {k + 1}: a disc of radius {R} at {p[worst].tolist()} enters the object "
            f"by {-clear[worst]:.3g}"
        )
        centres = p - R * nrm
        assert not any(res.geometry.contains(Point(*c)) for c in centres)


def assert_gripper_sound(res: icropt.ICR, n: int = 9) -> None:
    """A found result passes every independent check of its options."""
    assert res.found and res.value > 0
    a, b = (r.length for r in res.regions)
    assert np.isclose(res.value, a * b if res.criterion == "area" else min(a, b), rtol=1e-12)
    assert_force_closure(res, n)
    assert_within_width(res)
    assert_reachable(res, n)
    assert_avoids(res, res.excluded)
    if res.finger_radius:
        assert_avoids(res, res.unreachable)


# ---------------------------------------------------------------- arc-length intervals


def ring_lengths(res: icropt.ICR) -> dict[int, float]:
    """Arc length of every ring of a result, by ring number."""
    return {int(r["ring"]): float(r["length"]) for r in res.rings}


def circular_overlap(s1: float, l1: float, s2: float, l2: float, L: float) -> float:
    """Length of the overlap of two arcs ``[s, s + l]`` of a circle of length ``L``."""
    total = 0.0
    for shift in (-L, 0.0, L):
        lo = max(s1, s2 + shift)
        hi = min(s1 + l1, s2 + shift + l2)
        total += max(hi - lo, 0.0)
    return total


def assert_avoids(res: icropt.ICR, intervals) -> None:
    """Neither region of ``res`` overlaps any of ``intervals`` (touching allowed)."""
    lengths = ring_lengths(res)
    for reg in res.regions:
        L = lengths[reg.ring]
        for iv in intervals:
            if iv.ring != reg.ring:
                continue
            ov = circular_overlap(reg.start, reg.length, iv.start, iv.length, L)
            assert ov <= OVERLAP_RTOL * L, (
                f"region on ring {reg.ring} at [{reg.start}, {reg.end}] overlaps "
                f"[{iv.start}, {iv.end}] by {ov:.3g}"
            )


def geometry_parts(geometry) -> list:
    """The polygons of a Polygon or MultiPolygon."""
    return list(geometry.geoms) if isinstance(geometry, MultiPolygon) else [geometry]


# ---------------------------------------------------------------- brute-force lower bounds


def ring_parametrisation(geometry, ring: int) -> tuple[np.ndarray, np.ndarray]:
    """A ring's vertices (input coordinates) in boundary order and their arc lengths.

    The order has the material on the left and starts at the input's first
    vertex (icropt's convention, ``docs/cli.md``); it is decided here with
    shapely from the input alone. Returns ``(vertices (m, 2), arc (m + 1,))``.
    """
    v = input_rings(geometry)[ring]
    seg = np.roll(v, -1, axis=0) - v
    e = int(np.argmax(np.hypot(seg[:, 0], seg[:, 1])))
    t = seg[e] / np.hypot(*seg[e])
    probe = SIDE_PROBE_RTOL * object_scale(geometry)
    if not geometry.contains(Point(*(v[e] + 0.5 * seg[e] + probe * np.array([-t[1], t[0]])))):
        v = np.concatenate([v[:1], v[:0:-1]])
    step = np.hypot(*(np.roll(v, -1, axis=0) - v).T)
    return v, np.concatenate([[0.0], np.cumsum(step)])


def _blocked(lo: np.ndarray, hi: np.ndarray, intervals, ring: int, L: float) -> np.ndarray:
    """Which cells ``[lo, hi]`` (arc lengths, maybe past L) overlap one of the intervals."""
    out = np.zeros(lo.shape, dtype=bool)
    for iv in intervals:
        if iv.ring != ring:
            continue
        for shift in (-L, 0.0, L, 2 * L):
            a, b = iv.start + shift, iv.start + iv.length + shift
            out |= (np.minimum(hi, b) - np.maximum(lo, a)) > 0
    return out


def raster_lower_bound(
    geometry, rings, alpha: float, *, blocked=(), max_width=None, mode="both", n: int = 100
) -> dict[str, float]:
    """Largest rectangles of a raster of ``(u, u')`` cells that are surely feasible.

    Each ring is cut at ``n`` equal steps and at its vertices, over two periods
    (rectangles may run past a ring's first vertex). A raster cell is kept
    when its four corners and its centre are force closure by the wrench test
    (with the normals of the cell's own edges: the piece of G in a pair of
    edges is convex, so the whole cell is then in G), of the mode's kind, all
    its contact pairs within ``max_width`` (the distance is convex on a pair
    of edges: its largest value is at a corner) and neither coordinate on a
    ``blocked`` interval. Every rectangle of kept cells is an ICR, so the
    largest one (histogram method) is a lower bound of the optimum.

    Returns ``{"area": ..., "square": ...}``. Independent of icropt's solver:
    only the input polygon and :func:`icropt.wrench_force_closure` are used.
    """
    axes = []
    for r in rings:
        v, arc = ring_parametrisation(geometry, r)
        L = arc[-1]
        base = np.unique(np.concatenate([np.linspace(0.0, L, n + 1), arc]))
        xs = np.concatenate([base[:-1], base + L])
        lo, hi = xs[:-1], xs[1:]
        mid = 0.5 * (lo + hi)
        edge = np.clip(np.searchsorted(arc, np.mod(mid, L), side="right") - 1, 0, len(v) - 1)
        seg = np.roll(v, -1, axis=0) - v
        tangent = seg / np.hypot(seg[:, 0], seg[:, 1])[:, None]
        inward = np.column_stack([-tangent[:, 1], tangent[:, 0]])

        def at(s, v=v, arc=arc, edge=edge, tangent=tangent, L=L):
            local = np.mod(s, L) - arc[edge]
            local = np.where(local < -0.5 * L, local + L, local)  # s == L at a period's end
            return v[edge] + local[:, None] * tangent[edge]

        keep = ~_blocked(lo, hi, blocked, r, L)
        axes.append((xs, at(lo), at(hi), at(mid), inward[edge], keep))
    (xs1, lo1, hi1, mid1, n1, keep1), (xs2, lo2, hi2, mid2, n2, keep2) = axes
    shape = (len(lo1), len(lo2))
    ok = keep1[:, None] & keep2[None, :]
    N1, N2 = (
        np.broadcast_to(n1[:, None, :], (*shape, 2)),
        np.broadcast_to(n2[None, :, :], (*shape, 2)),
    )
    want = {"squeeze": SQUEEZE, "stretch": STRETCH}.get(mode)
    for pa, pb in ((lo1, lo2), (lo1, hi2), (hi1, lo2), (hi1, hi2), (mid1, mid2)):
        P1 = np.broadcast_to(pa[:, None, :], (*shape, 2))
        P2 = np.broadcast_to(pb[None, :, :], (*shape, 2))
        ok &= wrench_force_closure(P1, N1, P2, N2, alpha)
        if want is not None:
            ok &= geometric_force_closure(P1, N1, P2, N2, alpha) == want
        if max_width is not None:
            d = P1 - P2
            ok &= np.hypot(d[..., 0], d[..., 1]) <= max_width
    return histogram_best(ok, xs1, xs2)


def histogram_best(ok: np.ndarray, xs: np.ndarray, ys: np.ndarray) -> dict[str, float]:
    """Best all-True rectangle (area and square) of a boolean grid of cells ``xs`` x ``ys``."""
    from support import _histogram_best

    return _histogram_best(ok, xs, ys)


# ---------------------------------------------------------------- orthogonal polygons


def _faces(geometry) -> list[tuple[int, float, float, float, float]]:
    """The maximal straight sides of an axis-parallel polygon.

    Each as ``(axis, c, lo, hi, inward)``: the side lies on the line where
    coordinate ``1 - axis`` is ``c`` and runs over ``[lo, hi]`` along
    coordinate ``axis``; ``inward`` is the sign of its inward normal's
    component (along coordinate ``1 - axis``).
    """
    from shapely.geometry.polygon import orient

    out = []
    for part in geometry_parts(geometry):
        part = orient(part, 1.0)  # material on the left of every ring
        for ring in [part.exterior, *part.interiors]:
            v = np.asarray(ring.coords)[:-1]
            seg = np.roll(v, -1, axis=0) - v
            keep = np.hypot(seg[:, 0], seg[:, 1]) > 0
            v, seg = v[keep], seg[keep]
            axis = np.where(seg[:, 0] != 0, 0, 1)
            assert np.all((seg[:, 0] == 0) | (seg[:, 1] == 0)), "not an axis-parallel polygon"
            sign = np.sign(seg[np.arange(len(seg)), axis])
            n = len(v)
            # merge consecutive sides of one direction into one face
            starts = [k for k in range(n) if (axis[k], sign[k]) != (axis[k - 1], sign[k - 1])]
            for a, k in enumerate(starts):
                end = starts[(a + 1) % len(starts)]
                ks = [(k + m) % n for m in range((end - k) % n or n)]
                ax = int(axis[k])
                along = [v[q][ax] for q in ks] + [v[(ks[-1] + 1) % n][ax]]
                c = float(v[k][1 - ax])
                # the inward normal is the tangent turned counter-clockwise
                t = np.zeros(2)
                t[ax] = sign[k]
                inward = float(np.sign(np.array([-t[1], t[0]])[1 - ax]))
                out.append((ax, c, float(min(along)), float(max(along)), inward))
    return out


def _band_best(A, B, t: float, criterion: str) -> float:
    """Best ``|I| |J|`` (or ``min``) for ``I`` in ``A``, ``J`` in ``B`` with ``|x - x'| <= t``.

    With ``p = |I|``, ``q = |J|``: feasible exactly when ``p <= |A|``,
    ``q <= |B|`` and ``p + q <= M``, ``M = min(2 t, t + A1 - B0, t + B1 - A0)``
    (the pairs ``(max I, min J)`` and ``(min I, max J)`` are the farthest apart).
    """
    LA, LB = A[1] - A[0], B[1] - B[0]
    M = min(2.0 * t, t + A[1] - B[0], t + B[1] - A[0])
    if M <= 0 or LA <= 0 or LB <= 0:
        return 0.0
    if criterion == "square":
        return min(LA, LB, 0.5 * M)
    if M >= LA + LB:
        return LA * LB
    p = min(max(0.5 * M, M - LB, 0.0), LA, M)
    return p * (M - p)


def orthogonal_optimum(
    geometry, half_angle_deg: float, criterion: str, max_width: float | None = None,
    mode: str = "both", scale: float = 1.0,
) -> float:  # fmt: skip
    """The exact optimum of an axis-parallel polygon below 45 degrees, in closed form.

    Below 45 degrees two contacts can only hold when their inward normals are
    opposite, so every grasp squeezes or stretches across two facing sides
    ``h`` apart (squeeze when each lies on the other's inward side), and a
    region cannot turn a corner. Two contacts on such sides, ``x`` and ``x'``
    along them, hold when ``|x - x'| < h tan(alpha)`` and are within the
    opening ``W`` when ``|x - x'| <= sqrt(W^2 - h^2)``: a band, whose best
    pair of intervals is :func:`_band_best`. Independent of icropt: only the
    polygon's coordinates are read. ``W - h`` is formed first, exact
    (Sterbenz) where ``W`` is close to ``h``.

    ``scale``: the optimum of the polygon scaled by this factor (an integer:
    exactly) and turned by any angle, under ``max_width`` (the image of an
    axis-parallel polygon under a similarity, e.g. with integer coordinates).
    """
    assert half_angle_deg < 45
    tan = float(np.tan(np.deg2rad(half_angle_deg)))
    faces = [(ax, c * scale, lo * scale, hi * scale, i) for ax, c, lo, hi, i in _faces(geometry)]
    best = 0.0
    for k, (ax, c, lo, hi, inward) in enumerate(faces):
        for ax2, c2, lo2, hi2, inward2 in faces[k + 1 :]:
            if ax2 != ax or inward2 != -inward or c2 == c:
                continue
            squeeze = (c2 - c) * inward > 0
            if mode == ("stretch" if squeeze else "squeeze"):
                continue
            h = abs(c2 - c)
            t = h * tan
            if max_width is not None:
                if max_width < h:
                    continue
                t = min(t, float(np.sqrt((max_width - h) * (max_width + h))))
            best = max(best, _band_best((lo, hi), (lo2, hi2), t, criterion))
    return best


def face_distances(geometry, scale: float = 1.0) -> list[float]:
    """The distances between facing sides of an axis-parallel polygon (sorted, distinct),
    scaled by ``scale`` (as :func:`orthogonal_optimum`)."""
    faces = _faces(geometry)
    out = set()
    for k, (ax, c, _, _, inward) in enumerate(faces):
        for ax2, c2, _, _, inward2 in faces[k + 1 :]:
            if ax2 == ax and inward2 == -inward and c2 != c:
                out.add(abs(c2 * scale - c * scale))
    return sorted(out)


def inset_rtol(res: icropt.ICR) -> float:
    """How far below the exact optimum the documented inset may put a result (relative).

    ``docs/algorithms.md`` ("From the rectangle to the regions"): each end of each
    side moves inwards by a relative ``1e-10`` of the side, at least four ulps of
    twice its ring's length and at least four ulps of the object's largest
    coordinate over ``cos(alpha)`` (what survives rounding the points; taken here
    on the input coordinates, never below the solver's local ones).
    """
    lengths = ring_lengths(res)
    far = float(np.abs(np.asarray(res.geometry.bounds)).max())
    floor = 4.0 * float(np.spacing(far)) / max(math.cos(math.radians(res.half_angle_deg)), 1e-3)
    per_side = [
        2.0
        * max(1e-10, 4.0 * float(np.spacing(2.0 * lengths[r.ring])) / r.length, floor / r.length)
        * (1 + 1e-6)
        for r in res.regions
    ]
    return sum(per_side) if res.criterion == "area" else max(per_side)
