"""Reading and validating object outlines.

:func:`load_geometry` turns any accepted input (a shapely geometry, WKT,
GeoJSON, icropt's JSON form or an array of vertices) into a validated shapely
``Polygon`` or ``MultiPolygon`` with 2D coordinates. :func:`read_geometry_file`
does the same for a file or standard input, and :func:`geometry_to_json` writes
icropt's JSON form back.

Rings are numbered in shapely order over the whole object: for each polygon
(part) its exterior, then its holes. Every error message names the ring, e.g.
``ring 2 (polygon 1 hole 0)``, and where possible the place, e.g.
``near (1.5, 0.2)``.
"""

from __future__ import annotations

import json
import numbers
import os
import re
import sys
from collections.abc import Mapping
from typing import Any

import numpy as np
import shapely
from shapely.errors import ShapelyError
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from .errors import (
    GeometryError,
    HoleOutsideShellError,
    NonFiniteError,
    NotPolygonalError,
    OverlappingPartsError,
    ParseError,
    SelfIntersectionError,
    TooFewVerticesError,
)
from .tolerances import DUPLICATE_VERTEX_RTOL, MAX_EXTENT, MIN_SIZE

__all__ = ["geometry_to_json", "load_geometry", "read_geometry_file"]

#: GeoJSON geometry types that are valid GeoJSON but not polygonal.
_NON_POLYGONAL_GEOJSON = frozenset(
    {"Point", "MultiPoint", "LineString", "MultiLineString", "GeometryCollection"}
)

#: Smallest turn (radians, roughly) of each edge around the ring's centre that
#: lets :func:`_is_radially_monotone` call a ring simple without shapely.
_MONOTONE_MARGIN = 1e-9

_ACCEPTED = (
    "a shapely Polygon or MultiPolygon, WKT, GeoJSON, icropt's JSON form "
    "or an (N, 2) array of vertices"
)


# ---------------------------------------------------------------------------
# small helpers


