"""Unit tests of icropt.width: the opening limit's geometry, against direct distances."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from shapely import get_coordinates
from support import EXACT_RTOL, L_SHAPE, VALUE_RTOL, RECT_2x1, contacts_on_edges

import icropt
from icropt import width
from icropt.errors import ParameterError
from icropt.options import check_options

#: Samples per side of a cell in the brute-force minima.
GRID = 201


def _cells(obj):
    """Every cell (i, j) of ring 0 with itself, as index arrays."""
    n = obj.rings[0].n
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    return i.ravel(), j.ravel()


def _dist(ring, i, s, j, s2):
    p, _ = contacts_on_edges(ring, i, s)
    q, _ = contacts_on_edges(ring, j, s2)
    return np.hypot(*(p - q).T)


def test_corner_margins_are_the_width_minus_the_corner_distances():
    obj = icropt.grasp_object(L_SHAPE)
    ring = obj.rings[0]
    i, j = _cells(obj)
    got = width.corner_margins(ring, ring, i, j, 1.5)
    l1, l2 = ring.edge_lengths[i], ring.edge_lengths[j]
    zero = np.zeros_like(l1)
    for col, (s, s2) in enumerate(((zero, zero), (l1, zero), (zero, l2), (l1, l2))):
        want = 1.5 - _dist(ring, i, s, j, s2)
        np.testing.assert_allclose(got[:, col], want, rtol=0, atol=EXACT_RTOL * 4)


def test_segment_interval_by_hand_and_empty_when_out_of_reach():
    p0, t = np.array([0.0, 0.0]), np.array([1.0, 0.0])
    q = np.array([[1.0, 0.6], [3.0, 1.5], [0.0, -1.0]])
    lo, hi = width.segment_interval(p0, t, q, 1.0)
    # (u - 1)^2 + 0.36 <= 1: u in [0.2, 1.8]; the second point is 1.5 off the line
    np.testing.assert_allclose([lo[0], hi[0]], [0.2, 1.8], rtol=EXACT_RTOL)
    assert lo[1] > hi[1]
    np.testing.assert_allclose([lo[2], hi[2]], [0.0, 0.0], atol=EXACT_RTOL)


def test_segment_interval_agrees_with_sampled_distances():
    rng = np.random.default_rng(7)
    p0 = rng.normal(size=2)
    t = rng.normal(size=2)
    t /= np.hypot(*t)
    q = rng.normal(size=(20, 2))
    W = 1.1
    lo, hi = width.segment_interval(p0, t, q, W, p0 + 3.0 * t)
    u = np.linspace(-4.0, 4.0, 4001)
    d = np.hypot(*(p0[None, None, :] + u[None, :, None] * t - q[:, None, :]).transpose(2, 0, 1))
    inside = d <= W
    claimed = (u[None, :] >= lo[:, None]) & (u[None, :] <= hi[:, None])
    # samples within VALUE_RTOL of an end (the lengths are of order one) may go either way
    near = (
        np.minimum(np.abs(u[None, :] - lo[:, None]), np.abs(u[None, :] - hi[:, None])) < VALUE_RTOL
    )
    assert np.array_equal(inside | near, claimed | near)


def test_beyond_width_is_exact_at_the_limit():
    p, q = np.array([3.0, 4.0]), np.array([0.0, 0.0])
    assert not width.beyond_width(p, q, 5.0)
    assert width.beyond_width(p, q, np.nextafter(5.0, 0.0))
    assert not width.beyond_width(p, q, np.nextafter(5.0, 6.0))


def test_beyond_width_agrees_with_exact_rational_arithmetic():
    rng = np.random.default_rng(11)
    p = rng.uniform(-1.0, 1.0, (300, 2))
    q = rng.uniform(-1.0, 1.0, (300, 2))
    d = np.hypot(*(p - q).T)
    # widths within a few ulps of the distance: hypot alone cannot decide them
    Ws = d * (1.0 + rng.integers(-3, 4, d.shape) * 2.0**-52)
    got = np.array([width.beyond_width(p[k], q[k], Ws[k]) for k in range(d.shape[0])])
    want = []
    for k in range(d.shape[0]):
        dx = Fraction(p[k, 0]) - Fraction(q[k, 0])
        dy = Fraction(p[k, 1]) - Fraction(q[k, 1])
        want.append(dx * dx + dy * dy > Fraction(Ws[k]) ** 2)
    assert got.tolist() == want
    assert 0 < sum(want) < len(want)


def test_corner_cone_encodes_the_squared_margin():
    """``u w - v^2 = W^2 - |p - p'|^2`` with ``u, w`` affine in the contacts."""
    rng = np.random.default_rng(3)
    obj = icropt.grasp_object(L_SHAPE)
    ring = obj.rings[0]
    W = 1.3
    for e1, e2 in [(0, 2), (1, 4), (3, 5), (0, 3)]:
        l1, l2 = ring.edge_lengths[e1], ring.edge_lengths[e2]
        x0, y0 = rng.uniform(0, l1), rng.uniform(0, l2)
        (u0, ux, uy), (w0, wx, wy), (v0, vx, vy) = width.corner_cone(ring, e1, x0, ring, e2, y0, W)
        x, y = rng.uniform(0, l1, 50), rng.uniform(0, l2, 50)
        u = u0 + ux * (x - x0) + uy * (y - y0)
        w = w0 + wx * (x - x0) + wy * (y - y0)
        v = v0 + vx * (x - x0) + vy * (y - y0)
        d = _dist(ring, np.full(50, e1), x, np.full(50, e2), y)
        np.testing.assert_allclose(u * w - v * v, W * W - d * d, rtol=0, atol=VALUE_RTOL)
        # within the limit exactly where the cone holds with u, w >= 0
        ok = (u >= 0) & (w >= 0) & (u * w >= v * v)
        assert np.array_equal(ok, d <= W) or np.all(np.abs(d - W) < VALUE_RTOL)


