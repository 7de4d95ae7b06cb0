"""Tests of the gripper options: opening limit, fingertip radius and alternative grasp sites.

Everything is checked from the outside (``tests/support_gripper.py``): sampled
contact pairs of every region by the wrench and cone tests, distances between
the regions' own points, a brute-force disc test for the fingertip, arc-length
overlaps of alternatives; values against the exhaustive convex reference, a
raster brute force and closed forms on the rectangle and on a comb.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely import get_coordinates
from shapely.geometry import Polygon
from support import (
    CERT_RTOL,
    L_SHAPE,
    U_SHAPE,
    VALUE_RTOL,
    RECT_2x1,
    random_polygon_with_holes,
    star_with_holes,
)
from support_gripper import (
    COMB,
    COMB_OUTER,
    COMB_RADIUS,
    COMB_SLOTS,
    OVERLAP_RTOL,
    WIDTH_REFERENCE_RTOL,
    assert_avoids,
    assert_gripper_sound,
    circular_overlap,
    face_distances,
    inset_rtol,
    object_scale,
    orthogonal_optimum,
    path_contacts,
    raster_lower_bound,
    ring_lengths,
    ring_parametrisation,
    widest,
)

import icropt
from icropt import shapes
from icropt.errors import ParameterError
from icropt.results import BoundaryInterval
from icropt.testing.reference import exhaustive_width_optimum
from icropt.tolerances import INSET_RTOL

#: How much longer than a region the stretch excluded for it may be (its inset at both ends).
EXCLUDED_SLACK_RTOL = 1e-8
#: Closed-form values of the rectangle and the comb, relative.
ANALYTIC_RTOL = 1e-7
#: Where the opening limit binds, the regions are shrunk in steps until every pair
#: is within it, which costs up to this much of the value (relative; never more).
WIDTH_BINDING_RTOL = 1e-6
#: At a limit of exactly the diameter, which touches one pair, the value is the one
#: without a limit to this (relative: rounding).
DIAMETER_RTOL = 1e-10
#: A value may exceed its closed form by this (relative): the closed form's rounding.
ABOVE_EXACT_RTOL = 1e-12
#: The combinatorial value (before the inset) against a closed form (relative).
COMBINATORIAL_RTOL = 1e-11
#: The exhaustive convex reference against the closed form of two facing sides
#: (relative; tighter than WIDTH_REFERENCE_RTOL on these shapes).
CLOSED_FORM_REFERENCE_RTOL = 1e-8
#: Arc lengths and boundary points computed two ways (absolute, on objects of unit size).
ARC_ATOL = 1e-9
#: Lengths against their closed forms (relative).
LENGTH_RTOL = 1e-9
#: The alternatives of top_icrs are worth more than this (times the object's
#: size squared): the slivers the regions' insets used to leave were far below.
SLIVER_VALUE = 1e-6
#: Sites of top_icrs closer than this (arc length, on the wrench) touch.
TOUCH_ATOL = 1e-6
#: Values below this (times the object's size squared) count as zero.
ZERO_ATOL = 1e-9
#: Free boundary shorter than this is ignored by the rectangle's reference (the
#: returned regions are moved inwards by a relative 1e-10, leaving such gaps).
SLIVER = 1e-8
HALF_ANGLE = 20.0
ALPHA = math.radians(HALF_ANGLE)
TAN = math.tan(ALPHA)


def diameter(geometry) -> float:
    p = get_coordinates(geometry)
    d = p[:, None, :] - p[None, :, :]
    return float(np.hypot(d[..., 0], d[..., 1]).max())


def objects() -> dict:
    """Small objects: one ring, holes, several parts, reflex corners."""
    return {
        "rectangle": shapes.rectangle(),
        "comb": icropt.load_geometry(COMB),
        "letter_a": shapes.letter_a(),
        "two_parts": shapes.two_parts(),
        "star7": shapes.star(7, seed=2, r_min=0.3),
        "holey": random_polygon_with_holes(1, n_outer=10),
    }


OBJECTS = objects()


# ---------------------------------------------------------------- soundness


CASES = [
    # (width as a fraction of the diameter, radius as a fraction of the size, criterion, mode)
    (None, 0.03, "area", "both"),
    (0.9, None, "square", "both"),
    (0.6, 0.02, "area", "squeeze"),
    (0.45, 0.08, "square", "both"),
    (0.8, 0.05, "area", "stretch"),
]


@pytest.mark.parametrize("name", sorted(OBJECTS))
@pytest.mark.parametrize("width, radius, criterion, mode", CASES)
def test_every_sampled_contact_pair_is_sound(name, width, radius, criterion, mode):
    geom = OBJECTS[name]
    W = None if width is None else width * diameter(geom)
    R = None if radius is None else radius * object_scale(geom)
    res = icropt.optimal_icr(
        geom, HALF_ANGLE, criterion=criterion, mode=mode, max_width=W, finger_radius=R
    )
    assert res.max_width == W and res.finger_radius == R
    if res.found:
        assert_gripper_sound(res)
        assert res.certificate is not None
    # alternatives: each one sound, and clear of the ones before
    sites = icropt.top_icrs(
        geom, 3, HALF_ANGLE, criterion=criterion, mode=mode, max_width=W,
        finger_radius=R, certify=False,
    )  # fmt: skip
    if not res.found:
        assert sites == ()
    else:
        assert sites[0].value == res.value and sites[0].regions == res.regions
    for k, site in enumerate(sites):
        assert_gripper_sound(site)
        for earlier in sites[:k]:
            assert_avoids(site, earlier.regions)


@pytest.mark.parametrize("rings", [(0, 1), (1, 1), (0, 0)])
def test_sound_on_a_given_ring_pair_with_a_hole(rings):
    geom = shapes.letter_a()
    res = icropt.optimal_icr(
        geom, HALF_ANGLE, rings=rings, max_width=3.0, finger_radius=0.05, certify=False
    )
    assert res.found
    assert (res.regions[0].ring, res.regions[1].ring) in (rings, rings[::-1])
    assert_gripper_sound(res)


def test_the_independent_checks_catch_violations():
    # each check must be able to fail: results altered to break one claim each
    res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, max_width=1.5, certify=False)
    assert_gripper_sound(res)
    d = res.to_dict()
    with pytest.raises(AssertionError, match="beyond max_width"):
        assert_gripper_sound(icropt.ICR.from_dict({**d, "max_width": 1.0}))
    with pytest.raises(AssertionError, match="not force closure"):
        assert_gripper_sound(icropt.ICR.from_dict({**d, "half_angle_deg": 5.0}))
    with pytest.raises(AssertionError, match="overlaps"):
        assert_avoids(res, res.regions)
    # fingers on the slot walls: a fingertip of radius 0.6 does not fit the slots
    stretch = icropt.optimal_icr(COMB, HALF_ANGLE, mode="stretch", certify=False)
    fat = icropt.ICR.from_dict({**stretch.to_dict(), "finger_radius": COMB_RADIUS})
    with pytest.raises(AssertionError, match="enters the object"):
        assert_gripper_sound(fat)


def test_contacts_are_sampled_with_the_input_polygon_normals():
    res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, certify=False)
    p, n = path_contacts(res.regions[0], res.geometry)
    # the region on the side x = 2 has inward normal (-1, 0)
    assert np.allclose(p[:, 0], 2.0) and np.allclose(n, [-1.0, 0.0])


# ---------------------------------------------------------------- exactness


REFERENCE_CASES = [
    ("rectangle", 0.8, "area"),
    ("rectangle", 0.5, "square"),
    ("star5", 0.8, "area"),
    ("star5", 0.5, "square"),
    ("star6", 0.7, "square"),
    ("hexagon", 0.9, "area"),
    ("letter_a", 0.35, "area"),
    ("letter_a", 0.6, "square"),
]


def reference_object(name):
    return {
        "rectangle": shapes.rectangle(),
        "star5": shapes.star(5, seed=0, r_min=0.3),
        "star6": shapes.star(6, seed=1, r_min=0.3),
        "hexagon": shapes.regular_polygon(6),
        "letter_a": shapes.letter_a(),
    }[name]


@pytest.mark.parametrize("name, width, criterion", REFERENCE_CASES)
def test_width_limited_optimum_equals_the_exhaustive_convex_reference(name, width, criterion):
    geom = reference_object(name)
    obj = icropt.grasp_object(geom)
    W = width * obj.scale
    for pair in obj.ring_pairs():
        ref = exhaustive_width_optimum(obj, pair, ALPHA, criterion, W)
        res = icropt.optimal_icr(geom, HALF_ANGLE, criterion=criterion, max_width=W, rings=pair)
        assert res.value == pytest.approx(ref, rel=WIDTH_REFERENCE_RTOL, abs=ZERO_ATOL), pair
        if res.found:
            assert_gripper_sound(res)


#: Fingertip and opening on objects with several rings and parts: (object,
#: radius and width as fractions of the object's size, criterion).
COMBINED_REFERENCE_CASES = [
    ("comb", 0.6 / 5.0, 0.9, "area"),
    ("letter_a", 0.04, 0.5, "square"),
    ("two_parts", 0.05, 0.6, "area"),
]


@pytest.mark.parametrize("name, radius, width, criterion", COMBINED_REFERENCE_CASES)
def test_fingertip_and_opening_together_equal_the_exhaustive_convex_reference(
    name, radius, width, criterion
):
    """Every ring pair of the restricted object (``reachable_intervals``) against
    its own convex program on every cell range."""
    from icropt.reach import reachable_intervals

    geom = OBJECTS[name]
    obj = icropt.grasp_object(geom)
    R, W = radius * obj.scale, width * obj.scale
    allowed = reachable_intervals(obj, R)
    restricted = obj.restricted(allowed)
    assert any(  # the fingertip does cut something here
        sum(hi - lo for lo, hi in a) < ring.length * (1 - LENGTH_RTOL)
        for a, ring in zip(allowed, obj.rings, strict=True)
    )
    for pair in obj.ring_pairs():
        ref = exhaustive_width_optimum(restricted, pair, ALPHA, criterion, W)
        res = icropt.optimal_icr(
            geom, HALF_ANGLE, criterion=criterion, max_width=W, finger_radius=R, rings=pair
        )
        assert res.value == pytest.approx(ref, rel=WIDTH_REFERENCE_RTOL, abs=ZERO_ATOL), pair
        if res.found:
            assert_gripper_sound(res)


@pytest.mark.parametrize("name", ["rectangle", "letter_a", "two_parts", "star7", "holey"])
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_no_limit_and_point_fingers_give_the_plain_answer(name, criterion):
    geom = OBJECTS[name]
    plain = icropt.optimal_icr(geom, HALF_ANGLE, criterion=criterion, certify=False)
    D = diameter(geom)
    for W in (D * (1 + 1e-9), 2 * D, 1e6 * D):
        res = icropt.optimal_icr(geom, HALF_ANGLE, criterion=criterion, max_width=W, certify=False)
        assert res.value == plain.value and res.regions == plain.regions, W
    # at exactly the diameter the limit touches one pair: the same to rounding
    res = icropt.optimal_icr(geom, HALF_ANGLE, criterion=criterion, max_width=D, certify=False)
    assert res.value == pytest.approx(plain.value, rel=DIAMETER_RTOL)
    for R in (0, 0.0, None):
        res = icropt.optimal_icr(
            geom, HALF_ANGLE, criterion=criterion, finger_radius=R, certify=False
        )
        assert res == plain
        assert res.unreachable == () and res.finger_radius is None


@pytest.mark.parametrize("name", ["rectangle", "letter_a", "comb"])
def test_top_one_is_the_optimum(name):
    geom = OBJECTS[name]
    for kw in ({}, {"max_width": 4.0, "finger_radius": COMB_RADIUS}, {"criterion": "square"}):
        best = icropt.optimal_icr(geom, HALF_ANGLE, **kw)
        (first,) = icropt.top_icrs(geom, 1, HALF_ANGLE, **kw)
        assert first == best
        assert first.excluded == ()


@pytest.mark.parametrize("criterion", ["area", "square"])
def test_top_keeps_a_first_site_smaller_than_the_sliver_limit(criterion):
    """At a tiny friction the optimum itself is shorter than MIN_SITE_RTOL of the
    object: it is still the first site (as optimal_icr), only later slivers stop."""
    from icropt.tolerances import MIN_SITE_RTOL

    best = icropt.optimal_icr(RECT_2x1, 1e-8, criterion=criterion, certify=False)
    assert best.found
    assert min(r.length for r in best.regions) < MIN_SITE_RTOL * 2.0
    sites = icropt.top_icrs(RECT_2x1, 3, 1e-8, criterion=criterion, certify=False)
    assert sites[0] == best


def assert_alternatives_consistent(sites) -> None:
    """Values never increase, regions never overlap, ``excluded`` is what came before:
    one stretch per earlier region, holding it and longer by no more than its inset."""
    for k, site in enumerate(sites):
        assert site.found and site.value > 0
        earlier = [r for s in sites[:k] for r in s.regions]
        assert len(site.excluded) == len(earlier)
        for reg in earlier:
            L = ring_lengths(site)[reg.ring]
            holders = [
                e
                for e in site.excluded
                if e.ring == reg.ring
                and (reg.start - e.start) % L <= e.length - reg.length
                and e.length - reg.length <= EXCLUDED_SLACK_RTOL * reg.length + OVERLAP_RTOL * L
            ]
            assert holders, (reg, site.excluded)
        if k:  # exactly, not to a tolerance (docs/gripper.md)
            assert site.value <= sites[k - 1].value, (k, site.value, sites[k - 1].value)
        lengths = ring_lengths(site)
        for reg in site.regions:
            for old in earlier:
                if old.ring == reg.ring:
                    overlap = circular_overlap(
                        reg.start, reg.length, old.start, old.length, lengths[reg.ring]
                    )
                    assert overlap <= OVERLAP_RTOL * lengths[reg.ring]


# the 2 x 1 rectangle: every force-closure grasp squeezes across two opposite sides


def _band_rectangle(A, B, t: float, criterion: str) -> float:
    """Best ``[a0, a1] x [b0, b1]`` in ``A x B`` with ``|x - x'| <= t`` for all its pairs.

    An independent convex program (cvxpy): ``a1 - b0 <= t`` and ``b1 - a0 <= t``.
    """
    import cvxpy as cp

    z = cp.Variable(4)
    a0, a1, b0, b1 = z[0], z[1], z[2], z[3]
    cons = [a0 >= A[0], a1 <= A[1], b0 >= B[0], b1 <= B[1], a1 >= a0, b1 >= b0]
    cons += [a1 - b0 <= t, b1 - a0 <= t]
    if criterion == "area":
        prob = cp.Problem(cp.Maximize(cp.geo_mean(cp.hstack([a1 - a0, b1 - b0]))), cons)
    else:
        s = cp.Variable()
        prob = cp.Problem(cp.Maximize(s), cons + [a1 - a0 >= s, b1 - b0 >= s])
    prob.solve(solver="CLARABEL")
    v = max(float(prob.value), 0.0)
    return v * v if criterion == "area" else v


def _free(lo: float, hi: float, taken) -> list[tuple[float, float]]:
    """``[lo, hi]`` without the ``taken`` arc-length intervals (ring length 6)."""
    pieces = [(lo, hi)]
    for iv in taken:
        for shift in (-6.0, 0.0, 6.0):
            a, b = iv.start + shift, iv.start + iv.length + shift
            out = []
            for p, q in pieces:
                if b <= p or a >= q:
                    out.append((p, q))
                    continue
                if a > p:
                    out.append((p, a))
                if b < q:
                    out.append((b, q))
            pieces = out
    # the gaps of about 1e-10 that the regions' inset leaves are no grasp site
    return [(p, q) for p, q in pieces if q - p > SLIVER]


def rectangle_reference(taken, criterion: str, max_width: float | None) -> float:
    """Exact optimum of the 2 x 1 rectangle avoiding ``taken``, by closed-form G.

    Sides (arc length from (0, 0)): bottom 0-2 (x = u), right 2-3 (y = u - 2),
    top 3-5 (x = 5 - u), left 5-6 (y = 6 - u). At 20 degrees only opposite
    sides grasp: ``|x - x'| < tan(alpha)`` across the bottom and top (1
    apart), ``|y - y'| < 2 tan(alpha)`` across the short sides (2 apart); the
    opening limit W adds ``|x - x'| <= sqrt(W^2 - h^2)`` for sides h apart.
    """
    sides = {
        "bottom": (0.0, 2.0, lambda u: u),
        "right": (2.0, 3.0, lambda u: u - 2.0),
        "top": (3.0, 5.0, lambda u: 5.0 - u),
        "left": (5.0, 6.0, lambda u: 6.0 - u),
    }
    free = {}
    for name, (lo, hi, coord) in sides.items():
        free[name] = [tuple(sorted((coord(p), coord(q)))) for p, q in _free(lo, hi, taken)]
    best = 0.0
    for one, two, h in (("bottom", "top", 1.0), ("right", "left", 2.0)):
        t = h * TAN
        if max_width is not None:
            if max_width <= h:
                continue
            t = min(t, math.sqrt(max_width**2 - h * h))
        for A in free[one]:
            for B in free[two]:
                best = max(best, _band_rectangle(A, B, t, criterion))
    return best


@pytest.mark.parametrize("criterion", ["area", "square"])
@pytest.mark.parametrize("max_width, k", [(None, 8), (1.5, 5), (1.05, 5)])
def test_each_rectangle_alternative_is_exact_given_the_previous_ones(criterion, max_width, k):
    sites = icropt.top_icrs(
        RECT_2x1, k, HALF_ANGLE, criterion=criterion, max_width=max_width, certify=False
    )
    assert len(sites) == k
    assert_alternatives_consistent(sites)
    for site in sites:
        assert_gripper_sound(site)
        ref = rectangle_reference(site.excluded, criterion, max_width)
        assert site.value == pytest.approx(ref, rel=ANALYTIC_RTOL), len(site.excluded)


@pytest.mark.parametrize("mode", ["both", "squeeze", "stretch"])
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_alternatives_never_rise_by_an_ulp(mode, criterion):
    """The U's sites come in mirror pairs of equal exact value; their computed
    values used to rise by 1 to 3 ulps from one site to the next (e.g. stretch,
    area, 25 degrees: 0.21744283196702185 then ...197). Now never."""
    for deg in (15.0, 20.0, 25.0, 30.0):
        sites = icropt.top_icrs(U_SHAPE, 6, deg, criterion=criterion, mode=mode, certify=False)
        assert len(sites) >= 2
        values = [s.value for s in sites]
        assert all(b <= a for a, b in zip(values[:-1], values[1:], strict=True)), (deg, values)
        for site in sites:
            assert_gripper_sound(site)
        assert_alternatives_consistent(sites)


@pytest.mark.parametrize(
    "name, kw",
    [
        ("letter_a", {"criterion": "area"}),
        ("two_parts", {"criterion": "square", "max_width": 3.0}),
        ("star7", {"criterion": "area", "max_width": 1.0}),
    ],
)
def test_alternatives_are_never_beaten_by_a_brute_force_raster(name, kw):
    geom = OBJECTS[name]
    obj = icropt.grasp_object(geom)
    sites = icropt.top_icrs(geom, 3, HALF_ANGLE, certify=False, **kw)
    assert len(sites) == 3
    assert_alternatives_consistent(sites)
    for site in sites:
        # the raster's coordinates are those of the results
        for reg in site.regions:
            v, arc = ring_parametrisation(geom, reg.ring)
            k = np.searchsorted(arc, reg.start, side="right") - 1
            t = (v[(k + 1) % len(v)] - v[k]) / (arc[k + 1] - arc[k])
            assert np.allclose(v[k] + (reg.start - arc[k]) * t, reg.points[0], atol=ARC_ATOL)
        lb = max(
            raster_lower_bound(
                geom, pair, ALPHA, blocked=site.excluded, max_width=kw.get("max_width"), n=60
            )[kw["criterion"]]
            for pair in obj.ring_pairs()
        )
        assert lb <= site.value * (1 + VALUE_RTOL)
        assert lb >= 0.25 * site.value  # the raster is fine enough to mean something


# ---------------------------------------------------------------- analytic cases


@pytest.mark.parametrize("max_width", [1.1, 1.5, 1.99])
def test_rectangle_narrow_opening_leaves_the_long_sides(max_width):
    for criterion, want in (("area", TAN**2), ("square", TAN)):
        res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, criterion=criterion, max_width=max_width)
        assert res.value == pytest.approx(want, rel=ANALYTIC_RTOL)
        assert sorted(res.regions[k].edges for k in (0, 1)) == [(0,), (2,)]
        assert_gripper_sound(res)
        assert res.certificate.max_gap <= CERT_RTOL


@pytest.mark.parametrize("max_width", [1.03, 1.05])
def test_rectangle_opening_below_the_cone_limit_binds(max_width):
    # |x - x'| <= sqrt(W^2 - 1) < tan(alpha): the opening, not friction, limits the regions
    half = math.sqrt(max_width**2 - 1)
    assert half < TAN
    for criterion, want in (("area", half**2), ("square", half)):
        res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, criterion=criterion, max_width=max_width)
        assert want * (1 - WIDTH_BINDING_RTOL) <= res.value <= want
        assert widest(res) <= max_width
        assert_gripper_sound(res)


def test_rectangle_narrower_than_its_width_holds_nothing():
    for W in (0.5, 0.999):
        res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, max_width=W)
        assert not res.found and res.value == 0 and res.max_width == W
        assert icropt.top_icrs(RECT_2x1, 3, HALF_ANGLE, max_width=W) == ()


def in_intervals(reg, intervals, L: float) -> bool:
    """Whether the region lies inside one of the arc-length intervals."""
    s = reg.start % L
    return any(a - ARC_ATOL <= s and s + reg.length <= b + ARC_ATOL for a, b in intervals)


def test_comb_slots_are_unreachable_for_a_wide_fingertip():
    res = icropt.optimal_icr(COMB, HALF_ANGLE, finger_radius=COMB_RADIUS)
    assert [u.ring for u in res.unreachable] == [0, 0]
    got = [x for u in res.unreachable for x in (u.start, u.end)]
    assert got == pytest.approx([x for slot in COMB_SLOTS for x in slot], abs=ARC_ATOL)
    # the answer: the outer faces x = 0 and x = 5, 5 apart: |y - y'| <= 5 tan(alpha)
    assert res.value == pytest.approx((5 * TAN) ** 2, rel=ANALYTIC_RTOL)
    for reg in res.regions:
        assert in_intervals(reg, ((5.0, 8.0), (21.0, 24.0)), 24.0)
    assert_gripper_sound(res)
    # a fingertip that fits (2 R < 1) loses only the slots' inner corners
    thin = icropt.optimal_icr(COMB, HALF_ANGLE, finger_radius=0.2, certify=False)
    assert sum(u.length for u in thin.unreachable) == pytest.approx(4 * 2 * 0.2, rel=LENGTH_RTOL)


def test_comb_alternatives_use_the_outer_faces_only():
    sites = icropt.top_icrs(COMB, 4, HALF_ANGLE, finger_radius=COMB_RADIUS, certify=False)
    assert len(sites) == 4
    assert_alternatives_consistent(sites)
    for site in sites:
        assert_gripper_sound(site)
        for reg in site.regions:
            assert in_intervals(reg, COMB_OUTER, 24.0), (reg.start, reg.length)
    # with point fingers the slot walls hold the second best site
    point = icropt.top_icrs(COMB, 4, HALF_ANGLE, certify=False)
    assert any(not in_intervals(reg, COMB_OUTER, 24.0) for site in point for reg in site.regions)


def test_comb_stretch_grasps_need_fingers_inside_the_slots():
    # fingers in both slots pushing apart, on the walls of the outer teeth
    # walls x = 1 and x = 4 are 3 apart and 2 high: |y - y'| <= 3 tan(alpha)
    point = icropt.optimal_icr(COMB, HALF_ANGLE, mode="stretch")
    assert point.found and point.kind == "stretch"
    assert point.value == pytest.approx((3 * TAN) ** 2, rel=ANALYTIC_RTOL)
    for reg in point.regions:
        assert in_intervals(reg, COMB_SLOTS, 24.0)
    wide = icropt.optimal_icr(COMB, HALF_ANGLE, mode="stretch", finger_radius=COMB_RADIUS)
    assert not wide.found and wide.value == 0
    thin = icropt.optimal_icr(COMB, HALF_ANGLE, mode="stretch", finger_radius=0.3)
    assert thin.found
    assert_gripper_sound(thin)


# ---------------------------------------------------- an opening just above a face distance

#: The shapes of the closed forms, each with the distance ``d`` between its
#: nearest facing sides (below 45 degrees no other pair of sides holds).
TANGENCY_SHAPES = {"rectangle": (RECT_2x1, 1.0), "U": (U_SHAPE, 1.0), "L": (L_SHAPE, 0.7)}


def facing_sides_value(d: float, W: float, criterion: str) -> float:
    """The optimum of two facing sides ``d`` apart, long enough, under an opening ``W``.

    Two contacts ``x`` and ``x'`` along them hold when ``|x - x'| < d tan(alpha)``
    and are within ``W`` when ``|x - x'| <= sqrt(W^2 - d^2)``; the best pair of
    intervals then has both of length ``t``, the smaller bound (the two
    farthest pairs sum to the two lengths). ``W - d`` is exact (Sterbenz).
    """
    t = min(d * TAN, math.sqrt((W - d) * (W + d)))
    return t * t if criterion == "area" else t


@pytest.mark.parametrize("name, width, criterion", [("U", 1.1, "area"), ("L", 1.01, "square")])
def test_the_closed_forms_equal_the_exhaustive_convex_reference(name, width, criterion):
    """The closed form of the U and the L against the convex program over every cell
    range (``icropt.testing.reference``: no code shared with the optimiser or the closed form)."""
    geom, d = TANGENCY_SHAPES[name]
    obj = icropt.grasp_object(geom)
    W = width * d
    want = facing_sides_value(d, W, criterion)
    assert orthogonal_optimum(obj.geometry, HALF_ANGLE, criterion, W) == pytest.approx(want)
    ref = max(exhaustive_width_optimum(obj, p, ALPHA, criterion, W) for p in obj.ring_pairs())
    assert ref == pytest.approx(want, rel=CLOSED_FORM_REFERENCE_RTOL)


@pytest.mark.parametrize("name", ["U", "L"])
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_the_closed_forms_are_not_beaten_by_a_raster(name, criterion):
    """A brute-force grid of contact pairs (``raster_lower_bound``) finds no better
    rectangle than the closed form, and one close to it."""
    geom, d = TANGENCY_SHAPES[name]
    obj = icropt.grasp_object(geom)
    W = 1.1 * d
    want = facing_sides_value(d, W, criterion)
    lb = max(
        raster_lower_bound(obj.geometry, p, ALPHA, max_width=W, n=120)[criterion]
        for p in obj.ring_pairs()
    )
    assert 0.5 * want <= lb <= want * (1 + ABOVE_EXACT_RTOL)


@pytest.mark.parametrize("name", sorted(TANGENCY_SHAPES))
@pytest.mark.parametrize("k", range(1, 10))
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_an_opening_just_above_a_face_distance_is_exact_and_certified(name, k, criterion):
    """``W = d (1 + 10^-k)``: exact to 1e-9 beyond the inset, with and without the
    certificate, which agrees (it used to fall short by up to 1.4e-2 and to raise
    CertificateError or SolverError from k = 5 on)."""
    geom, d = TANGENCY_SHAPES[name]
    W = d * (1 + 10.0**-k)
    want = facing_sides_value(d, W, criterion)
    assert orthogonal_optimum(icropt.load_geometry(geom), HALF_ANGLE, criterion, W) == want
    for certify in (False, True):
        res = icropt.optimal_icr(
            geom, HALF_ANGLE, criterion=criterion, max_width=W, certify=certify
        )
        assert (
            want * (1 - VALUE_RTOL - inset_rtol(res)) <= res.value <= want * (1 + ABOVE_EXACT_RTOL)
        )
        assert_gripper_sound(res)
        if certify:
            assert res.certificate.max_gap <= CERT_RTOL, res.certificate.gaps
            assert res.certificate.values["combinatorial"] == pytest.approx(
                want, rel=COMBINATORIAL_RTOL
            )


def test_regions_shortened_to_fit_the_opening_are_a_certificate_error(monkeypatch):
    """Were the width program's rectangle beyond the opening, the regions would be
    shortened to fit and hold less than the certified optimum: that is exit 5, not
    a certified value beside a smaller one (the certificate line and the value
    must never disagree silently)."""
    from icropt.errors import CertificateError
    from icropt.two_finger import width_programs as width_ranges

    real = width_ranges.solve_width_ranges

    def too_long(*args, **kwargs):
        values, rects = real(*args, **kwargs)
        return values, rects + np.array([0.0, 0.0, 1e-3, 0.0])  # x1 beyond the limit

    monkeypatch.setattr(width_ranges, "solve_width_ranges", too_long)
    with pytest.raises(CertificateError, match="shortened.*max_width=1.05.*certified optimum"):
        icropt.optimal_icr(RECT_2x1, HALF_ANGLE, max_width=1.05)
    res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, max_width=1.05, certify=False)
    assert_gripper_sound(res)  # shortened, still within the opening
    assert res.value < facing_sides_value(1.0, 1.05, "area") * (1 - WIDTH_BINDING_RTOL)


#: Rotations ``(a, b)`` with ``a^2 + b^2 = c^2`` (Pythagorean triples): the map
#: ``(x, y) -> (a x - b y, b x + a y)`` turns and scales by ``c``, exactly on a
#: grid, so a turned polygon keeps exact coordinates and face distances.
TURNS = ((1, 0), (4, 3), (12, 5), (15, 8))


@st.composite
def orthogonal_polygons(draw):
    """Rectangles, U and L shapes of random sizes on a grid of 1/8, turned by quarter
    turns, perhaps mirrored, and moved (every coordinate and face distance exact),
    then perhaps turned by a Pythagorean angle (scaled by its ``c``, still exact).
    Returns ``(polygon, the axis-parallel polygon, c)``."""

    def size(lo: int, hi: int) -> float:
        return draw(st.integers(lo, hi)) / 8.0

    kind = draw(st.sampled_from(["rectangle", "U", "L"]))
    if kind == "rectangle":
        a, b = size(4, 32), size(4, 32)
        pts = [(0, 0), (a, 0), (a, b), (0, b)]
    elif kind == "U":
        w, slot, b = size(2, 12), size(2, 12), size(6, 24)
        depth = size(2, int(8 * b) - 2)
        a = 2 * w + slot
        pts = [(0, 0), (a, 0), (a, b), (a - w, b), (a - w, b - depth), (w, b - depth), (w, b),
               (0, b)]  # fmt: skip
    else:
        a, b, w1, w2 = size(8, 32), size(8, 32), size(2, 7), size(2, 7)
        pts = [(0, 0), (a, 0), (a, w1), (w2, w1), (w2, b), (0, b)]
    pts = np.asarray(pts, dtype=float)
    for _ in range(draw(st.integers(0, 3))):
        pts = np.column_stack([-pts[:, 1], pts[:, 0]])
    if draw(st.booleans()):
        pts[:, 0] = -pts[:, 0]
    pts = pts + np.array([size(-160, 160), size(-160, 160)])
    ta, tb = draw(st.sampled_from(TURNS))
    turned = np.column_stack([ta * pts[:, 0] - tb * pts[:, 1], tb * pts[:, 0] + ta * pts[:, 1]])
    return Polygon(turned), Polygon(pts), math.hypot(ta, tb)


# Its literal tolerances stay as written: derandomize=True seeds hypothesis from
# the test's source, so naming them would change the examples it runs.
@settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(
    polygon=orthogonal_polygons(),
    which=st.integers(0, 10),
    exponent=st.floats(9.0, 13.0),
    below=st.booleans(),
    half_angle=st.sampled_from([10.0, 20.0, 30.0, 40.0]),
    criterion=st.sampled_from(["area", "square"]),
)
def test_property_openings_within_1e9_of_a_face_distance(
    polygon, which, exponent, below, half_angle, criterion
):
    """Orthogonal polygons, some turned by Pythagorean angles, under an opening a
    relative 1e-9 to 1e-13 above or below one of their face distances: the optimum
    of the closed form (beyond the inset), certified, every contact pair within the
    opening and force closure."""
    geom, straight, c = polygon
    ds = face_distances(straight, c)
    d = ds[which % len(ds)]
    W = d * (1 + (-1 if below else 1) * 10.0**-exponent)
    want = orthogonal_optimum(straight, half_angle, criterion, W, scale=c)
    res = icropt.optimal_icr(geom, half_angle, criterion=criterion, max_width=W)
    if want == 0:
        assert not res.found
        return
    assert want * (1 - VALUE_RTOL - inset_rtol(res)) <= res.value <= want * (1 + 1e-12)
    assert res.certificate.max_gap <= CERT_RTOL, res.certificate.gaps
    assert_gripper_sound(res)


@pytest.mark.parametrize("turn", TURNS[1:])
@pytest.mark.parametrize("k", [9, 12])
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_facing_sides_not_along_the_axes_are_exact_too(turn, k, criterion):
    """The 2 x 1 rectangle turned and scaled by a Pythagorean triple (integer
    coordinates, face distance c exactly): a float unit normal is off by an ulp,
    which at W = c (1 + 1e-12) used to cost 1e-4 of the value and the certificate."""
    a, b = turn
    c = math.hypot(a, b)
    geom = Polygon([(a * x - b * y, b * x + a * y) for x, y in [(0, 0), (2, 0), (2, 1), (0, 1)]])
    W = c * (1 + 10.0**-k)
    want = facing_sides_value(c, W, criterion)
    res = icropt.optimal_icr(geom, HALF_ANGLE, criterion=criterion, max_width=W)
    assert want * (1 - VALUE_RTOL - inset_rtol(res)) <= res.value <= want * (1 + ABOVE_EXACT_RTOL)
    assert res.certificate.max_gap <= CERT_RTOL, res.certificate.gaps
    assert_gripper_sound(res)


def test_tiny_regions_far_out_lose_only_the_coordinate_floor():
    """A square of side 8.5 turned by (15, 8, 17) around (-40, 84), under an opening a
    relative 1e-12 above its face distance: regions 1.2e-5 long, where the inset's
    floor (four ulps of the coordinates over cos(alpha)) costs 2.5e-8 of the value,
    more than the relative inset; nothing else is lost (found by a property test)."""
    g = shapely.from_wkt("POLYGON ((-42 78.75, -34.5 82.75, -38.5 90.25, -46 86.25, -42 78.75))")
    W = 8.5 * (1 + 1e-12)
    res = icropt.optimal_icr(g, 40.0, criterion="area", max_width=W)
    want = facing_sides_value(8.5, W, "area")
    # the floor, not the relative inset (four ends of INSET_RTOL), sets the allowance
    assert inset_rtol(res) > 10 * 4 * INSET_RTOL
    assert want * (1 - VALUE_RTOL - inset_rtol(res)) <= res.value <= want * (1 + ABOVE_EXACT_RTOL)
    assert res.certificate.max_gap <= CERT_RTOL, res.certificate.gaps
    assert_gripper_sound(res)


# ---------------------------------------------------------------- property tests


@st.composite
def gripper_problems(draw):
    n = draw(st.integers(5, 9))
    seed = draw(st.integers(0, 50))
    geom = shapes.star(n, seed=seed, r_min=0.35)
    D = diameter(geom)
    width = draw(st.one_of(st.none(), st.floats(0.3, 1.1)))
    radius = draw(st.one_of(st.none(), st.floats(0.001, 0.15)))
    return dict(
        geometry=geom,
        half_angle_deg=draw(st.floats(8.0, 35.0)),
        criterion=draw(st.sampled_from(["area", "square"])),
        mode=draw(st.sampled_from(["both", "squeeze"])),
        max_width=None if width is None else width * D,
        finger_radius=None if radius is None else radius * object_scale(geom),
    )


# Its literal tolerances stay as written: derandomize=True seeds hypothesis from
# the test's source, so naming them would change the examples it runs.
@settings(
    max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
@given(gripper_problems())
def test_property_results_and_alternatives_are_sound_and_limits_only_take_away(problem):
    res = icropt.optimal_icr(**problem, certify=False)
    free = icropt.optimal_icr(
        problem["geometry"],
        problem["half_angle_deg"],
        criterion=problem["criterion"],
        mode=problem["mode"],
        certify=False,
    )
    # a limit never helps
    assert res.value <= free.value * (1 + 1e-9)
    if res.found:
        assert_gripper_sound(res)
    sites = icropt.top_icrs(k=2, **problem, certify=False)
    assert_alternatives_consistent(sites)
    for site in sites:
        assert_gripper_sound(site)


# ---------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    "kw, word",
    [
        ({"max_width": 0}, "max_width"),
        ({"max_width": -1.0}, "max_width"),
        ({"max_width": float("nan")}, "max_width"),
        ({"max_width": float("inf")}, "max_width"),
        ({"max_width": "1"}, "max_width"),
        ({"finger_radius": -0.1}, "finger_radius"),
        ({"finger_radius": float("nan")}, "finger_radius"),
        ({"finger_radius": True}, "finger_radius"),
    ],
)
def test_bad_gripper_options_are_parameter_errors(kw, word):
    with pytest.raises(ParameterError, match=word):
        icropt.optimal_icr(RECT_2x1, HALF_ANGLE, **kw)
    with pytest.raises(ParameterError, match=word):
        icropt.top_icrs(RECT_2x1, 2, HALF_ANGLE, **kw)


@pytest.mark.parametrize("k", [0, -1, 1.5, "2", True, None])
def test_bad_number_of_alternatives(k):
    with pytest.raises(ParameterError, match="k must be"):
        icropt.top_icrs(RECT_2x1, k, HALF_ANGLE)


# ---------------------------------------------------------------- regressions
# (each was a solver bug found while building the gripper options)


@pytest.mark.parametrize("criterion", ["square", "area"])
def test_regression_nearly_tangent_opening_limit(criterion):
    W = 1.0 + 1e-8
    res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, criterion=criterion, max_width=W, certify=False)
    half = math.sqrt(W * W - 1.0)
    exact = half if criterion == "square" else half * half
    assert widest(res) <= W
    assert res.value <= exact * (1 + ANALYTIC_RTOL)


@pytest.mark.parametrize("criterion", ["area", "square"])
def test_regression_width_shrink_costs_more_than_the_tolerance(criterion):
    W = 1.001
    half = math.sqrt(W * W - 1.0)
    exact = half if criterion == "square" else half * half
    res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, criterion=criterion, max_width=W, certify=False)
    assert res.value == pytest.approx(exact, rel=ANALYTIC_RTOL)


def test_regression_certificate_of_a_narrow_opening():
    res = icropt.optimal_icr(RECT_2x1, HALF_ANGLE, max_width=1.0001)
    assert res.value == pytest.approx(1.0001**2 - 1, rel=WIDTH_BINDING_RTOL)


def test_regression_top_icrs_returns_sliver_alternatives():
    # the hexagon has six sites (three pairs of opposite sides, three of
    # alternate ones), then only the slivers the insets used to leave
    sites = icropt.top_icrs(shapes.regular_polygon(6), 12, HALF_ANGLE, certify=False)
    assert len(sites) == 6
    assert all(s.value > SLIVER_VALUE for s in sites), [s.value for s in sites]


def test_regression_top_icrs_certificate_of_a_sliver():
    sites = icropt.top_icrs(RECT_2x1, 9, HALF_ANGLE, max_width=1.5)
    assert 1 < len(sites) < 9
    assert all(s.value > SLIVER_VALUE and s.certificate is not None for s in sites)


def test_regression_negative_region_length_from_the_width_shrink_loop():
    geom = random_polygon_with_holes(2, n_outer=10)
    sites = icropt.top_icrs(
        geom, 3, 13.290879370575304, criterion="square", mode="squeeze",
        max_width=1.487014102799537, finger_radius=0.08164869579875181, certify=False,
    )  # fmt: skip
    assert len(sites) >= 2


def test_regression_width_program_insufficient_progress():
    geom = star_with_holes(1, 9, (4, 5))
    sites = icropt.top_icrs(
        geom, 2, 15.96178011645233, criterion="square", max_width=1.0753575487725389,
        finger_radius=0.029860841982973296, certify=False,
    )  # fmt: skip
    assert len(sites) == 2


# ---------------------------------------------------------------- separated alternatives

#: Arc distances between separated sites are kept to this, relative to the ring
#: (their regions are inset into the rectangles the later sites avoid, never out).
SEPARATION_RTOL = 1e-12
#: Contacts sampled per region for the brute-force distance check (ends included).
SEPARATION_SAMPLES = 41
#: The wrench of examples/wrench.wkt: a handle 40 wide and 189 long between two heads.
WRENCH = icropt.load_geometry(
    "POLYGON ((22.961 -55.433, -22.961 -55.433, -55.433 -22.961, -55.433 22.961, "
    "-22.961 55.433, 22.961 55.433, 55.433 22.961, 55.433 20, 244.567 20, 244.567 22.961, "
    "277.039 55.433, 322.961 55.433, 355.433 22.961, 355.433 -22.961, 322.961 -55.433, "
    "277.039 -55.433, 244.567 -22.961, 244.567 -20, 55.433 -20, 55.433 -22.961, "
    "22.961 -55.433))"
)


def arc_samples(reg, n: int = SEPARATION_SAMPLES) -> np.ndarray:
    """Arc lengths of ``n`` contacts of a region, both ends included."""
    return reg.start + reg.length * np.linspace(0.0, 1.0, n)


def periodic_distance(u: np.ndarray, v: np.ndarray, L: float) -> float:
    """Least distance along a ring of length ``L`` between any ``u`` and any ``v``."""
    d = np.abs(np.mod(u[:, None] - v[None, :], L))
    return float(np.minimum(d, L - d).min())


def least_site_distance(sites, k: int) -> float:
    """Least arc distance from a contact of site ``k`` to one of the sites before it
    (inf when they share no ring), brute force on sampled contacts."""
    lengths = ring_lengths(sites[k])
    best = math.inf
    for reg in sites[k].regions:
        for old in (r for s in sites[:k] for r in s.regions if r.ring == reg.ring):
            best = min(
                best, periodic_distance(arc_samples(reg), arc_samples(old), lengths[reg.ring])
            )
    return best


def grown(regions, d: float, lengths) -> list:
    """The test's own growth of earlier regions by ``d`` on both sides."""
    out = []
    for r in regions:
        L = lengths[r.ring]
        if r.length + 2 * d >= L:
            out.append(BoundaryInterval(r.ring, 0.0, L))
        else:
            out.append(BoundaryInterval(r.ring, (r.start - d) % L, r.length + 2 * d))
    return out


