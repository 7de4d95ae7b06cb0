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
  extended grid.

Extended column ``c`` is edge ``c mod n``, shifted by ``(c // n) L``.
:func:`graspable_set_geometry` merges the pieces of the fundamental domain
into one shapely geometry, so that regions run across vertices.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import shapely

from .cells import FULL, CellSet, piece_polygons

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
    col, row : (m,) ndarray of int
        Extended column and row of each laid piece, sorted by (col, row).
    src : (m,) ndarray of int
        Index of each laid piece in ``cells``; the pieces' data stays there
        (read it with :meth:`lower_of`, :meth:`upper_of`, :meth:`corner_in`)
        so that laying out copies moves no floating-point data.
    transposed : bool
        Whether the axes are swapped (finger 2 along the columns).
    """

    cells: CellSet
    ncols: int
    nrows: int
    col_arc: np.ndarray = field(repr=False)
    row_arc: np.ndarray = field(repr=False)
    col: np.ndarray = field(repr=False)
    row: np.ndarray = field(repr=False)
    src: np.ndarray = field(repr=False)
    transposed: bool = False

    def __len__(self) -> int:
        return int(self.col.shape[0])

    @property
    def tol(self) -> float:
        """Length tolerance of the labels."""
        return self.cells.tol

    @property
    def widths(self) -> np.ndarray:
        """Width of each laid piece's cell along the columns."""
        return self.col_arc[self.col + 1] - self.col_arc[self.col]

    @property
    def heights(self) -> np.ndarray:
        """Height of each laid piece's cell along the rows."""
        return self.row_arc[self.row + 1] - self.row_arc[self.row]

    def lower_of(self, idx: np.ndarray) -> np.ndarray:
        """Lower half-planes ``(A, B, C)`` of the laid pieces ``idx``, (k, 3)."""
        h = self.cells.lower[self.src[idx]]
        return h[:, [1, 0, 2]] if self.transposed else h

    def upper_of(self, idx: np.ndarray) -> np.ndarray:
        """Upper half-planes ``(A, B, C)`` of the laid pieces ``idx``, (k, 3)."""
        h = self.cells.upper[self.src[idx]]
        return h[:, [1, 0, 2]] if self.transposed else h

    def corner_in(self, corner: int, strict: bool = False) -> np.ndarray:
        """Whether each laid piece contains its cell's given corner, (m,) bool.

        ``corner`` is 0, 1, 2, 3 for lower-left, lower-right, upper-left,
        upper-right; closed with tolerance ``tol``, or strictly (beyond ``tol``).
        """
        if self.transposed:
            corner = (0, 2, 1, 3)[corner]
        values = self.cells.corners[:, corner]
        inside = values > self.tol if strict else values >= -self.tol
        return inside[self.src]

    @cached_property
    def lower(self) -> np.ndarray:
        """Lower half-planes of all laid pieces, (m, 3) (a copy, made on first use)."""
        return self.lower_of(np.arange(len(self)))

    @cached_property
    def upper(self) -> np.ndarray:
        """Upper half-planes of all laid pieces, (m, 3) (a copy, made on first use)."""
        return self.upper_of(np.arange(len(self)))

    @cached_property
    def corners(self) -> np.ndarray:
        """``min(lower, upper)`` at each laid piece's corners (LL, LR, UL, UR), (m, 4)."""
        order = [0, 2, 1, 3] if self.transposed else [0, 1, 2, 3]
        return self.cells.corners[self.src][:, order]

    def keys(self) -> np.ndarray:
        """Sort keys ``col * nrows + row`` (ascending)."""
        return self.col.astype(np.int64) * self.nrows + self.row

    def lookup(self, col: np.ndarray, row: np.ndarray) -> np.ndarray:
        """Index of the piece at extended ``(col, row)``, or -1 where there is none."""
        col = np.asarray(col, dtype=np.int64)
        row = np.asarray(row, dtype=np.int64)
        inside = (col >= 0) & (col < self.ncols) & (row >= 0) & (row < self.nrows)
        key = col * self.nrows + row
        keys = self.keys()
        pos = np.searchsorted(keys, key)
        pos = np.minimum(pos, max(len(keys) - 1, 0))
        found = inside & (len(keys) > 0)
        if len(keys):
            found &= keys[pos] == key
        return np.where(found, pos, -1)

    def transpose(self) -> ConfigurationSpace:
        """The same space with the two fingers' axes swapped."""
        order = np.argsort(self.row * self.ncols + self.col, kind="stable")
        return ConfigurationSpace(
            cells=self.cells,
            ncols=self.nrows,
            nrows=self.ncols,
            col_arc=self.row_arc,
            row_arc=self.col_arc,
            col=self.row[order],
            row=self.col[order],
            src=self.src[order],
            transposed=not self.transposed,
        )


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
    O(k log k) for k pieces: each piece is copied to at most four places.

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
    idx = np.arange(len(cells))
    for k, m in shifts:
        c = cells.i + k * n1
        r = cells.j + m * n2
        keep = (c < ncols) & (r < nrows)
        if cells.same_ring:
            keep &= (c < r) & (r < c + n1)
        cols.append(c[keep])
        rows.append(r[keep])
        srcs.append(idx[keep])
    col = np.concatenate(cols).astype(np.int64)
    row = np.concatenate(rows).astype(np.int64)
    src = np.concatenate(srcs)
    # the pieces are sorted by (i, j), so each copy is a sorted run and the
    # stable (merge) sort only merges a few runs
    order = np.argsort(col * nrows + row, kind="stable")
    col, row, src = col[order], row[order], src[order]
    reps1 = ncols // n1 + 1
    reps2 = nrows // n2 + 1
    col_arc = np.concatenate(
        [r1.arc[:-1] + q * r1.length for q in range(reps1)] + [[reps1 * r1.length]]
    )[: ncols + 1]
    row_arc = np.concatenate(
        [r2.arc[:-1] + q * r2.length for q in range(reps2)] + [[reps2 * r2.length]]
    )[: nrows + 1]
    return ConfigurationSpace(
        cells=cells,
        ncols=ncols,
        nrows=nrows,
        col_arc=col_arc,
        row_arc=row_arc,
        col=col,
        row=row,
        src=src,
    )


def graspable_set_geometry(cells: CellSet):
    """G over the fundamental domain ``[0, L] x [0, L']`` as one shapely geometry.

    Full cells are merged into vertical runs first, then everything is
    unioned, so that the result is G with its pieces merged across edges.

    Parameters
    ----------
    cells : CellSet
        The pieces of one ring pair.

    Returns
    -------
    shapely Polygon, MultiPolygon or empty GeometryCollection

    Notes
    -----
    O(k log k) for k pieces (shapely's cascaded union).
    """
    if len(cells) == 0:
        return shapely.GeometryCollection()
    full = cells.label == FULL
    geoms = []
    if np.any(full):
        i, j = cells.i[full], cells.j[full]
        order = np.lexsort((j, i))
        i, j = i[order], j[order]
        brk = np.flatnonzero((np.diff(i) != 0) | (np.diff(j) != 1)) + 1
        starts = np.concatenate([[0], brk])
        ends = np.concatenate([brk, [len(i)]]) - 1
        a1, a2 = cells.ring1.arc, cells.ring2.arc
        geoms.append(shapely.box(a1[i[starts]], a2[j[starts]], a1[i[starts] + 1], a2[j[ends] + 1]))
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
    )
