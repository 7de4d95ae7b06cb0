"""The gripper's maximum opening: every contact pair at most W apart.

For contacts ``p = v_i + s t_i`` on edge i and ``p' = v'_j + s' t'_j`` on edge
j the squared distance ``|p - p'|^2`` is a convex quadratic of ``(s, s')``, so
each piece G_ij cut by the width limit is still convex (no longer polygonal),
and the largest distance over a rectangle's part in a cell is at one of that
part's corners. Hence (``docs/algorithms.md``, section 3):

* a cell whose four corners are strictly within W is within W everywhere; the
  optimiser's combinatorics (interior vertices, special cells, trims) run on
  corner values that include the width margin ``W - |p - p'|``;
* for a fixed cell range the rectangle is within W exactly when its four
  corners and the grid vertices on its sides are: the sides' vertices give
  intervals for one coordinate each, the four corners one second-order cone
  each -- two of them couple the lower-left and the upper-right corner. The
  best rectangle of the range is then a small second-order cone program
  (:mod:`icropt.two_finger.width_programs`).

This module holds the geometry, for the pieces stage and for the per-range
program (:mod:`icropt.two_finger.width_programs`): the corners' cones written so that a
limit nearly tangent to G keeps its digits (:func:`corner_cone`), the sides'
vertices' intervals (:func:`segment_interval`), and the exact test of the
returned regions against the limit (:func:`beyond_width`); and for pictures and
``icropt gspace --format json`` the limit's exact curve in ``(u, u')``
(:func:`width_limit_curve`, re-exported by :mod:`icropt.plotting`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry import box

from .errors import ParameterError
from .tolerances import NEAR_TANGENCY, PARALLEL_ATOL

__all__ = [
    "beyond_width",
    "corner_cone",
    "corner_margins",
    "piece_min_distance",
    "segment_interval",
    "width_limit_curve",
]


def _deltas(ring1, ring2, i, j):
    """``v_i - v'_j`` and the two tangents, per pair."""
    return ring1.vertices[i] - ring2.vertices[j], ring1.tangents[i], ring2.tangents[j]


def corner_margins(ring1, ring2, i, j, width: float) -> np.ndarray:
    """``W - |p - p'|`` at the four corners (LL, LR, UL, UR) of cells ``(i, j)``, (k, 4)."""
    D, t1, t2 = _deltas(ring1, ring2, i, j)
    l1 = ring1.edge_lengths[i][:, None]
    l2 = ring2.edge_lengths[j][:, None]
    out = []
    for s, s2 in ((0.0, 0.0), (l1, 0.0), (0.0, l2), (l1, l2)):
        d = D + s * t1 - s2 * t2
        out.append(width - np.hypot(d[:, 0], d[:, 1]))
    return np.column_stack(out)


