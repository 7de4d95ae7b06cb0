"""End-to-end tests of icropt.three_finger_icr: every returned triple is force closure
(checked independently), the bounds bracket brute force, options and errors."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient
from support_three_finger import lp_force_closure, plane_force_closure, triples

import icropt
from icropt import shapes
from icropt.errors import ParameterError
from icropt.three_finger import check_certificate
from icropt.three_finger._certify import certify_box, context

#: Seconds each solve of the shared cases may take (the tests judge soundness, not speed).
LIMIT = 2.0
#: Grid points per ring length of the brute force.
GRID = 48
#: The study's certified side on the seed-1 convex 20-gon at 20 degrees.
STUDY_20GON = 0.7136
#: The brute force's liberal tolerance (negative: a grasp this close to a
#: supporting plane counts as force closure, so no grid point is wrongly refused).
LIBERAL_RTOL = -1e-9


def convex_ellipse_polygon(n, seed):
    """Sorted seeded random angles on the ellipse ``x = cos t, y = 0.7 sin t``."""
    t = np.sort(np.random.default_rng(seed).uniform(0, 2 * np.pi, n))
    return np.column_stack([np.cos(t), 0.7 * np.sin(t)])


CASES = {
    "square": (shapes.regular_polygon(4), {}),
    "triangle": (shapes.regular_polygon(3), {}),
    "rectangle-sep": (shapes.rectangle(2, 1), {"min_separation": 0.1}),
    "star": (shapes.star(9, seed=4, r_min=0.6), {"half_angle_deg": 25}),
    "letter-a": (shapes.letter_a(), {"time_limit": 1.0}),
    "two-parts": (shapes.two_parts(), {"mu": 0.5, "time_limit": 1.0}),
    "fingertip": (shapes.letter_a(), {"finger_radius": 0.05, "time_limit": 1.0}),
    # meets gap_tol, then the hill climb raises the cube
    "convex-20": (convex_ellipse_polygon(20, 1), {"time_limit": 30.0}),
}


@pytest.fixture(scope="module")
def results():
    out = {}
    for name, (geom, kw) in CASES.items():
        kw = {"time_limit": LIMIT, **kw}
        if "mu" not in kw:
            kw.setdefault("half_angle_deg", 20)
        out[name] = icropt.three_finger_icr(geom, **kw)
    return out


@pytest.fixture(params=list(CASES))
def case(request, results):
    return request.param, results[request.param]


def test_every_case_finds_regions(results):
    assert all(r.found and r.lower > 0 for r in results.values()), {
        k: (r.lower, r.status) for k, r in results.items()
    }


def test_every_contact_triple_is_force_closure(case):
    name, res = case
    pts, nrm = triples(res, n=5)
    fc = plane_force_closure(pts, nrm, np.deg2rad(res.half_angle_deg))
    assert fc.all(), f"{name}: {np.count_nonzero(~fc)} of {len(fc)} triples not force closure"


def test_sampled_contact_triples_are_force_closure_by_lp(case):
    name, res = case
    pts, nrm = triples(res, n=3)
    rng = np.random.default_rng(9)
    for i in rng.choice(len(pts), min(60, len(pts)), replace=False):
        assert lp_force_closure(pts[i], nrm[i], np.deg2rad(res.half_angle_deg)), (name, i)


def test_the_climb_lifts_the_20_gon_past_the_study(results):
    res = results["convex-20"]
    assert res.status == "gap_tol reached"
    assert res.lower > STUDY_20GON and res.stats["n_climb_leaves"] > 0


def test_bounds_are_ordered_and_the_certificate_holds(case):
    name, res = case
    assert 0 < res.lower <= res.upper
    assert res.gap == res.upper - res.lower
    assert res.rel_gap == pytest.approx(res.gap / res.upper)
    assert res.incumbent <= res.lower  # the two-finger start is never above
    assert min(r.length for r in res.regions) == pytest.approx(res.lower, rel=1e-12)
    assert res.status in icropt.three_finger.STATUSES
    assert res.status != "gap_tol reached" or res.rel_gap <= res.gap_tol + 1e-12
    assert check_certificate(res), name


def test_two_finger_incumbent_is_a_lower_bound(results):
    for name in ("square", "rectangle-sep", "star"):
        res = results[name]
        two = icropt.optimal_icr(res.geometry, res.half_angle_deg, criterion="square")
        assert res.incumbent <= two.value * (1 + 1e-12)
        assert res.lower >= res.incumbent


def test_regions_keep_their_separation(results):
    res = results["rectangle-sep"]
    L = res.rings[0]["length"]
    ivs = sorted((r.start, r.start + r.length) for r in res.regions)
    gaps = [b[0] - a[1] for a, b in zip(ivs, ivs[1:], strict=False)]
    gaps.append(ivs[0][0] + L - ivs[-1][1])
    assert min(gaps) >= 0.1 - 1e-12


def test_fingertips_touch_only_reachable_boundary(results):
    res = results["fingertip"]
    for reg in res.regions:
        for u in res.unreachable:
            if u.ring != reg.ring:
                continue
            L = res.rings[reg.ring]["length"]
            a0, a1 = reg.start, reg.start + reg.length
            for shift in (-L, 0.0, L):
                b0, b1 = u.start + shift, u.start + u.length + shift
                assert min(a1, b1) - max(a0, b0) <= 1e-9, (reg, u)


# ---------------------------------------------------------------- brute force
def ring_sampler(geom):
    """Points and inward normals at arc lengths of a polygon's exterior (input coordinates)."""
    ring = np.asarray(orient(geom, 1.0).exterior.coords)[:-1]
    seg = np.roll(ring, -1, axis=0) - ring
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    arc = np.concatenate([[0.0], np.cumsum(lengths)])
    tang = seg / lengths[:, None]
    inward = np.stack([-tang[:, 1], tang[:, 0]], axis=1)

    def at(u):
        u = np.mod(u, arc[-1])
        e = np.clip(np.searchsorted(arc, u, side="right") - 1, 0, len(ring) - 1)
        return ring[e] + (u - arc[e])[..., None] * tang[e], inward[e]

    return arc[-1], at


