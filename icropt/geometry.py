"""Object rings and their arc-length parametrisation.

An object is one or more polygons, possibly with holes. Its boundary is a list
of closed rings, numbered in shapely order (for each polygon its exterior, then
its holes). Each ring is oriented with the material on its left (exterior
counter-clockwise, holes clockwise) and its arc length starts at its first
input coordinate.

Two descriptions of each ring are kept:

* the *path*: the input ring as given (repeated vertices dropped), oriented;
  results are reported on it, in the input's own vertex numbering;
* the *solver ring*: the path with exactly collinear consecutive edges merged
  (within :data:`~icropt.tolerances.COLLINEAR_RTOL`), and possibly split at the
  ends of allowed boundary intervals (:meth:`GraspObject.restricted`). Its
  edges are the cells of the configuration space. Arc lengths are the path's,
  so both descriptions share one parametrisation.

Coordinates are *local*: far from the origin (more than
:data:`~icropt.tolerances.CENTRE_RATIO` times its size) an object is moved to
be centred on the origin before anything is computed, by subtracting a point
near its centre aligned to a power of two, which is exact; every predicate
(orientation, side and cone tests) and every tolerance then sees the object
exactly as at ``(0, 0)``. :attr:`GraspObject.origin` is the translation;
results are reported back in the input's coordinates. An object smaller than
:data:`~icropt.tolerances.MIN_RESOLUTION` spacings of float64 numbers at its
coordinates is refused: they cannot hold it.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field, replace

import numpy as np
import shapely
from shapely.geometry import LineString, MultiPolygon, Polygon

from .errors import GeometryError, ParameterError, TooFewVerticesError
from .tolerances import (
    CENTRE_RATIO,
    COLLINEAR_RTOL,
    CONE_OVERLAP_ATOL,
    DUPLICATE_VERTEX_RTOL,
    MAX_EXTENT,
    MIN_SIZE,
)

__all__ = [
    "Ring",
    "GraspObject",
    "grasp_object",
    "rotation_period",
    "gap_to_line",
    "polygon_parts",
    "sine_between",
]


def _frozen(a: np.ndarray, dtype=float) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=dtype)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Ring:
    """One closed boundary ring with material on its left.

    Attributes
    ----------
    index : int
        Ring number in the object (shapely order).
    polygon : int
        Index of the polygon (part) the ring belongs to.
    kind : {"exterior", "hole"}
        Whether the ring is a polygon's exterior or one of its holes.
    vertices : (n, 2) ndarray
        Solver vertices in boundary order, in local coordinates (see the module
        docstring); edge ``i`` runs from ``vertices[i]`` to ``vertices[(i + 1) % n]``.
    edge_lengths : (n,) ndarray
        Length of each edge (arc-length difference of its ends).
    arc : (n + 1,) ndarray
        Arc length at each vertex: ``arc[0] == 0`` and ``arc[n] == length``.
    tangents : (n, 2) ndarray
        Unit edge directions.
    normals : (n, 2) ndarray
        Unit inward normals (tangents turned a quarter turn counter-clockwise).
    blocked : (n,) ndarray of bool
        Edges no finger may touch (outside the allowed boundary, see
        :meth:`GraspObject.restricted`); all False by default.
    path_vertices : (m, 2) ndarray
        The input ring, oriented, repeated vertices dropped, local coordinates.
    path_arc : (m + 1,) ndarray
        Arc length at each path vertex.
    path_ids : (m,) ndarray of int
        Input vertex number of each path vertex (0 for the first input coordinate).
    path_edge_ids : (m,) ndarray of int
        Input edge number of each path edge (the one of non-zero length between
        repeated copies of its two end vertices).
    n_input : int
        Number of input vertices (the closing repeat of the first not counted).
    reversed : bool
        Whether the input ran the other way (the path is then its reverse, from
        the same first vertex).
    """

    index: int
    polygon: int
    kind: str
    vertices: np.ndarray
    edge_lengths: np.ndarray = field(repr=False)
    arc: np.ndarray = field(repr=False)
    tangents: np.ndarray = field(repr=False)
    normals: np.ndarray = field(repr=False)
    blocked: np.ndarray = field(repr=False)
    path_vertices: np.ndarray = field(repr=False)
    path_arc: np.ndarray = field(repr=False)
    path_ids: np.ndarray = field(repr=False)
    path_edge_ids: np.ndarray = field(repr=False)
    n_input: int = 0
    reversed: bool = False

    @property
    def n(self) -> int:
        """Number of solver edges (and vertices)."""
        return int(self.vertices.shape[0])

    @property
    def length(self) -> float:
        """Total arc length of the ring."""
        return float(self.arc[-1])

    def edge_at(self, s: np.ndarray | float) -> np.ndarray:
        """Solver edge holding arc length ``s`` (taken modulo the ring length).

        Parameters
        ----------
        s : float or (k,) ndarray
            Arc lengths.

        Returns
        -------
        int ndarray of the shape of ``s``
            The edge ``i`` with ``arc[i] <= s mod L < arc[i + 1]`` (a 0-d
            array for a scalar ``s``).
        """
        s = np.mod(np.asarray(s, dtype=float), self.length)
        i = np.searchsorted(self.arc, s, side="right") - 1
        return np.clip(i, 0, self.n - 1)

    def point_at(self, s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Boundary points (local coordinates) and inward normals at arc lengths ``s``.

        Parameters
        ----------
        s : float or (k,) ndarray
            Arc lengths, taken modulo the ring length.

        Returns
        -------
        points : (k, 2) ndarray
        normals : (k, 2) ndarray
            The inward normal of the edge holding each point.
        """
        s = np.atleast_1d(np.asarray(s, dtype=float))
        i = self.edge_at(s)
        local = np.mod(s, self.length) - self.arc[i]
        pts = self.vertices[i] + local[:, None] * self.tangents[i]
        return pts, self.normals[i]

    def path(self, start: float, length: float) -> np.ndarray:
        """The boundary path from ``start`` to ``start + length`` (local coordinates).

        Parameters
        ----------
        start, length : float
            Arc-length interval; may wrap past the ring's origin.

        Returns
        -------
        (k, 2) ndarray
            Its two end points and every input vertex passed in between, in order.
        """
        if not (0 <= length <= self.length):
            raise ParameterError(f"length must lie in [0, {self.length}], got {length}")
        L = self.length
        end = start + length
        k0 = int(np.floor(start / L))
        ks = np.arange(k0, int(np.floor(end / L)) + 1)
        unrolled = (self.path_arc[:-1][None, :] + L * ks[:, None]).ravel()
        inner = unrolled[(unrolled > start) & (unrolled < end)]
        s = np.concatenate([[start], inner, [end]])
        return self._path_points(s)

    def _path_points(self, s: np.ndarray) -> np.ndarray:
        m = self.path_vertices.shape[0]
        t = np.mod(s, self.length)
        k = np.clip(np.searchsorted(self.path_arc, t, side="right") - 1, 0, m - 1)
        a = self.path_vertices[k]
        b = self.path_vertices[(k + 1) % m]
        span = self.path_arc[k + 1] - self.path_arc[k]
        f = (t - self.path_arc[k]) / span
        return a + f[:, None] * (b - a)

    def input_edges(self, start: float, length: float) -> tuple[int, ...]:
        """Input edges an arc-length interval runs along, in order.

        Edge ``e`` of the input joins input vertices ``e`` and ``e + 1``.

        Parameters
        ----------
        start, length : float
            Arc-length interval (``length > 0``); may wrap past the origin.

        Returns
        -------
        tuple of int
        """
        m = self.path_vertices.shape[0]
        L = self.length
        first = int(np.clip(np.searchsorted(self.path_arc, start % L, side="right") - 1, 0, m - 1))
        end = start + length
        k0 = int(np.floor(start / L))
        ks = np.arange(k0, int(np.floor(end / L)) + 1)
        unrolled = (self.path_arc[:-1][None, :] + L * ks[:, None]).ravel()
        passed = int(np.count_nonzero((unrolled > start) & (unrolled < end)))
        path_edges = (first + np.arange(passed + 1)) % m
        return tuple(int(e) for e in self.path_edge_ids[path_edges])

    def as_linestring(self) -> LineString:
        """The closed path as a shapely LineString (first vertex repeated), local coordinates."""
        return LineString(np.vstack([self.path_vertices, self.path_vertices[:1]]))


