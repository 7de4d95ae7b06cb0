"""Convex programs of cell ranges, for the tests: the ground truth of the optimiser.

:func:`solve_range_program` solves one range's program from scratch (an LP for
"square"; for "area" the geometric-mean SOCP or the sum of logs), with
:func:`range_constraints` as its constraints, and
:func:`exhaustive_convex_optimum` solves it for every feasible range of a small
configuration space, sharing no code with the optimiser. The certificate of a
result is :func:`icropt.certificates.certify`, which uses none of this; the rows
with one unknown are folded into bounds by the certificate's
:func:`~icropt.certificates.presolve`.
"""

from __future__ import annotations

import numpy as np

from ..certificates import MAX_ROWS, presolve, solve_program
from ..cspace import ConfigurationSpace
from ..errors import ParameterError

__all__ = ["range_constraints", "solve_range_program", "exhaustive_convex_optimum"]


def range_constraints(
    sp: ConfigurationSpace,
    cell_range: tuple[int, int, int, int],
    rect: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float] | None:
    """Affine constraints ``G z + h >= 0`` of a cell range.

    The unknowns ``z = (x0, y0, x1, y1)`` are measured from an origin and
    divided by ``scale``, which keeps the program well conditioned: with a
    known rectangle the origin is its lower-left corner and the scale its
    larger side, so the optimum is of order one even when the rectangle is
    far smaller than its cells; otherwise the range's lower-left grid point
    and its larger side.

    Parameters
    ----------
    sp : ConfigurationSpace
    cell_range : (a, b, c, d)
    rect : (4,) ndarray, optional
        A rectangle ``(x0, y0, x1, y1)`` of the range (the combinatorial
        optimum), used only to centre and scale the program.

    Returns
    -------
    G : (k, 4) ndarray
    h : (k,) ndarray
    origin : (2,) ndarray
        The grid point subtracted from the coordinates.
    box : (8,) ndarray
        Bounds ``(x0lo, x0hi, y0lo, y0hi, x1lo, x1hi, y1lo, y1hi)``, scaled.
    scale : float
    Returns None when a cell of the range is empty or a constant constraint
    fails (the range is infeasible).

    Notes
    -----
    Only the cells on the range's border give non-constant constraints;
    interior cells are checked to be full. O(range area) time.
    """
    a, b, c, d = (int(x) for x in cell_range)
    cols = np.arange(a, b + 1)
    rows = np.arange(c, d + 1)
    cc, rr = np.meshgrid(cols, rows, indexing="ij")
    cc, rr = cc.ravel(), rr.ravel()
    idx = sp.lookup(cc, rr)
    full = sp.full_at(cc, rr)
    if np.any((idx < 0) & ~full):
        return None
    # full cells hold their whole box: only the explicit pieces constrain
    cc, rr, idx = cc[idx >= 0], rr[idx >= 0], idx[idx >= 0]
    ca, cb = sp.col_arc, sp.row_arc
    if rect is not None and rect[2] > rect[0] and rect[3] > rect[1]:
        ox, oy = float(rect[0]), float(rect[1])
        scale = float(max(rect[2] - rect[0], rect[3] - rect[1]))
    else:
        ox, oy = ca[a], cb[c]
        scale = max(ca[b + 1] - ox, cb[d + 1] - oy)
    lo, up = sp.lower_of(idx), sp.upper_of(idx)
    tol = sp.tol / scale
    # lower-left corner of the rectangle's part in each cell: variable where the
    # cell is in the first column / row, else the cell's own edge
    left = (ca[cc] - ox) / scale
    bottom = (cb[rr] - oy) / scale
    right = (ca[cc + 1] - ox) / scale
    top = (cb[rr + 1] - oy) / scale
    x0cell, y0cell = ca[cc] / scale, cb[rr] / scale
    rows_G, rows_h = [], []
    for h, (vx, fx), (vy, fy) in (
        (lo, (cc == a, left), (rr == c, bottom)),
        (up, (cc == b, right), (rr == d, top)),
    ):
        # h in local coordinates of the cell: A (x - cellx) + B (y - celly) + C, scaled
        A, B, C = h[:, 0], h[:, 1], h[:, 2] / scale
        const = C - A * (x0cell - ox / scale) - B * (y0cell - oy / scale)
        g = np.zeros((len(idx), 4))
        k0 = 0 if h is lo else 2
        g[:, k0] = np.where(vx, A, 0.0)
        g[:, k0 + 1] = np.where(vy, B, 0.0)
        hh = const + np.where(vx, 0.0, A * fx) + np.where(vy, 0.0, B * fy)
        fixed = ~vx & ~vy
        if np.any(hh[fixed] < -tol):
            return None
        rows_G.append(g[~fixed])
        rows_h.append(hh[~fixed])
    G = np.vstack(rows_G)
    hvec = np.concatenate(rows_h)
    box = np.array(
        [
            (ca[a] - ox) / scale,
            (ca[a + 1] - ox) / scale,
            (cb[c] - oy) / scale,
            (cb[c + 1] - oy) / scale,
            (ca[b] - ox) / scale,
            (ca[b + 1] - ox) / scale,
            (cb[d] - oy) / scale,
            (cb[d + 1] - oy) / scale,
        ]
    )
    return G, hvec, np.array([ox, oy]), box, scale


_PROGRAMS: dict[str, tuple] = {}


