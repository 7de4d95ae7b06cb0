"""The one validation path that every reader's output goes through.

:func:`validate` turns raw rings (see :mod:`icropt.readers._util`) into a
shapely ``Polygon`` or ``MultiPolygon`` after checking, in this order, over
the whole object:

0. the number of vertices (at most :data:`MAX_VERTICES`), before any other work;
1. finite coordinates;
2. a size in the supported range, at least three distinct vertices and some
   area in every ring;
3. every ring simple (no crossing, no touching itself);
4. holes inside their shell, apart from it and from each other;
5. parts apart (no overlap, no touching);
6. shapely's validity, as a safety net.

Every message names the ring, e.g. ``ring 2 (polygon 1 hole 0) self-intersects
near (1.5, 0.2)``. Rings are numbered in shapely order over the whole object:
for each polygon its exterior, then its holes.

The tests of area, collinearity and the fast simplicity test work on
coordinates relative to the centre of the object's bounding box, so an object
far from the origin (say at 1e9) is judged as the same object at the origin.
"""

from __future__ import annotations

import re
import weakref

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from .._messages import one_line
from ..errors import (
    GeometryError,
    HoleOutsideShellError,
    NonFiniteError,
    NotPolygonalError,
    OverlappingPartsError,
    SelfIntersectionError,
    TooFewVerticesError,
    TooLargeError,
)
from ..tolerances import DUPLICATE_VERTEX_RTOL, MAX_EXTENT, MIN_RESOLUTION, MIN_SIZE
from ._util import Parts, label, place, xy

__all__ = ["MAX_VERTICES", "validate", "from_shapely", "n_vertices", "check_vertex_count"]

MAX_VERTICES = 200_000
"""Most coordinate positions (closing vertices included) an object may have.

An object with more is refused right after parsing, before any validation:
validating and solving it would take minutes and gigabytes (the solver's own
limit, :class:`~icropt.errors.TooLargeError`, is reached well below this for
most shapes). Simplify such an outline first (shapely's ``simplify(tol)``, or
``--simplify TOL`` on the command line, which reads up to ten times more)."""

#: Smallest turn (radians, roughly) of each edge around the ring's centre that
#: lets :func:`_is_radially_monotone` call a ring simple without shapely.
_MONOTONE_MARGIN = 1e-9

#: Geometries this module returned, by identity: validating one again is free.
_VALIDATED: weakref.WeakValueDictionary[int, BaseGeometry] = weakref.WeakValueDictionary()


# ---------------------------------------------------------------------------
# small helpers


def _some_point(geom: BaseGeometry) -> tuple[float, float] | None:
    """Return a point of ``geom`` (inside it if it has area), or None if it is empty."""
    if shapely.is_empty(geom):
        return None
    if shapely.area(geom) > 0:
        geom = shapely.point_on_surface(geom)
    pts = shapely.get_coordinates(geom)
    if len(pts) == 0:
        return None
    return float(pts[0, 0]), float(pts[0, 1])


def _near(point: tuple[float, float] | None) -> str:
    return "" if point is None else f" near {xy(*point)}"


def from_shapely(geom: BaseGeometry) -> tuple[Parts, bool]:
    """Return the raw rings of a shapely geometry, and whether it is a MultiPolygon.

    Parameters
    ----------
    geom : shapely geometry
        Should be a non-empty ``Polygon`` or ``MultiPolygon``.

    Returns
    -------
    parts : list of list of (n, 2) ndarray
        For each polygon its exterior, then its holes (2D coordinates).
    multi : bool
        True for a ``MultiPolygon``.

    Raises
    ------
    icropt.errors.NotPolygonalError
        ``geom`` is another kind of geometry, or empty.
    """
    if isinstance(geom, Polygon):
        polys, multi = [geom], False
    elif isinstance(geom, MultiPolygon):
        polys, multi = list(geom.geoms), True
    else:
        raise NotPolygonalError(f"expected a Polygon or MultiPolygon, got a {geom.geom_type}")
    if geom.is_empty:
        raise NotPolygonalError(f"empty {geom.geom_type}")
    parts = []
    for p, poly in enumerate(polys):
        if poly.is_empty:
            raise NotPolygonalError(f"polygon {p} of the MultiPolygon is empty")
        rings = [shapely.get_coordinates(poly.exterior)]
        rings += [shapely.get_coordinates(h) for h in poly.interiors]
        parts.append(rings)
    return parts, multi


def check_vertex_count(n: int, max_vertices: int | None, *, about: bool = False) -> None:
    """Refuse ``n`` coordinate positions when there are more than ``max_vertices``.

    Raises
    ------
    icropt.errors.TooLargeError
        Naming the count, the limit and what to do.
    """
    if max_vertices is None or n <= max_vertices:
        return
    what = f"about {n}" if about else str(n)
    raise TooLargeError(
        f"the object has {what} vertices, more than icropt reads ({max_vertices}); "
        "simplify the outline first (shapely's simplify(tol), or --simplify TOL "
        "on the command line)"
    )