def polygon_parts(geom) -> list[Polygon]:
    """The non-empty polygons of a (possibly mixed or empty) shapely geometry."""
    if geom is None or geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    out: list[Polygon] = []
    for part in shapely.get_parts(geom):
        if isinstance(part, Polygon):
            if not part.is_empty:
                out.append(part)
        elif isinstance(part, MultiPolygon) or part.geom_type == "GeometryCollection":
            out.extend(polygon_parts(part))
    return out


def gap_to_line(width: float, a: np.ndarray, b: np.ndarray, q: np.ndarray) -> float:
    """``W - h``, ``h`` the distance of ``q`` from the line through ``a`` and ``b``, to 3 ulps.

    Parameters
    ----------
    width : float
        W.
    a, b : (2,) ndarray
        Two points of the line (an edge's two vertices).
    q : (2,) ndarray
        The point.

    Returns
    -------
    float
        Computed as ``(W^2 |e|^2 - c^2) / (|e|^2 (W + h))`` with ``e = b - a`` and
        ``c = cross(e, q - a)``, the numerator in exact rational arithmetic
        (floats are rationals): no rounding cancels, however close ``W`` is to
        ``h``. ``W - h`` computed from a rounded ``h`` would be off by an ulp
        of ``W``, which near tangency (``W`` a relative 1e-12 above ``h``) is
        all of it; a float unit normal of a side not along the axes is off by
        about as much.

    Notes
    -----
    A dozen operations on Python fractions (some 20 microseconds): for the few
    near-tangent pairs of a width-limited program only.
    """
    from fractions import Fraction

    ax, ay, bx, by, qx, qy = (Fraction(float(v)) for v in (*a, *b, *q))
    ex, ey = bx - ax, by - ay
    c = ex * (qy - ay) - ey * (qx - ax)
    e2 = ex * ex + ey * ey
    w = Fraction(float(width))
    h = abs(float(c)) / np.sqrt(float(e2))
    return float(w * w * e2 - c * c) / (float(e2) * (float(width) + h))


