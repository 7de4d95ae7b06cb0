"""Reading object outlines: every input format behind one entry point, one validation.

:func:`load_geometry` reads an in-memory object (a shapely geometry, WKT or
JSON text, a dict, an array, anything with ``__geo_interface__``);
:func:`read_geometry_file` reads a file or standard input, choosing the
reader by the file's extension or, failing that, by its first bytes:

========================================  ==========================================
extension                                 reader
========================================  ==========================================
``.png .jpg .jpeg .tif .tiff .bmp``       :mod:`~icropt.readers.image` (masks)
``.svg``                                  :mod:`~icropt.readers.svg`
``.dxf``                                  :mod:`~icropt.readers.dxf`
``.stl .obj .ply .off``                   :mod:`~icropt.readers.mesh` (a cross-section)
``.wkt .json .geojson .txt``              :mod:`~icropt.readers.text` (WKT, GeoJSON,
                                          icropt's JSON form, a JSON vertex list)
========================================  ==========================================

Other files and standard input (``-``) are recognised by their first bytes
(PNG, JPEG, TIFF, BMP, SVG, DXF, PLY, OFF, ASCII STL), else read as text.

A reader turns bytes into rings and nothing more; :mod:`~icropt.readers.validate`
then checks them, the same way for every format, naming the ring that is
wrong. :func:`read_outline` returns the geometry with the reader's note (what
it simplified, flattened or cut); :func:`iter_features` reads each feature of
a GeoJSON FeatureCollection as a separate object.

Limits: :data:`MAX_INPUT_BYTES` of input, :data:`MAX_VERTICES` coordinate
positions (checked right after parsing, before validation),
:data:`~icropt.readers.text.MAX_JSON_DEPTH` and
:data:`~icropt.readers.wkt.MAX_WKT_DEPTH` levels of nesting,
:data:`~icropt.readers.image.MAX_IMAGE_PIXELS` pixels.
"""

from __future__ import annotations

import os
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from ..errors import (
    ICRError,
    InputError,
    NotPolygonalError,
    ParameterError,
    ParseError,
    TooLargeError,
)
from . import geojson, text
from ._raw import Raw
from ._util import clip, excerpt, label, ring
from .source import MAX_INPUT_BYTES, Source, open_source
from .validate import (
    MAX_VERTICES,
    cached,
    check_vertex_count,
    from_shapely,
    n_vertices,
    remember,
)
from .validate import validate as _validate

__all__ = [
    "FORMATS",
    "MAX_INPUT_BYTES",
    "MAX_VERTICES",
    "Outline",
    "geometry_to_json",
    "iter_features",
    "load_geometry",
    "n_vertices",
    "read_geometry_file",
    "read_outline",
]

#: Each format's reader options (the keyword arguments it accepts).
FORMATS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {
        "text": (),
        "image": ("threshold", "invert", "pixel_size", "simplify_px"),
        "svg": ("flatten_tolerance",),
        "dxf": ("flatten_tolerance",),
        "mesh": ("slice_z", "plane_origin", "plane_normal"),
    }
)

#: What each format is called in messages.
_FORMAT_NAMES = {
    "text": "text (WKT, GeoJSON, JSON)",
    "image": "an image",
    "svg": "SVG",
    "dxf": "DXF",
    "mesh": "a mesh",
}

_EXTENSIONS = {
    **dict.fromkeys((".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp"), "image"),
    ".svg": "svg",
    ".dxf": "dxf",
    **dict.fromkeys((".stl", ".obj", ".ply", ".off"), "mesh"),
    **dict.fromkeys((".wkt", ".json", ".geojson", ".txt"), "text"),
}

_ACCEPTED = (
    "a shapely Polygon or MultiPolygon, WKT, GeoJSON, icropt's JSON form "
    "or an (N, 2) array of vertices"
)


@dataclass(frozen=True)
class Outline:
    """A validated outline and what its reader did to get it.

    Attributes
    ----------
    geometry : shapely.Polygon or shapely.MultiPolygon
        The validated object.
    format : {"text", "image", "svg", "dxf", "mesh"}
        The reader used.
    note : str or None
        One line on what the reader did, e.g. ``mask: 2 parts, 3 holes, 5288 ->
        2644 vertices (collinear runs merged, tolerance 0 px)``; None for text.
    details : mapping
        The same as numbers (read-only), e.g. ``n_vertices_traced``,
        ``flatten_tolerance``, ``plane_normal``.
    """

    geometry: Polygon | MultiPolygon
    format: str
    note: str | None = None
    details: Mapping[str, Any] = field(default_factory=lambda: MappingProxyType({}))