def cached(geom: object) -> BaseGeometry | None:
    """Return ``geom`` if this module validated that very object, else None."""
    if isinstance(geom, (Polygon, MultiPolygon)) and _VALIDATED.get(id(geom)) is geom:
        return geom
    return None


def n_vertices(geom: Polygon | MultiPolygon) -> int:
    """Count the distinct vertices of a validated geometry.

    Parameters
    ----------
    geom : shapely.Polygon or shapely.MultiPolygon
        A geometry returned by :func:`validate` (or :func:`icropt.readers.load_geometry`).

    Returns
    -------
    int
        Vertices over all rings, without closing vertices and without
        consecutive repeats closer than
        :data:`~icropt.tolerances.DUPLICATE_VERTEX_RTOL` times the object's size.

    Notes
    -----
    Runs in O(n) for n coordinates (numpy; no Python loop over vertices).
    """
    parts, _ = from_shapely(geom)
    scale = _scale(parts)
    tol = DUPLICATE_VERTEX_RTOL * scale
    return sum(_distinct_vertices(a, tol) for rings in parts for a in rings)


# ---------------------------------------------------------------------------
# ring predicates (on coordinates relative to the object's centre)


def _scale(parts: Parts) -> float:
    pts = [a for rings in parts for a in rings if len(a)]
    if not pts:
        return 0.0
    allpts = np.concatenate(pts)
    with np.errstate(over="ignore", invalid="ignore"):
        side = allpts.max(axis=0) - allpts.min(axis=0)
        return float(np.hypot(side[0], side[1]))


def _distinct_vertices(a: np.ndarray, tol: float) -> int:
    """Count vertices left without consecutive duplicates and the closing vertex."""
    if len(a) == 0:
        return 0
    d = np.roll(a, -1, axis=0) - a
    return max(int(np.count_nonzero(np.hypot(d[:, 0], d[:, 1]) > tol)), 1)


def _exactly_distinct(a: np.ndarray) -> int:
    """Count vertices left without exactly repeated consecutive ones and the closing one."""
    if len(a) == 0:
        return 0
    return max(int(np.count_nonzero(np.any(np.roll(a, -1, axis=0) != a, axis=1))), 1)


def _is_collinear(c: np.ndarray) -> bool:
    """Tell whether every vertex of a ring (centred, in units of the size) lies on a line."""
    c = c - c[0]
    far = c[int(np.argmax(np.einsum("ij,ij->i", c, c)))]
    norm = float(np.hypot(far[0], far[1]))
    if norm == 0.0:
        return True
    d = far / norm
    off_line = np.abs(c[:, 0] * d[1] - c[:, 1] * d[0])
    return float(np.max(off_line)) <= DUPLICATE_VERTEX_RTOL


def _is_radially_monotone(c: np.ndarray) -> bool:
    """Tell, fast, whether a (centred) ring is surely simple (a sufficient test).

    True when, seen from the mean of its vertices, every edge turns the same
    way by a clear margin and the ring winds around it exactly once: then each
    ray from that point meets the ring once, so no two edges can meet. Convex
    and star-shaped rings pass; shapely's simplicity test, which can take a
    long time on such rings (many long, overlapping edges), is then skipped.
    """
    keep = np.any(c != np.roll(c, -1, axis=0), axis=1)
    b = c[keep]  # consecutive duplicates and the closing vertex dropped
    if len(b) < 3:
        return False
    u = b - b.mean(axis=0)
    v = np.roll(u, -1, axis=0)
    cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    dot = u[:, 0] * v[:, 0] + u[:, 1] * v[:, 1]
    norms = np.hypot(u[:, 0], u[:, 1]) * np.hypot(v[:, 0], v[:, 1])
    if cross[0] < 0:
        cross = -cross
    if not np.all(cross > _MONOTONE_MARGIN * norms):
        return False
    return float(np.sum(np.arctan2(cross, dot))) < 3 * np.pi  # winds once, not twice