def sine_between(a1: np.ndarray, b1: np.ndarray, a2: np.ndarray, b2: np.ndarray) -> float:
    """``cross(t1, t2)`` of the unit directions of ``a1 -> b1`` and ``a2 -> b2``.

    Exactly 0 for parallel sides (the cross product of the exact differences
    is formed in rational arithmetic), where the cross product of two rounded
    unit tangents would be an ulp or so.
    """
    from fractions import Fraction

    x1, y1, u1, v1, x2, y2, u2, v2 = (Fraction(float(v)) for v in (*a1, *b1, *a2, *b2))
    e1x, e1y, e2x, e2y = u1 - x1, v1 - y1, u2 - x2, v2 - y2
    c = e1x * e2y - e1y * e2x
    if c == 0:
        return 0.0
    return float(c) / np.sqrt(float(e1x * e1x + e1y * e1y) * float(e2x * e2x + e2y * e2y))


def _turned(x: np.ndarray, ang: np.ndarray) -> np.ndarray:
    """Points ``x`` (p, 2) turned by each angle of ``ang`` (m,): (m, p, 2)."""
    c, s = np.cos(ang)[:, None], np.sin(ang)[:, None]
    x0, y0 = x[None, :, 0], x[None, :, 1]
    return np.stack([c * x0 - s * y0, s * x0 + c * y0], axis=-1)