def _short(value: Any, limit: int = 40) -> str:
    """Return a one-line, shortened ``repr`` of ``value``."""
    text = " ".join(repr(value).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _one_line(text: str, limit: int = 120) -> str:
    """Return ``text`` on one line, shortened to ``limit`` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _xy(x: float, y: float) -> str:
    return f"({x:.6g}, {y:.6g})"


def _place(p: int, h: int | None) -> str:
    return f"polygon {p} exterior" if h is None else f"polygon {p} hole {h}"


def _label(k: int, p: int, h: int | None) -> str:
    """Return ``ring k (polygon p exterior)`` or ``ring k (polygon p hole h)``."""
    return f"ring {k} ({_place(p, h)})"


def _some_point(geom: BaseGeometry) -> tuple[float, float] | None:
    """Return a point of ``geom`` (inside it if it has area), or None if it is empty."""
    if shapely.is_empty(geom):
        return None
    if shapely.area(geom) > 0:
        geom = shapely.point_on_surface(geom)
    xy = shapely.get_coordinates(geom)
    if len(xy) == 0:
        return None
    return float(xy[0, 0]), float(xy[0, 1])


def _near(point: tuple[float, float] | None) -> str:
    return "" if point is None else f" near {_xy(*point)}"


# ---------------------------------------------------------------------------
# parsing: every input form becomes a list of parts, each a list of rings,
# each an (n, 2) float array exactly as given (closing vertex included or not)

_Parts = list[list[np.ndarray]]


class _Counter:
    """Ring numbers in shapely order, handed out while parsing."""

    def __init__(self) -> None:
        self.k = 0

    def next(self, p: int, h: int | None) -> str:
        where = _label(self.k, p, h)
        self.k += 1
        return where


def _is_number(c: Any) -> bool:
    return isinstance(c, numbers.Real) and not isinstance(c, (bool, np.bool_))


def _ring_from_ndarray(a: np.ndarray, where: str) -> np.ndarray:
    if a.dtype == object:
        return _ring_from_sequence(a.tolist(), where)
    if a.dtype.kind not in "iuf":
        raise ParseError(
            f"{where}: expected an array of numbers, got an array of dtype {a.dtype}",
        )
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ParseError(
            f"{where}: expected an (N, 2) array of vertices, got an array of shape {a.shape}",
        )
    return np.array(a[:, :2], dtype=float)


def _ring_from_sequence(seq: list | tuple, where: str) -> np.ndarray:
    out = np.empty((len(seq), 2), dtype=float)
    dim = None
    for i, item in enumerate(seq):
        pos = item.tolist() if isinstance(item, np.ndarray) and item.ndim == 1 else item
        if not isinstance(pos, (list, tuple)) or len(pos) not in (2, 3):
            raise ParseError(
                f"{where} vertex {i}: expected a pair of numbers [x, y], got {_short(pos)}",
            )
        for c in pos:
            if not _is_number(c):
                what = "a string" if isinstance(c, str) else type(c).__name__
                raise ParseError(
                    f"{where} vertex {i}: expected a number, got {what} {_short(c)}",
                )
        if dim is None:
            dim = len(pos)
        elif len(pos) != dim:
            raise ParseError(
                f"{where} vertex {i} has {len(pos)} coordinates but vertex 0 has {dim}",
            )
        try:
            out[i, 0] = float(pos[0])
            out[i, 1] = float(pos[1])
        except OverflowError:
            raise NonFiniteError(
                f"{where} vertex {i} has a coordinate too large for a float",
            ) from None
    return out


def _ring(value: Any, where: str) -> np.ndarray:
    """Return one ring's (n, 2) coordinates from a sequence or array of positions."""
    if isinstance(value, np.ndarray):
        return _ring_from_ndarray(value, where)
    if isinstance(value, (list, tuple)):
        return _ring_from_sequence(value, where)
    raise ParseError(
        f"{where}: expected a list of [x, y] vertices, got {type(value).__name__} {_short(value)}",
    )


def _rings_of_polygon(
    coords: Any,
    p: int,
    counter: _Counter,
    what: str,
) -> list[np.ndarray]:
    """Read GeoJSON Polygon coordinates: a list of rings, the exterior first."""
    if isinstance(coords, np.ndarray):
        coords = list(coords)
    if not isinstance(coords, (list, tuple)):
        raise ParseError(
            f"{what}: expected a list of rings, got {type(coords).__name__} {_short(coords)}",
        )
    rings = []
    for h, r in enumerate(coords):
        rings.append(_ring(r, counter.next(p, None if h == 0 else h - 1)))
    return rings


def _from_geojson_geometry(g: Mapping, ctx: str) -> tuple[_Parts, bool]:
    """Read a GeoJSON geometry; ``ctx`` prefixes messages (``""``, ``"feature 0: "``)."""
    t = g.get("type")
    if t in ("Polygon", "MultiPolygon"):
        if "coordinates" not in g:
            raise ParseError(f"{ctx}GeoJSON {t} has no 'coordinates'")
        coords = g["coordinates"]
        counter = _Counter()
        if t == "Polygon":
            what = f"{ctx}GeoJSON Polygon coordinates"
            rings = _rings_of_polygon(coords, 0, counter, what)
            if not rings:
                raise NotPolygonalError(f"{ctx}empty Polygon")
            return [rings], False
        if isinstance(coords, np.ndarray):
            coords = list(coords)
        if not isinstance(coords, (list, tuple)):
            raise ParseError(
                f"{ctx}GeoJSON MultiPolygon coordinates must be a list of polygons, "
                f"got {type(coords).__name__} {_short(coords)}"
            )
        if len(coords) == 0:
            raise NotPolygonalError(f"{ctx}empty MultiPolygon")
        parts = []
        for p, pc in enumerate(coords):
            what = f"{ctx}GeoJSON MultiPolygon polygon {p} coordinates"
            rings = _rings_of_polygon(pc, p, counter, what)
            if not rings:
                raise NotPolygonalError(
                    f"{ctx}polygon {p} of the MultiPolygon is empty",
                )
            parts.append(rings)
        return parts, True
    if t in _NON_POLYGONAL_GEOJSON:
        raise NotPolygonalError(
            f"{ctx}expected a Polygon or MultiPolygon, got a GeoJSON {t}",
        )
    raise ParseError(f"{ctx}unknown GeoJSON geometry type {_short(t)}")


def _from_feature(f: Mapping, ctx: str) -> tuple[_Parts, bool]:
    if "geometry" not in f:
        raise ParseError(f"{ctx}GeoJSON Feature has no 'geometry'")
    g = f["geometry"]
    if g is None:
        raise NotPolygonalError(f"{ctx}GeoJSON Feature has a null (empty) geometry")
    if not isinstance(g, Mapping):
        raise ParseError(
            f"{ctx}GeoJSON Feature geometry must be an object, got {type(g).__name__}",
        )
    return _from_geojson_geometry(g, ctx)


def _from_mapping(d: Mapping) -> tuple[_Parts, bool]:
    """Read GeoJSON (geometry, Feature, one-feature FeatureCollection) or icropt's form."""
    if "type" in d:
        t = d["type"]
        if t == "FeatureCollection":
            feats = d.get("features")
            if not isinstance(feats, (list, tuple)):
                raise ParseError("GeoJSON FeatureCollection has no 'features' list")
            if len(feats) != 1:
                raise ParseError(
                    f"GeoJSON FeatureCollection must hold exactly one feature, got {len(feats)}",
                )
            f = feats[0]
            if not isinstance(f, Mapping) or f.get("type") != "Feature":
                raise ParseError(
                    f"GeoJSON FeatureCollection feature 0 is not a Feature: {_short(f)}",
                )
            return _from_feature(f, "feature 0: ")
        if t == "Feature":
            return _from_feature(d, "")
        return _from_geojson_geometry(d, "")
    if "exterior" in d:
        extra = sorted(repr(k) for k in d if k not in ("exterior", "holes"))
        if extra:
            raise ParseError(
                f"unexpected key {extra[0]} in icropt JSON form "
                "(expected 'exterior' and optional 'holes')"
            )
        holes = d.get("holes")
        if holes is None:
            holes = []
        elif isinstance(holes, np.ndarray):
            holes = list(holes)
        if not isinstance(holes, (list, tuple)):
            raise ParseError(
                f"'holes' must be a list of rings, got {type(holes).__name__} {_short(holes)}",
            )
        rings = [_ring(d["exterior"], _label(0, 0, None))]
        rings += [_ring(r, _label(h + 1, 0, h)) for h, r in enumerate(holes)]
        return [rings], False
    keys = ", ".join(sorted(repr(k) for k in d)) or "none"
    raise ParseError(
        "JSON object has neither 'exterior' (icropt JSON form) nor 'type' (GeoJSON); "
        f"keys: {_one_line(keys, 60)}"
    )


def _from_shapely(geom: BaseGeometry) -> tuple[_Parts, bool]:
    if isinstance(geom, Polygon):
        polys, multi = [geom], False
    elif isinstance(geom, MultiPolygon):
        polys, multi = list(geom.geoms), True
    else:
        raise NotPolygonalError(
            f"expected a Polygon or MultiPolygon, got a {geom.geom_type}",
        )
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


def _from_text(text: str) -> tuple[_Parts, bool]:
    text = text.strip()
    if text.startswith("\ufeff"):
        text = text[1:].strip()
    if not text:
        raise ParseError(f"empty input: expected {_ACCEPTED}")
    if text[0] in "{[":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as e:
            raise ParseError(
                f"not valid JSON: {e.msg} at line {e.lineno} column {e.colno}",
            ) from None
        except RecursionError:
            raise ParseError("not valid JSON: nested too deeply") from None
        if isinstance(data, dict):
            return _from_mapping(data)
        return [[_ring(data, _label(0, 0, None))]], False
    try:
        # NaN coordinates make shapely warn; they are reported below instead
        with np.errstate(all="ignore"):
            geom = shapely.from_wkt(text)
    except (ShapelyError, ValueError) as e:
        msg = re.sub(r"^\w*Exception:\s*", "", _one_line(str(e)))
        raise ParseError(f"not valid WKT: {msg}") from None
    if geom is None:
        raise ParseError("not valid WKT: no geometry")
    return _from_shapely(geom)


def _parse(obj: Any) -> tuple[_Parts, bool]:
    if isinstance(obj, BaseGeometry):
        return _from_shapely(obj)
    if isinstance(obj, str):
        return _from_text(obj)
    if isinstance(obj, (bytes, bytearray)):
        try:
            text = bytes(obj).decode("utf-8")
        except UnicodeDecodeError as e:
            raise ParseError(
                f"input bytes are not UTF-8 text (at byte {e.start})",
            ) from None
        return _from_text(text)
    if isinstance(obj, Mapping):
        return _from_mapping(obj)
    if hasattr(obj, "__geo_interface__"):
        gi = obj.__geo_interface__
        if isinstance(gi, Mapping):
            return _from_mapping(gi)
    if isinstance(obj, (list, tuple, np.ndarray)) or hasattr(obj, "__array__"):
        if not isinstance(obj, (list, tuple)):
            obj = np.asarray(obj)
        return [[_ring(obj, _label(0, 0, None))]], False
    raise ParseError(
        f"cannot read a polygon from {type(obj).__name__} {_short(obj)}: expected {_ACCEPTED}",
    )


# ---------------------------------------------------------------------------
# validation


def _distinct_vertices(a: np.ndarray, tol: float) -> int:
    """Count vertices left without consecutive duplicates and the closing vertex."""
    if len(a) == 0:
        return 0
    d = np.roll(a, -1, axis=0) - a
    return max(int(np.count_nonzero(np.hypot(d[:, 0], d[:, 1]) > tol)), 1)


def _is_collinear(a: np.ndarray, scale: float) -> bool:
    """Tell whether every vertex of the ring lies on one line (it has no area at all)."""
    c = (a - a[0]) / scale
    far = c[int(np.argmax(np.einsum("ij,ij->i", c, c)))]
    d = far / np.hypot(far[0], far[1])
    off_line = np.abs(c[:, 0] * d[1] - c[:, 1] * d[0])
    return float(np.max(off_line)) <= DUPLICATE_VERTEX_RTOL


def _is_radially_monotone(a: np.ndarray) -> bool:
    """Tell, fast, whether the ring is surely simple (a sufficient test).

    True when, seen from the mean of its vertices, every edge turns the same
    way by a clear margin and the ring winds around it exactly once: then each
    ray from that point meets the ring once, so no two edges can meet. Convex
    and star-shaped rings pass; shapely's simplicity test, which can take a
    long time on such rings (many long, overlapping edges), is then skipped.
    """
    keep = np.any(a != np.roll(a, -1, axis=0), axis=1)
    b = a[keep]  # consecutive duplicates and the closing vertex dropped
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


def _check_holes(
    p: int,
    k0: int,
    arrays: list[np.ndarray],
    lrs: list[BaseGeometry],
) -> None:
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
        where = _label(k0 + 1 + h, p, h)
        if h in hits:
            near = _near(_some_point(shapely.intersection(shell_lr, hole_lrs[h])))
            de9im = shapely.relate(hole_lrs[h], shell)  # hole ring against shell
            if de9im[2] == "F":  # nothing of it outside the shell
                raise HoleOutsideShellError(f"{where} touches its shell{near}")
            if de9im[0] == "F":  # nothing of it inside the shell
                raise HoleOutsideShellError(
                    f"{where} lies outside its shell, touching it{near}",
                )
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
            f"rings {ka} and {kb} (polygon {p} holes {a} and {b}) {verb}{_near(point)}",
        )
    if shapely.contains(holes[a], holes[b]):
        inner, outer = (kb, b), (ka, a)
    else:
        inner, outer = (ka, a), (kb, b)
    raise SelfIntersectionError(
        f"{_label(inner[0], p, inner[1])} lies inside {_label(outer[0], p, outer[1])}",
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
        f"polygons {a} and {b} touch{_near(point)}; parts must not overlap or touch",
    )


