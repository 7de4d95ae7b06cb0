"""The upper bound: witnesses that are surely not force closure, and what they exclude.

A *witness* is a contact triple ``p = (p_1, p_2, p_3)`` (arc lengths, one per
finger) that the liberal test (:func:`~icropt.three_finger._closure.point_force_closure`)
refuses, or that touches a blocked edge: no independent contact region may
contain it. For a cube of regions ``[a_m, a_m + t]`` with its corner ``a`` in a
box ``B = prod [l_m, l_m + w]`` of corners, every such cube contains the *core*
``prod [l_m + w, l_m + t]``; a witness ``p >= l + w`` lies in the core as soon
as ``t >= max_m (p_m - l_m)``. So

    every force-closure cube with its corner in B has  t <= max_m (p_m - l_m),

for every witness ``p >= l + w`` (:func:`box_bound`). The search
(:mod:`icropt.three_finger._search`) refines boxes and finds witnesses until
these bounds, taken over all boxes, meet the certified lower bound.

Witnesses are tried where boxes of contacts fail to certify: at their middle,
on both sides of their sharpest inner vertex, :data:`WITNESS_RTOL` of the
object's size away from it, where thin pockets of grasps that are not force
closure hug vertex triples (the one-sided limits of the edges' normals) and a
plain grid would never land; and first at their lower corner, the least level
of a witness in the box (:func:`~icropt.three_finger._search.anchored`; a
contact there at a vertex is on the edge after it, inside the box).
"""

from __future__ import annotations

import numpy as np

from ._certify import Context, per_ring
from ._closure import CONE_WIDEN, cone_rays, liberal_slots

__all__ = [
    "POCKET_TURN",
    "WITNESS_RTOL",
    "witness_candidates",
    "refuted",
    "box_bound",
    "pool_bound",
]

WITNESS_RTOL = 1e-7
"""Distance (times the object's size) of the one-sided witnesses from their vertex,
at most a quarter of the edges and of the interval on either side."""


POCKET_TURN = 0.25
"""One-sided witnesses are tried only at vertices turning by at least this
fraction of ``alpha``: at the small turns of a smooth outline the pockets are
too thin to matter, and most boxes hold such vertices."""


