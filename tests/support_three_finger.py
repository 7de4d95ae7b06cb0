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


#: Tolerance of the plane test (relative to the wrenches' sizes): a grasp within
#: it of a supporting plane is *not* force closure, so regions must hold with a margin.
PLANE_RTOL = 1e-10


def plane_force_closure(points, normals, alpha: float, rtol: float = PLANE_RTOL) -> np.ndarray:
    """Vectorised positive-span test: no plane through two wrenches has all six on one side.

    A pointed cone of six vectors that is not R^3 has a facet spanned by two
    of them (and a rank-2 set lies in such a plane), so the wrenches
    positively span R^3 exactly when, for every pair with a nonzero cross
    product, the six dot products with it take both signs, beyond ``rtol``.

    Parameters
    ----------
    points, normals : (k, 3, 2) array_like
    alpha : float

    Returns
    -------
    (k,) ndarray of bool
    """
    p = np.asarray(points, dtype=float)
    nr = np.asarray(normals, dtype=float)
    centre = p.mean(axis=1, keepdims=True)
    size = np.maximum(np.max(np.hypot(*(p - centre).transpose(2, 0, 1)), axis=1), 1e-300)
    q = (p - centre) / size[:, None, None]
    ws = []
    for m in range(3):
        for s in (1.0, -1.0):
            a = s * alpha
            f = np.stack(
                [
                    np.cos(a) * nr[:, m, 0] - np.sin(a) * nr[:, m, 1],
                    np.sin(a) * nr[:, m, 0] + np.cos(a) * nr[:, m, 1],
                ],
                axis=-1,
            )
            tau = q[:, m, 0] * f[:, 1] - q[:, m, 1] * f[:, 0]
            ws.append(np.concatenate([f, tau[:, None]], axis=1))
    w = np.stack(ws, axis=1)  # (k, 6, 3)
    wn = np.linalg.norm(w, axis=2)
    fc = np.ones(p.shape[0], dtype=bool)
    any_plane = np.zeros(p.shape[0], dtype=bool)
    for i in range(6):
        for j in range(i + 1, 6):
            n = np.cross(w[:, i], w[:, j])
            nn = np.linalg.norm(n, axis=1)
            live = nn > 1e-12 * wn[:, i] * wn[:, j]
            others = [m for m in range(6) if m not in (i, j)]
            d = np.einsum("kd,kld->kl", n, w[:, others])  # the pair itself lies on the plane
            tol = rtol * nn[:, None] * wn[:, others]
            pos = np.any(d > tol, axis=1)
            neg = np.any(d < -tol, axis=1)
            fc &= ~live | (pos & neg)
            any_plane |= live
    return fc & any_plane


def region_contacts(region, geometry, n: int = 5):
    """Sampled contacts of a region and their normals, from the input geometry alone."""
    from support_gripper import path_contacts

    return path_contacts(region, geometry, n)


def triples(res, n: int = 5, cap: int = 30000, seed: int = 0):
    """Contact triples (points, normals: (k, 3, 2)) of a three-finger result's regions.

    Every combination of the regions' sampled contacts (ends, inner vertices
    with both normals, ``n`` points inside every segment), a seeded random
    ``cap`` of them when there are more.
    """
    samples = [region_contacts(r, res.geometry, n) for r in res.regions]
    sizes = [len(s[0]) for s in samples]
    idx = np.stack(np.meshgrid(*[np.arange(s) for s in sizes], indexing="ij"), -1).reshape(-1, 3)
    if idx.shape[0] > cap:
        rng = np.random.default_rng(seed)
        idx = idx[rng.choice(idx.shape[0], cap, replace=False)]
    pts = np.stack([samples[m][0][idx[:, m]] for m in range(3)], axis=1)
    nrm = np.stack([samples[m][1][idx[:, m]] for m in range(3)], axis=1)
    return pts, nrm