# ---------------------------------------------------------------------------
# in-memory objects


def _parse(obj: Any, max_vertices: int | None) -> tuple[Any, bool]:
    if isinstance(obj, BaseGeometry):
        if isinstance(obj, (Polygon, MultiPolygon)):
            check_vertex_count(int(shapely.get_num_coordinates(obj)), max_vertices)
        return from_shapely(obj)
    if isinstance(obj, str):
        return text.parse_text(obj, max_vertices=max_vertices)
    if isinstance(obj, (bytes, bytearray, memoryview)):
        return text.parse_text(text.decode(bytes(obj)), max_vertices=max_vertices)
    if isinstance(obj, Mapping):
        return geojson.read_mapping(obj)
    gi = getattr(obj, "__geo_interface__", None)
    if isinstance(gi, Mapping):
        return geojson.read_mapping(gi)
    if isinstance(obj, (list, tuple, np.ndarray)) or hasattr(obj, "__array__"):
        if not isinstance(obj, (list, tuple)):
            obj = np.asarray(obj)
        return [[ring(obj, label(0, 0, None))]], False
    raise ParseError(
        f"cannot read a polygon from {type(obj).__name__} {excerpt(obj)}: expected {_ACCEPTED}"
    )


def load_geometry(obj: Any, *, max_vertices: int | None = MAX_VERTICES) -> Polygon | MultiPolygon:
    """Read and validate an object outline.

    Parameters
    ----------
    obj : shapely Polygon or MultiPolygon, str, bytes, dict or (N, 2) array_like
        One of

        - a shapely ``Polygon`` or ``MultiPolygon``;
        - WKT text, e.g. ``"POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"`` (the
          closing vertex of a ring may be left out);
        - GeoJSON (text, dict or an object with ``__geo_interface__``): a
          Polygon or MultiPolygon geometry, a Feature holding one, or a
          FeatureCollection of exactly one such Feature (see
          :func:`iter_features` for several);
        - icropt's JSON form (text or dict):
          ``{"exterior": [[x, y], ...], "holes": [[[x, y], ...], ...]}``, with
          ``"holes"`` optional;
        - the (N, 2) vertices of a simple polygon, as a numpy array or nested
          lists or tuples (or a JSON list).

        Text starting with ``{`` or ``[`` is JSON, other text is WKT; leading
        and trailing whitespace and a byte-order mark are ignored; bytes are
        UTF-8, or UTF-16/32 (recognised by a byte-order mark or their NUL
        bytes). Third (z) coordinates are accepted everywhere and dropped.
    max_vertices : int or None, optional
        Refuse an object of more coordinate positions than this, before
        validating it (default :data:`MAX_VERTICES`); None for no limit.

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        The validated geometry with 2D coordinates, its rings in the order and
        orientation given (``MultiPolygon`` for multipolygon input, even of
        one part). A 2D shapely input that is valid is returned as it is.

    Raises
    ------
    icropt.errors.ParseError
        The input is of an unsupported type, or text or JSON that cannot be
        read as one of the forms above (a NUL character, a duplicate JSON
        key, nesting too deep).
    icropt.errors.TooLargeError
        More than ``max_vertices`` coordinate positions.
    icropt.errors.NotPolygonalError
        The geometry is not a Polygon or MultiPolygon, or is empty.
    icropt.errors.NonFiniteError
        A coordinate is NaN, infinite or too large for a float.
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

    O(n log n) for n vertices (see :func:`icropt.readers.validate.validate`).
    A geometry this function returned is recognised (by identity) and
    returned again at once, so passing it on to :func:`icropt.optimal_icr` or
    :func:`icropt.grasp_object` does not validate it twice.

    Examples
    --------
    >>> load_geometry("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))").area
    2.0
    >>> load_geometry("POLYGON ((0 0, 2 0, 2 1, 0 1))").area  # closing vertex left out
    2.0
    >>> load_geometry([[0, 0], [2, 0], [2, 1]]).geom_type
    'Polygon'
    """
    hit = cached(obj)
    if hit is not None:
        check_vertex_count(int(shapely.get_num_coordinates(hit)), max_vertices)
        return hit
    parts, multi = _parse(obj, max_vertices)
    geom = _validate(parts, multi, max_vertices=max_vertices)
    if isinstance(obj, (Polygon, MultiPolygon)) and not shapely.has_z(obj):
        remember(obj)  # the same coordinates as ``geom``: return the caller's object
        return obj
    return geom