def _ring_crossing(a: np.ndarray) -> tuple[float, float] | None:
    """Return a point where the closed ring ``a`` crosses or touches itself."""
    reason = shapely.is_valid_reason(shapely.polygons(a))
    m = re.search(r"\[\s*([^\s\]]+)\s+([^\s\]]+)", reason or "")
    if m:
        try:
            return float(m[1]), float(m[2])
        except ValueError:
            pass
    # GEOS gave no location: look for two edges that meet where they should not
    b = np.vstack([a, a[:1]])
    keep = np.concatenate([[True], np.any(b[1:] != b[:-1], axis=1)])
    b = b[keep]
    if len(b) < 3:
        return None
    segs = shapely.linestrings(np.stack([b[:-1], b[1:]], axis=1))
    n = len(segs)
    i, j = shapely.STRtree(segs).query(segs, predicate="intersects")
    for s, t in sorted(zip(i[i < j].tolist(), j[i < j].tolist(), strict=True)):
        inter = shapely.intersection(segs[s], segs[t])
        adjacent = t == s + 1 or (s == 0 and t == n - 1)
        if adjacent and shapely.get_dimensions(inter) < 1:
            continue  # the shared vertex
        return _some_point(inter)
    return None


# ---------------------------------------------------------------------------
# pairwise checks


def _check_holes(p: int, k0: int, arrays: list[np.ndarray], lrs: list[BaseGeometry]) -> None:
    """Check the holes of polygon ``p`` (ring ``k0`` is its shell) lie inside it, apart."""
    nh = len(arrays) - 1
    if nh == 0:
        return
    shell_lr, hole_lrs = lrs[0], lrs[1:]
    shell = shapely.polygons(shell_lr)
    shapely.prepare(shell)
    tree = shapely.STRtree(hole_lrs)
    hits = set(tree.query(shell_lr, predicate="intersects").tolist())
    first = np.array([r[0] for r in arrays[1:]])
    inside = shapely.contains_xy(shell, first[:, 0], first[:, 1])
    for h in range(nh):
        where = label(k0 + 1 + h, p, h)
        if h in hits:
            near = _near(_some_point(shapely.intersection(shell_lr, hole_lrs[h])))
            de9im = shapely.relate(hole_lrs[h], shell)  # hole ring against shell
            if de9im[2] == "F":  # nothing of it outside the shell
                raise HoleOutsideShellError(f"{where} touches its shell{near}")
            if de9im[0] == "F":  # nothing of it inside the shell
                raise HoleOutsideShellError(f"{where} lies outside its shell, touching it{near}")
            raise HoleOutsideShellError(f"{where} crosses its shell{near}")
        if not inside[h]:
            raise HoleOutsideShellError(f"{where} lies outside its shell")
    if nh < 2:
        return
    holes = shapely.polygons(hole_lrs)
    ia, ib = shapely.STRtree(holes).query(holes, predicate="intersects")
    pairs = sorted(zip(ia[ia < ib].tolist(), ib[ia < ib].tolist(), strict=True))
    if not pairs:
        return
    a, b = pairs[0]
    ka, kb = k0 + 1 + a, k0 + 1 + b
    if shapely.intersects(hole_lrs[a], hole_lrs[b]):
        point = _some_point(shapely.intersection(hole_lrs[a], hole_lrs[b]))
        verb = "cross" if shapely.overlaps(holes[a], holes[b]) else "touch"
        raise SelfIntersectionError(
            f"rings {ka} and {kb} (polygon {p} holes {a} and {b}) {verb}{_near(point)}"
        )
    if shapely.contains(holes[a], holes[b]):
        inner, outer = (kb, b), (ka, a)
    else:
        inner, outer = (ka, a), (kb, b)
    raise SelfIntersectionError(
        f"{label(inner[0], p, inner[1])} lies inside {label(outer[0], p, outer[1])}"
    )


def _check_parts(polys: list[Polygon]) -> None:
    """Check that no two parts of a multipolygon overlap or touch."""
    if len(polys) < 2:
        return
    ia, ib = shapely.STRtree(polys).query(polys, predicate="intersects")
    pairs = sorted(zip(ia[ia < ib].tolist(), ib[ia < ib].tolist(), strict=True))
    if not pairs:
        return
    a, b = pairs[0]
    inter = shapely.intersection(polys[a], polys[b])
    point = _some_point(inter)
    if shapely.area(inter) > 0:
        raise OverlappingPartsError(f"polygons {a} and {b} overlap{_near(point)}")
    raise OverlappingPartsError(
        f"polygons {a} and {b} touch{_near(point)}; parts must not overlap or touch"
    )


# ---------------------------------------------------------------------------
# the validation