#: Periods already found, by ring (weakly: a ring's entry goes with the ring), then by
#: tolerances: the period depends on the ring alone, and a sweep asks for it at
#: every friction.
_PERIODS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def rotation_period(ring: Ring, tol: float, angle_tol: float = CONE_OVERLAP_ATOL) -> int:
    """Smallest ``p`` such that a rotation of the plane moves every vertex ``k`` to ``k + p``.

    Parameters
    ----------
    ring : Ring
    tol : float
        Largest distance between vertex ``k p + i`` and the image of vertex
        ``i`` under the rotation applied ``k`` times, for every ``k`` (not
        only the first: the errors of successive turns do not add up), and
        largest difference between the lengths of edges ``k p + i`` and ``i``
        (:data:`~icropt.tolerances.SYMMETRY_RTOL` times the object's size in
        the solver).
    angle_tol : float, optional
        Largest angle between the image of edge ``i``'s direction and edge
        ``k p + i``'s, and between the measured turn and a whole fraction
        ``2 pi j / (n / p)`` of a full turn.

    Returns
    -------
    int
        A divisor of ``ring.n``: ``ring.n`` itself when no smaller one works
        (every ring has that period). Blocked edges must map onto blocked
        edges. A regular n-gon has period 1, a rectangle 2, an ellipse with an
        even number of vertices at equal parametric steps ``n / 2``.

    Notes
    -----
    The rotation is about the mean of the vertices (which it fixes), by the
    whole fraction of a turn nearest the angle from edge 0's direction to
    edge ``p``'s, so that ``n / p`` turns make exactly one. Every vertex is
    then within ``tol`` of its ideal position on a polygon with that exact
    symmetry, up to one rigid motion, and every two vertices ``p`` apart
    within ``2 tol`` of the rotation of each other. O(n) per divisor of n
    tried, most refused by the edge lengths alone, once per ring and
    tolerances (remembered while the ring lives). Force closure depends
    only on the rings' shape, so G is then the same after the diagonal shift
    by ``p`` cells, within that tolerance: the optimiser searches only the
    ranges starting in the first ``p`` columns (``docs/algorithms.md``,
    section 3).
    """
    known = _PERIODS.setdefault(ring, {})
    if (tol, angle_tol) not in known:
        known[(tol, angle_tol)] = _rotation_period(ring, tol, angle_tol)
    return known[(tol, angle_tol)]


def _rotation_period(ring: Ring, tol: float, angle_tol: float) -> int:
    n = ring.n
    lengths, t, v = ring.edge_lengths, ring.tangents, ring.vertices
    rel = v - v.mean(axis=0)
    for p in range(1, n):
        if n % p:
            continue
        m = n // p
        if np.any(np.abs(lengths.reshape(m, p) - lengths[:p]) > tol):
            continue
        if np.any(ring.blocked.reshape(m, p) != ring.blocked[:p]):
            continue
        measured = float(np.arctan2(t[0, 0] * t[p, 1] - t[0, 1] * t[p, 0], t[0] @ t[p]))
        turn = 2.0 * np.pi * np.round(measured * m / (2.0 * np.pi)) / m
        if abs(measured - turn) > angle_tol:
            continue
        ang = turn * np.arange(m)
        tt = _turned(t[:p], ang)
        tk = t.reshape(m, p, 2)
        cross = tt[..., 0] * tk[..., 1] - tt[..., 1] * tk[..., 0]
        if np.any(np.abs(np.arctan2(cross, np.sum(tt * tk, axis=-1))) > angle_tol):
            continue
        miss = _turned(rel[:p], ang) - rel.reshape(m, p, 2)
        if np.any(np.hypot(miss[..., 0], miss[..., 1]) > tol):
            continue
        return p
    return n


