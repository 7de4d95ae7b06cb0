"""The best rectangle of a cell range within the width limit: a second-order cone program.

See :mod:`icropt.width` for why the width limit keeps every piece convex and
which points of a rectangle bind it. For a fixed cell range the rectangle's
four corners are the unknowns; the grid vertices on its sides give intervals
for one coordinate each, its four corners one second-order cone each (two of
them couple the lower-left and the upper-right corner), and the criterion one
more (area) or two linear rows (square). Clarabel solves it directly, without
a modelling layer, in well under a millisecond.
"""

from __future__ import annotations

import numpy as np
from scipy import sparse

from ..cspace import ConfigurationSpace
from ..errors import SolverError
from ..tolerances import WIDTH_PROGRAM_TOL, WIDTH_RTOL
from ..width import corner_cone, segment_interval
from .closed_form import Thresholds, range_bounds, solve_ranges

__all__ = ["width_touches", "solve_width_ranges"]

#: Further solves, centred on the previous answer and in units of its size,
#: when Clarabel stops short of full accuracy or the answer is far smaller than
#: the program's units (a limit nearly tangent to G: the range's rectangle
#: without the limit, which sets the first program's units, is then far larger).
REFINE_PASSES = 3

#: An answer smaller than this fraction of its program's units is solved again
#: in its own units.
RESCALE = 0.25


class width_touches:  # noqa: N801 - a callable index, named for what it answers
    """Whether any cell on the border of a range may be cut by the width limit.

    Only explicit pieces can be cut (full cells are within W with a margin);
    the index answers, for batches of ranges, whether a cut piece lies in the
    first or last column or row.
    """

    def __init__(self, sp: ConfigurationSpace):
        from .range_max import RangeMax

        cut = sp.cells.wcut[sp.src] if sp.cells.wcut is not None else np.zeros(len(sp), bool)
        k = np.flatnonzero(cut)
        c, r = sp.col[k], sp.row[k]
        self.nrows, self.ncols = sp.nrows, sp.ncols
        self.bycol = RangeMax(c * sp.nrows + r, np.ones(k.shape))
        self.byrow = RangeMax(r * sp.ncols + c, np.ones(k.shape))

    def __call__(self, a, b, c, d) -> np.ndarray:
        hit = np.zeros(np.shape(a), dtype=bool)
        for col in (a, b):
            base = col * self.nrows
            hit |= self.bycol.query(base + c, base + d + 1) > 0
        for row in (c, d):
            base = row * self.ncols
            hit |= self.byrow.query(base + a, base + b + 1) > 0
        return hit


def _clarabel_settings():
    import clarabel

    st = clarabel.DefaultSettings()
    st.verbose = False
    st.tol_gap_abs = WIDTH_PROGRAM_TOL
    st.tol_gap_rel = WIDTH_PROGRAM_TOL
    st.tol_feas = WIDTH_PROGRAM_TOL
    st.max_iter = 200
    return st


