"""Exact largest axis-parallel rectangle / square inside G.

The search is over *cell ranges* ``[a..b] x [c..d]`` of the extended grid (a
rectangle's corners lie in columns a, b and rows c, d); the best rectangle of
one range has a closed form (:mod:`icropt.two_finger.closed_form`). Which ranges
(``docs/algorithms.md``, section 3):

* ranges with ``a < b`` and ``c < d`` are feasible exactly when every grid
  vertex strictly inside them is interior. Let ``M`` be a maximal rectangle
  of interior vertices (:func:`icropt.two_finger.maximal_rectangles.maximal_rectangles`) holding
  an optimal, maximal rectangle's range; each side of that range is M's side
  or is pinned by a *special* cell on M's border (a corner outside its
  piece), and at most two sides leave M's. So the candidates are the M and
  their one- and two-side *trims*;
* ranges one column wide or one row high contain no grid vertex: they are
  swept separately (:func:`_thin_columns`).

Everything is searched best-first: a candidate is evaluated only while an
upper bound on it (its box, then the trim bound of
:func:`icropt.two_finger.bounds.trim_bound`, valid for all its trims too) beats the
best value found, so near-ties cost little and the trims of a range that
cannot win are never formed.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from .._checks import check_choice
from ..cells import transposed
from ..cspace import ConfigurationSpace, configuration_space
from ..errors import TooLargeError
from ..interval_sets import unique
from ..options import CRITERIA
from ..tolerances import ROUNDING_ULPS
from .bounds import box_bound, sides_bound, trim_bound
from .closed_form import (
    Thresholds,
    evaluate_ranges,
    never_binding,
    solve_ranges,
)
from .maximal_rectangles import interior_runs, maximal_rectangles
from .trims import TRIM_BLOCK, SpecialCells, trims

__all__ = ["CRITERIA", "Optimum", "optimise"]

#: Candidate ranges evaluated at a time in the best-first search.
CHUNK = 1 << 12
#: Candidates held before the running lower bound is refreshed while collecting.
REFRESH = 1 << 18
#: Segments per block of the one-column sweep.
THIN_BLOCK = 1 << 15
#: Most maximal rectangles held at once while collecting (about 40 bytes each, some
#: 200 MB at the limit with the temporaries of a refresh): when more than half of it
#: may still win after a refresh, :class:`~icropt.errors.TooLargeError` asks for a
#: simpler outline. A circle with radial noise 1e-9 of 4000 vertices (its optimum
#: nearly tied 4000 times) holds about 240 000.
MAX_RECTANGLES = 1 << 22
#: One run in SAMPLE starts the walks that give the first lower bound.
SAMPLE = 16
#: The trims of this many of the best sampled rectangles join the first lower bound,
#: where G has at most SAMPLE_TRIMS_PIECES laid explicit pieces per column.
SAMPLE_TRIMS = 64
SAMPLE_TRIMS_PIECES = 16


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
        Number of cell ranges evaluated in closed form.
    local : (4,) ndarray or None
        The same rectangle with its lower-left corner ``(x0, y0)`` in the local
        coordinates of cell ``(a, c)`` and its upper-right one in those of cell
        ``(b, d)``: exact even where those cells are far smaller than the
        arc lengths around them.
    """

    value: float
    rect: np.ndarray | None
    cell_range: tuple[int, int, int, int] | None
    n_candidates: int = 0
    local: np.ndarray | None = None


