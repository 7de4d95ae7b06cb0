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
  (:mod:`icropt.width_ranges`).

This module holds the geometry, for the pieces stage and for the per-range
program (:mod:`icropt.width_ranges`): the corners' cones written so that a
limit nearly tangent to G keeps its digits (:func:`corner_cone`), the sides'
vertices' intervals (:func:`segment_interval`), and the exact test of the
returned regions against the limit (:func:`beyond_width`).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "beyond_width",
    "corner_cone",
    "corner_margins",
    "piece_min_distance",
    "segment_interval",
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
        s2u = -(t1[:, 0] * -D[:, 1] - t1[:, 1] * -D[:, 0]) / det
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
    :data:`NEAR_TANGENCY` of ``W`` and the edge's end ``p1`` is given,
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


#: Where ``W - h`` is below this fraction of ``W``, :func:`corner_cone` and
#: :func:`segment_interval` compute it exactly from the vertices
#: (:func:`icropt.geometry.gap_to_line`) instead of from the float unit normal.
NEAR_TANGENCY = 1e-6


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
    small term. Near tangency (``W - h`` below :data:`NEAR_TANGENCY` of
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
