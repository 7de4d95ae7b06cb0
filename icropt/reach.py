"""Which parts of the boundary a disc fingertip of radius R can touch.

A fingertip is a disc of radius ``R``. Touching the boundary at a point ``p``
of edge ``e`` from outside the material puts its centre at
``c = p + R * nu_e``, where ``nu_e`` is the edge's outward unit normal (away
from the material: out of the polygon for an exterior ring, into the hole for
a hole). The contact is *reachable* when the open disc around ``c`` does not
overlap the object's interior, that is when ``c`` is at distance at least
``R`` from every edge of every ring (all parts and holes: the object is one
rigid body). Narrow crevices and the neighbourhoods of reflex vertices are
lost; convex vertices lose nothing.

For each edge ``e`` the centres ``c(s) = v_e + R nu_e + s t_e``,
``0 <= s <= l_e``, run along a segment. For every other edge ``f`` the set
``{s : dist(c(s), f) < R}`` is an open interval (the distance from a point
moving on a line to a segment is convex), found in closed form: the part
where the foot of ``c(s)`` falls inside ``f`` (two slab constraints on an
affine function of ``s``) and the two discs around ``f``'s end points (two
quadratic equations). The unreachable part of ``e`` is the union of these
intervals; the reachable part its complement. The few edges next to ``e``
along its ring are tried first, and usually settle the edges lost whole; for
the others, only edges ``f`` whose bounding box meets the centre segment's
bounding box grown by ``R`` can contribute: a :class:`shapely.STRtree` lists
these candidate pairs, and numpy handles them all at once.

Conventions and tolerances (``tol = REACH_RTOL * scale`` and
``gap = MIN_PIECE_RTOL * scale``, ``scale`` the object's size; both in
:mod:`icropt.tolerances`):

* a contact is unreachable when the disc overlaps some edge by more than
  ``tol`` (``dist(c, f) < R - tol``); the true unreachable set is open, and
  its end points are reachable (the disc touches a second edge there), so
  both functions return *closed* intervals, the reachable set exactly and
  the unreachable one as its closure;
* reachable pieces no longer than ``gap`` are dropped (where the disc just
  fits between two blocked stretches, as in a slot exactly ``2 R`` wide,
  the reachable set is a single point, which the tolerance widens to a few
  ``tol``: no contact region); then unreachable pieces no longer than
  ``tol``, so that a reported reachable contact overlaps the object by less
  than ``2 * tol``;
* a radius no larger than ``tol`` is a point finger: every ring is reachable.

Only the rings' own arrays (``vertices``, ``tangents``, ``normals``,
``edge_lengths``, ``arc``) and ``obj.scale`` are read, so the result is the
same in whatever frame the rings are given.

Examples
--------
A U-shaped object with a square slot of width 1 and depth 1 (ring length 12;
the slot's right wall is arc length 6 to 7, its bottom 7 to 8, its left wall
8 to 9):

>>> import numpy as np
>>> import icropt
>>> from icropt.reach import reachable_intervals, unreachable_intervals
>>> u = icropt.grasp_object("POLYGON ((0 0, 3 0, 3 2, 2 2, 2 1, 1 1, 1 2, 0 2, 0 0))")
>>> [np.round(a, 9).tolist() for a in unreachable_intervals(u, 0.25)]
[[[6.75, 7.25], [7.75, 8.25]]]
>>> [np.round(a, 9).tolist() for a in reachable_intervals(u, 0.25)]
[[[0.0, 6.75], [7.25, 7.75], [8.25, 12.0]]]
>>> [np.round(a, 9).tolist() for a in unreachable_intervals(u, 0.6)]
[[[6.0, 9.0]]]
"""

from __future__ import annotations

import numbers

import numpy as np
import shapely

from .errors import ParameterError
from .geometry import GraspObject, grasp_object
from .tolerances import MAX_EXTENT, MIN_PIECE_RTOL, REACH_RTOL, ROUNDING_ULPS

__all__ = ["reachable_intervals", "unreachable_intervals"]

PAIR_BLOCK = 1 << 20
"""Candidate edge pairs handled at once: the work arrays stay within a few
hundred MB whatever the radius."""

_NEIGHBOURS = (4, 16)
"""Edges tried first on each side along the ring, before the spatial index:
up to 4 places away for every edge, then up to 16 for those blocked over more
than half their length but not yet lost whole."""

