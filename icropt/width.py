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

__all__ = ["corner_margins", "piece_min_distance", "segment_interval"]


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
    """
    e = p0 - q
    b = np.einsum("...d,...d->...", e, t)
    c = np.einsum("...d,...d->...", e, e) - width * width
    disc = b * b - c
    root = np.sqrt(np.maximum(disc, 0.0))
    lo = np.where(disc >= 0, -b - root, np.inf)
    hi = np.where(disc >= 0, -b + root, -np.inf)
    return lo, hi
