"""Interior grid vertices of G and the maximal rectangles they form.

A grid vertex ``(col_arc[v], row_arc[w])`` is *interior* when the four pieces
around it contain it. A cell range ``[a..b] x [c..d]`` with ``a < b`` and
``c < d`` holds a rectangle touching all its cells exactly when every grid
vertex strictly inside it is interior, so the feasible ranges are the
all-interior rectangles of the vertex grid.

Both are computed on *runs*: :func:`interior_runs` gives, per vertex column,
the runs of consecutive interior vertices (from the explicit pieces and the
runs of full cells, never cell by cell), and :func:`maximal_rectangles` walks
them column by column. On smooth objects a column holds one or a few runs.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from ..cspace import ConfigurationSpace
from ..errors import TooLargeError
from ..interval_sets import intersect, merge, ragged_ranges, search

__all__ = ["interior_runs", "interior_vertices", "maximal_rectangles", "LL", "LR", "UL", "UR"]

#: Corner order of :meth:`ConfigurationSpace.corner_in`.
LL, LR, UL, UR = 0, 1, 2, 3

#: Most walks :func:`maximal_rectangles` holds at once (about 150 bytes each with
#: their temporaries: some 300 MB at the limit). They are counted before each step
#: forms them; beyond the limit :class:`~icropt.errors.TooLargeError` asks for a
#: simpler outline. Random stars of 4000 vertices need about 84 000.
MAX_WALKS = 1 << 21


def _edge_runs(sp: ConfigurationSpace, below: int, above: int, strict: bool = False):
    """Per cell column c, the vertex rows w where cell (c, w-1) holds corner ``below``
    and cell (c, w) holds corner ``above``; as a grouped interval set by column.
    With ``strict``, only where both hold it strictly (beyond the tolerance).

    Only the first period's columns are computed: column ``c + n`` is column
    ``c`` moved up by ``n`` rows on one ring, by none on two (the layout lays
    the pieces so), and a column's runs depend on that column alone.
    """
    n1 = sp.cells.ring1.n
    lift = n1 if sp.cells.same_ring else 0
    m, q = sp.first_period
    run_col, run_r0, run_r1 = sp.run_col[:q], sp.run_r0[:q], sp.run_r1[:q]
    parts_g, parts_lo, parts_hi = [], [], []
    # inside a run of full cells every junction holds
    inner = run_r1 > run_r0
    parts_g.append(run_col[inner])
    parts_lo.append(run_r0[inner] + 1)
    parts_hi.append(run_r1[inner])
    if m:
        col, row = sp.col[:m], sp.row[:m]
        c_below = sp.corner_in(below, strict=strict, count=m)
        c_above = sp.corner_in(above, strict=strict, count=m)
        # explicit pieces stacked on each other: neighbours in the sorted order
        stacked = (col[1:] == col[:-1]) & (row[1:] == row[:-1] + 1)
        ok = stacked & c_below[:-1] & c_above[1:]
        parts_g.append(col[1:][ok])
        parts_lo.append(row[1:][ok])
        parts_hi.append(row[1:][ok])
        # an explicit piece under (over) a full cell of a run
        top_free = np.ones(m, dtype=bool)
        top_free[:-1] = ~stacked
        bot_free = np.ones(m, dtype=bool)
        bot_free[1:] = ~stacked
        k = np.flatnonzero(top_free & c_below)
        k = k[sp.full_at(col[k], row[k] + 1)]
        parts_g.append(col[k])
        parts_lo.append(row[k] + 1)
        parts_hi.append(row[k] + 1)
        k = np.flatnonzero(bot_free & c_above)
        k = k[sp.full_at(col[k], row[k] - 1)]
        parts_g.append(col[k])
        parts_lo.append(row[k])
        parts_hi.append(row[k])
    # a run's ends next to another run (runs of one column may follow each other)
    if q:
        k = sp.full_at(run_col, run_r0 - 1)
        parts_g.append(run_col[k])
        parts_lo.append(run_r0[k])
        parts_hi.append(run_r0[k])
    g, lo, hi = merge(np.concatenate(parts_g), np.concatenate(parts_lo), np.concatenate(parts_hi))
    # the second period: the same runs, translated (sorted, as columns n1.. follow)
    keep = g + n1 < sp.ncols
    return (
        np.concatenate([g, g[keep] + n1]),
        np.concatenate([lo, lo[keep] + lift]),
        np.concatenate([hi, hi[keep] + lift]),
    )


def interior_runs(
    sp: ConfigurationSpace, strict: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Runs of interior grid vertices, per vertex column.

    Parameters
    ----------
    sp : ConfigurationSpace
    strict : bool
        Only the *strictly* interior vertices: each of the four cells around
        holds it beyond the tolerance (a strictly full cell holds all its
        corners so). The trims use them to decide that a side is pinned.

    Returns
    -------
    v, w0, w1 : (k,) ndarray of int64
        Vertex column ``v`` holds the interior vertices ``w0 .. w1`` (vertex
        ``(v, w)`` is the point ``(col_arc[v], row_arc[w])``); sorted by (v, w0),
        disjoint and not adjacent within a column.

    Notes
    -----
    O((p + r) log(p + r)) for p laid explicit pieces and r laid runs: vertex
    ``(v, w)`` is interior exactly when it is a right-edge vertex of column
    ``v - 1`` (cells ``(v-1, w-1)`` and ``(v-1, w)`` hold their upper-right
    and lower-right corners) and a left-edge vertex of column ``v``.
    """
    rg, rlo, rhi = _edge_runs(sp, UR, LR, strict)
    lg, llo, lhi = _edge_runs(sp, UL, LL, strict)
    return intersect((rg + 1, rlo, rhi), (lg, llo, lhi))