class _Best:
    """The best range found so far.

    With a width limit, a closed-form value is only an upper bound when the
    limit may bind on the range's border: such ranges wait in ``pending``
    (:meth:`offer` sorts them out) until :meth:`resolve` solves their
    programs, best bound first.
    """

    def __init__(self, value: float = 0.0, sp: ConfigurationSpace | None = None):
        self.value = value
        self.rect = None
        self.range = None
        self.count = 0
        self.width = None if sp is None else sp.cells.max_width
        self.touches = None
        if self.width is not None:
            from .width_programs import width_touches

            self.touches = width_touches(sp)
        self.pending: list[tuple[np.ndarray, np.ndarray]] = []

    def _take(self, val: np.ndarray, rect: np.ndarray, ranges: np.ndarray) -> None:
        if val.shape[0] == 0:
            return
        k = int(np.argmax(val))
        if val[k] > self.value:
            self.value = float(val[k])
            self.rect = np.asarray(rect[k], dtype=float)
            self.range = tuple(int(x) for x in ranges[k])

    def offer(self, val: np.ndarray, rect: np.ndarray, ranges: np.ndarray) -> None:
        self.count += int(val.shape[0])
        if val.shape[0] == 0:
            return
        if self.touches is None:
            self._take(val, rect, ranges)
            return
        live = val > self.value
        val, rect, ranges = val[live], rect[live], ranges[live]
        cut = self.touches(*ranges.T)
        self._take(val[~cut], rect[~cut], ranges[~cut])
        if cut.any():
            self.pending.append((ranges[cut], val[cut]))

    def resolve(self, sp: ConfigurationSpace, thr: Thresholds, criterion: str) -> None:
        """Solve the waiting ranges' width-limited programs while their bound beats the best."""
        if not self.pending:
            return
        from .width_programs import solve_width_ranges

        ranges = np.concatenate([p[0] for p in self.pending])
        bound = np.concatenate([p[1] for p in self.pending])
        self.pending = []
        order = np.argsort(-bound, kind="stable")
        ranges, bound = ranges[order], bound[order]
        s, step = 0, 16
        while s < ranges.shape[0] and bound[s] > self.value:
            chunk = ranges[s : s + step][bound[s : s + step] > self.value]
            val, rect = solve_width_ranges(sp, thr, chunk, criterion, self.width)
            self.count += int(chunk.shape[0])
            self._take(val, rect, chunk)
            s += step
            step = min(2 * step, 1024)


# ----------------------------------------------------------------------------
# ranges of two or more columns and rows


def _mirror_nearer(sp: ConfigurationSpace, r: np.ndarray) -> np.ndarray:
    """Each range of one ring's mirrored space, or its mirror image when that lies nearer.

    G is symmetric to the last bit there (``CellSet.twin``): the map
    ``(u, u') -> (u', u + L)`` takes the band onto itself, cell ``(x, y)`` to
    ``(y, x + n)`` with the corners and lines mirrored, so range
    ``[a..b] x [c..d]`` and ``[c..d] x [a+n..b+n]`` (moved back a period when
    ``c >= n``) hold the same rectangles, fingers swapped. With the offset
    ``o = (c + d) - (a + b)`` of a range, its image has ``2 n - o``: keeping
    the one with ``o <= n`` maps both to one range, so that the search
    evaluates each pair once. Integer arithmetic, exact.
    """
    if sp.cells.twin is None or r.shape[0] == 0:  # a twin only on one ring
        return r
    n = sp.cells.ring1.n
    a, b, c, d = (r[:, k] for k in range(4))
    far = np.flatnonzero((c + d) - (a + b) > n)
    if far.shape[0] == 0:
        return r
    out = r.copy()
    a, b, c, d = a[far], b[far], c[far], d[far]
    back = np.where(c >= n, n, 0)
    out[far] = np.column_stack([c - back, d - back, a + n - back, b + n - back])
    return out


def _unique_ranges(sp: ConfigurationSpace, r: np.ndarray) -> np.ndarray:
    """Unique rows of an (m, 4) array of cell ranges, via one int64 key."""
    nc, nr = sp.ncols, sp.nrows
    key = ((r[:, 0] * nc + r[:, 1]) * nr + r[:, 2]) * nr + r[:, 3]
    _, first = unique(key, return_index=True)
    return r[first]


