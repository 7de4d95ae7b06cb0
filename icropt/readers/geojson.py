"""Reading GeoJSON objects (parsed JSON or ``__geo_interface__`` dicts) into raw rings.

Accepted: a ``Polygon`` or ``MultiPolygon`` geometry, a ``Feature`` holding
one, and a ``FeatureCollection``: :func:`read_mapping` takes one of exactly one
feature as one object, :func:`features` goes through every feature.

Every structural problem raises :class:`~icropt.errors.ParseError` naming the
member and the type found (``GeoJSON 'type' must be a string, got a list``);
ring and vertex problems name the ring (``ring 1 (polygon 0 hole 0) vertex 2``).
The structure is walked to its known depth only, so no input, however deep,
makes it recurse.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from .._messages import cut, excerpt
from ..errors import InputError, NotPolygonalError, ParameterError, ParseError
from ._util import Parts, RingCounter, is_number, label, ring, type_name

__all__ = ["read_mapping", "features", "feature_name", "pick_feature"]

#: GeoJSON geometry types that are valid GeoJSON but not polygonal.
_NON_POLYGONAL = frozenset(
    {"Point", "MultiPoint", "LineString", "MultiLineString", "GeometryCollection"}
)


def _as_list(value: Any) -> Any:
    return list(value) if isinstance(value, np.ndarray) else value


def _rings_of_polygon(coords: Any, p: int, counter: RingCounter, what: str) -> list[np.ndarray]:
    """Read GeoJSON Polygon coordinates: a list of rings, the exterior first."""
    coords = _as_list(coords)
    if not isinstance(coords, (list, tuple)):
        raise ParseError(
            f"{what}: expected a list of rings, got {type_name(coords)} {excerpt(coords)}"
        )
    return [ring(r, counter.next(p, None if h == 0 else h - 1)) for h, r in enumerate(coords)]


def _geometry_type(g: Mapping, ctx: str, what: str = "GeoJSON") -> str:
    if "type" not in g:
        raise ParseError(f"{ctx}{what} object has no 'type'")
    t = g["type"]
    if not isinstance(t, str):
        raise ParseError(f"{ctx}{what} 'type' must be a string, got {type_name(t)} {excerpt(t)}")
    return t


def read_geometry(g: Mapping, ctx: str = "") -> tuple[Parts, bool]:
    """Read a GeoJSON geometry object; ``ctx`` prefixes messages (``""``, ``"feature 0: "``)."""
    t = _geometry_type(g, ctx)
    if t in ("Polygon", "MultiPolygon"):
        if "coordinates" not in g:
            raise ParseError(f"{ctx}GeoJSON {t} has no 'coordinates'")
        coords = g["coordinates"]
        counter = RingCounter()
        if t == "Polygon":
            rings = _rings_of_polygon(coords, 0, counter, f"{ctx}GeoJSON Polygon coordinates")
            if not rings:
                raise NotPolygonalError(f"{ctx}empty Polygon")
            return [rings], False
        coords = _as_list(coords)
        if not isinstance(coords, (list, tuple)):
            raise ParseError(
                f"{ctx}GeoJSON MultiPolygon coordinates must be a list of polygons, "
                f"got {type_name(coords)} {excerpt(coords)}"
            )
        if len(coords) == 0:
            raise NotPolygonalError(f"{ctx}empty MultiPolygon")
        parts = []
        for p, pc in enumerate(coords):
            what = f"{ctx}GeoJSON MultiPolygon polygon {p} coordinates"
            rings = _rings_of_polygon(pc, p, counter, what)
            if not rings:
                raise NotPolygonalError(f"{ctx}polygon {p} of the MultiPolygon is empty")
            parts.append(rings)
        return parts, True
    if t in _NON_POLYGONAL:
        raise NotPolygonalError(f"{ctx}expected a Polygon or MultiPolygon, got a GeoJSON {t}")
    raise ParseError(f"{ctx}unknown GeoJSON geometry type {excerpt(t)}")


def read_feature(f: Any, ctx: str) -> tuple[Parts, bool]:
    """Read a GeoJSON Feature's geometry."""
    if not isinstance(f, Mapping):
        raise ParseError(f"{ctx}expected a GeoJSON Feature object, got {type_name(f)} {excerpt(f)}")
    t = _geometry_type(f, ctx, "GeoJSON Feature")
    if t != "Feature":
        raise ParseError(f"{ctx}is not a Feature: its 'type' is {excerpt(t)}")
    if "geometry" not in f:
        raise ParseError(f"{ctx}GeoJSON Feature has no 'geometry'")
    g = f["geometry"]
    if g is None:
        raise NotPolygonalError(f"{ctx}GeoJSON Feature has a null (empty) geometry")
    if not isinstance(g, Mapping):
        raise ParseError(f"{ctx}GeoJSON Feature geometry must be an object, got {type_name(g)}")
    return read_geometry(g, ctx)