# ---------------------------------------------------------------------------
# files


def _format_of(src: Source, format: str | None) -> str:
    if format is not None:
        if format not in FORMATS:
            raise ParameterError(
                f"unknown format {excerpt(format)}; choose one of {', '.join(FORMATS)}"
            )
        return format
    by_ext = _EXTENSIONS.get(src.ext)
    if by_ext is not None:
        return by_ext
    head = src.head
    what = text.sniff_binary(head)
    if what is not None and what.endswith("image"):
        return "image"
    if what is not None and what.endswith("mesh"):
        return "mesh"
    start = head.lstrip()[:256].lower()
    if (
        start.startswith(b"<?xml")
        or start.startswith(b"<svg")
        or start.startswith(b"<!doctype svg")
    ):
        return "svg"
    if start.startswith(b"0") and b"section" in start[:32]:
        return "dxf"
    if start.startswith(b"off") or start.startswith(b"solid"):
        return "mesh"
    return "text"


def _check_options(
    fmt: str, options: dict[str, Any], label_: str, names: Mapping[str, str] | None = None
) -> dict[str, Any]:
    given = {k: v for k, v in options.items() if v is not None}
    known = {o for opts in FORMATS.values() for o in opts}
    for k in given:
        shown = (names or {}).get(k, f"option {k}")
        if k not in known:
            raise ParameterError(
                f"unknown reader option {excerpt(k)}; known: {', '.join(sorted(known))}"
            )
        if k not in FORMATS[fmt]:
            fits = [f for f, opts in FORMATS.items() if k in opts]
            raise ParameterError(
                f"{shown} does not apply to {label_}, read as {_FORMAT_NAMES[fmt]}; "
                f"it applies to {' and '.join(_FORMAT_NAMES[f] for f in fits)} only"
            )
    return given


def _mesh_type(src: Source) -> str:
    if src.ext in (".stl", ".obj", ".ply", ".off"):
        return src.ext[1:]
    head = src.head.lstrip()[:8].lower()
    if head.startswith(b"ply"):
        return "ply"
    if head.startswith(b"off"):
        return "off"
    return "stl"


def _read_raw(src: Source, fmt: str, options: dict[str, Any], max_vertices: int | None) -> Raw:
    if fmt == "text":
        text.check_head(src.head)
        data = src.read_all()
        decoded = text.decode(data)
        if not decoded.strip().removeprefix("\ufeff").strip():
            raise ParseError("is empty")
        parts, multi = text.parse_text(decoded, max_vertices=max_vertices)
        return Raw(parts, multi)
    data = src.read_all()
    if not data.strip():
        raise ParseError("is empty")
    if fmt == "image":
        from .image import read_image

        return read_image(data, **options)
    if fmt == "svg":
        from .svg import read_svg

        return read_svg(data, max_vertices=max_vertices, **options)
    if fmt == "dxf":
        from .dxf import read_dxf

        return read_dxf(data, max_vertices=max_vertices, **options)
    from .mesh import read_mesh

    return read_mesh(data, _mesh_type(src), max_vertices=max_vertices, **options)