def _build(program: str, rows: int):
    """A parametrised program: bounds ``lo <= z <= hi`` and ``G z + h >= 0``."""
    import cvxpy as cp  # heavy (about a second): imported only when a certificate is computed

    z = cp.Variable(4)
    lo, hi = cp.Parameter(4), cp.Parameter(4)
    Gp, hp = cp.Parameter((rows, 4)), cp.Parameter(rows)
    wdt, hgt = z[2] - z[0], z[3] - z[1]
    cons = [z >= lo, z <= hi, Gp @ z + hp >= 0, wdt >= 0, hgt >= 0]
    if program == "lp":
        t = cp.Variable()
        prob = cp.Problem(cp.Maximize(t), cons + [wdt >= t, hgt >= t])
    elif program == "geo_mean":
        prob = cp.Problem(cp.Maximize(cp.geo_mean(cp.hstack([wdt, hgt]))), cons)
    else:
        prob = cp.Problem(cp.Maximize(cp.log(wdt) + cp.log(hgt)), cons)
    return prob, (lo, hi, Gp, hp)


def _program(program: str, box: np.ndarray, G: np.ndarray, h: np.ndarray):
    """The program with its data set; compiled once per kind and reused (DPP)."""
    rows = G.shape[0]
    if rows > MAX_ROWS:  # cannot happen after presolve; stay correct anyway
        prob, params = _build(program, rows)
        width = rows
    else:
        if program not in _PROGRAMS:
            _PROGRAMS[program] = _build(program, MAX_ROWS)
        prob, params = _PROGRAMS[program]
        width = MAX_ROWS
    lo, hi, Gp, hp = params
    lo.value, hi.value = box[0::2].copy(), box[1::2].copy()
    Gfull = np.zeros((width, 4))
    hfull = np.ones(width)  # padding rows read 1 >= 0
    Gfull[:rows], hfull[:rows] = G, h
    Gp.value, hp.value = Gfull, hfull
    return prob


def solve_range_program(
    sp: ConfigurationSpace,
    cell_range: tuple[int, int, int, int],
    program: str,
    rect: np.ndarray | None = None,
) -> tuple[float, str, int]:
    """Optimal value of one convex program of a cell range.

    Parameters
    ----------
    sp : ConfigurationSpace
        The extended configuration space holding the range.
    cell_range : (a, b, c, d)
        Columns ``a..b`` and rows ``c..d``.
    program : {"lp", "geo_mean", "log"}
        ``"lp"``: maximise ``min(a, b)``; ``"geo_mean"``: maximise
        ``sqrt(a b)`` (SOCP); ``"log"``: maximise ``log a + log b``
        (exponential cone). The returned value is ``min(a, b)`` or ``a * b``.
    rect : (4,) ndarray, optional
        A known rectangle of the range, to centre and scale the program
        (see :func:`range_constraints`).

    Returns
    -------
    value : float
        0 when the range is infeasible.
    status : str
    n_constraints : int
        Affine rows of the range (before folding one-unknown rows into bounds).

    Raises
    ------
    icropt.errors.SolverError
        When Clarabel fails or reports anything but an optimal solution.
    """
    if program not in ("lp", "geo_mean", "log"):
        raise ParameterError(f"program must be 'lp', 'geo_mean' or 'log'; got {program!r}")
    built = range_constraints(sp, cell_range, rect)
    if built is None:
        return 0.0, "infeasible range", 0
    G, h, _, box, scale = built
    n_rows = int(G.shape[0])
    G, h, box = presolve(G, h, box)
    if np.any(box[0::2] > box[1::2]):
        return 0.0, "infeasible range", 0
    prob = _program(program, box, G, h)
    status = solve_program(prob, program, cell_range)
    if status.startswith("infeasible"):
        return 0.0, status, n_rows
    v = float(prob.value)
    if program == "lp":
        value = v * scale
    elif program == "geo_mean":
        value = v * v * scale * scale
    else:
        value = float(np.exp(v)) * scale * scale
    return value, status, n_rows


def exhaustive_convex_optimum(
    sp: ConfigurationSpace, criterion: str, max_ranges: int = 20000
) -> tuple[float, tuple[int, int, int, int] | None]:
    """Ground truth: the convex program over every feasible cell range.

    Enumerates every range ``[a..b] x [c..d]`` of the extended grid whose
    cells are all non-empty and solves its program with Clarabel (an LP for
    "square", the geometric-mean SOCP for "area"). Meant for small inputs.

    Parameters
    ----------
    sp : ConfigurationSpace
    criterion : {"area", "square"}
    max_ranges : int
        Refuse inputs with more ranges than this.

    Returns
    -------
    value : float
        The best value over all ranges (0 when none is feasible).
    cell_range : (a, b, c, d) or None
        The range that attains it.

    Raises
    ------
    icropt.errors.ParameterError
        If there are more than ``max_ranges`` ranges with non-empty cells.
    """
    from .reference import feasible_ranges

    cand = feasible_ranges(sp)
    if cand.shape[0] > max_ranges:
        raise ParameterError(
            f"{cand.shape[0]} feasible ranges exceed max_ranges={max_ranges}; use a smaller object"
        )
    prog = "lp" if criterion == "square" else "geo_mean"
    best, arg = 0.0, None
    for rng in cand:
        v, _, _ = solve_range_program(sp, tuple(int(x) for x in rng), prog)
        if v > best:
            best, arg = v, tuple(int(x) for x in rng)
    return best, arg