def feature_name(f: Any, ctx: str = "") -> str | int | float | None:
    """Return a feature's ``id``, else its ``properties.name``, else None.

    Raises
    ------
    icropt.errors.ParseError
        ``id`` is neither a string nor a number (GeoJSON allows only those).
    """
    if not isinstance(f, Mapping):
        return None
    if "id" in f and f["id"] is not None:
        fid = f["id"]
        if isinstance(fid, bool) or not isinstance(fid, (str, int, float)):
            raise ParseError(
                f"{ctx}GeoJSON Feature 'id' must be a string or a number, "
                f"got {type_name(fid)} {excerpt(fid)}"
            )
        return fid
    props = f.get("properties")
    if isinstance(props, Mapping):
        name = props.get("name")
        if isinstance(name, str) or (isinstance(name, int) and not isinstance(name, bool)):
            return name
    return None


def _feature_list(d: Mapping) -> list:
    feats = d.get("features")
    if not isinstance(feats, (list, tuple)):
        got = "no 'features' list" if feats is None else f"'features' is {type_name(feats)}"
        raise ParseError(f"GeoJSON FeatureCollection has {got}")
    return list(feats)


def is_collection(d: Any) -> bool:
    """Whether ``d`` is a GeoJSON FeatureCollection (its ``type`` says so)."""
    return (
        isinstance(d, Mapping)
        and isinstance(d.get("type"), str)
        and d["type"] == "FeatureCollection"
    )


def pick_feature(d: Mapping, feature: Any) -> tuple[int, Any, tuple[Parts, bool]]:
    """Read the feature of a FeatureCollection that ``feature`` names.

    Parameters
    ----------
    d : mapping
        A GeoJSON FeatureCollection.
    feature : int, str or None
        An index from 0; or a feature's ``id`` or ``properties.name`` (a
        string of digits that names no feature is taken as an index); None
        for a collection of exactly one feature.

    Returns
    -------
    index : int
    name : str, int, float or None
        The feature's ``id``, else its ``properties.name``.
    parts, multi
        Its raw rings, as :func:`read_mapping`.

    Raises
    ------
    icropt.errors.ParseError
        No ``features`` list; ``feature`` is None and the collection holds
        more or fewer than one feature (the message names the option
        ``feature`` and the readers of every feature); a bad feature.
    icropt.errors.ParameterError
        ``feature`` names no feature, or several, or is out of range.
    """
    feats = _feature_list(d)
    n = len(feats)
    if feature is None:
        if n != 1:
            raise ParseError(
                f"the GeoJSON FeatureCollection holds {n} features: choose one with option "
                "feature (its index from 0, its id or its name), or read each of them "
                "(icropt.readers.iter_features; icropt batch on the command line)"
            )
        k = 0
    elif isinstance(feature, str):
        names = [feature_name_or_none(f) for f in feats]
        hits = [i for i, name in enumerate(names) if name is not None and str(name) == feature]
        if len(hits) > 1:
            raise ParameterError(
                f"feature {excerpt(feature)} names {len(hits)} features "
                f"({', '.join(map(str, hits[:5]))}{', ...' if len(hits) > 5 else ''}); "
                "give its index instead"
            )
        if hits:
            k = hits[0]
        elif feature.strip().isdigit():
            k = _index(int(feature.strip()), n)
        else:
            known = [excerpt(str(x), 20) for x in names if x is not None][:5]
            shown = f"; ids and names: {', '.join(known)}" if known else ""
            raise ParameterError(
                f"feature {excerpt(feature)}: no feature of the collection has that id or "
                f"name (give an index from 0 to {n - 1}{shown})"
            )
    elif is_number(feature) and float(feature) == int(feature):
        k = _index(int(feature), n)
    else:
        raise ParameterError(
            f"feature must be an index from 0 or a feature's id or name, got {excerpt(feature)}"
        )
    ctx = f"feature {k}: "
    return k, feature_name(feats[k], ctx), read_feature(feats[k], ctx)


