"""Exact largest axis-parallel rectangle / square inside G.

The search is over *cell ranges* ``[a..b] x [c..d]`` of the extended grid (a
rectangle's corners lie in columns a, b and rows c, d). For a fixed range the
containment constraints decouple (DESIGN fact 3): the lower-left corner
``(x0, y0)`` lies in a box cut by the lower line of cell ``(a, c)``, with
thresholds from the first column and row; the upper-right corner ``(x1, y1)``
in a box cut by the upper line of cell ``(b, d)``, with thresholds from the last
column and row. :func:`solve_ranges` solves that small problem in closed form:
the optimum pairs a point of the lower-left frontier (a segment) with a point
of the upper-right frontier, i.e. it maximises ``dx * dy`` or ``min(dx, dy)``
over a parallelogram.

Which ranges? Call a grid vertex *interior* when all four cells around it
contain it. A range with ``a < b`` and ``c < d`` is feasible exactly when every
grid vertex strictly inside it is interior. Let ``M = [A..B] x [C..D]`` be any
such range containing the range of an optimal, maximal rectangle R*. Then
each side of R*'s range is either M's side, or is pinned by a cell on M's
border whose corner is not in its piece (a corner line of R* binds there, or
that cell blocks R* from growing); see ``docs/algorithms.md``. So the
candidates are the maximal all-interior vertex rectangles, enumerated by the
histogram method, times a few special positions on their borders. Ranges one
column or one row wide, which contain no grid vertex, are swept separately
and pruned by an upper bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cspace import ConfigurationSpace
from .errors import ParameterError

__all__ = ["CRITERIA", "Optimum", "solve_ranges", "optimise", "range_bounds"]

CRITERIA = ("area", "square")
LL, LR, UL, UR = 0, 1, 2, 3


@dataclass(frozen=True)
class Optimum:
    """Best rectangle of one configuration space.

    Attributes
    ----------
    value : float
        ``a * b`` (area) or ``min(a, b)`` (square); 0 when G is empty.
    rect : (4,) ndarray or None
        ``(x0, y0, x1, y1)`` in extended coordinates of the space.
    cell_range : (4,) tuple of int or None
        ``(a, b, c, d)``: columns a..b and rows c..d of the rectangle.
    n_candidates : int
        Number of cell ranges evaluated.
    """

    value: float
    rect: np.ndarray | None
    cell_range: tuple[int, int, int, int] | None
    n_candidates: int = 0


# ----------------------------------------------------------------------------
# closed form for a batch of ranges


def solve_ranges(
    ll_box: np.ndarray,
    lower: np.ndarray,
    ur_box: np.ndarray,
    upper: np.ndarray,
    criterion: str,
) -> tuple[np.ndarray, np.ndarray]:
    """Best rectangle for each of a batch of decoupled corner problems.

    Parameters
    ----------
    ll_box : (m, 4) ndarray
        ``(xmin, ymin, xmax, ymax)`` of the lower-left corner's box.
    lower : (m, 3) ndarray
        ``(A, B, C)`` with ``A, B >= 0``: the corner must satisfy
        ``A x + B y + C >= 0``.
    ur_box : (m, 4) ndarray
        ``(xmin, ymin, xmax, ymax)`` of the upper-right corner's box.
    upper : (m, 3) ndarray
        ``(A, B, C)`` with ``A, B <= 0`` for the upper-right corner.
    criterion : {"area", "square"}

    Returns
    -------
    value : (m,) ndarray
        Optimal ``dx * dy`` or ``min(dx, dy)``; ``-inf`` when infeasible.
    rect : (m, 4) ndarray
        Optimal ``(x0, y0, x1, y1)``.

    Notes
    -----
    O(m), vectorised. The feasible lower-left corners that are not dominated
    form a segment on the lower line (or one box corner), likewise for the
    upper-right corners; ``(x1 - x0, y1 - y0)`` ranges over the parallelogram
    spanned by the two segments, and both objectives are maximised on its
    boundary: at a vertex, or where an edge touches a level curve.
    """
    e1, e2, ok_e = _frontier(ll_box, lower, lower_left=True)
    h1, h2, ok_h = _frontier(ur_box, upper, lower_left=False)
    ok = ok_e & ok_h
    m = ll_box.shape[0]
    best = np.full(m, -np.inf)
    best_t = np.zeros(m)
    best_tau = np.zeros(m)
    de = e2 - e1
    dh = h2 - h1

    def consider(t, tau):
        nonlocal best, best_t, best_tau
        t = np.clip(np.nan_to_num(t, nan=0.0), 0.0, 1.0)
        tau = np.clip(np.nan_to_num(tau, nan=0.0), 0.0, 1.0)
        d = (h1 + tau[:, None] * dh) - (e1 + t[:, None] * de)
        if criterion == "area":
            v = np.where((d[:, 0] > 0) & (d[:, 1] > 0), d[:, 0] * d[:, 1], -np.inf)
        else:
            v = np.where((d[:, 0] > 0) & (d[:, 1] > 0), np.minimum(d[:, 0], d[:, 1]), -np.inf)
        take = v > best
        best = np.where(take, v, best)
        best_t = np.where(take, t, best_t)
        best_tau = np.where(take, tau, best_tau)

    zero, one = np.zeros(m), np.ones(m)
    for t in (zero, one):
        for tau in (zero, one):
            consider(t, tau)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        # edges where the lower-left corner moves (tau fixed): d = v - t * de
        for tau in (zero, one):
            v = (h1 + tau[:, None] * dh) - e1
            t = _edge_argmax(v, -de, criterion)
            consider(t, tau)
        # edges where the upper-right corner moves (t fixed): d = v + tau * dh
        for t in (zero, one):
            v = h1 - (e1 + t[:, None] * de)
            tau = _edge_argmax(v, dh, criterion)
            consider(t, tau)
    best = np.where(ok, best, -np.inf)
    p = e1 + best_t[:, None] * de
    q = h1 + best_tau[:, None] * dh
    return best, np.column_stack([p, q])


def _edge_argmax(v: np.ndarray, d: np.ndarray, criterion: str) -> np.ndarray:
    """Maximiser in t of the objective at ``v + t d`` (unclipped)."""
    if criterion == "area":
        # (vx + t dx)(vy + t dy) is concave in t when dx * dy < 0
        return -(d[:, 0] * v[:, 1] + d[:, 1] * v[:, 0]) / (2.0 * d[:, 0] * d[:, 1])
    # min(vx + t dx, vy + t dy): the crossing
    return (v[:, 1] - v[:, 0]) / (d[:, 0] - d[:, 1])


def _frontier(box: np.ndarray, h: np.ndarray, lower_left: bool):
    """End points of the undominated part of ``box cap {h >= 0}``.

    For the lower-left corner the useful points are those not dominated from
    below-left; for the upper-right corner, from above-right. Returns the
    upper-left end, the lower-right end and a feasibility mask.
    """
    xmin, ymin, xmax, ymax = box.T
    A, B, C = h.T
    with np.errstate(invalid="ignore", divide="ignore"):
        if lower_left:
            corner_ok = A * xmin + B * ymin + C >= 0
            feasible = (xmin <= xmax) & (ymin <= ymax) & (A * xmax + B * ymax + C >= 0)
            # upper-left end: on x = xmin, or on y = ymax
            y_at = -(C + A * xmin) / B
            x_at_top = -(C + B * ymax) / A
            p1 = np.where(
                (y_at <= ymax)[:, None],
                np.column_stack([xmin, y_at]),
                np.column_stack([x_at_top, ymax]),
            )
            # lower-right end: on y = ymin, or on x = xmax
            x_at = -(C + B * ymin) / A
            y_at_right = -(C + A * xmax) / B
            p2 = np.where(
                (x_at <= xmax)[:, None],
                np.column_stack([x_at, ymin]),
                np.column_stack([xmax, y_at_right]),
            )
            corner = np.column_stack([xmin, ymin])
        else:
            corner_ok = A * xmax + B * ymax + C >= 0
            feasible = (xmin <= xmax) & (ymin <= ymax) & (A * xmin + B * ymin + C >= 0)
            # upper-left end: on y = ymax, or on x = xmin
            x_at = -(C + B * ymax) / A
            y_at_left = -(C + A * xmin) / B
            p1 = np.where(
                (x_at >= xmin)[:, None],
                np.column_stack([x_at, ymax]),
                np.column_stack([xmin, y_at_left]),
            )
            # lower-right end: on x = xmax, or on y = ymin
            y_at = -(C + A * xmax) / B
            x_at_bottom = -(C + B * ymin) / A
            p2 = np.where(
                (y_at >= ymin)[:, None],
                np.column_stack([xmax, y_at]),
                np.column_stack([x_at_bottom, ymin]),
            )
            corner = np.column_stack([xmax, ymax])
    p1 = np.where(corner_ok[:, None], corner, p1)
    p2 = np.where(corner_ok[:, None], corner, p2)
    # clamp round-off back into the box
    p1 = np.column_stack([np.clip(p1[:, 0], xmin, xmax), np.clip(p1[:, 1], ymin, ymax)])
    p2 = np.column_stack([np.clip(p2[:, 0], xmin, xmax), np.clip(p2[:, 1], ymin, ymax)])
    finite = np.all(np.isfinite(p1), axis=1) & np.all(np.isfinite(p2), axis=1)
    return p1, p2, feasible & finite


# ----------------------------------------------------------------------------
# thresholds along the first/last column and row of a range


class _RangeMax:
    """Range maximum over sorted sparse keys (sparse table, O(1) per query)."""

    def __init__(self, keys: np.ndarray, values: np.ndarray):
        order = np.argsort(keys, kind="stable")
        self.keys = keys[order]
        v = values[order]
        self.table = [v]
        k = 1
        while 2 * k <= len(v):
            prev = self.table[-1]
            self.table.append(np.maximum(prev[:-k], prev[k:]))
            k *= 2

    def query(self, lo_key: np.ndarray, hi_key: np.ndarray) -> np.ndarray:
        """max of values with ``lo_key <= key < hi_key``; -inf when none."""
        lo = np.searchsorted(self.keys, lo_key, side="left")
        hi = np.searchsorted(self.keys, hi_key, side="left")
        n = hi - lo
        out = np.full(lo.shape, -np.inf)
        has = n > 0
        if not np.any(has):
            return out
        lvl = np.zeros(lo.shape, dtype=np.int64)
        lvl[has] = np.floor(np.log2(n[has])).astype(np.int64)
        for k in np.unique(lvl[has]):
            sel = has & (lvl == k)
            t = self.table[k]
            out[sel] = np.maximum(t[lo[sel]], t[hi[sel] - (1 << k)])
        return out


class _Thresholds:
    """Non-trivial corner thresholds of the pieces of a space, for range queries."""

    def __init__(self, sp: ConfigurationSpace):
        tol = sp.tol
        lo, up = sp.lower, sp.upper
        ncols, nrows = sp.ncols, sp.nrows
        w, h = sp.widths, sp.heights
        bad_lo = np.flatnonzero(lo[:, 2] < -tol)  # lower line cuts the lower-left corner
        bad_up = np.flatnonzero(up[:, 0] * w + up[:, 1] * h + up[:, 2] < -tol)
        cl, rl, L = sp.col[bad_lo], sp.row[bad_lo], lo[bad_lo]
        cu, ru, U = sp.col[bad_up], sp.row[bad_up], up[bad_up]
        with np.errstate(invalid="ignore", divide="ignore"):
            # lower line at the bottom edge -> minimal x0; at the left edge -> minimal y0
            tx0 = sp.col_arc[cl] - L[:, 2] / L[:, 0]
            ty0 = sp.row_arc[rl] - L[:, 2] / L[:, 1]
            # upper line at the top edge -> maximal x1; at the right edge -> maximal y1
            tx1 = sp.col_arc[cu] - (U[:, 1] * h[bad_up] + U[:, 2]) / U[:, 0]
            ty1 = sp.row_arc[ru] - (U[:, 0] * w[bad_up] + U[:, 2]) / U[:, 1]
        self.ncols, self.nrows = ncols, nrows
        self.tx0 = _RangeMax(cl * nrows + rl, tx0)
        self.ty0 = _RangeMax(rl * ncols + cl, ty0)
        self.tx1 = _RangeMax(cu * nrows + ru, -tx1)
        self.ty1 = _RangeMax(ru * ncols + cu, -ty1)

    def x0_min(self, col, r_lo, r_hi):
        """max tx0 over column ``col``, rows ``r_lo <= r < r_hi``."""
        base = col * self.nrows
        return self.tx0.query(base + r_lo, base + r_hi)

    def y0_min(self, row, c_lo, c_hi):
        base = row * self.ncols
        return self.ty0.query(base + c_lo, base + c_hi)

    def x1_max(self, col, r_lo, r_hi):
        base = col * self.nrows
        return -self.tx1.query(base + r_lo, base + r_hi)

    def y1_max(self, row, c_lo, c_hi):
        base = row * self.ncols
        return -self.ty1.query(base + c_lo, base + c_hi)


def _absolute(h: np.ndarray, x0: np.ndarray, y0: np.ndarray) -> np.ndarray:
    """Half-plane in local cell coordinates -> absolute coordinates."""
    return np.column_stack([h[:, 0], h[:, 1], h[:, 2] - h[:, 0] * x0 - h[:, 1] * y0])


def range_bounds(sp: ConfigurationSpace, thr: _Thresholds, a, b, c, d):
    """The decoupled corner problems of cell ranges ``[a..b] x [c..d]``.

    Returns ``(ll_box, lower, ur_box, upper, ok)`` for :func:`solve_ranges`;
    ``ok`` is False where a corner cell is empty. The caller guarantees that
    the rest of the range is feasible.
    """
    ia = sp.lookup(a, c)
    ib = sp.lookup(b, d)
    ok = (ia >= 0) & (ib >= 0)
    ia = np.where(ok, ia, 0)
    ib = np.where(ok, ib, 0)
    ca, cb = sp.col_arc, sp.row_arc
    x0lo = np.maximum(ca[a], thr.x0_min(a, c + 1, d + 1))
    y0lo = np.maximum(cb[c], thr.y0_min(c, a + 1, b + 1))
    x1hi = np.minimum(ca[b + 1], thr.x1_max(b, c, d))
    y1hi = np.minimum(cb[d + 1], thr.y1_max(d, a, b))
    ll_box = np.column_stack([x0lo, y0lo, ca[a + 1], cb[c + 1]])
    ur_box = np.column_stack([ca[b], cb[d], x1hi, y1hi])
    lower = _absolute(sp.lower[ia], ca[a], cb[c])
    upper = _absolute(sp.upper[ib], ca[b], cb[d])
    return ll_box, lower, ur_box, upper, ok


def _evaluate(sp, thr, a, b, c, d, criterion):
    ll_box, lower, ur_box, upper, ok = range_bounds(sp, thr, a, b, c, d)
    val, rect = solve_ranges(ll_box, lower, ur_box, upper, criterion)
    return np.where(ok, val, -np.inf), rect


# ----------------------------------------------------------------------------
# maximal rectangles of interior grid vertices


def interior_vertices(sp: ConfigurationSpace) -> tuple[np.ndarray, np.ndarray]:
    """Grid vertices contained in all four pieces around them.

    Returns
    -------
    v, w : (k,) ndarray of int
        Vertex column and row (vertex ``(v, w)`` is the point
        ``(col_arc[v], row_arc[w])``), sorted by (v, w).
    """
    tol = sp.tol
    stride = sp.nrows + 1
    common = None
    # each corner's vertex keys are sorted because the pieces are sorted by
    # (col, row); intersecting sorted runs is a linear merge
    for corner, dv, dw in ((LL, 0, 0), (LR, 1, 0), (UL, 0, 1), (UR, 1, 1)):
        inside = sp.corners[:, corner] >= -tol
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
    while True:
        live = p >= 0
        move = np.zeros(n, dtype=bool)
        move[live] = h[p[live]] >= h[live]
        if not np.any(move):
            return p
        p[move] = p[p[move]]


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
    return _unique_rows(rects, np.full(4, top))


# ----------------------------------------------------------------------------
# candidate ranges from a rectangle of interior vertices


class _Special:
    """Cells whose given corner is not strictly inside their piece, by row and column."""

    def __init__(self, sp: ConfigurationSpace):
        tol = sp.tol
        self.ncols, self.nrows = sp.ncols, sp.nrows
        self.byrow = []
        self.bycol = []
        for corner in (LL, LR, UL, UR):
            out = sp.corners[:, corner] <= tol
            self.byrow.append(np.sort(sp.row[out] * sp.ncols + sp.col[out]))
            self.bycol.append(np.sort(sp.col[out] * sp.nrows + sp.row[out]))

    def along_row(self, corner, row, lo, hi):
        """(owner, col) of special cells in ``row`` with ``lo <= col <= hi``."""
        keys = self.byrow[corner]
        base = row * self.ncols
        return _expand(keys, base + lo, base + hi + 1, self.ncols)

    def along_col(self, corner, col, lo, hi):
        keys = self.bycol[corner]
        base = col * self.nrows
        return _expand(keys, base + lo, base + hi + 1, self.nrows)


def _expand(keys, lo_key, hi_key, mod):
    lo = np.searchsorted(keys, lo_key, side="left")
    hi = np.searchsorted(keys, hi_key, side="left")
    n = np.maximum(hi - lo, 0)
    owner = np.repeat(np.arange(lo.shape[0]), n)
    offs = np.arange(owner.shape[0]) - np.repeat(np.cumsum(n) - n, n)
    pos = np.repeat(lo, n) + offs
    return owner, keys[pos] % mod


def _side_sets(special: _Special, A, B, C, D):
    """Candidate positions of each side for rectangles ``[A..B] x [C..D]``."""
    m = A.shape[0]
    ids = np.arange(m)

    def collect(base, extra):
        owners = [ids] + [e[0] for e in extra]
        vals = [base] + [e[1] for e in extra]
        o = np.concatenate(owners)
        x = np.concatenate(vals)
        key = np.unique(o.astype(np.int64) * (1 << 32) + x)
        return key >> 32, key & ((1 << 32) - 1)

    s = special
    sa = collect(
        A,
        [
            s.along_row(LL, C, A + 1, B - 1),
            _shift(s.along_row(LR, C, A, B - 2), +1),
            _shift(s.along_row(UR, D, A, B - 2), +1),
        ],
    )
    sb = collect(
        B,
        [
            s.along_row(UR, D, A + 1, B - 1),
            _shift(s.along_row(LL, C, A + 2, B), -1),
            _shift(s.along_row(UL, D, A + 2, B), -1),
        ],
    )
    sc = collect(
        C,
        [
            s.along_col(LL, A, C + 1, D - 1),
            _shift(s.along_col(UL, A, C, D - 2), +1),
            _shift(s.along_col(UR, B, C, D - 2), +1),
        ],
    )
    sd = collect(
        D,
        [
            s.along_col(UR, B, C + 1, D - 1),
            _shift(s.along_col(LL, A, C + 2, D), -1),
            _shift(s.along_col(LR, B, C + 2, D), -1),
        ],
    )
    return sa, sb, sc, sd


def _shift(pair, k):
    return pair[0], pair[1] + k


def _product(sets, m):
    """All (owner, a, b, c, d) combinations of the per-owner side sets."""
    owner = np.arange(m)
    cols = []
    for o_set, v_set in sets:
        counts = np.bincount(o_set, minlength=m)
        starts = np.cumsum(counts) - counts
        # repeat every current row by the owner's count for this side
        rep = counts[owner]
        new_owner = np.repeat(owner, rep)
        offs = np.arange(new_owner.shape[0]) - np.repeat(np.cumsum(rep) - rep, rep)
        vals = v_set[np.repeat(starts[owner], rep) + offs]
        cols = [np.repeat(c, rep) for c in cols] + [vals]
        owner = new_owner
    return owner, cols


def _unique_rows(x: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Unique rows of a non-negative int array, via one combined int64 key."""
    if x.shape[0] == 0:
        return x
    key = np.zeros(x.shape[0], dtype=np.int64)
    for k in range(x.shape[1]):
        key = key * int(bounds[k]) + x[:, k]
    _, first = np.unique(key, return_index=True)
    return x[np.sort(first)]


