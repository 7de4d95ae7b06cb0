"""Upper bounds that prune the two-finger search: of a cell range, and of a ring pair.

The optimiser (:mod:`icropt.two_finger.optimum`) evaluates a candidate only
while a bound on it beats the best value found, and the pipeline
(:func:`icropt.pipeline.search`) skips a ring pair whose bound cannot. Every
bound here is at least the value it bounds (``tests/test_two_finger_bounds.py``,
``tests/test_pipeline.py`` and the brute forces of :mod:`icropt.testing` check it):

* of a cell range ``[a..b] x [c..d]``: :func:`box_bound` (its box),
  :func:`trim_bound` (from the corner thresholds of two of its cells, valid
  for all its sub-ranges too), :func:`sides_bound` (sides within limits and a
  limit on their sum);
* of a ring pair, before or after its pieces are made: :func:`pair_bound`
  (the rings' lengths and the candidate cells' area), :func:`candidate_bound`
  and :func:`isolated_bound` (when no two cells share a side, a rectangle
  lies in one cell).
"""

from __future__ import annotations

import numpy as np

from ..cells import CellSet, local_polygons
from ..cspace import ConfigurationSpace
from ..force_closure.half_planes import candidate_area, candidate_pairs
from ..geometry import GraspObject
from ..tolerances import CORNER_RTOL, ISOLATED_MARGIN_RTOL

__all__ = [
    "box_bound",
    "sides_bound",
    "trim_bound",
    "cell_thresholds",
    "pair_bound",
    "candidate_bound",
    "isolated_bound",
    "CANDIDATE_BOUND_PAIRS",
]


def box_bound(sp: ConfigurationSpace, a, b, c, d, criterion: str) -> np.ndarray:
    """Upper bound of every rectangle inside the cells ``[a..b] x [c..d]``: their box."""
    w = sp.col_arc[b + 1] - sp.col_arc[a]
    h = sp.row_arc[d + 1] - sp.row_arc[c]
    return w * h if criterion == "area" else np.minimum(w, h)


def sides_bound(W, H, S, criterion: str) -> np.ndarray:
    """``max a b`` (area) or ``max min(a, b)`` (square) over ``0 <= a <= W``, ``0 <= b <= H``,
    ``a + b <= S``."""
    if criterion == "square":
        return np.maximum(np.minimum(np.minimum(W, H), 0.5 * S), 0.0)
    lo = np.maximum(S - H, 0.0)
    hi = np.minimum(W, S)
    x = np.clip(0.5 * S, lo, np.maximum(hi, lo))
    val = x * (S - x)
    return np.where(S >= W + H, W * H, np.where(hi >= lo, np.maximum(val, 0.0), 0.0))


def cell_thresholds(sp: ConfigurationSpace, col, row):
    """Corner thresholds of cells ``(col, row)``: ``(tx0, ty0, tx1, ty1)`` in extended coordinates.

    ``tx0``/``ty0``: where the lower line meets the cell's bottom / left edge
    (x0 / y0 can go no lower when the cell lies above / right of the
    rectangle's lower-left corner); ``tx1``/``ty1``: where the upper line meets
    its top / right edge. Full and empty cells, and lines that do not cut,
    give the cell's own edges.
    """
    X, Y = sp.col_arc, sp.row_arc
    tx0, ty0 = X[col].astype(float), Y[row].astype(float)
    tx1, ty1 = X[col + 1].astype(float), Y[row + 1].astype(float)
    k = sp.lookup(col, row)
    has = k >= 0
    if np.any(has):
        kk = k[has]
        c, r = col[has], row[has]
        L, U = sp.lower_of(kk), sp.upper_of(kk)
        w = X[c + 1] - X[c]
        h = Y[r + 1] - Y[r]
        with np.errstate(invalid="ignore", divide="ignore"):
            cut = L[:, 2] < -sp.tol
            tx0[has] = np.where(cut, np.minimum(X[c] - L[:, 2] / L[:, 0], X[c + 1]), X[c])
            ty0[has] = np.where(cut, np.minimum(Y[r] - L[:, 2] / L[:, 1], Y[r + 1]), Y[r])
            cut = U[:, 0] * w + U[:, 1] * h + U[:, 2] < -sp.tol
            x_top = np.maximum(X[c] - (U[:, 1] * h + U[:, 2]) / U[:, 0], X[c])
            y_right = np.maximum(Y[r] - (U[:, 0] * w + U[:, 2]) / U[:, 1], Y[r])
            tx1[has] = np.where(cut, x_top, X[c + 1])
            ty1[has] = np.where(cut, y_right, Y[r + 1])
    return tx0, ty0, tx1, ty1


