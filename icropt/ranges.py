"""The best rectangle of one fixed cell range, in closed form.

For a range ``[a..b] x [c..d]`` of the extended grid the containment
constraints decouple (DESIGN fact 3): the lower-left corner ``(x0, y0)`` lies
in a box cut by the lower line of cell ``(a, c)``, with thresholds from the
first column and row; the upper-right corner ``(x1, y1)`` in a box cut by the
upper line of cell ``(b, d)``, with thresholds from the last column and row.
:func:`range_bounds` assembles those two boxes for a batch of ranges
(:class:`Thresholds` answers the range-maximum queries) and
:func:`solve_ranges` solves the small problems: the optimum pairs a point of
the lower-left frontier (a segment) with a point of the upper-right frontier,
i.e. it maximises ``dx * dy`` or ``min(dx, dy)`` over a parallelogram.
"""

from __future__ import annotations

import numpy as np

from .cspace import ConfigurationSpace

__all__ = [
    "solve_ranges",
    "Thresholds",
    "range_bounds",
    "evaluate_ranges",
    "absolute_half_plane",
]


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


class Thresholds:
    """Non-trivial corner thresholds of the pieces of a space, for range queries."""

    def __init__(self, sp: ConfigurationSpace):
        tol = sp.tol
        ncols, nrows = sp.ncols, sp.nrows
        # which pieces have a cut corner does not depend on the copy or on the
        # axes' order: decide on the fundamental pieces, then read the copies
        cells = sp.cells
        l1, l2 = cells.sizes
        lo_f, up_f = cells.lower, cells.upper
        cut_lo = lo_f[:, 2] < -tol  # lower line cuts the lower-left corner
        cut_up = up_f[:, 0] * l1 + up_f[:, 1] * l2 + up_f[:, 2] < -tol  # upper: upper-right
        bad_lo = np.flatnonzero(cut_lo[sp.src])
        bad_up = np.flatnonzero(cut_up[sp.src])
        w, h = sp.widths, sp.heights
        cl, rl, L = sp.col[bad_lo], sp.row[bad_lo], sp.lower_of(bad_lo)
        cu, ru, U = sp.col[bad_up], sp.row[bad_up], sp.upper_of(bad_up)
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


def absolute_half_plane(h: np.ndarray, x0: np.ndarray, y0: np.ndarray) -> np.ndarray:
    """Half-plane in local cell coordinates -> absolute coordinates."""
    return np.column_stack([h[:, 0], h[:, 1], h[:, 2] - h[:, 0] * x0 - h[:, 1] * y0])


def range_bounds(sp: ConfigurationSpace, thr: Thresholds, a, b, c, d):
    """The decoupled corner problems of cell ranges ``[a..b] x [c..d]``.

    Parameters
    ----------
    sp : ConfigurationSpace
    thr : Thresholds
        The thresholds of ``sp``.
    a, b, c, d : (m,) ndarray of int
        The ranges: columns ``a..b``, rows ``c..d``.

    Returns
    -------
    ll_box, lower, ur_box, upper : ndarray
        The arguments of :func:`solve_ranges`.
    ok : (m,) ndarray of bool
        False where a corner cell is empty.

    Notes
    -----
    O(m log k) for k pieces. The caller guarantees that the rest of each
    range is feasible (every grid vertex strictly inside it is interior).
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
    lower = absolute_half_plane(sp.lower_of(ia), ca[a], cb[c])
    upper = absolute_half_plane(sp.upper_of(ib), ca[b], cb[d])
    return ll_box, lower, ur_box, upper, ok


def evaluate_ranges(sp, thr, a, b, c, d, criterion):
    """Closed-form best value and rectangle of each range (-inf where infeasible)."""
    ll_box, lower, ur_box, upper, ok = range_bounds(sp, thr, a, b, c, d)
    val, rect = solve_ranges(ll_box, lower, ur_box, upper, criterion)
    return np.where(ok, val, -np.inf), rect