def _box_bound(sp: ConfigurationSpace, a, b, c, d, criterion: str) -> np.ndarray:
    """Upper bound of every rectangle inside the cells ``[a..b] x [c..d]``."""
    w = sp.col_arc[b + 1] - sp.col_arc[a]
    h = sp.row_arc[d + 1] - sp.row_arc[c]
    return w * h if criterion == "area" else np.minimum(w, h)


def _two_d_candidates(sp: ConfigurationSpace, thr: _Thresholds, criterion: str):
    v, w = interior_vertices(sp)
    rects = maximal_rectangles(v, w)
    if rects.shape[0] == 0:
        return -np.inf, None, None, 0
    A, B = rects[:, 0] - 1, rects[:, 1]
    C, D = rects[:, 2] - 1, rects[:, 3]
    # every candidate of a rectangle lies in its box: evaluate the rectangles
    # themselves, largest box first, then trim only those whose box can still
    # beat the best value found
    bound = _box_bound(sp, A, B, C, D, criterion)
    order = np.argsort(-bound, kind="stable")
    A, B, C, D, bound = A[order], B[order], C[order], D[order], bound[order]
    best, rect, rng, count = _best_of(
        sp, thr, np.column_stack([A, B, C, D]), criterion, bound=bound
    )
    live = bound > best
    A, B, C, D = A[live], B[live], C[live], D[live]
    if A.shape[0] == 0:
        return best, rect, rng, count
    special = _Special(sp)
    sets = _side_sets(special, A, B, C, D)
    owner, (a, b, c, d) = _product(sets, A.shape[0])
    A_, B_, C_, D_ = A[owner], B[owner], C[owner], D[owner]
    keep = (a < b) & (c < d)
    keep &= (a == A_) | (c == C_) | (d == D_)
    keep &= (b == B_) | (c == C_) | (d == D_)
    keep &= (c == C_) | (a == A_) | (b == B_)
    keep &= (d == D_) | (a == A_) | (b == B_)
    keep &= ~((a == A_) & (b == B_) & (c == C_) & (d == D_))
    cand = np.column_stack([a[keep], b[keep], c[keep], d[keep]])
    cand = _unique_rows(cand, np.array([sp.ncols, sp.ncols, sp.nrows, sp.nrows]))
    cb = _box_bound(sp, *cand.T, criterion)
    order = np.argsort(-cb, kind="stable")
    best2, rect2, rng2, count2 = _best_of(sp, thr, cand[order], criterion, bound=cb[order])
    if best2 > best:
        best, rect, rng = best2, rect2, rng2
    return best, rect, rng, count + count2


