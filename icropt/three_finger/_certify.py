"""Box certification: every contact triple of three boundary intervals is force closure.

A *box* is three arc-length intervals ``[lo_m, hi_m]``, one per finger, each on
its finger's ring (:mod:`icropt.three_finger._boundary` for what an interval
touches). It is certified by the *decoupled corner-wrench test*, in the form of
:mod:`icropt.three_finger._closure`:

1. Finger m's interval runs along edges whose directions span an angle
   ``delta_m``; every one of their friction cones contains the common cone of
   half-angle ``alpha - delta_m / 2`` (their intersection). Its two edge rays
   ``g``, each turned inwards by a tiny distinct angle (:data:`CONE_SHRINK`), are
   forces finger m can exert anywhere in its interval.
2. For a fixed force ``g`` the torque ``c x g`` of a contact ``c`` moving along
   the interval is bounded by ``[lo, hi]``: exactly by its ends on one edge; over
   several edges from the ends and the range of ``e x g`` over the edges'
   directions ``e`` (the path stays in the parallelogram of those directions
   spanned from both ends), widened by a rounding margin.
3. Some triple of the six forces in equilibrium gives a positive torque for
   every choice of torques in the intervals and some triple a negative one
   (:func:`~icropt.three_finger._closure.certified`). With the six wrenches
   then positively spanning R^3 at every point of the box, every grasp of the
   box is force closure, in exact arithmetic, for the cones of half-angle
   ``alpha``: smaller cones prove it for larger ones.

The test is only sufficient (the two rays of a finger are decoupled, and the
common cone is smaller than each edge's), but it becomes exact as the box
shrinks inside the open force-closure set, away from sharp vertices: a box is
split in two, at its sharpest inner vertex when its edges turn by more than a
fraction of the cone (:data:`SPLIT_SPREAD`), else at the middle of its longest
interval. :func:`certify_box` splits until every leaf is certified, and records
the splits so that :func:`replay` can check the certificate again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import GraspObject
from ._boundary import Boundary, boundaries
from ._closure import CONE_SHRINK, TRIPLES, certified_slots, torque_sums

__all__ = [
    "TORQUE_RTOL",
    "SPLIT_SPREAD",
    "Context",
    "context",
    "per_ring",
    "stretch_forces",
    "forces",
    "leaf_test",
    "split_rule",
    "BoxCertificate",
    "certify_box",
    "replay",
]

TORQUE_RTOL = 1e-12
"""Rounding margin of a torque bound, relative to the object's extent (its size
plus its largest local coordinate); the bounds are exact to a few ulps of it."""

SPLIT_SPREAD = 0.5
"""A box is split at its sharpest inner vertex when one of its intervals runs
along edges whose directions span more than this fraction of ``alpha`` and a
single vertex makes at least half of that turn."""

#: Below this width of the range of ``e x g`` the two-sided torque bound is
#: replaced by the one-sided one (its formula divides by the width).
_NARROW = 1e-3


@dataclass(frozen=True, eq=False)
class Context:
    """What the box tests need of an object.

    Attributes
    ----------
    obj : GraspObject
        The object in the solver's local coordinates (rings may be restricted).
    bounds : tuple of Boundary
        One per ring.
    alpha : float
        Friction-cone half-angle, radians.
    margin : float
        Rounding margin of every torque bound (:data:`TORQUE_RTOL` times the
        object's extent, plus four ulps of its largest input coordinate so that
        the reported points, rounded to input coordinates, keep it).
    """

    obj: GraspObject
    bounds: tuple[Boundary, ...]
    alpha: float
    margin: float

    @property
    def scale(self) -> float:
        """The object's size."""
        return float(self.obj.scale)


def context(obj: GraspObject, alpha: float) -> Context:
    """The :class:`Context` of an object at friction half-angle ``alpha``."""
    extent = max(float(np.max(np.abs(r.vertices))) for r in obj.rings) + float(obj.scale)
    far = float(np.max(np.abs(obj.origin))) + float(obj.scale)
    margin = TORQUE_RTOL * extent + 4.0 * float(np.spacing(far))
    return Context(obj=obj, bounds=boundaries(obj), alpha=float(alpha), margin=margin)


def per_ring(ctx: Context, rings: np.ndarray):
    """For each ring in a column of ring numbers: the rows on it (an index array,
    or every row as ``slice(None)`` when all are on one ring) and its Boundary."""
    r0 = int(rings[0]) if rings.shape[0] else 0
    if rings.shape[0] == 0 or np.all(rings == r0):
        yield slice(None), ctx.bounds[r0]
        return
    for r in np.unique(rings):
        yield np.flatnonzero(rings == r), ctx.bounds[int(r)]