def trim_bound(sp: ConfigurationSpace, a, b, c, d, criterion: str, trims: bool = True):
    """Upper bound of the best rectangle of range ``[a..b] x [c..d]`` and of its sub-ranges
    at least two cells wide and high (its trims).

    A sub-range either keeps a side or moves it inwards by at least one cell.
    Keeping the left column and the top row keeps the top-left cell in both:
    its lower line then bounds x0 (at its bottom edge) and its upper line y1
    (at its right edge); likewise the bottom-right cell bounds x1 and y0. Each
    of the 16 keep/move choices gives a box; the largest is the bound (with
    ``trims=False``, only the all-keep box: the range's own bound).
    ``a < b`` and ``c < d``, and so for the sub-ranges it bounds: the corner of
    the bottom-right cell at its top edge lies in a rectangle that goes on to
    the row above. A range one column wide or one row high is not bounded by
    it (the optimiser sweeps those apart). O(1) per range.
    """
    X, Y = sp.col_arc, sp.row_arc
    tl_x0, _, _, tl_y1 = cell_thresholds(sp, a, d)
    _, br_y0, br_x1, _ = cell_thresholds(sp, b, c)
    best = None
    choices = (True, False) if trims else (True,)
    for ka in choices:
        for kb in choices:
            for kc in choices:
                for kd in choices:
                    x0 = (np.maximum(X[a], tl_x0) if kd else X[a]) if ka else X[a + 1]
                    x1 = (np.minimum(X[b + 1], br_x1) if kc else X[b + 1]) if kb else X[b]
                    y0 = (np.maximum(Y[c], br_y0) if kb else Y[c]) if kc else Y[c + 1]
                    y1 = (np.minimum(Y[d + 1], tl_y1) if ka else Y[d + 1]) if kd else Y[d]
                    w = np.maximum(x1 - x0, 0.0)
                    h = np.maximum(y1 - y0, 0.0)
                    v = w * h if criterion == "area" else np.minimum(w, h)
                    best = v if best is None else np.maximum(best, v)
    return best


def pair_bound(obj: GraspObject, pair, alpha: float, criterion: str) -> float:
    """No rectangle of a ring pair is larger than its rings, nor than its candidate cells.

    The area of the cells of every candidate edge pair bounds G's area
    (:func:`icropt.force_closure.half_planes.candidate_area`), hence any rectangle in it: an object
    with many small holes has many ring pairs, most of which hold little.
    """
    r1, r2 = obj.rings[pair[0]], obj.rings[pair[1]]
    area = candidate_area(r1, r2, alpha)
    if criterion == "area":
        return min(r1.length * r2.length, area)
    return min(r1.length, r2.length, float(np.sqrt(area)))


def _isolated_margin(l1: np.ndarray, l2: np.ndarray, tol: float) -> np.ndarray:
    """Margin on a cell's extents for the isolated bounds: the optimiser accepts
    points within ``tol`` of a piece's lines, so the bounds cover them too."""
    return ISOLATED_MARGIN_RTOL * (l1 + l2) + 8.0 * tol


