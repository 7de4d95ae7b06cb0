"""Branch and bound over the corners of cubes of regions.

A three-finger ICR of side ``t`` is three regions ``[a_m, a_m + t]``. For each
choice of rings (a *domain*: all three fingers on one ring, two on one and one
on another, or three rings) the corners ``a`` form a box of arc lengths with
the fingers on one ring taken in boundary order (each grasp once); the regions
must keep ``min_separation`` apart, linear constraints ``t <= c . a + d``.

The search keeps boxes of corners ``B = prod [l_m, l_m + w]``, each with an upper
bound on the side of any force-closure cube with its corner in B. For a box it
bounds the largest cube at the box's top corner ``A = l + w`` from both sides
(:func:`anchored`): the cube ``prod [A_m, A_m + r]`` is split into boxes of
contacts; certified ones (:mod:`icropt.three_finger._certify`) prove every cube
they cover, and a witness ``p`` found in the others
(:mod:`icropt.three_finger._bound`) bounds every cube at A by ``max(p - A)``
and every cube with its corner in B by ``max(p - l)``. Best first: the box with
the largest bound is refined (split into eight), until the largest bound is
within ``gap_tol`` of the best certified cube, or time runs out.

Why the bound is valid: a cube with its corner ``a`` in B contains
``prod [A_m, a_m + t]``, which contains the witness once ``t >= max(p - l)``;
boxes are only dropped when their bound is at most the target, and every
corner lies in some box.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..errors import TooLargeError
from ._bound import box_bound, pool_bound, refuted, witness_candidates
from ._certify import Context, leaf_test, split_rule

__all__ = [
    "MAX_DOMAINS",
    "MAX_BOXES",
    "INITIAL_CELLS",
    "Domain",
    "domains",
    "anchored",
    "hill_climb",
    "Search",
    "branch_and_bound",
]

MAX_DOMAINS = 2000
"""Most ring choices searched (an object with k rings has about k^3 / 6)."""

MAX_BOXES = 2_000_000
"""Most boxes of corners alive at once (about 100 bytes each); beyond it the
search stops with status ``"box limit"``."""

INITIAL_CELLS = 16
"""The longest ring of a domain is cut into this many cells for the first boxes."""

#: Most boxes of contacts an anchored cube may hold before it stops refining.
LEAF_BUDGET = 600
#: A box whose corner ran out of leaves undecided gets this many times more
#: next time, up to :data:`MAX_BUDGET`.
STALL_GROWTH = 4
MAX_BUDGET = 64 * LEAF_BUDGET
#: Most leaves one round of :func:`anchored` may make (memory and time per round).
MAX_ROUND_LEAVES = 100_000
#: Most corners refined at once.
BATCH = 256
#: A picked box is split when its width exceeds this fraction of its bound's
#: excess over the lower bound (else its corner is bisected again).
COARSE = 0.25
#: Most of a round's witnesses (the tightest) applied to every box.
POOL_WITNESSES = 64
#: Halvings of every open leaf per round of :func:`anchored` (fewer, larger
#: numpy calls: the rounds' fixed cost dominates small batches).
SPLITS_PER_ROUND = 2
#: The pattern search's moves: the 26 neighbours of a corner on a unit grid.
_MOVES = np.array(
    [
        [i, j, k]
        for i in (-1, 0, 1)
        for j in (-1, 0, 1)
        for k in (-1, 0, 1)
        if (i, j, k) != (0, 0, 0)
    ],
    dtype=float,
)
#: Leaves per corner of the pattern search around the best cube, per 200 edges
#: of the object (at most :data:`POLISH_BUDGET_MAX`): on a smooth outline a
#: region runs along many edges whose turn the leaves must split.
POLISH_BUDGET = 300
POLISH_BUDGET_MAX = 1000
#: The pattern search's corners are decided against the best side raised by this
#: fraction of the step (certified up to it, or a witness below it): a cheap
#: question, and a move that gains less is not worth a round.
POLISH_GOAL = 0.25
#: The pattern search stops when its step falls below this fraction of the best side.
POLISH_MIN = 1e-3
#: After the search meets ``gap_tol``, a pattern search around the best cube
#: raises it (the lower bound) for at most this multiple of the leaves the search
#: took (a count, not a time, so that a solve without a time limit gives the same
#: bounds on every run and machine).
CLIMB_SHARE = 1.0
#: Its first step, times ``gap_tol`` and the best side.
CLIMB_STEP = 0.5
#: Leaves per corner of its moves.
CLIMB_BUDGET = 2000
#: Its moves are decided at this fraction of the step (the bound's precision).
CLIMB_PRECISION = 0.1
#: Leaves of an anchored cube are not split below this fraction of its precision.
MIN_LEAF = 0.125


@dataclass(frozen=True)
class Domain:
    """One choice of rings for the three fingers.

    Attributes
    ----------
    rings : (3,) ndarray of int
        Finger m's ring, non-decreasing.
    lengths : (3,) ndarray
        Their arc lengths.
    c, d : (q, 3) and (q,) ndarray
        The constraints ``t <= c . a + d`` (separation and order along a ring).
    first_max : float
        Corners are searched with ``a_1 < first_max``: the arc length of one
        rotation period of the ring when all three fingers are on one ring
        that a rotation of the plane carries onto itself (every grasp has a
        rotated copy, as good, whose first start lies in the first period),
        else inf.
    """

    rings: np.ndarray
    lengths: np.ndarray
    c: np.ndarray
    d: np.ndarray
    first_max: float = np.inf

    def corner_bound(self, a: np.ndarray) -> np.ndarray:
        """Largest side the constraints allow at corners ``a`` (k, 3): (k,)."""
        return np.min(a @ self.c.T + self.d, axis=1)

    def wrap(self, a: np.ndarray) -> np.ndarray:
        """Corners ``a`` (k, 3) moved by whole ring lengths, the fingers on one ring
        together, so that the least start on each ring lies in ``[0, L)``: the same
        grasps, inside the unrolled copies."""
        out = np.array(a, dtype=float)
        for r in np.unique(self.rings):
            idx = np.flatnonzero(self.rings == r)
            L = float(self.lengths[idx[0]])
            out[:, idx] -= L * np.floor(out[:, idx].min(axis=1, keepdims=True) / L)
        return out

    def box_bound(self, low: np.ndarray, width: np.ndarray) -> np.ndarray:
        """Largest side the constraints allow anywhere in boxes of corners: (k,);
        -inf for boxes whose first finger starts at or beyond ``first_max``."""
        top = low @ self.c.T + width[:, None] * np.clip(self.c, 0, None).sum(axis=1)
        return np.where(low[:, 0] < self.first_max, np.min(top + self.d, axis=1), -np.inf)


def domains(lengths: np.ndarray, sep: float, periods=None) -> list[Domain]:
    """Every ring choice (with repetition, fingers on one ring in boundary order).

    ``periods[r]``, when given, is the arc length of ring r's rotation period
    (its length when it has no symmetry): a domain with all three fingers on
    ring r searches only the first period for the first finger's start.
    """
    k = len(lengths)
    out = []
    for r1 in range(k):
        for r2 in range(r1, k):
            for r3 in range(r2, k):
                rings = np.array([r1, r2, r3])
                L = np.asarray(lengths, dtype=float)[rings]
                cs, ds = [], []
                for r in np.unique(rings):
                    idx = np.flatnonzero(rings == r)
                    Lr = float(lengths[r])
                    if idx.size == 1:
                        cs.append(np.zeros(3))
                        ds.append(Lr - sep)
                        continue
                    for i, j in zip(idx[:-1], idx[1:], strict=True):
                        c = np.zeros(3)
                        c[j], c[i] = 1.0, -1.0
                        cs.append(c)
                        ds.append(-sep)
                    c = np.zeros(3)
                    c[idx[0]], c[idx[-1]] = 1.0, -1.0
                    cs.append(c)
                    ds.append(Lr - sep)
                first = np.inf
                if periods is not None and r1 == r3 and periods[r1] < lengths[r1]:
                    first = float(periods[r1])
                out.append(Domain(rings, L, np.array(cs), np.array(ds), first))
    return out


def _lower_bounds(upper, witness, corner, who, p):
    """Lower each corner's ``upper`` (in place) to the least level ``max(p - A)`` of
    its new witnesses ``p`` (rows of ``who``), and keep that witness."""
    if not who.shape[0]:
        return
    lev = np.max(p - corner[who], axis=1)
    order = np.lexsort((lev, who))
    who, lev, p = who[order], lev[order], p[order]
    first = np.concatenate([[True], who[1:] != who[:-1]])
    who, lev, p = who[first], lev[first], p[first]
    better = lev < upper[who]
    upper[who[better]] = lev[better]
    witness[who[better]] = p[better]


def anchored(ctx: Context, rings: np.ndarray, corner: np.ndarray, reach: np.ndarray,
             precision: np.ndarray, decide: np.ndarray, budget=LEAF_BUDGET,
             deadline: float | None = None):  # fmt: skip
    """Both-sided bounds on the largest force-closure cube at given corners.

    Parameters
    ----------
    ctx : Context
    rings : (K, 3) ndarray of int
    corner : (K, 3) ndarray
        Corners ``A``.
    reach : (K,) ndarray
        A valid upper bound on each cube's side (the box's bound, the
        constraints): the cube ``prod [A_m, A_m + reach]`` is the one split.
    precision : (K,) ndarray
        Stop refining a corner once its bounds are this close.
    decide : (K,) ndarray
        Stop refining a corner as soon as its upper bound is at most this (its
        box is then dropped) or its lower bound at least this; NaN: refine to
        ``precision``.
    budget : int or (K,) ndarray
        Most leaves per corner.
    deadline : float, optional
        ``time.perf_counter()`` value after which no further round starts (the
        bounds reached so far are returned, valid as they are).

    Returns
    -------
    lower : (K,) ndarray
        Every cube at A of side up to this is force closure (covered by
        certified boxes).
    upper : (K,) ndarray
        No force-closure cube at A is larger (a witness, or ``reach``).
    witness : (K, 3) ndarray
        The witness giving ``upper`` (NaN if none was found).
    leaves : int
        Boxes of contacts tested.

    Notes
    -----
    Breadth first over all corners at once: per round one vectorised
    certification of every open leaf, one witness test of the failed ones, and
    one split. A leaf whose lower corner lies beyond a corner's best witness
    cannot matter and is dropped.
    """
    K = corner.shape[0]
    upper = np.asarray(reach, dtype=float).copy()
    lower = np.zeros(K)
    # the least level of the open leaves that stopped while their corner went on
    cap = np.full(K, np.inf)
    witness = np.full((K, 3), np.nan)
    owner = np.arange(K)
    lo = corner.copy()
    hi = corner + upper[:, None]
    alive = upper > 0
    owner, lo, hi = owner[alive], lo[alive], hi[alive]
    tested = 0
    min_leaf = MIN_LEAF * precision
    while owner.shape[0]:
        tested += owner.shape[0]
        R = rings[owner]
        ok, _, _ = leaf_test(ctx, R, lo, hi)
        # witnesses only where they can lower the bound: leaves below it
        level = np.max(lo - corner[owner], axis=1)
        bad = np.flatnonzero(~ok & (level < upper[owner]))
        if bad.shape[0]:
            # first each leaf's lower corner, the least level a witness in it can
            # have (a contact at a vertex is on the edge after it, in the leaf)
            hit = refuted(ctx, R[bad], lo[bad])
            _lower_bounds(upper, witness, corner, owner[bad][hit], lo[bad][hit])
            bad = bad[~hit]
        if bad.shape[0]:
            u, mask = witness_candidates(ctx, R[bad], lo[bad], hi[bad])
            C = u.shape[1]
            # only candidates below the bound they would lower
            gain = np.max(u - corner[owner[bad]][:, None, :], axis=2) < upper[owner[bad]][:, None]
            flat = np.flatnonzero((mask & gain).ravel())
            rr = np.repeat(R[bad], C, axis=0)[flat]
            uu = u.reshape(-1, 3)[flat]
            hit = refuted(ctx, rr, uu)
            _lower_bounds(upper, witness, corner, owner[bad][flat[hit] // C], uu[hit])
        keep = ~ok & (level < upper[owner])
        # a corner still being refined: covered up to its lowest open leaf
        present = np.zeros(K, dtype=bool)
        present[owner] = True
        low_open = np.full(K, np.inf)
        np.minimum.at(low_open, owner[keep], level[keep])
        lower = np.where(present, np.minimum(np.minimum(upper, low_open), cap), lower)
        count = np.bincount(owner[keep], minlength=K)
        size = np.max(hi - lo, axis=1)
        done = (upper - lower <= precision) | (upper <= decide) | (lower >= decide)
        done |= 2 * count > budget
        # an open leaf too small to split stops, but its corner goes on: the
        # cubes at that corner stay uncovered from the leaf's level on
        small = keep & ~done[owner] & (size <= min_leaf[owner])
        np.minimum.at(cap, owner[small], level[small])
        lower = np.minimum(lower, cap)
        keep &= ~done[owner] & ~small
        grown = int(keep.sum()) << SPLITS_PER_ROUND
        if grown > MAX_ROUND_LEAVES:
            # too many leaves for one round: the corners holding most stop here
            count = np.bincount(owner[keep], minlength=K)
            order = np.argsort(-count, kind="stable")
            excess = np.cumsum(count[order] << SPLITS_PER_ROUND)
            stop = order[: int(np.searchsorted(excess, grown - MAX_ROUND_LEAVES)) + 1]
            keep &= ~np.isin(owner, stop)
        if not keep.any() or (deadline is not None and time.perf_counter() > deadline):
            break
        owner, lo, hi = owner[keep], lo[keep], hi[keep]
        for _ in range(SPLITS_PER_ROUND):
            axis, at = split_rule(ctx, rings[owner], lo, hi)
            rows = np.arange(owner.shape[0])
            lo_b, hi_a = lo.copy(), hi.copy()
            hi_a[rows, axis] = at
            lo_b[rows, axis] = at
            owner = np.concatenate([owner, owner])
            lo = np.concatenate([lo, lo_b])
            hi = np.concatenate([hi_a, hi])
    return lower, upper, witness, tested


def hill_climb(ctx: Context, dom: Domain, corner: np.ndarray, side: float, gap_tol: float,
               until: float | None, max_leaves: int | None = None):  # fmt: skip
    """A pattern search that raises a certified cube: its corner moved to the best neighbour.

    Parameters
    ----------
    ctx : Context
    dom : Domain
        The cube's domain.
    corner : (3,) ndarray
        Its corner.
    side : float
        A certified side at ``corner`` (every cube there up to it is force closure).
    gap_tol : float
        The search's tolerance: the first step is :data:`CLIMB_STEP` times it and the side.
    until : float or None
        ``time.perf_counter()`` value after which no round starts (None: no limit).
    max_leaves : int, optional
        No round starts once the climb has tested this many leaves (None: no limit).

    Returns
    -------
    corner : (3,) ndarray
    side : float
        At least ``side``: an anchored lower bound (:func:`anchored`), so every
        cube at the corner up to it is covered by certified boxes.
    leaves : int

    Notes
    -----
    Per round the corner moves by the step to each of its 26 neighbours, each
    anchored cube decided against the side raised by half the step (a cheap
    question: a witness below it, or certified boxes up to it); the best
    neighbour that certifies more than the side is taken, and the step is
    halved when none gains half a step, down to :data:`POLISH_MIN` of the side.
    """
    a, t = np.asarray(corner, dtype=float), float(side)
    step = CLIMB_STEP * gap_tol * t
    rings = np.repeat(dom.rings[None], len(_MOVES), 0)
    leaves = 0
    while (
        step > POLISH_MIN * t
        and (max_leaves is None or leaves < max_leaves)
        and (until is None or time.perf_counter() < until)
    ):
        cand = dom.wrap(a[None, :] + step * _MOVES)
        reach = np.minimum(np.maximum(dom.corner_bound(cand), 0.0), t + 2.0 * step)
        goal = t + 0.5 * step
        lo, _, _, n = anchored(
            ctx, rings, cand, reach, np.full(len(cand), CLIMB_PRECISION * step),
            np.full(len(cand), goal), budget=CLIMB_BUDGET, deadline=until,
        )  # fmt: skip
        leaves += n
        q = int(np.argmax(lo))
        if lo[q] > t:
            a, t = cand[q], float(lo[q])
        if lo[q] < goal:
            step *= 0.5
    return a, t, leaves


@dataclass
class Search:
    """What the branch and bound found.

    Attributes
    ----------
    lower : float
        The best certified side.
    upper : float
        No force-closure cube is larger.
    best : (int, (3,) ndarray, float) or None
        Domain index, corner and side of the best cube found by the search
        (None when the incumbent was not beaten).
    status : str
        ``"gap_tol reached"``, ``"time_limit"``, ``"box limit"`` or
        ``"resolution limit"``.
    history : list of (float, float, float)
        ``(seconds, lower, upper)`` after each round.
    stats : dict
    """

    lower: float
    upper: float
    best: tuple | None
    status: str
    history: list = field(default_factory=list)
    stats: dict = field(default_factory=dict)


def branch_and_bound(ctx: Context, doms: list[Domain], incumbent: float, gap_tol: float,
                     deadline: float | None, t0: float) -> Search:  # fmt: skip
    """The best-first search over every domain.

    Parameters
    ----------
    ctx : Context
    doms : list of Domain
    incumbent : float
        A certified side to start from (the two-finger square ICR with a free
        third finger, or 0).
    gap_tol : float
        Stop once ``upper - lower <= gap_tol * upper``.
    deadline : float or None
        ``time.perf_counter()`` value to stop at.
    t0 : float
        Start time of the solve (for the history).

    Raises
    ------
    icropt.errors.TooLargeError
        With more than :data:`MAX_DOMAINS` domains.
    """
    if len(doms) > MAX_DOMAINS:
        raise TooLargeError(
            f"the object's {len(ctx.bounds)} rings give {len(doms):,} ring choices for three "
            f"fingers (limit {MAX_DOMAINS:,}); merge or drop small holes first"
        )
    lower = float(incumbent)
    best = None
    step = 0.0
    # the first boxes of every domain
    dom_id, low, width = [], [], []
    for k, dom in enumerate(doms):
        w = float(dom.lengths.max()) / INITIAL_CELLS
        cells = [np.arange(int(np.ceil(L / w))) * w for L in dom.lengths]
        g = np.stack(np.meshgrid(*cells, indexing="ij"), axis=-1).reshape(-1, 3)
        ww = np.full(g.shape[0], w)
        keep = dom.box_bound(g, ww) > max(lower, 0.0)
        dom_id.append(np.full(int(keep.sum()), k))
        low.append(g[keep])
        width.append(ww[keep])
    dom_id = np.concatenate(dom_id) if dom_id else np.zeros(0, dtype=int)
    low = np.concatenate(low) if low else np.zeros((0, 3))
    width = np.concatenate(width) if width else np.zeros(0)
    if dom_id.shape[0] > MAX_BOXES:
        raise TooLargeError(
            f"{dom_id.shape[0]:,} first boxes of corners (limit {MAX_BOXES:,}); merge or drop "
            "small holes first"
        )
    dom_rings = np.stack([d.rings for d in doms]) if doms else np.zeros((0, 3), dtype=int)
    ub = np.empty(dom_id.shape[0])
    for k, dom in enumerate(doms):
        sel = dom_id == k
        ub[sel] = dom.box_bound(low[sel], width[sel])
    wit = np.full((dom_id.shape[0], 3), np.nan)
    # each box's leaf budget, raised while its corner runs out of leaves undecided
    bud = np.full(dom_id.shape[0], LEAF_BUDGET)
    pruned_max = 0.0
    history = []
    rounds = leaves = anchors = raised = 0
    status = "gap_tol reached"
    while True:
        target = lower / (1.0 - gap_tol) if gap_tol < 1 else np.inf
        drop = ub <= target
        if drop.any():
            pruned_max = max(pruned_max, float(ub[drop].max()))
            dom_id, low, width, ub, wit, bud = (
                a[~drop] for a in (dom_id, low, width, ub, wit, bud)
            )
        upper = max(lower, pruned_max, float(ub.max()) if ub.size else 0.0)
        history.append((time.perf_counter() - t0, lower, upper))
        if not ub.size:
            break
        if deadline is not None and time.perf_counter() > deadline:
            status = "time_limit"
            break
        if ub.size > MAX_BOXES:
            status = "box limit"
            break
        rounds += 1
        n = min(BATCH, ub.size)
        pick = np.argpartition(-ub, n - 1)[:n] if n < ub.size else np.arange(ub.size)
        A = low[pick] + width[pick, None]
        reach = ub[pick].copy()
        reach = np.minimum(reach, box_bound(A, np.zeros(n), wit[pick]))
        cb = np.empty(n)
        for k in np.unique(dom_id[pick]):
            sel = dom_id[pick] == k
            cb[sel] = doms[int(k)].corner_bound(A[sel])
        reach = np.minimum(reach, cb)
        prec = np.maximum(width[pick], 0.25 * gap_tol * max(lower, 1e-3 * ctx.scale))
        # bisect each box's bound: certify or refute the cube half-way between
        # the best certified side and the box's bound, at least at the target
        decide = np.maximum(target - width[pick], 0.5 * (lower + reach))
        rings_p = dom_rings[dom_id[pick]]
        budget = bud[pick].copy()
        # with them, a pattern search around the best cube: its corner moved by
        # a step to each of its 26 neighbours, each decided at a quarter step more
        polish = best is not None and step > POLISH_MIN * lower
        if polish:
            k_best, a_best, _ = best
            dom = doms[k_best]
            cand = dom.wrap(a_best[None, :] + step * _MOVES)
            rch = np.maximum(dom.corner_bound(cand), 0.0)
            rch = np.minimum(rch, lower * (1 + 4 * gap_tol) + step)
            m = cand.shape[0]
            A_all = np.concatenate([A, cand])
            reach_all = np.concatenate([reach, rch])
            prec_all = np.concatenate([prec, np.full(m, 0.1 * gap_tol * lower)])
            decide_all = np.concatenate([decide, np.full(m, lower + POLISH_GOAL * step)])
            rings_all = np.concatenate([rings_p, np.repeat(dom.rings[None], m, 0)])
            pb = min(POLISH_BUDGET * (1 + ctx.obj.n_edges // 200), POLISH_BUDGET_MAX)
            budget = np.concatenate([budget, np.full(m, pb)])
        else:
            A_all, reach_all, prec_all, decide_all, rings_all = A, reach, prec, decide, rings_p
        lo_all, hi_all, wp_all, tested = anchored(
            ctx, rings_all, A_all, reach_all, prec_all, decide_all, budget=budget,
            deadline=deadline,
        )  # fmt: skip
        lo_c, hi_c, wp = lo_all[:n], hi_all[:n], wp_all[:n]
        if polish:
            lo_p = lo_all[n:]
            q = int(np.argmax(lo_p))
            if lo_p[q] > lower:
                lower = float(lo_p[q])
                best = (k_best, cand[q].copy(), lower)
            else:
                step *= 0.5
        leaves += tested
        anchors += n
        dom_id_picked = dom_id[pick]
        j = int(np.argmax(lo_c))
        if lo_c[j] > lower:
            lower = float(lo_c[j])
            best = (int(dom_id[pick[j]]), A[j].copy(), lower)
            step = max(step, float(width[pick[j]]))
        # new bounds of the picked boxes: the corner's upper bound plus the width,
        # or the new witness seen from the box's lower corner
        nb = np.minimum(ub[pick], width[pick] + hi_c)
        has = ~np.isnan(wp[:, 0])
        nb = np.minimum(nb, np.where(has, box_bound(low[pick], width[pick], wp), np.inf))
        ub[pick] = nb
        wit[pick] = np.where(has[:, None], wp, wit[pick])
        # a corner that neither certified nor refuted its decision gets more
        # leaves next time (its box's, or its children's)
        stalled = (lo_c < decide) & (hi_c > decide)
        bud[pick[stalled]] = np.minimum(bud[pick[stalled]] * STALL_GROWTH, MAX_BUDGET)
        raised += int(stalled.sum())
        # split the picked boxes still above the target into eight when their
        # corner cube held (the box cannot go below it at this width) or the
        # width dominates their bound; the others are bisected again
        target = lower / (1.0 - gap_tol) if gap_tol < 1 else np.inf
        held = lo_c >= decide
        coarse = width[pick] > COARSE * (ub[pick] - lower)
        grow = pick[(ub[pick] > target) & (held | coarse)]
        if grow.size:
            if float(width[grow].min()) <= 1e-9 * ctx.scale:
                status = "resolution limit"
                upper = max(lower, pruned_max, float(ub.max()))
                history.append((time.perf_counter() - t0, lower, upper))
                break
            half = width[grow] / 2
            offs = np.array([[i, j, k] for i in (0, 1) for j in (0, 1) for k in (0, 1)], float)
            c_low = (low[grow][:, None, :] + offs[None] * half[:, None, None]).reshape(-1, 3)
            c_w = np.repeat(half, 8)
            c_dom = np.repeat(dom_id[grow], 8)
            c_wit = np.repeat(wit[grow], 8, axis=0)
            c_bud = np.repeat(bud[grow], 8)
            c_ub = np.repeat(ub[grow], 8)
            c_ub = np.minimum(c_ub, box_bound(c_low, c_w, c_wit))
            for k in np.unique(c_dom):
                sel = c_dom == k
                c_ub[sel] = np.minimum(c_ub[sel], doms[int(k)].box_bound(c_low[sel], c_w[sel]))
            keep = np.ones(ub.size, dtype=bool)
            keep[grow] = False
            dom_id = np.concatenate([dom_id[keep], c_dom])
            low = np.concatenate([low[keep], c_low])
            width = np.concatenate([width[keep], c_w])
            ub = np.concatenate([ub[keep], c_ub])
            wit = np.concatenate([wit[keep], c_wit])
            bud = np.concatenate([bud[keep], c_bud])
        # this round's tightest witnesses bound every box of their domain, not only
        # their own box and its children (neighbouring boxes share witnesses)
        fresh = np.flatnonzero(~np.isnan(wp[:, 0]))
        if fresh.size:
            level = np.max(wp[fresh] - A[fresh], axis=1)
            fresh = fresh[np.argsort(level, kind="stable")[:POOL_WITNESSES]]
            w_dom = dom_id_picked[fresh]
            for k in np.unique(w_dom):
                sel = np.flatnonzero(dom_id == k)
                if sel.size:
                    pts = wp[fresh[w_dom == k]]
                    pb = pool_bound(low[sel], width[sel], doms[int(k)].lengths, pts)
                    ub[sel] = np.minimum(ub[sel], pb)
    upper = max(lower, pruned_max, float(ub.max()) if ub.size else 0.0)
    climbed = 0
    if status == "gap_tol reached" and best is not None:
        k_best, a_best, _ = best
        a_new, t_new, climbed = hill_climb(
            ctx, doms[k_best], a_best, lower, gap_tol, deadline,
            max_leaves=max(int(CLIMB_SHARE * leaves), CLIMB_BUDGET),
        )  # fmt: skip
        leaves += climbed
        if t_new > lower:
            lower = t_new
            best = (k_best, a_new, lower)
            upper = max(upper, lower)
            history.append((time.perf_counter() - t0, lower, upper))
    stats = {
        "n_domains": len(doms),
        "n_rounds": rounds,
        "n_corners": anchors,
        "n_leaves": leaves,
        "n_climb_leaves": climbed,
        "n_budget_raises": raised,
        "n_boxes_left": int(ub.size),
    }
    return Search(lower, upper, best, status, history, stats)