def _best_first(sp, thr, best: _Best, cand: np.ndarray, bound: np.ndarray, criterion,
                trims: bool = False) -> list[tuple[np.ndarray, np.ndarray]]:  # fmt: skip
    """Evaluate candidate ranges in decreasing order of ``bound`` while it beats ``best``.

    With ``trims``, each candidate is a maximal rectangle of interior vertices,
    and its trims may beat it: the candidates whose trim bound
    (:func:`icropt.two_finger.bounds.trim_bound`) still beats ``best`` after their own
    evaluation are returned, with that bound, for :func:`_trim_best_first`.
    """
    order = np.argsort(-bound, kind="stable")
    cand, bound = cand[order], bound[order]
    live: list[tuple[np.ndarray, np.ndarray]] = []
    s = 0
    while s < cand.shape[0] and bound[s] > best.value:
        chunk, cb = cand[s : s + CHUNK], bound[s : s + CHUNK]
        s += CHUNK
        chunk = chunk[cb > best.value]
        a, b, c, d = chunk.T
        tight = trim_bound(sp, a, b, c, d, criterion, trims=trims)
        chunk, tight = chunk[tight > best.value], tight[tight > best.value]
        if chunk.shape[0] == 0:
            continue
        a, b, c, d = chunk.T
        val, rect = evaluate_ranges(sp, thr, a, b, c, d, criterion)
        best.offer(val, rect, chunk)
        if trims:
            keep = tight > best.value
            if keep.any():
                live.append((chunk[keep], tight[keep]))
    return live


def _trim_best_first(sp, thr, special, best: _Best, live, criterion) -> None:
    """The trims of maximal rectangles whose trim bound beats ``best``, best bound first.

    The trims come in blocks of bounded size (:func:`icropt.two_finger.trims.trims`), gathered
    up to :data:`icropt.two_finger.trims.TRIM_BLOCK` and evaluated best first.
    """
    if not live:
        return
    cand = np.concatenate([x[0] for x in live])
    bound = np.concatenate([x[1] for x in live])
    order = np.argsort(-bound, kind="stable")
    cand, bound = cand[order], bound[order]
    s = 0
    while s < cand.shape[0] and bound[s] > best.value:
        alive = bound[s : s + CHUNK] > best.value
        chunk, cb = cand[s : s + CHUNK][alive], bound[s : s + CHUNK][alive]
        s += CHUNK
        # the blocks of trims gathered up to TRIM_BLOCK: one best-first pass each
        pending: list[np.ndarray] = []
        held = 0
        blocks = trims(special, chunk, criterion, lambda: best.value, best.width is None, cb)
        for tr in itertools.chain(blocks, [None]):
            if tr is not None:
                pending.append(tr)
                held += tr.shape[0]
            if held and (tr is None or held >= TRIM_BLOCK):
                tc = _unique_ranges(sp, _mirror_nearer(sp, np.concatenate(pending)))
                pending, held = [], 0
                _best_first(sp, thr, best, tc, box_bound(sp, *tc.T, criterion), criterion)


def _first_bound(sp, thr, best: _Best, criterion: str, runs, first):
    """A first lower bound from the walks of one run in SAMPLE: the best few of their
    maximal rectangles, evaluated exactly.

    Returns the evaluated rectangles, (k, 4), for their trims (:func:`optimise`).
    """
    sample = (np.arange(runs[0].shape[0]) % SAMPLE == 0) & first
    top: list[tuple[np.ndarray, np.ndarray]] = []
    for v1, v2, w1, w2 in maximal_rectangles(runs, starts=sample):
        M = np.column_stack([v1 - 1, v2, w1 - 1, w2])
        bnd = box_bound(sp, *M.T, criterion)
        k = np.argsort(-bnd)[:64]
        top.append((M[k], bnd[k]))
    if not top:
        return np.zeros((0, 4), dtype=np.int64)
    cand = np.concatenate([t[0] for t in top])
    bnd = np.concatenate([t[1] for t in top])
    cand = cand[np.argsort(-bnd)[:CHUNK]]
    val, rect = evaluate_ranges(sp, thr, *cand.T, criterion)
    best.offer(val, rect, cand)
    return cand


