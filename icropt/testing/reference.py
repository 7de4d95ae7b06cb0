"""Exhaustive reference optima for small inputs (tests and validation only).

Two independent brute forces over *every* cell range of the extended grid:

* :func:`exhaustive_optimum` -- closed form (:func:`icropt.two_finger.closed_form.solve_ranges`)
  on every range whose grid vertices are all interior (or, one column or row
  wide, whose cells are all non-empty); O(N^4) for an N x N grid;
* :func:`icropt.testing.range_programs.exhaustive_convex_optimum` -- a convex
  program on every range of non-empty cells, sharing no code with the optimiser.
"""

from __future__ import annotations

import numpy as np

from ..cspace import ConfigurationSpace
from ..two_finger.closed_form import Thresholds, range_bounds, solve_ranges
from ..two_finger.maximal_rectangles import interior_vertices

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


def exhaustive_width_optimum(
    obj, rings: tuple[int, int], alpha: float, criterion: str, max_width: float,
    mode: str = "both", max_ranges: int = 5000,
) -> float:  # fmt: skip
    """Ground truth with a width limit: a convex program on every range of cells.

    Independent of the optimiser and of :mod:`icropt.width`: the pieces are
    taken *without* the width limit (:meth:`icropt.cells.CellSet.expanded`),
    and for every range of non-empty cells a cvxpy program in the rectangle's
    four coordinates (arc lengths) asks that the part of the rectangle in each
    cell satisfy the cell's two lines, and that every corner of every such part
    be within ``max_width`` of the other finger's contact (the largest
    distance over a part is at one of its corners). Meant for small objects.

    Parameters
    ----------
    obj : GraspObject
    rings : (int, int)
    alpha : float
        Friction half-angle in radians.
    criterion : {"area", "square"}
    max_width : float
    mode : str
    max_ranges : int
        Refuse inputs with more ranges than this.

    Returns
    -------
    float
        The best value (0 when none).
    """
    import warnings

    import cvxpy as cp

    from ..cells import graspable_cells
    from ..cspace import configuration_space
    from ..errors import ParameterError

    cells = graspable_cells(obj, rings, alpha, mode).expanded()
    sp = configuration_space(cells)
    cand = feasible_ranges(sp)
    if cand.shape[0] > max_ranges:
        raise ParameterError(f"{cand.shape[0]} ranges exceed max_ranges={max_ranges}")
    r1, r2 = cells.ring1, cells.ring2
    X, Y = sp.col_arc, sp.row_arc
    unit = obj.scale

    def contact(ring, arc, k, u):
        """Point at arc ``u`` (cvxpy expression or float) on extended edge ``k``."""
        e = k % ring.n
        return ring.vertices[e] / unit + ring.tangents[e] * ((u - arc[k]) / unit)

    def add(cons, c) -> bool:
        """Add a constraint; one without unknowns is checked now (False: it fails)."""
        if isinstance(c, (bool, np.bool_)):
            return bool(c)
        cons.append(c)
        return True

    best = 0.0
    for a, b, c, d in cand:
        z = cp.Variable(4)  # x0, y0, x1, y1 in arc length / unit
        x0, y0, x1, y1 = z[0] * unit, z[1] * unit, z[2] * unit, z[3] * unit
        cons = [
            z[0] >= X[a] / unit, z[0] <= X[a + 1] / unit,
            z[1] >= Y[c] / unit, z[1] <= Y[c + 1] / unit,
            z[2] >= X[b] / unit, z[2] <= X[b + 1] / unit,
            z[3] >= Y[d] / unit, z[3] <= Y[d + 1] / unit,
            z[2] >= z[0], z[3] >= z[1],
        ]  # fmt: skip
        ok = True
        for i in range(a, b + 1):
            for j in range(c, d + 1):
                k = int(sp.lookup(np.array([i]), np.array([j]))[0])
                lo, up = sp.lower_of(np.array([k]))[0], sp.upper_of(np.array([k]))[0]
                xs = [x0 if i == a else X[i], x1 if i == b else X[i + 1]]
                ys = [y0 if j == c else Y[j], y1 if j == d else Y[j + 1]]
                tol = cells.tol
                ok &= add(cons, lo[0] * (xs[0] - X[i]) + lo[1] * (ys[0] - Y[j]) + lo[2] >= -tol)
                ok &= add(cons, up[0] * (xs[1] - X[i]) + up[1] * (ys[1] - Y[j]) + up[2] >= -tol)
                for xx in xs:
                    for yy in ys:
                        p = contact(r1, X, i, xx)
                        q = contact(r2, Y, j, yy)
                        if isinstance(p, np.ndarray) and isinstance(q, np.ndarray):
                            ok &= bool(np.hypot(*(p - q)) <= (max_width + tol) / unit)
                        else:
                            cons.append(cp.norm(p - q, 2) <= max_width / unit)
        if not ok:
            continue
        w, h = z[2] - z[0], z[3] - z[1]
        if criterion == "area":
            prob = cp.Problem(cp.Maximize(cp.geo_mean(cp.hstack([w, h]))), cons)
        else:
            t = cp.Variable()
            prob = cp.Problem(cp.Maximize(t), cons + [w >= t, h >= t])
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            prob.solve(solver="CLARABEL", tol_gap_abs=1e-11, tol_gap_rel=1e-11, tol_feas=1e-11)
        if prob.status in ("optimal", "optimal_inaccurate") and prob.value is not None:
            v = float(prob.value)
            best = max(best, v * v * unit * unit if criterion == "area" else v * unit)
    return best
