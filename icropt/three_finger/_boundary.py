"""Each ring unrolled three times, with range tables for its edges' directions.

A finger's stretch of boundary is an arc-length interval ``[u0, u1]`` of one
ring, ``0 <= u0 < u1 < 3 L`` (positions are unrolled past the ring's first
vertex). Certifying a box of contacts needs, per interval, the edges it runs
along, the range of their directions (for the cone common to all of them) and
the sharpest vertex inside it (where to split); :class:`Boundary` answers each
in O(1) after O(n log n) set-up (sparse tables), for arrays of intervals.

Semantics of an interval: a finger in ``[u0, u1]`` touches one of the edges that
meet the *open* interval ``(u0, u1)``, anywhere on the closed part of that edge
inside ``[u0, u1]``, pushing with that edge's friction cone; an inner vertex
therefore counts with both of its edges' normals, an end only with the edge
inside the interval.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry import GraspObject, Ring

__all__ = ["COPIES", "Boundary", "boundaries"]

#: How many times each ring is unrolled.
COPIES = 3


def _sparse(a: np.ndarray, op) -> list[np.ndarray]:
    levels = [a]
    k = 1
    while 2 * k <= a.shape[0]:
        prev = levels[-1]
        levels.append(op(prev[:-k], prev[k:]))
        k *= 2
    return levels


def _table(levels: list[np.ndarray]) -> np.ndarray:
    """The levels of a sparse table as one (levels, N) array (shorter levels padded
    with their last value: a query never reads the padding)."""
    n = levels[0].shape[0]
    out = np.empty((len(levels), n), dtype=levels[0].dtype)
    for k, lev in enumerate(levels):
        out[k, : lev.shape[0]] = lev
        out[k, lev.shape[0] :] = lev[-1]
    out.setflags(write=False)
    return out


#: floor(log2(span)) for spans below 2^16 by table look-up (others by log2).
_LOG2 = np.concatenate([[0], np.floor(np.log2(np.arange(1, 1 << 16))).astype(np.int64)])


def _level(span: np.ndarray) -> np.ndarray:
    span = np.maximum(span, 1)
    if span.size and int(span.max()) < _LOG2.shape[0]:
        return _LOG2[span]
    return np.floor(np.log2(span)).astype(np.int64)


def _query(table: np.ndarray, i: np.ndarray, j: np.ndarray, op) -> np.ndarray:
    """``op`` over ``a[i..j]`` inclusive (``i <= j``) from a sparse :func:`_table`."""
    lev = _level((j - i + 1).astype(np.int64))
    return op(table[lev, i], table[lev, j - (1 << lev) + 1])


def _argmax_levels(a: np.ndarray) -> list[np.ndarray]:
    idx = np.arange(a.shape[0])
    levels = [idx]
    k = 1
    while 2 * k <= a.shape[0]:
        prev = levels[-1]
        x, y = prev[:-k], prev[k:]
        levels.append(np.where(a[y] > a[x], y, x))
        k *= 2
    return levels


@dataclass(frozen=True, eq=False)
class Boundary:
    """One ring, unrolled :data:`COPIES` times.

    Attributes
    ----------
    ring : Ring
    length : float
        The ring's arc length L.
    arc : (3n + 1,) ndarray
        Arc length of each unrolled vertex (``arc[k + n] = arc[k] + L``).
    vertices, tangents, normals : (3n, 2) ndarray
        Unrolled vertices and unit edge directions and inward normals.
    phi : (3n,) ndarray
        Unwrapped direction angle of each unrolled edge.
    turn : (3n,) ndarray
        Absolute turning angle at each unrolled vertex (between edges k - 1 and k).
    blocked : (3n + 1,) ndarray of int
        Prefix counts of blocked edges.
    """

    ring: Ring
    length: float
    arc: np.ndarray
    vertices: np.ndarray
    tangents: np.ndarray
    normals: np.ndarray
    phi: np.ndarray
    turn: np.ndarray
    blocked: np.ndarray
    _phi_min: np.ndarray
    _phi_max: np.ndarray
    _turn_arg: np.ndarray

    @property
    def n(self) -> int:
        """Edges of the ring (one copy)."""
        return self.ring.n

    def first_edge(self, u0: np.ndarray) -> np.ndarray:
        """The edge an interval starting at ``u0`` begins on (the one after a vertex at ``u0``)."""
        e = np.searchsorted(self.arc, u0, side="right") - 1
        return np.clip(e, 0, self.arc.shape[0] - 2)

    def last_edge(self, u1: np.ndarray) -> np.ndarray:
        """The edge an interval ending at ``u1`` ends on (the one before a vertex at ``u1``)."""
        e = np.searchsorted(self.arc, u1, side="left") - 1
        return np.clip(e, 0, self.arc.shape[0] - 2)

    def edges(self, u0: np.ndarray, u1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """First and last unrolled edge meeting the open interval ``(u0, u1)``."""
        e0 = self.first_edge(u0)
        e1 = np.maximum(self.last_edge(u1), e0)
        return e0, e1

    def points(self, u: np.ndarray, edge: np.ndarray) -> np.ndarray:
        """Boundary points at arc lengths ``u`` on the given unrolled edges: (k, 2)."""
        off = u - self.arc[edge]
        return self.vertices[edge] + off[:, None] * self.tangents[edge]

    def phi_range(self, e0: np.ndarray, e1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Least and largest unwrapped edge direction over edges ``e0..e1``."""
        return (
            _query(self._phi_min, e0, e1, np.minimum),
            _query(self._phi_max, e0, e1, np.maximum),
        )

    def sharpest_vertex(self, e0: np.ndarray, e1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The inner vertex (``e0 < k <= e1``) with the largest turn, and that turn (0 if none)."""
        has = e1 > e0
        i = np.where(has, e0 + 1, e0)
        j = np.where(has, e1, e0)
        lev = _level((j - i + 1).astype(np.int64))
        a = self._turn_arg[lev, i]
        b = self._turn_arg[lev, j - (1 << lev) + 1]
        k = np.where(self.turn[b] > self.turn[a], b, a)
        turn = np.where(has, self.turn[k], 0.0)
        return k, turn

    def any_blocked(self, e0: np.ndarray, e1: np.ndarray) -> np.ndarray:
        """Whether a blocked edge lies among ``e0..e1``."""
        return self.blocked[e1 + 1] - self.blocked[e0] > 0


def _boundary(ring: Ring) -> Boundary:
    L = ring.length
    c = COPIES
    arc = np.concatenate([ring.arc[:-1] + L * k for k in range(c)] + [[c * L]])
    verts = np.tile(ring.vertices, (c, 1))
    tang = np.tile(ring.tangents, (c, 1))
    norm = np.tile(ring.normals, (c, 1))
    ang = np.arctan2(ring.tangents[:, 1], ring.tangents[:, 0])
    step = np.diff(ang, append=ang[:1])
    step = (step + np.pi) % (2 * np.pi) - np.pi  # turn from edge k to k + 1, in (-pi, pi)
    one = np.concatenate([[ang[0]], ang[0] + np.cumsum(step[:-1])])
    total = float(np.sum(step))  # +2 pi (exterior) or -2 pi (hole)
    phi = np.concatenate([one + total * k for k in range(c)])
    turn = np.abs(np.concatenate([[0.0], np.diff(phi)]))
    turn[0] = abs(step[-1])
    blocked = np.concatenate([[0], np.cumsum(np.tile(ring.blocked, c))]).astype(np.int64)
    for a in (arc, verts, tang, norm, phi, turn, blocked):
        a.setflags(write=False)
    return Boundary(
        ring=ring,
        length=L,
        arc=arc,
        vertices=verts,
        tangents=tang,
        normals=norm,
        phi=phi,
        turn=turn,
        blocked=blocked,
        _phi_min=_table(_sparse(phi, np.minimum)),
        _phi_max=_table(_sparse(phi, np.maximum)),
        _turn_arg=_table(_argmax_levels(turn)),
    )


def boundaries(obj: GraspObject) -> tuple[Boundary, ...]:
    """One :class:`Boundary` per ring of ``obj``, in ring order."""
    return tuple(_boundary(r) for r in obj.rings)