def grid_fc(geom, deg):
    L, at = ring_sampler(geom)
    h = L / GRID
    u = (np.arange(GRID) + 0.5) * h
    U = np.stack(np.meshgrid(u, u, u, indexing="ij"), -1).reshape(-1, 3)
    pts, nrm = at(U)
    ok = plane_force_closure(pts, nrm, np.deg2rad(deg), rtol=LIBERAL_RTOL)
    return ok.reshape(GRID, GRID, GRID), h


def largest_block(ok):
    """Largest k with a k x k x k block of True (periodic), by bisection on erosion."""
    lo, hi = 0, ok.shape[0]
    while lo < hi:
        k = (lo + hi + 1) // 2
        er = ndimage.minimum_filter(ok.astype(np.uint8), size=k, mode="wrap", origin=-(k // 2))
        if er.any():
            lo = k
        else:
            hi = k - 1
    return lo


@pytest.mark.parametrize("name", ["square", "triangle"])
def test_bounds_bracket_a_brute_force_grid(results, name):
    res = results[name]
    ok, h = grid_fc(res.geometry, res.half_angle_deg)
    k = largest_block(ok)
    # any force-closure cube of side s holds a block of at least floor(s / h)
    # grid points per side, all force closure: s < (k + 1) h, a true bound
    assert res.lower < (k + 1) * h
    # a block the grid finds (the largest that certifies), a three-finger ICR:
    # never above upper
    ctx = context(icropt.grasp_object(res.geometry), np.deg2rad(res.half_angle_deg))
    L = ctx.bounds[0].length
    certified_side = 0.0
    for kk in range(k, 1, -1):
        er = ndimage.minimum_filter(ok.astype(np.uint8), size=kk, mode="wrap", origin=-(kk // 2))
        side = (kk - 1) * h
        for i, j, q in np.argwhere(er)[::7][:60]:
            lo = np.sort(np.array([i, j, q]) + 0.5) * h
            if np.any(np.diff(lo) <= side) or lo[0] + L - lo[2] <= side:
                continue  # regions would overlap
            if certify_box(ctx, [0, 0, 0], lo, lo + side, max_leaves=5000) is not None:
                certified_side = side
                break
        if certified_side:
            break
    assert certified_side > 0.5 * res.lower
    assert certified_side <= res.upper


# ---------------------------------------------------------------- options
@pytest.mark.parametrize(
    "geom, kw",
    [
        (shapes.rectangle(), {"half_angle_deg": 0.0}),  # frictionless: 3 wrenches span no R^3
        (shapes.rectangle(), {"min_separation": 3.0}),  # no room for three regions apart
    ],
)
def test_no_grasp_is_an_answer(geom, kw):
    res = icropt.three_finger_icr(geom, **kw)
    assert not res.found and res.lower == 0.0 and res.upper <= 1e-9
    assert res.status == "no force-closure grasp"


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"criterion": "volume"}, "criterion"),
        ({"gap_tol": 0.0}, "gap_tol"),
        ({"gap_tol": 1.5}, "gap_tol"),
        ({"gap_tol": "0.1"}, "gap_tol"),
        ({"time_limit": -1}, "time_limit"),
        ({"time_limit": float("nan")}, "time_limit"),
        ({"min_separation": -0.1}, "min_separation"),
        ({"finger_radius": float("inf")}, "finger_radius"),
        ({"half_angle_deg": 95}, "half_angle_deg"),
        ({"mu": -1}, "mu"),
    ],
)
def test_bad_parameters_name_themselves(kw, name):
    with pytest.raises(ParameterError, match=name):
        icropt.three_finger_icr(shapes.rectangle(), **kw)


