"""Unit tests of icropt.two_finger.margin: the largest square in G centred at a grasp."""

from __future__ import annotations

import numpy as np
import pytest
from support import U_SHAPE, VALUE_RTOL, RECT_2x1, config_space, in_g_at_arc

import icropt
from icropt.two_finger.margin import centred_square

HALF_ANGLE = 20.0
ALPHA = float(np.deg2rad(HALF_ANGLE))
#: Samples along the boundary of a square slightly larger than the margin's.
PERIMETER_SAMPLES = 4001


def _arc_of(obj, point) -> float:
    """Arc length along ring 0 of a boundary point (input coordinates)."""
    ring = obj.rings[0]
    p = obj.to_local(np.asarray(point, dtype=float))
    rel = p - ring.vertices
    s = np.clip(np.einsum("ij,ij->i", rel, ring.tangents), 0.0, ring.edge_lengths)
    dist = np.hypot(*(p - ring.vertices - s[:, None] * ring.tangents).T)
    k = int(np.argmin(dist))
    assert dist[k] < 1e-12
    return float(ring.arc[k] + s[k])


def _margin(geometry, s1: float, s2: float) -> float:
    """``centred_square`` at arc lengths ``s1 < s2`` of ring 0 (extended coordinates)."""
    sp = config_space(geometry, (0, 0), HALF_ANGLE)
    L = sp.cells.ring1.length
    u = s1 + L if s1 < L / 2 else s1
    return centred_square(sp, u, s2 + (u - s1), 0.5 * L)


def _margin_at(geometry, p1, p2) -> float:
    obj = icropt.grasp_object(geometry)
    s1, s2 = sorted((_arc_of(obj, p1), _arc_of(obj, p2)))
    return _margin(geometry, s1, s2)


def test_short_sides_of_the_rectangle_by_hand():
    # contacts 2 apart on the short sides: |y1 - y2| <= 2 tan(alpha), so r = tan(alpha)
    got = _margin_at(RECT_2x1, (2.0, 0.5), (0.0, 0.5))
    assert got == pytest.approx(np.tan(ALPHA), rel=VALUE_RTOL)


def test_long_sides_of_the_rectangle_by_hand():
    # contacts 1 apart on the long sides: |x1 - x2| <= tan(alpha), so r = tan(alpha) / 2
    got = _margin_at(RECT_2x1, (1.0, 0.0), (1.0, 1.0))
    assert got == pytest.approx(0.5 * np.tan(ALPHA), rel=VALUE_RTOL)


def test_an_off_centre_grasp_is_bounded_by_its_cone_slack():
    # y1 = 0.6, y2 = 0.5: the square fits while 0.1 + 2 r <= 2 tan(alpha)
    got = _margin_at(RECT_2x1, (2.0, 0.6), (0.0, 0.5))
    assert got == pytest.approx(np.tan(ALPHA) - 0.05, rel=VALUE_RTOL)


def test_a_grasp_that_is_not_force_closure_has_no_margin():
    # perpendicular sides never hold at 20 degrees; neither do contacts far off the normal
    assert _margin_at(RECT_2x1, (1.0, 0.0), (2.0, 0.5)) == 0.0
    assert _margin_at(RECT_2x1, (2.0, 0.95), (0.0, 0.05)) == 0.0


@pytest.mark.parametrize("seed", [0, 1])
def test_random_grasps_against_sampled_squares(seed):
    rng = np.random.default_rng(seed)
    obj = icropt.grasp_object(U_SHAPE)
    L = obj.rings[0].length
    s = np.sort(rng.uniform(0.0, L, (400, 2)), axis=1)
    s = s[in_g_at_arc(obj, (0, 0), ALPHA, s[:, 0], s[:, 1])][:4]
    assert s.shape[0] == 4
    t = np.linspace(-1.0, 1.0, 41)
    gx, gy = (g.ravel() for g in np.meshgrid(t, t, indexing="ij"))
    q = np.linspace(-1.0, 1.0, PERIMETER_SAMPLES)
    one = np.ones_like(q)
    px = np.concatenate([q, q, -one, one])
    py = np.concatenate([-one, one, q, q])
    for s1, s2 in s:
        r = _margin(U_SHAPE, s1, s2)
        assert r > 0
        inner = 0.999 * r
        assert np.all(in_g_at_arc(obj, (0, 0), ALPHA, s1 + inner * gx, s2 + inner * gy))
        outer = 1.02 * r
        assert not np.all(in_g_at_arc(obj, (0, 0), ALPHA, s1 + outer * px, s2 + outer * py))


def test_the_margin_is_symmetric_in_the_rectangle_s_mirror():
    # the grasp mirrored in the line y = 0.5 has the same margin
    a = _margin_at(RECT_2x1, (2.0, 0.6), (0.0, 0.45))
    b = _margin_at(RECT_2x1, (2.0, 0.4), (0.0, 0.55))
    assert a > 0
    assert a == pytest.approx(b, rel=VALUE_RTOL)
