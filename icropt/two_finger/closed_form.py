"""The best rectangle of one fixed cell range, in closed form.

For a range ``[a..b] x [c..d]`` of the extended grid the containment
constraints decouple (``docs/algorithms.md``, section 3): the lower-left corner ``(x0, y0)`` lies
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

from functools import cached_property

import numpy as np

from ..cspace import ConfigurationSpace
from ..interval_sets import ragged_ranges, search
from .range_max import RangeMax

__all__ = [
    "solve_ranges",
    "Thresholds",
    "range_bounds",
    "evaluate_ranges",
    "corner_half_plane",
    "never_binding",
]


def solve_ranges(
    ll_box: np.ndarray,
    lower: np.ndarray,
    ur_box: np.ndarray,
    upper: np.ndarray,
    criterion: str,
    shift: np.ndarray | None = None,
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
    shift : (m, 2) ndarray, optional
        Origin of the upper-right corner's coordinates in the lower-left
        corner's: with each corner in its own cell's local coordinates the
        sides are ``shift + (x1, y1) - (x0, y0)``, and tiny cells keep their
        full precision. Default: one frame for both.

    Returns
    -------
    value : (m,) ndarray
        Optimal ``dx * dy`` or ``min(dx, dy)``; ``-inf`` when infeasible.
    rect : (m, 4) ndarray
        Optimal ``(x0, y0, x1, y1)``, each corner in its own frame.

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
    sh = np.zeros((m, 2)) if shift is None else np.asarray(shift, dtype=float)
    best = np.full(m, -np.inf)
    best_t = np.zeros(m)
    best_tau = np.zeros(m)
    de = e2 - e1
    dh = h2 - h1

    def consider(t, tau):
        nonlocal best, best_t, best_tau
        t = np.clip(np.nan_to_num(t, nan=0.0), 0.0, 1.0)
        tau = np.clip(np.nan_to_num(tau, nan=0.0), 0.0, 1.0)
        d = sh + ((h1 + tau[:, None] * dh) - (e1 + t[:, None] * de))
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
            v = sh + ((h1 + tau[:, None] * dh) - e1)
            t = _edge_argmax(v, -de, criterion)
            consider(t, tau)
        # edges where the upper-right corner moves (t fixed): d = v + tau * dh
        for t in (zero, one):
            v = sh + (h1 - (e1 + t[:, None] * de))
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


#: A batch of threshold queries reads its pieces directly while they number at
#: most this many per query (plus :data:`DIRECT_MIN`); longer batches use a
#: segment tree, built on first use.
DIRECT_PER_QUERY = 16
DIRECT_MIN = 1 << 12


class Thresholds:
    """Non-trivial corner thresholds of the explicit pieces of a space, for range queries.

    Only explicit pieces can have a cut corner (full cells have none). Short
    ranges (the usual case: a few cells) read their pieces directly; long
    ones query a segment tree over the cut pieces (O(explicit pieces)
    values), each of the four built on first use.
    """

    def __init__(self, sp: ConfigurationSpace):
        self.sp = sp
        self.ncols, self.nrows = sp.ncols, sp.nrows

    def _cut(self, cut: np.ndarray):
        """Laid pieces whose unique piece has ``cut``, in (col, row) order, and the
        permutation that puts them in (row, col) order."""
        sp = self.sp
        mask = cut[sp.src]
        bad = np.flatnonzero(mask)
        rm = sp.row_major
        rank = np.cumsum(mask) - 1
        return bad, rank[rm[mask[rm]]]

    @cached_property
    def _lower(self):
        sp = self.sp
        cells = sp.cells
        bad, by_row = self._cut(cells.lower[:, 2] < -sp.tol)  # lower line cuts the LL corner
        c, r, L = sp.col[bad], sp.row[bad], sp.lower_of(bad)
        with np.errstate(invalid="ignore", divide="ignore"):
            # lower line at the bottom edge -> minimal x0; at the left edge -> minimal
            # y0: offsets in the cell, so that a column's (row's) are comparable
            tx0 = -L[:, 2] / L[:, 0]
            ty0 = -L[:, 2] / L[:, 1]
        return c, r, tx0, ty0, by_row

    @cached_property
    def _upper(self):
        sp = self.sp
        cells = sp.cells
        l1, l2 = cells.sizes
        up = cells.upper
        # upper line cuts the UR corner
        bad, by_row = self._cut(up[:, 0] * l1 + up[:, 1] * l2 + up[:, 2] < -sp.tol)
        c, r, U = sp.col[bad], sp.row[bad], sp.upper_of(bad)
        w, h = l1[sp.src[bad]], l2[sp.src[bad]]
        with np.errstate(invalid="ignore", divide="ignore"):
            # upper line at the top edge -> maximal x1; at the right edge -> maximal y1
            tx1 = -(U[:, 1] * h + U[:, 2]) / U[:, 0]
            ty1 = -(U[:, 0] * w + U[:, 2]) / U[:, 1]
        return c, r, tx1, ty1, by_row

    @cached_property
    def tx0(self) -> RangeMax:
        c, r, tx0, _, _ = self._lower
        return RangeMax(c * self.nrows + r, tx0, np.arange(c.shape[0]))

    @cached_property
    def ty0(self) -> RangeMax:
        c, r, _, ty0, by_row = self._lower
        return RangeMax(r * self.ncols + c, ty0, by_row)

    @cached_property
    def tx1(self) -> RangeMax:
        c, r, tx1, _, _ = self._upper
        return RangeMax(c * self.nrows + r, -tx1, np.arange(c.shape[0]))

    @cached_property
    def ty1(self) -> RangeMax:
        c, r, _, ty1, by_row = self._upper
        return RangeMax(r * self.ncols + c, -ty1, by_row)

    # -- direct answers: short ranges (the usual case) read their pieces ------

    def _values(self, which: str, p: np.ndarray) -> np.ndarray:
        """Threshold ``which`` of laid explicit pieces ``p`` (-inf where uncut),
        negated for the upper ones so that every query is a maximum."""
        sp = self.sp
        cells = sp.cells
        src = sp.src[p]
        with np.errstate(invalid="ignore", divide="ignore"):
            if which in ("tx0", "ty0"):
                L = cells.lower[src]
                t = -L[:, 2] / (L[:, 0] if which == "tx0" else L[:, 1])
                return np.where(L[:, 2] < -sp.tol, t, -np.inf)
            U = cells.upper[src]
            w = cells.ring1.edge_lengths[cells.i[src]]
            h = cells.ring2.edge_lengths[cells.j[src]]
            cut = U[:, 0] * w + U[:, 1] * h + U[:, 2] < -sp.tol
            if which == "tx1":
                t = -(U[:, 1] * h + U[:, 2]) / U[:, 0]
            else:
                t = -(U[:, 0] * w + U[:, 2]) / U[:, 1]
            return np.where(cut, -t, -np.inf)

    def _query(self, which: str, line, lo, hi) -> np.ndarray:
        """max of threshold ``which`` over line ``line`` (a column for tx*, a row for
        ty*) between positions ``lo <= k < hi`` along it."""
        line, lo, hi = (np.asarray(x, dtype=np.int64) for x in (line, lo, hi))
        n = np.maximum(hi - lo, 0)
        total = int(n.sum())
        if total > DIRECT_PER_QUERY * line.shape[0] + DIRECT_MIN:
            tree = getattr(self, which)
            base = line * (self.nrows if which[1] == "x" else self.ncols)
            return tree.query(base + lo, base + hi)
        out = np.full(line.shape, -np.inf)
        keys = self.sp.piece_keys
        if total == 0 or keys.shape[0] == 0:
            return out
        if which[1] == "x":  # along a column: its pieces are contiguous in the keys
            first = search(keys, line * self.nrows + lo)
            n = np.maximum(search(keys, line * self.nrows + hi) - first, 0)
            start = first
        else:  # along a row: look each cell up
            start = lo
        owner = np.repeat(np.arange(line.shape[0]), n)
        p = ragged_ranges(start, n)
        if which[1] == "y":
            p = self.sp.lookup(p, line[owner])
            owner, p = owner[p >= 0], p[p >= 0]
        if p.shape[0]:
            np.maximum.at(out, owner, self._values(which, p))
        return out

    def x0_min(self, col, r_lo, r_hi):
        """max tx0 over column ``col``, rows ``r_lo <= r < r_hi`` (an offset in the column)."""
        return self._query("tx0", col, r_lo, r_hi)

    def y0_min(self, row, c_lo, c_hi):
        """max ty0 over row ``row``, columns ``c_lo <= c < c_hi`` (an offset in the row)."""
        return self._query("ty0", row, c_lo, c_hi)

    def x1_max(self, col, r_lo, r_hi):
        """min tx1 over column ``col``, rows ``r_lo <= r < r_hi`` (an offset in the column)."""
        return -self._query("tx1", col, r_lo, r_hi)

    def y1_max(self, row, c_lo, c_hi):
        """min ty1 over row ``row``, columns ``c_lo <= c < c_hi`` (an offset in the row)."""
        return -self._query("ty1", row, c_lo, c_hi)


def corner_half_plane(sp: ConfigurationSpace, col, row, lower_left: bool):
    """Lower (or upper) half-plane of cells ``(col, row)`` in their local coordinates,
    and whether each cell is non-empty.

    A full cell of a run gets a half-plane that holds on the whole cell, so it
    never binds (a full cell contains its whole box).
    """
    col = np.asarray(col, dtype=np.int64)
    row = np.asarray(row, dtype=np.int64)
    k = sp.lookup(col, row)
    has = k >= 0
    full = np.zeros(col.shape, dtype=bool)
    full[~has] = sp.full_at(col[~has], row[~has])
    kk = np.where(has, k, 0)
    if len(sp):
        h = sp.lower_of(kk) if lower_left else sp.upper_of(kk)
    else:
        h = np.zeros((col.shape[0], 3))
    w = sp.col_arc[col + 1] - sp.col_arc[col]
    t = sp.row_arc[row + 1] - sp.row_arc[row]
    h = np.where(has[:, None], h, never_binding(col.shape[0], w, t, lower_left))
    return h, has | full


def never_binding(m: int, w, h, lower_left: bool) -> np.ndarray:
    """``m`` half-planes that hold on a whole ``w`` x ``h`` box (local coordinates)."""
    sign = 1.0 if lower_left else -1.0
    return np.column_stack([np.full(m, sign), np.full(m, sign), 1.0 + np.abs(w) + np.abs(h)])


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
    ll_box, lower, ur_box, upper, shift : ndarray
        The arguments of :func:`solve_ranges`: the lower-left corner in the
        local coordinates of cell ``(a, c)``, the upper-right one in those of
        cell ``(b, d)``, and the offset between the two cells' origins.
    ok : (m,) ndarray of bool
        False where a corner cell is empty.

    Notes
    -----
    O(m log k) for k pieces. The caller guarantees that the rest of each
    range is feasible (every grid vertex strictly inside it is interior).
    """
    a, b, c, d = (np.asarray(x, dtype=np.int64) for x in (a, b, c, d))
    lower, ok_l = corner_half_plane(sp, a, c, lower_left=True)
    upper, ok_u = corner_half_plane(sp, b, d, lower_left=False)
    ok = ok_l & ok_u
    wa, hc = sp.col_size(a), sp.row_size(c)
    wb, hd = sp.col_size(b), sp.row_size(d)
    x0lo = np.maximum(0.0, thr.x0_min(a, c + 1, d + 1))
    y0lo = np.maximum(0.0, thr.y0_min(c, a + 1, b + 1))
    x1hi = np.minimum(wb, thr.x1_max(b, c, d))
    y1hi = np.minimum(hd, thr.y1_max(d, a, b))
    zero = np.zeros(a.shape)
    ll_box = np.column_stack([x0lo, y0lo, wa, hc])
    ur_box = np.column_stack([zero, zero, x1hi, y1hi])
    shift = np.column_stack([sp.col_span(a, b), sp.row_span(c, d)])
    return ll_box, lower, ur_box, upper, shift, ok


def evaluate_ranges(sp, thr, a, b, c, d, criterion):
    """Closed-form best value and rectangle of each range (-inf where infeasible).

    The rectangle ``(x0, y0, x1, y1)`` has its lower-left corner in the local
    coordinates of cell ``(a, c)`` and its upper-right one in those of ``(b, d)``.
    """
    ll_box, lower, ur_box, upper, shift, ok = range_bounds(sp, thr, a, b, c, d)
    val, rect = solve_ranges(ll_box, lower, ur_box, upper, criterion, shift)
    return np.where(ok, val, -np.inf), rect