_FIRST_BLOCK_EDGES = 256
"""Edges queried in the first block, before the pair density is known."""


def _check_radius(radius) -> float:
    if isinstance(radius, bool | np.bool_) or not isinstance(radius, numbers.Real):
        raise ParameterError(
            f"finger_radius must be a real number, got {radius!r} ({type(radius).__name__})"
        )
    r = float(radius)
    if not np.isfinite(r):
        raise ParameterError(f"finger_radius must be finite, got {r}")
    if not 0 <= r <= MAX_EXTENT:
        raise ParameterError(f"finger_radius must lie in [0, {MAX_EXTENT:g}], got {r}")
    return r


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(np.reshape(a, (-1, 2)), dtype=float)
    a.setflags(write=False)
    return a


def _edges(obj: GraspObject) -> dict[str, np.ndarray]:
    """All edges of all rings, concatenated in ring order."""
    rings = obj.rings
    sizes = np.array([r.n for r in rings])
    start = np.concatenate([r.vertices for r in rings])
    stop = np.concatenate([np.roll(r.vertices, -1, axis=0) for r in rings])
    return {
        "start": start,
        "stop": stop,
        "tangent": np.concatenate([r.tangents for r in rings]),
        "inward": np.concatenate([r.normals for r in rings]),
        "length": np.concatenate([r.edge_lengths for r in rings]),
        "arc": np.concatenate([r.arc[:-1] for r in rings]),
        "ring": np.repeat(np.arange(len(rings)), sizes),
        "first": np.repeat(np.cumsum(sizes) - sizes, sizes),
        "size": np.repeat(sizes, sizes),
    }


