"""Two-finger force-closure tests with Coulomb friction.

Two tests that agree (``docs/concepts.md``) and serve as independent checks of each
other:

* :func:`geometric_force_closure` -- Nguyen's test: the segment between the
  contacts lies strictly inside both double-sided friction cones, with the
  contact forces pointing at each other (squeezing) or away from each other
  (stretching);
* :func:`wrench_force_closure` -- the origin lies strictly inside the convex
  hull of the four primitive contact wrenches.

Both take arrays of contacts and are vectorised over the leading axes.
"""

from __future__ import annotations

import numpy as np

from .._checks import real_number
from .._messages import short_repr
from ..errors import ParameterError

__all__ = [
    "SQUEEZE",
    "STRETCH",
    "NONE",
    "friction_half_angle",
    "geometric_force_closure",
    "wrench_force_closure",
]

#: Grasp kinds returned by :func:`geometric_force_closure`.
SQUEEZE, STRETCH, NONE = 1, -1, 0


def friction_half_angle(half_angle_deg: float | None = None, mu: float | None = None) -> float:
    """Friction-cone half-angle in radians from degrees or a coefficient.

    Parameters
    ----------
    half_angle_deg : float, optional
        Half-angle of the friction cone in degrees, in [0, 90).
    mu : float, optional
        Coulomb friction coefficient, ``mu = tan(alpha)``, finite and >= 0.
        Give exactly one of ``half_angle_deg`` and ``mu``; with neither, the
        default is 20 degrees.

    Returns
    -------
    float
        ``alpha`` in radians, in [0, pi / 2).

    Raises
    ------
    icropt.errors.ParameterError
        If both are given, or a value is out of range or not a number.
    """
    if half_angle_deg is not None and mu is not None:
        raise ParameterError("give either half_angle_deg or mu, not both")
    if mu is not None:
        m = real_number("mu", mu)
        if not np.isfinite(m) or m < 0:
            raise ParameterError(f"mu must be finite and >= 0, got {short_repr(mu)}")
        return float(np.arctan(m))
    if half_angle_deg is None:
        half_angle_deg = 20.0
    deg = real_number("half_angle_deg", half_angle_deg)
    if not np.isfinite(deg) or not (0 <= deg < 90):
        raise ParameterError(
            f"half_angle_deg must lie in [0, 90), got {short_repr(half_angle_deg)}"
        )
    return float(np.deg2rad(deg))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def geometric_force_closure(
    p1: np.ndarray, n1: np.ndarray, p2: np.ndarray, n2: np.ndarray, alpha: float
) -> np.ndarray:
    """Classify two-finger grasps with Nguyen's geometric test.

    Parameters
    ----------
    p1, p2 : (..., 2) array_like
        Contact points of the two fingers.
    n1, n2 : (..., 2) array_like
        Unit inward normals at the contacts.
    alpha : float
        Friction-cone half-angle in radians, in [0, pi/2).

    Returns
    -------
    (...) ndarray of int
        :data:`SQUEEZE` (1) where ``d = p2 - p1`` lies strictly inside the cone
        at ``p1`` and ``-d`` strictly inside the cone at ``p2``;
        :data:`STRETCH` (-1) where ``-d`` and ``d`` do; :data:`NONE` (0) where
        the grasp is not force closure.

    Notes
    -----
    O(k) for k grasps. A direction lies strictly inside a cone of half-angle
    ``alpha`` around ``n`` when its angle to ``n`` is below ``alpha``.

    References
    ----------
    .. [1] V.-D. Nguyen, "Constructing force-closure grasps", IJRR 7(3), 1988.
    .. [2] T. Phoka et al., "Planning optimal independent contact regions for
       two-fingered force-closure grasp of a polygon", 2007, Proposition 2.
    """
    p1, n1, p2, n2 = (np.asarray(a, dtype=float) for a in (p1, n1, p2, n2))
    d = p2 - p1
    dn = np.hypot(d[..., 0], d[..., 1])
    c = np.cos(alpha)
    with np.errstate(invalid="ignore", divide="ignore"):
        # cosine of the angle between d and n1, and between -d and n2
        c1 = np.einsum("...k,...k->...", d, n1) / dn
        c2 = -np.einsum("...k,...k->...", d, n2) / dn
    ok = (dn > 0) & (alpha > 0)
    squeeze = ok & (c1 > c) & (c2 > c)
    stretch = ok & (-c1 > c) & (-c2 > c)
    return np.where(squeeze, SQUEEZE, np.where(stretch, STRETCH, NONE)).astype(np.int8)


def wrench_force_closure(
    p1: np.ndarray,
    n1: np.ndarray,
    p2: np.ndarray,
    n2: np.ndarray,
    alpha: float,
    *,
    rtol: float = 1e-12,
) -> np.ndarray:
    """Force closure by the wrench-space test.

    The four primitive wrenches are the two edges of each friction cone,
    ``f = cos(alpha) n +- sin(alpha) t``, with torques about the contacts'
    midpoint, measured in units of the contact distance. The grasp is force
    closure when the origin lies strictly inside their convex hull, that is
    when ``0 = sum_k lambda_k w_k`` with every ``lambda_k > 0``.

    Parameters
    ----------
    p1, p2 : (..., 2) array_like
        Contact points.
    n1, n2 : (..., 2) array_like
        Unit inward normals.
    alpha : float
        Friction-cone half-angle in radians.
    rtol : float, optional
        Barycentric coordinates below ``rtol`` count as zero (marginal grasps
        are not force closure).

    Returns
    -------
    (...) ndarray of bool

    Notes
    -----
    O(k) for k grasps: one 4x4 linear solve each (Cramer's rule on the
    wrench determinants). Independent of :func:`geometric_force_closure`.

    References
    ----------
    .. [1] B. Mishra, J. Schwartz, M. Sharir, "On the existence and synthesis
       of multifinger positive grips", Algorithmica 2(4), 1987.
    """
    p1, n1, p2, n2 = (np.asarray(a, dtype=float) for a in (p1, n1, p2, n2))
    mid = 0.5 * (p1 + p2)
    scale = np.linalg.norm(p2 - p1, axis=-1)
    scale = np.where(scale > 0, scale, 1.0)
    ws = []
    ca, sa = np.cos(alpha), np.sin(alpha)
    for p, n in ((p1, n1), (p2, n2)):
        t = np.stack([n[..., 1], -n[..., 0]], axis=-1)
        for sgn in (1.0, -1.0):
            f = ca * n + sgn * sa * t
            tau = _cross(p - mid, f) / scale
            ws.append(np.concatenate([f, tau[..., None]], axis=-1))
    w = np.stack(ws, axis=-2)  # (..., 4, 3)
    # lambda_k proportional to (-1)^k det(w without row k); all same sign <=> inside
    dets = []
    for k in range(4):
        rows = [m for m in range(4) if m != k]
        dets.append(((-1) ** k) * np.linalg.det(w[..., rows, :]))
    lam = np.stack(dets, axis=-1)
    total = lam.sum(axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        bary = lam / total
    valid = np.abs(total[..., 0]) > rtol
    return valid & np.all(bary > rtol, axis=-1)
