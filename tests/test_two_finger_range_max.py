"""Tests of icropt.two_finger.range_max: the vectorised segment tree against a naive maximum."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from icropt.two_finger.range_max import RangeMax

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True, database=None)


def naive(keys, values, lo, hi):
    keys, values = np.asarray(keys), np.asarray(values, dtype=float)
    out = np.full(len(lo), -np.inf)
    for q, (a, b) in enumerate(zip(lo, hi, strict=True)):
        sel = (keys >= a) & (keys < b)
        if sel.any():
            out[q] = values[sel].max()
    return out


@SETTINGS
@given(
    st.lists(st.tuples(st.integers(0, 40), st.floats(-1e6, 1e6, allow_nan=False)), max_size=40),
    st.lists(st.tuples(st.integers(-3, 45), st.integers(-3, 45)), min_size=1, max_size=30),
)
def test_query_is_the_naive_maximum(items, queries):
    keys = np.array([k for k, _ in items], dtype=np.int64)
    values = np.array([v for _, v in items], dtype=float)
    lo = np.array([a for a, _ in queries], dtype=np.int64)
    hi = np.array([b for _, b in queries], dtype=np.int64)
    got = RangeMax(keys, values).query(lo, hi)
    assert got.shape == lo.shape and got.dtype == float
    np.testing.assert_array_equal(got, naive(keys, values, lo, hi))


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 7, 8, 9, 16, 17, 100])
def test_every_range_at_sizes_around_powers_of_two(n):
    rng = np.random.default_rng(n)
    keys = rng.permutation(np.repeat(np.arange(n), 2)[: n + n // 2])
    values = rng.normal(size=keys.shape)
    lo, hi = np.meshgrid(np.arange(-1, n + 2), np.arange(-1, n + 2), indexing="ij")
    lo, hi = lo.ravel(), hi.ravel()
    rm = RangeMax(keys, values)
    np.testing.assert_array_equal(rm.query(lo, hi), naive(keys, values, lo, hi))
    # large keys, as the optimiser's col * nrows + row
    big = keys.astype(np.int64) * (1 << 33) + 5
    rm = RangeMax(big, values)
    got = rm.query(lo * (1 << 33) + 5, hi * (1 << 33) + 5)
    np.testing.assert_array_equal(got, naive(keys, values, lo, hi))


def test_no_keys():
    rm = RangeMax(np.zeros(0, dtype=np.int64), np.zeros(0))
    np.testing.assert_array_equal(rm.query(np.array([0, -5]), np.array([10, 5])), [-np.inf] * 2)


def test_empty_and_reversed_ranges_are_minus_infinity():
    rm = RangeMax(np.array([3, 1, 2, 5, 5, 9]), np.array([1.0, 7.0, 3.0, 2.0, 8.0, 0.0]))
    got = rm.query(np.array([0, 2, 5, 6, 3, 9]), np.array([10, 4, 6, 9, 3, 2]))
    np.testing.assert_array_equal(got, [8.0, 3.0, 8.0, -np.inf, -np.inf, -np.inf])


def test_query_keeps_the_shape_of_2d_queries():
    rm = RangeMax(np.array([3, 1, 2, 5]), np.array([1.0, 7.0, 3.0, 2.0]))
    got = rm.query(np.array([[0, 2], [5, 6]]), np.array([[10, 4], [6, 9]]))
    np.testing.assert_array_equal(got, [[7.0, 3.0], [2.0, -np.inf]])