def _validate(parts: _Parts, multi: bool) -> Polygon | MultiPolygon:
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
                f"{_label(k, p, h)} vertex {i} has a non-finite coordinate {_xy(*a[i])}",
            )
    # 2. enough distinct vertices and some area, relative to the object's size
    nonempty = [a for *_, a in flat if len(a)]
    if nonempty:
        allpts = np.concatenate(nonempty)
        with np.errstate(over="ignore", invalid="ignore"):
            side = allpts.max(axis=0) - allpts.min(axis=0)
            scale = float(np.hypot(side[0], side[1]))
    else:
        scale = 0.0
    if not np.isfinite(scale):
        raise GeometryError("coordinates are too large: the bounding box overflows")
    if nonempty:
        extent = float(np.abs(allpts).max())
        if extent > MAX_EXTENT or (0 < scale < MIN_SIZE):
            raise GeometryError(
                f"the object's size {scale:.3g} (coordinates up to {extent:.3g}) is outside "
                f"the supported range [{MIN_SIZE:g}, {MAX_EXTENT:g}]; rescale the coordinates "
                "(lengths scale with them, areas with their square)"
            )
    tol = DUPLICATE_VERTEX_RTOL * scale
    for k, p, h, a in flat:
        n = _distinct_vertices(a, tol)
        if n < 3:
            raise TooFewVerticesError(
                f"{_label(k, p, h)} has fewer than three distinct vertices ({n} found)",
            )
        if _is_collinear(a, scale):
            raise TooFewVerticesError(f"{_label(k, p, h)} has zero area")
    # 3. each ring simple on its own
    lrs = [shapely.linearrings(a) for *_, a in flat]
    for k, p, h, a in flat:
        if not (_is_radially_monotone(a) or shapely.is_simple(lrs[k])):
            point = _ring_crossing(a)
            suffix = f" ({_place(p, h)})"
            raise SelfIntersectionError(
                f"ring {k} self-intersects{_near(point)}{suffix}",
            )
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
        raise GeometryError(
            f"invalid geometry: {_one_line(shapely.is_valid_reason(geom))}",
        )
    return geom