@dataclass(frozen=True, eq=False)
class GraspObject:
    """A validated object: its rings, its size and its placement.

    Attributes
    ----------
    rings : tuple of Ring
        Boundary rings in shapely order.
    geometry : shapely Polygon or MultiPolygon
        The object as given (validated), in input coordinates.
    scale : float
        Diagonal of the bounding box; all tolerances are relative to it.
    origin : (2,) ndarray
        Input coordinates of the local origin: input = local + origin.
    """

    rings: tuple[Ring, ...]
    geometry: Polygon | MultiPolygon
    scale: float
    origin: np.ndarray = field(default_factory=lambda: _frozen(np.zeros(2)), repr=False)

    @property
    def n_vertices(self) -> int:
        """Total number of input vertices over all rings."""
        return sum(r.n_input for r in self.rings)

    @property
    def n_edges(self) -> int:
        """Total number of solver edges over all rings (after merging collinear edges)."""
        return sum(r.n for r in self.rings)

    def ring_pairs(self) -> list[tuple[int, int]]:
        """All unordered ring pairs ``(r, r2)`` with ``r <= r2``."""
        k = len(self.rings)
        return [(a, b) for a in range(k) for b in range(a, k)]

    def to_input(self, points: np.ndarray) -> np.ndarray:
        """Local coordinates -> input coordinates."""
        return np.asarray(points, dtype=float) + self.origin

    def to_local(self, points: np.ndarray) -> np.ndarray:
        """Input coordinates -> local coordinates."""
        return np.asarray(points, dtype=float) - self.origin

    def restricted(self, allowed) -> GraspObject:
        """The object with contacts allowed only on given boundary intervals.

        Parameters
        ----------
        allowed : sequence of (k_r, 2) array_like, one per ring
            Disjoint sorted closed arc-length intervals ``[start, end]`` with
            ``0 <= start < end <= L`` per ring (a ring's list may be empty: no
            contact on that ring at all).

        Returns
        -------
        GraspObject
            The same rings with solver edges split at every interval end that
            falls inside an edge, and the edges outside the intervals marked
            ``blocked``. Interval ends within
            :data:`~icropt.tolerances.DUPLICATE_VERTEX_RTOL` of a vertex snap
            onto it, so no edge shorter than that is created.

        Notes
        -----
        O(n + k) per ring for n edges and k interval ends.
        """
        if len(allowed) != len(self.rings):
            raise ParameterError(
                f"allowed must hold one interval list per ring ({len(self.rings)}), "
                f"got {len(allowed)}"
            )
        tol = DUPLICATE_VERTEX_RTOL * self.scale
        arrays = []
        for ring, a in zip(self.rings, allowed, strict=True):
            try:
                arr = np.asarray(a, dtype=float)
            except (TypeError, ValueError):
                raise ParameterError(
                    f"allowed[{ring.index}] must be an array of [start, end] intervals"
                ) from None
            if arr.size == 0:
                arr = np.zeros((0, 2))
            if arr.ndim != 2 or arr.shape[1] != 2:
                raise ParameterError(
                    f"allowed[{ring.index}] must be a (k, 2) array of [start, end] intervals, "
                    f"got shape {arr.shape}"
                )
            if not np.all(np.isfinite(arr)):
                raise ParameterError(f"allowed[{ring.index}] holds a non-finite arc length")
            if np.any(arr[:, 1] <= arr[:, 0]) or np.any(arr[1:, 0] < arr[:-1, 1]):
                raise ParameterError(
                    f"allowed[{ring.index}] must hold disjoint sorted intervals with start < end"
                )
            arrays.append(arr)
        rings = tuple(_restrict(ring, a, tol) for ring, a in zip(self.rings, arrays, strict=True))
        return replace(self, rings=rings)