def interior_vertices(sp: ConfigurationSpace) -> tuple[np.ndarray, np.ndarray]:
    """Every interior grid vertex, sorted by (v, w) (expanded from :func:`interior_runs`).

    Meant for small spaces and tests: it takes memory in proportion to the
    number of vertices.
    """
    v, w0, w1 = interior_runs(sp)
    counts = w1 - w0 + 1
    return np.repeat(v, counts), ragged_ranges(w0, counts)


def maximal_rectangles(
    runs: tuple[np.ndarray, np.ndarray, np.ndarray],
    keep: Callable[..., np.ndarray] | None = None,
    starts: np.ndarray | None = None,
) -> Iterator[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """Maximal all-interior rectangles of the vertex grid, in batches.

    Parameters
    ----------
    runs : (v, w0, w1) tuple of (k,) ndarray
        The interior runs (:func:`interior_runs`).
    keep : callable, optional
        ``keep(v1, v2, w1, w2) -> bool mask``: a filter applied before the
        (costlier) test of maximality on the left; only rectangles it keeps are
        yielded.
    starts : (k,) ndarray of bool, optional
        Only the rectangles whose first column's run is one of these (all by default).

    Yields
    ------
    v1, v2, w1, w2 : (m,) ndarray of int64
        Rectangles ``[v1..v2] x [w1..w2]`` of interior vertices, each maximal
        (no side can move outwards); batch ``k`` holds those ``k + 1`` columns
        wide. Every all-interior rectangle lies inside at least one of them,
        and each is yielded once.

    Notes
    -----
    Every run starts a walk to the right; a walk steps into each run of the
    next column that overlaps its rows, keeping the common rows. A walk is
    its columns and rows; it is maximal when no run of the column before or
    after holds all its rows. O(W log k) per step for W live walks: the total
    is the number of (start column, end column, path) triples, which on a
    band-shaped G of width w is about (number of columns) x w -- the number
    of its maximal rectangles, each found with a few array operations and
    no sorting.
    """
    v, w0, w1 = runs
    if v.shape[0] == 0:
        return
    stride = int(w1.max()) + 3
    key_lo = v * stride + w0
    key_hi = v * stride + w1
    n = v.shape[0]
    # each run's successors (the runs of the next column that overlap it) and
    # predecessors, as stretches of the sorted runs: a walk's successors are those
    # of its current run that overlap its rows (on a band-shaped G one, or none)
    s_lo = search(key_hi, (v + 1) * stride + w0, side="left")
    s_hi = search(key_lo, (v + 1) * stride + w1, side="right")
    p_lo = search(key_hi, (v - 1) * stride + w0, side="left")
    p_hi = search(key_lo, (v - 1) * stride + w1, side="right")
    first_runs = np.arange(n) if starts is None else np.flatnonzero(starts)
    _check_walks(first_runs.shape[0], n)
    origin = first_runs.copy()  # the run each walk started in
    cur = first_runs.copy()  # the run it is in
    start = v[first_runs]
    col = start.copy()
    lo = w0[first_runs]
    hi = w1[first_runs]
    while start.shape[0]:
        # successors: runs of column col + 1 overlapping [lo, hi]
        first, last = s_lo[cur], s_hi[cur]
        f = np.minimum(first, n - 1)
        simple = int((last - first).max()) <= 1
        if simple:  # one successor at most: it overlaps the walk's rows, or not
            a0, a1 = w0[f], w1[f]
            step = (last > first) & (a1 >= lo) & (a0 <= hi)
            grows = step & (a0 <= lo) & (a1 >= hi)
        else:  # rows narrower than the run: search among its successors
            first = search(key_hi, (col + 1) * stride + lo, side="left")
            last = search(key_lo, (col + 1) * stride + hi, side="right")
            f = np.minimum(first, n - 1)
            count = np.maximum(last - first, 0)
            grows = (count > 0) & (w0[f] <= lo) & (w1[f] >= hi)
        emits = ~grows
        if keep is not None and 2 * int(emits.sum()) > emits.shape[0]:
            emits &= keep(start, col, lo, hi)  # most walks emit: filter them all at once
            emit = np.flatnonzero(emits)
        else:
            emit = np.flatnonzero(emits)
            if keep is not None:
                emit = emit[keep(start[emit], col[emit], lo[emit], hi[emit])]
        es, ec, el, eh, eo = start[emit], col[emit], lo[emit], hi[emit], origin[emit]
        # maximal on the left unless a run of the column before holds all the rows:
        # one of the start run's predecessors
        a, b = p_lo[eo], p_hi[eo]
        if es.shape[0] == 0 or int((b - a).max()) <= 1:
            q = np.minimum(a, n - 1)
            left = (b > a) & (w0[q] <= el) & (w1[q] >= eh)
        else:
            p = search(key_lo, (es - 1) * stride + el, side="right") - 1
            q = np.maximum(p, 0)
            left = (p >= 0) & (v[q] == es - 1) & (w0[q] <= el) & (w1[q] >= eh)
        yield es[~left], ec[~left], el[~left], eh[~left]
        if simple:  # no walk branches: the next step's are fewer
            owner = np.flatnonzero(step)
            nxt = first[owner]
        else:
            _check_walks(int(count.sum()), n)  # counted before they are formed
            owner = np.repeat(np.arange(start.shape[0]), count)
            nxt = ragged_ranges(first, count)
        start, origin, cur = start[owner], origin[owner], nxt
        col = col[owner] + 1
        lo = np.maximum(lo[owner], w0[nxt])
        hi = np.minimum(hi[owner], w1[nxt])


def _check_walks(count: int, runs: int) -> None:
    """Refuse more than :data:`MAX_WALKS` walks at once, before they are formed."""
    if count > MAX_WALKS:
        raise TooLargeError(
            f"the graspable set has {runs:,} runs of interior vertices whose walks would "
            f"need {count:,} at once (more than {MAX_WALKS:,}); simplify the outline first, "
            "e.g. with shapely's simplify(tolerance) or the CLI's --simplify TOL"
        )