def test_time_limit_is_kept_and_reported():
    res = icropt.three_finger_icr(shapes.regular_polygon(7), 20, gap_tol=1e-6, time_limit=0.5)
    assert res.status == "time_limit"
    assert res.found and res.lower <= res.upper
    assert res.timings["total"] < 5.0  # the limit, one round and the certificate
    assert res.history and all(a[1] <= a[2] for a in res.history)


# ---------------------------------------------------------------- domains
def test_corners_wrap_into_the_unrolled_ring():
    from icropt.three_finger._search import domains

    (dom,) = domains(np.array([4.0]), 0.0)
    a = np.array([[-0.5, 1.0, 2.0], [3.5, 4.5, 6.0], [0.5, 1.0, 2.0]])
    w = dom.wrap(a)
    assert np.allclose(w, [[3.5, 5.0, 6.0], [3.5, 4.5, 6.0], [0.5, 1.0, 2.0]])
    assert np.all(w.min(axis=1) >= 0) and np.all(w.min(axis=1) < 4.0)
    # the same grasps: every start moved by whole ring lengths, the order kept
    assert np.allclose(np.mod(w - a, 4.0) % 4.0, 0.0)
    assert np.allclose(dom.corner_bound(w), dom.corner_bound(a))


def test_witnesses_are_the_contacts_of_any_copy():
    from icropt.three_finger._bound import refuted

    ctx = context(icropt.grasp_object(shapes.regular_polygon(4)), np.deg2rad(20))
    L = ctx.bounds[0].length
    rng = np.random.default_rng(3)
    u = rng.uniform(0, L, size=(400, 3))
    rings = np.zeros((400, 3), dtype=int)
    base = refuted(ctx, rings, u)
    assert 0 < base.sum() < 400
    for shift in (-L, L, 2 * L):
        assert np.array_equal(refuted(ctx, rings, u + shift), base)


def test_rotation_periods_of_the_rings():
    from icropt.three_finger._api import _periods

    for n in (3, 4, 7):
        obj = icropt.grasp_object(shapes.regular_polygon(n))
        assert _periods(obj)[0] == pytest.approx(obj.rings[0].length / n, rel=1e-12)
    obj = icropt.grasp_object(shapes.star(12, seed=7))
    assert _periods(obj)[0] == obj.rings[0].length  # no symmetry: the whole ring


