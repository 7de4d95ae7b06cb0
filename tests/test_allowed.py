"""Unit tests of icropt.allowed: allowed sets, per ring, of arc-length intervals."""

from __future__ import annotations

import numpy as np
import pytest
from support import EXACT_RTOL, U_SHAPE, RECT_2x1, objects_with_holes

import icropt
from icropt import allowed
from icropt.results import BoundaryInterval

#: Points per unit of arc length at which sets are compared by membership.
SAMPLES_PER_UNIT = 997


def _member(a: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Brute force: whether each arc length ``s`` lies in one of the closed intervals ``a``."""
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    return np.any((s[:, None] >= a[None, :, 0]) & (s[:, None] <= a[None, :, 1]), axis=1)


def _random_intervals(rng, length: float, k: int) -> np.ndarray:
    """``k`` random, possibly overlapping, unsorted intervals, some past the ring's ends."""
    start = rng.uniform(-0.2 * length, length, k)
    return np.column_stack([start, start + rng.uniform(0.0, 0.4 * length, k)])


def _samples(length: float) -> np.ndarray:
    """Arc lengths off every interval end (the ends are random, the samples a fixed grid)."""
    n = max(int(SAMPLES_PER_UNIT * length), 10)
    return (np.arange(n) + 0.5) * (length / n)


def _assert_normal(a: np.ndarray, length: float) -> None:
    assert a.ndim == 2 and a.shape[1] == 2
    assert np.all(a[:, 0] < a[:, 1])
    assert np.all(a[1:, 0] > a[:-1, 1])  # sorted and disjoint
    assert np.all(a >= 0.0) and np.all(a <= length)


def test_whole_is_every_ring_and_is_whole():
    obj = icropt.grasp_object(objects_with_holes()["random2"])
    w = allowed.whole(obj)
    assert len(w) == len(obj.rings)
    for ring, a in zip(obj.rings, w, strict=True):
        assert a.tolist() == [[0.0, ring.length]]
    assert allowed.is_whole(obj, w)
    cut = list(w)
    cut[1] = np.array([[0.0, 0.5 * obj.rings[1].length]])
    assert not allowed.is_whole(obj, cut)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_intersect_and_complement_agree_with_membership(seed):
    rng = np.random.default_rng(seed)
    obj = icropt.grasp_object(U_SHAPE)
    L = obj.rings[0].length
    a, b = _random_intervals(rng, L, 4), _random_intervals(rng, L, 5)
    s = _samples(L)
    (both,) = allowed.intersect(obj, (a,), (b,))
    _assert_normal(both, L)
    np.testing.assert_array_equal(_member(both, s), _member(a, s) & _member(b, s))
    comp = allowed.complement(a, L)
    _assert_normal(comp, L)
    np.testing.assert_array_equal(_member(comp, s), ~_member(a, s))


def test_complement_of_nothing_is_the_ring_and_of_the_ring_nothing():
    assert allowed.complement(np.zeros((0, 2)), 3.0).tolist() == [[0.0, 3.0]]
    assert allowed.complement(np.array([[0.0, 3.0]]), 3.0).shape == (0, 2)
    # touching intervals merge: nothing left between them
    assert allowed.complement(np.array([[1.0, 2.0], [0.0, 1.0]]), 3.0).tolist() == [[2.0, 3.0]]


def test_subtract_removes_a_wrapping_stretch_and_keeps_its_ends():
    obj = icropt.grasp_object(RECT_2x1)
    L = obj.rings[0].length  # 6
    taken = [BoundaryInterval(ring=0, start=5.0, length=2.0)]  # [5, 6] and [0, 1]
    (left,) = allowed.subtract(obj, allowed.whole(obj), taken)
    np.testing.assert_allclose(left, [[1.0, 5.0]], rtol=EXACT_RTOL)
    s = _samples(L)
    np.testing.assert_array_equal(_member(left, s), (s >= 1.0) & (s <= 5.0))


@pytest.mark.parametrize("seed", [3, 4])
def test_subtract_agrees_with_membership(seed):
    rng = np.random.default_rng(seed)
    obj = icropt.grasp_object(U_SHAPE)
    L = obj.rings[0].length
    base = _random_intervals(rng, L, 3)
    starts, lengths = rng.uniform(0.0, L, 3), rng.uniform(0.0, 0.3 * L, 3)
    taken = [
        BoundaryInterval(ring=0, start=float(s), length=float(n))
        for s, n in zip(starts, lengths, strict=True)
    ]
    (left,) = allowed.subtract(obj, (base,), taken)
    s = _samples(L)
    gone = np.zeros(s.shape, dtype=bool)
    for st, n in zip(starts, lengths, strict=True):
        # strictly inside the stretch, modulo the ring (the ends stay allowed)
        gone |= (np.mod(s - st, L) > 0.0) & (np.mod(s - st, L) < n)
    np.testing.assert_array_equal(_member(left, s), _member(base, s) & ~gone)


def test_boundary_intervals_join_across_the_first_vertex():
    obj = icropt.grasp_object(RECT_2x1)
    L = obj.rings[0].length
    sets = (np.array([[0.0, 1.0], [2.0, 3.0], [5.0, L]]),)
    got = allowed.as_boundary_intervals(obj, sets)
    assert [(b.ring, b.start, b.length) for b in got] == [(0, 2.0, 1.0), (0, 5.0, 2.0)]
    total = sum(b.length for b in got)
    assert total == pytest.approx(float(np.sum(np.diff(sets[0], axis=1))), rel=EXACT_RTOL)


def test_boundary_intervals_of_a_two_piece_wrap_and_of_nothing():
    obj = icropt.grasp_object(RECT_2x1)
    L = obj.rings[0].length
    got = allowed.as_boundary_intervals(obj, (np.array([[0.0, 0.5], [4.0, L]]),))
    assert [(b.start, b.length) for b in got] == [(4.0, 2.5)]
    assert allowed.as_boundary_intervals(obj, (np.zeros((0, 2)),)) == ()
