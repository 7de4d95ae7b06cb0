"""Reading object outlines: every input format behind one entry point, one validation.

:func:`load_geometry` reads an in-memory object (a shapely geometry, WKT or
JSON text, a dict, an array, anything with ``__geo_interface__``);
:func:`read_outline` reads a file, standard input or a bundled example, and
is the one entry point for files: ``icropt solve``, ``gspace``, ``sweep`` and
``batch`` read through it, as :func:`read_geometry_file`,
:func:`iter_features` and :func:`read_features` do. It chooses the reader by
the file's extension or, failing that, by its first bytes, from the formats
registered in :mod:`~icropt.readers.registry` (one module per format):

========================================  ==========================================
extension                                 reader
========================================  ==========================================
``.png .jpg .jpeg .tif .tiff .bmp``       :mod:`~icropt.readers.image` (masks, photos)
``.svg``                                  :mod:`~icropt.readers.svg`
``.dxf``                                  :mod:`~icropt.readers.dxf`
``.stl .obj .ply .off``                   :mod:`~icropt.readers.mesh` (a cross-section)
``.wkt .json .geojson .txt``              :mod:`~icropt.readers.text` (WKT, GeoJSON,
                                          icropt's JSON form, a JSON vertex list)
========================================  ==========================================

Other files and standard input (``-``) are recognised by their first bytes
(PNG, JPEG, TIFF, BMP, SVG, DXF, PLY, OFF, ASCII STL), else read as text;
``example:NAME`` is the bundled example NAME (:func:`icropt.shapes.example`),
never a file.

A reader turns bytes into rings and nothing more; :mod:`~icropt.readers.validate`
then checks them, the same way for every format, naming the ring that is
wrong. What a reader changed or found suspicious (specks dropped, holes
filled, an outline moved by simplification) is issued as an
:class:`~icropt.errors.InputWarning` naming the input.

Limits: :data:`MAX_INPUT_BYTES` of input, :data:`MAX_VERTICES` coordinate
positions (checked right after parsing, before validation),
:data:`~icropt.readers.text.MAX_JSON_DEPTH` and
:data:`~icropt.readers.wkt.MAX_WKT_DEPTH` levels of nesting,
:data:`~icropt.readers.image.MAX_IMAGE_PIXELS` pixels.
"""

from __future__ import annotations

import importlib
import os
import warnings
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any, Literal

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from .._messages import MESSAGE_CHARS, excerpt, one_line, rename_keywords
from .._typing import ReaderFormat
from ..errors import (
    ICRError,
    InputError,
    InputWarning,
    NotPolygonalError,
    ParameterError,
    ParseError,
    TooLargeError,
)
from . import geojson, registry, text
from ._raw import Raw
from ._util import label, ring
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
    "EXAMPLE_PREFIX",
    "FORMATS",
    "MAX_INPUT_BYTES",
    "MAX_VERTICES",
    "Feature",
    "Outline",
    "geometry_to_json",
    "iter_features",
    "load_geometry",
    "n_vertices",
    "read_features",
    "read_geometry_file",
    "read_outline",
]

#: The reader modules: each registers its format as it is imported, in this order (the
#: order of sniffing and of messages); text, the fallback, first.
READER_MODULES = ("text", "image", "svg", "dxf", "mesh")
for _module in READER_MODULES:
    importlib.import_module(f"{__name__}.{_module}")

#: Prefix of the bundled examples: ``example:NAME`` is never a file.
EXAMPLE_PREFIX = "example:"

#: Each format's reader options (the keyword arguments it accepts), from the registry.
FORMATS: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {name: fmt.options for name, fmt in registry.formats().items()}
)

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
    format : {"text", "image", "svg", "dxf", "mesh", "example"}
        The reader used (``"example"`` for a bundled example).
    note : str or None
        One line on what the reader did, e.g. ``image: 1 part, 1 hole, 1626 ->
        22 vertices (simplified within 0.7 px, traced points moved <= 0.41 px;
        features under 3 px dropped)``; None for text (but for a feature
        chosen from a collection).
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


#: Characters no WKT or JSON text lacks all of (a string without any of them is no object).
_TEXT_MARKS = frozenset("([{")


