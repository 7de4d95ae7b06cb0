"""The vectorised three-contact force-closure test, by positive dependences of the forces.

Three frictional point contacts in the plane push with six *primitive* forces,
the two edge rays of each friction cone, ``g_k`` (unit vectors), each with its
torque ``tau_k = c_k x g_k`` about the origin. The grasp is force closure when
the six wrenches ``(g_k, tau_k)`` positively span R^3: no ``y = (y_f, y_t) != 0``
has ``y . w_k <= 0`` for every k. Split by the sign of ``y_t``:

* ``y_t = 0``: the forces must positively span the plane;
* ``y_t = 1``: the half-planes ``y_f . g_k <= -tau_k`` must have no common point;
* ``y_t = -1``: the half-planes ``y_f . g_k <= tau_k`` must have no common point.

By Farkas' lemma a system ``y_f . g_k <= b_k`` is empty exactly when some
``lambda >= 0`` has ``sum lambda_k g_k = 0`` and ``sum lambda_k b_k < 0``; the
extreme such ``lambda`` are supported on three of the forces (Caratheodory in
the plane; an antiparallel pair is the limit with one weight 0), where they are,
up to sign, the cross products ``(g_j x g_k, g_k x g_i, g_i x g_j)``. So, with
the forces positively spanning the plane,

    force closure  <=>  some triple has sum lambda_k tau_k > 0 and some triple < 0

(the equilibrium forces of a triple produce a pure torque of either sign). This
module evaluates that over the C(6, 3) = 20 triples at once, for any number of
grasps.

The same test decides a *box* of contacts (:mod:`icropt.three_finger._certify`):
when every torque ``tau_k`` only lies in an interval ``[lo_k, hi_k]`` (the contact
moves along a stretch of boundary), a triple with ``sum lambda_k lo_k > 0`` and
one with ``sum lambda_k hi_k < 0`` prove force closure for every point of the box.

Two decisions, each safe on one side under rounding:

* :func:`certified` (strict): says "force closure" only with every weight at
  least :data:`LAMBDA_ATOL` and the torque sums beyond their rounding error,
  the forces supplied already shrunk inside the true cones;
* :func:`liberal_force_closure`: says "not force closure" only when no triple
  could be a dependence even with weights down to ``-LAMBDA_LIBERAL_ATOL`` and
  torque sums within :data:`SUM_RTOL` of zero; the forces supplied are widened
  by :data:`CONE_WIDEN`. A grasp it refuses is not force closure (the witnesses
  of the upper bound, :mod:`icropt.three_finger._bound`).
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

__all__ = [
    "TRIPLES",
    "CONE_SHRINK",
    "CONE_WIDEN",
    "LAMBDA_ATOL",
    "LAMBDA_LIBERAL_ATOL",
    "SUM_RTOL",
    "dependences",
    "torque_sums",
    "certified",
    "certified_slots",
    "liberal_force_closure",
    "liberal_slots",
    "cone_rays",
    "point_force_closure",
]

#: The 20 triples of the six primitive forces (finger ``k // 2``, ray ``k % 2``).
TRIPLES = np.array(list(combinations(range(6), 3)), dtype=np.intp)
_PAIRS = list(combinations(range(6), 2))
_PAIR_INDEX = {p: i for i, p in enumerate(_PAIRS)}
_PI = np.array([p[0] for p in _PAIRS], dtype=np.intp)
_PJ = np.array([p[1] for p in _PAIRS], dtype=np.intp)
# lambda_i = C[j, k], lambda_j = -C[i, k], lambda_k = C[i, j] for triple (i, j, k)
_LAM_IDX = np.array(
    [[_PAIR_INDEX[(j, k)], _PAIR_INDEX[(i, k)], _PAIR_INDEX[(i, j)]] for i, j, k in TRIPLES],
    dtype=np.intp,
)
_LAM_SIGN = np.array([1.0, -1.0, 1.0])
#: The three slots of each triple, as three index columns.
_TRIPLE_COLS = (TRIPLES[:, 0], TRIPLES[:, 1], TRIPLES[:, 2])

CONE_SHRINK = 1e-9
"""Angle (radians) by which the certifier turns each cone ray inwards, times
``1 + k`` for the six rays ``k = 0..5``: distinct, so that rays that are exactly
antiparallel in the geometry (parallel edges) are not so in the test, and the
weights of their dependence stay far above rounding."""

CONE_WIDEN = 1e-9
"""Angle (radians) by which the liberal test turns each cone ray outwards."""

LAMBDA_ATOL = 1e-14
"""Least weight (a cross product of unit vectors) the strict test accepts; the
weights of rays :data:`CONE_SHRINK` apart are about 1e-9, rounding 1e-16."""

LAMBDA_LIBERAL_ATOL = 1e-13
"""Most negative weight the liberal test still takes for a dependence; a triple
whose weights all lie within it is skipped (three rays on one line: no
dependence at all, as for two fingers on parallel edges, whose rays coincide)."""

SUM_RTOL = 1e-12
"""Relative rounding allowance of a torque sum ``sum lambda_k t_k`` (of
``sum |lambda_k| |t_k|``), far above the few ulps it can be off."""


def dependences(g: np.ndarray) -> np.ndarray:
    """The weights of the 20 triples of six forces, with signs chosen so that they sum to 0.

    Parameters
    ----------
    g : (..., 6, 2) ndarray
        The forces.

    Returns
    -------
    (..., 20, 3) ndarray
        For triple ``(i, j, k)`` of :data:`TRIPLES`: ``(g_j x g_k, g_k x g_i,
        g_i x g_j)``, so that ``sum lambda g = 0`` identically. The triple is a
        positive dependence when the three share a sign.
    """
    cr = g[..., _PI, 0] * g[..., _PJ, 1] - g[..., _PI, 1] * g[..., _PJ, 0]
    return cr[..., _LAM_IDX] * _LAM_SIGN


def _weights(gx: np.ndarray, gy: np.ndarray):
    """The three weights of every triple, slot-major: three (20, k) arrays from (6, k) forces
    (the same numbers as :func:`dependences`)."""
    cr = gx[_PI] * gy[_PJ] - gy[_PI] * gx[_PJ]
    return cr[_LAM_IDX[:, 0]], -cr[_LAM_IDX[:, 1]], cr[_LAM_IDX[:, 2]]


def torque_sums(gx: np.ndarray, gy: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Each triple's least and largest equilibrium torque over a box, and their allowances.

    Parameters
    ----------
    gx, gy : (6, k) ndarray
        The six unit forces of each box (slot-major), already shrunk inside
        the true cones.
    lo, hi : (6, k) ndarray
        Bounds of each force's torque, margin included.

    Returns
    -------
    s_lo, s_hi : (20, k) ndarray
        ``sum lambda_k lo_k`` and ``sum lambda_k hi_k`` with each triple's weights
        made non-negative (all 0 where the triple is no positive dependence
        with every weight beyond :data:`LAMBDA_ATOL`).
    e_lo, e_hi : (20, k) ndarray
        Their rounding allowances, :data:`SUM_RTOL` times ``sum lambda_k |t_k|``.

    Notes
    -----
    A triple certifies a positive torque over the box where ``s_lo > e_lo`` and
    a negative one where ``s_hi < -e_hi`` (both fail where the weights are 0).
    The certifier and the re-check both use this one function, so they decide
    alike to the last bit.
    """
    a, b, c = _weights(gx, gy)
    pos = (a > LAMBDA_ATOL) & (b > LAMBDA_ATOL) & (c > LAMBDA_ATOL)
    neg = (a < -LAMBDA_ATOL) & (b < -LAMBDA_ATOL) & (c < -LAMBDA_ATOL)
    sign = pos.astype(float) - neg
    a, b, c = a * sign, b * sign, c * sign
    t0, t1, t2 = _TRIPLE_COLS
    l0, l1, l2 = lo[t0], lo[t1], lo[t2]
    h0, h1, h2 = hi[t0], hi[t1], hi[t2]
    s_lo = a * l0 + b * l1 + c * l2
    s_hi = a * h0 + b * h1 + c * h2
    e_lo = SUM_RTOL * (a * np.abs(l0) + b * np.abs(l1) + c * np.abs(l2))
    e_hi = SUM_RTOL * (a * np.abs(h0) + b * np.abs(h1) + c * np.abs(h2))
    return s_lo, s_hi, e_lo, e_hi


