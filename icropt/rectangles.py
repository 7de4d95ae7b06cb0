"""Interior grid vertices of G and the maximal rectangles they form.

A grid vertex ``(col_arc[v], row_arc[w])`` is *interior* when the four pieces
around it contain it. A cell range ``[a..b] x [c..d]`` with ``a < b`` and
``c < d`` holds a rectangle touching all its cells exactly when every grid
vertex strictly inside it is interior, so the feasible ranges are the
all-interior rectangles of the vertex grid; :func:`maximal_rectangles` lists
the maximal ones.
"""

from __future__ import annotations

import numpy as np

from .cspace import ConfigurationSpace

__all__ = ["interior_vertices", "maximal_rectangles", "unique_rows", "LL", "LR", "UL", "UR"]

#: Corner order of :meth:`ConfigurationSpace.corner_in`.
LL, LR, UL, UR = 0, 1, 2, 3


def interior_vertices(sp: ConfigurationSpace) -> tuple[np.ndarray, np.ndarray]:
    """Grid vertices contained in all four pieces around them.

    Parameters
    ----------
    sp : ConfigurationSpace

    Returns
    -------
    v, w : (k,) ndarray of int
        Vertex column and row (vertex ``(v, w)`` is the point
        ``(col_arc[v], row_arc[w])``), sorted by (v, w).
    """
    stride = sp.nrows + 1
    common = None
    # each corner's vertex keys are sorted because the pieces are sorted by
    # (col, row); intersecting sorted runs is a linear merge
    for corner, dv, dw in ((LL, 0, 0), (LR, 1, 0), (UL, 0, 1), (UR, 1, 1)):
        inside = sp.corner_in(corner)
        key = (sp.col[inside] + dv) * stride + sp.row[inside] + dw
        common = key if common is None else np.intersect1d(common, key, assume_unique=True)
    return common // stride, common % stride


def _nearest_smaller(h: np.ndarray, seg: np.ndarray, direction: int) -> np.ndarray:
    """Index of the nearest element with smaller h in the same segment, or -1.

    Pointer jumping, vectorised: every element follows the chain of its
    neighbours' answers until it finds a smaller value.
    """
    n = h.shape[0]
    idx = np.arange(n)
    nb = idx + direction
    valid = (nb >= 0) & (nb < n)
    nb = np.where(valid, nb, -1)
    same = np.zeros(n, dtype=bool)
    same[valid] = seg[nb[valid]] == seg[valid]
    p = np.where(same, nb, -1)
    # only elements still looking move; an element that found its answer
    # keeps it, and others may jump through it
    active = np.flatnonzero(p >= 0)
    while active.size:
        q = p[active]
        move = h[q] >= h[active]
        active = active[move]
        p[active] = p[q[move]]
        active = active[p[active] >= 0]
    return p


def maximal_rectangles(v: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Maximal all-ones rectangles of a sparse binary grid.

    Parameters
    ----------
    v, w : (k,) ndarray of int
        Coordinates of the ones, sorted by (v, w).

    Returns
    -------
    (r, 4) ndarray of int
        ``(v1, v2, w1, w2)``: the rectangles ``[v1..v2] x [w1..w2]``; every
        all-ones rectangle lies inside at least one of them.

    Notes
    -----
    The histogram method: for each one, the widest rectangle whose top row is
    that one's row and whose height is that one's downward run. O(k log k)
    time for k ones, vectorised.
    """
    if v.shape[0] == 0:
        return np.zeros((0, 4), dtype=np.int64)
    # downward run lengths within each column (input sorted by v then w)
    brk = np.ones(v.shape[0], dtype=bool)
    brk[1:] = (v[1:] != v[:-1]) | (w[1:] != w[:-1] + 1)
    start = np.maximum.accumulate(np.where(brk, np.arange(v.shape[0]), 0))
    height = np.arange(v.shape[0]) - start + 1
    # by rows: segments of consecutive ones
    order = np.lexsort((v, w))
    vv, ww, hh = v[order], w[order], height[order]
    sbrk = np.ones(vv.shape[0], dtype=bool)
    sbrk[1:] = (ww[1:] != ww[:-1]) | (vv[1:] != vv[:-1] + 1)
    seg = np.cumsum(sbrk)
    left = _nearest_smaller(hh, seg, -1)
    right = _nearest_smaller(hh, seg, +1)
    seg_start = np.maximum.accumulate(np.where(sbrk, np.arange(vv.shape[0]), 0))
    ebrk = np.ones(vv.shape[0], dtype=bool)
    ebrk[:-1] = sbrk[1:]
    seg_end = np.minimum.accumulate(np.where(ebrk, np.arange(vv.shape[0]), vv.shape[0])[::-1])[::-1]
    v1 = np.where(left >= 0, vv[np.maximum(left, 0)] + 1, vv[seg_start])
    v2 = np.where(right >= 0, vv[np.maximum(right, 0)] - 1, vv[seg_end])
    rects = np.column_stack([v1, v2, ww - hh + 1, ww])
    top = int(max(rects.max(), 0)) + 2
    return unique_rows(rects, np.full(4, top))


def unique_rows(x: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Unique rows of a non-negative int array, via one combined int64 key."""
    if x.shape[0] == 0:
        return x
    key = np.zeros(x.shape[0], dtype=np.int64)
    for k in range(x.shape[1]):
        key = key * int(bounds[k]) + x[:, k]
    _, first = np.unique(key, return_index=True)
    return x[np.sort(first)]
