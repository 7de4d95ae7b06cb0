"""Sets of integer intervals per group, vectorised: merge and intersect; fast
searches in sorted keys; ragged ranges (:func:`ragged_ranges`).

A *grouped interval set* is three int64 arrays ``(group, lo, hi)``: the
inclusive integer intervals ``[lo, hi]`` of each group, sorted by
``(group, lo)``, disjoint and not adjacent within a group. The optimiser keeps
the interior grid vertices of each column of G this way (groups are columns,
intervals runs of rows), so its work grows with the number of runs, not with
the number of vertices.
"""

from __future__ import annotations

import numpy as np

__all__ = ["merge", "intersect", "unique", "search", "ragged_ranges"]

#: :func:`search` sorts its queries first from this many on, into at least
#: this many keys (below, numpy's search is as fast).
SORT_QUERIES_MIN = 256


def _stride(*his: np.ndarray) -> int:
    top = max((int(h.max()) for h in his if h.shape[0]), default=0)
    return top + 3


def ragged_ranges(lo, counts) -> np.ndarray:
    """The integer ranges ``lo[k], lo[k] + 1, .., lo[k] + counts[k] - 1``, laid end to end.

    Parameters
    ----------
    lo : int or (m,) array_like of int
        First value of each range (a scalar: the same for all).
    counts : (m,) array_like of int
        Length of each range, >= 0 (a range of length 0 adds nothing).

    Returns
    -------
    (counts.sum(),) ndarray of int64
        ``np.concatenate([np.arange(a, a + n) for a, n in zip(lo, counts)])``;
        with ``lo = 0``, each element's offset within its group when groups of
        ``counts`` elements are laid end to end (``np.repeat(np.arange(m),
        counts)`` is then each element's group).

    Notes
    -----
    O(m + counts.sum()), no Python loop: range ``k`` starts at position
    ``s_k = counts[0] + .. + counts[k - 1]``, so the element at position ``t``
    of it is ``t + (lo[k] - s_k)``.
    """
    counts = np.asarray(counts, dtype=np.int64)
    ends = np.cumsum(counts)
    total = int(ends[-1]) if ends.shape[0] else 0
    return np.repeat(np.asarray(lo, dtype=np.int64) - (ends - counts), counts) + np.arange(total)


def search(keys: np.ndarray, q, side: str = "left") -> np.ndarray:
    """``np.searchsorted(keys, q, side=side)``, fast for many queries into many keys.

    Parameters
    ----------
    keys : (k,) ndarray
        Sorted keys.
    q : array_like
        Queries, of any shape.
    side : {"left", "right"}

    Returns
    -------
    ndarray of intp
        The insertion points, of the shape of ``q``.

    Notes
    -----
    Binary searches in random order miss the cache at most of their
    ``log2 k`` steps. In ascending order numpy starts each search at the
    previous query's result, and consecutive queries probe nearly the same
    keys, which are then in the cache. With m queries into a few million
    keys, sorting them first (O(m log m)) makes the whole about six times
    faster; the results are the same.
    """
    q = np.asarray(q)
    flat = q.ravel()
    # few queries or keys, or queries already ascending (False with nan: sorted below)
    if (
        q.size < SORT_QUERIES_MIN
        or keys.shape[0] < SORT_QUERIES_MIN
        or np.all(flat[1:] >= flat[:-1])
    ):
        return np.searchsorted(keys, q, side=side)
    order = np.argsort(flat)
    out = np.empty(flat.shape, dtype=np.intp)
    out[order] = np.searchsorted(keys, flat[order], side=side)
    return out.reshape(q.shape)


def unique(x: np.ndarray, return_index: bool = False):
    """Sorted unique values of ``x`` (and the index of each one's first occurrence).

    A sort and a comparison: for large integer arrays much faster than
    ``np.unique``, which may hash.
    """
    x = np.asarray(x)
    order = np.argsort(x, kind="stable")
    s = x[order]
    first = np.ones(s.shape[0], dtype=bool)
    first[1:] = s[1:] != s[:-1]
    return (s[first], order[first]) if return_index else s[first]


def merge(group: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """Union of intervals per group: overlapping or adjacent intervals are joined.

    Parameters
    ----------
    group, lo, hi : (k,) ndarray of int
        Intervals ``[lo, hi]`` (``lo <= hi``, both >= 0) in any order.

    Returns
    -------
    group, lo, hi : ndarray of int64
        A grouped interval set (module docstring).

    Notes
    -----
    O(k log k): one sort, then a running maximum.
    """
    group, lo, hi = (np.asarray(a, dtype=np.int64) for a in (group, lo, hi))
    if group.shape[0] == 0:
        return group, lo, hi
    stride = _stride(hi)
    kl = group * stride + lo
    order = np.argsort(kl, kind="stable")
    kl = kl[order]
    kh = np.maximum.accumulate((group * stride + hi)[order])
    start = np.ones(kl.shape[0], dtype=bool)
    start[1:] = kl[1:] > kh[:-1] + 1
    first = np.flatnonzero(start)
    last = np.append(first[1:], kl.shape[0]) - 1
    g = kl[first] // stride
    return g, kl[first] - g * stride, kh[last] - g * stride


def intersect(a: tuple, b: tuple):
    """Intersection of two grouped interval sets, group by group.

    Parameters
    ----------
    a, b : (group, lo, hi) tuples of (k,) ndarray of int
        Grouped interval sets (module docstring).

    Returns
    -------
    group, lo, hi : ndarray of int64
        The grouped interval set of the points in both.

    Notes
    -----
    O((k_a + k_b) log k_b + k_out).
    """
    ga, la, ha = a
    gb, lb, hb = b
    if ga.shape[0] == 0 or gb.shape[0] == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, z
    stride = _stride(ha, hb)
    kb_lo = gb * stride + lb
    kb_hi = gb * stride + hb
    first = search(kb_hi, ga * stride + la, side="left")
    last = search(kb_lo, ga * stride + ha, side="right")
    count = np.maximum(last - first, 0)
    owner = np.repeat(np.arange(ga.shape[0]), count)
    other = ragged_ranges(first, count)
    lo = np.maximum(la[owner], lb[other])
    hi = np.minimum(ha[owner], hb[other])
    return ga[owner].astype(np.int64), lo.astype(np.int64), hi.astype(np.int64)