def _two_d(sp: ConfigurationSpace, thr: Thresholds, best: _Best, criterion: str, runs, first):
    """Maximal rectangles of interior vertices, evaluated best first (their trims later).

    ``runs`` are the interior runs, ``first`` those that start the walks. Returns
    the rectangles whose trims may still beat ``best`` (:func:`_trim_best_first`).
    """
    held: list[tuple[np.ndarray, np.ndarray]] = []
    size = 0
    refresh = REFRESH
    X, Y = sp.col_arc, sp.row_arc
    area = criterion == "area"

    n1 = sp.cells.ring1.n
    mirrored = sp.cells.twin is not None

    def promising(v1, v2, w1, w2):
        w = X[v2 + 1] - X[v1 - 1]
        h = Y[w2 + 1] - Y[w1 - 1]
        ok = (w * h if area else np.minimum(w, h)) > best.value
        if mirrored:
            # a rectangle farther from the diagonal than its mirror image is that image
            # (_mirror_nearer), found by another walk: one of the two is held
            ok &= (w1 + w2) - (v1 + v2) <= n1
        return ok

    for v1, v2, w1, w2 in maximal_rectangles(runs, keep=promising, starts=first):
        if v1.shape[0] == 0:
            continue
        M = np.column_stack([v1 - 1, v2, w1 - 1, w2])
        held.append((M, box_bound(sp, M[:, 0], M[:, 1], M[:, 2], M[:, 3], criterion)))
        size += M.shape[0]
        if size >= refresh:
            # raise the lower bound with the most promising ranges held so far,
            # then forget what can no longer win: memory stays bounded
            cand = np.concatenate([h[0] for h in held])
            bound = np.concatenate([h[1] for h in held])
            top = np.argsort(-bound)[:CHUNK]
            val, rect = evaluate_ranges(sp, thr, *cand[top].T, criterion)
            best.offer(val, rect, cand[top])
            keep = bound > best.value
            held = [(cand[keep], bound[keep])]
            size = int(keep.sum())
            # held are at most the next refresh's size and one batch
            if 2 * size > MAX_RECTANGLES:
                raise TooLargeError(
                    f"the graspable set has more than {MAX_RECTANGLES // 2:,} maximal "
                    "rectangles that may hold the optimum; simplify the outline first, e.g. "
                    "with shapely's simplify(tolerance) or the CLI's --simplify TOL"
                )
            refresh = max(REFRESH, 2 * size)
    if not held:
        return []
    cand = np.concatenate([h[0] for h in held])
    bound = np.concatenate([h[1] for h in held])
    if sp.cells.twin is not None:
        # a maximal rectangle and its mirror image are one candidate
        cand = _unique_ranges(sp, _mirror_nearer(sp, cand))
        bound = box_bound(sp, *cand.T, criterion)
    return _best_first(sp, thr, best, cand, bound, criterion, trims=True)


# ----------------------------------------------------------------------------
# ranges one column wide


def _segments(sp: ConfigurationSpace):
    """Non-empty cells of each column as segments: explicit pieces and runs, sorted.

    Returns ``(col, r0, r1, piece)`` with ``piece`` the laid explicit piece
    index, or -1 for a run of full cells. Both inputs are sorted by
    (column, row): they are merged, not sorted again.
    """
    # columns n1 .. 2 n1 - 1 repeat columns 0 .. n1 - 1 (shifted up by a period on
    # one ring), and a symmetric ring's columns repeat with its rotation period:
    # ranges starting further right are translates of ranges already swept
    m, q = sp.start_block
    pos = np.searchsorted(sp.piece_keys[:m], sp.run_keys[:q]) + np.arange(q)
    is_run = np.zeros(m + q, dtype=bool)
    is_run[pos] = True
    col = np.empty(m + q, dtype=np.int64)
    r0 = np.empty(m + q, dtype=np.int64)
    r1 = np.empty(m + q, dtype=np.int64)
    piece = np.full(m + q, -1, dtype=np.int64)
    col[is_run], r0[is_run], r1[is_run] = sp.run_col[:q], sp.run_r0[:q], sp.run_r1[:q]
    col[~is_run], r0[~is_run], r1[~is_run] = sp.col[:m], sp.row[:m], sp.row[:m]
    piece[~is_run] = np.arange(m)
    return col, r0, r1, piece