def piece_min_distance(ring1, ring2, i, j, poly: np.ndarray, count: np.ndarray) -> np.ndarray:
    """Smallest ``|p - p'|`` over each piece polygon (local coordinates), (k,).

    The minimum of a convex quadratic over a convex polygon is at a vertex, on
    an edge where the gradient is normal to it, or at the unconstrained
    minimiser when that lies inside.
    """
    D, t1, t2 = _deltas(ring1, ring2, i, j)
    k, m, _ = poly.shape

    def dist(s, s2):
        d = D[:, None, :] + s[..., None] * t1[:, None, :] - s2[..., None] * t2[:, None, :]
        return np.hypot(d[..., 0], d[..., 1])

    s, s2 = poly[..., 0], poly[..., 1]
    best = dist(s, s2).min(axis=1)
    nxt = np.roll(poly, -1, axis=1)
    # the minimiser along each edge a + u (b - a), u in [0, 1]
    ds, ds2 = nxt[..., 0] - s, nxt[..., 1] - s2
    dir_ = ds[..., None] * t1[:, None, :] - ds2[..., None] * t2[:, None, :]
    base = D[:, None, :] + s[..., None] * t1[:, None, :] - s2[..., None] * t2[:, None, :]
    nn = np.einsum("kmd,kmd->km", dir_, dir_)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.clip(-np.einsum("kmd,kmd->km", base, dir_) / nn, 0.0, 1.0)
    u = np.where(nn > 0, u, 0.0)
    d = base + u[..., None] * dir_
    best = np.minimum(best, np.hypot(d[..., 0], d[..., 1]).min(axis=1))
    # the unconstrained minimiser: p - p' = 0 when the edges are not parallel
    det = -t1[:, 0] * t2[:, 1] + t1[:, 1] * t2[:, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        # solve s t1 - s2 t2 = -D
        su = (-D[:, 0] * -t2[:, 1] + D[:, 1] * -t2[:, 0]) / det
        s2u = (t1[:, 0] * -D[:, 1] - t1[:, 1] * -D[:, 0]) / det
    inside = np.isfinite(su) & np.isfinite(s2u)
    if np.any(inside):
        # point in convex polygon: same side of every edge (counter-clockwise)
        px, py = np.where(inside, su, 0.0)[:, None], np.where(inside, s2u, 0.0)[:, None]
        cross = ds * (py - s2) - ds2 * (px - s)
        live = np.arange(m)[None, :] < count[:, None]
        inside &= np.all((cross >= 0) | ~live, axis=1)
        best = np.where(inside, 0.0, best)
    return best


def segment_interval(p0: np.ndarray, t: np.ndarray, q: np.ndarray, width: float, p1=None):
    """Parameters ``u`` with ``|p0 + u t - q| <= W`` (unit ``t``), as ``(lo, hi)``.

    ``lo > hi`` where no point qualifies. Vectorised over the leading axis of
    ``q`` (``p0`` and ``t`` one edge's start and tangent, ``p1`` its end).

    The half-width of the interval is ``sqrt(W^2 - h^2)`` with ``h`` the
    distance of ``q`` from the line, written as ``(W - |h|) (W + |h|)``: no
    term of size ``W^2`` cancels. Where ``W - |h|`` is below
    :data:`~icropt.tolerances.NEAR_TANGENCY` of ``W`` and the edge's end ``p1`` is given,
    ``W^2 - h^2`` is computed from the vertices exactly
    (:func:`icropt.geometry.gap_to_line`): an interval only just wider than a
    point (``W`` a relative 1e-9 above ``h``) keeps its precision on any side.
    """
    from .geometry import gap_to_line

    e = p0 - q
    b = e[..., 0] * t[..., 0] + e[..., 1] * t[..., 1]
    h = np.abs(t[..., 0] * e[..., 1] - t[..., 1] * e[..., 0])
    disc = (width - h) * (width + h)
    if p1 is not None:
        near = np.flatnonzero(np.abs(width - h) < NEAR_TANGENCY * width)
        for k in near:
            disc[k] = gap_to_line(width, p0, p1, q[k]) * (width + h[k])
    root = np.sqrt(np.maximum(disc, 0.0))
    lo = np.where(disc >= 0, -b - root, np.inf)
    hi = np.where(disc >= 0, -b + root, -np.inf)
    return lo, hi


def corner_cone(ring1, e1: int, x: float, ring2, e2: int, y: float, width: float):
    """``|p(x) - p'(y)| <= W`` for contacts on edges ``e1`` and ``e2``, as a rotated cone.

    Written in the frame of the edge whose line is most nearly perpendicular
    to ``d = p - p'`` at the reference ``(x, y)``: with that edge's unit
    normal ``n`` and tangent ``m``, ``|d|^2 = (n.d)^2 + (m.d)^2``, so the
    limit is ``u w >= v^2`` with ``u = W - sigma n.d``, ``w = W + sigma n.d``
    (both >= 0, ``sigma`` the sign of ``n.d``) and ``v = m.d``. ``n.d`` does
    not move along the frame edge, and the other edge's contact is measured
    from its end nearer to the reference, so ``u``'s constant term is
    ``W - h``, ``h`` that end's distance from the frame edge's line, and a
    small term. Near tangency (``W - h`` below :data:`~icropt.tolerances.NEAR_TANGENCY` of
    ``W``: ``W`` a relative 1e-9 above a face distance, say) both are
    computed from the vertices in exact arithmetic
    (:func:`icropt.geometry.gap_to_line`, :func:`~icropt.geometry.sine_between`),
    where ``W - |d|`` or a float unit normal would lose all of ``W - h`` to
    rounding; that keeps the program well conditioned and exact.

    Parameters
    ----------
    ring1, ring2 : Ring
    e1, e2 : int
        Solver edges of the two contacts (``p = v_e1 + x t_e1``,
        ``p' = v'_e2 + y t'_e2``).
    x, y : float
        The reference: local coordinates on the two edges.
    width : float
        W.

    Returns
    -------
    (3, 3) ndarray
        Rows ``u, w, v``, each ``(constant, d/dx, d/dy)``: the value at the
        reference and its (constant) derivatives.
    """
    from .geometry import gap_to_line, sine_between

    ends1 = ring1.vertices[e1], ring1.vertices[(e1 + 1) % ring1.n]
    ends2 = ring2.vertices[e2], ring2.vertices[(e2 + 1) % ring2.n]
    t1, t2 = ring1.tangents[e1], ring2.tangents[e2]
    d = ends1[0] + x * t1 - ends2[0] - y * t2
    if abs(d @ t1) <= abs(d @ t2):
        # frame of edge 1 (p = + its contact), the other contact p' = - edge 2's
        frame, other, f, o, sf = (ends1, t1, ring1.normals[e1]), (ends2, t2), x, y, 1.0
        lo = float(ring2.edge_lengths[e2])
    else:
        frame, other, f, o, sf = (ends2, t2, ring2.normals[e2]), (ends1, t1), y, x, -1.0
        lo = float(ring1.edge_lengths[e1])
    (A, B), tf, nf = frame
    (O0, O1), to = other
    # the other contact from its end nearer the reference: o = ob + do
    Ob, ob = (O1, lo) if o > 0.5 * lo else (O0, 0.0)
    do = o - ob
    so = -sf
    cn = sf * (nf @ (A - Ob))  # n.d at do = 0: +-(Ob's distance from the frame line)
    k = so * (nf @ to)  # d(n.d)/d(do): n.tf = 0, so n.d does not move with f
    dn = cn + k * do
    sigma = 1.0 if dn >= 0 else -1.0
    base_gap = width - sigma * cn
    if abs(base_gap) < NEAR_TANGENCY * width and sigma * cn > 0:
        base_gap = gap_to_line(width, A, B, Ob)
        k = so * sine_between(A, B, O0, O1)
    gap = base_gap - sigma * k * do
    u = (gap, -sigma * k)
    w = (width + sigma * dn, sigma * k)
    # v = m.d: m = tf, the frame contact adds sf f tf, the other so (ob + do) to
    v0 = tf @ (sf * A + so * Ob) + sf * f * (tf @ tf) + so * do * (tf @ to)
    v = (v0, sf * (tf @ tf), so * (tf @ to))  # d/df, d/do
    rows = []
    for const, *grad in (u, w, v):
        if len(grad) == 1:  # u and w move with the other contact only
            df, dd = 0.0, grad[0]
        else:
            df, dd = grad
        dx, dy = (df, dd) if sf > 0 else (dd, df)
        rows.append((const, dx, dy))
    return np.array(rows, dtype=float)


#: Dekker's splitting constant for float64: ``2**27 + 1``.
_SPLIT = 134217729.0


def _two_sum(a, b):
    """``a + b`` as ``(s, e)`` with ``s + e`` exact (Knuth)."""
    s = a + b
    bb = s - a
    return s, (a - (s - bb)) + (b - bb)


def _two_prod(a, b):
    """``a * b`` as ``(p, e)`` with ``p + e`` exact (Dekker, no fused multiply-add)."""
    p = a * b
    ca, cb = _SPLIT * a, _SPLIT * b
    ah, bh = ca - (ca - a), cb - (cb - b)
    al, bl = a - ah, b - bh
    return p, ((ah * bh - p) + ah * bl + al * bh) + al * bl


def beyond_width(p: np.ndarray, q: np.ndarray, width: float) -> np.ndarray:
    """Whether ``|p - q| > W``, decided on the floating-point points themselves.

    Parameters
    ----------
    p, q : (..., 2) ndarray
        Points, broadcast against each other.
    width : float
        W.

    Returns
    -------
    ndarray of bool
        ``|p - q|^2 - W^2 > 0``, that difference computed in double-double
        arithmetic (error-free sums and products): exact in sign unless it is
        within about 1e-30 of ``W^2``. ``hypot(p - q) > W`` would be decided
        by the rounding of a number next to ``W`` wherever a limit nearly
        tangent to the regions leaves them within a few ulps of it.

    Notes
    -----
    O(k) for k pairs, about twenty array operations.
    """
    dx, ex = _two_sum(p[..., 0], -q[..., 0])
    dy, ey = _two_sum(p[..., 1], -q[..., 1])
    xx, exx = _two_prod(dx, dx)
    yy, eyy = _two_prod(dy, dy)
    ww, eww = _two_prod(np.float64(width), np.float64(width))
    s, e1 = _two_sum(xx, yy)
    s, e2 = _two_sum(s, -ww)
    small = (e1 + e2) + (exx + eyy - eww) + (2.0 * (dx * ex + dy * ey) + (ex * ex + ey * ey))
    return s + small > 0


#: Points per ellipse arc of :func:`width_limit_curve` in one cell.
WIDTH_CURVE_POINTS = 65


#: Cells handled at once by :func:`width_limit_curve` (memory stays below ~100 MB).
WIDTH_CURVE_BLOCK = 1 << 20


def _box_min_distance(D, t1, t2, l1, l2) -> np.ndarray:
    """Smallest ``|D + s t1 - s' t2|`` over ``[0, l1] x [0, l2]``, per cell, (k,).

    The function is convex: its minimum is 0 where ``D + s t1 - s' t2 = 0``
    has a solution in the box, else on one of the box's four sides, where it
    is a one-dimensional convex quadratic (minimised by clamping).
    """
    best = np.full(D.shape[0], np.inf)
    for base, direction, length in (
        (D, t1, l1),  # s' = 0, s from 0 to l1
        (D - l2[:, None] * t2, t1, l1),  # s' = l2
        (D, -t2, l2),  # s = 0, s' from 0 to l2
        (D + l1[:, None] * t1, -t2, l2),  # s = l1
    ):
        u = np.clip(-np.einsum("kd,kd->k", base, direction), 0.0, length)
        q = base + u[:, None] * direction
        best = np.minimum(best, np.hypot(q[:, 0], q[:, 1]))
    det = -t1[:, 0] * t2[:, 1] + t1[:, 1] * t2[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        # s t1 - s' t2 = -D by Cramer's rule
        s = (-D[:, 0] * -t2[:, 1] + t2[:, 0] * -D[:, 1]) / det
        s2 = (t1[:, 0] * -D[:, 1] - t1[:, 1] * -D[:, 0]) / det
    inside = (det != 0) & (s >= 0) & (s <= l1) & (s2 >= 0) & (s2 <= l2)
    return np.where(inside, 0.0, best)


def _cell_curves(D, t1, t2, l1, l2, width: float, n: int) -> list[np.ndarray]:
    """The level set ``|D + s t1 - s' t2| = width`` in one cell ``[0, l1] x [0, l2]``.

    Non-parallel edges: ``q = D + s t1 - s' t2`` is an invertible affine map
    of ``(s, s')``, and the level set is the preimage of the circle
    ``|q| = width`` (an ellipse). The circle meets the cell's image, a
    parallelogram, in arcs between the points where it crosses the
    parallelogram's sides (roots of a quadratic per side); each arc inside is
    sampled at ``n`` angles from one crossing to the next, so every point
    returned lies on the curve. Parallel edges: two lines, clipped by shapely.
    Returns polylines in ``(s, s')``.
    """
    M = np.column_stack([t1, -t2])
    det = float(M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0])
    if abs(det) > PARALLEL_ATOL:
        cross = []
        for q0, d, length in (
            (D, t1, l1),
            (D - l2 * t2, t1, l1),
            (D, -t2, l2),
            (D + l1 * t1, -t2, l2),
        ):
            b = float(np.dot(q0, d))
            c = float(np.dot(q0, q0)) - width * width
            disc = b * b - c
            if disc < 0:
                continue
            root = np.sqrt(disc)
            for u in (-b - root, -b + root):
                if 0.0 <= u <= length:
                    q = q0 + u * d
                    cross.append(float(np.arctan2(q[1], q[0])))
        Minv = np.linalg.inv(M)

        def to_cell(theta):
            q = width * np.column_stack([np.cos(theta), np.sin(theta)])
            return (Minv @ (q - D).T).T

        def inside(theta) -> bool:
            st = to_cell(np.array([theta]))[0]
            return bool(0.0 <= st[0] <= l1 and 0.0 <= st[1] <= l2)

        if not cross:
            # the circle lies wholly inside the parallelogram, or wholly outside
            return [to_cell(np.linspace(-np.pi, np.pi, 4 * n))] if inside(0.0) else []
        angles = np.sort(np.array(cross))
        out = []
        for k, a in enumerate(angles):
            b = angles[k + 1] if k + 1 < len(angles) else angles[0] + 2 * np.pi
            if b - a <= 0.0 or not inside(0.5 * (a + b)):
                continue
            out.append(to_cell(np.linspace(a, b, n)))
        return out
    # parallel: t2 = sigma t1, |q|^2 = h^2 + (c + s - sigma s')^2
    sigma = float(np.sign(np.dot(t1, t2)))
    nrm = np.array([-t1[1], t1[0]])
    h, c = float(np.dot(D, nrm)), float(np.dot(D, t1))
    if width <= abs(h):
        return []
    r = np.sqrt(width * width - h * h)
    reach = l1 + l2 + abs(c) + r + 1.0
    cell = box(0.0, 0.0, l1, l2)
    out = []
    for rho in (r, -r):
        # c + s - sigma s' = rho  <=>  s' = sigma (c + s - rho)
        s = np.array([-reach, reach])
        piece = shapely.LineString(np.column_stack([s, sigma * (c + s - rho)])).intersection(cell)
        out.extend(
            np.asarray(seg.coords)
            for seg in shapely.get_parts(piece)
            if seg.geom_type == "LineString" and not seg.is_empty
        )
    return out


def width_limit_curve(geometry, rings: Sequence[int] = (0, 0), max_width: float = 1.0):
    """The curve ``|p(u) - p'(u')| = max_width`` over a ring pair's domain.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like or GraspObject
        The object.
    rings : (int, int)
        Finger 1's ring (``u``) and finger 2's ring (``u'``).
    max_width : float
        The opening limit W, > 0.

    Returns
    -------
    shapely MultiLineString
        The curve in ``(u, u')`` over ``[0, L] x [0, L']``, empty when no
        contact pair is exactly W apart: on one side of it the contacts are
        within W, on the other beyond.

    Raises
    ------
    icropt.errors.ParameterError
        For a bad ring pair or width.

    Notes
    -----
    Exact per cell: in the cell of edges ``(i, j)`` the contacts are
    ``p = v_i + s t_i`` and ``p' = v'_j + s' t'_j``, and ``p - p'`` is an
    affine map of ``(s, s')``, so the curve is the preimage of a circle of
    radius W (an ellipse; two lines for parallel edges). Its points are
    computed in closed form: where the circle crosses the cell's sides (a
    quadratic per side), and :data:`WIDTH_CURVE_POINTS` angles along each arc
    in between, so every vertex of the polyline lies on the curve. Only cells whose
    largest distance (at a corner, by convexity) exceeds W and whose smallest
    is below it are visited: O(n n') for the corners, then time in proportion
    to the cells the curve crosses.

    Examples
    --------
    >>> import icropt
    >>> from icropt.plotting import width_limit_curve
    >>> curve = width_limit_curve("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", (0, 0), 1.5)
    >>> curve.is_empty, curve.bounds[2] <= 6.0
    (False, True)
    """
    from ._checks import real_number
    from .geometry import GraspObject, grasp_object
    from .options import check_rings

    W = real_number("max_width", max_width)
    if not np.isfinite(W) or W <= 0:
        raise ParameterError(f"max_width must be a finite length > 0; got {max_width!r}")
    obj = geometry if isinstance(geometry, GraspObject) else grasp_object(geometry)
    r1, r2 = check_rings(rings)
    if not (0 <= r1 < len(obj.rings) and 0 <= r2 < len(obj.rings)):
        raise ParameterError(
            f"rings must hold ring numbers in 0..{len(obj.rings) - 1}; got {rings!r}"
        )
    ring1, ring2 = obj.rings[r1], obj.rings[r2]
    n1, n2 = ring1.n, ring2.n
    parts = []
    step = max(1, WIDTH_CURVE_BLOCK // max(n2, 1))
    for i0 in range(0, n1, step):
        i = np.repeat(np.arange(i0, min(n1, i0 + step)), n2)
        j = np.tile(np.arange(n2), len(i) // n2)
        D = ring1.vertices[i] - ring2.vertices[j]
        t1, t2 = ring1.tangents[i], ring2.tangents[j]
        l1, l2 = ring1.edge_lengths[i], ring2.edge_lengths[j]
        far = np.zeros(len(i))
        for a, b in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)):
            q = D + (a * l1)[:, None] * t1 - (b * l2)[:, None] * t2
            far = np.maximum(far, np.hypot(q[:, 0], q[:, 1]))
        near = _box_min_distance(D, t1, t2, l1, l2)
        for k in np.flatnonzero((far > W) & (near < W)):
            x0, y0 = ring1.arc[i[k]], ring2.arc[j[k]]
            for line in _cell_curves(D[k], t1[k], t2[k], l1[k], l2[k], W, WIDTH_CURVE_POINTS):
                # clip rounding: the cell's own box, exactly
                xy = np.column_stack(
                    [np.clip(line[:, 0], 0.0, l1[k]), np.clip(line[:, 1], 0.0, l2[k])]
                )
                parts.append(shapely.LineString(xy + (x0, y0)))
    return shapely.MultiLineString(parts) if parts else shapely.MultiLineString()
