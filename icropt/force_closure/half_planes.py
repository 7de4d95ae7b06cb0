"""The two-finger force-closure condition as the solver uses it: per edge pair, the
angular window of the friction cones and the two half-planes of the graspable piece.

Two contacts on edges ``i`` and ``j`` can be in force closure only when the inward
normal of ``i`` and the outward normal of ``j`` are less than ``2 alpha`` apart
(paper, section III-A): sorting the normals by angle gives, per edge, a window of
candidate partners (:func:`candidate_pairs`, counted without forming them by
:func:`count_candidate_pairs`, their cells' area by :func:`candidate_area`).
Within a candidate cell, the contacts ``(s, s')`` (arc lengths along the two
edges) are in force closure exactly where two affine functions are positive
(:func:`half_planes`, from the per-edge tables of :func:`edge_tables`);
``docs/algorithms.md``, section 1, derives them. :mod:`icropt.cells` turns
them into the pieces G_ij; the point checkers of
:mod:`icropt.force_closure.checks` are independent of this module (the tests
compare the two).
"""

from __future__ import annotations

import numpy as np

from ..geometry import Ring
from ..interval_sets import ragged_ranges
from ..tolerances import CONE_OVERLAP_ATOL, WINDOW_ATOL

__all__ = [
    "cone_windows",
    "candidate_pairs",
    "count_candidate_pairs",
    "candidate_area",
    "edge_table",
    "edge_tables",
    "half_planes",
]


def _angles(v: np.ndarray) -> np.ndarray:
    return np.arctan2(v[:, 1], v[:, 0])


def cone_windows(ring1: Ring, ring2: Ring, alpha: float):
    """Sorted outward normals of ring2 and, per edge of ring1, its window in them."""
    th1 = _angles(ring1.normals)
    th2 = _angles(-ring2.normals)
    order = np.argsort(th2, kind="stable")
    s = th2[order]
    n2 = s.shape[0]
    # three periods so that every window is one contiguous slice
    ext = np.concatenate([s - 2 * np.pi, s, s + 2 * np.pi])
    idx = np.concatenate([order, order, order])
    width = min(2 * alpha + WINDOW_ATOL, np.pi)
    lo = np.searchsorted(ext, th1 - width, side="left")
    hi = np.searchsorted(ext, th1 + width, side="right")
    hi = np.minimum(hi, lo + n2)
    if ring1.blocked.any():
        hi = np.where(ring1.blocked, lo, hi)
    return idx, lo, hi


def count_candidate_pairs(ring1: Ring, ring2: Ring, alpha: float) -> int:
    """Upper bound on the number of pairs :func:`candidate_pairs` returns.

    Counts the angular windows without forming the pairs: O(n log n') time.
    It exceeds the exact count only by pairs within rounding of the cones'
    edges (and by same-edge pairs when alpha is within :data:`~icropt.tolerances.WINDOW_ATOL`
    of 90 degrees).
    """
    if alpha <= 0:
        return 0
    _, lo, hi = cone_windows(ring1, ring2, alpha)
    return int(np.sum(hi - lo))


def candidate_area(ring1: Ring, ring2: Ring, alpha: float) -> float:
    """Total area of the cells of all candidate pairs: no rectangle in G is larger.

    O(n log n'): per edge of ring1, the lengths of its angular window of ring2's
    edges, from prefix sums (no pair is formed). An upper bound on G's area,
    hence on every rectangle of the ring pair (a rectangle shorter than the
    rings never overlaps itself across the periods).
    """
    if alpha <= 0:
        return 0.0
    idx, lo, hi = cone_windows(ring1, ring2, alpha)
    lengths = ring2.edge_lengths[idx]
    if ring2.blocked.any():
        lengths = np.where(ring2.blocked[idx], 0.0, lengths)
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    per_edge = cum[hi] - cum[lo]
    l1 = np.where(ring1.blocked, 0.0, ring1.edge_lengths)
    return float(np.dot(l1, per_edge))