def _thin_columns(sp: ConfigurationSpace, criterion: str, best: _Best) -> None:
    """Best rectangle among ranges one column wide, pruned by ``best``.

    A range runs over consecutive segments of one column; a run of full cells
    constrains nothing, so a range may start or end in a run only at its ends
    (starting lower or ending higher inside a run only adds room). Every
    segment starts a range, vectorised over all of them; each step adds the
    next segment, updating the running bounds on x0 and x1. A range is solved
    in closed form only while its bound beats ``best``, and a start is dropped
    once no longer range can: besides the box, a rectangle's lower-left corner
    lies in the start segment and its upper-right corner in the end segment,
    so ``a + b`` is at most the spread of ``x + y`` between them (on the thin
    slivers of spiky objects far tighter than the box).
    """
    col, r0, r1, piece = _segments(sp)
    n = col.shape[0]
    if n == 0:
        return
    # blocks of whole columns (a range never leaves its column), small enough to
    # stay in cache
    cuts = np.flatnonzero(col[1:] != col[:-1]) + 1
    bounds = np.unique(
        np.concatenate(
            [
                [0],
                cuts[np.searchsorted(cuts, np.arange(THIN_BLOCK, n, THIN_BLOCK))]
                if cuts.shape[0]
                else [],
                [n],
            ]
        ).astype(np.int64)
    )
    for s0, s1 in zip(bounds[:-1], bounds[1:], strict=True):
        _thin_block(sp, criterion, best, col[s0:s1], r0[s0:s1], r1[s0:s1], piece[s0:s1])


