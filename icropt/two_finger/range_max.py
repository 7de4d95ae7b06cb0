"""Range-maximum queries over sorted keys, vectorised (a segment tree).

The optimiser asks, for batches of cell ranges, for the largest corner
threshold among the explicit pieces of one column (or row) between two rows
(or columns). :class:`RangeMax` answers a batch of such queries in
O(log k) vectorised steps with O(k) memory for k keyed values.
"""

from __future__ import annotations

import numpy as np

from ..interval_sets import search

__all__ = ["RangeMax"]


class RangeMax:
    """Maximum of the values whose keys lie in ``[lo_key, hi_key)``.

    Parameters
    ----------
    keys : (k,) ndarray of int
        Keys, in any order (ties allowed).
    values : (k,) ndarray of float
        The value of each key.
    order : (k,) ndarray of int, optional
        A permutation that sorts ``keys``, when the caller has one (it saves
        the sort).

    Notes
    -----
    Built in O(k log k) (one sort) with 2k floats; a batch of q queries costs
    two ``searchsorted`` calls and O(log k) passes over the batch.
    """

    def __init__(self, keys: np.ndarray, values: np.ndarray, order: np.ndarray | None = None):
        if order is None:
            order = np.argsort(keys, kind="stable")
        self.keys = np.asarray(keys)[order]
        n = self.keys.shape[0]
        size = 1 << max(0, (max(n, 1) - 1).bit_length())
        tree = np.full(2 * size, -np.inf)
        tree[size : size + n] = np.asarray(values, dtype=float)[order]
        s = size // 2
        while s >= 1:
            tree[s : 2 * s] = np.maximum(tree[2 * s : 4 * s : 2], tree[2 * s + 1 : 4 * s : 2])
            s //= 2
        self.size = size
        self.tree = tree

    def query(self, lo_key: np.ndarray, hi_key: np.ndarray) -> np.ndarray:
        """Maximum over keys ``lo_key <= key < hi_key``, elementwise; -inf when none."""
        lo_key, hi_key = np.broadcast_arrays(np.asarray(lo_key), np.asarray(hi_key))
        shape = lo_key.shape
        lo = search(self.keys, lo_key.ravel(), side="left") + self.size
        hi = search(self.keys, hi_key.ravel(), side="left") + self.size
        out = np.full(lo.shape, -np.inf)
        if self.keys.shape[0] == 0:
            return out.reshape(shape)
        live = np.flatnonzero(lo < hi)
        lo, hi = lo[live], hi[live]
        res = np.full(live.shape, -np.inf)
        tree = self.tree
        while live.shape[0]:
            odd = (lo & 1) == 1
            res[odd] = np.maximum(res[odd], tree[lo[odd]])
            lo = lo + odd
            odd = (hi & 1) == 1
            hi = hi - odd
            res[odd] = np.maximum(res[odd], tree[hi[odd]])
            lo >>= 1
            hi >>= 1
            done = lo >= hi
            if done.any():
                out[live[done]] = res[done]
                keep = ~done
                live, lo, hi, res = live[keep], lo[keep], hi[keep], res[keep]
        return out.reshape(shape)