def candidate_pairs(
    ring1: Ring,
    ring2: Ring,
    alpha: float,
    edges: slice | None = None,
    windows=None,
    above: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Edge pairs whose friction cones can oppose each other.

    G_ij is empty unless the inward normal of edge i and the outward normal
    of edge j are less than ``2 alpha`` apart (paper, section III-A). Sorting
    the normals by angle gives, for every i, a circular window of such j.
    Blocked edges (outside the allowed boundary) take part in no pair.

    Parameters
    ----------
    ring1, ring2 : Ring
    alpha : float
        Friction half-angle in radians.
    edges : slice, optional
        Only the edges ``i`` of ring1 in this range.
    windows : tuple, optional
        The result of the windows computation, when already made.
    above : bool, optional
        Only the pairs with ``j > i`` (on one ring, the others are their mirror
        images).

    Returns
    -------
    i, j : (k,) ndarray of int
        Candidate pairs, sorted by i then by angle of j.

    Notes
    -----
    O(n log n' + k) time for k candidate pairs.
    """
    idx, lo, hi = cone_windows(ring1, ring2, alpha) if windows is None else windows
    first = 0
    if edges is not None:
        first = edges.indices(lo.shape[0])[0]
        lo, hi = lo[edges], hi[edges]
    counts = hi - lo
    ii = np.repeat(np.arange(first, first + lo.shape[0]), counts)
    jj = idx[ragged_ranges(lo, counts)]
    # exact test: the cones overlap, i.e. angle(n_i, -n'_j) < 2 alpha - atol
    # chord test |n_i - m_j| < 2 sin(gap / 2), accurate even for tiny angles
    # (a cosine test would round cos(2 alpha) to 1 below alpha ~ 1e-8)
    gap = min(2 * alpha - CONE_OVERLAP_ATOL, np.pi)
    n1, n2 = ring1.normals, ring2.normals
    cx = n1[ii, 0] + n2[jj, 0]
    cy = n1[ii, 1] + n2[jj, 1]
    if gap > 0:
        keep = cx * cx + cy * cy < (2 * np.sin(gap / 2)) ** 2
    else:
        keep = np.zeros(ii.shape, dtype=bool)
    if ring1 is ring2:
        keep &= ii != jj
    if above:
        keep &= jj > ii
    if ring2.blocked.any():
        keep &= ~ring2.blocked[jj]
    return ii[keep], jj[keep]


def edge_table(ring: Ring, alpha: float, outward: bool) -> np.ndarray:
    """Per-edge columns used by :func:`half_planes`, one contiguous row each.

    Rows: normal (x, y), normal turned by -alpha (x, y), turned by +alpha
    (x, y), tangent (x, y), start vertex (x, y). The normal is the inward one,
    or the outward one when ``outward``.
    """
    n = -ring.normals if outward else ring.normals
    c, s = np.cos(alpha), np.sin(alpha)
    nx, ny = n[:, 0], n[:, 1]
    return np.ascontiguousarray(
        np.stack(
            [
                nx,
                ny,
                c * nx + s * ny,
                -s * nx + c * ny,
                c * nx - s * ny,
                s * nx + c * ny,
                ring.tangents[:, 0],
                ring.tangents[:, 1],
                ring.vertices[:, 0],
                ring.vertices[:, 1],
            ]
        )
    )


def edge_tables(ring1: Ring, ring2: Ring, alpha: float):
    """The tables of :func:`edge_table` for finger 1's ring (inward normals) and finger
    2's (outward normals), the first two arguments of :func:`half_planes`."""
    return edge_table(ring1, alpha, outward=False), edge_table(ring2, alpha, outward=True)


def half_planes(table1: np.ndarray, table2: np.ndarray, i: np.ndarray, j: np.ndarray):
    """The two lines bounding the double cone of ``C_i cap -C'_j``, in (s, s2).

    With ``m = -n'_j`` at angle ``delta`` from ``n_i`` (|delta| < 2 alpha), the
    cone ``C_i cap -C'_j`` spans from ray ``b1`` (the later of ``n_i`` and ``m``
    turned by ``-alpha``) to ray ``b2`` (the earlier of both turned by
    ``+alpha``). Returns ``g1 = cross(b1, d)`` and ``g2 = cross(d, b2)`` as
    coefficient triples ``(A, B, C)`` of ``A s + B s2 + C`` for
    ``d(s, s2) = D + s2 t2 - s t1``; squeezing grasps have both positive.
    ``table1`` and ``table2`` are the rings' edge tables (inward normals for
    the first ring, outward for the second).
    """
    e1 = table1[:, i]
    e2 = table2[:, j]
    n1x, n1y, mi1x, mi1y, pl1x, pl1y, t1x, t1y, v1x, v1y = e1
    mx, my, mi2x, mi2y, pl2x, pl2y, t2x, t2y, v2x, v2y = e2
    ccw = (n1x * my - n1y * mx) > 0  # delta > 0
    b1x = np.where(ccw, mi2x, mi1x)
    b1y = np.where(ccw, mi2y, mi1y)
    b2x = np.where(ccw, pl1x, pl2x)
    b2y = np.where(ccw, pl1y, pl2y)
    dx = v2x - v1x
    dy = v2y - v1y
    g1 = (b1y * t1x - b1x * t1y, b1x * t2y - b1y * t2x, b1x * dy - b1y * dx)
    g2 = (b2x * t1y - b2y * t1x, b2y * t2x - b2x * t2y, b2y * dx - b2x * dy)
    return g1, g2
