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

This module holds the geometry, for the pieces stage; the per-range program
is in :mod:`icropt.width_ranges`.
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


def segment_interval(p0: np.ndarray, t: np.ndarray, q: np.ndarray, width: float):
    """Parameters ``u`` with ``|p0 + u t - q| <= W`` (unit ``t``), as ``(lo, hi)``.

    ``lo > hi`` where no point qualifies. Vectorised over the leading axis.

    The half-width of the interval is ``sqrt(W^2 - h^2)`` with ``h`` the
    distance of ``q`` from the line, written as ``(W - |h|) (W + |h|)``: no
    term of size ``W^2`` cancels, so an interval only just wider than a point
    (``W`` a relative 1e-9 above ``h``) keeps its precision (exact for lines
    along the axes).
    """
    e = p0 - q
    b = e[..., 0] * t[..., 0] + e[..., 1] * t[..., 1]
    h = np.abs(t[..., 0] * e[..., 1] - t[..., 1] * e[..., 0])
    disc = (width - h) * (width + h)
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
    from its end nearer to the reference, so ``u``'s constant term is one
    difference ``W - |h|`` of two close numbers, exact (Sterbenz) where ``h``,
    a vertex's distance from the frame edge's line, is: for edges along the
    axes. Near tangency (``W`` a relative 1e-9 above a face distance) this is
    what keeps the program well conditioned, where ``W - |d|`` would lose all
    its digits to rounding.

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
    P, t1, n1 = ring1.vertices[e1], ring1.tangents[e1], ring1.normals[e1]
    Q, t2, n2 = ring2.vertices[e2], ring2.tangents[e2], ring2.normals[e2]
    l1, l2 = float(ring1.edge_lengths[e1]), float(ring2.edge_lengths[e2])
    d = P + x * t1 - Q - y * t2
    if abs(d @ t1) <= abs(d @ t2):
        # frame of edge 1: n1.t1 = 0 exactly, so n1.d depends on y alone
        if y > 0.5 * l2:
            Q, yb = ring2.vertices[(e2 + 1) % ring2.n], l2
        else:
            yb = 0.0
        base, dy = P - Q, y - yb
        dn = base @ n1 - dy * (t2 @ n1)
        sigma = 1.0 if dn >= 0 else -1.0
        gap = (width - sigma * (base @ n1)) + sigma * dy * (t2 @ n1)
        u = (gap, 0.0, sigma * (t2 @ n1))
        w = (width + sigma * dn, 0.0, -sigma * (t2 @ n1))
        v = (base @ t1 + x * (t1 @ t1) - dy * (t2 @ t1), t1 @ t1, -(t2 @ t1))
    else:
        # frame of edge 2: n2.t2 = 0 exactly, so n2.d depends on x alone
        if x > 0.5 * l1:
            P, xb = ring1.vertices[(e1 + 1) % ring1.n], l1
        else:
            xb = 0.0
        base, dx = P - Q, x - xb
        dn = base @ n2 + dx * (t1 @ n2)
        sigma = 1.0 if dn >= 0 else -1.0
        gap = (width - sigma * (base @ n2)) - sigma * dx * (t1 @ n2)
        u = (gap, -sigma * (t1 @ n2), 0.0)
        w = (width + sigma * dn, sigma * (t1 @ n2), 0.0)
        v = (base @ t2 + dx * (t1 @ t2) - y * (t2 @ t2), t1 @ t2, -(t2 @ t2))
    return np.array([u, w, v], dtype=float)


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
