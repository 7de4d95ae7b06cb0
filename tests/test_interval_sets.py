"""Tests of icropt.interval_sets: grouped integer interval sets against Python sets."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from icropt.interval_sets import (
    SORT_QUERIES_MIN,
    intersect,
    merge,
    ragged_ranges,
    search,
    unique,
)

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True, database=None)

#: Intervals as (group, lo, length - 1): small groups and rows, so that they overlap often.
INTERVALS = st.lists(
    st.tuples(st.integers(0, 4), st.integers(0, 30), st.integers(0, 6)), max_size=25
)


def arrays(intervals):
    g = np.array([a for a, _, _ in intervals], dtype=np.int64)
    lo = np.array([b for _, b, _ in intervals], dtype=np.int64)
    hi = lo + np.array([c for _, _, c in intervals], dtype=np.int64)
    return g, lo, hi


def points(g, lo, hi) -> set:
    """The (group, x) points of a list of intervals."""
    return {(int(a), x) for a, b, c in zip(g, lo, hi, strict=True) for x in range(b, c + 1)}


def check_grouped_set(g, lo, hi):
    """Sorted by (group, lo), lo <= hi, disjoint and not adjacent within a group."""
    for a in (g, lo, hi):
        assert a.dtype == np.int64 and a.ndim == 1
    assert g.shape == lo.shape == hi.shape
    assert np.all(lo <= hi)
    same = g[1:] == g[:-1]
    assert np.all((g[1:] > g[:-1]) | same)
    assert np.all(lo[1:][same] > hi[:-1][same] + 1)


@SETTINGS
@given(INTERVALS)
def test_merge_is_the_union(intervals):
    g, lo, hi = arrays(intervals)
    out = merge(g, lo, hi)
    check_grouped_set(*out)
    assert points(*out) == points(g, lo, hi)
    # merging a merged set changes nothing
    again = merge(*out)
    for a, b in zip(again, out, strict=True):
        np.testing.assert_array_equal(a, b)


@SETTINGS
@given(INTERVALS)
def test_merge_ignores_the_order(intervals):
    g, lo, hi = arrays(intervals)
    order = np.random.default_rng(len(intervals)).permutation(len(intervals))
    for a, b in zip(merge(g, lo, hi), merge(g[order], lo[order], hi[order]), strict=True):
        np.testing.assert_array_equal(a, b)


def test_merge_joins_adjacent_intervals_only_within_a_group():
    g, lo, hi = merge(np.array([0, 0, 1, 0]), np.array([0, 4, 0, 9]), np.array([3, 7, 2, 12]))
    np.testing.assert_array_equal(g, [0, 0, 1])
    np.testing.assert_array_equal(lo, [0, 9, 0])
    np.testing.assert_array_equal(hi, [7, 12, 2])
    # the end of one group's last interval never joins the next group's first
    g, lo, hi = merge(np.array([0, 1]), np.array([5, 0]), np.array([9, 3]))
    np.testing.assert_array_equal(g, [0, 1])
    np.testing.assert_array_equal(hi, [9, 3])


def test_merge_of_nothing():
    out = merge(np.zeros(0, int), np.zeros(0, int), np.zeros(0, int))
    assert all(a.shape == (0,) and a.dtype == np.int64 for a in out)


@SETTINGS
@given(INTERVALS, INTERVALS)
def test_intersect_is_the_intersection(a, b):
    sa, sb = merge(*arrays(a)), merge(*arrays(b))
    out = intersect(sa, sb)
    check_grouped_set(*out)
    assert points(*out) == points(*sa) & points(*sb)
    # symmetric, and the identity on one set
    for x, y in zip(intersect(sb, sa), out, strict=True):
        np.testing.assert_array_equal(x, y)
    for x, y in zip(intersect(sa, sa), sa, strict=True):
        np.testing.assert_array_equal(x, y)


def test_intersect_with_nothing():
    a = merge(np.array([0, 2]), np.array([1, 5]), np.array([4, 8]))
    empty = tuple(np.zeros(0, dtype=np.int64) for _ in range(3))
    for out in (intersect(a, empty), intersect(empty, a)):
        assert all(x.shape == (0,) and x.dtype == np.int64 for x in out)


def test_intersect_splits_across_intervals():
    a = (np.array([0, 1]), np.array([0, 0]), np.array([10, 10]))
    b = (np.array([0, 0, 1]), np.array([2, 6, 11]), np.array([3, 12, 12]))
    g, lo, hi = intersect(a, b)
    np.testing.assert_array_equal(g, [0, 0])
    np.testing.assert_array_equal(lo, [2, 6])
    np.testing.assert_array_equal(hi, [3, 10])


@SETTINGS
@given(st.lists(st.integers(-(2**40), 2**40), max_size=60), st.booleans())
def test_unique_is_numpys(values, small):
    x = np.array(values, dtype=np.int64)
    if small:
        x = x % 7
    u, first = unique(x, return_index=True)
    want_u, want_first = np.unique(x, return_index=True)
    np.testing.assert_array_equal(u, want_u)
    np.testing.assert_array_equal(first, want_first)
    np.testing.assert_array_equal(unique(x), want_u)


# ---------------------------------------------------------------- search


def check_search(keys, q):
    """``search`` is ``np.searchsorted`` for both sides: values, shape and an integer dtype."""
    for side in ("left", "right"):
        got = search(keys, q, side=side)
        want = np.searchsorted(keys, q, side=side)
        assert np.shape(got) == np.shape(q), side
        assert np.issubdtype(np.asarray(got).dtype, np.integer), side
        np.testing.assert_array_equal(got, want, err_msg=side)


#: Key and query counts around the threshold from which queries are sorted first.
AROUND_THRESHOLD = st.sampled_from(
    [0, 1, 2, SORT_QUERIES_MIN - 1, SORT_QUERIES_MIN, SORT_QUERIES_MIN + 1, 3 * SORT_QUERIES_MIN]
)


@SETTINGS
@given(
    st.lists(st.integers(-50, 50), max_size=40),
    st.lists(st.integers(-60, 60), max_size=40),
)
def test_search_is_numpys_for_small_inputs(keys, queries):
    keys = np.sort(np.array(keys, dtype=np.int64))
    check_search(keys, np.array(queries, dtype=np.int64))


@SETTINGS
@given(
    AROUND_THRESHOLD,
    AROUND_THRESHOLD,
    st.booleans(),
    st.integers(1, 2**40),
    st.integers(0, 2**32 - 1),
)
def test_search_is_numpys_around_the_threshold(n_keys, n_queries, square, span, seed):
    # small spans: many duplicates in the keys and among the queries
    rng = np.random.default_rng(seed)
    keys = np.sort(rng.integers(-span, span + 1, n_keys))
    q = rng.integers(-span - 2, span + 3, n_queries)
    if square and n_queries % 2 == 0:
        q = q.reshape(2, -1)
    check_search(keys, q)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("n_keys", [0, 5, SORT_QUERIES_MIN - 1, SORT_QUERIES_MIN, 5000])
@pytest.mark.parametrize(
    "shape",
    [(0,), (7,), (SORT_QUERIES_MIN - 1,), (SORT_QUERIES_MIN,), (4000,), (0, 3), (3, 5), (40, 70)],
)
def test_search_is_numpys(seed, n_keys, shape):
    rng = np.random.default_rng(seed)
    span = [3, 1000, 2**62][seed % 3]
    keys = np.sort(rng.integers(-span, span, n_keys))
    if n_keys and seed % 2:
        # long runs of one key
        keys = np.sort(np.repeat(keys[: max(1, n_keys // 50)], 50)[:n_keys])
    q = rng.integers(-span, span, shape)
    if q.size:
        # keys themselves (both sides differ there), and beyond both ends
        hit = rng.uniform(size=shape) < 0.4
        if n_keys:
            q = np.where(hit, rng.choice(keys, shape), q)
        q.flat[0] = np.iinfo(np.int64).min
        q.flat[-1] = np.iinfo(np.int64).max
    check_search(keys, q)


@pytest.mark.parametrize("n", [SORT_QUERIES_MIN - 1, 3 * SORT_QUERIES_MIN])
def test_search_of_other_queries(n):
    rng = np.random.default_rng(n)
    keys = np.sort(rng.normal(size=n))
    # floats with infinities and NaN, queries of another dtype, a list, a transposed view, a scalar
    q = rng.normal(size=(n, 3))
    q[::17] = np.inf
    q[5::17] = -np.inf
    q[9::17] = np.nan
    check_search(keys, q)
    check_search(keys, q.T)
    check_search(keys, rng.integers(-3, 4, n).astype(np.int32))
    check_search(keys, q[:, 1].tolist())
    check_search(keys, np.float64(keys[n // 2]))
    ints = np.sort(rng.integers(0, 10, n))
    check_search(ints, q.ravel() * 5)


def loop_ranges(lo, counts):
    """:func:`ragged_ranges` by a Python loop."""
    out = []
    for a, n in zip(lo, counts, strict=True):
        out.extend(range(a, a + n))
    return out


@SETTINGS
@given(st.lists(st.tuples(st.integers(-50, 50), st.integers(0, 5)), max_size=30))
def test_ragged_ranges_are_the_loop(ranges):
    lo = np.array([a for a, _ in ranges], dtype=np.int64)
    counts = np.array([n for _, n in ranges], dtype=np.int64)
    got = ragged_ranges(lo, counts)
    assert got.dtype == np.int64
    assert got.tolist() == loop_ranges(lo.tolist(), counts.tolist())
    # lo = 0: each element's offset within its group
    assert ragged_ranges(0, counts).tolist() == loop_ranges([0] * len(ranges), counts.tolist())


@pytest.mark.parametrize(
    "lo, counts, expected",
    [
        ([], [], []),
        ([4, 9], [0, 0], []),
        ([3, 7, -2], [0, 2, 3], [7, 8, -2, -1, 0]),
        ([5, 1, 7], [2, 0, 3], [5, 6, 7, 8, 9]),
        (np.array([2], dtype=np.int32), np.array([3], dtype=np.int32), [2, 3, 4]),
    ],
)
def test_ragged_ranges_with_zero_counts(lo, counts, expected):
    got = ragged_ranges(lo, counts)
    assert got.dtype == np.int64
    assert got.tolist() == expected