def _looks_like_path(s: str) -> bool:
    """Whether the text ``s`` reads as a file path rather than as WKT or JSON: one line,
    no bracket, and a path separator, a readable file's extension or ``example:``."""
    s = s.strip()
    if not s or "\n" in s or len(s) > 4096 or _TEXT_MARKS & set(s):
        return False
    ext = os.path.splitext(s)[1].lower()
    return (
        "/" in s
        or os.sep in s
        or s.startswith(EXAMPLE_PREFIX)
        or (bool(ext) and ext in registry.extensions())
    )


def _not_a_path(s: str) -> ParseError:
    """The error for text that did not parse but looks like a file path."""
    shown = excerpt(s.strip())
    if s.strip().startswith(EXAMPLE_PREFIX):
        how = f"icropt.shapes.example({s.strip()[len(EXAMPLE_PREFIX) :]!r})"
        return ParseError(f"{shown} is not WKT or JSON but names a bundled example: pass {how}")
    exists = " (that file exists)" if os.path.isfile(s.strip()) else ""
    return ParseError(
        f"{shown} is not WKT or JSON but looks like a file path{exists}: a string is read as "
        f"the object's text; pass pathlib.Path({s.strip()!r}) to read the file"
    )


def _parse(obj: Any, max_vertices: int | None) -> tuple[Any, bool]:
    if isinstance(obj, BaseGeometry):
        if isinstance(obj, (Polygon, MultiPolygon)):
            check_vertex_count(int(shapely.get_num_coordinates(obj)), max_vertices)
        return from_shapely(obj)
    if isinstance(obj, str):
        try:
            return text.parse_text(obj, max_vertices=max_vertices)
        except ParseError:
            if _looks_like_path(obj):
                raise _not_a_path(obj) from None
            raise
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
    obj : shapely Polygon or MultiPolygon, str, bytes, dict, (N, 2) array_like or os.PathLike
        One of

        - a shapely ``Polygon`` or ``MultiPolygon``;
        - a path (``pathlib.Path``, any ``os.PathLike``): the file is read with
          :func:`read_outline` (any format it reads, by extension or first
          bytes); a *string* is always the object's text, and one that does
          not parse but looks like a path says so;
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
        key, nesting too deep), or text that looks like a file path (the
        message says to pass a ``pathlib.Path``).
    icropt.errors.MissingFileError
        A path to a file that does not exist (also a ``FileNotFoundError``);
        other errors of reading a file as :func:`read_outline`.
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
    if isinstance(obj, os.PathLike):
        # a file: read through the readers, by its extension or first bytes
        return read_outline(obj, max_vertices=max_vertices).geometry
    parts, multi = _parse(obj, max_vertices)
    geom = _validate(parts, multi, max_vertices=max_vertices)
    if isinstance(obj, (Polygon, MultiPolygon)) and not shapely.has_z(obj):
        remember(obj)  # the same coordinates as ``geom``: return the caller's object
        return obj
    return geom


# ---------------------------------------------------------------------------
# files


def _format_of(src: Source, format: str | None) -> registry.Format:
    if format is not None:
        return registry.get(format)
    by_ext = registry.by_extension(src.ext)
    return by_ext if by_ext is not None else registry.sniff(src.head)


def _shown(key: str, names: Mapping[str, str] | None) -> str:
    return (names or {}).get(key, f"option {key}")


def _check_options(
    fmt: registry.Format,
    options: Mapping[str, Any],
    label_: str,
    names: Mapping[str, str] | None,
    fitting: bool = False,
) -> dict[str, Any]:
    """The options given (not None) that ``fmt`` takes; the others refused (or, with
    ``fitting``, left out when another format takes them)."""
    given = {k: v for k, v in options.items() if v is not None}
    known = {o for f in registry.formats().values() for o in f.options}
    for k in given:
        if k not in known:
            raise ParameterError(
                f"unknown reader option {excerpt(k)}; known: {', '.join(sorted(known))}"
            )
    if fitting:
        return {k: v for k, v in given.items() if k in fmt.options}
    for k in given:
        if k not in fmt.options:
            fits = [f.title for f in registry.formats().values() if k in f.options]
            raise ParameterError(
                f"{_shown(k, names)} does not apply to {label_}, read as {fmt.title}; "
                f"it applies to {' and '.join(fits)} only"
            )
    return given


