"""Exhaustive reference optima for small inputs (tests and validation only).

Two independent brute forces over *every* cell range of the extended grid:

* :func:`exhaustive_optimum` -- closed form (:func:`icropt.ranges.solve_ranges`)
  on every range whose grid vertices are all interior (or, one column or row
  wide, whose cells are all non-empty); O(N^4) for an N x N grid;
* :func:`icropt.certificates.exhaustive_convex_optimum` -- a convex program on
  every range of non-empty cells, sharing no code with the optimiser.
"""

from __future__ import annotations

import numpy as np

from .cspace import ConfigurationSpace
from .ranges import Thresholds, range_bounds, solve_ranges
from .rectangles import interior_vertices

__all__ = ["feasible_ranges", "exhaustive_optimum"]


def _prefix(grid: np.ndarray) -> np.ndarray:
    p = np.zeros((grid.shape[0] + 1, grid.shape[1] + 1), dtype=np.int64)
    p[1:, 1:] = grid.cumsum(0).cumsum(1)
    return p


def _box_sum(p, x1, x2, y1, y2):
    """Sum over the inclusive index box [x1..x2] x [y1..y2]."""
    return p[x2 + 1, y2 + 1] - p[x1, y2 + 1] - p[x2 + 1, y1] + p[x1, y1]


def _all_ranges(sp: ConfigurationSpace) -> np.ndarray:
    a, b, c, d = np.meshgrid(
        np.arange(sp.ncols), np.arange(sp.ncols), np.arange(sp.nrows), np.arange(sp.nrows),
        indexing="ij",
    )  # fmt: skip
    a, b, c, d = (x.ravel() for x in (a, b, c, d))
    keep = (a <= b) & (c <= d)
    return np.column_stack([a[keep], b[keep], c[keep], d[keep]])


def feasible_ranges(sp: ConfigurationSpace) -> np.ndarray:
    """Every cell range whose cells are all non-empty.

    Parameters
    ----------
    sp : ConfigurationSpace
        A small configuration space (O(N^4) ranges for an N x N grid).

    Returns
    -------
    (k, 4) ndarray of int
        ``(a, b, c, d)`` rows.
    """
    act = (sp.occupancy() > 0).astype(np.int64)
    p = _prefix(act)
    r = _all_ranges(sp)
    a, b, c, d = r.T
    full = _box_sum(p, a, b, c, d) == (b - a + 1) * (d - c + 1)
    return r[full]


def exhaustive_optimum(
    sp: ConfigurationSpace, criterion: str
) -> tuple[float, tuple[int, int, int, int] | None, int]:
    """Best rectangle over every feasible range, by the closed form.

    Parameters
    ----------
    sp : ConfigurationSpace
        A small configuration space.
    criterion : {"area", "square"}

    Returns
    -------
    value : float
    cell_range : (a, b, c, d) or None
    n_ranges : int
        Number of ranges evaluated.
    """
    thr = Thresholds(sp)
    vgrid = np.zeros((sp.ncols + 1, sp.nrows + 1), dtype=np.int64)
    v, w = interior_vertices(sp)
    vgrid[v, w] = 1
    pv = _prefix(vgrid)
    r = feasible_ranges(sp)
    a, b, c, d = r.T
    two = (a < b) & (c < d)
    ok = np.ones(r.shape[0], dtype=bool)
    ok[two] = _box_sum(pv, a[two] + 1, b[two], c[two] + 1, d[two]) == (b[two] - a[two]) * (
        d[two] - c[two]
    )
    r = r[ok]
    best, arg = 0.0, None
    for s in range(0, r.shape[0], 1 << 18):
        a, b, c, d = r[s : s + (1 << 18)].T
        ll, lo, ur, up, shift, okk = range_bounds(sp, thr, a, b, c, d)
        val, _ = solve_ranges(ll, lo, ur, up, criterion, shift)
        val = np.where(okk, val, -np.inf)
        k = int(np.argmax(val))
        if val[k] > best:
            best, arg = float(val[k]), tuple(int(x) for x in r[s + k])
    return best, arg, int(r.shape[0])