def solve_width_ranges(
    sp: ConfigurationSpace,
    thr: Thresholds,
    ranges: np.ndarray,
    criterion: str,
    width: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact best rectangle of each cell range within the width limit.

    Parameters
    ----------
    sp : ConfigurationSpace
    thr : Thresholds
    ranges : (m, 4) ndarray of int
        ``(a, b, c, d)`` rows.
    criterion : {"area", "square"}
    width : float
        The maximum opening W.

    Returns
    -------
    value : (m,) ndarray
        ``-inf`` where the range holds no rectangle within W.
    rect : (m, 4) ndarray
        Corners in their cells' local coordinates (as
        :func:`icropt.two_finger.closed_form.evaluate_ranges`).

    Raises
    ------
    icropt.errors.SolverError
        When Clarabel fails on a range.

    Notes
    -----
    One second-order cone program of five unknowns per range: the four corner
    coordinates (offsets from the range's rectangle without the width limit,
    in units of its larger side, so that everything is of order one) and the
    objective's epigraph variable. Its rows: the corners' boxes and lines, the
    intervals the grid vertices on the rectangle's sides allow, four cones
    for the four corners' distances and one for the geometric mean (area).
    Each distance is a rotated cone in the frame of one of its edges
    (:func:`icropt.width.corner_cone`), so that a limit a relative 1e-9 above
    a face distance keeps its digits. Where the answer is far smaller than
    the first program's units, or Clarabel stops short of full accuracy, the
    range is solved again centred on the answer and in its units (up to
    :data:`REFINE_PASSES` times): the value is then exact to about 1e-12
    (relative) at any distance from tangency.
    """
    import clarabel

    a, b, c, d = (ranges[:, k].astype(np.int64) for k in range(4))
    ll, lo, ur, up, shift, ok = range_bounds(sp, thr, a, b, c, d)
    relaxed, rect0 = solve_ranges(ll, lo, ur, up, criterion, shift)
    m = ranges.shape[0]
    values = np.full(m, -np.inf)
    rects = np.zeros((m, 4))
    r1, r2 = sp.cells.ring1, sp.cells.ring2
    n1, n2 = r1.n, r2.n
    W = width * (1.0 - WIDTH_RTOL)
    settings = _clarabel_settings()
    for k in range(m):
        if not ok[k] or not np.isfinite(relaxed[k]):
            continue
        box = np.array([ll[k, [0, 2]], ll[k, [1, 3]], ur[k, [0, 2]], ur[k, [1, 3]]])  # per var
        # grid vertices on the rectangle's sides: one interval per variable each
        e = [a[k] % n1, c[k] % n2, b[k] % n1, d[k] % n2]
        rows_c = np.arange(c[k] + 1, d[k] + 1) % n2  # vertices on the left and right sides
        cols_c = np.arange(a[k] + 1, b[k] + 1) % n1  # on the bottom and top sides
        for var, (ring, edge, others, other_ring) in enumerate(
            (
                (r1, e[0], rows_c, r2),
                (r2, e[1], cols_c, r1),
                (r1, e[2], rows_c, r2),
                (r2, e[3], cols_c, r1),
            )
        ):
            if others.shape[0] == 0:
                continue
            lo_, hi_ = segment_interval(
                ring.vertices[edge], ring.tangents[edge], other_ring.vertices[others], W,
                ring.vertices[(edge + 1) % ring.n],
            )  # fmt: skip
            box[var, 0] = max(box[var, 0], float(lo_.max()))
            box[var, 1] = min(box[var, 1], float(hi_.min()))
        if np.any(box[:, 0] > box[:, 1]):
            continue
        # normalised unknowns: corner = reference + scale * z, reference the
        # range's best rectangle without the limit, clipped into the boxes
        ref = np.clip(rect0[k], box[:, 0], box[:, 1])
        if _out_of_reach(box, e, r1, r2, W, ref):
            continue
        sx = max(float(shift[k, 0] + rect0[k, 2] - rect0[k, 0]), 1e-300)
        sy = max(float(shift[k, 1] + rect0[k, 3] - rect0[k, 1]), 1e-300)
        x = None
        scale = max(sx, sy)
        for attempt in range(REFINE_PASSES + 1):
            found = _solve_range(
                clarabel, settings, criterion, box, lo[k], up[k], shift[k], e, r1, r2, W,
                ref, scale,
            )  # fmt: skip
            if found is None:  # infeasible
                break
            if found[1] not in ("Solved", "AlmostSolved"):
                if attempt == 0:
                    raise SolverError(
                        f"Clarabel returned status {found[1]!r} on the width-limited range "
                        f"{tuple(int(v) for v in ranges[k])}; report the input (a larger "
                        "max_width, or none, avoids the program)"
                    )
                break  # a refinement that fails keeps the answer before it
            x = found[0]
            wdt = shift[k, 0] + x[2] - x[0]
            hgt = shift[k, 1] + x[3] - x[1]
            if wdt <= 0 or hgt <= 0:
                break
            size = max(float(wdt), float(hgt))
            if found[1] == "Solved" and size > RESCALE * scale:
                break
            # short of full accuracy, or much smaller than its units (a nearly
            # tangent limit): again, centred on this answer and in its units
            ref = np.clip(x, box[:, 0], box[:, 1])
            scale = size
        if x is None:
            continue
        wdt = shift[k, 0] + x[2] - x[0]
        hgt = shift[k, 1] + x[3] - x[1]
        if wdt <= 0 or hgt <= 0:
            continue
        values[k] = wdt * hgt if criterion == "area" else min(wdt, hgt)
        rects[k] = x
    return values, rects


def _out_of_reach(box, e, r1, r2, W, ref) -> bool:
    """Whether some corner of the range is beyond the limit wherever it lies in its box.

    ``u = W - |n.d|`` of each corner's cone (:func:`icropt.width.corner_cone`)
    is affine: its largest value over the corner's box is at a box corner. On
    facing sides ``u`` is a constant, and a limit a relative 1e-12 below their
    distance makes a program that Clarabel may fail to prove infeasible.
    """
    for xv, yv in _CORNERS:
        (u0, ux, uy), _, _ = corner_cone(r1, e[xv], ref[xv], r2, e[yv], ref[yv], W)
        top = u0 + max(ux * (box[xv, 0] - ref[xv]), ux * (box[xv, 1] - ref[xv]))
        top += max(uy * (box[yv, 0] - ref[yv]), uy * (box[yv, 1] - ref[yv]))
        if top < 0:
            return True
    return False


#: The rectangle's corners as (x, y) variable indices: LL, UR, UL, LR.
_CORNERS = ((0, 1), (2, 3), (0, 3), (2, 1))


def _solve_range(clarabel, settings, criterion, box, lo, up, shift, e, r1, r2, W, ref, scale):
    """One range's program around ``ref`` in units of ``scale``; ``(x, status)`` with
    ``x`` the four corner coordinates, or None when it is infeasible."""
    A_rows, b_rows, cones = [], [], []
    # boxes: z_v >= (lo - ref)/scale and z_v <= (hi - ref)/scale
    for v in range(4):
        row = np.zeros(5)
        row[v] = -1.0
        A_rows.append(row)
        b_rows.append(-(box[v, 0] - ref[v]) / scale)
        row = np.zeros(5)
        row[v] = 1.0
        A_rows.append(row)
        b_rows.append((box[v, 1] - ref[v]) / scale)
    # corner lines: A x + B y + C >= 0 for (x0, y0) and (x1, y1)
    for (iv, jv), h in (((0, 1), lo), ((2, 3), up)):
        row = np.zeros(5)
        row[iv], row[jv] = -h[0] * scale, -h[1] * scale
        rhs = h[0] * ref[iv] + h[1] * ref[jv] + h[2]
        norm = max(abs(row[iv]), abs(row[jv]), 1e-300)
        A_rows.append(row / norm)
        b_rows.append(rhs / norm)
    if criterion == "square":
        # tau <= width and tau <= height, in units of scale
        row = np.zeros(5)
        row[[0, 2, 4]] = [1.0, -1.0, 1.0]
        A_rows.append(row)
        b_rows.append((shift[0] + ref[2] - ref[0]) / scale)
        row = np.zeros(5)
        row[[1, 3, 4]] = [1.0, -1.0, 1.0]
        A_rows.append(row)
        b_rows.append((shift[1] + ref[3] - ref[1]) / scale)
    cones.append(clarabel.NonnegativeConeT(len(A_rows)))
    # the four corners' distances, each a rotated cone u w >= v^2 in the frame
    # of one of its edges (icropt.width.corner_cone), balanced so that u, w and
    # v are of one size where it binds: (beta u + w / beta, beta u - w / beta, 2 v)
    for xv, yv in _CORNERS:
        cone = corner_cone(r1, e[xv], ref[xv], r2, e[yv], ref[yv], W) / scale
        cone[:, 1:] *= scale  # derivatives per unit of z (z = offset / scale)
        beta = max(cone[1, 0], 1e-300) / max(abs(cone[2, 0]), 1.0)
        rows = (beta * cone[0] + cone[1] / beta, beta * cone[0] - cone[1] / beta, 2.0 * cone[2])
        for const, dx, dy in rows:
            row = np.zeros(5)
            row[xv], row[yv] = -dx, -dy
            A_rows.append(row)
            b_rows.append(const)
        cones.append(clarabel.SecondOrderConeT(3))
    if criterion == "area":
        # tau^2 <= w h, w = w0 + z2 - z0, h = h0 + z3 - z1: (w + h, w - h, 2 tau) in SOC
        w0 = (shift[0] + ref[2] - ref[0]) / scale
        h0 = (shift[1] + ref[3] - ref[1]) / scale
        for coef, const in (
            (np.array([1.0, 1.0, -1.0, -1.0, 0.0]), w0 + h0),
            (np.array([1.0, -1.0, -1.0, 1.0, 0.0]), w0 - h0),
            (np.array([0.0, 0.0, 0.0, 0.0, -2.0]), 0.0),
        ):
            A_rows.append(coef)
            b_rows.append(const)
        cones.append(clarabel.SecondOrderConeT(3))
    A = sparse.csc_matrix(np.vstack(A_rows))
    q = np.array([0.0, 0.0, 0.0, 0.0, -1.0])
    P = sparse.csc_matrix((5, 5))
    solver = clarabel.DefaultSolver(P, q, A, np.asarray(b_rows), cones, settings)
    sol = solver.solve()
    status = str(sol.status)
    if "Infeasible" in status:
        return None
    return ref + scale * np.asarray(sol.x)[:4], status