def _index(k: int, n: int) -> int:
    if not 0 <= k < n:
        raise ParameterError(
            f"feature {k}: the collection holds {n} feature{'s' if n != 1 else ''} "
            f"(indices 0 to {n - 1})"
            if n
            else f"feature {k}: the collection holds no feature"
        )
    return k


def read_mapping(d: Mapping) -> tuple[Parts, bool]:
    """Read GeoJSON (geometry, Feature, one-feature FeatureCollection) or icropt's JSON form."""
    if "type" in d:
        t = _geometry_type(d, "")
        if t == "FeatureCollection":
            feats = _feature_list(d)
            if len(feats) != 1:
                raise ParseError(
                    "GeoJSON FeatureCollection must hold exactly one feature, "
                    f"got {len(feats)} (icropt.readers.iter_features reads each of them)"
                )
            return read_feature(feats[0], "feature 0: ")
        if t == "Feature":
            return read_feature(d, "")
        return read_geometry(d, "")
    if "exterior" in d:
        return read_json_form(d)
    keys = ", ".join(sorted(excerpt(k, 20) for k in list(d)[:10])) or "none"
    raise ParseError(
        "JSON object has neither 'exterior' (icropt JSON form) nor 'type' (GeoJSON); "
        f"keys: {cut(keys, 60)}"
    )


def read_json_form(d: Mapping) -> tuple[Parts, bool]:
    """Read icropt's JSON form ``{"exterior": [...], "holes": [[...], ...]}``."""
    extra = sorted(excerpt(k, 20) for k in d if k not in ("exterior", "holes"))
    if extra:
        raise ParseError(
            f"unexpected key {extra[0]} in icropt JSON form "
            "(expected 'exterior' and optional 'holes')"
        )
    holes = d.get("holes")
    if holes is None:
        holes = []
    holes = _as_list(holes)
    if not isinstance(holes, (list, tuple)):
        raise ParseError(
            f"'holes' must be a list of rings, got {type_name(holes)} {excerpt(holes)}"
        )
    rings = [ring(d["exterior"], label(0, 0, None))]
    rings += [ring(r, label(h + 1, 0, h)) for h, r in enumerate(holes)]
    return [rings], False


def features(d: Mapping) -> Iterator[tuple[int, Any, tuple[Parts, bool] | InputError]]:
    """Yield ``(index, name, (parts, multi) or error)`` for each feature of a GeoJSON object.

    A FeatureCollection yields each of its features; any other object (a
    Feature, a geometry, icropt's JSON form) yields itself as feature 0.
    Errors in one feature are yielded (prefixed ``feature i: ``), not raised.

    Raises
    ------
    icropt.errors.ParseError
        A FeatureCollection without a ``features`` list.
    """
    if isinstance(d.get("type"), str) and d["type"] == "FeatureCollection":
        for i, f in enumerate(_feature_list(d)):
            ctx = f"feature {i}: "
            try:
                name = feature_name(f, ctx)
                yield i, name, read_feature(f, ctx)
            except InputError as e:
                yield i, feature_name_or_none(f), e
        return
    try:
        name = feature_name(d) if d.get("type") == "Feature" else None
        yield 0, name, read_mapping(d)
    except InputError as e:
        yield 0, None, e


def feature_name_or_none(f: Any) -> str | int | float | None:
    """Return :func:`feature_name`, or None where it would raise."""
    try:
        return feature_name(f)
    except ParseError:
        return None
