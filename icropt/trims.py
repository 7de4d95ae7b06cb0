"""Trims of the maximal rectangles: the candidate ranges inside each one.

An optimal range lies inside a maximal rectangle ``M`` of interior vertices
with each of its sides either M's own or moved to a *special* position on M's
border (a cell whose corner lies outside its piece), at most two sides moved
(``docs/algorithms.md``, section 3). :class:`_Special` finds the special cells
along rows and columns, :func:`_trims` forms the trims.
"""

from __future__ import annotations

import numpy as np

from .cspace import ConfigurationSpace
from .intervals import search, unique
from .ranges import DIRECT_MIN, DIRECT_PER_QUERY
from .rectangles import LL, LR, UL, UR


class _Special:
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
        keys = sp._keys
        first = search(keys, col * self.nrows + lo)
        last = search(keys, col * self.nrows + hi + 1)
        owner, p = _spread(first, last - 1)
        ok = self.out(corner)[sp.src[p]]
        return owner[ok], sp.row[p[ok]]


def _spread(lo, hi):
    """``(owner, k)`` for every ``lo[owner] <= k <= hi[owner]``."""
    n = np.maximum(hi - lo + 1, 0)
    owner = np.repeat(np.arange(lo.shape[0]), n)
    return owner, np.repeat(lo, n) + (np.arange(owner.shape[0]) - np.repeat(np.cumsum(n) - n, n))


def _expand(keys, lo_key, hi_key, mod):
    lo = search(keys, lo_key, side="left")
    hi = search(keys, hi_key, side="left")
    n = np.maximum(hi - lo, 0)
    owner = np.repeat(np.arange(lo.shape[0]), n)
    offs = np.arange(owner.shape[0]) - np.repeat(np.cumsum(n) - n, n)
    pos = np.repeat(lo, n) + offs
    return owner, keys[pos] % mod


def _moves(special: _Special, A, B, C, D):
    """Positions each side of ranges ``[A..B] x [C..D]`` may move to, other than its own.

    Returns four ``(owner, position)`` pairs, for the sides a, b, c, d.
    """
    s = special

    def cat(*parts):
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    def shift(pair, k):
        return pair[0], pair[1] + k

    ma = cat(
        s.along_row(LL, C, A + 1, B - 1),
        shift(s.along_row(LR, C, A, B - 2), +1),
        shift(s.along_row(UR, D, A, B - 2), +1),
    )
    mb = cat(
        s.along_row(UR, D, A + 1, B - 1),
        shift(s.along_row(LL, C, A + 2, B), -1),
        shift(s.along_row(UL, D, A + 2, B), -1),
    )
    mc = cat(
        s.along_col(LL, A, C + 1, D - 1),
        shift(s.along_col(UL, A, C, D - 2), +1),
        shift(s.along_col(UR, B, C, D - 2), +1),
    )
    md = cat(
        s.along_col(UR, B, C + 1, D - 1),
        shift(s.along_col(LL, A, C + 2, D), -1),
        shift(s.along_col(LR, B, C + 2, D), -1),
    )
    return ma, mb, mc, md


def _unique_moves(pair):
    """Sorted unique (owner, position) pairs."""
    o, x = pair
    if o.shape[0] == 0:
        return o, x
    key = unique(o.astype(np.int64) * (1 << 32) + x)
    return key >> 32, key & ((1 << 32) - 1)


def _pairs(p, q, m):
    """All (owner, x, y) with x from ``p`` and y from ``q`` of the same owner."""
    po, px = p
    qo, qx = q
    cq = np.bincount(qo, minlength=m)
    sq = np.cumsum(cq) - cq
    rep = cq[po]
    owner = np.repeat(po, rep)
    offs = np.arange(owner.shape[0]) - np.repeat(np.cumsum(rep) - rep, rep)
    y = qx[np.repeat(sq[po], rep) + offs]
    return owner, np.repeat(px, rep), y


def _trims(special: _Special, M: np.ndarray) -> np.ndarray:
    """Every range that moves one side, or two sides, of each M to a special position.

    ``M`` is (m, 4) of ``(A, B, C, D)``. O(sum of s_i s_j) for s moves per side.
    """
    A, B, C, D = (M[:, k] for k in range(4))
    m = M.shape[0]
    moves = [_unique_moves(x) for x in _moves(special, A, B, C, D)]
    out = []
    for side, (o, x) in enumerate(moves):
        r = M[o].copy()
        r[:, side] = x
        out.append(r)
    for s1 in range(4):
        for s2 in range(s1 + 1, 4):
            o, x, y = _pairs(moves[s1], moves[s2], m)
            r = M[o].copy()
            r[:, s1] = x
            r[:, s2] = y
            out.append(r)
    cand = np.concatenate(out) if out else np.zeros((0, 4), dtype=np.int64)
    return cand[(cand[:, 0] < cand[:, 1]) & (cand[:, 2] < cand[:, 3])]
