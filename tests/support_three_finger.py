"""Independent checks of three-finger results: force closure by linear programming.

Nothing here uses icropt's three-finger code: the wrenches are built from the
contacts and normals given, and their positive span is decided by scipy's
HiGHS (a strictly positive combination summing to zero, and rank 3).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog

#: Rank tolerance of the wrench matrix (singular values relative to the largest).
RANK_RTOL = 1e-9


def wrenches(points, normals, alpha: float) -> np.ndarray:
    """The six primitive wrenches ``(f, c x f)`` of three contacts: (6, 3)."""
    out = []
    for c, n in zip(np.asarray(points, float), np.asarray(normals, float), strict=True):
        for s in (1.0, -1.0):
            a = s * alpha
            f = np.array([np.cos(a) * n[0] - np.sin(a) * n[1], np.sin(a) * n[0] + np.cos(a) * n[1]])
            out.append([f[0], f[1], c[0] * f[1] - c[1] * f[0]])
    return np.array(out)


def lp_force_closure(points, normals, alpha: float) -> bool:
    """Whether the six wrenches positively span R^3 (LP: k >= 1 with sum k w = 0, rank 3).

    Torques are taken about the contacts' centroid, in units of their spread,
    so the program is well scaled wherever the object lies.
    """
    p = np.asarray(points, dtype=float)
    centre = p.mean(axis=0)
    size = max(float(np.max(np.hypot(*(p - centre).T))), 1e-300)
    w = wrenches((p - centre) / size, normals, alpha)
    sv = np.linalg.svd(w, compute_uv=False)
    if sv[-1] <= RANK_RTOL * sv[0]:
        return False
    res = linprog(np.zeros(6), A_eq=w.T, b_eq=np.zeros(3), bounds=[(1, None)] * 6, method="highs")
    return res.status == 0