def _thin_block(sp, criterion, best, col, r0, r1, piece) -> None:
    """:func:`_thin_columns` on a block of whole columns' segments."""
    n = col.shape[0]
    ca, cb = sp.col_arc, sp.row_arc
    nxt_ok = np.zeros(n, dtype=bool)
    nxt_ok[:-1] = (col[1:] == col[:-1]) & (r0[1:] == r1[:-1] + 1)
    # top of the chain of consecutive segments each one belongs to
    brk = np.where(~nxt_ok, np.arange(n), n)
    chain_end = np.minimum.accumulate(brk[::-1])[::-1]
    top = cb[r1[chain_end] + 1]
    has = piece >= 0
    ex = np.flatnonzero(has)
    pk = piece[ex]
    width = sp.col_size(col)
    height = sp.row_span(r0, r1 + 1)
    # extremes of x + y over each segment, in its own cell's coordinates: min
    # (where a lower-left corner can be), max (where an upper-right one can)
    smin = np.zeros(n)
    smax = width + height
    if ex.shape[0]:
        ext = sp.sums[sp.src[pk]]
        smin[ex] = ext[:, 1]
        smax[ex] = ext[:, 0]

    # the segments' lines, read only for the ranges still alive (most starts die
    # at their first bound on spiky objects)
    def lines(seg: np.ndarray, lower_left: bool) -> np.ndarray:
        # a run's cells are full: a line that holds on the whole segment
        out = never_binding(seg.shape[0], width[seg], height[seg], lower_left)
        k = piece[seg]
        has_line = k >= 0
        out[has_line] = (sp.lower_of if lower_left else sp.upper_of)(k[has_line])
        return out

    def tx0(seg: np.ndarray) -> np.ndarray:
        # bound on x0, an offset in the column, from a segment's lower line once it
        # lies above the start: the line at the segment's bottom edge
        out = np.full(seg.shape[0], -np.inf)
        k = np.flatnonzero(piece[seg] >= 0)
        if k.shape[0]:
            low = sp.lower_of(piece[seg[k]])
            with np.errstate(invalid="ignore", divide="ignore"):
                cut = low[:, 2] < -sp.tol
                out[k] = np.where(cut, -low[:, 2] / low[:, 0], -np.inf)
        return out

    def tx1(seg: np.ndarray) -> np.ndarray:
        # bound on x1 from a segment's upper line once it lies below the end: the
        # line at the segment's top edge
        out = np.full(seg.shape[0], np.inf)
        k = np.flatnonzero(piece[seg] >= 0)
        if k.shape[0]:
            s_ = seg[k]
            upp = sp.upper_of(piece[s_])
            with np.errstate(invalid="ignore", divide="ignore"):
                up_top = upp[:, 1] * height[s_] + upp[:, 2]
                cut = upp[:, 0] * width[s_] + up_top < -sp.tol
                out[k] = np.where(cut, -up_top / upp[:, 0], np.inf)
        return out

    # largest smax from each segment to the top of its chain (chains are
    # contiguous), in arc length, with a margin for rounding (a bound must not shrink)
    base = cb[r0]
    margin = ROUNDING_ULPS * np.spacing(max(float(ca[-1]), float(cb[-1]), 1.0))
    ends = np.concatenate([[True], ~nxt_ok[::-1][1:]])
    smax_ahead = _segmented_cummax((base + smax)[::-1], ends)[::-1] + margin
    start = np.arange(n)
    cur = start.copy()
    x0lo = np.zeros(n)
    x1hi = width.copy()
    while start.shape[0]:
        wid = x1hi - x0lo
        room = top[start] - cb[r0[start]]
        ub = sides_bound(wid, room, smax_ahead[cur] - (base[start] + smin[start]), criterion)
        alive = (ub > best.value) & (wid > 0)
        start, cur, x0lo, x1hi = start[alive], cur[alive], x0lo[alive], x1hi[alive]
        if start.shape[0] == 0:
            break
        # the range from start to cur: its own bound first, in the frames of its
        # two end segments (exact even for tiny cells)
        lift = np.where(cur == start, 0.0, sp.row_span(r0[start], r0[cur]))
        h = lift + height[cur]
        own = sides_bound(x1hi - x0lo, h, lift + smax[cur] - smin[start], criterion)
        ev = own > best.value
        if ev.any():
            s_, c_ = start[ev], cur[ev]
            zero = np.zeros(s_.shape)
            ll_box = np.column_stack([x0lo[ev], zero, width[s_], height[s_]])
            ur_box = np.column_stack([zero, zero, x1hi[ev], height[c_]])
            shift = np.column_stack([zero, lift[ev]])
            val, rect = solve_ranges(
                ll_box, lines(s_, True), ur_box, lines(c_, False), criterion, shift
            )
            # a segment that is a run is a block of rows: its corner may lie in any
            # of them; name the row that holds it
            rect, rows = _in_rows(sp, rect, r0[s_], r1[s_], r0[c_], r1[c_])
            a = col[s_]
            best.offer(val, rect, np.column_stack([a, a, rows]))
        # grow by one segment: the current end's upper line now binds x1 at its
        # top edge, the next segment's lower line binds x0 at its bottom edge
        go = nxt_ok[cur]
        start, cur, x0lo, x1hi = start[go], cur[go] + 1, x0lo[go], x1hi[go]
        x1hi = np.minimum(x1hi, tx1(cur - 1))
        x0lo = np.maximum(x0lo, tx0(cur))


def _in_rows(sp, rect, s0, s1, e0, e1):
    """Corners given in their segments' frames -> in their own rows' cells.

    Returns the rectangle with each corner in the local coordinates of the row
    that holds it, and those rows ``(c, d)``.
    """
    Y = sp.row_arc
    y0 = Y[s0] + rect[:, 1]
    y1 = Y[e0] + rect[:, 3]
    c = np.clip(np.searchsorted(Y, y0, side="right") - 1, s0, s1)
    d = np.clip(np.searchsorted(Y, y1, side="left") - 1, e0, e1)
    out = rect.copy()
    out[:, 1] = rect[:, 1] - sp.row_span(s0, c)
    out[:, 3] = rect[:, 3] - sp.row_span(e0, d)
    return out, np.column_stack([c, d])


def _segmented_cummax(x: np.ndarray, seg_start: np.ndarray) -> np.ndarray:
    """Running maximum of ``x`` restarting where ``seg_start`` is True."""
    seg = np.cumsum(seg_start) - 1
    # offset each segment above every earlier one, so one running max serves all
    span = float(np.max(x) - np.min(x)) + 1.0 if x.shape[0] else 1.0
    lifted = x + seg * span
    return np.maximum.accumulate(lifted) - seg * span