def _contains(lo: np.ndarray, hi: np.ndarray, x: float) -> np.ndarray:
    """Whether ``[lo, hi]`` contains ``x + 2 pi k`` for some integer k."""
    two_pi = 2.0 * np.pi
    return np.ceil((lo - x) / two_pi) <= np.floor((hi - x) / two_pi)


def _sin_range(lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a, b = np.sin(lo), np.sin(hi)
    smax = np.where(_contains(lo, hi, 0.5 * np.pi), 1.0, np.maximum(a, b))
    smin = np.where(_contains(lo, hi, -0.5 * np.pi), -1.0, np.minimum(a, b))
    return smin, smax


def _torque_bounds(t0, t1, length, fmin, fmax):
    """Bounds of ``c x g`` along a path from torque ``t0`` to ``t1`` whose steps give
    ``d(c x g)/ds`` in ``[fmin, fmax]`` (the parallelogram bound)."""
    mixed = (fmin < 0) & (fmax > 0)
    width = fmax - fmin
    wide = mixed & (width >= _NARROW)
    safe = np.where(wide, width, 1.0)
    lo_x = (fmax * t0 - fmin * (t1 - length * fmax)) / safe
    hi_x = (fmax * (t1 - length * fmin) - fmin * t0) / safe
    lo = np.where(fmin >= 0, t0, np.where(fmax <= 0, t1, t0 + length * fmin))
    hi = np.where(fmax <= 0, t0, np.where(fmin >= 0, t1, t0 + length * fmax))
    lo = np.where(wide, np.maximum(lo_x, lo), lo)
    hi = np.where(wide, np.minimum(hi_x, hi), hi)
    # a path along one edge (fmin == fmax) is exact at its ends
    return np.minimum(lo, np.minimum(t0, t1)), np.maximum(hi, np.maximum(t0, t1))


def stretch_forces(ctx: Context, ring: int, u0: np.ndarray, u1: np.ndarray, finger: int):
    """Forces and torque bounds of one finger over intervals ``[u0, u1]`` of one ring.

    Parameters
    ----------
    ctx : Context
    ring : int
    u0, u1 : (k,) ndarray
        Unrolled arc lengths, ``u0 < u1``.
    finger : int
        0, 1 or 2: which of the six ray slots (and inward turns) to use.

    Returns
    -------
    gx, gy : (2, k) ndarray
        The common cone's two rays (``+`` then ``-``), each turned inwards by
        its slot's angle.
    lo, hi : (2, k) ndarray
        Bounds of each ray's torque over the interval, margin included.
    ok : (k,) ndarray of bool
        False where the common cone is empty, an edge is blocked, the
        interval is empty or it leaves the unrolled ring ``[0, COPIES L]``.
    """
    b = ctx.bounds[ring]
    e0, e1 = b.edges(u0, u1)
    pmin, pmax = b.phi_range(e0, e1)
    eta = CONE_SHRINK * np.array([[1.0 + 2 * finger], [-(2.0 + 2 * finger)]])
    # the common cone's ray + is bounded by the least edge direction, ray - by the largest
    base = np.stack([pmin + ctx.alpha, pmax - ctx.alpha]) + 0.5 * np.pi
    gam = base - eta
    # an interval outside the unrolled copies would run along an edge's
    # extension beyond the ring's first or last vertex: never certified
    inside = (u0 >= 0.0) & (u1 <= b.arc[-1])
    ok = (gam[1] < gam[0]) & ~b.any_blocked(e0, e1) & (u1 > u0) & inside
    p0 = b.points(u0, e0)
    p1 = b.points(u1, e1)
    gx, gy = np.cos(gam), np.sin(gam)
    t0 = p0[:, 0] * gy - p0[:, 1] * gx
    t1 = p1[:, 0] * gy - p1[:, 1] * gx
    fmin, fmax = _sin_range(gam - pmax, gam - pmin)
    lo, hi = _torque_bounds(t0, t1, u1 - u0, fmin, fmax)
    return gx, gy, lo - ctx.margin, hi + ctx.margin, ok


def forces(ctx: Context, rings: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """The six forces and torque bounds of boxes, slot-major.

    Returns
    -------
    gx, gy, tlo, thi : (6, k) ndarray
        Slot ``2 m + s``: finger m's ray s (:func:`stretch_forces`).
    ok : (k,) ndarray of bool
    """
    k = lo.shape[0]
    gx = np.empty((6, k))
    gy = np.empty((6, k))
    tlo = np.empty((6, k))
    thi = np.empty((6, k))
    ok = np.ones(k, dtype=bool)
    for m in range(3):
        for sel, b in per_ring(ctx, rings[:, m]):
            x, y, l_, h_, okm = stretch_forces(ctx, b.ring.index, lo[sel, m], hi[sel, m], m)
            s = slice(2 * m, 2 * m + 2)
            if isinstance(sel, slice):
                gx[s], gy[s], tlo[s], thi[s] = x, y, l_, h_
                ok &= okm
            else:
                gx[s, sel], gy[s, sel], tlo[s, sel], thi[s, sel] = x, y, l_, h_
                ok[sel] &= okm
    return gx, gy, tlo, thi, ok


def leaf_test(ctx: Context, rings: np.ndarray, lo: np.ndarray, hi: np.ndarray,
              triples: bool = True):  # fmt: skip
    """Certify boxes: every contact triple in each is force closure.

    Parameters
    ----------
    ctx : Context
    rings : (k, 3) ndarray of int
        Each finger's ring, per box.
    lo, hi : (k, 3) ndarray
        The boxes' intervals (unrolled arc lengths, ``lo < hi``).
    triples : bool
        Whether to look up the certifying triples (the search needs only ``ok``).

    Returns
    -------
    ok : (k,) ndarray of bool
        Certified.
    up, down : (k,) ndarray of int
        The certifying triples (:func:`icropt.three_finger._closure.certified`),
        -1 where not certified; -1 everywhere with ``triples=False``.

    Notes
    -----
    O(k) numpy work, a few hundred operations per box.
    """
    k = lo.shape[0]
    if k == 0:
        z = np.zeros(0, dtype=np.intp)
        return np.zeros(0, dtype=bool), z, z
    gx, gy, tlo, thi, ok = forces(ctx, rings, lo, hi)
    cert, up, down = certified_slots(gx, gy, tlo, thi, triples=triples)
    ok &= cert
    if not triples:
        none = np.full(k, -1, dtype=np.intp)
        return ok, none, none
    return ok, np.where(ok, up, -1), np.where(ok, down, -1)


def _triples_hold(ctx, rings, lo, hi, up, down) -> np.ndarray:
    """Whether the recorded triples ``up``/``down`` certify each box (the re-check)."""
    gx, gy, tlo, thi, ok = forces(ctx, rings, lo, hi)
    s_lo, s_hi, e_lo, e_hi = torque_sums(gx, gy, tlo, thi)
    cols = np.arange(lo.shape[0])
    n_t = len(TRIPLES)
    res = ok & (up >= 0) & (down >= 0) & (up < n_t) & (down < n_t)
    u = np.clip(up, 0, n_t - 1)
    d = np.clip(down, 0, n_t - 1)
    res &= s_lo[u, cols] > e_lo[u, cols]
    res &= s_hi[d, cols] < -e_hi[d, cols]
    return res


def split_rule(ctx: Context, rings: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Where to split each box: ``(axis, at)``, ``lo[axis] < at < hi[axis]``.

    At the sharpest inner vertex of an interval whose edges turn by more than
    ``SPLIT_SPREAD * alpha`` with one vertex making at least half the turn (the
    sharpest such over the axes); otherwise at the middle of the longest
    interval.
    """
    k = lo.shape[0]
    length = hi - lo
    turn = np.zeros((k, 3))
    vert = np.zeros((k, 3))
    for m in range(3):
        for sel, b in per_ring(ctx, rings[:, m]):
            e0, e1 = b.edges(lo[sel, m], hi[sel, m])
            pmin, pmax = b.phi_range(e0, e1)
            kv, tv = b.sharpest_vertex(e0, e1)
            spread = pmax - pmin
            sharp = (spread > SPLIT_SPREAD * ctx.alpha) & (tv >= 0.5 * spread) & (e1 > e0)
            turn[sel, m] = np.where(sharp, tv, 0.0)
            vert[sel, m] = b.arc[kv]
    rows = np.arange(k)
    by_vertex = turn.max(axis=1) > 0
    axis = np.where(by_vertex, np.argmax(turn, axis=1), np.argmax(length, axis=1))
    at = np.where(by_vertex, vert[rows, axis], lo[rows, axis] + 0.5 * length[rows, axis])
    return axis, at


def _children(lo, hi, axis, at):
    rows = np.arange(lo.shape[0])
    lo_a, hi_a = lo.copy(), hi.copy()
    hi_a[rows, axis] = at
    lo_b, hi_b = lo.copy(), hi.copy()
    lo_b[rows, axis] = at
    return lo_a, hi_a, lo_b, hi_b


@dataclass(frozen=True)
class BoxCertificate:
    """A re-checkable proof that every contact triple of a box is force closure.

    Attributes
    ----------
    rings : (int, int, int)
        Each finger's ring.
    lo, hi : (float, float, float)
        The box: finger m's interval ``[lo[m], hi[m]]`` (unrolled arc lengths).
    splits : str
        The subdivision, breadth first: one character per node, ``"1"`` split
        (where :func:`split_rule` says) or ``"0"`` a certified leaf.
    up, down : str
        Per leaf, in the same order, the triple (two hex digits each) whose
        equilibrium gives a positive or negative torque over it.
    """

    rings: tuple[int, int, int]
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    splits: str
    up: str
    down: str

    @property
    def n_leaves(self) -> int:
        """Certified leaves."""
        return self.splits.count("0")


def certify_box(ctx: Context, rings, lo, hi, max_leaves: int = 200_000, min_rel: float = 1e-9):
    """Certify one box by splitting it until every leaf passes :func:`leaf_test`.

    Parameters
    ----------
    ctx : Context
    rings : (3,) int
    lo, hi : (3,) float
    max_leaves : int
        Give up (return None) when the open leaves exceed this.
    min_rel : float
        Give up when a leaf interval would become shorter than this times the box's.

    Returns
    -------
    BoxCertificate or None

    Notes
    -----
    Breadth first, one vectorised :func:`leaf_test` per level.
    """
    rings_a = np.asarray(rings, dtype=np.intp).reshape(1, 3)
    L = np.asarray(lo, dtype=float).reshape(1, 3)
    H = np.asarray(hi, dtype=float).reshape(1, 3)
    floor = min_rel * float(np.max(H - L))
    bits: list[str] = []
    ups: list[np.ndarray] = []
    downs: list[np.ndarray] = []
    while L.shape[0]:
        R = np.repeat(rings_a, L.shape[0], axis=0)
        ok, up, down = leaf_test(ctx, R, L, H)
        bits.append("".join("0" if o else "1" for o in ok))
        ups.append(up[ok])
        downs.append(down[ok])
        L, H = L[~ok], H[~ok]
        if not L.shape[0]:
            break
        if 2 * L.shape[0] > max_leaves:
            return None
        axis, at = split_rule(ctx, R[: L.shape[0]], L, H)
        rows = np.arange(L.shape[0])
        if np.any(np.minimum(at - L[rows, axis], H[rows, axis] - at) < floor):
            return None
        la, ha, lb, hb = _children(L, H, axis, at)
        # children of node q are 2q and 2q + 1 of the next level, in order
        L = np.stack([la, lb], axis=1).reshape(-1, 3)
        H = np.stack([ha, hb], axis=1).reshape(-1, 3)
    up_all = np.concatenate(ups) if ups else np.zeros(0, dtype=int)
    down_all = np.concatenate(downs) if downs else np.zeros(0, dtype=int)
    return BoxCertificate(
        rings=tuple(int(r) for r in rings_a[0]),
        lo=tuple(float(x) for x in np.asarray(lo, dtype=float)),
        hi=tuple(float(x) for x in np.asarray(hi, dtype=float)),
        splits="".join(bits),
        up="".join(f"{int(x):02x}" for x in up_all),
        down="".join(f"{int(x):02x}" for x in down_all),
    )


def replay(ctx: Context, cert: BoxCertificate) -> bool:
    """Check a :class:`BoxCertificate` again, from the object alone.

    Rebuilds the subdivision from its splits (each recomputed by
    :func:`split_rule`) and checks that the recorded triples certify every
    leaf and that the splits account for the whole box.
    """
    rings_a = np.asarray(cert.rings, dtype=np.intp).reshape(1, 3)
    L = np.asarray(cert.lo, dtype=float).reshape(1, 3)
    H = np.asarray(cert.hi, dtype=float).reshape(1, 3)
    if not np.all(H > L):
        return False
    bits = cert.splits
    up = np.array([int(cert.up[i : i + 2], 16) for i in range(0, len(cert.up), 2)], dtype=int)
    down = np.array([int(cert.down[i : i + 2], 16) for i in range(0, len(cert.down), 2)], dtype=int)
    if up.shape != down.shape or up.shape[0] != bits.count("0"):
        return False
    pos = leaf = 0
    while L.shape[0]:
        k = L.shape[0]
        if pos + k > len(bits):
            return False
        level = np.array([c == "0" for c in bits[pos : pos + k]])
        pos += k
        R = np.repeat(rings_a, k, axis=0)
        n_leaf = int(level.sum())
        if n_leaf:
            u, d = up[leaf : leaf + n_leaf], down[leaf : leaf + n_leaf]
            if not np.all(_triples_hold(ctx, R[level], L[level], H[level], u, d)):
                return False
            leaf += n_leaf
        L, H = L[~level], H[~level]
        if not L.shape[0]:
            break
        axis, at = split_rule(ctx, R[: L.shape[0]], L, H)
        la, ha, lb, hb = _children(L, H, axis, at)
        L = np.stack([la, lb], axis=1).reshape(-1, 3)
        H = np.stack([ha, hb], axis=1).reshape(-1, 3)
    return pos == len(bits) and leaf == up.shape[0]
