"""Exact largest axis-parallel rectangle / square inside G.

The search is over *cell ranges* ``[a..b] x [c..d]`` of the extended grid (a
rectangle's corners lie in columns a, b and rows c, d); the best rectangle of
one range has a closed form (:mod:`icropt.ranges`). Which ranges: a range with
``a < b`` and ``c < d`` is feasible exactly when every grid vertex strictly
inside it is interior (:mod:`icropt.rectangles`). Let ``M = [A..B] x [C..D]``
be any such range containing the range of an optimal, maximal rectangle R*.
Then each side of R*'s range is either M's side, or is pinned by a cell on
M's border whose corner is not in its piece (a corner line of R* binds there,
or that cell blocks R* from growing); see ``docs/algorithms.md``. So the
candidates are the maximal all-interior vertex rectangles, times a few
special positions on their borders. Ranges one column wide or one row high,
which contain no grid vertex, are swept separately and pruned by an upper
bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cspace import ConfigurationSpace
from .errors import ParameterError
from .ranges import Thresholds, absolute_half_plane, evaluate_ranges, solve_ranges
from .rectangles import LL, LR, UL, UR, interior_vertices, maximal_rectangles, unique_rows

__all__ = ["CRITERIA", "Optimum", "optimise"]

CRITERIA = ("area", "square")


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
# candidate ranges from a rectangle of interior vertices


class _Special:
    """Cells whose given corner is not strictly inside their piece, by row and column."""

    def __init__(self, sp: ConfigurationSpace):
        self.ncols, self.nrows = sp.ncols, sp.nrows
        self.byrow = []
        self.bycol = []
        for corner in (LL, LR, UL, UR):
            out = ~sp.corner_in(corner, strict=True)
            self.byrow.append(np.sort(sp.row[out] * sp.ncols + sp.col[out]))
            # the pieces are sorted by (col, row): these keys are sorted already
            self.bycol.append(sp.col[out] * sp.nrows + sp.row[out])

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


def _box_bound(sp: ConfigurationSpace, a, b, c, d, criterion: str) -> np.ndarray:
    """Upper bound of every rectangle inside the cells ``[a..b] x [c..d]``."""
    w = sp.col_arc[b + 1] - sp.col_arc[a]
    h = sp.row_arc[d + 1] - sp.row_arc[c]
    return w * h if criterion == "area" else np.minimum(w, h)


def _two_d_candidates(sp: ConfigurationSpace, thr: Thresholds, criterion: str):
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
    cand = unique_rows(cand, np.array([sp.ncols, sp.ncols, sp.nrows, sp.nrows]))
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
        val, rect = evaluate_ranges(sp, thr, a, b, c, d, criterion)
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
        lower = absolute_half_plane(sp.lower_of(s_idx), ca[a], cb[c])
        upper = absolute_half_plane(sp.upper_of(c_idx), ca[a], cb[d])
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
        up = sp.upper_of(c_idx)
        w_, h_ = width[c_idx], sp.heights[c_idx]
        with np.errstate(invalid="ignore", divide="ignore"):
            tx1 = ca[a] - (up[:, 1] * h_ + up[:, 2]) / up[:, 0]
        x1hi = np.where(up[:, 0] * w_ + up[:, 1] * h_ + up[:, 2] < 0, np.minimum(x1hi, tx1), x1hi)
        nx = np.where(has, nxt, 0)
        lo = sp.lower_of(nx)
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
    thr = Thresholds(sp)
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