# ---------------------------------------------------------------------------
# public API


def load_geometry(obj: Any) -> Polygon | MultiPolygon:
    """Read and validate an object outline.

    Parameters
    ----------
    obj : shapely Polygon or MultiPolygon, str, bytes, dict or (N, 2) array_like
        One of

        - a shapely ``Polygon`` or ``MultiPolygon``;
        - WKT text, e.g. ``"POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"``;
        - GeoJSON (text or dict): a Polygon or MultiPolygon geometry, a Feature
          holding one, or a FeatureCollection of exactly one such Feature;
        - icropt's JSON form (text or dict):
          ``{"exterior": [[x, y], ...], "holes": [[[x, y], ...], ...]}``, with
          ``"holes"`` optional;
        - the (N, 2) vertices of a simple polygon, as a numpy array or nested
          lists or tuples (or a JSON list).

        Text starting with ``{`` or ``[`` is JSON, other text is WKT; leading
        and trailing whitespace and a UTF-8 byte-order mark are ignored. Third
        (z) coordinates are accepted everywhere and dropped.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        The validated geometry with 2D coordinates, its rings in the order and
        orientation given (``MultiPolygon`` for multipolygon input, even of
        one part).

    Raises
    ------
    icropt.errors.ParseError
        The input is of an unsupported type, or text or JSON that cannot be
        read as one of the forms above.
    icropt.errors.NotPolygonalError
        The geometry is not a Polygon or MultiPolygon, or is empty.
    icropt.errors.NonFiniteError
        A coordinate is NaN or infinite.
    icropt.errors.TooFewVerticesError
        A ring has fewer than three distinct vertices, or zero area.
    icropt.errors.SelfIntersectionError
        A ring crosses or touches itself, or two holes of one polygon cross,
        touch or are nested.
    icropt.errors.HoleOutsideShellError
        A hole lies outside its shell, or crosses or touches it.
    icropt.errors.OverlappingPartsError
        Two polygons of a multipolygon overlap or touch.
    icropt.errors.GeometryError
        Any other reason shapely finds the geometry invalid.

    Notes
    -----
    Rings are numbered in shapely order over the whole object (for each
    polygon its exterior, then its holes), and messages name them, e.g.
    ``ring 2 (polygon 1 hole 0) lies outside its shell``. Collinear and
    repeated consecutive vertices are accepted.

    This is stricter than shapely's validity: every ring must be disjoint from
    every other, so a hole may not touch its shell or another hole, and parts
    may not touch, even at a single point.

    Pairwise checks use an STR-tree. A ring that winds once around the mean of
    its vertices with every edge turning the same way (convex and star-shaped
    rings) is simple and skips shapely's simplicity test, which can be slow
    on rings with many long edges; the rest is O(n log n) for n vertices.

    Examples
    --------
    >>> load_geometry("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))").area
    2.0
    >>> load_geometry([[0, 0], [2, 0], [2, 1]]).geom_type
    'Polygon'
    """
    parts, multi = _parse(obj)
    return _validate(parts, multi)