def certified_slots(gx: np.ndarray, gy: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                    triples: bool = True):  # fmt: skip
    """:func:`certified` on slot-major arrays (``(6, k)`` each): ``ok, up, down``.

    With ``triples=False`` the certifying triples are not looked up and
    ``up``, ``down`` are None (the search needs only ``ok``).
    """
    s_lo, s_hi, e_lo, e_hi = torque_sums(gx, gy, lo, hi)
    up_ok = s_lo > e_lo
    down_ok = s_hi < -e_hi
    has_up = up_ok.any(axis=0)
    has_down = down_ok.any(axis=0)
    ok = has_up & has_down
    if not triples:
        return ok, None, None
    up = np.where(has_up, np.argmax(np.where(up_ok, s_lo, -np.inf), axis=0), -1)
    down = np.where(has_down, np.argmin(np.where(down_ok, s_hi, np.inf), axis=0), -1)
    return ok, up, down


def certified(
    g: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Whether every grasp with torques in ``[lo, hi]`` is force closure (strict).

    Parameters
    ----------
    g : (k, 6, 2) ndarray
        Unit forces, already shrunk inside the true cones.
    lo, hi : (k, 6) ndarray
        Lower and upper bounds of each force's torque over the box, already
        widened by their rounding margin.

    Returns
    -------
    ok : (k,) ndarray of bool
    up, down : (k,) ndarray of int
        The triples (indices into :data:`TRIPLES`) whose equilibrium gives a
        positive (``up``) and a negative (``down``) torque over the whole box;
        -1 where there is none.

    Notes
    -----
    O(k): 15 cross products and 20 triples per box (:func:`torque_sums`).
    """
    g = np.asarray(g, dtype=float)
    return certified_slots(g[..., 0].T, g[..., 1].T, np.asarray(lo).T, np.asarray(hi).T)


def liberal_slots(gx: np.ndarray, gy: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """:func:`liberal_force_closure` on slot-major arrays (``(6, k)`` each)."""
    a, b, c = _weights(gx, gy)
    atol = LAMBDA_LIBERAL_ATOL
    live = (np.abs(a) > atol) | (np.abs(b) > atol) | (np.abs(c) > atol)
    pos = live & (a >= -atol) & (b >= -atol) & (c >= -atol)
    neg = live & (a <= atol) & (b <= atol) & (c <= atol)
    t0, t1, t2 = _TRIPLE_COLS
    s = a * tau[t0] + b * tau[t1] + c * tau[t2]
    # |lambda| <= 1 (cross products of unit vectors): a bound on sum |lambda| |t|
    err = (3.0 * SUM_RTOL) * np.max(np.abs(tau), axis=0) + 1e-300
    hi_ok = s >= -err
    lo_ok = s <= err
    up = (pos & hi_ok) | (neg & lo_ok)
    down = (pos & lo_ok) | (neg & hi_ok)
    return up.any(axis=0) & down.any(axis=0)


def liberal_force_closure(g: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Whether grasps may be force closure; False only when they surely are not.

    Parameters
    ----------
    g : (k, 6, 2) ndarray
        Unit forces, already widened outside the true cones.
    tau : (k, 6) ndarray
        Their torques.

    Returns
    -------
    (k,) ndarray of bool
        False only where no triple can be a dependence with a torque of either
        sign, allowing weights down to ``-LAMBDA_LIBERAL_ATOL`` and sums within
        their rounding allowance (a force closure grasp, whose exact triples
        exist, is never refused; a triple of rays on one line, whose weights
        are all zero, is no dependence).
    """
    g = np.asarray(g, dtype=float)
    return liberal_slots(g[..., 0].T, g[..., 1].T, np.asarray(tau).T)


def cone_rays(normals: np.ndarray, half_angle: np.ndarray | float) -> np.ndarray:
    """The two edge rays of friction cones around unit inward normals.

    Parameters
    ----------
    normals : (..., 2) ndarray
    half_angle : float or (...) ndarray
        Per cone, in radians.

    Returns
    -------
    (..., 2, 2) ndarray
        Ray ``+`` (the normal turned counter-clockwise) then ray ``-``.
    """
    c, s = np.cos(half_angle), np.sin(half_angle)
    c = np.asarray(c)[..., None]
    s = np.asarray(s)[..., None]
    nx, ny = normals[..., 0:1], normals[..., 1:2]
    plus = np.concatenate([c * nx - s * ny, s * nx + c * ny], axis=-1)
    minus = np.concatenate([c * nx + s * ny, -s * nx + c * ny], axis=-1)
    return np.stack([plus, minus], axis=-2)


def point_force_closure(points: np.ndarray, normals: np.ndarray, alpha: float) -> np.ndarray:
    """Liberal force closure of contact triples (the witness test of the upper bound).

    Parameters
    ----------
    points : (k, 3, 2) ndarray
        The three contacts of each grasp (local coordinates).
    normals : (k, 3, 2) ndarray
        Their unit inward normals.
    alpha : float
        Friction-cone half-angle (radians).

    Returns
    -------
    (k,) ndarray of bool
        False only where the grasp is surely not force closure: the cones are
        widened by :data:`CONE_WIDEN` and the decision leans to "force closure"
        within rounding (:func:`liberal_force_closure`).
    """
    points = np.asarray(points, dtype=float)
    rays = cone_rays(np.asarray(normals, dtype=float), alpha + CONE_WIDEN)  # (k, 3, 2, 2)
    g = rays.reshape(-1, 6, 2)
    gx, gy = g[..., 0].T, g[..., 1].T
    p = np.repeat(points, 2, axis=1)
    tau = p[..., 0].T * gy - p[..., 1].T * gx
    return liberal_slots(gx, gy, tau)
