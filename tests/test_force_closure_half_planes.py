"""Tests of icropt.force_closure.half_planes: the force-closure condition the solver uses.

The candidate pairs against the normals' angles, their count and their blocks;
the two half-planes of each candidate cell against Nguyen's test
(:func:`icropt.geometric_force_closure`, an independent implementation) at
sampled contacts. ``tests/test_cells.py`` checks the pieces built from them.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from support import objects_with_holes

import icropt
from icropt import shapes
from icropt.force_closure import NONE, SQUEEZE, STRETCH, geometric_force_closure
from icropt.force_closure.half_planes import (
    candidate_pairs,
    count_candidate_pairs,
    edge_tables,
    half_planes,
)

#: Angles (radians) within which a normal pair may or may not count as a candidate.
ANGLE_ATOL = 1e-7
#: Contacts closer than this (times the object's size) to a half-plane's line are not
#: compared: there the two tests may differ by rounding.
LINE_RTOL = 1e-9
#: Contacts sampled per ring pair.
N_SAMPLES = 4000

OBJECTS = {**objects_with_holes(), "rectangle": shapes.rectangle()}


@functools.cache
def grasp_object(name):
    return icropt.grasp_object(OBJECTS[name])


@pytest.mark.parametrize("deg", [0.0, 1.0, 10.0, 20.0, 35.0, 60.0, 85.0])
@pytest.mark.parametrize("name", ["random2", "letter_o", "two_parts", "rectangle"])
def test_count_candidate_pairs(name, deg):
    # no normal pair of these objects lies within rounding of 2 alpha: the count is exact
    obj = grasp_object(name)
    alpha = np.deg2rad(deg)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            r1, r2 = obj.rings[a], obj.rings[b]
            i, j = candidate_pairs(r1, r2, alpha)
            assert count_candidate_pairs(r1, r2, alpha) == len(i), (a, b)


@pytest.mark.parametrize("name", ["random2", "letter_o", "two_parts", "rectangle"])
def test_count_candidate_pairs_near_90_degrees(name):
    # documented: an upper bound, exceeding the exact count only by pairs within
    # rounding of the cones' edges and by same-edge pairs
    obj = grasp_object(name)
    alpha = np.deg2rad(89.99999999)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            r1, r2 = obj.rings[a], obj.rings[b]
            i, j = candidate_pairs(r1, r2, alpha)
            ang = np.arccos(np.clip(-r1.normals @ r2.normals.T, -1, 1))
            edge = np.abs(ang - 2 * alpha) < 0.1 * ANGLE_ATOL
            if a == b:
                np.fill_diagonal(edge, True)
            count = count_candidate_pairs(r1, r2, alpha)
            assert len(i) <= count <= len(i) + edge.sum(), (a, b)
            assert len(i) == np.sum((ang < 2 * alpha) & ~edge)


def test_candidate_pairs_by_edge_range():
    obj = grasp_object("letter_o")
    r1, r2 = obj.rings[0], obj.rings[1]
    alpha = np.deg2rad(30.0)
    i, j = candidate_pairs(r1, r2, alpha)
    parts = [candidate_pairs(r1, r2, alpha, slice(a, a + 7)) for a in range(0, r1.n, 7)]
    np.testing.assert_array_equal(np.concatenate([p[0] for p in parts]), i)
    np.testing.assert_array_equal(np.concatenate([p[1] for p in parts]), j)


@pytest.mark.parametrize("deg", [1.0, 10.0, 20.0, 35.0, 60.0, 85.0])
@pytest.mark.parametrize("name", ["random0", "random2", "letter_a", "letter_o", "two_parts"])
def test_half_planes_agree_with_nguyens_test(name, deg):
    """Squeezing where both half-planes are positive, stretching where both are
    negative, no grasp otherwise; and no grasp on a pair that is not a candidate."""
    obj = grasp_object(name)
    alpha = np.deg2rad(deg)
    rng = np.random.default_rng(int(deg * 10) + len(name))
    margin = LINE_RTOL * obj.scale
    seen = {SQUEEZE: 0, STRETCH: 0, NONE: 0}
    n_candidates = 0
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            r1, r2 = obj.rings[a], obj.rings[b]
            ci, cj = candidate_pairs(r1, r2, alpha)
            n_candidates += ci.shape[0]
            i = rng.integers(0, r1.n, N_SAMPLES)
            j = rng.integers(0, r2.n, N_SAMPLES)
            if ci.shape[0]:  # half the samples on candidate cells
                k = rng.integers(0, ci.shape[0], N_SAMPLES // 2)
                i[: N_SAMPLES // 2], j[: N_SAMPLES // 2] = ci[k], cj[k]
            s = rng.uniform(0.0, 1.0, N_SAMPLES) * r1.edge_lengths[i]
            s2 = rng.uniform(0.0, 1.0, N_SAMPLES) * r2.edge_lengths[j]
            p1 = r1.vertices[i] + s[:, None] * r1.tangents[i]
            p2 = r2.vertices[j] + s2[:, None] * r2.tangents[j]
            kind = geometric_force_closure(p1, r1.normals[i], p2, r2.normals[j], alpha)
            candidate = np.isin(i.astype(np.int64) * r2.n + j, ci.astype(np.int64) * r2.n + cj)
            same = (a == b) & (i == j)
            assert np.all(kind[~candidate & ~same] == NONE), (a, b)
            g1, g2 = half_planes(*edge_tables(r1, r2, alpha), i, j)
            v1 = g1[0] * s + g1[1] * s2 + g1[2]
            v2 = g2[0] * s + g2[1] * s2 + g2[2]
            clear = candidate & (np.abs(v1) > margin) & (np.abs(v2) > margin)
            want = np.where(
                (v1 > 0) & (v2 > 0), SQUEEZE, np.where((v1 < 0) & (v2 < 0), STRETCH, NONE)
            )
            np.testing.assert_array_equal(kind[clear], want[clear])
            for k in seen:
                seen[k] += int(np.sum(want[clear] == k))
    # where there are candidates, both answers were compared
    assert n_candidates == 0 or (seen[NONE] > 0 and seen[SQUEEZE] + seen[STRETCH] > 0), seen