def _max_size(arc: np.ndarray) -> float:
    """Largest cell size along one axis (a bound on any one-cell-wide range's side)."""
    return float(np.diff(arc).max()) if arc.shape[0] > 1 else 0.0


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
    Let p be the number of laid explicit pieces and runs, and r the number of
    interior runs. Finding the interior runs is O((p + r) log(p + r)); the
    walk over them costs a few array operations per (start column, end
    column) pair of a run chain -- on a band-shaped G of width w about
    (columns) x w, with no sorting; each maximal rectangle costs its box
    bound, and only those whose bound beats the best value so far are
    evaluated, with their trims, best first. The one-column sweep costs a few
    operations per segment step while its bound beats the best value.
    """
    check_choice("criterion", criterion, CRITERIA)
    if sp.n_laid == 0:
        return Optimum(0.0, None, None, 0)
    thr = Thresholds(sp)
    best = _Best(0.0, sp)
    special = SpecialCells(sp)
    runs = interior_runs(sp)
    # rectangles whose first column is a period or more to the right are
    # translates of rectangles whose first column is less: start there only (the
    # period is n1, or the ring's rotation period)
    first = runs[0] <= sp.period
    sampled = _first_bound(sp, thr, best, criterion, runs, first)
    # ranges one column wide: at most one cell wide and a ring long. Before the
    # walks and the trims: on spiky objects and long edges they are where the best
    # value is, and it prunes both
    w_max = _max_size(sp.col_arc)
    other = float(sp.row_arc[-1])
    bound = w_max * other if criterion == "area" else w_max
    if bound > best.value:
        _thin_columns(sp, criterion, best)
    # the trims of the few best sampled rectangles: where the optimum needs a trim
    # (a near-circle's), the walks then hold and bound far fewer rectangles. Only
    # where G has few explicit pieces per column: the long ranges of these trims
    # need the threshold trees, cheap there, costly on spiky objects
    if sampled.shape[0] and len(sp) <= SAMPLE_TRIMS_PIECES * sp.ncols:
        tight = trim_bound(sp, *sampled.T, criterion)
        k = np.argsort(-tight)[:SAMPLE_TRIMS]
        _trim_best_first(sp, thr, special, best, [(sampled[k], tight[k])], criterion)
    live = _two_d(sp, thr, best, criterion, runs, first) if runs[0].shape[0] else []
    _trim_best_first(sp, thr, special, best, live, criterion)
    best.resolve(sp, thr, criterion)
    results = [(best.value, best.rect, best.range, best.count, False)]
    # ranges one row high: the columns of the transposed space. On one ring
    # they are mirror images of ranges one column wide, already searched.
    if not sp.cells.same_ring:
        h_max = _max_size(sp.row_arc)
        other = float(sp.col_arc[-1])
        bound = h_max * other if criterion == "area" else h_max
        if bound > best.value:
            tsp = configuration_space(transposed(sp.cells))
            tbest = _Best(best.value, tsp)
            _thin_columns(tsp, criterion, tbest)
            tbest.resolve(tsp, Thresholds(tsp), criterion)
            if tbest.rect is not None:
                results.append((tbest.value, tbest.rect, tbest.range, tbest.count, True))
    val, r, g, _, flip = max(results, key=lambda t: t[0])
    count = sum(t[3] for t in results)
    if r is None or not np.isfinite(val) or val <= 0:
        return Optimum(0.0, None, None, count)
    r = np.asarray(r, dtype=float)
    if flip:
        r = r[[1, 0, 3, 2]]
        g = (g[2], g[3], g[0], g[1])
    a, b, c, d = g
    X, Y = sp.col_arc, sp.row_arc
    glob = np.array([X[a] + r[0], Y[c] + r[1], X[b] + r[2], Y[d] + r[3]])
    return Optimum(float(val), glob, g, count, r)