def _best_of(sp, thr, cand, criterion, bound=None, first=512, chunk=1 << 15):
    """Best closed-form value over candidate ranges.

    With ``bound`` (upper bounds, sorted in decreasing order) the candidates
    are evaluated in growing chunks and the rest is dropped as soon as its
    bound cannot beat the best value found.
    """
    best, best_rect, best_range = -np.inf, None, None
    n_eval = 0
    s, size = 0, first if bound is not None else chunk
    while s < cand.shape[0]:
        if bound is not None and bound[s] <= best:
            break
        a, b, c, d = cand[s : s + size].T
        val, rect = _evaluate(sp, thr, a, b, c, d, criterion)
        n_eval += val.shape[0]
        k = int(np.argmax(val))
        if val[k] > best:
            best, best_rect = float(val[k]), rect[k]
            best_range = tuple(int(x) for x in cand[s + k])
        s += size
        size = chunk
    return best, best_rect, best_range, n_eval


# ----------------------------------------------------------------------------
# ranges one column wide (and, transposed, one row high)


def _column_runs(sp: ConfigurationSpace) -> np.ndarray:
    """For each piece, the arc length at the top of its column's run of pieces."""
    col, row = sp.col, sp.row
    n = col.shape[0]
    brk = np.ones(n, dtype=bool)
    brk[:-1] = (col[1:] != col[:-1]) | (row[1:] != row[:-1] + 1)
    idx = np.where(brk, np.arange(n), n)
    end = np.minimum.accumulate(idx[::-1])[::-1]
    return sp.row_arc[row[end] + 1]