def _restrict(ring: Ring, allowed: np.ndarray, tol: float) -> Ring:
    L = ring.length
    cuts = np.clip(allowed.ravel(), 0.0, L)
    # snap interval ends onto nearby vertices, then split the edges at the others
    near = np.searchsorted(ring.arc, cuts)
    lo = ring.arc[np.clip(near - 1, 0, ring.n)]
    hi = ring.arc[np.clip(near, 0, ring.n)]
    snapped = np.where(cuts - lo <= tol, lo, np.where(hi - cuts <= tol, hi, cuts))
    new = np.unique(snapped[(snapped > 0) & (snapped < L)])
    new = new[~np.isin(new, ring.arc)]
    if new.shape[0] > 1:
        # cuts closer than tol to each other are one: no edge shorter than that
        new = new[np.concatenate([[True], np.diff(new) > tol])]
    arc = np.union1d(ring.arc, new)
    edge = np.clip(np.searchsorted(ring.arc, arc[:-1], side="right") - 1, 0, ring.n - 1)
    off = arc[:-1] - ring.arc[edge]
    vertices = ring.vertices[edge] + off[:, None] * ring.tangents[edge]
    vertices[off == 0] = ring.vertices[edge[off == 0]]
    mids = 0.5 * (arc[:-1] + arc[1:])
    ends = snapped.reshape(-1, 2)
    if ends.shape[0]:
        pos = np.searchsorted(ends[:, 0], mids, side="right") - 1
        ok = (pos >= 0) & (mids < ends[np.clip(pos, 0, None), 1])
    else:
        ok = np.zeros(mids.shape, dtype=bool)
    return replace(
        ring,
        vertices=_frozen(vertices),
        edge_lengths=_frozen(np.diff(arc)),
        arc=_frozen(arc),
        tangents=_frozen(ring.tangents[edge]),
        normals=_frozen(ring.normals[edge]),
        blocked=_frozen(~ok | ring.blocked[edge], dtype=bool),
    )


def _clean_ring(coords: np.ndarray, scale: float, where: str):
    """Drop the closing vertex and repeated consecutive vertices.

    Returns the kept points, their input vertex numbers, the number of input
    vertices, and for each kept vertex the input edge (of non-zero length)
    from it to the next kept one, in input order.
    """
    pts = np.asarray(coords, dtype=float)[:, :2]
    if len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    n_input = len(pts)
    tol = DUPLICATE_VERTEX_RTOL * scale
    step = np.hypot(*(np.roll(pts, -1, axis=0) - pts).T)
    keep = [0]
    for k in range(1, len(pts)):
        if np.hypot(*(pts[k] - pts[keep[-1]])) > tol:
            keep.append(k)
    while len(keep) > 1 and np.hypot(*(pts[keep[-1]] - pts[0])) <= tol:
        keep.pop()
    if len(keep) < 3:
        raise TooFewVerticesError(
            f"{where} has fewer than three distinct vertices (vertices closer than "
            f"{DUPLICATE_VERTEX_RTOL:g} x the object's size count as one)"
        )
    ids = np.asarray(keep)
    # between two kept vertices the input may repeat either of them: its edge is
    # the longest input edge in between (the others join copies of one vertex)
    nxt = np.append(ids[1:], ids[0] + n_input)
    pair_edge = ids.copy()
    for k in np.flatnonzero(nxt - ids > 1):
        span = np.arange(ids[k], nxt[k]) % n_input
        pair_edge[k] = span[int(np.argmax(step[span]))]
    return pts[ids], ids, n_input, pair_edge