def test_symmetric_search_bounds_the_unrestricted_one():
    # the square searched over a quarter of the first starts (its rotations) and over
    # all of them: each upper bound is at least the other's certified side
    from icropt.three_finger import _api

    res_sym = icropt.three_finger_icr(shapes.regular_polygon(4), 25, time_limit=1.0)
    saved = _api._periods
    try:
        _api._periods = lambda obj: np.array([r.length for r in obj.rings])
        res_all = icropt.three_finger_icr(shapes.regular_polygon(4), 25, time_limit=1.0)
    finally:
        _api._periods = saved
    assert res_sym.upper >= res_all.lower and res_all.upper >= res_sym.lower


# ---------------------------------------------------------------- anchored cubes
#: One-sided distance from a vertex of the contacts in a thin pocket of grasps
#: that are not force closure (the pocket is about 1e-3 wide).
POCKET_OFFSET = 1e-5


def one_sided(b, u, side):
    """Points and normals of the contacts at unrolled arc lengths ``u``, on the
    edge after (``side=+1``) or before (``-1``) a vertex there."""
    e = np.searchsorted(b.arc, u, side="right" if side > 0 else "left") - 1
    e = np.clip(e, 0, b.arc.shape[0] - 2)
    return b.vertices[e] + (u - b.arc[e])[:, None] * b.tangents[e], b.normals[e]


def test_anchored_cube_stops_below_a_vertex_pocket():
    # on this 20-gon the triples just before vertices 5, 15 and 20 (0) are not
    # force closure; an anchored cube holding them may not be claimed (an open
    # leaf too small to split used to be forgotten while its corner went on)
    from icropt.three_finger._search import anchored

    ctx = context(icropt.grasp_object(convex_ellipse_polygon(20, 1)), np.deg2rad(20))
    b = ctx.bounds[0]
    pocket = b.arc[[5, 15, 20]] - POCKET_OFFSET
    pts, nrm = zip(*(one_sided(b, pocket[m : m + 1], -1) for m in range(3)), strict=True)
    assert not plane_force_closure(np.stack(pts, 1), np.stack(nrm, 1), ctx.alpha)[0]
    A = np.array([[1.1137689, 3.3413067, 4.9913347]])
    level = float(np.max(pocket - A[0]))
    # the round parameters under which the search once claimed 0.8015 here
    lower, upper, wit, _ = anchored(
        ctx, np.zeros((1, 3), dtype=int), A, np.array([0.806]), np.array([0.04125]),
        np.array([0.783]), budget=600,
    )  # fmt: skip
    assert lower[0] < level <= 0.52
    # the one-sided witnesses at the leaves' ends find the pocket itself
    assert lower[0] <= upper[0] < level + 2 * POCKET_OFFSET
    assert np.all(wit[0] >= A[0]) and np.all(wit[0] <= A[0] + upper[0])


@pytest.mark.parametrize(
    "geom, seed",
    [
        (convex_ellipse_polygon(20, 1), 0),
        (shapes.regular_polygon(4), 1),
        (shapes.star(12, seed=7), 2),
    ],
)
def test_anchored_lower_bounds_are_force_closure(geom, seed):
    # every cube at a corner up to its anchored lower bound: all contact triples
    # (a grid, both sides of every vertex) force closure by the independent test
    from icropt.three_finger._search import anchored

    ctx = context(icropt.grasp_object(geom), np.deg2rad(20))
    b = ctx.bounds[0]
    L = b.length
    rng = np.random.default_rng(seed)
    A = np.sort(rng.uniform(0, L, size=(40, 3)), axis=1)
    A[:, 1:] = A[:, :1] + np.sort(rng.uniform(0.1, 0.9, size=(40, 2)), axis=1) * L
    k = A.shape[0]
    rings = np.zeros((k, 3), dtype=int)
    lower, upper, _, _ = anchored(
        ctx, rings, A, np.full(k, 0.3 * L), rng.uniform(0.005, 0.05, k) * L,
        np.full(k, np.nan), budget=400,
    )  # fmt: skip
    assert np.all(lower <= upper)
    checked = 0
    for a, t in zip(A, lower, strict=True):
        if t <= 0:
            continue
        checked += 1
        pts, nrm = cube_triples(b, a, t)
        fc = plane_force_closure(pts, nrm, ctx.alpha)
        assert fc.all(), (a, t, np.count_nonzero(~fc))
    assert checked >= 10