def validate(
    parts: Parts, multi: bool, *, max_vertices: int | None = MAX_VERTICES
) -> Polygon | MultiPolygon:
    """Check raw rings and return them as a validated shapely geometry.

    Parameters
    ----------
    parts : list of list of (n, 2) ndarray
        For each polygon its shell, then its holes; each ring's coordinates as
        given (closing vertex repeated or not).
    multi : bool
        Return a ``MultiPolygon`` (even of one part) rather than a ``Polygon``.
    max_vertices : int or None, optional
        Refuse more coordinate positions than this (default
        :data:`MAX_VERTICES`); None for no limit.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        With 2D coordinates, rings in the order and orientation given.

    Raises
    ------
    icropt.errors.TooLargeError
        More than ``max_vertices`` coordinate positions.
    icropt.errors.GeometryError
        Or one of its subclasses, naming the ring and the place (see
        :func:`icropt.readers.load_geometry`).

    Notes
    -----
    O(n log n) for n vertices: pairwise checks use an STR-tree, and a ring that
    winds once around the mean of its vertices with every edge turning the
    same way (convex and star-shaped rings) skips shapely's simplicity test.
    """
    if not parts:
        raise NotPolygonalError("empty MultiPolygon" if multi else "empty Polygon")
    check_vertex_count(sum(len(a) for rings in parts for a in rings), max_vertices)
    flat = [
        (k, p, None if h == 0 else h - 1, a)
        for k, (p, h, a) in enumerate(
            (p, h, a) for p, rings in enumerate(parts) for h, a in enumerate(rings)
        )
    ]
    # 1. finite coordinates (before shapely sees them: NaN makes it warn)
    for k, p, h, a in flat:
        bad = ~np.isfinite(a)
        if bad.any():
            i = int(np.flatnonzero(bad.any(axis=1))[0])
            raise NonFiniteError(
                f"{label(k, p, h)} vertex {i} has a non-finite coordinate {xy(*a[i])}"
            )
    # 2. size in range, enough distinct vertices and some area, relative to the size
    scale = _scale(parts)
    if not np.isfinite(scale):
        raise GeometryError("coordinates are too large: the bounding box overflows")
    nonempty = [a for *_, a in flat if len(a)]
    centre = np.zeros(2)
    if nonempty:
        allpts = np.concatenate(nonempty)
        lo, hi = allpts.min(axis=0), allpts.max(axis=0)
        centre = lo + 0.5 * (hi - lo)
        extent = float(np.abs(allpts).max())
        if extent > MAX_EXTENT or (0 < scale < MIN_SIZE):
            raise GeometryError(
                f"the object's size {scale:.3g} (coordinates up to {extent:.3g}) is outside "
                f"the supported range [{MIN_SIZE:g}, {MAX_EXTENT:g}]; rescale the coordinates "
                "(lengths scale with them, areas with their square)"
            )
        spacing = float(np.spacing(extent))
        if 0 < scale < MIN_RESOLUTION * spacing:
            raise GeometryError(
                f"the object is {scale:.3g} across but lies {extent:.3g} from the origin, "
                f"where float64 coordinates are {spacing:.3g} apart: fewer than "
                f"{MIN_RESOLUTION:g} steps across it, too coarse to hold its shape (its "
                "coordinates have already lost it); translate the object nearer the origin "
                "before writing its coordinates"
            )
    tol = DUPLICATE_VERTEX_RTOL * scale
    centred = []
    for k, p, h, a in flat:
        n = _distinct_vertices(a, tol)
        if n < 3:
            why = ""
            if _exactly_distinct(a) > n:
                why = (
                    f"; vertices closer than {DUPLICATE_VERTEX_RTOL:g} x the object's size "
                    "count as one"
                )
            raise TooFewVerticesError(
                f"{label(k, p, h)} has fewer than three distinct vertices ({n} found{why})"
            )
        c = (a - centre) / scale
        if _is_collinear(c):
            raise TooFewVerticesError(f"{label(k, p, h)} has zero area")
        centred.append(c)
    # 3. each ring simple on its own
    lrs = [shapely.linearrings(a) for *_, a in flat]
    for k, p, h, a in flat:
        if not (_is_radially_monotone(centred[k]) or shapely.is_simple(lrs[k])):
            point = _ring_crossing(a)
            raise SelfIntersectionError(f"ring {k} self-intersects{_near(point)} ({place(p, h)})")
    # 4. holes inside their shell and apart; 5. parts apart
    polys = []
    k0 = 0
    for p, rings in enumerate(parts):
        ring_lrs = lrs[k0 : k0 + len(rings)]
        _check_holes(p, k0, rings, ring_lrs)
        polys.append(shapely.polygons(ring_lrs[0], holes=ring_lrs[1:] or None))
        k0 += len(rings)
    _check_parts(polys)
    geom = shapely.multipolygons(polys) if multi else polys[0]
    # 6. safety net; a lone ring's validity is exactly what was checked above
    if len(flat) > 1 and not shapely.is_valid(geom):
        raise GeometryError(f"invalid geometry: {one_line(shapely.is_valid_reason(geom), 100)}")
    remember(geom)
    return geom


def remember(geom: Polygon | MultiPolygon) -> None:
    """Record ``geom`` (a validated geometry) so that validating it again is free."""
    _VALIDATED[id(geom)] = geom
