"""The graspable set G: periodic extension, symmetric reduction, merged pieces.

:class:`ConfigurationSpace` lays the pieces of one ring pair on the extended
grid in which every independent contact region has a copy (paper, section
III-B):

* two rings: columns ``[0, 2n)`` by rows ``[0, 2n')`` -- the domain
  ``[0, 2L] x [0, 2L']``;
* one ring: G is symmetric about ``u = u'`` and never meets the diagonals
  ``u' - u = kL``, so every rectangle in G has a copy (up to swapping the
  fingers and shifting both by a period) in the band ``0 < u' - u < L`` with
  ``u`` in ``[0, 2L]``: cells ``(c, r)`` with ``c < r < c + n``, half of the
  extended grid. The band also holds a copy of every rectangle's mirror image
  (the fingers swapped), so nothing is lost by searching it alone.

Extended column ``c`` is edge ``c mod n``, shifted by ``(c // n) L``. Explicit
pieces and runs of full cells are laid out separately; neither copies any
floating-point data (each laid item points at its source in the cell set).
:func:`graspable_set_geometry` merges the pieces of the fundamental domain
into one shapely geometry, so that regions run across vertices.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely

from .cells import FULL, CellSet, piece_polygons, piece_sums
from .interval_sets import ragged_ranges, search

__all__ = ["ConfigurationSpace", "configuration_space", "graspable_set_geometry"]


@dataclass(frozen=True, eq=False)
class ConfigurationSpace:
    """Pieces of one ring pair on the extended (periodic) grid.

    Attributes
    ----------
    cells : CellSet
        The pieces of the fundamental domain.
    ncols, nrows : int
        Size of the extended grid.
    col_arc : (ncols + 1,) ndarray
        Arc length of finger 1 at each extended column boundary.
    row_arc : (nrows + 1,) ndarray
        Arc length of finger 2 at each extended row boundary.
    col_lo, row_lo : ndarray
        What rounding left out of ``col_arc`` and ``row_arc`` (they are the
        sums of the edge lengths), for exact spans (:meth:`col_span`).
    col, row : (m,) ndarray of int
        Extended column and row of each laid explicit piece, sorted by (col, row).
    src : (m,) ndarray of int
        Index of each laid explicit piece in ``cells``.
    run_col, run_r0, run_r1 : (q,) ndarray of int
        Laid runs of full cells: column ``run_col``, rows ``run_r0 .. run_r1``,
        sorted by (col, r0).
    run_src : (q,) ndarray of int
        Index of each laid run in ``cells``' runs.
    """

    cells: CellSet
    ncols: int
    nrows: int
    col_arc: np.ndarray = field(repr=False)
    row_arc: np.ndarray = field(repr=False)
    col: np.ndarray = field(repr=False)
    row: np.ndarray = field(repr=False)
    src: np.ndarray = field(repr=False)
    run_col: np.ndarray = field(repr=False)
    run_r0: np.ndarray = field(repr=False)
    run_r1: np.ndarray = field(repr=False)
    run_src: np.ndarray = field(repr=False)
    col_lo: np.ndarray | None = field(default=None, repr=False)
    row_lo: np.ndarray | None = field(default=None, repr=False)

    def col_size(self, c) -> np.ndarray:
        """Width of extended columns ``c`` (their edges' lengths)."""
        return self.cells.ring1.edge_lengths[np.asarray(c) % self.cells.ring1.n]

    def row_size(self, r) -> np.ndarray:
        """Height of extended rows ``r`` (their edges' lengths)."""
        return self.cells.ring2.edge_lengths[np.asarray(r) % self.cells.ring2.n]

    def col_span(self, a, b) -> np.ndarray:
        """``col_arc[b] - col_arc[a]``, accurate to the last bit even for tiny edges."""
        X, lo = self.col_arc, self.col_lo
        return (X[b] - X[a]) + (lo[b] - lo[a]) if lo is not None else X[b] - X[a]

    def row_span(self, c, d) -> np.ndarray:
        """``row_arc[d] - row_arc[c]``, accurate to the last bit even for tiny edges."""
        Y, lo = self.row_arc, self.row_lo
        return (Y[d] - Y[c]) + (lo[d] - lo[c]) if lo is not None else Y[d] - Y[c]

    def __len__(self) -> int:
        """Number of laid explicit pieces."""
        return int(self.col.shape[0])

    @property
    def n_laid(self) -> int:
        """Number of laid non-empty cells (explicit pieces and full cells)."""
        return len(self) + int(np.sum(self.run_r1 - self.run_r0 + 1))

    @property
    def tol(self) -> float:
        """Length tolerance of the labels."""
        return self.cells.tol

    @property
    def widths(self) -> np.ndarray:
        """Width of each laid explicit piece's cell along the columns."""
        return self.col_arc[self.col + 1] - self.col_arc[self.col]

    @property
    def heights(self) -> np.ndarray:
        """Height of each laid explicit piece's cell along the rows."""
        return self.row_arc[self.row + 1] - self.row_arc[self.row]

    def lower_of(self, idx: np.ndarray) -> np.ndarray:
        """Lower half-planes ``(A, B, C)`` of the laid explicit pieces ``idx``, (k, 3)."""
        return self.cells.lower[self.src[idx]]

    def upper_of(self, idx: np.ndarray) -> np.ndarray:
        """Upper half-planes ``(A, B, C)`` of the laid explicit pieces ``idx``, (k, 3)."""
        return self.cells.upper[self.src[idx]]

    def corner_in(self, corner: int, strict: bool = False, count: int | None = None) -> np.ndarray:
        """Whether each laid explicit piece contains its cell's given corner, (m,) bool.

        ``corner`` is 0, 1, 2, 3 for lower-left, lower-right, upper-left,
        upper-right; closed with tolerance ``tol``, or strictly (beyond ``tol``).
        With ``count``, only the first ``count`` laid pieces.
        """
        values = self.cells.corners[:, corner]
        inside = values > self.tol if strict else values >= -self.tol
        return inside[self.src[:count]]

    @cached_property
    def first_period(self) -> tuple[int, int]:
        """How many laid explicit pieces and laid runs lie in columns ``0 .. n1 - 1``.

        Columns ``n1 .. 2 n1 - 1`` repeat them (moved up by a period on one
        ring), so searches that start there are translates.
        """
        return self._before(self.cells.ring1.n)

    @cached_property
    def period(self) -> int:
        """Columns ``0 .. period - 1`` start a translate of every range (by whole periods).

        The ring's length ``n1`` on two rings, its rotation period on one
        (:attr:`CellSet.period`, a divisor of ``n1``): column ``c + period``
        is then column ``c`` moved up by ``period`` rows.
        """
        p = self.cells.period
        return self.cells.ring1.n if p is None else int(p)

    @cached_property
    def start_block(self) -> tuple[int, int]:
        """How many laid explicit pieces and laid runs lie in columns ``0 .. period - 1``."""
        return self._before(self.period)

    def _before(self, c: int) -> tuple[int, int]:
        # laid pieces and runs are sorted by column: those left of column c
        return int(np.searchsorted(self.col, c)), int(np.searchsorted(self.run_col, c))

    @cached_property
    def piece_keys(self) -> np.ndarray:
        """Sort keys ``col * nrows + row`` of the laid explicit pieces, (m,) int64, ascending.

        Computed once and shared: read it, do not write it. Searching it for
        ``col * nrows + row`` finds the piece at ``(col, row)`` (:meth:`lookup`).
        """
        return self.col.astype(np.int64) * self.nrows + self.row

    @cached_property
    def run_keys(self) -> np.ndarray:
        """Sort keys ``run_col * nrows + run_r0`` of the laid runs, (q,) int64, ascending.

        Computed once and shared: read it, do not write it. The last key at
        most ``col * nrows + row`` is the run that may hold ``(col, row)``
        (:meth:`full_at`).
        """
        return self.run_col.astype(np.int64) * self.nrows + self.run_r0

    def lookup(self, col: np.ndarray, row: np.ndarray) -> np.ndarray:
        """Index of the explicit piece at extended ``(col, row)``, or -1 where there is none."""
        col = np.asarray(col, dtype=np.int64)
        row = np.asarray(row, dtype=np.int64)
        inside = (col >= 0) & (col < self.ncols) & (row >= 0) & (row < self.nrows)
        key = col * self.nrows + row
        keys = self.piece_keys
        if keys.shape[0] == 0:
            return np.full(key.shape, -1, dtype=np.int64)
        pos = np.minimum(search(keys, key), keys.shape[0] - 1)
        return np.where(inside & (keys[pos] == key), pos, -1)

    def full_at(self, col: np.ndarray, row: np.ndarray) -> np.ndarray:
        """Whether extended ``(col, row)`` is a (strictly) full cell of a run."""
        col = np.asarray(col, dtype=np.int64)
        row = np.asarray(row, dtype=np.int64)
        keys = self.run_keys
        if keys.shape[0] == 0:
            return np.zeros(np.broadcast(col, row).shape, dtype=bool)
        inside = (col >= 0) & (col < self.ncols) & (row >= 0) & (row < self.nrows)
        pos = search(keys, col * self.nrows + row, side="right") - 1
        p = np.maximum(pos, 0)
        return inside & (pos >= 0) & (self.run_col[p] == col) & (self.run_r1[p] >= row)

    def kind_at(self, col: int, row: int) -> int:
        """Grasp kind (+1 squeeze, -1 stretch) of the non-empty cell ``(col, row)``."""
        k = int(self.lookup(np.array([col]), np.array([row]))[0])
        if k >= 0:
            return int(self.cells.kind[self.src[k]])
        keys = self.run_keys
        pos = int(np.searchsorted(keys, col * self.nrows + row, side="right") - 1)
        return int(self.cells.run_kind[self.run_src[pos]])

    @cached_property
    def sums(self) -> np.ndarray:
        """max and min of ``x + y`` over each explicit piece of :attr:`cells`, (k, 2),
        in its cell's local coordinates (index with :attr:`src` for laid pieces)."""
        c = self.cells
        step = 1 << 13
        out = np.empty((c.n_explicit, 2))
        # a mirror image has its twin's extremes (x + y does not see the swap)
        if c.twin is None:
            own, (l1, l2), lower, upper = slice(None), c.sizes, c.lower, c.upper
        else:
            own = np.flatnonzero(c.i < c.j)
            l1 = c.ring1.edge_lengths[c.i[own]]
            l2 = c.ring2.edge_lengths[c.j[own]]
            lower, upper = c.lower.take(own, axis=0), c.upper.take(own, axis=0)
        ext = np.empty((l1.shape[0], 2))
        for s in range(0, l1.shape[0], step):  # in blocks that stay in cache
            e = slice(s, s + step)
            ext[e] = piece_sums(l1[e], l2[e], lower[e], upper[e], c.tol)
        out[own] = ext
        if c.twin is not None:
            out[c.twin[own]] = ext
        return out

    @cached_property
    def row_major(self) -> np.ndarray:
        """Permutation of the laid explicit pieces sorted by (row, column), (m,)."""
        return np.argsort(self.row * self.ncols + self.col, kind="stable")

    def occupancy(self) -> np.ndarray:
        """Dense ``(ncols, nrows)`` int8 grid: 0 empty, 1 explicit piece, 2 full (small spaces)."""
        grid = np.zeros((self.ncols, self.nrows), dtype=np.int8)
        grid[self.col, self.row] = 1
        counts = self.run_r1 - self.run_r0 + 1
        grid[np.repeat(self.run_col, counts), ragged_ranges(self.run_r0, counts)] = 2
        return grid


def _arcs(ring, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Arc length at extended grid lines 0..count, as the exact sums of the edge
    lengths split into a rounded part and its residue (``hi + lo``)."""
    lengths = np.resize(ring.edge_lengths, count)
    hi = np.concatenate([[0.0], np.cumsum(lengths)])
    # the rounding error of each running sum, exactly (Knuth's two-sum)
    prev, step = hi[:-1], lengths
    bv = hi[1:] - prev
    err = (prev - (hi[1:] - bv)) + (step - bv)
    lo = np.concatenate([[0.0], np.cumsum(err)])
    return hi, lo


def configuration_space(cells: CellSet) -> ConfigurationSpace:
    """Lay a ring pair's pieces on the extended grid (module docstring).

    Parameters
    ----------
    cells : CellSet

    Returns
    -------
    ConfigurationSpace

    Notes
    -----
    O(k log k + r log r) for k explicit pieces and r runs: each is copied to at
    exactly two places (one ring) or at most four (two rings).

    References
    ----------
    .. [1] T. Phoka et al., 2007, section III-B and Fig. 4.
    """
    r1, r2 = cells.ring1, cells.ring2
    n1, n2 = r1.n, r2.n
    if cells.same_ring:
        ncols, nrows = 2 * n1, 3 * n1
        shifts = [(k, m) for k in (0, 1) for m in (0, 1, 2)]
    else:
        ncols, nrows = 2 * n1, 2 * n2
        shifts = [(k, m) for k in (0, 1) for m in (0, 1)]
    cols, rows, srcs = [], [], []
    rcols, r0s, r1s, rsrcs = [], [], [], []
    idx = np.arange(cells.n_explicit)
    ridx = np.arange(cells.n_full_runs)
    if cells.same_ring:
        col, row, src = _laid_one_ring(cells)
    for k, m in shifts:
        if not cells.same_ring:
            c = cells.i + k * n1
            r = cells.j + m * n2
            keep = (c < ncols) & (r < nrows)
            cols.append(c[keep])
            rows.append(r[keep])
            srcs.append(idx[keep])
        c = cells.run_i + k * n1
        lo = cells.run_j0 + m * n2
        hi = np.minimum(cells.run_j1 + m * n2, nrows - 1)
        if cells.same_ring:
            lo = np.maximum(lo, c + 1)
            hi = np.minimum(hi, c + n1 - 1)
        keep = (c < ncols) & (lo <= hi)
        rcols.append(c[keep])
        r0s.append(lo[keep])
        r1s.append(hi[keep])
        rsrcs.append(ridx[keep])
    if not cells.same_ring:
        col = np.concatenate(cols).astype(np.int64, copy=False)
        row = np.concatenate(rows).astype(np.int64, copy=False)
        src = np.concatenate(srcs)
        # the pieces are sorted by (i, j), so each copy is a sorted run and the
        # stable (merge) sort only merges a few runs
        order = np.argsort(col * nrows + row, kind="stable")
        col, row, src = col[order], row[order], src[order]
    run_col = np.concatenate(rcols).astype(np.int64)
    run_r0 = np.concatenate(r0s).astype(np.int64)
    run_r1 = np.concatenate(r1s).astype(np.int64)
    run_src = np.concatenate(rsrcs)
    rorder = np.argsort(run_col * nrows + run_r0, kind="stable")
    col_arc, col_lo = _arcs(r1, ncols)
    row_arc, row_lo = _arcs(r2, nrows)
    return ConfigurationSpace(
        cells=cells,
        ncols=ncols,
        nrows=nrows,
        col_arc=col_arc,
        row_arc=row_arc,
        col_lo=col_lo,
        row_lo=row_lo,
        col=col,
        row=row,
        src=src,
        run_col=run_col[rorder],
        run_r0=run_r0[rorder],
        run_r1=run_r1[rorder],
        run_src=run_src[rorder],
    )


def _laid_one_ring(cells: CellSet) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The two copies of each explicit piece of one ring, sorted by (col, row).

    Piece ``(i, j)``, ``i != j``, lies in the band ``c < r < c + n`` at
    ``(i, j)`` or ``(i, j + n)`` (as ``j > i`` or not), and again a period
    further, at ``(i + n, j + n)`` or ``(i + n, j + 2 n)``.
    """
    n = cells.ring1.n
    i, j = cells.i, cells.j
    keep = np.flatnonzero(i != j)
    i, j = i[keep], j[keep]
    below = j < i
    # in each column the pieces above the diagonal come first: a stable sort of
    # (column, below) moves the run below it after them (the rest is sorted)
    order = np.argsort(2 * i + below, kind="stable")
    i, j, below, keep = i[order], j[order], below[order], keep[order]
    row = j + n * below
    col = np.concatenate([i, i + n])
    return col, np.concatenate([row, row + n]), np.concatenate([keep, keep])


def graspable_set_geometry(cells: CellSet):
    """G over the fundamental domain ``[0, L] x [0, L']`` as one shapely geometry.

    Runs of full cells become boxes, explicit pieces polygons, then everything
    is unioned, so that the result is G with its pieces merged across edges.

    Parameters
    ----------
    cells : CellSet
        The pieces of one ring pair.

    Returns
    -------
    shapely Polygon, MultiPolygon or empty GeometryCollection

    Notes
    -----
    O(k log k) for k explicit pieces and runs (shapely's cascaded union).
    """
    if len(cells) == 0:
        return shapely.GeometryCollection()
    geoms = []
    a1, a2 = cells.ring1.arc, cells.ring2.arc
    if cells.n_full_runs:
        geoms.append(
            shapely.box(
                a1[cells.run_i], a2[cells.run_j0], a1[cells.run_i + 1], a2[cells.run_j1 + 1]
            )
        )
    full = cells.label == FULL
    if np.any(full):
        i, j = cells.i[full], cells.j[full]
        geoms.append(shapely.box(a1[i], a2[j], a1[i + 1], a2[j + 1]))
    part = ~full
    if np.any(part):
        sub = _subset(cells, part)
        poly, cnt = piece_polygons(sub)
        rings = np.concatenate([poly, poly[:, :1]], axis=1)
        geoms.append(shapely.polygons(rings))
    merged = shapely.union_all(np.concatenate(geoms))
    return shapely.normalize(merged)


def _subset(cells: CellSet, mask: np.ndarray) -> CellSet:
    from dataclasses import replace

    return replace(
        cells,
        i=cells.i[mask],
        j=cells.j[mask],
        lower=cells.lower[mask],
        upper=cells.upper[mask],
        kind=cells.kind[mask],
        label=cells.label[mask],
        corners=cells.corners[mask],
        wcut=None if cells.wcut is None else cells.wcut[mask],
        twin=None,
        period=None,
    )