def read_outline(
    path: str | os.PathLike,
    *,
    format: str | None = None,
    max_vertices: int | None = MAX_VERTICES,
    option_names: Mapping[str, str] | None = None,
    **options: Any,
) -> Outline:
    """Read and validate an object outline from a file, with its reader's note.

    Parameters
    ----------
    path : str or os.PathLike
        The file; ``"-"`` reads standard input.
    format : {"text", "image", "svg", "dxf", "mesh"}, optional
        The reader to use; default: by the file's extension, else by its
        first bytes (PNG, JPEG, TIFF, BMP, SVG, DXF, PLY, OFF and ASCII STL
        are recognised), else text.
    max_vertices : int or None, optional
        As for :func:`load_geometry` (checked after the reader's own
        simplification, for images).
    option_names : mapping, optional
        How messages name each option (the command line passes its flags,
        ``{"pixel_size": "--pixel-size", ...}``); default ``option pixel_size``.
    **options
        The reader's options (None values count as not given):

        - image: ``threshold`` (0.5), ``invert`` (False), ``pixel_size`` (1),
          ``simplify_px`` (0), see :func:`icropt.readers.image.read_image`;
        - SVG and DXF: ``flatten_tolerance``, see
          :func:`icropt.readers.svg.read_svg` and :func:`icropt.readers.dxf.read_dxf`;
        - mesh: ``slice_z``, ``plane_origin``, ``plane_normal``, see
          :func:`icropt.readers.mesh.read_mesh`.

    Returns
    -------
    Outline
        The validated geometry, the format read and the reader's note.

    Raises
    ------
    icropt.errors.ParameterError
        An option unknown or not of this format (e.g. ``pixel_size`` for a
        WKT file), or out of range.
    icropt.errors.ParseError
        The file is missing, a directory, unreadable, larger than
        :data:`MAX_INPUT_BYTES`, empty, binary where text is expected, or
        does not read; the message names the path.
    icropt.errors.InputError
        Any error of :func:`load_geometry`, its message prefixed with the path.
    """
    src = open_source(path)
    try:
        fmt = _format_of(src, format)
        given = _check_options(fmt, options, src.label, option_names)
        try:
            raw = _read_raw(src, fmt, given, max_vertices)
            geom = _validate(raw.parts, raw.multi, max_vertices=max_vertices)
        except (InputError, TooLargeError) as e:
            raise _labelled(e, src.label) from None
    finally:
        src.close()
    return Outline(geom, fmt, raw.note, MappingProxyType(dict(raw.details)))


def _labelled(e: Exception, name: str) -> Exception:
    """The error ``e`` of reading the input ``name``, its message naming it."""
    message = str(e)
    if message.startswith((name, f"cannot read {name}")):
        return e
    if message == "is empty":
        return ParseError(f"{name} is empty")
    if isinstance(e, ParseError) and message.startswith("not a"):
        return ParseError(clip(f"cannot read {name}: {message}"))
    return type(e)(clip(f"{name}: {message}"))


def read_geometry_file(
    path: str | os.PathLike, *, max_vertices: int | None = MAX_VERTICES, **options: Any
) -> Polygon | MultiPolygon:
    """Read and validate an object outline from a file or standard input.

    Parameters
    ----------
    path : str or os.PathLike
        A file: WKT, GeoJSON, icropt's JSON form or a JSON list of vertices
        (UTF-8 text, or UTF-16/32); an image mask, SVG, DXF or triangle mesh
        (chosen by extension, see the module's table); ``"-"`` reads
        standard input.
    max_vertices : int or None, optional
        As for :func:`load_geometry`.
    **options
        Reader options, as for :func:`read_outline` (``format`` too).

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        As :func:`load_geometry`.

    Raises
    ------
    icropt.errors.ParseError
        The file is missing, a directory, unreadable, too large, not text
        (for text formats) or empty; the message names the path.
    icropt.errors.InputError
        Any error of :func:`load_geometry`, its message prefixed with the path.
    """
    return read_outline(path, max_vertices=max_vertices, **options).geometry


# ---------------------------------------------------------------------------
# several objects in one input