SEPARATION_CASES = [
    ("rectangle", 0.3, {}),
    ("rectangle", 0.9, {"criterion": "square"}),
    ("comb", 0.5, {}),
    ("comb", 2.0, {"finger_radius": 0.3}),
    ("letter_a", 0.2, {"criterion": "square"}),
    ("two_parts", 0.5, {"max_width": 3.0}),
    ("holey", 0.1, {}),
    ("star7", 0.15, {"mode": "squeeze"}),
]


@pytest.mark.parametrize("name, d, kw", SEPARATION_CASES)
def test_separated_sites_keep_their_distance_and_are_sound(name, d, kw):
    geom = OBJECTS[name]
    sites = icropt.top_icrs(geom, 4, HALF_ANGLE, certify=False, separation=d, **kw)
    assert len(sites) >= 2, name
    lengths = ring_lengths(sites[0])
    for k, site in enumerate(sites):
        assert site.found and site.value > 0
        assert_gripper_sound(site)  # sampled contact pairs: wrench and cone tests
        if k:
            assert site.value <= sites[k - 1].value  # exactly
            gap = least_site_distance(sites, k)
            L = max(lengths.values())
            assert gap >= d - SEPARATION_RTOL * L, (name, k, gap, d)
            # what it avoided: every earlier region grown by d (up to the inset)
            assert len(site.excluded) == 2 * k
            assert_avoids(site, grown([r for s in sites[:k] for r in s.regions], d, lengths))


