"""Tests of icropt.three_finger._closure: the triple test against an independent LP."""

from __future__ import annotations

import numpy as np
import pytest
from support_three_finger import lp_force_closure, plane_force_closure

from icropt.three_finger._closure import (
    CONE_SHRINK,
    TRIPLES,
    certified,
    cone_rays,
    dependences,
    point_force_closure,
)

#: Half-angles (degrees) of the agreement tests.
ANGLES = (10.0, 20.0, 40.0)
#: Cases whose LP answer changes within this angle (radians) are not judged.
MARGIN = 1e-4


def strict_point(points, normals, alpha):
    """The strict test on single grasps (a box of zero size)."""
    k = points.shape[0]
    g = np.empty((k, 6, 2))
    for m in range(3):
        for s in range(2):
            slot = 2 * m + s
            g[:, slot] = cone_rays(normals[:, m], alpha - CONE_SHRINK * (slot + 1))[:, s]
    p = np.repeat(points, 2, axis=1)
    tau = p[..., 0] * g[..., 1] - p[..., 1] * g[..., 0]
    return certified(g, tau, tau)[0]


def random_grasps(seed: int, k: int):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1, 1, size=(k, 3, 2))
    ang = rng.uniform(0, 2 * np.pi, size=(k, 3))
    normals = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    return points, normals


def test_dependences_sum_to_zero():
    rng = np.random.default_rng(1)
    ang = rng.uniform(0, 2 * np.pi, size=(50, 6))
    g = np.stack([np.cos(ang), np.sin(ang)], axis=-1)
    lam = dependences(g)
    total = np.einsum("kta,ktad->ktd", lam, g[:, TRIPLES])
    assert np.abs(total).max() < 1e-14


@pytest.mark.parametrize("deg", ANGLES)
def test_point_tests_agree_with_the_lp(deg):
    alpha = np.deg2rad(deg)
    points, normals = random_grasps(int(deg), 160)
    lib = point_force_closure(points, normals, alpha)
    strict = strict_point(points, normals, alpha)
    judged = fc = 0
    for k in range(points.shape[0]):
        inner = lp_force_closure(points[k], normals[k], alpha - MARGIN)
        outer = lp_force_closure(points[k], normals[k], alpha + MARGIN)
        if inner != outer:
            continue
        judged += 1
        fc += inner
        assert lib[k] == inner, (k, inner)
        assert strict[k] == inner, (k, inner)
    assert judged > 150 and 10 < fc < judged - 10  # both answers occur


def test_strict_implies_liberal():
    points, normals = random_grasps(7, 2000)
    alpha = np.deg2rad(25)
    assert not np.any(
        strict_point(points, normals, alpha) & ~point_force_closure(points, normals, alpha)
    )


def test_parallel_edges_two_finger_grasp_is_certified():
    # a squeeze across two exactly parallel edges, the third finger anywhere:
    # its rays are exactly antiparallel in the geometry, not in the test
    points = np.array([[[0.0, 0.1], [2.0, 0.0], [1.0, 1.0]]])
    normals = np.array([[[1.0, 0.0], [-1.0, 0.0], [0.0, -1.0]]])
    alpha = np.deg2rad(20)
    assert lp_force_closure(points[0], normals[0], alpha)
    assert strict_point(points, normals, alpha)[0]
    assert point_force_closure(points, normals, alpha)[0]


def test_three_point_bending_is_force_closure():
    # two fingers below, one above between them: the normals alone balance
    points = np.array([[[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]]])
    normals = np.array([[[0.0, 1.0], [0.0, 1.0], [0.0, -1.0]]])
    for deg in (1.0, 20.0):
        assert strict_point(points, normals, np.deg2rad(deg))[0]
    outside = points.copy()
    outside[0, 2, 0] = 3.0  # the upper finger beyond both lower ones
    assert not lp_force_closure(outside[0], normals[0], np.deg2rad(5))
    assert not point_force_closure(outside, normals, np.deg2rad(5))[0]


def test_plane_test_agrees_with_the_lp():
    # the tests' vectorised check of regions, itself checked against the LP
    alpha = np.deg2rad(20)
    points, normals = random_grasps(11, 120)
    plane = plane_force_closure(points, normals, alpha)
    for k in range(points.shape[0]):
        inner = lp_force_closure(points[k], normals[k], alpha - MARGIN)
        outer = lp_force_closure(points[k], normals[k], alpha + MARGIN)
        if inner == outer:
            assert plane[k] == inner, k