def _labelled(e: Exception, name: str, names: Mapping[str, str] | None = None) -> Exception:
    """The error ``e`` of reading the input ``name``, its message naming it (and the options
    by their ``names``)."""
    message = rename_keywords(str(e), names)
    if message.startswith((name, f"cannot read {name}")):
        out = message
    elif message == "is empty":
        return ParseError(f"{name} is empty")
    elif isinstance(e, ParseError) and message.startswith("not a"):
        out = f"cannot read {name}: {message}"
    else:
        out = f"{name}: {message}"
    return type(e)(one_line(out, MESSAGE_CHARS))


def _warn(label_: str, found: list[str], names: Mapping[str, str] | None) -> None:
    for line in found:
        warnings.warn(f"{label_}: {rename_keywords(line, names)}", InputWarning, stacklevel=4)


def _spec(path: Any) -> str | None:
    """The example name of ``example:NAME``, else None."""
    if isinstance(path, os.PathLike):
        path = os.fspath(path)
    if isinstance(path, str) and path.startswith(EXAMPLE_PREFIX):
        return path[len(EXAMPLE_PREFIX) :]
    return None


def _example(name: str, path: str, options: Mapping[str, Any], format: Any, names) -> Outline:
    from ..shapes import example

    given = [k for k, v in options.items() if v is not None]
    if given or format is not None:
        what = _shown(given[0], names) if given else "format"
        raise ParameterError(f"{what} does not apply to {path} (a bundled example)")
    geom = load_geometry(example(name))
    return Outline(geom, "example", None, MappingProxyType({"name": name}))


def _read_source(
    path: Any,
    format: str | None,
    max_vertices: int | None,
    names: Mapping[str, str] | None,
    options: Mapping[str, Any],
    every: bool,
    fitting: bool = False,
) -> tuple[str, registry.Format, Iterator[tuple[int | None, Any, Raw | InputError]]]:
    """Open a file or standard input, choose its format and read it: ``(label, format,
    objects)``, the objects ``(index, name, raw or error)`` (one, unless ``every``)."""
    src = open_source(path)
    try:
        fmt = _format_of(src, format)
        given = _check_options(fmt, options, src.label, names, fitting)
        try:
            if fmt.check_head is not None:
                fmt.check_head(src.head)
            data = src.read_all()
            if not data or data.isspace():
                raise ParseError("is empty")
            if every and fmt.read_all is not None:
                items = list(fmt.read_all(data, src.ext, max_vertices=max_vertices, **given))
            else:
                items = [(None, None, fmt.read(data, src.ext, max_vertices=max_vertices, **given))]
        except (InputError, TooLargeError, ParameterError) as e:
            raise _labelled(e, src.label, names) from None
    finally:
        src.close()
    return src.label, fmt, iter(items)


def _validated(raw: Raw, label_: str, max_vertices: int | None, names) -> Polygon | MultiPolygon:
    try:
        geom = _validate(raw.parts, raw.multi, max_vertices=max_vertices)
    except (InputError, TooLargeError) as e:
        raise _labelled(e, label_, names) from None
    _warn(label_, raw.warnings, names)
    return geom