@pytest.mark.parametrize("name", ["rectangle", "comb", "letter_a", "two_parts"])
def test_separation_zero_is_the_plain_alternatives(name):
    plain = icropt.top_icrs(OBJECTS[name], 4, HALF_ANGLE, certify=False)
    zero = icropt.top_icrs(OBJECTS[name], 4, HALF_ANGLE, certify=False, separation=0)
    assert [s.value for s in zero] == [s.value for s in plain]
    assert [s.regions for s in zero] == [s.regions for s in plain]
    assert [s.excluded for s in zero] == [s.excluded for s in plain]
    assert_alternatives_consistent(zero)


@pytest.mark.parametrize("criterion", ["area", "square"])
@pytest.mark.parametrize("d", [0.1, 0.4, 1.2])
def test_each_separated_rectangle_alternative_is_exact(criterion, d):
    """The closed-form reference of the rectangle avoiding the earlier regions grown
    by d (grown here, from the returned regions) equals each site's value."""
    sites = icropt.top_icrs(
        RECT_2x1, 5, HALF_ANGLE, criterion=criterion, certify=False, separation=d
    )
    # 1.2 leaves the first site's neighbours 0.14 of the long sides: too short
    assert len(sites) >= (2 if d < 1 else 1)
    lengths = ring_lengths(sites[0])
    for k, site in enumerate(sites):
        taken = grown([r for s in sites[:k] for r in s.regions], d, lengths)
        ref = rectangle_reference(taken, criterion, None)
        assert site.value == pytest.approx(ref, rel=ANALYTIC_RTOL), (k, d)
    # and none further: the reference finds nothing past the last site
    taken = grown([r for s in sites for r in s.regions], d, lengths)
    if len(sites) < 5:
        assert rectangle_reference(taken, criterion, None) <= ZERO_ATOL