def cube_triples(b, a, t, n=9):
    """Contact triples of the cube ``prod [a_m, a_m + t]`` on one ring: ``n`` points
    per region and both sides of every inner vertex (points, normals: (k, 3, 2))."""
    per = []
    for m in range(3):
        u = np.linspace(a[m], a[m] + t, n)
        inner = b.arc[(b.arc > a[m]) & (b.arc < a[m] + t)]
        u = np.concatenate([u, inner - POCKET_OFFSET, inner + POCKET_OFFSET])
        # an end only with the edge inside the region
        p1, n1 = one_sided(b, u[u < a[m] + t], 1)
        p2, n2 = one_sided(b, u[u > a[m]], -1)
        per.append((np.concatenate([p1, p2]), np.concatenate([n1, n2])))
    idx = np.stack(np.meshgrid(*[np.arange(len(p[0])) for p in per], indexing="ij"), -1)
    idx = idx.reshape(-1, 3)
    pts = np.stack([per[m][0][idx[:, m]] for m in range(3)], axis=1)
    nrm = np.stack([per[m][1][idx[:, m]] for m in range(3)], axis=1)
    return pts, nrm


def test_hill_climb_raises_the_cube_past_the_study():
    # from the corner where the search met gap_tol on the seed-1 20-gon (0.7093):
    # the climbed cube is longer than the study's, and force closure (independent LP)
    from icropt.three_finger._search import domains, hill_climb

    geom = convex_ellipse_polygon(20, 1)
    ctx = context(icropt.grasp_object(geom), np.deg2rad(20))
    b = ctx.bounds[0]
    (dom,) = domains(np.array([b.length]), 0.0)
    a0 = np.array([1.33033508, 3.5063095, 5.2800896])
    a, t, leaves = hill_climb(ctx, dom, a0, 0.7093, 0.02, np.inf)
    assert t > STUDY_20GON and leaves > 0
    assert dom.corner_bound(a[None])[0] >= t  # the regions keep their order apart
    pts, nrm = cube_triples(b, a, t)
    assert plane_force_closure(pts, nrm, ctx.alpha).all()
    rng = np.random.default_rng(5)
    for i in rng.choice(len(pts), 200, replace=False):
        assert lp_force_closure(pts[i], nrm[i], ctx.alpha), (a, t, i)
    # and certified with the final inset: the returned regions are force closure
    assert certify_box(ctx, dom.rings, a + 1e-5 * t, a + t - 1e-5 * t, max_leaves=50_000)
    # a brute force grid's largest block of force-closure triples bounds it
    ok, h = grid_fc(Polygon(geom), 20)
    assert t < (largest_block(ok) + 1) * h


def test_witness_candidates_hug_the_vertices_at_leaf_ends():
    from icropt.three_finger._bound import WITNESS_RTOL, witness_candidates

    ctx = context(icropt.grasp_object(shapes.regular_polygon(4)), np.deg2rad(20))
    arc = ctx.bounds[0].arc
    eps = WITNESS_RTOL * ctx.scale
    # finger 0 ends at vertex 1, finger 1 starts at vertex 2, finger 2 holds vertex 3
    lo = np.array([[arc[1] - 0.3, arc[2], arc[3] - 0.2]])
    hi = np.array([[arc[1], arc[2] + 0.3, arc[3] + 0.2]])
    u, mask = witness_candidates(ctx, np.zeros((1, 3), dtype=int), lo, hi)
    pts = u[0][mask[0]]
    assert np.all((pts >= lo[0]) & (pts <= hi[0]))
    for m, want in enumerate([[arc[1] - eps], [arc[2] + eps], [arc[3] - eps, arc[3] + eps]]):
        for w in want:
            assert np.any(np.abs(pts[:, m] - w) < 1e-12), (m, w)