#: Most candidate edge pairs :func:`candidate_bound` forms for a ring pair (the
#: pair of an outline and a small hole has a handful).
CANDIDATE_BOUND_PAIRS = 1 << 12


def _side_neighbours(i: np.ndarray, j: np.ndarray, n1: int, n2: int) -> bool:
    """Whether two of the cells ``(i, j)`` (in any order) share a side.

    The cells are taken on the periodic grid of ``n1`` x ``n2`` cells.
    """
    keys = i.astype(np.int64) * n2 + j
    right = ((i + 1) % n1).astype(np.int64) * n2 + j
    up = i.astype(np.int64) * n2 + (j + 1) % n2
    return bool(np.isin(right, keys).any() or np.isin(up, keys).any())


def candidate_bound(obj: GraspObject, pair, alpha: float, criterion: str) -> float | None:
    """A bound on any rectangle of a ring pair whose candidate cells share no side.

    Every non-empty cell is a candidate cell
    (:func:`~icropt.force_closure.half_planes.candidate_pairs`).
    When no two candidate cells share a side, no two non-empty ones do, and a
    rectangle of positive area meeting two cells that touch only at a corner
    also meets a third, empty one: every rectangle lies in one cell, so its
    sides are at most the cell's edges. Between an outline and a small hole this
    is below the best value found on the outline, before any piece is made.
    None on one ring or when some candidate cells share a side; 0 when there
    is no candidate.

    Notes
    -----
    O(k log k) for the k candidate pairs (``np.isin``); called only for k at
    most :data:`CANDIDATE_BOUND_PAIRS`.
    """
    if pair[0] == pair[1]:
        return None
    r1, r2 = obj.rings[pair[0]], obj.rings[pair[1]]
    i, j = candidate_pairs(r1, r2, alpha)
    if i.shape[0] == 0:
        return 0.0
    if _side_neighbours(i, j, r1.n, r2.n):
        return None
    l1, l2 = r1.edge_lengths[i], r2.edge_lengths[j]
    margin = _isolated_margin(l1, l2, CORNER_RTOL * obj.scale)  # the pieces' tol
    w, h = l1 + margin, l2 + margin
    return float(np.max(sides_bound(w, h, w + h, criterion)))


def isolated_bound(cells: CellSet, criterion: str) -> float | None:
    """A bound on any rectangle in G when no two non-empty cells share a side.

    Then every rectangle lies in one cell, in one convex piece: its sides are
    at most the piece's extents along u and u2, and ``a + b`` at most the
    spread of ``u + u2`` (the lower-left and upper-right corners) and of
    ``u - u2`` (the other two) over it. On the pairs of an outline and a small
    hole the pieces are isolated thin bands, and the bound is far below the
    rings' lengths and candidate area. None when some cells touch, a cell
    holds two pieces or a run, or both fingers are on one ring.

    Notes
    -----
    O(k log k) for k explicit pieces.
    """
    if cells.same_ring or cells.n_full_runs or cells.n_explicit == 0:
        return None
    keys = cells.i.astype(np.int64) * cells.ring2.n + cells.j
    if np.any(keys[1:] == keys[:-1]):  # sorted by (i, j): a cell with two pieces
        return None
    if _side_neighbours(cells.i, cells.j, cells.ring1.n, cells.ring2.n):
        return None
    l1, l2 = cells.sizes
    poly, _ = local_polygons(l1, l2, cells.lower, cells.upper)
    x, y = poly[..., 0], poly[..., 1]
    margin = _isolated_margin(l1, l2, cells.tol)
    ext_x = x.max(axis=1) - x.min(axis=1) + margin
    ext_y = y.max(axis=1) - y.min(axis=1) + margin
    spread = np.minimum(np.ptp(x + y, axis=1), np.ptp(x - y, axis=1)) + 2 * margin
    return float(np.max(sides_bound(ext_x, ext_y, spread, criterion)))