def test_separated_alternatives_are_never_beaten_by_a_brute_force_raster():
    geom = OBJECTS["letter_a"]
    obj = icropt.grasp_object(geom)
    sites = icropt.top_icrs(geom, 3, HALF_ANGLE, certify=False, separation=0.3)
    assert len(sites) == 3
    for site in sites[1:]:
        lb = max(
            raster_lower_bound(geom, pair, ALPHA, blocked=site.excluded, n=60)["area"]
            for pair in obj.ring_pairs()
        )
        assert lb <= site.value * (1 + VALUE_RTOL)
        assert lb >= 0.25 * site.value


def test_wrench_sites_no_longer_touch_with_a_separation():
    """Three neighbouring 14.6-long slices of the handle's faces, sites 1 and 2
    touching, without a separation; 40 apart (the handle's width) with one."""
    plain = icropt.top_icrs(WRENCH, 3, HALF_ANGLE, max_width=100.0, certify=False)
    assert min(least_site_distance(plain, k) for k in (1, 2)) <= TOUCH_ATOL
    sites = icropt.top_icrs(WRENCH, 3, HALF_ANGLE, max_width=100.0, certify=False, separation=40.0)
    assert len(sites) == 3
    for k in (1, 2):
        assert least_site_distance(sites, k) >= 40.0 - ARC_ATOL
    for site in sites:
        assert_gripper_sound(site)
        assert site.value == pytest.approx(40.0 * TAN * 40.0 * TAN, rel=ANALYTIC_RTOL)
    # the handle holds no fourth site 40 away from all three
    assert (
        len(icropt.top_icrs(WRENCH, 4, 20.0, max_width=100.0, certify=False, separation=40.0)) == 3
    )


def test_a_separation_longer_than_the_ring_takes_the_whole_ring():
    sites = icropt.top_icrs(OBJECTS["two_parts"], 3, HALF_ANGLE, certify=False, separation=1e6)
    rings = [{r.ring for r in s.regions} for s in sites]
    for k in range(1, len(sites)):
        assert not rings[k] & set().union(*rings[:k])
        whole = {e.ring for e in sites[k].excluded if e.start == 0.0}
        assert set().union(*rings[:k]) <= whole


@pytest.mark.parametrize("bad", [-1.0, -1e-300, float("nan"), float("inf"), "1", None, True])
def test_bad_separation_is_a_parameter_error(bad):
    with pytest.raises(ParameterError, match="separation"):
        icropt.top_icrs(RECT_2x1, 2, HALF_ANGLE, separation=bad)