def test_pool_bound_takes_each_contact_at_its_first_copy_past_the_box():
    # brute force: every copy p_m + j L_m at or beyond the box's top corner, the
    # nearest one per finger, the best witness per box
    from icropt.three_finger._bound import pool_bound

    rng = np.random.default_rng(11)
    lengths = np.array([3.0, 3.0, 5.0])
    low = rng.uniform(-2.0, 8.0, size=(50, 3))
    width = rng.uniform(0.0, 0.5, size=50)
    wit = rng.uniform(-3.0, 9.0, size=(7, 3))
    got = pool_bound(low, width, lengths, wit)
    want = np.full(50, np.inf)
    for i in range(50):
        top = low[i] + width[i]
        for p in wit:
            d = []
            for m in range(3):
                copies = p[m] + lengths[m] * np.arange(-6, 7)
                d.append(np.min(copies[copies >= top[m]]) - top[m])
            want[i] = min(want[i], max(d) + width[i])
    assert np.allclose(got, want, rtol=0, atol=1e-12)
    assert np.all(got >= width)
    assert np.all(pool_bound(low, width, lengths, wit[:0]) == np.inf)


def test_a_corner_cube_that_is_not_force_closure_is_refuted_at_once():
    # on the triangle the contacts at this corner are not force closure: the
    # witness at a leaf's lower corner bounds its cubes near 0 within the budget
    # (the leaves' middles and vertex sides alone left the bound at 0.4685, the
    # next vertex's pocket, and the search stalled at a 4.6 % gap)
    from icropt.three_finger._search import anchored

    ctx = context(icropt.grasp_object(shapes.regular_polygon(3)), np.deg2rad(20))
    b = ctx.bounds[0]
    A = np.array([[1.25844316, 2.33928346, 3.46579307]]) + 0.0050743676
    lower, upper, wit, _ = anchored(
        ctx, np.zeros((1, 3), dtype=int), A, np.array([0.4686]), np.array([0.005]),
        np.array([0.4602]), budget=600,
    )  # fmt: skip
    assert lower[0] <= upper[0] < 0.02
    p = wit[0]
    assert np.all(p >= A[0]) and np.max(p - A[0]) == pytest.approx(upper[0], abs=1e-12)
    # the witness (on the edge after a vertex, where it is one) is not force closure
    pts, nrm = zip(*(one_sided(b, p[m : m + 1], 1) for m in range(3)), strict=True)
    pts, nrm = np.stack(pts, 1)[0], np.stack(nrm, 1)[0]
    assert not lp_force_closure(pts, nrm, ctx.alpha)
    assert not plane_force_closure(pts[None], nrm[None], ctx.alpha, rtol=LIBERAL_RTOL)[0]


#: The study's certified side on its convex 100-gon (seed 2) at 20 degrees.
STUDY_100GON = 1.0531


@pytest.mark.slow
def test_the_100_gon_meets_five_percent_past_the_study():
    # the witnesses at leaves' lower corners, the budgets raised where corners
    # ran out of leaves undecided, and the climb: past the study's 1.0531
    # (before them: 1.0036 / 1.1564 after 10 s)
    res = icropt.three_finger_icr(convex_ellipse_polygon(100, 2), 20, gap_tol=0.05, time_limit=90)
    assert res.status == "gap_tol reached" and res.rel_gap <= 0.05
    assert res.lower > STUDY_100GON
    assert res.stats["n_budget_raises"] > 0 and res.stats["n_climb_leaves"] > 0
    assert check_certificate(res)
    pts, nrm = triples(res, n=3, cap=4000)
    assert plane_force_closure(pts, nrm, np.deg2rad(20)).all()
    rng = np.random.default_rng(2)
    for i in rng.choice(len(pts), 100, replace=False):
        assert lp_force_closure(pts[i], nrm[i], np.deg2rad(20)), i