def read_outline(
    path: str | os.PathLike,
    *,
    format: ReaderFormat | None = None,
    max_vertices: int | None = MAX_VERTICES,
    option_names: Mapping[str, str] | None = None,
    **options: Any,
) -> Outline:
    """Read and validate an object outline from a file, with its reader's note.

    The one entry point for files: the command line and :func:`read_geometry_file`
    read through it.

    Parameters
    ----------
    path : str or os.PathLike
        The file; ``"-"`` reads standard input; ``"example:NAME"`` is the
        bundled example NAME (:func:`icropt.shapes.example`), never a file
        (write ``./example:x`` for a file of that name).
    format : {"text", "image", "svg", "dxf", "mesh"}, optional
        The reader to use (see :data:`FORMATS`); default: by the file's
        extension, else by its first bytes (PNG, JPEG, TIFF, BMP, SVG, DXF,
        PLY, OFF and ASCII STL are recognised), else text.
    max_vertices : int or None, optional
        As for :func:`load_geometry` (checked after the reader's own
        simplification, for images).
    option_names : mapping, optional
        How messages and warnings name each option (the command line passes
        its table, :data:`icropt.cli._options.OPTION_NAMES`:
        ``{"pixel_size": "--pixel-size", ...}``), applied by
        :func:`icropt._messages.rename_keywords`; default ``option pixel_size``.
    **options
        The reader's options (None values count as not given):

        - text: ``feature``, the feature of a GeoJSON FeatureCollection to
          read (an index from 0, or its id or name; see
          :func:`icropt.readers.text.read_text`), needed when it holds several;
        - image: ``threshold`` (0.5), ``invert`` (False), ``pixel_size`` (1),
          ``simplify_px`` (:data:`~icropt.readers.image.DEFAULT_SIMPLIFY_PX`),
          ``min_feature_px`` (:data:`~icropt.readers.image.DEFAULT_MIN_FEATURE_PX`),
          see :func:`icropt.readers.image.read_image`;
        - SVG and DXF: ``flatten_tolerance``, see
          :func:`icropt.readers.svg.read_svg` and :func:`icropt.readers.dxf.read_dxf`;
        - mesh: ``slice_z``, ``plane_origin``, ``plane_normal``, see
          :func:`icropt.readers.mesh.read_mesh`.

    Returns
    -------
    Outline
        The validated geometry, the format read (``"example"`` for a bundled
        example) and the reader's note.

    Raises
    ------
    icropt.errors.ParameterError
        An option unknown or not of this format (e.g. ``pixel_size`` for a
        WKT file, any option for an example), or out of range; an unknown
        example.
    icropt.errors.ParseError
        The file is missing, a directory, unreadable, larger than
        :data:`MAX_INPUT_BYTES`, empty, binary where text is expected, or
        does not read (a FeatureCollection of several features without
        ``feature``); the message names the path.
    icropt.errors.InputError
        Any error of :func:`load_geometry`, its message prefixed with the path.
    icropt.errors.TooLargeError
        More than ``max_vertices`` vertices, or an image whose trace would be too large.

    Warns
    -----
    icropt.errors.InputWarning
        What the reader changed or found suspicious, one warning each, naming
        the path (e.g. ``'mask.png': noise under min_feature_px = 3 px dropped:
        30 specks (largest 4 px) removed``).
    """
    name = _spec(path)
    if name is not None:
        return _example(name, os.fspath(path), options, format, option_names)
    label_, fmt, items = _read_source(path, format, max_vertices, option_names, options, False)
    _, _, raw = next(items)
    geom = _validated(raw, label_, max_vertices, option_names)
    return Outline(geom, fmt.name, raw.note, MappingProxyType(dict(raw.details)))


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
        standard input; ``"example:NAME"`` a bundled example.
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

    Warns
    -----
    icropt.errors.InputWarning
        As :func:`read_outline`.
    """
    return read_outline(path, max_vertices=max_vertices, **options).geometry


# ---------------------------------------------------------------------------
# several objects in one input


@dataclass(frozen=True)
class Feature:
    """One object of an input, read and validated, or the reason it could not be.

    Attributes
    ----------
    index : int or None
        Its position in the input's FeatureCollection; None for an input
        holding one object.
    name : str, int, float or None
        The feature's ``id``, else its ``properties.name``, else None.
    geometry : shapely.Polygon or shapely.MultiPolygon or None
        The validated object; None when it could not be read.
    error : icropt.errors.ICRError or None
        Why it could not be read (an :class:`~icropt.errors.InputError`, or a
        :class:`~icropt.errors.TooLargeError`), its message naming the input
        and the feature; None when it was.
    format : str
        The reader used (``"text"``, ``"image"``, ..., ``"example"``).
    """

    index: int | None
    name: str | int | float | None
    geometry: Polygon | MultiPolygon | None = field(default=None, repr=False)
    error: ICRError | None = None
    format: str = "text"


def read_features(
    path: str | os.PathLike,
    *,
    max_vertices: int | None = MAX_VERTICES,
    fitting_options: bool = False,
    option_names: Mapping[str, str] | None = None,
    **options: Any,
) -> Iterator[Feature]:
    """Read every object of a file: each feature of a FeatureCollection, else the one object.

    Parameters
    ----------
    path : str or os.PathLike
        As for :func:`read_outline` (``"-"``, ``"example:NAME"``, any format).
    max_vertices : int or None, optional
        As for :func:`load_geometry`, per object.
    fitting_options : bool, optional
        Apply each option only where it fits the file's format and leave it
        out elsewhere (``icropt batch`` reads a directory of several formats
        so), instead of refusing it (default).
    option_names : mapping, optional
        As for :func:`read_outline`.
    **options
        Reader options, as for :func:`read_outline` (``format`` too).

    Yields
    ------
    Feature
        In the input's order; a feature that does not read or validate is
        yielded with its error (its message ``'a.geojson' feature 3: ...``),
        and the others are read all the same.

    Raises
    ------
    icropt.errors.InputError
        The input as a whole does not read (missing, too large, not text,
        not JSON, a FeatureCollection without a ``features`` list), naming it.
    icropt.errors.ParameterError
        An option unknown or, without ``fitting_options``, not of this format.

    Warns
    -----
    icropt.errors.InputWarning
        As :func:`read_outline`, for each object.
    """
    options = dict(options)
    format = options.pop("format", None)
    name = _spec(path)
    if name is not None:
        outline = _example(
            name, os.fspath(path), {} if fitting_options else options, format, option_names
        )
        yield Feature(None, None, outline.geometry, None, "example")
        return
    label_, fmt, items = _read_source(
        path, format, max_vertices, option_names, options, True, fitting_options
    )
    for index, fname, raw in items:
        where = label_ if index is None else f"{label_} feature {index}"
        if isinstance(raw, Raw):
            try:
                geom = _validated(raw, where, max_vertices, option_names)
            except (InputError, TooLargeError) as e:
                yield Feature(index, fname, None, e, fmt.name)
                continue
            yield Feature(index, fname, geom, None, fmt.name)
        else:
            message = str(raw).removeprefix(f"feature {index}: ")
            yield Feature(
                index,
                fname,
                None,
                type(raw)(one_line(f"{where}: {message}", MESSAGE_CHARS)),
                fmt.name,
            )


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
        A file path (``"-"`` for standard input, ``"example:NAME"``; any
        format :func:`read_outline` reads), GeoJSON text as bytes, or a parsed
        GeoJSON object (a dict, or e.g. a geopandas GeoDataFrame through its
        ``__geo_interface__``). A str is always a path.
    errors : {"raise", "yield"}, optional
        What to do with a feature that does not read or validate: raise its
        error (default), or yield the error in place of the geometry and go
        on with the next feature.
    max_vertices : int or None, optional
        As for :func:`load_geometry`, per feature.
    **options
        Reader options for a file, as for :func:`read_outline`.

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
        ``feature i: `` (for a file, with the path before it, e.g. ``'a.geojson'
        feature 3: ring 0 self-intersects near (1, 1) (polygon 0 exterior)``).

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
    if isinstance(source, (str, os.PathLike)):
        for f in read_features(source, max_vertices=max_vertices, **options):
            if f.error is not None and errors == "raise":
                raise f.error
            yield (
                (0 if f.index is None else f.index),
                f.name,
                (f.geometry if f.error is None else f.error),
            )
        return
    if options:
        raise ParameterError(f"reader options ({', '.join(sorted(options))}) apply to files only")
    data = _feature_source(source, max_vertices)
    if not isinstance(data, Mapping):
        yield 0, None, data
        return
    for i, name, item in geojson.features(data):
        if not isinstance(item, InputError):
            try:
                item = _validate(*item, max_vertices=max_vertices)
            except (InputError, TooLargeError) as e:
                ctx = f"feature {i}: " if geojson.is_collection(data) else ""
                item = type(e)(one_line(f"{ctx}{e}", MESSAGE_CHARS))
        if isinstance(item, (InputError, TooLargeError)) and errors == "raise":
            raise item
        yield i, name, item


def _feature_source(source: Any, max_vertices: int | None) -> Any:
    """Parsed GeoJSON (a mapping) or an already validated geometry, of an in-memory input."""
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