def _signed_area(pts: np.ndarray) -> float:
    """Shoelace area of local coordinates, taken about the first vertex (no cancellation)."""
    q = pts - pts[0]
    x, y = q[:, 0], q[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _collinear_keep(pts: np.ndarray, tol: float) -> np.ndarray:
    """Which vertices survive merging of collinear consecutive edges (vertex 0 always does).

    A vertex goes when it lies within ``tol`` of the chord between its
    neighbours, strictly between them; a run of such vertices goes only when
    every one of them lies within ``tol`` of the chord of the run's two kept
    neighbours, strictly between them (so merging never moves the boundary
    by more than ``tol``).
    """
    n = len(pts)
    prev = np.roll(pts, 1, axis=0)
    nxt = np.roll(pts, -1, axis=0)
    a, b = pts - prev, nxt - pts
    chord = nxt - prev
    clen = np.hypot(chord[:, 0], chord[:, 1])
    cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    forward = (a[:, 0] * b[:, 0] + a[:, 1] * b[:, 1]) > 0
    cand = forward & (np.abs(cross) <= tol * clen)
    cand[0] = False
    if not cand.any():
        return np.ones(n, dtype=bool)
    # runs of candidates: each between two kept vertices
    start = cand & ~np.roll(cand, 1)
    run = np.cumsum(start) - 1
    idx = np.flatnonzero(cand)
    rid = run[idx]
    starts = np.flatnonzero(start)
    last = idx[np.append(rid[1:] != rid[:-1], True)]
    p0 = pts[starts - 1]
    p1 = pts[(last + 1) % n]
    d = p1 - p0
    dl = np.hypot(d[:, 0], d[:, 1])
    q = pts[idx] - p0[rid]
    off = np.abs(q[:, 0] * d[rid, 1] - q[:, 1] * d[rid, 0]) / dl[rid]
    along = (q[:, 0] * d[rid, 0] + q[:, 1] * d[rid, 1]) / dl[rid]
    ok_v = (off <= tol) & (along > 0) & (along < dl[rid])
    ok_run = np.ones(len(starts), dtype=bool)
    np.logical_and.at(ok_run, rid, ok_v)
    keep = np.ones(n, dtype=bool)
    keep[idx[ok_run[rid]]] = False
    return keep


def _make_ring(
    pts: np.ndarray, ids: np.ndarray, n_input: int, pair_edge: np.ndarray, index: int,
    polygon: int, kind: str, where: str, collinear_tol: float,
) -> Ring:  # fmt: skip
    area = _signed_area(pts)
    if area == 0.0:
        raise TooFewVerticesError(f"{where} has zero area")
    want_ccw = kind == "exterior"
    reversed_ = (area > 0) != want_ccw
    edge_ids = pair_edge
    if reversed_:
        # reverse, keeping the first input vertex first; the path edge from kept
        # vertex q to q - 1 is the input pair (q - 1, q)
        order = np.concatenate([[0], np.arange(len(pts) - 1, 0, -1)])
        pts = pts[order]
        ids = ids[order]
        edge_ids = pair_edge[np.roll(order, -1)]
    seg = np.roll(pts, -1, axis=0) - pts
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    path_arc = np.concatenate([[0.0], np.cumsum(seg_len)])
    keep = _collinear_keep(pts, collinear_tol) if collinear_tol > 0 else np.ones(len(pts), bool)
    kept = np.flatnonzero(keep)
    verts = pts[kept]
    arc = np.concatenate([path_arc[kept], path_arc[-1:]])
    edges = np.roll(verts, -1, axis=0) - verts
    chord = np.hypot(edges[:, 0], edges[:, 1])
    tangents = edges / chord[:, None]
    normals = np.column_stack([-tangents[:, 1], tangents[:, 0]])
    # each edge's length summed from its own segments, not as a difference of arc
    # lengths: an edge far shorter than the ring keeps its full precision
    lengths = np.add.reduceat(seg_len, kept)
    return Ring(
        index=index,
        polygon=polygon,
        kind=kind,
        vertices=_frozen(verts),
        edge_lengths=_frozen(lengths),
        arc=_frozen(arc),
        tangents=_frozen(tangents),
        normals=_frozen(normals),
        blocked=_frozen(np.zeros(len(verts), dtype=bool), dtype=bool),
        path_vertices=_frozen(pts),
        path_arc=_frozen(path_arc),
        path_ids=_frozen(ids, dtype=np.int64),
        path_edge_ids=_frozen(edge_ids, dtype=np.int64),
        n_input=int(n_input),
        reversed=bool(reversed_),
    )


def _local_origin(minx: float, miny: float, maxx: float, maxy: float, scale: float):
    """The point subtracted from the input's coordinates, per coordinate.

    0 unless the bounding box's centre is farther than
    :data:`~icropt.tolerances.CENTRE_RATIO` sizes from it; then the centre
    rounded to a multiple of ``2^k``, the largest power of two not above the
    size. Every coordinate of the object is then a multiple of the spacing of
    floats at that origin (which is at most ``2^k``: validation refuses an
    object smaller than :data:`~icropt.tolerances.MIN_RESOLUTION` spacings
    across, :func:`icropt.readers.validate.validate`) and within one size of it, so
    the subtraction is exact: the local coordinates are those of the input,
    translated without rounding, and far from the origin the object is solved
    as it would be at the origin.
    """
    step = 2.0 ** np.floor(np.log2(scale))
    centre = np.array([0.5 * minx + 0.5 * maxx, 0.5 * miny + 0.5 * maxy])
    aligned = step * np.round(centre / step)
    return np.where(np.abs(centre) > CENTRE_RATIO * scale, aligned, 0.0)


def grasp_object(geometry, *, merge_collinear: bool = True) -> GraspObject:
    """Build a :class:`GraspObject` from any accepted input.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like, os.PathLike or GraspObject
        A shapely geometry, WKT, GeoJSON, icropt's JSON form, the vertices
        of a simple polygon, or a path to a file.
        See :func:`icropt.readers.load_geometry`.
    merge_collinear : bool
        Merge exactly collinear consecutive edges (within
        :data:`~icropt.tolerances.COLLINEAR_RTOL` of the object's size) into
        one solver edge. Results do not change (beyond that tolerance) and are
        still reported in the input's vertex numbering; pixel contours, mostly
        collinear runs, solve several times faster.

    Returns
    -------
    GraspObject

    Raises
    ------
    icropt.errors.InputError
        With a message naming the problem and where it is.

    Notes
    -----
    Runs in O(n log n) for n vertices (shapely's validity check).
    """
    if isinstance(geometry, GraspObject):
        return geometry
    from .readers import load_geometry  # input stage; no cycle at import time

    geom = load_geometry(geometry)
    minx, miny, maxx, maxy = geom.bounds
    scale = float(np.hypot(maxx - minx, maxy - miny))
    extent = max(abs(minx), abs(miny), abs(maxx), abs(maxy))
    if not (MIN_SIZE <= scale and extent <= MAX_EXTENT):
        raise GeometryError(
            f"the object's size {scale:.3g} (coordinates up to {extent:.3g}) is outside the "
            f"supported range [{MIN_SIZE:g}, {MAX_EXTENT:g}]; rescale the coordinates "
            "(lengths scale with them, areas with their square)"
        )
    # validation refused objects below MIN_RESOLUTION spacings across: exact below
    origin = _local_origin(minx, miny, maxx, maxy, scale)
    polys = list(geom.geoms) if isinstance(geom, MultiPolygon) else [geom]
    rings: list[Ring] = []
    ctol = COLLINEAR_RTOL * scale if merge_collinear else 0.0
    for p, poly in enumerate(polys):
        parts = [("exterior", poly.exterior)] + [("hole", h) for h in poly.interiors]
        for h, (kind, lr) in enumerate(parts):
            where = f"ring {len(rings)} (polygon {p} {kind}" + (
                f" {h - 1})" if kind == "hole" else ")"
            )
            coords = np.asarray(lr.coords)[:, :2] - origin
            pts, ids, n_input, pair_edge = _clean_ring(coords, scale, where)
            rings.append(_make_ring(pts, ids, n_input, pair_edge, len(rings), p, kind, where, ctol))
    return GraspObject(rings=tuple(rings), geometry=geom, scale=scale, origin=_frozen(origin))
