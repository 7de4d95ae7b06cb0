"""Trims of the maximal rectangles: the candidate ranges inside each one.

An optimal range lies inside a maximal rectangle ``M`` of interior vertices
with each of its sides either M's own or moved to a *special* position on M's
border (a cell whose corner lies outside its piece), at most two sides moved
(``docs/algorithms.md``, section 3, "Why a few trims of each maximal
rectangle suffice" and "Which trims: pinned sides, rules, shared trims,
bounds"). :class:`SpecialCells` finds the special cells along rows and columns,
:func:`trims` forms the trims of a batch of maximal rectangles in blocks of
bounded size.

Which trims are formed, where a block of rectangles has more than
:data:`FEW_TRIMS`: every side of an optimal range is *pinned* (a special cell
or a grid vertex that is not strictly interior stops it from moving out), so
a trim is formed only when the sides it keeps from M are pinned as well; each
move only by the rule that the sides it keeps allow; the trims that several
rectangles share (a staircase of maximal rectangles along a fillet keeps two
sides) only once; and only where its bound from the thresholds along M's
sides (:class:`_Bounds`) beats the best value. With a width limit the pins
are not tested.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import numpy as np

from ..cspace import ConfigurationSpace
from ..interval_sets import ragged_ranges, search, unique
from ..tolerances import ROUNDING_ULPS
from .closed_form import DIRECT_MIN, DIRECT_PER_QUERY
from .maximal_rectangles import LL, LR, UL, UR, interior_runs

#: Whether trims are pruned by their rules, pins and bounds and shared trims formed
#: once (False: every trim of every rectangle, the search as it was; for the tests).
PRUNE_TRIMS = True
#: Most trims formed at a time (one block of candidates).
TRIM_BLOCK = 1 << 16
#: Most cells along the sides of the rectangles whose moves are found at a time.
SIDE_BLOCK = 1 << 20
#: A block of rectangles with at most this many trims forms them all (the pins,
#: the sharing and the bounds cost more than they save).
FEW_TRIMS = 1 << 14

#: Bit masks of the rule that found a move: by the side's first line (row C for
#: the sides a and b, column A for c and d) or by its second (row D, column B).
FIRST, SECOND = 1, 2


class SpecialCells:
    """Explicit pieces whose given corner is not strictly inside, by row and by column.

    Short queries (the usual case: a few cells) read the pieces directly;
    long ones use sorted keys of each corner's special pieces, built on
    first use.
    """

    def __init__(self, sp: ConfigurationSpace):
        self.sp = sp
        self.ncols, self.nrows = sp.ncols, sp.nrows
        self._out = {}
        self._byrow = {}
        self._bycol = {}
        self.vertices: _Vertices | None = None  # the strict vertices, made on first use
        self._row_keys: np.ndarray | None = None

    def row_keys(self) -> np.ndarray:
        """Sort keys ``row * ncols + col`` of the laid pieces in row-major order."""
        if self._row_keys is None:
            sp = self.sp
            rm = sp.row_major
            self._row_keys = sp.row[rm] * sp.ncols + sp.col[rm]
        return self._row_keys

    def out(self, corner: int) -> np.ndarray:
        """Whether each explicit piece of the cells is special at ``corner``, (k,) bool."""
        if corner not in self._out:
            c = self.sp.cells
            self._out[corner] = ~(c.corners[:, corner] > c.tol)
        return self._out[corner]

    def byrow(self, corner: int) -> np.ndarray:
        if corner not in self._byrow:
            sp = self.sp
            rm = sp.row_major
            by_row = rm[self.out(corner)[sp.src[rm]]]  # row-major order: sorted keys
            self._byrow[corner] = sp.row[by_row] * sp.ncols + sp.col[by_row]
        return self._byrow[corner]

    def bycol(self, corner: int) -> np.ndarray:
        if corner not in self._bycol:
            sp = self.sp
            sel = np.flatnonzero(self.out(corner)[sp.src])  # (col, row) order: sorted keys
            self._bycol[corner] = sp.col[sel] * sp.nrows + sp.row[sel]
        return self._bycol[corner]

    def _short(self, lo, hi) -> bool:
        total = int(np.maximum(hi - lo + 1, 0).sum())
        return total <= DIRECT_PER_QUERY * lo.shape[0] + DIRECT_MIN

    def along_row(self, corner, row, lo, hi):
        """(owner, col) of special cells in ``row`` with ``lo <= col <= hi``."""
        if not self._short(lo, hi):
            base = row * self.ncols
            return _expand(self.byrow(corner), base + lo, base + hi + 1, self.ncols)
        owner, col = _spread(lo, hi)
        p = self.sp.lookup(col, row[owner])
        ok = p >= 0
        ok[ok] = self.out(corner)[self.sp.src[p[ok]]]
        return owner[ok], col[ok]

    def along_col(self, corner, col, lo, hi):
        """(owner, row) of special cells in ``col`` with ``lo <= row <= hi``."""
        if not self._short(lo, hi):
            base = col * self.nrows
            return _expand(self.bycol(corner), base + lo, base + hi + 1, self.nrows)
        sp = self.sp
        keys = sp.piece_keys
        first = search(keys, col * self.nrows + lo)
        last = search(keys, col * self.nrows + hi + 1)
        owner, p = _spread(first, last - 1)
        ok = self.out(corner)[sp.src[p]]
        return owner[ok], sp.row[p[ok]]


def _spread(lo, hi):
    """``(owner, k)`` for every ``lo[owner] <= k <= hi[owner]``."""
    n = np.maximum(hi - lo + 1, 0)
    owner = np.repeat(np.arange(lo.shape[0]), n)
    return owner, ragged_ranges(lo, n)


def _expand(keys, lo_key, hi_key, mod):
    lo = search(keys, lo_key, side="left")
    hi = search(keys, hi_key, side="left")
    n = np.maximum(hi - lo, 0)
    owner = np.repeat(np.arange(lo.shape[0]), n)
    return owner, keys[ragged_ranges(lo, n)] % mod


class _Vertices:
    """The strictly interior grid vertices (runs per vertex column), for the pins.

    A vertex is strictly interior when the four cells around it hold it beyond
    the tolerance. A side is pinned by a vertex that is not: testing with the
    strict set can only find more pins than the exact one, never fewer.
    """

    def __init__(self, sp: ConfigurationSpace):
        v, w0, w1 = interior_runs(sp, strict=True)
        self.stride = sp.nrows + 3
        self.v, self.w1 = v, w1
        self.key = v * self.stride + w0

    def run_end(self, v, w) -> np.ndarray:
        """Last row of the strict run of vertex column ``v`` holding row ``w``, or
        ``w - 1`` where vertex ``(v, w)`` is not strictly interior."""
        v, w = np.broadcast_arrays(np.asarray(v, dtype=np.int64), np.asarray(w, dtype=np.int64))
        if self.key.shape[0] == 0:
            return w - 1
        pos = search(self.key, v * self.stride + w, side="right") - 1
        p = np.maximum(pos, 0)
        inside = (pos >= 0) & (self.v[p] == v) & (self.w1[p] >= w)
        return np.where(inside, self.w1[p], w - 1)

    def strict(self, v, w) -> np.ndarray:
        """Whether vertices ``(v, w)`` are strictly interior."""
        return self.run_end(v, w) >= w

    def col_next(self, v, z) -> np.ndarray:
        """The first row ``j > z`` where vertex ``(v, j)`` is not strictly interior."""
        return self.run_end(v, np.asarray(z) + 1) + 1


def _cell_thresholds(sp: ConfigurationSpace, p: np.ndarray):
    """``(tx0, ty0, tx1, ty1)`` of laid explicit pieces ``p`` (-1: none), as offsets in
    their cells: where the lower line meets the bottom and the left edge, the upper
    line the top and the right edge (``-inf`` / ``+inf`` where the line cuts no corner)."""
    c = sp.cells
    has = p >= 0
    src = sp.src[np.where(has, p, 0)] if len(sp) else np.zeros(p.shape, dtype=np.int64)
    out = [np.full(p.shape, -np.inf), np.full(p.shape, -np.inf)]
    out += [np.full(p.shape, np.inf), np.full(p.shape, np.inf)]
    if not has.any():
        return out
    s = src[has]
    L, U = c.lower[s], c.upper[s]
    w = c.ring1.edge_lengths[c.i[s]]
    h = c.ring2.edge_lengths[c.j[s]]
    with np.errstate(invalid="ignore", divide="ignore"):
        cut = L[:, 2] < -sp.tol
        out[0][has] = np.where(cut, -L[:, 2] / L[:, 0], -np.inf)
        out[1][has] = np.where(cut, -L[:, 2] / L[:, 1], -np.inf)
        cut = U[:, 0] * w + U[:, 1] * h + U[:, 2] < -sp.tol
        out[2][has] = np.where(cut, -(U[:, 1] * h + U[:, 2]) / U[:, 0], np.inf)
        out[3][has] = np.where(cut, -(U[:, 0] * w + U[:, 2]) / U[:, 1], np.inf)
    return out


def _running(values: np.ndarray, owner: np.ndarray, low: bool, reverse: bool) -> np.ndarray:
    """Running maximum (``low``) or minimum of ``values`` within each owner's stretch
    (owners non-decreasing), forwards or backwards: exact, by ranks."""
    n = values.shape[0]
    if n == 0:
        return values.copy()
    x = values if low else -values
    g = owner
    if reverse:
        x, g = x[::-1], owner[-1] - owner[::-1]
    order = np.argsort(x, kind="stable")
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    lift = g.astype(np.int64) * n
    out = x[order[np.maximum.accumulate(rank + lift) - lift]]
    if reverse:
        out = out[::-1]
    return out if low else -out


class _Line:
    """The explicit pieces along one line (a row or a column) of each rectangle of a block.

    Sparse: sorted keys ``owner * stride + position`` with the laid piece and the
    bit mask of the corners at which it is special. Lookups are binary searches
    in these few keys (the pieces of the rectangles' sides, not every cell).
    """

    def __init__(self, sp, keys, perm, pos_of, line, lo, hi, mod, valid, stride):
        ok = (line >= 0) & (line < valid)
        first = search(keys, np.where(ok, line * mod + lo, 0))
        last = np.where(ok, search(keys, line * mod + hi + 1), first)
        owner, j = _spread(first, last - 1)
        self.piece = perm[j]
        self.owner = owner
        self.pos = pos_of[self.piece]
        self.stride = stride
        self.keys = owner * stride + self.pos
        if self.piece.shape[0]:
            bad = sp.cells.corners[sp.src[self.piece]] <= sp.cells.tol
            self.bits = (bad * np.array([1, 2, 4, 8])).sum(axis=1)
        else:
            self.bits = np.zeros(0, dtype=np.int64)

    def find(self, o, pos) -> tuple[np.ndarray, np.ndarray]:
        """Index of the piece at ``pos`` of rectangle ``o``'s line and whether there is one."""
        key = np.asarray(o) * self.stride + pos
        if self.keys.shape[0] == 0:
            return np.zeros(key.shape, dtype=np.int64), np.zeros(key.shape, dtype=bool)
        k = np.minimum(search(self.keys, key), self.keys.shape[0] - 1)
        return k, self.keys[k] == key

    def bit(self, o, pos, corner: int) -> np.ndarray:
        k, hit = self.find(o, pos)
        return hit & ((self.bits[k] >> corner) & 1 > 0) if self.bits.shape[0] else hit

    def value(self, arr: np.ndarray, o, pos, neutral: float) -> np.ndarray:
        """``arr`` (one value per piece of the line) at ``pos``; ``neutral`` where none."""
        k, hit = self.find(o, pos)
        return np.where(hit, arr[k], neutral) if arr.shape[0] else np.full(hit.shape, neutral)

    def before(self, arr: np.ndarray, o, pos, neutral: float) -> np.ndarray:
        """``arr`` at the last piece of rectangle ``o`` at or before ``pos``."""
        key = np.asarray(o) * self.stride + pos
        k = search(self.keys, key, side="right") - 1
        kk = np.maximum(k, 0)
        ok = (k >= 0) & (self.owner[kk] == o) if self.keys.shape[0] else np.zeros(key.shape, bool)
        return np.where(ok, arr[kk], neutral) if arr.shape[0] else np.full(key.shape, neutral)

    def after(self, arr: np.ndarray, o, pos, neutral: float) -> np.ndarray:
        """``arr`` at the first piece of rectangle ``o`` at or after ``pos``."""
        key = np.asarray(o) * self.stride + pos
        n = self.keys.shape[0]
        k = search(self.keys, key, side="left")
        kk = np.minimum(k, max(n - 1, 0))
        ok = (k < n) & (self.owner[kk] == o) if n else np.zeros(key.shape, bool)
        return np.where(ok, arr[kk], neutral) if arr.shape[0] else np.full(key.shape, neutral)


class _Sides:
    """The cells along the sides of a block of maximal rectangles ``M`` and just outside.

    For each rectangle ``(A, B, C, D)``: the explicit pieces of the rows ``C - 1``,
    ``C``, ``D``, ``D + 1`` over its columns ``A..B`` and of the columns ``A - 1``,
    ``A``, ``B``, ``B + 1`` over its rows ``C..D`` (:class:`_Line`: two binary
    searches per line and rectangle). From them:

    * the thresholds along M's own sides and their running extremes
      (:class:`_Bounds`), so that a bound on a trim is a few reads;
    * the pins of the kept sides (:meth:`pinned`), with the strictly interior
      vertices (:class:`_Vertices`) of the columns ``A`` and ``B + 1`` and of
      the rows ``C`` and ``D + 1`` (on one mirrored ring a row is a column of
      the mirror image; otherwise the rows are read over M's columns).
    """

    def __init__(self, special: SpecialCells, verts: _Vertices | None, M: np.ndarray):
        sp = special.sp
        self.sp, self.verts, self.M = sp, verts, M
        A, B, C, D = (M[:, k] for k in range(4))
        self.stride = max(sp.ncols, sp.nrows) + 3
        rk = special.row_keys()
        self.lines: dict[str, _Line] = {}
        for name, line in (("c-1", C - 1), ("c", C), ("d", D), ("d+1", D + 1)):
            self.lines[name] = _Line(
                sp, rk, sp.row_major, sp.col, line, A, B, sp.ncols, sp.nrows, self.stride
            )
        ident = np.arange(len(sp))
        for name, line in (("a-1", A - 1), ("a", A), ("b", B), ("b+1", B + 1)):
            self.lines[name] = _Line(
                sp, sp.piece_keys, ident, sp.row, line, C, D, sp.nrows, sp.ncols, self.stride
            )
        self._rows = None

    def bit(self, name: str, o, pos, corner: int) -> np.ndarray:
        """Whether the cell at ``pos`` on line ``name`` of rectangle ``o`` is special there."""
        return self.lines[name].bit(o, pos, corner)

    # ----------------------------------------------------------------- pins

    def _row_next(self, name: str, o, e) -> np.ndarray:
        """The first vertex column after ``e`` (up to B) on row C (``name`` "c") or row
        D + 1 ("d+1") of rectangle ``o`` whose vertex is not strictly interior (B + 1:
        none)."""
        M, sp = self.M, self.sp
        w = M[o, 2] if name == "c" else M[o, 3] + 1
        B = M[o, 1]
        if sp.cells.twin is not None:
            # one mirrored ring: vertex (i, w) is vertex (w, i + n) of the mirror image,
            # or (w - n, i) a period back
            n = sp.cells.ring1.n
            back = w >= 2 * n
            col = np.where(back, w - n, w)
            lift = np.where(back, 0, n)
            nxt = self.verts.col_next(col, e + lift) - lift
            nxt = np.where((w <= 0) | (col >= 2 * n), e + 1, nxt)  # the grid's edge: a pin
            return np.minimum(nxt, B + 1)
        if self._rows is None:
            # the rows read over each rectangle's columns (A, B]
            A_, B_, C_, D_ = (M[:, k] for k in range(4))
            rows = {}
            for key, row in (("c", C_), ("d+1", D_ + 1)):
                owner, i = _spread(A_ + 1, B_)
                bad = ~self.verts.strict(i, row[owner])
                rows[key] = owner[bad] * self.stride + i[bad]
            self._rows = rows
        keys = self._rows[name]
        k = search(keys, o * self.stride + e + 1)
        kk = np.minimum(k, max(keys.shape[0] - 1, 0))
        hit = (k < keys.shape[0]) & (keys[kk] // self.stride == o) if keys.shape[0] else False
        return np.where(hit, keys[kk] - o * self.stride, B + 1)

    def pin_parts(self, side: int, o, first=None, second=None):
        """Side ``side`` (kept) of rectangle ``o`` between the ends ``first`` and ``second``
        (None: the rectangle's own): (pinned by a cell at the first end, at the second
        end, the first position after the first end whose vertex is not strictly
        interior, the second end)."""
        M = self.M
        k = 2 if side < 2 else 0
        e1 = M[o, k] if first is None else first
        e2 = M[o, k + 1] if second is None else second
        bit = self.bit
        if side == 0:
            p1 = bit("a", o, e1, LL) | bit("a-1", o, e1, LR)
            p2 = bit("a-1", o, e2, UR)
            nxt = self.verts.col_next(M[o, 0], e1)
        elif side == 1:
            p1 = bit("b+1", o, e1, LL)
            p2 = bit("b", o, e2, UR) | bit("b+1", o, e2, UL)
            nxt = self.verts.col_next(M[o, 1] + 1, e1)
        elif side == 2:
            p1 = bit("c", o, e1, LL) | bit("c-1", o, e1, UL)
            p2 = bit("c-1", o, e2, UR)
            nxt = self._row_next("c", o, e1)
        else:
            p1 = bit("d+1", o, e1, LL)
            p2 = bit("d", o, e2, UR) | bit("d+1", o, e2, LR)
            nxt = self._row_next("d+1", o, e1)
        return p1, p2, nxt, e2

    def pinned(self, side: int, o, first=None, second=None) -> np.ndarray:
        """Whether the kept side ``side`` of rectangle ``o`` is pinned (:meth:`pin_parts`)."""
        p1, p2, nxt, e2 = self.pin_parts(side, o, first, second)
        return p1 | p2 | (nxt <= e2)


class _Bounds:
    """Upper bounds on the trims of a block from the thresholds along M's sides.

    The best rectangle of a range ``[a..b] x [c..d]`` has ``x0`` at least the
    largest threshold of column a's lower lines over rows ``(c, d]``, ``y0`` at
    least that of row c over columns ``(a, b]``, ``x1`` at most the least of
    column b's upper lines over rows ``[c, d)``, ``y1`` of row d over ``[a, b)``
    (:func:`icropt.two_finger.closed_form.range_bounds`). Over a part of such a stretch the
    extreme can only be weaker, so any part gives a bound: a stretch along one
    of M's kept sides is read from its running extremes, a stretch inside M is
    cut to its cell on M's side, or dropped (the grid line). Each part then
    depends on one move, the bound of a pair combines two moves' parts, and
    the bound of a move and a chunk of partners the chunk's extremes. Every
    bound holds with a margin of a few ulps of the arc lengths.
    """

    #: (line, threshold) of the cells read on each own side, by index in
    #: :func:`_cell_thresholds`: row C ty0 and tx1, row D tx0 and ty1, column A
    #: tx0 and ty1, column B ty0 and tx1.
    CELLS = {"c": (1, 2), "d": (0, 3), "a": (0, 3), "b": (1, 2)}

    def __init__(self, sides: _Sides, criterion: str, best: Callable[[], float]):
        self.sides, self.best = sides, best
        sp, M = sides.sp, sides.M
        self.X, self.Y = sp.col_arc, sp.row_arc
        self.area = criterion == "area"
        top = max(float(sp.col_arc[-1]), float(sp.row_arc[-1]), 1.0)
        self.margin = ROUNDING_ULPS * float(np.spacing(top))
        self.cell = {}
        self.run = {}
        for name, (k1, k2) in self.CELLS.items():
            line = sides.lines[name]
            t = _cell_thresholds(sp, line.piece)
            self.cell[name] = {"tx0ty0tx1ty1"[3 * k : 3 * k + 3]: t[k] for k in (k1, k2)}
        # running extremes along the own sides: the first cell of row C and column A
        # (the stretches start after them) and the last of row D and column B (they
        # end before them) left out
        for name, key, low, end in (("c", "ty0", True, 0), ("d", "ty1", False, 1),
                                    ("a", "tx0", True, 2), ("b", "tx1", False, 3)):  # fmt: skip
            line = sides.lines[name]
            v = self.cell[name][key].copy()
            v[line.pos == M[line.owner, end]] = -np.inf if low else np.inf
            self.run[name] = (
                _running(v, line.owner, low, reverse=False),
                _running(v, line.owner, low, reverse=True),
            )

    def _cellv(self, name: str, key: str, o, pos, low: bool) -> np.ndarray:
        return self.sides.lines[name].value(
            self.cell[name][key], o, pos, -np.inf if low else np.inf
        )

    # the coordinates' bounds, in the extended grid's arc length
    def x0_cell(self, name: str, o, col, at) -> np.ndarray:
        """x0 >= column ``col`` with the threshold of the cell at ``at`` on line ``name``."""
        return self.X[col] + np.maximum(self._cellv(name, "tx0", o, at, True), 0.0)

    def y0_cell(self, name: str, o, row, at) -> np.ndarray:
        return self.Y[row] + np.maximum(self._cellv(name, "ty0", o, at, True), 0.0)

    def x1_cell(self, name: str, o, col, at) -> np.ndarray:
        t = self._cellv(name, "tx1", o, at, False)
        return self.X[col] + np.minimum(t, self.X[col + 1] - self.X[col])

    def y1_cell(self, name: str, o, row, at) -> np.ndarray:
        t = self._cellv(name, "ty1", o, at, False)
        return self.Y[row] + np.minimum(t, self.Y[row + 1] - self.Y[row])

    def low_run(self, name: str, o, pos, forward: bool) -> np.ndarray:
        """The largest threshold along the own side ``name`` ("c": ty0 of row C, "a": tx0
        of column A) over positions ``(line start, pos]`` (forward) or ``[pos, end]``,
        added to the side's grid line (x0 or y0)."""
        pre, suf = self.run[name]
        line = self.sides.lines[name]
        t = line.before(pre, o, pos, -np.inf) if forward else line.after(suf, o, pos, -np.inf)
        M = self.sides.M
        base = self.Y[M[o, 2]] if name == "c" else self.X[M[o, 0]]
        return base + np.maximum(t, 0.0)

    def high_run(self, name: str, o, pos, forward: bool) -> np.ndarray:
        """The least threshold along ``name`` ("d": ty1 of row D, "b": tx1 of column B)
        over ``[line start, pos]`` or ``[pos, end)``, added to the side's grid line."""
        pre, suf = self.run[name]
        line = self.sides.lines[name]
        t = line.before(pre, o, pos, np.inf) if forward else line.after(suf, o, pos, np.inf)
        M = self.sides.M
        if name == "d":
            base, size = self.Y[M[o, 3]], self.Y[M[o, 3] + 1] - self.Y[M[o, 3]]
        else:
            base, size = self.X[M[o, 1]], self.X[M[o, 1] + 1] - self.X[M[o, 1]]
        return base + np.minimum(t, size)

    def of(self, x0, y0, x1, y1) -> np.ndarray:
        """The bound of corners at least ``(x0, y0)`` and at most ``(x1, y1)``."""
        w = np.maximum(x1 - x0 + self.margin, 0.0)
        h = np.maximum(y1 - y0 + self.margin, 0.0)
        return w * h if self.area else np.minimum(w, h)

    # ------------------------------------------------------------ the trims

    def single(self, side: int, o, x) -> np.ndarray:
        """The bound of the trims moving side ``side`` of rectangles ``o`` to ``x``."""
        M = self.sides.M
        A, C = M[o, 0], M[o, 2]
        if side == 0:  # [x..B] x [C..D]
            corners = (
                self.x0_cell("d", o, x, x),
                self.low_run("c", o, x + 1, False),
                self.high_run("b", o, C, False),
                self.high_run("d", o, x, False),
            )
        elif side == 1:  # [A..x] x [C..D]
            corners = (
                self.low_run("a", o, C + 1, False),
                self.low_run("c", o, x, True),
                self.x1_cell("c", o, x, x),
                self.high_run("d", o, x - 1, True),
            )
        elif side == 2:  # [A..B] x [x..D]
            corners = (
                self.low_run("a", o, x + 1, False),
                self.y0_cell("b", o, x, x),
                self.high_run("b", o, x, False),
                self.high_run("d", o, A, False),
            )
        else:  # [A..B] x [C..x]
            corners = (
                self.low_run("a", o, x, True),
                self.low_run("c", o, A + 1, False),
                self.high_run("b", o, x - 1, True),
                self.y1_cell("a", o, x, x),
            )
        return self.of(*corners)

    def adjacent(self, s1: int, s2: int, o1, p, o2, q):
        """The bounds' parts of the column moves ``p`` (of rectangles ``o1``) and the row
        moves ``q`` (of ``o2``) of trims moving the sides ``s1`` and ``s2``."""
        if (s1, s2) == (0, 2):  # [p..B] x [q..D]
            first = {"x0": self.x0_cell("d", o1, p, p), "y1": self.high_run("d", o1, p, False)}
            second = {"y0": self.y0_cell("b", o2, q, q), "x1": self.high_run("b", o2, q, False)}
        elif (s1, s2) == (0, 3):  # [p..B] x [C..q]
            first = {"x0": self.X[p], "y0": self.low_run("c", o1, p + 1, False)}
            second = {"x1": self.high_run("b", o2, q - 1, True), "y1": self.Y[q + 1]}
        elif (s1, s2) == (1, 2):  # [A..p] x [q..D]
            first = {"x1": self.X[p + 1], "y1": self.high_run("d", o1, p - 1, True)}
            second = {"x0": self.low_run("a", o2, q + 1, False), "y0": self.Y[q]}
        else:  # [A..p] x [C..q]
            first = {"y0": self.low_run("c", o1, p, True), "x1": self.x1_cell("c", o1, p, p)}
            second = {"x0": self.low_run("a", o2, q, True), "y1": self.y1_cell("a", o2, q, q)}
        return first, second

    def opposite(self, s1: int, o1, x, o2, y):
        """The bounds' parts of the first and second moves of trims moving two opposite sides."""
        M = self.sides.M
        if s1 == 0:  # [x..y] x [C..D]
            first = {
                "x0": self.x0_cell("d", o1, x, x),
                "y0": self.y0_cell("c", o1, M[o1, 2], x + 1),
            }
            second = {
                "x1": self.x1_cell("c", o2, y, y),
                "y1": self.y1_cell("d", o2, M[o2, 3], y - 1),
            }
        else:  # [A..B] x [x..y]
            first = {
                "x0": self.x0_cell("a", o1, M[o1, 0], x + 1),
                "y0": self.y0_cell("b", o1, x, x),
            }
            second = {
                "x1": self.x1_cell("b", o2, M[o2, 1], y - 1),
                "y1": self.y1_cell("a", o2, y, y),
            }
        return first, second


def _spans(lo, hi, limit: int) -> Iterator[slice]:
    """Consecutive slices of items whose counts ``hi - lo`` sum to at most ``limit``
    each (an item larger than the limit on its own)."""
    n = np.maximum(hi - lo, 0)
    if n.shape[0] == 0:
        return
    ends = np.cumsum(n)
    start = 0
    while start < n.shape[0]:
        base = ends[start] - n[start]
        stop = int(np.searchsorted(ends, base + limit, side="right"))
        stop = max(stop, start + 1)
        yield slice(start, stop)
        start = stop


def _gather(lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """``(item, k)`` for every ``lo[item] <= k < hi[item]``."""
    return _spread(lo, hi - 1)


#: Partners of a move bounded together (:func:`_bounded_pairs`).
PARTNER_CHUNK = 32
_LOWS = ("x0", "y0")


def _bounded_pairs(bnd: _Bounds | None, lo, hi, first: dict, second: dict, limit: int):
    """``(i, k)`` for the first moves ``i`` and their partners ``lo[i] <= k < hi[i]``
    whose bound beats the best value (all of them without ``bnd``), in blocks.

    ``first`` and ``second`` hold the bounds' parts of the first moves and of
    the second moves (by coordinate ``x0``, ``y0``, ``x1``, ``y1``, each from
    one of them). The partners are taken by chunks of :data:`PARTNER_CHUNK`
    first: a chunk's least lows and largest highs bound all of it, and only the
    chunks that may win are expanded. The pairs and the (move, chunk) units are
    counted before they are formed.
    """
    if lo.shape[0] == 0:
        return
    if bnd is None:
        for part in _spans(lo, hi, limit):
            item, k = _gather(lo[part], hi[part])
            yield item + part.start, k
        return
    n2 = next(iter(second.values())).shape[0]
    if n2 == 0:
        return
    ch = PARTNER_CHUNK
    nch = -(-n2 // ch)
    pad = nch * ch - n2
    agg = {}
    for key, v in second.items():
        fill = np.inf if key in _LOWS else -np.inf
        blocks = np.concatenate([v, np.full(pad, fill)]).reshape(nch, ch)
        agg[key] = blocks.min(axis=1) if key in _LOWS else blocks.max(axis=1)
    c_lo = lo // ch
    c_hi = np.where(hi > lo, (hi - 1) // ch + 1, c_lo)
    for part in _spans(c_lo, c_hi, limit):
        item, chunk = _gather(c_lo[part], c_hi[part])
        item = item + part.start
        parts = {k: v[item] for k, v in first.items()}
        parts.update({k: v[chunk] for k, v in agg.items()})
        keep = bnd.of(**parts) > bnd.best()
        item, chunk = item[keep], chunk[keep]
        s = np.maximum(lo[item], chunk * ch)
        e = np.minimum(hi[item], (chunk + 1) * ch)
        for sub in _spans(s, e, limit):
            it, k = _gather(s[sub], e[sub])
            it = item[sub][it]
            parts = {key: v[it] for key, v in first.items()}
            parts.update({key: v[k] for key, v in second.items()})
            keep = bnd.of(**parts) > bnd.best()
            yield it[keep], k[keep]


def _single(sides: _Sides, bnd: _Bounds | None, side: int, moves, pinned: bool) -> np.ndarray:
    """The trims moving one side whose bound beats the best value and whose kept
    sides are pinned."""
    M = sides.M
    o, x, _ = moves
    if bnd is not None and o.shape[0]:
        keep = bnd.single(side, o, x) > bnd.best()
        o, x = o[keep], x[keep]
    if pinned and o.shape[0]:
        # the two sides next to the moved one end at it: at their first end for a
        # and c, at their second for b and d
        ends = {"first": x} if side % 2 == 0 else {"second": x}
        k1, k2 = (2, 3) if side < 2 else (0, 1)
        keep = sides.pinned(k1, o, **ends) & sides.pinned(k2, o, **ends)
        o, x = o[keep], x[keep]
    r = M[o].copy()
    r[:, side] = x
    return r


#: The adjacent pairs of sides moved together: (column side, row side, the rule
#: each move needs, the kept column side, the kept row side). A side moves
#: together with an adjacent one only by a rule of the sides it keeps.
_ADJACENT = (
    (0, 2, SECOND, SECOND, 1, 3),  # a by row D, c by column B; B and D kept
    (0, 3, FIRST, SECOND, 1, 2),  # a by row C, d by column B; B and C kept
    (1, 2, SECOND, FIRST, 0, 3),  # b by row D, c by column A; A and D kept
    (1, 3, FIRST, FIRST, 0, 2),  # b by row C, d by column A; A and C kept
)


def _with_best_partner(bnd: _Bounds | None, first: dict, second: dict, g1, g2, groups: int):
    """Whether each first move (of group ``g1``), and each second move, may win with the
    best partner of its group: the bound of its own parts and the partners' extremes
    (every pair of the move is bounded by it)."""
    if bnd is None:
        return np.ones(g1.shape, dtype=bool), np.ones(g2.shape, dtype=bool)

    def extremes(parts, g):
        out = {}
        for key, v in parts.items():
            low = key in _LOWS
            e = np.full(groups, np.inf if low else -np.inf)
            (np.minimum if low else np.maximum).at(e, g, v)
            out[key] = e
        return out

    e1, e2 = extremes(first, g1), extremes(second, g2)
    value = bnd.best()
    keep1 = bnd.of(**first, **{k: v[g1] for k, v in e2.items()}) > value
    keep2 = bnd.of(**second, **{k: v[g2] for k, v in e1.items()}) > value
    return keep1, keep2


def _adjacent(sides, bnd, spec, first, second, pinned, limit) -> Iterator[np.ndarray]:
    """Trims moving a column side and a row side, each shared trim once.

    The rectangles that keep the same two sides (``spec``, one row of
    :data:`_ADJACENT`) form a group; a move's rule, pins and bound depend only
    on the kept sides and its position, so the trims of a group are the pairs
    of its moves that lie in one of its rectangles, formed once however many
    rectangles hold them. A move is dropped first when it cannot win with the
    best partner of its group, then when the kept side it ends is not pinned.
    """
    M = sides.M
    s1, s2, rule1, rule2, k1, k2 = spec
    o1, p, m1 = first
    o2, q, m2 = second
    ok1, ok2 = (m1 & rule1) > 0, (m2 & rule2) > 0
    o1, p, o2, q = o1[ok1], p[ok1], o2[ok2], q[ok2]
    if o1.shape[0] == 0 or o2.shape[0] == 0:
        return
    # groups of rectangles keeping the same two sides
    kept = M[:, k1].astype(np.int64) * (int(M[:, k2].max()) + 1) + M[:, k2]
    _, group = np.unique(kept, return_inverse=True)
    # a column move u = +-p lies in rectangle M when u > U(M), a row move t = +-q
    # when t > T(M): a minus sign for the sides b and d, whose moves lie below M's
    sign1 = 1 if s1 == 0 else -1
    sign2 = 1 if s2 == 2 else -1
    off = int(max(np.abs(M).max(), 1)) + 2
    span = 2 * off + 1
    # the moves of each group, once (each with a rectangle that holds it)
    ukey, ui = unique(group[o1] * span + (sign1 * p + off), return_index=True)
    tkey, ti = unique(group[o2] * span + (sign2 * q + off), return_index=True)
    o1, p, o2, q = o1[ui], p[ui], o2[ti], q[ti]
    g1, g2 = ukey // span, tkey // span
    parts = ({}, {}) if bnd is None else bnd.adjacent(s1, s2, o1, p, o2, q)
    keep1, keep2 = _with_best_partner(bnd, *parts, g1, g2, int(group.max()) + 1)
    if pinned:
        # the kept row side ends at the column move, the kept column side at the row move
        end1 = {"first": p[keep1]} if s1 == 0 else {"second": p[keep1]}
        end2 = {"first": q[keep2]} if s2 == 2 else {"second": q[keep2]}
        keep1[keep1] = sides.pinned(k2, o1[keep1], **end1)
        keep2[keep2] = sides.pinned(k1, o2[keep2], **end2)
    if not keep1.any() or not keep2.any():
        return
    o1, p, ukey, g1 = o1[keep1], p[keep1], ukey[keep1], g1[keep1]
    o2, q, tkey = o2[keep2], q[keep2], tkey[keep2]
    parts = tuple(
        {k: v[keep] for k, v in d.items()} for d, keep in zip(parts, (keep1, keep2), strict=True)
    )
    # per group, the rectangles by U and the least T among those with smaller U
    U = sign1 * M[:, s1]
    T = sign2 * M[:, s2]
    mkey = group * span + (U + off)
    order = np.argsort(mkey, kind="stable")
    mkey, Ts, gs = mkey[order], T[order], group[order]
    lifted = (Ts + off) - gs * span  # each group starts below every earlier one
    tmin = np.minimum.accumulate(lifted) + gs * span - off
    idx = search(mkey, ukey, side="left") - 1  # the last rectangle of the group with U < u
    lo = search(tkey, g1 * span + (tmin[idx] + off), side="right")
    hi = search(tkey, (g1 + 1) * span, side="left")
    for item, k in _bounded_pairs(bnd, lo, hi, parts[0], parts[1], limit):
        r = np.empty((item.shape[0], 4), dtype=np.int64)
        r[:, k1] = M[o1[item], k1]
        r[:, k2] = M[o1[item], k2]
        r[:, s1] = p[item]
        r[:, s2] = q[k]
        yield r


def _opposite(sides, bnd, s1, s2, first, second, pinned, limit) -> Iterator[np.ndarray]:
    """Trims moving two opposite sides (a and b, or c and d) of each rectangle.

    A move is dropped first when it cannot win with the best partner of its
    rectangle. Each kept side is then pinned by the first move alone, by the
    second alone, or by a vertex beyond it between the two:
    ``P(x) | Q(y) | y >= next(x)``. For each first move, the second moves that
    pass one kept side's test are two stretches of sorted arrays, counted
    before they are formed; the shorter of the two sides' choices is bounded,
    then tested against both.
    """
    M = sides.M
    o1, x, _ = first
    o2, y, _ = second
    if o1.shape[0] == 0 or o2.shape[0] == 0:
        return
    parts = ({}, {}) if bnd is None else bnd.opposite(s1, o1, x, o2, y)
    keep1, keep2 = _with_best_partner(bnd, *parts, o1, o2, M.shape[0])
    if not keep1.any() or not keep2.any():
        return
    o1, x, o2, y = o1[keep1], x[keep1], o2[keep2], y[keep2]
    parts = tuple(
        {k: v[keep] for k, v in d.items()} for d, keep in zip(parts, (keep1, keep2), strict=True)
    )
    stride = int(M.max()) + 3
    ykey = o2 * stride + y  # sorted
    end = search(ykey, (o1 + 1) * stride)
    after = search(ykey, o1 * stride + x + 1)  # the first second move beyond x
    # stretches of partners: (first index, end index, partner indices or None)
    stretches = []
    if not pinned:
        stretches.append((after, end, None))
    else:
        P, N, Q, choices = [], [], [], []
        for side in (2, 3) if s1 == 0 else (0, 1):
            by_x, _, nxt, _ = sides.pin_parts(side, o1, first=x)
            _, by_y, _, _ = sides.pin_parts(side, o2, second=y)
            P.append(by_x)
            N.append(nxt)
            Q.append(by_y)
            # pinned by x: every y beyond x; else the y from next(x) on, and the y
            # that pin the side by themselves before it
            t = np.minimum(np.maximum(nxt, x + 1), stride - 1)
            lo = np.where(by_x, after, search(ykey, o1 * stride + t))
            qidx = np.flatnonzero(by_y)
            qkey = ykey[qidx]
            q_lo = search(qkey, o1 * stride + x + 1)
            q_hi = np.where(by_x, q_lo, search(qkey, o1 * stride + t))
            choices.append((lo, qidx, q_lo, q_hi, (end - lo) + (q_hi - q_lo)))
        pick = choices[0][4] <= choices[1][4]
        lo = np.where(pick, choices[0][0], choices[1][0])
        stretches.append((lo, end, None))
        for k, (_, qidx, q_lo, q_hi, _) in enumerate(choices):
            mine = pick == (k == 0)
            stretches.append((np.where(mine, q_lo, 0), np.where(mine, q_hi, 0), qidx))
    for lo, hi, qidx in stretches:
        second_parts = parts[1] if qidx is None else {k: v[qidx] for k, v in parts[1].items()}
        for item, k in _bounded_pairs(bnd, lo, hi, parts[0], second_parts, limit):
            idx = k if qidx is None else qidx[k]
            yy = y[idx]
            if pinned:
                ok = (P[0][item] | Q[0][idx] | (yy >= N[0][item])) & (
                    P[1][item] | Q[1][idx] | (yy >= N[1][item])
                )
                item, yy = item[ok], yy[ok]
            r = M[o1[item]].copy()
            r[:, s1] = x[item]
            r[:, s2] = yy
            yield r


def _moves(special: SpecialCells, A, B, C, D):
    """Positions each side of ranges ``[A..B] x [C..D]`` may move to, other than its own,
    by the special cells along the sides (:class:`SpecialCells`; the search without pruning).

    Returns four ``(owner, position, rules)`` triples, for the sides a, b, c, d,
    sorted by (owner, position); ``rules`` is the bit mask of the lines whose
    special cells gave the move (:data:`FIRST`: row C for a and b, column A for
    c and d; :data:`SECOND`: row D, column B).
    """
    s = special
    ma = _ruled(
        [
            (s.along_row(LL, C, A + 1, B - 1), 0, FIRST),
            (s.along_row(LR, C, A, B - 2), 1, FIRST),
            (s.along_row(UR, D, A, B - 2), 1, SECOND),
        ]
    )
    mb = _ruled(
        [
            (s.along_row(UR, D, A + 1, B - 1), 0, SECOND),
            (s.along_row(LL, C, A + 2, B), -1, FIRST),
            (s.along_row(UL, D, A + 2, B), -1, SECOND),
        ]
    )
    mc = _ruled(
        [
            (s.along_col(LL, A, C + 1, D - 1), 0, FIRST),
            (s.along_col(UL, A, C, D - 2), 1, FIRST),
            (s.along_col(UR, B, C, D - 2), 1, SECOND),
        ]
    )
    md = _ruled(
        [
            (s.along_col(UR, B, C + 1, D - 1), 0, SECOND),
            (s.along_col(LL, A, C + 2, D), -1, FIRST),
            (s.along_col(LR, B, C + 2, D), -1, SECOND),
        ]
    )
    return ma, mb, mc, md


def _ruled(parts) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unique ``(owner, position)`` moves sorted, with the bit mask of the rules that found them.

    ``parts`` holds ``((owner, position), shift, bit)`` triples.
    """
    o = np.concatenate([p[0][0] for p in parts])
    x = np.concatenate([p[0][1] + p[1] for p in parts])
    bit = np.concatenate([np.full(p[0][0].shape[0], p[2], dtype=np.int64) for p in parts])
    if o.shape[0] == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, z
    key = o.astype(np.int64) * (1 << 32) + x
    order = np.argsort(key, kind="stable")
    key, bit = key[order], bit[order]
    first = np.flatnonzero(np.concatenate([[True], key[1:] != key[:-1]]))
    return key[first] >> 32, key[first] & ((1 << 32) - 1), np.bitwise_or.reduceat(bit, first)


def _pairs(p, q, m):
    """All (owner, x, y) with x from ``p`` and y from ``q`` of the same owner."""
    po, px = p[0], p[1]
    qo, qx = q[0], q[1]
    cq = np.bincount(qo, minlength=m)
    sq = np.cumsum(cq) - cq
    rep = cq[po]
    owner = np.repeat(po, rep)
    y = qx[ragged_ranges(sq[po], rep)]
    return owner, np.repeat(px, rep), y


def _all_pairs(M, s1, s2, first, second, limit) -> Iterator[np.ndarray]:
    """Every pair of moves of two sides of each rectangle (the search without pruning)."""
    m = M.shape[0]
    c1 = np.bincount(first[0], minlength=m)
    c2 = np.bincount(second[0], minlength=m)
    cum = np.concatenate([[0], np.cumsum(c1)])
    for part in _spans(np.zeros(m, dtype=np.int64), c1 * c2, limit):
        o_lo, o_hi = part.start, part.stop
        i1 = slice(cum[o_lo], cum[o_hi])
        sel2 = (second[0] >= o_lo) & (second[0] < o_hi)
        o, x, y = _pairs(
            (first[0][i1] - o_lo, first[1][i1]), (second[0][sel2] - o_lo, second[1][sel2]),
            o_hi - o_lo,
        )  # fmt: skip
        r = M[o + o_lo].copy()
        r[:, s1] = x
        r[:, s2] = y
        yield r[(r[:, 0] < r[:, 1]) & (r[:, 2] < r[:, 3])]


def trims(
    special: SpecialCells,
    M: np.ndarray,
    criterion: str = "area",
    best: Callable[[], float] | None = None,
    pinned: bool = True,
    bound: np.ndarray | None = None,
) -> Iterator[np.ndarray]:
    """The trims of maximal rectangles ``M`` that may beat the best value, in blocks.

    Parameters
    ----------
    special : SpecialCells
        The special cells of the space.
    M : (m, 4) ndarray of int
        Rectangles ``(A, B, C, D)``: cell ranges whose inner grid vertices are
        interior, each maximal; the most promising first.
    criterion : {"area", "square"}
    best : callable, optional
        ``best()`` is the best value so far: only the trims whose bound
        (:class:`_Bounds`) beats it are formed (None: every trim).
    pinned : bool
        Test the pins of the kept sides (no width limit: with one, the limit
        may stop a side too, and they are not tested).
    bound : (m,) ndarray, optional
        A bound on every trim of each rectangle: a block skips the rectangles
        whose bound no longer beats ``best()``.

    Yields
    ------
    (k, 4) ndarray of int
        Ranges ``(a, b, c, d)`` with ``a < b`` and ``c < d``, at most
        :data:`TRIM_BLOCK` at a time (or one move's partners, if more).

    Notes
    -----
    The rectangles are taken in blocks of 64, doubling up to 4096, whose
    sides hold at most :data:`SIDE_BLOCK` cells in all; every pair of moves,
    and every move with a chunk of partners, is counted before it is formed.
    Reading a rectangle's sides is O(log p) per side for p laid pieces plus
    O(1) per piece on them; each move and each (move, chunk of partners) is
    then bounded in O(log) reads. With :data:`PRUNE_TRIMS` off, every one-
    and two-side trim of every rectangle is formed (O(sum of s_i s_j) for s
    moves per side), in the same blocks.
    """
    if M.shape[0] == 0:
        return
    A, B, C, D = M.T
    sides = np.cumsum(2 * ((B - A) + (D - C)) + 4)
    start, size = 0, 64
    while start < M.shape[0]:
        base = sides[start - 1] if start else 0
        stop = min(start + size, int(np.searchsorted(sides, base + SIDE_BLOCK, side="right")))
        stop = max(stop, start + 1)
        block = M[start:stop]
        if bound is not None and best is not None:
            block = block[bound[start:stop] > best()]
        start, size = stop, min(2 * size, 1 << 12)
        if block.shape[0] == 0:
            continue
        moves = _moves(special, *block.T)
        if not PRUNE_TRIMS or _count(moves, block.shape[0]) <= FEW_TRIMS:
            yield from _unpruned(special, block, moves)
            continue
        verts = None
        if pinned:
            if special.vertices is None:
                special.vertices = _Vertices(special.sp)
            verts = special.vertices
        sides_ = _Sides(special, verts, block)
        bnd = None if best is None else _Bounds(sides_, criterion, best)
        for side in range(4):
            yield _single(sides_, bnd, side, moves[side], pinned)
        for spec in _ADJACENT:
            yield from _adjacent(
                sides_, bnd, spec, moves[spec[0]], moves[spec[1]], pinned, TRIM_BLOCK
            )
        for s1, s2 in ((0, 1), (2, 3)):
            yield from _opposite(sides_, bnd, s1, s2, moves[s1], moves[s2], pinned, TRIM_BLOCK)


def _count(moves, m: int) -> int:
    """How many one- and two-side trims the moves give (sum of s_i and of s_i s_j)."""
    s = [np.bincount(o, minlength=m) for o, _, _ in moves]
    total = sum(int(x.sum()) for x in s)
    return total + sum(int((s[i] * s[j]).sum()) for i in range(4) for j in range(i + 1, 4))


def _unpruned(special: SpecialCells, M: np.ndarray, moves=None) -> Iterator[np.ndarray]:
    """Every one- and two-side trim of the rectangles ``M`` (the search without pruning)."""
    if moves is None:
        moves = _moves(special, *M.T)
    for side in range(4):
        o, x, _ = moves[side]
        r = M[o].copy()
        r[:, side] = x
        yield r[(r[:, 0] < r[:, 1]) & (r[:, 2] < r[:, 3])]
    for s1 in range(4):
        for s2 in range(s1 + 1, 4):
            yield from _all_pairs(M, s1, s2, moves[s1], moves[s2], TRIM_BLOCK)