def iter_features(
    source: str | os.PathLike | bytes | Mapping | Any,
    *,
    errors: Literal["raise", "yield"] = "raise",
    max_vertices: int | None = MAX_VERTICES,
    **options: Any,
) -> Iterator[tuple[int, str | int | float | None, Polygon | MultiPolygon | ICRError]]:
    """Yield every object of an input: each feature of a FeatureCollection, validated separately.

    Parameters
    ----------
    source : str, os.PathLike, bytes, mapping or object with ``__geo_interface__``
        A file path (``"-"`` for standard input; any format
        :func:`read_outline` reads), GeoJSON text as bytes, or a parsed
        GeoJSON object (a dict, or e.g. a geopandas GeoDataFrame through its
        ``__geo_interface__``). A str is always a path.
    errors : {"raise", "yield"}, optional
        What to do with a feature that does not read or validate: raise its
        error (default), or yield the error in place of the geometry and go
        on with the next feature.
    max_vertices : int or None, optional
        As for :func:`load_geometry`, per feature.
    **options
        Reader options for a non-text file, as for :func:`read_outline`.

    Yields
    ------
    index : int
        The feature's position in the collection (0 for input that is not a
        FeatureCollection).
    name : str, int, float or None
        The feature's ``id``, else its ``properties.name``, else None.
    geometry : shapely.Polygon, shapely.MultiPolygon or icropt.errors.ICRError
        The validated geometry; with ``errors="yield"``, the exception (not
        raised) for a feature that is bad (an :class:`~icropt.errors.InputError`,
        or :class:`~icropt.errors.TooLargeError` for too many vertices), its message starting
        ``feature i: `` (e.g. ``feature 3: ring 0 self-intersects near (1, 1)
        (polygon 0 exterior)``).

    Raises
    ------
    icropt.errors.InputError
        The input as a whole does not read (a missing file, not JSON, a
        FeatureCollection without a ``features`` list), whatever ``errors``
        says; with ``errors="raise"``, a bad feature's error too.

    Examples
    --------
    >>> fc = {"type": "FeatureCollection", "features": [
    ...     {"type": "Feature", "id": "a", "properties": {},
    ...      "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 1]]]}},
    ...     {"type": "Feature", "properties": {"name": "bow tie"},
    ...      "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [2, 2], [2, 0], [0, 2]]]}}]}
    >>> for i, name, geom in iter_features(fc, errors="yield"):
    ...     print(i, name, geom if isinstance(geom, Exception) else geom.area)
    0 a 1.0
    1 bow tie feature 1: ring 0 self-intersects near (1, 1) (polygon 0 exterior)
    """
    if errors not in ("raise", "yield"):
        raise ParameterError(f"errors must be 'raise' or 'yield', got {excerpt(errors)}")
    data = _feature_source(source, max_vertices, dict(options))
    if not isinstance(data, Mapping):
        yield 0, None, data
        return
    for i, name, item in geojson.features(data):
        if not isinstance(item, InputError):
            try:
                item = _validate(*item, max_vertices=max_vertices)
            except (InputError, TooLargeError) as e:
                ctx = f"feature {i}: " if data.get("type") == "FeatureCollection" else ""
                item = type(e)(clip(f"{ctx}{e}"))
        if isinstance(item, (InputError, TooLargeError)) and errors == "raise":
            raise item
        yield i, name, item


def _feature_source(source: Any, max_vertices: int | None, options: dict) -> Any:
    """Return parsed GeoJSON (a mapping) or an already read and validated geometry."""
    if isinstance(source, (str, os.PathLike)):
        src = open_source(source)
        try:
            fmt = _format_of(src, options.pop("format", None))
            given = _check_options(fmt, options, src.label)
            if fmt != "text":
                src.close()
                return read_outline(source, format=fmt, max_vertices=max_vertices, **given).geometry
            try:
                text.check_head(src.head)
                decoded = text.decode(src.read_all()).strip().removeprefix("\ufeff").strip()
                if not decoded:
                    raise ParseError("is empty")
                if decoded[0] != "{":
                    parts, multi = text.parse_text(decoded, max_vertices=max_vertices)
                    return _validate(parts, multi, max_vertices=max_vertices)
                data = text.load_json(decoded, max_vertices=None)
            except (InputError, TooLargeError) as e:
                raise _labelled(e, src.label) from None
        finally:
            src.close()
        if not isinstance(data, Mapping):
            raise ParseError(f"{src.label}: expected a JSON object")
        return data
    if options:
        raise ParameterError(f"reader options ({', '.join(sorted(options))}) apply to files only")
    if isinstance(source, (bytes, bytearray, memoryview)):
        decoded = text.decode(bytes(source)).strip()
        if decoded.startswith("{"):
            return text.load_json(decoded, max_vertices=None)
        return load_geometry(decoded, max_vertices=max_vertices)
    if isinstance(source, Mapping):
        return source
    gi = getattr(source, "__geo_interface__", None)
    if isinstance(gi, Mapping):
        return gi
    if isinstance(source, BaseGeometry):
        return load_geometry(source, max_vertices=max_vertices)
    raise ParseError(
        f"cannot read features from {type(source).__name__} {excerpt(source)}: expected a path, "
        "GeoJSON bytes or a GeoJSON object"
    )


# ---------------------------------------------------------------------------
# writing


def _ring_coords(r: BaseGeometry) -> list[list[float]]:
    return shapely.get_coordinates(r).tolist()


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
        raise NotPolygonalError(f"expected a Polygon or MultiPolygon, got a {geom.geom_type}")
    raise ParseError(
        f"expected a shapely Polygon or MultiPolygon, got {type(geom).__name__} {excerpt(geom)}"
    )