def _thin_ranges(sp: ConfigurationSpace, criterion: str, lower_bound: float):
    """Best rectangle among ranges one column wide (c <= d), pruned by a bound."""
    n = len(sp)
    best, best_rect, best_range, count = -np.inf, None, None, 0
    if n == 0:
        return best, best_rect, best_range, count
    width = sp.widths
    run_top = _column_runs(sp)
    ca, cb = sp.col_arc, sp.row_arc
    start = np.arange(n)
    cur = start.copy()
    x0lo = ca[sp.col]
    x1hi = ca[sp.col + 1]
    # thresholds of the start cell: its upper line at the top edge (for d > c)
    while start.shape[0]:
        s_idx, c_idx = start, cur
        a = sp.col[s_idx]
        c = sp.row[s_idx]
        d = sp.row[c_idx]
        height_bound = run_top[s_idx] - cb[c]
        wid = x1hi - x0lo
        ub = wid * height_bound if criterion == "area" else np.minimum(wid, height_bound)
        alive = (ub > lower_bound) & (wid > 0)
        if not np.any(alive):
            break
        s_idx, c_idx, a, c, d = s_idx[alive], c_idx[alive], a[alive], c[alive], d[alive]
        x0lo, x1hi = x0lo[alive], x1hi[alive]
        ll_box = np.column_stack([x0lo, cb[c], ca[a + 1], cb[c + 1]])
        ur_box = np.column_stack([ca[a], cb[d], x1hi, cb[d + 1]])
        lower = _absolute(sp.lower[s_idx], ca[a], cb[c])
        upper = _absolute(sp.upper[c_idx], ca[a], cb[d])
        val, rect = solve_ranges(ll_box, lower, ur_box, upper, criterion)
        count += val.shape[0]
        k = int(np.argmax(val))
        if val[k] > best:
            best, best_rect = float(val[k]), rect[k]
            best_range = (int(a[k]), int(a[k]), int(c[k]), int(d[k]))
            lower_bound = max(lower_bound, best)
        # grow by one row: the current top cell's upper line now binds x1 at its
        # top edge, the next cell's lower line binds x0 at its bottom edge
        nxt = c_idx + 1
        has = nxt < n
        has[has] &= (sp.col[nxt[has]] == a[has]) & (sp.row[nxt[has]] == d[has] + 1)
        up = sp.upper[c_idx]
        w_, h_ = width[c_idx], sp.heights[c_idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            tx1 = ca[a] - (up[:, 1] * h_ + up[:, 2]) / up[:, 0]
        x1hi = np.where(up[:, 0] * w_ + up[:, 1] * h_ + up[:, 2] < 0, np.minimum(x1hi, tx1), x1hi)
        nx = np.where(has, nxt, 0)
        lo = sp.lower[nx]
        with np.errstate(invalid="ignore", divide="ignore"):
            tx0 = ca[a] - lo[:, 2] / lo[:, 0]
        x0lo = np.where(lo[:, 2] < 0, np.maximum(x0lo, tx0), x0lo)
        start, cur, x0lo, x1hi = s_idx[has], nxt[has], x0lo[has], x1hi[has]
    return best, best_rect, best_range, count


# ----------------------------------------------------------------------------


def optimise(sp: ConfigurationSpace, criterion: str) -> Optimum:
    """The exact best rectangle of one configuration space.

    Parameters
    ----------
    sp : ConfigurationSpace
    criterion : {"area", "square"}

    Returns
    -------
    Optimum

    Notes
    -----
    Let k be the number of pieces, m the number of interior grid vertices
    and r the number of maximal rectangles of interior vertices (at most m,
    typically far fewer). Time O(k log k + m log m + r s) where s is the
    number of special border positions per rectangle (a few in practice),
    plus the pruned sweep of one-column and one-row ranges, all vectorised.
    """
    if criterion not in CRITERIA:
        raise ParameterError(f"criterion must be one of {', '.join(CRITERIA)}; got {criterion!r}")
    if len(sp) == 0:
        return Optimum(0.0, None, None, 0)
    thr = _Thresholds(sp)
    best, rect, rng, count = _two_d_candidates(sp, thr, criterion)
    results = [(best, rect, rng, False)]
    lb = max(best, 0.0)
    for transposed in (False, True):
        # a range one column wide is at most one cell wide and a ring long
        thin = sp.heights if transposed else sp.widths
        other = sp.col_arc[-1] if transposed else sp.row_arc[-1]
        w_max = float(thin.max())
        bound = w_max * other if criterion == "area" else w_max
        if bound <= lb:
            continue
        s = sp.transpose() if transposed else sp
        val, r, g, n = _thin_ranges(s, criterion, lb)
        count += n
        if val > lb:
            lb = val
        results.append((val, r, g, transposed))
    val, r, g, transposed = max(results, key=lambda t: t[0])
    if not np.isfinite(val) or val <= 0:
        return Optimum(0.0, None, None, count)
    r = np.asarray(r, dtype=float)
    if transposed:
        r = r[[1, 0, 3, 2]]
        g = (g[2], g[3], g[0], g[1])
    return Optimum(float(val), r, g, count)


# ----------------------------------------------------------------------------
# the largest square centred at a given grasp


def _range_of(sp: ConfigurationSpace, x0, y0, x1, y1):
    a = int(np.searchsorted(sp.col_arc, x0, side="right") - 1)
    b = int(np.searchsorted(sp.col_arc, x1, side="left") - 1)
    c = int(np.searchsorted(sp.row_arc, y0, side="right") - 1)
    d = int(np.searchsorted(sp.row_arc, y1, side="left") - 1)
    return a, b, c, d


def _range_valid(sp: ConfigurationSpace, vkeys: np.ndarray, a: int, b: int, c: int, d: int):
    if a < 0 or c < 0 or b >= sp.ncols or d >= sp.nrows:
        return False
    if a < b and c < d:
        vv, ww = np.meshgrid(np.arange(a + 1, b + 1), np.arange(c + 1, d + 1), indexing="ij")
        key = vv.ravel() * (sp.nrows + 1) + ww.ravel()
        pos = np.searchsorted(vkeys, key)
        pos = np.minimum(pos, max(len(vkeys) - 1, 0))
        return bool(len(vkeys) and np.all(vkeys[pos] == key))
    cc, rr = np.meshgrid(np.arange(a, b + 1), np.arange(c, d + 1), indexing="ij")
    return bool(np.all(sp.lookup(cc.ravel(), rr.ravel()) >= 0))


def centred_square(sp: ConfigurationSpace, u: float, v: float, r_max: float) -> float:
    """Half-side of the largest axis-parallel square in G centred at ``(u, v)``.

    This is the L-infinity distance from ``(u, v)`` to the complement of G
    (paper, end of section IV-B): a robustness margin of the grasp.

    Parameters
    ----------
    sp : ConfigurationSpace
    u, v : float
        The grasp, in the extended coordinates of ``sp``; the square of
        half-side ``r_max`` around it must lie inside the extended grid.
    r_max : float
        No square is larger (half the shorter ring length).

    Returns
    -------
    float
        0 when ``(u, v)`` is not a force-closure grasp.

    Notes
    -----
    Exact: the square's cell range changes only where its half-side reaches
    a cell boundary; between two such breakpoints its constraints are linear
    in the half-side. A binary search over the breakpoints finds the last
    segment where the square still fits, O(log n) range checks of O(area).
    """
    v_, w_ = interior_vertices(sp)
    vkeys = v_ * (sp.nrows + 1) + w_
    thr = _Thresholds(sp)
    dx = np.abs(sp.col_arc - u)
    dy = np.abs(sp.row_arc - v)
    br = np.unique(np.concatenate([[0.0], dx[dx < r_max], dy[dy < r_max], [r_max]]))

    def bound(k):
        """Largest half-side that fits with the cell range of segment k, or -1."""
        lo_r, hi_r = br[k], br[k + 1]
        mid = 0.5 * (lo_r + hi_r)
        a, b, c, d = _range_of(sp, u - mid, v - mid, u + mid, v + mid)
        if not _range_valid(sp, vkeys, a, b, c, d):
            return -1.0
        ll, lo, ur, up, ok = range_bounds(
            sp, thr, np.array([a]), np.array([b]), np.array([c]), np.array([d])
        )
        if not ok[0]:
            return -1.0
        A, B, C = lo[0]
        A2, B2, C2 = up[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            cands = [
                u - ll[0, 0],
                v - ll[0, 1],
                ur[0, 2] - u,
                ur[0, 3] - v,
                (A * u + B * v + C) / (A + B) if A + B > 0 else np.inf,
                (A2 * u + B2 * v + C2) / -(A2 + B2) if A2 + B2 < 0 else np.inf,
                hi_r,
            ]
        r = float(np.nanmin(cands))
        return r if r > lo_r else -1.0

    nseg = br.shape[0] - 1
    if nseg <= 0 or bound(0) < 0:
        return 0.0
    lo_k, hi_k = 0, nseg - 1
    while lo_k < hi_k:  # last segment whose start still fits
        mid = (lo_k + hi_k + 1) // 2
        if bound(mid) >= 0:
            lo_k = mid
        else:
            hi_k = mid - 1
    return max(bound(lo_k), 0.0)