def _slab(alpha, beta, lo, hi):
    """The ``s`` with ``lo <= alpha + beta * s <= hi``, as ``(s0, s1)`` (empty: s0 > s1)."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s_lo = (lo - alpha) / beta
        s_hi = (hi - alpha) / beta
    flat = beta == 0
    inside = (lo <= alpha) & (alpha <= hi)
    s0 = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(s_lo, s_hi))
    s1 = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(s_lo, s_hi))
    return s0, s1


def _disc(mid, eta, radius: float, tol: float):
    """The ``s`` where a point ``q`` blocks the centre ``c(s)``: ``|c(s) - q| < R - tol``.

    With ``mid = t_e . (q - v_e)`` (the foot of ``q`` on ``e``'s line) and
    ``eta = nu_e . (q - v_e)`` (the height of ``q`` above it) the condition is
    ``(s - mid)^2 < (eta - tol) (2 R - tol - eta)``: no term of size ``R``
    cancels, so a point on ``e``'s line (``eta == 0``) never blocks.
    """
    ok = (eta > tol) & (eta < 2 * radius - tol)
    half = np.sqrt(np.where(ok, eta - tol, 0.0)) * np.sqrt(
        np.where(ok, 2 * radius - tol - eta, 0.0)
    )
    return np.where(ok, mid - half, np.inf), np.where(ok, mid + half, -np.inf)


def _pair_intervals(E: dict, e: np.ndarray, f: np.ndarray, radius: float, tol: float):
    """For each pair, the ``s`` in ``[0, l_e]`` where ``dist(c_e(s), f) < R - tol``.

    ``c_e(s) = v_e + s t_e + R nu_e``. Returns ``(lo, hi)``; the pair
    contributes nothing where ``lo >= hi``.
    """
    tx, ty = E["tangent"][e, 0], E["tangent"][e, 1]
    ux, uy = -E["inward"][e, 0], -E["inward"][e, 1]  # outward normal nu_e
    # e's start relative to f's start (differences first: frame independent)
    gx = E["start"][e, 0] - E["start"][f, 0]
    gy = E["start"][e, 1] - E["start"][f, 1]
    fx, fy = E["tangent"][f, 0], E["tangent"][f, 1]
    nx, ny = E["inward"][f, 0], E["inward"][f, 1]
    lf = E["length"][f]
    # the foot of c(s) inside f: 0 <= t_f . (g + s t_e + R nu_e) <= l_f
    w0, w1 = _slab(gx * fx + gy * fy + radius * (ux * fx + uy * fy), tx * fx + ty * fy, 0.0, lf)
    # c(s) closer than R - tol to f's line: -R + tol < n_f . (g + s t_e + R nu_e) < R - tol,
    # that is -R (1 + n_f . nu_e) + tol < n_f . (g + s t_e) < R (1 - n_f . nu_e) - tol,
    # with 1 -+ n_f . nu_e = |n_f -+ nu_e|^2 / 2 (no cancellation for near-parallel edges)
    minus = 0.5 * ((nx - ux) ** 2 + (ny - uy) ** 2)
    plus = 0.5 * ((nx + ux) ** 2 + (ny + uy) ** 2)
    d0, d1 = _slab(gx * nx + gy * ny, tx * nx + ty * ny, tol - radius * plus, radius * minus - tol)
    s0, s1 = np.maximum(w0, d0), np.minimum(w1, d1)
    strip = s0 < s1
    lo = np.where(strip, s0, np.inf)
    hi = np.where(strip, s1, -np.inf)
    # closer than R - tol to one of f's end points q (q - v_e = -g, or l_f t_f - g);
    # the union of the three pieces is one interval
    for qx, qy in ((-gx, -gy), (lf * fx - gx, lf * fy - gy)):
        a, b = _disc(tx * qx + ty * qy, ux * qx + uy * qy, radius, tol)
        lo, hi = np.minimum(lo, a), np.maximum(hi, b)
    return np.maximum(lo, 0.0), np.minimum(hi, E["length"][e])


def _merge(ring: np.ndarray, start: np.ndarray, end: np.ndarray, gap: float):
    """Union of intervals per group (a ring, or an edge), closing gaps no longer than ``gap``.

    Parameters
    ----------
    ring : (k,) int ndarray
        Group of each interval.
    start, end : (k,) ndarray
        The intervals.
    gap : float
        Gaps no longer than this are closed.

    Returns
    -------
    ring, start, end : (m,) ndarray
        The union, sorted by group, then start.

    Notes
    -----
    Runs in O(k log k) (two sorts); no Python loop.
    """
    k = len(start)
    if k == 0:
        return ring, start, end
    order = np.lexsort((start, ring))
    ring, start, end = ring[order], start[order], end[order]
    # running maximum of `end` restarted at each ring, made exact through
    # integer ranks: ring * k + rank orders by ring first, then by end
    by_end = np.argsort(end, kind="stable")
    rank = np.empty(k, dtype=np.int64)
    rank[by_end] = np.arange(k)
    base = ring.astype(np.int64) * k
    run = end[by_end[np.maximum.accumulate(base + rank) - base]]
    new = np.ones(k, dtype=bool)
    new[1:] = (ring[1:] != ring[:-1]) | (start[1:] > run[:-1] + gap)
    first = np.flatnonzero(new)
    last = np.append(first[1:] - 1, k - 1)
    return ring[first], start[first], run[last]


def _tidy(u: np.ndarray, length: float, gap: float, tol: float) -> np.ndarray:
    """Close a gap over the ring's start no longer than ``gap``, then drop pieces
    no longer than ``tol`` (a piece over the ring's start counts as one)."""
    if len(u) == 0:
        return u
    u = np.clip(u, 0.0, length)
    if u[0, 0] + (length - u[-1, 1]) <= gap:
        u[0, 0], u[-1, 1] = 0.0, length
    size = u[:, 1] - u[:, 0]
    if len(u) > 1 and u[0, 0] == 0.0 and u[-1, 1] == length:
        size[0] = size[-1] = size[0] + size[-1]  # one piece over the ring's start
    return u[size > tol]


def _complement(u: np.ndarray, length: float) -> np.ndarray:
    """``[0, length]`` minus the sorted, disjoint intervals ``u``."""
    bounds = np.concatenate([[0.0], np.reshape(u, -1), [length]]).reshape(-1, 2)
    return bounds[bounds[:, 1] > bounds[:, 0]]


def _ring_neighbours(E: dict, edges: np.ndarray, near: int, far: int):
    """Pairs ``(e, f)``: ``e`` in ``edges``, ``f`` ``near`` to ``far`` places along its ring."""
    steps = np.arange(near, far + 1)
    steps = np.concatenate([-steps, steps])
    first, size = E["first"][edges, None], E["size"][edges, None]
    f = first + (edges[:, None] - first + steps) % size
    e = np.broadcast_to(edges[:, None], f.shape)
    keep = e != f
    return e[keep], f[keep]


def _concat(parts: list[tuple[np.ndarray, ...]]) -> tuple[np.ndarray, ...]:
    """Concatenate lists of equally long tuples of arrays, field by field."""
    return tuple(np.concatenate(a) for a in zip(*parts, strict=True))


def _hits(E: dict, e: np.ndarray, f: np.ndarray, radius: float, tol: float):
    """The pairs that block part of edge ``e``: ``(e, lo, hi)`` with ``lo < hi``."""
    lo, hi = _pair_intervals(E, e, f, radius, tol)
    hit = hi > lo
    return e[hit], lo[hit], hi[hit]


def _unreachable(obj: GraspObject, radius: float) -> list[np.ndarray]:
    """Per ring, the sorted closed unreachable intervals as a (k, 2) array."""
    tol, gap = REACH_RTOL * obj.scale, MIN_PIECE_RTOL * obj.scale
    if radius <= tol:
        return [np.empty((0, 2)) for _ in obj.rings]
    E = _edges(obj)
    n = len(E["length"])

    # first the nearest edges along the same ring, then a few more for the edges
    # blocked over more than half their length: they alone cover most edges that
    # are unreachable everywhere (the walls of a narrow slot, a spiky star under a
    # large disc), and those need no other pair
    found = [(np.empty(0, dtype=int), np.empty(0), np.empty(0))]
    covered = np.zeros(n, dtype=bool)
    todo, near = np.arange(n), 1
    for far in _NEIGHBOURS:
        pairs = _ring_neighbours(E, todo, near, far)
        found = [_merge(*_concat([*found, _hits(E, *pairs, radius, tol)]), gap)]
        e, lo, hi = found[0]
        covered[e[(lo <= 0.0) & (hi >= E["length"][e])]] = True
        blocked = np.bincount(e, weights=hi - lo, minlength=n)
        todo, near = np.flatnonzero(~covered & (blocked > 0.5 * E["length"])), far + 1

    # then, for the others, every edge near their centre path, in blocks of pairs
    todo = np.flatnonzero(~covered)
    outward = -E["inward"][todo]
    c0 = E["start"][todo] + radius * outward
    c1 = E["stop"][todo] + radius * outward
    extent = float(np.max(np.abs(E["start"])))
    pad = radius + tol + ROUNDING_ULPS * np.finfo(float).eps * (extent + radius)
    lower, upper = np.minimum(c0, c1) - pad, np.maximum(c0, c1) + pad
    boxes = shapely.box(lower[:, 0], lower[:, 1], upper[:, 0], upper[:, 1])
    tree = shapely.STRtree(shapely.linestrings(np.stack([E["start"], E["stop"]], axis=1)))
    done, pairs_seen = 0, 0
    step = max(1, min(len(todo), _FIRST_BLOCK_EDGES, PAIR_BLOCK // n))
    while done < len(todo):
        stop = min(len(todo), done + step)
        q, f = tree.query(boxes[done:stop])
        e = todo[done + q]
        keep = e != f
        e, f = e[keep], f[keep]
        for i in range(0, len(e), PAIR_BLOCK):
            found.append(_hits(E, e[i : i + PAIR_BLOCK], f[i : i + PAIR_BLOCK], radius, tol))
        pairs_seen += len(e)
        done = stop
        # next block: about PAIR_BLOCK pairs at the density seen so far
        step = max(1, min(2 * step, PAIR_BLOCK * done // max(pairs_seen, 1)))
        # keep what was found small: merge it per edge
        found = [_merge(*_concat(found), gap)]

    # per ring, in the ring's arc length
    e, lo, hi = _concat(found)
    ring, start, end = _merge(E["ring"][e], E["arc"][e] + lo, E["arc"][e] + hi, gap)
    cuts = np.searchsorted(ring, np.arange(len(obj.rings) + 1))
    return [
        _tidy(np.column_stack([start[a:b], end[a:b]]), r.length, gap, tol)
        for r, a, b in zip(obj.rings, cuts[:-1], cuts[1:], strict=True)
    ]


def _as_object(obj) -> GraspObject:
    return obj if isinstance(obj, GraspObject) else grasp_object(obj)


def unreachable_intervals(obj: GraspObject, radius: float) -> tuple[np.ndarray, ...]:
    """Boundary intervals that a disc fingertip of ``radius`` cannot touch.

    Parameters
    ----------
    obj : GraspObject
        The object (any other input that :func:`icropt.grasp_object` accepts
        is converted first).
    radius : float
        The fingertip's radius (the solver's ``finger_radius``), >= 0.

    Returns
    -------
    tuple of (k, 2) ndarray
        Per ring, in ``obj.rings`` order, the closures ``[start, end]`` of the
        unreachable pieces in the ring's own arc length (``ring.arc``): sorted,
        disjoint, ``0 <= start < end <= ring.length``, read-only. A piece over
        the ring's start is given as two (``[a, L]`` and ``[0, b]``). The
        complement of :func:`reachable_intervals` on ``[0, ring.length]``.

    Raises
    ------
    icropt.errors.ParameterError
        If ``radius`` is not a real number in ``[0, 1e100]`` (named ``finger_radius``).

    Notes
    -----
    A contact at ``p`` on edge ``e`` is unreachable when the disc of radius
    ``radius`` centred at ``p + radius * nu_e`` (``nu_e`` the outward normal)
    comes closer than ``radius - tol`` to some edge, with
    ``tol = REACH_RTOL * obj.scale``; see :mod:`icropt.reach`.

    Runs in O(n log n + k + h log h) time for n edges, k candidate pairs
    (an edge and another edge's centre path whose bounding box, grown by
    ``radius``, it meets) and h of them that block part of an edge; k and h
    are O(n) when the disc spans a bounded number of edges. Memory is
    O(n + h + min(k, PAIR_BLOCK)).

    Examples
    --------
    >>> import icropt
    >>> from icropt.reach import unreachable_intervals
    >>> notch = "POLYGON ((0 0, 3 0, 3 2, 2 2, 2 1, 1 1, 1 2, 0 2, 0 0))"
    >>> unreachable_intervals(notch, 0.6)[0].round(9).tolist()
    [[6.0, 9.0]]
    """
    radius = _check_radius(radius)
    obj = _as_object(obj)
    return tuple(_readonly(u) for u in _unreachable(obj, radius))


def reachable_intervals(obj: GraspObject, radius: float) -> tuple[np.ndarray, ...]:
    """Boundary intervals that a disc fingertip of ``radius`` can touch from outside.

    Parameters
    ----------
    obj : GraspObject
        The object (any other input that :func:`icropt.grasp_object` accepts
        is converted first).
    radius : float
        The fingertip's radius (the solver's ``finger_radius``), >= 0;
        0 gives every ring whole.

    Returns
    -------
    tuple of (k, 2) ndarray
        Per ring, in ``obj.rings`` order, the closed reachable intervals
        ``[start, end]`` in the ring's own arc length (``ring.arc``): sorted,
        disjoint, ``0 <= start < end <= ring.length``, read-only;
        ``[[0, L]]`` for a ring that is reachable everywhere, an empty
        ``(0, 2)`` array for one reachable nowhere. An interval over the
        ring's start is given as two (``[a, L]`` and ``[0, b]``).

    Raises
    ------
    icropt.errors.ParameterError
        If ``radius`` is not a real number in ``[0, 1e100]`` (named ``finger_radius``).

    Notes
    -----
    A contact at ``p`` on edge ``e`` is reachable when the disc of radius
    ``radius`` centred at ``p + radius * nu_e`` (``nu_e`` the outward normal)
    overlaps no edge by more than ``tol = REACH_RTOL * obj.scale``;
    reachable pieces no longer than ``MIN_PIECE_RTOL * obj.scale`` are
    dropped. See
    :mod:`icropt.reach` for the method.

    Runs in O(n log n + k + h log h) time for n edges, k candidate pairs and
    h blocking pairs (see :func:`unreachable_intervals`).

    Examples
    --------
    >>> import icropt
    >>> from icropt.reach import reachable_intervals
    >>> notch = "POLYGON ((0 0, 3 0, 3 2, 2 2, 2 1, 1 1, 1 2, 0 2, 0 0))"
    >>> reachable_intervals(notch, 0.6)[0].round(9).tolist()
    [[0.0, 6.0], [9.0, 12.0]]
    >>> reachable_intervals(notch, 0.0)[0].tolist()
    [[0.0, 12.0]]
    """
    radius = _check_radius(radius)
    obj = _as_object(obj)
    return tuple(
        _readonly(_complement(u, ring.length))
        for u, ring in zip(_unreachable(obj, radius), obj.rings, strict=True)
    )