def _whole_cell_minimum(geometry):
    """``piece_min_distance`` of every whole cell (its box as the piece) of ring 0 with itself."""
    obj = icropt.grasp_object(geometry)
    ring = obj.rings[0]
    i, j = _cells(obj)
    l1, l2 = ring.edge_lengths[i], ring.edge_lengths[j]
    z = np.zeros_like(l1)
    poly = np.stack(
        [np.column_stack(c) for c in ((z, z), (l1, z), (l1, l2), (z, l2))], axis=1
    )  # counter-clockwise boxes, (k, 4, 2)
    return ring, i, j, width.piece_min_distance(ring, ring, i, j, poly, np.full(len(i), 4))


def test_piece_min_distance_of_whole_cells_against_a_sampled_minimum():
    ring, i, j, got = _whole_cell_minimum(RECT_2x1)
    l1, l2 = ring.edge_lengths[i], ring.edge_lengths[j]
    g = np.linspace(0.0, 1.0, GRID)
    gs, gs2 = np.meshgrid(g, g, indexing="ij")
    for k in range(len(i)):
        d = _dist(ring, np.full(gs.size, i[k]), gs.ravel() * l1[k], np.full(gs.size, j[k]),
                  gs2.ravel() * l2[k])  # fmt: skip
        # never above a sample, and no further below than the grid's spacing
        assert got[k] <= d.min() + EXACT_RTOL
        assert got[k] >= d.min() - 2.0 * max(l1[k], l2[k]) / (GRID - 1)
    # the diagonal cells hold p = p': distance 0; facing long sides are 1 apart
    np.testing.assert_array_equal(got[i == j], 0.0)
    facing = (i != j) & (l1 == 2.0) & (l2 == 2.0)
    assert facing.sum() == 2
    np.testing.assert_allclose(got[facing], 1.0, rtol=EXACT_RTOL)


def test_piece_min_distance_where_the_edges_lines_cross_outside_the_cell():
    # L_SHAPE: edge 0 runs (0, 0)-(2, 0), edge 3 (0.7, 0.7)-(0.7, 2); their lines
    # cross at (0.7, 0), 0.7 before edge 3's start: the nearest pair is
    # (0.7, 0)-(0.7, 0.7), 0.7 apart (the sign of s' in the unconstrained
    # minimiser was flipped once, and this cell came out 0)
    ring, i, j, got = _whole_cell_minimum(L_SHAPE)
    k = int(np.flatnonzero((i == 0) & (j == 3))[0])
    assert got[k] == pytest.approx(0.7, rel=VALUE_RTOL)


@pytest.mark.parametrize("W", [1.2, 1.5, 2.1])
def test_width_limit_curve_points_are_exactly_the_width_apart(W):
    obj = icropt.grasp_object(RECT_2x1)
    ring = obj.rings[0]
    curve = width.width_limit_curve(obj, (0, 0), W)
    assert not curve.is_empty
    uv = get_coordinates(curve)
    p, _ = ring.point_at(np.mod(uv[:, 0], ring.length))
    q, _ = ring.point_at(np.mod(uv[:, 1], ring.length))
    np.testing.assert_allclose(np.hypot(*(p - q).T), W, rtol=VALUE_RTOL)


def test_width_limit_curve_is_empty_beyond_the_diameter():
    # the 2 x 1 rectangle's diagonal is sqrt(5): no pair is farther apart
    assert width.width_limit_curve(RECT_2x1, (0, 0), 2.3).is_empty
    assert not width.width_limit_curve(RECT_2x1, (0, 0), 2.2).is_empty


@pytest.mark.parametrize(
    "kw, word",
    [
        ({"max_width": 0.0}, "max_width"),
        ({"max_width": -1.0}, "max_width"),
        ({"max_width": float("nan")}, "max_width"),
        ({"max_width": float("inf")}, "max_width"),
        ({"rings": (0, 1)}, "rings"),
        ({"rings": 0}, "rings"),
    ],
)
def test_width_limit_curve_bad_parameters(kw, word):
    with pytest.raises(ParameterError, match=word):
        width.width_limit_curve(RECT_2x1, **{"rings": (0, 0), "max_width": 1.5, **kw})


#: A square with a square hole: two rings, so a ring number of 1 is in range.
FRAME = "POLYGON ((0 0, 4 0, 4 4, 0 4, 0 0), (1 1, 1 3, 3 3, 3 1, 1 1))"


@pytest.mark.parametrize(
    "rings",
    [(0, 1.0), (0, 1.5), (True, 0), (0, False), (0, -1), ("0", "1"), "01", (0, 1, 0), 1.5],
)
def test_width_limit_curve_checks_rings_as_check_options_does(rings):
    # the same check and message as every solve's options: int(r) used to let
    # 1.0, 1.5, True and "1" through as ring numbers
    with pytest.raises(ParameterError) as expected:
        check_options(20.0, rings=rings)
    with pytest.raises(ParameterError, match="^rings ") as got:
        width.width_limit_curve(FRAME, rings, 1.5)
    assert str(got.value) == str(expected.value)


def test_width_limit_curve_takes_numpy_ring_numbers():
    curve = width.width_limit_curve(FRAME, np.array([0, 1]), 1.5)
    assert curve.equals(width.width_limit_curve(FRAME, (0, 1), 1.5))
    with pytest.raises(ParameterError, match=r"rings must hold ring numbers in 0\.\.1"):
        width.width_limit_curve(FRAME, (0, 2), 1.5)
