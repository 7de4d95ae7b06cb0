"""Tests of icropt.force_closure: the geometric and the wrench-space tests, friction input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import icropt
from icropt import shapes
from icropt.errors import ParameterError
from icropt.force_closure import (
    NONE,
    SQUEEZE,
    STRETCH,
    friction_half_angle,
    geometric_force_closure,
    wrench_force_closure,
)

#: Random grasps whose angles lie closer than this (radians) to a cone edge are not judged.
ANGLE_MARGIN = 1e-7


def unit(theta):
    theta = np.asarray(theta, dtype=float)
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def wrap(a):
    return np.mod(a + np.pi, 2 * np.pi) - np.pi


def random_grasps(rng, alpha, k):
    """Contact pairs near the force-closure boundary, with their analytic kind.

    The directions of d = p2 - p1 and of the normals are drawn so that the angle
    of +-d to n1 and of -+d to n2 are within 2 alpha of zero: about half the
    grasps are force closure, the rest fail on one side or the other.
    """
    p1 = rng.uniform(-3, 3, (k, 2))
    th1 = rng.uniform(-np.pi, np.pi, k)
    side = rng.choice([1.0, -1.0], k)  # +1: squeeze-like, -1: stretch-like
    a1 = rng.uniform(-2, 2, k) * alpha  # angle of side*d to n1
    a2 = rng.uniform(-2, 2, k) * alpha  # angle of -side*d to n2
    phi = th1 + a1 + np.where(side > 0, 0.0, np.pi)  # direction of d
    r = rng.uniform(0.01, 4.0, k)
    p2 = p1 + r[:, None] * unit(phi)
    th2 = phi + np.where(side > 0, np.pi, 0.0) - a2
    n1, n2 = unit(th1), unit(th2)
    kind, margin = analytic_kind(p1, n1, p2, n2, alpha)
    if alpha < np.pi / 4:  # then the intended kind is the kind
        closes = (np.abs(a1) < alpha) & (np.abs(a2) < alpha)
        intended = np.where(closes, np.where(side > 0, SQUEEZE, STRETCH), NONE)
        judged = margin > ANGLE_MARGIN
        np.testing.assert_array_equal(kind[judged], intended[judged])
    return p1, n1, p2, n2, kind, margin


def uniform_grasps(rng, k):
    p1 = rng.uniform(-1, 1, (k, 2))
    p2 = rng.uniform(-1, 1, (k, 2))
    n1 = unit(rng.uniform(-np.pi, np.pi, k))
    n2 = unit(rng.uniform(-np.pi, np.pi, k))
    return p1, n1, p2, n2


def analytic_kind(p1, n1, p2, n2, alpha):
    """Kind from the angles, by arctan2 (a third, angle-based computation), and its margin."""
    d = p2 - p1
    phi = np.arctan2(d[:, 1], d[:, 0])
    t1 = np.arctan2(n1[:, 1], n1[:, 0])
    t2 = np.arctan2(n2[:, 1], n2[:, 0])
    sq1, sq2 = np.abs(wrap(phi - t1)), np.abs(wrap(phi + np.pi - t2))
    st1, st2 = np.abs(wrap(phi + np.pi - t1)), np.abs(wrap(phi - t2))
    kind = np.where(
        (sq1 < alpha) & (sq2 < alpha),
        SQUEEZE,
        np.where((st1 < alpha) & (st2 < alpha), STRETCH, NONE),
    )
    margin = np.min(np.abs(np.stack([sq1, sq2, st1, st2]) - alpha), axis=0)
    return kind, margin


# ---------------------------------------------------------------- agreement


@pytest.mark.parametrize("deg", [1.0, 5.0, 10.0, 20.0, 35.0, 45.0, 60.0, 80.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_tests_agree_on_random_grasps(deg, seed):
    rng = np.random.default_rng(seed)
    alpha = np.deg2rad(deg)
    p1, n1, p2, n2, kind, margin = random_grasps(rng, alpha, 20_000)
    geo = geometric_force_closure(p1, n1, p2, n2, alpha)
    wr = wrench_force_closure(p1, n1, p2, n2, alpha)
    judged = margin > ANGLE_MARGIN
    assert judged.mean() > 0.99
    np.testing.assert_array_equal(geo[judged], kind[judged])
    np.testing.assert_array_equal(wr[judged], kind[judged] != NONE)
    # the sample is meaningful: both kinds and failures occur often
    for k in (SQUEEZE, STRETCH, NONE):
        assert (kind == k).mean() > 0.05


@pytest.mark.parametrize("deg", [10.0, 30.0, 70.0])
def test_tests_agree_on_uniform_grasps(deg):
    rng = np.random.default_rng(7)
    alpha = np.deg2rad(deg)
    p1, n1, p2, n2 = uniform_grasps(rng, 50_000)
    kind, margin = analytic_kind(p1, n1, p2, n2, alpha)
    judged = margin > ANGLE_MARGIN
    geo = geometric_force_closure(p1, n1, p2, n2, alpha)
    wr = wrench_force_closure(p1, n1, p2, n2, alpha)
    np.testing.assert_array_equal(geo[judged], kind[judged])
    np.testing.assert_array_equal(wr[judged], (geo != NONE)[judged])
    assert (kind != NONE).sum() > 50


@settings(max_examples=200, deadline=None, database=None)
@given(
    st.floats(0.5, 85.0),
    st.floats(-np.pi, np.pi),
    st.floats(-1.99, 1.99),
    st.floats(-1.99, 1.99),
    st.booleans(),
    st.floats(1e-3, 1e3),
)
def test_tests_agree_property(deg, th1, f1, f2, squeeze, r):
    alpha = np.deg2rad(deg)
    a1, a2 = f1 * alpha, f2 * alpha
    if min(abs(abs(a1) - alpha), abs(abs(a2) - alpha)) < ANGLE_MARGIN:
        return
    phi = th1 + a1 + (0.0 if squeeze else np.pi)
    p1 = np.array([0.3, -0.2])
    p2 = p1 + r * unit(phi)
    n1 = unit(th1)
    n2 = unit(phi + (np.pi if squeeze else 0.0) - a2)
    kind, margin = analytic_kind(p1[None], n1[None], p2[None], n2[None], alpha)
    if margin[0] < ANGLE_MARGIN:
        return
    if deg < 45.0:
        closes = abs(a1) < alpha and abs(a2) < alpha
        assert kind[0] == ((SQUEEZE if squeeze else STRETCH) if closes else NONE)
    assert geometric_force_closure(p1, n1, p2, n2, alpha) == kind[0]
    assert bool(wrench_force_closure(p1, n1, p2, n2, alpha)) == (kind[0] != NONE)


@settings(max_examples=100, deadline=None, database=None)
@given(
    st.integers(0, 2**32 - 1),
    st.floats(-np.pi, np.pi),
    st.floats(0.01, 100.0),
    st.floats(-10, 10),
    st.floats(-10, 10),
)
def test_invariant_under_similarity_and_finger_swap(seed, rot, scale, tx, ty):
    rng = np.random.default_rng(seed)
    alpha = np.deg2rad(25.0)
    p1, n1, p2, n2, _, margin = random_grasps(rng, alpha, 200)
    keep = margin > 1e-6
    R = np.array([[np.cos(rot), -np.sin(rot)], [np.sin(rot), np.cos(rot)]])

    def move(p):
        return scale * p @ R.T + np.array([tx, ty])

    base_g = geometric_force_closure(p1, n1, p2, n2, alpha)
    base_w = wrench_force_closure(p1, n1, p2, n2, alpha)
    moved_g = geometric_force_closure(move(p1), n1 @ R.T, move(p2), n2 @ R.T, alpha)
    moved_w = wrench_force_closure(move(p1), n1 @ R.T, move(p2), n2 @ R.T, alpha)
    np.testing.assert_array_equal(moved_g[keep], base_g[keep])
    np.testing.assert_array_equal(moved_w[keep], base_w[keep])
    np.testing.assert_array_equal(geometric_force_closure(p2, n2, p1, n1, alpha), base_g)
    np.testing.assert_array_equal(wrench_force_closure(p2, n2, p1, n1, alpha)[keep], base_w[keep])


def test_vectorised_over_leading_axes():
    rng = np.random.default_rng(3)
    alpha = np.deg2rad(30.0)
    p1, n1, p2, n2, kind, _ = random_grasps(rng, alpha, 24)
    shape = (2, 3, 4)
    args = [a.reshape(*shape, 2) for a in (p1, n1, p2, n2)]
    geo = geometric_force_closure(*args, alpha)
    wr = wrench_force_closure(*args, alpha)
    assert geo.shape == shape and wr.shape == shape
    np.testing.assert_array_equal(geo.ravel(), geometric_force_closure(p1, n1, p2, n2, alpha))
    np.testing.assert_array_equal(wr.ravel(), wrench_force_closure(p1, n1, p2, n2, alpha))
    # one grasp: 0-d results
    assert geometric_force_closure(p1[0], n1[0], p2[0], n2[0], alpha).shape == ()
    assert wrench_force_closure(p1[0], n1[0], p2[0], n2[0], alpha).shape == ()


# ---------------------------------------------------------------- known cases


def contacts(obj, ring, u):
    p, n = obj.rings[ring].point_at(np.asarray(u, dtype=float))
    return p, n


# arc lengths: bottom 0-2, right 2-3, top 3-5, left 5-6
RECT = icropt.grasp_object(shapes.rectangle(2.0, 1.0))


@pytest.mark.parametrize("deg", [5.0, 20.0, 44.0])
def test_rectangle_antipodal_contacts_squeeze(deg):
    alpha = np.deg2rad(deg)
    # right edge at height 0.5 and left edge at height 0.5; bottom and top at x = 1
    p1, n1 = contacts(RECT, 0, [2.5, 0.5, 1.0])
    p2, n2 = contacts(RECT, 0, [5.5, 4.5, 4.0])
    np.testing.assert_allclose(p1, [(2, 0.5), (0.5, 0), (1, 0)])
    np.testing.assert_allclose(p2, [(0, 0.5), (0.5, 1), (1, 1)])
    np.testing.assert_array_equal(geometric_force_closure(p1, n1, p2, n2, alpha), SQUEEZE)
    assert wrench_force_closure(p1, n1, p2, n2, alpha).all()


def test_rectangle_offset_contacts_at_the_cone_edge():
    alpha = np.deg2rad(20.0)
    t = np.tan(alpha)
    # right edge at y = 0.1; left edge at y = 0.1 + 2 t (1 -+ 1e-6)
    for factor, closes in ((1 - 1e-6, True), (1 + 1e-6, False)):
        p1, n1 = contacts(RECT, 0, [2.1])
        p2, n2 = contacts(RECT, 0, [6.0 - 0.1 - 2 * t * factor])
        assert bool(wrench_force_closure(p1, n1, p2, n2, alpha)[0]) == closes
        assert (geometric_force_closure(p1, n1, p2, n2, alpha)[0] == SQUEEZE) == closes


@pytest.mark.parametrize("deg", [10.0, 30.0, 44.9])
def test_rectangle_perpendicular_edges_never_close(deg):
    alpha = np.deg2rad(deg)
    rng = np.random.default_rng(11)
    u1 = rng.uniform(0.0, 2.0, 5000)  # bottom edge
    for lo, hi in ((2.0, 3.0), (5.0, 6.0)):  # right and left edges
        u2 = rng.uniform(lo, hi, 5000)
        p1, n1 = contacts(RECT, 0, u1)
        p2, n2 = contacts(RECT, 0, u2)
        assert not wrench_force_closure(p1, n1, p2, n2, alpha).any()
        assert (geometric_force_closure(p1, n1, p2, n2, alpha) == NONE).all()


def test_perpendicular_edges_close_beyond_45_degrees():
    # fingers near the corner (2, 0), at equal distance from it: d at 45 degrees to both normals
    p1, n1 = contacts(RECT, 0, [1.9])
    p2, n2 = contacts(RECT, 0, [2.1])
    assert not wrench_force_closure(p1, n1, p2, n2, np.deg2rad(44.9))[0]
    assert wrench_force_closure(p1, n1, p2, n2, np.deg2rad(45.1))[0]
    assert geometric_force_closure(p1, n1, p2, n2, np.deg2rad(45.1))[0] == SQUEEZE


def test_stretch_grasp_inside_a_hole():
    obj = icropt.grasp_object(shapes.two_parts())
    hole = obj.rings[2]  # square hole [3.5, 4.5]^2 of the second part
    assert hole.kind == "hole"
    # points on the hole's left and right sides, at mid height
    left = np.array([3.5, 1.0])
    right = np.array([4.5, 1.0])
    s = np.array([float(hole.arc[k] + 0.5 * hole.edge_lengths[k]) for k in range(4)])
    pts, nrm = hole.point_at(s)
    il = int(np.argmin(np.hypot(*(pts - left).T)))
    ir = int(np.argmin(np.hypot(*(pts - right).T)))
    np.testing.assert_allclose(pts[il], left)
    np.testing.assert_allclose(pts[ir], right)
    # into the material, away from the hole
    np.testing.assert_allclose(nrm[il], (-1, 0), atol=1e-15)
    for deg in (5.0, 20.0):
        alpha = np.deg2rad(deg)
        assert geometric_force_closure(pts[il], nrm[il], pts[ir], nrm[ir], alpha) == STRETCH
        assert wrench_force_closure(pts[il], nrm[il], pts[ir], nrm[ir], alpha)
        # hole top against bottom, too
        it = int(np.argmax(pts[:, 1]))
        ib = int(np.argmin(pts[:, 1]))
        assert geometric_force_closure(pts[it], nrm[it], pts[ib], nrm[ib], alpha) == STRETCH
        assert wrench_force_closure(pts[it], nrm[it], pts[ib], nrm[ib], alpha)
    # the wall between the outer edge x = 3 and the hole edge x = 3.5 is squeezed
    p_out, n_out = contacts(obj, 1, [7.0])  # ring 1 runs (3,0)->(5,0)->(5,2)->(3,2): left side
    np.testing.assert_allclose(p_out[0], (3.0, 1.0))
    alpha = np.deg2rad(10.0)
    assert geometric_force_closure(p_out[0], n_out[0], pts[il], nrm[il], alpha) == SQUEEZE
    assert wrench_force_closure(p_out[0], n_out[0], pts[il], nrm[il], alpha)


def test_alpha_zero_never_closes():
    rng = np.random.default_rng(5)
    p1, n1, p2, n2, _, _ = random_grasps(rng, np.deg2rad(10.0), 5000)
    assert (geometric_force_closure(p1, n1, p2, n2, 0.0) == NONE).all()
    assert not wrench_force_closure(p1, n1, p2, n2, 0.0).any()
    # not even exactly antipodal contacts
    p1, n1 = contacts(RECT, 0, [2.5])
    p2, n2 = contacts(RECT, 0, [5.5])
    assert geometric_force_closure(p1, n1, p2, n2, 0.0)[0] == NONE
    assert not wrench_force_closure(p1, n1, p2, n2, 0.0)[0]
    assert geometric_force_closure(p1, n1, p2, n2, 1e-6)[0] == SQUEEZE
    assert wrench_force_closure(p1, n1, p2, n2, 1e-6)[0]


def test_coincident_contacts_never_close():
    p = np.array([1.0, 1.0])
    n1, n2 = np.array([0.0, 1.0]), np.array([0.0, -1.0])
    assert geometric_force_closure(p, n1, p, n2, 0.5) == NONE
    assert not wrench_force_closure(p, n1, p, n2, 0.5)


def test_same_side_normals_never_close():
    # both normals along d: equilibrium needs opposite forces
    p1, p2 = np.array([0.0, 0.0]), np.array([1.0, 0.0])
    n = np.array([1.0, 0.0])
    assert geometric_force_closure(p1, n, p2, n, 1.0) == NONE
    assert not wrench_force_closure(p1, n, p2, n, 1.0)


# ---------------------------------------------------------------- friction_half_angle


def test_friction_half_angle_conversions():
    assert friction_half_angle() == pytest.approx(np.deg2rad(20.0), rel=1e-15)
    assert friction_half_angle(35.0) == pytest.approx(np.deg2rad(35.0), rel=1e-15)
    assert friction_half_angle(half_angle_deg=0) == 0.0
    assert friction_half_angle(mu=0.0) == 0.0
    assert friction_half_angle(mu=1.0) == pytest.approx(np.pi / 4, rel=1e-15)
    assert friction_half_angle(mu=np.tan(np.deg2rad(20.0))) == pytest.approx(
        np.deg2rad(20.0), rel=1e-14
    )
    assert friction_half_angle(mu=1e9) < np.pi / 2
    assert friction_half_angle(89.999) < np.pi / 2
    for value in (np.float32(20.0), np.int64(20), 20):
        assert friction_half_angle(value) == pytest.approx(np.deg2rad(20.0), rel=1e-7)
    assert friction_half_angle(mu=np.float64(0.5)) == pytest.approx(np.arctan(0.5))
    assert isinstance(friction_half_angle(mu=np.int64(1)), float)


@settings(max_examples=100, deadline=None, database=None)
@given(st.floats(0.0, 89.9))
def test_friction_half_angle_round_trip(deg):
    a = friction_half_angle(deg)
    assert friction_half_angle(mu=np.tan(a)) == pytest.approx(a, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"half_angle_deg": 20.0, "mu": 0.3}, "either half_angle_deg or mu, not both"),
        ({"half_angle_deg": 0.0, "mu": 0.0}, "not both"),
        ({"half_angle_deg": 90.0}, r"half_angle_deg must lie in \[0, 90\), got 90"),
        ({"half_angle_deg": -1.0}, r"half_angle_deg must lie in \[0, 90\)"),
        ({"half_angle_deg": 120}, r"half_angle_deg must lie in \[0, 90\)"),
        ({"half_angle_deg": float("nan")}, r"half_angle_deg must lie in \[0, 90\), got nan"),
        ({"half_angle_deg": float("inf")}, r"half_angle_deg must lie in \[0, 90\)"),
        ({"mu": -0.1}, "mu must be finite and >= 0, got -0.1"),
        ({"mu": float("nan")}, "mu must be finite and >= 0, got nan"),
        ({"mu": float("inf")}, "mu must be finite and >= 0"),
        ({"mu": np.float64(-1.0)}, "mu must be finite and >= 0"),
        ({"half_angle_deg": "20"}, "half_angle_deg must be a number, got '20'"),
        ({"half_angle_deg": [20.0]}, "half_angle_deg must be a number"),
        ({"half_angle_deg": True}, "half_angle_deg must be a number, got True"),
        ({"half_angle_deg": 20 + 0j}, "half_angle_deg must be a number"),
        ({"mu": "0.3"}, "mu must be a number, got '0.3'"),
        ({"mu": False}, "mu must be a number, got False"),
        ({"mu": np.array([0.3])}, "mu must be a number"),
    ],
)
def test_friction_half_angle_errors(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        friction_half_angle(**kwargs)


def test_parameter_error_is_icr_and_value_error():
    with pytest.raises(icropt.ICRError):
        friction_half_angle(mu=-1.0)
    with pytest.raises(ValueError):
        friction_half_angle(95.0)