def read_geometry_file(path: str | os.PathLike) -> Polygon | MultiPolygon:
    """Read and validate an object outline from a file or standard input.

    Parameters
    ----------
    path : str or os.PathLike
        A UTF-8 text file holding WKT, GeoJSON, icropt's JSON form or a JSON
        list of vertices; ``"-"`` reads standard input.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        As :func:`load_geometry`.

    Raises
    ------
    icropt.errors.ParseError
        The file is missing, a directory, unreadable, not UTF-8 or empty; the
        message names the path.
    icropt.errors.InputError
        Any error of :func:`load_geometry`, its message prefixed with the path.
    """
    if not isinstance(path, (str, bytes, os.PathLike)):
        raise ParseError(
            f"expected a file path, got {type(path).__name__} {_short(path)}",
        )
    name = os.fsdecode(path)
    if name == "-":
        label = "standard input"
        text = _read_stdin()
    else:
        label = repr(name)
        text = _read_file(name, label)
    stripped = text.strip()
    if stripped.startswith("\ufeff"):
        stripped = stripped[1:].strip()
    if not stripped:
        raise ParseError(f"{label} is empty")
    try:
        return load_geometry(text)
    except (ParseError, GeometryError) as e:
        raise type(e)(f"{label}: {e}") from None


def _read_file(name: str, label: str) -> str:
    try:
        with open(name, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise ParseError(f"cannot read {label}: no such file") from None
    except IsADirectoryError:
        raise ParseError(f"cannot read {label}: it is a directory") from None
    except PermissionError:
        raise ParseError(f"cannot read {label}: permission denied") from None
    except OSError as e:
        reason = (e.strerror or str(e)).lower()
        raise ParseError(f"cannot read {label}: {reason}") from None
    except ValueError as e:  # e.g. an embedded NUL character
        raise ParseError(f"cannot read {label}: {_one_line(str(e))}") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise ParseError(
            f"cannot read {label}: not UTF-8 text (byte 0x{data[e.start]:02x} at offset {e.start})",
        ) from None


def _read_stdin() -> str:
    stream = sys.stdin
    if stream is None:
        raise ParseError("cannot read standard input: there is none")
    try:
        buffer = getattr(stream, "buffer", None)
        if buffer is not None:
            data = buffer.read()
            try:
                return data.decode("utf-8")
            except UnicodeDecodeError as e:
                raise ParseError(
                    f"cannot read standard input: not UTF-8 text (offset {e.start})",
                ) from None
        text = stream.read()
    except UnicodeDecodeError as e:
        raise ParseError(
            f"cannot read standard input: not UTF-8 text (offset {e.start})",
        ) from None
    except OSError as e:
        raise ParseError(f"cannot read standard input: {_one_line(str(e))}") from None
    if not isinstance(text, str):
        raise ParseError(
            f"cannot read standard input: got {type(text).__name__}, not text",
        )
    return text


def _ring_coords(ring: BaseGeometry) -> list[list[float]]:
    return shapely.get_coordinates(ring).tolist()


def geometry_to_json(geom: Polygon | MultiPolygon) -> dict:
    """Return icropt's JSON form of a polygon, or GeoJSON of a multipolygon.

    Parameters
    ----------
    geom : shapely.Polygon or shapely.MultiPolygon
        A non-empty polygonal geometry, e.g. one returned by :func:`load_geometry`.

    Returns
    -------
    dict
        ``{"exterior": [[x, y], ...], "holes": [[[x, y], ...], ...]}`` for a
        Polygon, ``{"type": "MultiPolygon", "coordinates": [...]}`` for a
        MultiPolygon; 2D coordinates as floats, rings closed as in shapely.
        :func:`load_geometry` reads either back unchanged.

    Raises
    ------
    icropt.errors.NotPolygonalError
        ``geom`` is another or an empty shapely geometry.
    icropt.errors.ParseError
        ``geom`` is not a shapely geometry.
    """
    if isinstance(geom, Polygon) and not geom.is_empty:
        return {
            "exterior": _ring_coords(geom.exterior),
            "holes": [_ring_coords(h) for h in geom.interiors],
        }
    if isinstance(geom, MultiPolygon) and not geom.is_empty:
        return {
            "type": "MultiPolygon",
            "coordinates": [
                [_ring_coords(p.exterior)] + [_ring_coords(h) for h in p.interiors]
                for p in geom.geoms
            ],
        }
    if isinstance(geom, (Polygon, MultiPolygon)):
        raise NotPolygonalError(f"empty {geom.geom_type}")
    if isinstance(geom, BaseGeometry):
        raise NotPolygonalError(
            f"expected a Polygon or MultiPolygon, got a {geom.geom_type}",
        )
    raise ParseError(
        f"expected a shapely Polygon or MultiPolygon, got {type(geom).__name__} {_short(geom)}",
    )
