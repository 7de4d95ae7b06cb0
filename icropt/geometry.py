"""Object rings and their arc-length parametrisation.

An object is one or more polygons, possibly with holes. Its boundary is a list
of closed rings, numbered in shapely order (for each polygon its exterior, then
its holes). Each ring is oriented with the material on its left (exterior
counter-clockwise, holes clockwise) and its arc length starts at its first
input coordinate.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from shapely.geometry import LineString, MultiPolygon, Polygon

from .errors import GeometryError, ParameterError, TooFewVerticesError
from .tolerances import DUPLICATE_VERTEX_RTOL, MAX_EXTENT, MIN_SIZE

__all__ = ["Ring", "GraspObject", "grasp_object"]


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=float)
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
        Vertices in boundary order; edge ``i`` runs from ``vertices[i]`` to
        ``vertices[(i + 1) % n]``.
    edge_lengths : (n,) ndarray
        Length of each edge.
    arc : (n + 1,) ndarray
        Arc length at each vertex: ``arc[0] == 0`` and ``arc[n] == length``.
    tangents : (n, 2) ndarray
        Unit edge directions.
    normals : (n, 2) ndarray
        Unit inward normals (tangents turned a quarter turn counter-clockwise).
    """

    index: int
    polygon: int
    kind: str
    vertices: np.ndarray
    edge_lengths: np.ndarray = field(repr=False)
    arc: np.ndarray = field(repr=False)
    tangents: np.ndarray = field(repr=False)
    normals: np.ndarray = field(repr=False)

    @property
    def n(self) -> int:
        """Number of edges (and vertices)."""
        return int(self.vertices.shape[0])

    @property
    def length(self) -> float:
        """Total arc length of the ring."""
        return float(self.arc[-1])

    def edge_at(self, s: np.ndarray | float) -> np.ndarray:
        """Edge index holding arc length ``s`` (taken modulo the ring length).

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
        """Boundary points and inward normals at arc lengths ``s``.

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
        """The boundary path from ``start`` to ``start + length``.

        Parameters
        ----------
        start, length : float
            Arc-length interval; may wrap past the ring's origin.

        Returns
        -------
        (k, 2) ndarray
            Its two end points and every vertex passed in between, in order.
        """
        if not (0 <= length <= self.length):
            raise ParameterError(f"length must lie in [0, {self.length}], got {length}")
        L = self.length
        end = start + length
        k0 = int(np.floor(start / L))
        # vertices strictly inside (start, end), unrolled over periods
        ks = range(k0, int(np.floor(end / L)) + 1)
        unrolled = (self.arc[:-1][None, :] + L * np.array(list(ks))[:, None]).ravel()
        inner = unrolled[(unrolled > start) & (unrolled < end)]
        s = np.concatenate([[start], inner, [end]])
        pts, _ = self.point_at(s)
        return pts

    def as_linestring(self) -> LineString:
        """The closed ring as a shapely LineString (first vertex repeated)."""
        return LineString(np.vstack([self.vertices, self.vertices[:1]]))


@dataclass(frozen=True, eq=False)
class GraspObject:
    """A validated object: its rings and its size.

    Attributes
    ----------
    rings : tuple of Ring
        Boundary rings in shapely order.
    geometry : shapely Polygon or MultiPolygon
        The object as given (validated), for plotting and output.
    scale : float
        Diagonal of the bounding box; all tolerances are relative to it.
    """

    rings: tuple[Ring, ...]
    geometry: Polygon | MultiPolygon
    scale: float

    @property
    def n_vertices(self) -> int:
        """Total number of vertices over all rings."""
        return sum(r.n for r in self.rings)

    def ring_pairs(self) -> list[tuple[int, int]]:
        """All unordered ring pairs ``(r, r2)`` with ``r <= r2``."""
        k = len(self.rings)
        return [(a, b) for a in range(k) for b in range(a, k)]


def _clean_ring(coords: np.ndarray, scale: float, where: str) -> np.ndarray:
    """Drop the closing vertex and repeated consecutive vertices."""
    pts = np.asarray(coords, dtype=float)[:, :2]
    if len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    tol = DUPLICATE_VERTEX_RTOL * scale
    keep = [0]
    for k in range(1, len(pts)):
        if np.linalg.norm(pts[k] - pts[keep[-1]]) > tol:
            keep.append(k)
    pts = pts[keep]
    while len(pts) > 1 and np.linalg.norm(pts[-1] - pts[0]) <= tol:
        pts = pts[:-1]
    if len(pts) < 3:
        raise TooFewVerticesError(f"{where} has fewer than three distinct vertices")
    return pts


def _signed_area(pts: np.ndarray) -> float:
    x, y = pts[:, 0], pts[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def _make_ring(pts: np.ndarray, index: int, polygon: int, kind: str, where: str) -> Ring:
    area = _signed_area(pts)
    if area == 0.0:
        raise TooFewVerticesError(f"{where} has zero area")
    want_ccw = kind == "exterior"
    if (area > 0) != want_ccw:
        # reverse, keeping the first input vertex first
        pts = np.vstack([pts[:1], pts[:0:-1]])
    edges = np.roll(pts, -1, axis=0) - pts
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    tangents = edges / lengths[:, None]
    normals = np.column_stack([-tangents[:, 1], tangents[:, 0]])
    arc = np.concatenate([[0.0], np.cumsum(lengths)])
    return Ring(
        index=index,
        polygon=polygon,
        kind=kind,
        vertices=_frozen(pts),
        edge_lengths=_frozen(lengths),
        arc=_frozen(arc),
        tangents=_frozen(tangents),
        normals=_frozen(normals),
    )


def grasp_object(geometry) -> GraspObject:
    """Build a :class:`GraspObject` from any accepted input.

    Parameters
    ----------
    geometry : shapely Polygon or MultiPolygon, str, dict, (N, 2) array_like or GraspObject
        A shapely geometry, WKT, GeoJSON, icropt's JSON form, or the vertices
        of a simple polygon. See :func:`icropt.io.load_geometry`.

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
    from .io import load_geometry  # input stage; no cycle at import time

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
    polys = list(geom.geoms) if isinstance(geom, MultiPolygon) else [geom]
    rings: list[Ring] = []
    for p, poly in enumerate(polys):
        parts = [("exterior", poly.exterior)] + [("hole", h) for h in poly.interiors]
        for h, (kind, lr) in enumerate(parts):
            where = f"ring {len(rings)} (polygon {p} {kind}" + (
                f" {h - 1})" if kind == "hole" else ")"
            )
            pts = _clean_ring(np.asarray(lr.coords), scale, where)
            rings.append(_make_ring(pts, len(rings), p, kind, where))
    return GraspObject(rings=tuple(rings), geometry=geom, scale=scale)