def witness_candidates(ctx: Context, rings: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Contact triples to test in each box: (k, 27, 3) arc lengths and a (k, 27) mask.

    Per finger: the middle of its interval; :data:`WITNESS_RTOL` before the
    sharpest vertex in ``(lo, hi]`` and after the sharpest in ``[lo, hi)``,
    when it turns by at least :data:`POCKET_TURN` times ``alpha`` (a vertex at
    an end counts on the side inside the interval: the leaves split at a sharp
    vertex end there); every combination of the three fingers' points. (The
    search tries each box's lower corner ``lo`` first, on its own.)
    """
    k = lo.shape[0]
    pts = np.empty((k, 3, 3))
    have = np.zeros((k, 3, 3), dtype=bool)
    pts[:, :, 0] = 0.5 * (lo + hi)
    have[:, :, 0] = True
    eps0 = WITNESS_RTOL * ctx.scale
    for m in range(3):
        for sel, b in per_ring(ctx, rings[:, m]):
            u0, u1 = lo[sel, m], hi[sel, m]
            e0, e1 = b.edges(u0, u1)
            # a vertex at (or within eps0 of) an end counts on the side inside the
            # interval: leaves split at a sharp vertex end there, and the pockets
            # hug the vertex from one side
            top = np.minimum(e1 + 1, b.turn.shape[0] - 1)
            e1b = np.where(b.arc[top] - u1 <= eps0, top, e1)
            e0a = np.where(u0 - b.arc[e0] <= eps0, np.maximum(e0 - 1, 0), e0)
            for slot, (f0, f1, side) in enumerate(((e0, e1b, -1.0), (e0a, e1, 1.0)), start=1):
                kv, turn = b.sharpest_vertex(f0, f1)
                inner = (f1 > f0) & (turn >= POCKET_TURN * ctx.alpha)
                v = np.clip(b.arc[kv], u0, u1)
                room = np.minimum.reduce(
                    [
                        0.25 * (u1 - u0),
                        0.25 * (b.arc[np.minimum(kv + 1, b.arc.shape[0] - 1)] - b.arc[kv]),
                        0.25 * (b.arc[kv] - b.arc[np.maximum(kv - 1, 0)]),
                    ]
                )
                eps = np.minimum(eps0, room)
                pts[sel, m, slot] = np.clip(v + side * eps, u0, u1)
                have[sel, m, slot] = inner & (eps > 0)
    i, j, q = np.meshgrid(np.arange(3), np.arange(3), np.arange(3), indexing="ij")
    i, j, q = i.ravel(), j.ravel(), q.ravel()
    u = np.stack([pts[:, 0, i], pts[:, 1, j], pts[:, 2, q]], axis=-1)
    mask = have[:, 0, i] & have[:, 1, j] & have[:, 2, q]
    return u, mask


def refuted(ctx: Context, rings: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Whether each contact triple is surely not an allowed force-closure grasp.

    Parameters
    ----------
    ctx : Context
    rings : (q, 3) ndarray of int
    u : (q, 3) ndarray
        Arc lengths of the three contacts, any copy (taken modulo the ring's
        length); a contact exactly at a vertex is taken on the edge after it.

    Returns
    -------
    (q,) ndarray of bool
        True where the liberal test refuses the grasp, or a contact lies on a
        blocked edge (no finger may touch it).
    """
    q = u.shape[0]
    gx = np.empty((6, q))
    gy = np.empty((6, q))
    tau = np.empty((6, q))
    blocked = np.zeros(q, dtype=bool)
    for m in range(3):
        for sel, b in per_ring(ctx, rings[:, m]):
            # the contact itself, whichever copy of the ring the arc length names
            um = np.mod(u[sel, m], b.length)
            e = b.first_edge(um)
            pts = b.points(um, e)
            rays = cone_rays(b.normals[e], ctx.alpha + CONE_WIDEN)  # (k, 2, 2)
            for s in range(2):
                x, y = rays[:, s, 0], rays[:, s, 1]
                gx[2 * m + s, sel] = x
                gy[2 * m + s, sel] = y
                tau[2 * m + s, sel] = pts[:, 0] * y - pts[:, 1] * x
            blocked[sel] |= b.any_blocked(e, e)
    return blocked | ~liberal_slots(gx, gy, tau)


def box_bound(low: np.ndarray, width: np.ndarray, witness: np.ndarray) -> np.ndarray:
    """The bound ``max_m (p_m - l_m)`` of witnesses on boxes of corners (inf where none applies).

    Parameters
    ----------
    low : (k, 3) ndarray
        The boxes' lower corners ``l``.
    width : (k,) ndarray
        Their widths ``w``.
    witness : (k, 3) ndarray
        One witness per box (NaN: none), in the same unrolled coordinates.

    Returns
    -------
    (k,) ndarray
        ``max_m (p_m - l_m)`` where ``p >= l + w``, else inf.
    """
    d = witness - low
    ok = np.all(d >= width[:, None], axis=1)
    return np.where(ok, np.max(d, axis=1), np.inf)


#: Box-witness pairs :func:`pool_bound` forms at once.
POOL_CHUNK = 1 << 22


def pool_bound(low: np.ndarray, width: np.ndarray, lengths: np.ndarray,
               witnesses: np.ndarray) -> np.ndarray:  # fmt: skip
    """The best bound a set of witnesses gives each box of corners, periodically.

    Each contact of a witness is taken at its copy (modulo its ring's length)
    at or after the box's top corner ``l + w``: the regions of a cube contain
    a contact whichever copy of it they run along.

    Parameters
    ----------
    low : (k, 3) ndarray
    width : (k,) ndarray
    lengths : (3,) ndarray
        The fingers' ring lengths.
    witnesses : (q, 3) ndarray

    Returns
    -------
    (k,) ndarray
        ``min over witnesses of max_m (p_m - l_m)``, inf without witnesses.

    Notes
    -----
    O(k q), in chunks of :data:`POOL_CHUNK` pairs.
    """
    k, q = low.shape[0], witnesses.shape[0]
    out = np.full(k, np.inf)
    if q == 0 or k == 0:
        return out
    top = low + width[:, None]
    step = max(1, POOL_CHUNK // q)
    for i in range(0, k, step):
        # finger by finger on contiguous (boxes, witnesses) planes
        worst = None
        for m in range(3):
            d = np.mod(witnesses[None, :, m] - top[i : i + step, m, None], lengths[m])
            worst = d if worst is None else np.maximum(worst, d, out=worst)
        out[i : i + step] = np.min(worst, axis=1) + width[i : i + step]
    return out
