"""Which parts of each ring a finger may touch: sets of arc-length intervals.

An *allowed set* is one ``(k, 2)`` float array per ring of disjoint, sorted,
closed intervals ``[start, end]`` with ``0 <= start < end <= L``; a stretch
that runs past the ring's first vertex is two intervals. Two mechanisms use
them, one implementation: the fingertip radius (contacts only where a disc
fingertip can touch, :mod:`icropt.reach`) and alternative grasp sites
(:func:`icropt.top_icrs`: contacts off the regions already chosen). The solver
applies an allowed set by splitting the rings' edges at its ends and blocking
the rest (:meth:`icropt.geometry.GraspObject.restricted`).
"""

from __future__ import annotations

import numpy as np

from .geometry import GraspObject
from .results import BoundaryInterval

__all__ = ["whole", "subtract", "intersect", "complement", "as_boundary_intervals", "is_whole"]


def whole(obj: GraspObject) -> tuple[np.ndarray, ...]:
    """Every ring entirely allowed."""
    return tuple(np.array([[0.0, r.length]]) for r in obj.rings)


def is_whole(obj: GraspObject, allowed) -> bool:
    """Whether ``allowed`` is every ring entirely."""
    return all(
        a.shape == (1, 2) and a[0, 0] <= 0.0 and a[0, 1] >= r.length
        for r, a in zip(obj.rings, allowed, strict=True)
    )


def _norm(a: np.ndarray, length: float) -> np.ndarray:
    """Sorted, merged, clipped intervals; empty ones dropped."""
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    a = np.clip(a, 0.0, length)
    a = a[a[:, 1] > a[:, 0]]
    if a.shape[0] == 0:
        return np.zeros((0, 2))
    a = a[np.argsort(a[:, 0], kind="stable")]
    ends = np.maximum.accumulate(a[:, 1])
    start = np.ones(a.shape[0], dtype=bool)
    start[1:] = a[1:, 0] > ends[:-1]
    first = np.flatnonzero(start)
    last = np.append(first[1:], a.shape[0]) - 1
    return np.column_stack([a[first, 0], ends[last]])


def complement(a: np.ndarray, length: float) -> np.ndarray:
    """The closure of ``[0, L]`` minus the intervals ``a`` of one ring."""
    a = _norm(a, length)
    edges = np.concatenate([[0.0], a.ravel(), [length]])
    out = edges.reshape(-1, 2)
    return out[out[:, 1] > out[:, 0]]


def intersect(obj: GraspObject, a, b) -> tuple[np.ndarray, ...]:
    """Per ring, the intervals in both ``a`` and ``b``."""
    out = []
    for ring, x, y in zip(obj.rings, a, b, strict=True):
        x, y = _norm(x, ring.length), _norm(y, ring.length)
        if x.shape[0] == 0 or y.shape[0] == 0:
            out.append(np.zeros((0, 2)))
            continue
        lo = np.maximum(x[:, None, 0], y[None, :, 0])
        hi = np.minimum(x[:, None, 1], y[None, :, 1])
        keep = hi > lo
        out.append(_norm(np.column_stack([lo[keep], hi[keep]]), ring.length))
    return tuple(out)


def subtract(obj: GraspObject, allowed, taken) -> tuple[np.ndarray, ...]:
    """``allowed`` without the ``taken`` stretches (their ends stay allowed).

    Parameters
    ----------
    obj : GraspObject
    allowed : sequence of (k, 2) ndarray, one per ring
    taken : iterable of BoundaryInterval (or ContactRegion)
        Stretches ``[start, start + length]`` of a ring; they may wrap.
    """
    per_ring: list[list[tuple[float, float]]] = [[] for _ in obj.rings]
    for t in taken:
        L = obj.rings[t.ring].length
        s = float(np.mod(t.start, L))
        e = s + float(t.length)
        per_ring[t.ring].append((s, min(e, L)))
        if e > L:
            per_ring[t.ring].append((0.0, e - L))
    free = [
        complement(np.array(p).reshape(-1, 2), r.length)
        for r, p in zip(obj.rings, per_ring, strict=True)
    ]
    return intersect(obj, allowed, free)


def as_boundary_intervals(obj: GraspObject, sets) -> tuple[BoundaryInterval, ...]:
    """Per-ring interval arrays as :class:`~icropt.results.BoundaryInterval` values,
    pieces that meet across a ring's first vertex joined into one."""
    out = []
    for ring, a in zip(obj.rings, sets, strict=True):
        a = _norm(a, ring.length)
        if a.shape[0] == 0:
            continue
        L = ring.length
        if a.shape[0] > 1 and a[0, 0] <= 0.0 and a[-1, 1] >= L:
            # one stretch across the origin
            a = (
                np.vstack([a[1:-1], [[a[-1, 0], L + a[0, 1]]]])
                if a.shape[0] > 2
                else np.array([[a[-1, 0], L + a[0, 1]]])
            )
        for s, e in a:
            out.append(BoundaryInterval(ring=ring.index, start=float(s), length=float(e - s)))
    return tuple(sorted(out, key=lambda b: (b.ring, b.start)))
