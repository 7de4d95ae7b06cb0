"""The largest square in G centred at a given grasp: its robustness margin."""

from __future__ import annotations

import numpy as np

from ..cspace import ConfigurationSpace
from ..tolerances import ROUNDING_ULPS
from .closed_form import Thresholds, range_bounds
from .maximal_rectangles import interior_runs

__all__ = ["centred_square"]


def _range_of(sp: ConfigurationSpace, x0, y0, x1, y1):
    a = int(np.searchsorted(sp.col_arc, x0, side="right") - 1)
    b = int(np.searchsorted(sp.col_arc, x1, side="left") - 1)
    c = int(np.searchsorted(sp.row_arc, y0, side="right") - 1)
    d = int(np.searchsorted(sp.row_arc, y1, side="left") - 1)
    return a, b, c, d


def _range_valid(sp: ConfigurationSpace, runs, a: int, b: int, c: int, d: int) -> bool:
    """Whether the cell range holds a rectangle touching all its cells."""
    if a < 0 or c < 0 or b >= sp.ncols or d >= sp.nrows:
        return False
    if a < b and c < d:
        # every vertex column strictly inside must hold one run covering rows c+1..d
        v, w0, w1 = runs
        if v.shape[0] == 0:
            return False
        cols = np.arange(a + 1, b + 1)
        stride = sp.nrows + 3
        pos = np.searchsorted(v * stride + w0, cols * stride + c + 1, side="right") - 1
        p = np.maximum(pos, 0)
        return bool(np.all((pos >= 0) & (v[p] == cols) & (w1[p] >= d)))
    cc, rr = np.meshgrid(np.arange(a, b + 1), np.arange(c, d + 1), indexing="ij")
    cc, rr = cc.ravel(), rr.ravel()
    return bool(np.all((sp.lookup(cc, rr) >= 0) | sp.full_at(cc, rr)))


def centred_square(sp: ConfigurationSpace, u: float, v: float, r_max: float) -> float:
    """Half-side of the largest axis-parallel square in G centred at ``(u, v)``.

    This is the L-infinity distance from ``(u, v)`` to the complement of G
    (paper, end of section IV-B): a robustness margin of the grasp.

    Parameters
    ----------
    sp : ConfigurationSpace
    u, v : float
        The grasp, in the extended coordinates of ``sp``; the square of
        half-side ``r_max`` around it must lie inside the extended grid.
    r_max : float
        No square is larger (half the shorter ring length).

    Returns
    -------
    float
        0 when ``(u, v)`` is not a force-closure grasp.

    Notes
    -----
    Exact: the square's cell range changes only where its half-side reaches
    a cell boundary; between two such breakpoints its constraints are linear
    in the half-side. A binary search over the breakpoints finds the last
    segment where the square still fits, O(log n) range checks.
    """
    runs = interior_runs(sp)
    thr = Thresholds(sp)
    dx = np.abs(sp.col_arc - u)
    dy = np.abs(sp.row_arc - v)
    br = np.unique(np.concatenate([[0.0], dx[dx < r_max], dy[dy < r_max], [r_max]]))
    # breakpoints that differ by rounding only are one (a sliver of a segment
    # between them would hold no square of its own)
    tol = ROUNDING_ULPS * np.spacing(max(abs(u), abs(v), 1.0))
    keep = np.concatenate([[True], np.diff(br) > tol])
    keep[-1] = True
    br = br[keep]
    if br.shape[0] > 2 and br[-1] - br[-2] <= tol:
        br = np.delete(br, -2)

    def bound(k):
        """Largest half-side that fits with the cell range of segment k, or -1."""
        lo_r, hi_r = br[k], br[k + 1]
        mid = 0.5 * (lo_r + hi_r)
        a, b, c, d = _range_of(sp, u - mid, v - mid, u + mid, v + mid)
        if not _range_valid(sp, runs, a, b, c, d):
            return -1.0
        ll, lo, ur, up, _, ok = range_bounds(
            sp, thr, np.array([a]), np.array([b]), np.array([c]), np.array([d])
        )
        if not ok[0]:
            return -1.0
        # the grasp in the lower-left and in the upper-right corner cell's coordinates
        pu, pv = u - sp.col_arc[a], v - sp.row_arc[c]
        qu, qv = u - sp.col_arc[b], v - sp.row_arc[d]
        A, B, C = lo[0]
        A2, B2, C2 = up[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            cands = [
                pu - ll[0, 0],
                pv - ll[0, 1],
                ur[0, 2] - qu,
                ur[0, 3] - qv,
                (A * pu + B * pv + C) / (A + B) if A + B > 0 else np.inf,
                (A2 * qu + B2 * qv + C2) / -(A2 + B2) if A2 + B2 < 0 else np.inf,
                hi_r,
            ]
        r = float(np.nanmin(cands))
        return r if r > lo_r else -1.0

    nseg = br.shape[0] - 1
    if nseg <= 0 or bound(0) < 0:
        return 0.0
    lo_k, hi_k = 0, nseg - 1
    while lo_k < hi_k:  # last segment whose start still fits
        mid = (lo_k + hi_k + 1) // 2
        if bound(mid) >= 0:
            lo_k = mid
        else:
            hi_k = mid - 1
    return max(bound(lo_k), 0.0)
