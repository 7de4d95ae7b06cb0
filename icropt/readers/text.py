"""Text input: bytes to text, then WKT, GeoJSON, icropt's JSON form or a JSON vertex list.

:func:`decode` turns bytes into text: UTF-8 (a byte-order mark is dropped),
or UTF-16 / UTF-32 recognised by their byte-order mark or by the pattern of
NUL bytes that ASCII text has in them. Anything else that holds a NUL byte or
is not UTF-8 is refused as "not a text file", with a hint when it looks like
an image, a mesh or another known format.

:func:`parse_text` decides by content: text starting with ``{`` or ``[`` is
JSON (GeoJSON, icropt's JSON form, or a list of ``[x, y]`` vertices), other
text is WKT (:mod:`icropt.readers.wkt`). JSON is read strictly: a NUL
character, a duplicate key, nesting deeper than :data:`MAX_JSON_DEPTH` or an
integer too long to convert is a :class:`~icropt.errors.ParseError` naming
what and where.

:func:`read_text` and :func:`read_text_all` are the text format's readers in
the registry (:mod:`icropt.readers.registry`): one object of a file (the
option ``feature`` picks one of a FeatureCollection), or every feature of it.
"""

from __future__ import annotations

import itertools
import json
import re
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np

from .._messages import excerpt
from ..errors import InputError, ParameterError, ParseError, TooLargeError
from . import geojson
from ._raw import Raw
from ._util import HugeInteger, Parts, label, max_depth, ring
from .registry import Format, register
from .validate import check_vertex_count
from .wkt import parse_wkt

__all__ = [
    "MAX_JSON_DEPTH",
    "decode",
    "parse_text",
    "load_json",
    "sniff_binary",
    "read_text",
    "read_text_all",
]

MAX_JSON_DEPTH = 64
"""Deepest nesting of JSON arrays and objects accepted (GeoJSON needs about 8)."""

#: How much of a file is looked at to refuse binary input early.
HEAD_BYTES = 8192

#: Known binary formats by their first bytes, for the "not a text file" hint.
_MAGIC = (
    (b"\x89PNG\r\n\x1a\n", "a PNG image"),
    (b"\xff\xd8\xff", "a JPEG image"),
    (b"II*\x00", "a TIFF image"),
    (b"MM\x00*", "a TIFF image"),
    (b"BM", "a BMP image"),
    (b"GIF8", "a GIF image"),
    (b"%PDF", "a PDF document"),
    (b"PK\x03\x04", "a ZIP archive"),
    (b"\x1f\x8b", "a gzip archive"),
    (b"ply", "a PLY mesh"),
)

#: JSON positions ``[x, ...`` (an opening bracket then a number), to count vertices cheaply.
_POSITION = re.compile(r"\[\s*[-0-9NI]")


def _utf_family(head: bytes) -> str | None:
    """Name the UTF-16/32 codec of text with a byte-order mark or ASCII-like NUL pattern.

    Only text that starts (after whitespace and the mark) like an outline, with
    a letter, ``{`` or ``[``, counts: other bytes with a mark are binary.
    """
    codec = _utf_guess(head)
    if codec is None:
        return None
    sample = head[: len(head) - len(head) % 4][:64]
    start = sample.decode(codec, errors="ignore").lstrip("\ufeff \t\r\n")
    first = start[:1]
    return codec if first and first.isascii() and (first.isalpha() or first in "{[") else None


def _utf_guess(head: bytes) -> str | None:
    if head.startswith((b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff")):
        return "utf-32"
    if head.startswith((b"\xff\xfe", b"\xfe\xff")):
        return "utf-16"
    sample = head[: len(head) - len(head) % 4][:256]
    if len(sample) < 4:
        return None
    b = np.frombuffer(sample, dtype=np.uint8).reshape(-1, 4)
    nul = b == 0
    if nul[:, 1:].all() and not nul[:, 0].any():
        return "utf-32-le"
    if nul[:, :3].all() and not nul[:, 3].any():
        return "utf-32-be"
    b2 = b.reshape(-1, 2)
    nul2 = b2 == 0
    if nul2[:, 1].all() and not nul2[:, 0].any():
        return "utf-16-le"
    if nul2[:, 0].all() and not nul2[:, 1].any():
        return "utf-16-be"
    return None


def sniff_binary(head: bytes) -> str | None:
    """Name a known binary format from a file's first bytes (``"a PNG image"``), or None."""
    for magic, what in _MAGIC:
        if head.startswith(magic):
            return what
    return None


def _not_text(why: str, head: bytes) -> ParseError:
    what = sniff_binary(head)
    hint = f"; it looks like {what}" if what else ""
    return ParseError(f"not a text file ({why}){hint}")


def _not_utf8(data: bytes, k: int) -> ParseError:
    what = sniff_binary(data[:16])
    hint = f"; it looks like {what}" if what else "; save it as UTF-8"
    return ParseError(f"not a UTF-8 text file (byte 0x{data[k]:02x} at offset {k}){hint}")


def check_head(head: bytes) -> None:
    """Refuse the first bytes of a would-be text file that are binary.

    Raises
    ------
    icropt.errors.ParseError
        A NUL byte (outside UTF-16/32 text) or bytes that are not UTF-8.
    """
    if _utf_family(head):
        return
    k = head.find(b"\x00")
    if k >= 0:
        raise _not_text(f"NUL byte at offset {k}", head)
    try:
        head.decode("utf-8")
    except UnicodeDecodeError as e:
        if e.start < len(head) - 3 or e.reason != "unexpected end of data":
            raise _not_utf8(head, e.start) from None


def decode(data: bytes) -> str:
    """Return ``data`` as text (UTF-8, or UTF-16/32 when recognised), refusing binary.

    Raises
    ------
    icropt.errors.ParseError
        A NUL byte or bytes that are not UTF-8 text; the message names the offset.
    """
    codec = _utf_family(data[:HEAD_BYTES])
    if codec is not None:
        try:
            text = data.decode(codec)
        except UnicodeDecodeError as e:
            raise ParseError(f"not valid {codec.upper()} text (at byte {e.start})") from None
        k = text.find("\x00")
        if k >= 0:
            raise ParseError(
                f"NUL character at offset {k} (character offset) in {codec.upper()} text"
            )
        return text.removeprefix("\ufeff")
    k = data.find(b"\x00")
    if k >= 0:
        raise _not_text(f"NUL byte at offset {k}", data[:16])
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        raise _not_utf8(data, e.start) from None
    return text.removeprefix("\ufeff")


# ---------------------------------------------------------------------------
# JSON


class _DuplicateKey(Exception):
    pass


def _pairs(pairs: list[tuple[str, Any]]) -> dict:
    d: dict = {}
    for k, v in pairs:
        if k in d:
            raise _DuplicateKey(k)
        d[k] = v
    return d


def _parse_int(s: str) -> int | HugeInteger:
    # Python refuses to convert integers of more than 4300 digits (ValueError)
    return int(s) if len(s) <= 1000 else HugeInteger(len(s.lstrip("-")))


def load_json(text: str, *, max_vertices: int | None = None) -> Any:
    """Parse JSON text strictly (see the module's description).

    Parameters
    ----------
    text : str
        JSON text.
    max_vertices : int or None, optional
        Refuse, before parsing, text holding clearly more ``[x, y]`` positions
        than this.

    Returns
    -------
    object
        The parsed value; integers longer than 1000 digits are kept as
        placeholders that the readers report as too large.

    Raises
    ------
    icropt.errors.ParseError
        Not JSON (line and column named), a duplicate key, too deep.
    icropt.errors.TooLargeError
        More positions than ``max_vertices``.
    """
    if max_vertices is not None and text.count("[") > max_vertices:
        # count positions only up to the limit: the rest of a huge text is not looked at
        n = sum(1 for _ in itertools.islice(_POSITION.finditer(text), max_vertices + 1))
        if n > max_vertices:
            raise TooLargeError(
                f"the object has more than {max_vertices} vertices, more than icropt reads; "
                "simplify the outline first (shapely's simplify(tol), or --simplify TOL "
                "on the command line)"
            )
    # brackets inside strings count too: an upper bound, far above what GeoJSON needs
    if text.count("[") + text.count("{") > MAX_JSON_DEPTH:
        if max_depth(text, b"[{", b"]}") > MAX_JSON_DEPTH:
            raise ParseError(f"not valid JSON: nested deeper than {MAX_JSON_DEPTH} levels")
    try:
        return json.loads(text, object_pairs_hook=_pairs, parse_int=_parse_int)
    except json.JSONDecodeError as e:
        raise ParseError(f"not valid JSON: {e.msg} at line {e.lineno} column {e.colno}") from None
    except _DuplicateKey as e:
        raise ParseError(
            f"not valid JSON for icropt: duplicate key {excerpt(e.args[0])} in one object"
        ) from None
    except RecursionError:
        raise ParseError("not valid JSON: nested too deeply") from None


def read_json_value(data: Any) -> tuple[Parts, bool]:
    """Read parsed JSON: an object (GeoJSON or icropt's form) or a list of vertices."""
    if isinstance(data, Mapping):
        return geojson.read_mapping(data)
    if isinstance(data, list):
        return [[ring(data, label(0, 0, None))]], False
    raise ParseError(f"JSON text holds {excerpt(data)}: expected an object or a list of vertices")


def parse_text(text: str, *, max_vertices: int | None = None) -> tuple[Parts, bool]:
    """Read WKT, GeoJSON, icropt's JSON form or a JSON vertex list into raw rings.

    Parameters
    ----------
    text : str
        The text; leading and trailing whitespace and a byte-order mark are ignored.
    max_vertices : int or None, optional
        Refuse text holding more vertices than this before parsing it fully.

    Returns
    -------
    parts : list of list of (n, 2) ndarray
    multi : bool

    Raises
    ------
    icropt.errors.ParseError
        Empty, holding a NUL character, or not one of the forms above.
    icropt.errors.InputError
        Any other problem of the forms above, naming the ring.
    """
    k = text.find("\x00")
    if k >= 0:
        raise ParseError(f"text holds a NUL character at offset {k}")
    text = text.strip().removeprefix("\ufeff").strip()
    if not text:
        raise ParseError(
            "empty input: expected a shapely Polygon or MultiPolygon, WKT, GeoJSON, "
            "icropt's JSON form or an (N, 2) array of vertices"
        )
    if text[0] in "{[":
        return read_json_value(load_json(text, max_vertices=max_vertices))
    if max_vertices is not None:
        check_vertex_count(text.count(",") + 1, max_vertices, about=True)
    return parse_wkt(text)


# ---------------------------------------------------------------------------
# the text format: files and standard input


def _document(data: bytes, max_vertices: int | None) -> Any:
    """Decode a text file and parse it: the JSON value, or the raw rings of WKT."""
    decoded = decode(data).strip().removeprefix("\ufeff").strip()
    if not decoded:
        raise ParseError("is empty")
    if decoded[0] in "{[":
        # a collection's vertices are counted per feature, after parsing
        limit = None if "FeatureCollection" in decoded else max_vertices
        return load_json(decoded, max_vertices=limit)
    return parse_text(decoded, max_vertices=max_vertices)


def _one_object(feature: Any) -> None:
    if feature is not None:
        raise ParameterError(
            f"feature {excerpt(feature)}: the input holds one object, not a GeoJSON "
            "FeatureCollection; leave option feature out"
        )


def read_text(
    data: bytes, ext: str = "", *, max_vertices: int | None = None, feature: Any = None
) -> Raw:
    """Read a text file: WKT, GeoJSON, icropt's JSON form or a JSON vertex list (one object).

    Parameters
    ----------
    data : bytes
        The file (UTF-8, or UTF-16/32; see :func:`decode`).
    ext : str, optional
        Its extension (not used: text is read by its content).
    max_vertices : int or None, optional
        Refuse, before parsing fully, text holding more vertices than this.
    feature : int or str, optional
        Of a GeoJSON FeatureCollection, the feature to read: its index from 0,
        or its ``id`` or ``properties.name`` (see
        :func:`icropt.readers.geojson.pick_feature`); needed when it holds
        more than one.

    Returns
    -------
    Raw
        The raw rings; for a feature of a collection, a note naming it
        (``feature 2 ('bracket') of 5``) and ``details`` ``feature``, ``id``
        and ``n_features``.

    Raises
    ------
    icropt.errors.ParseError
        Not text, not one of the forms, a collection of several features and
        no ``feature``.
    icropt.errors.ParameterError
        ``feature`` names no feature, or the input is not a collection.
    icropt.errors.TooLargeError
        More than ``max_vertices`` vertices.
    """
    value = _document(data, max_vertices)
    if isinstance(value, tuple):
        _one_object(feature)
        return Raw(*value)
    if geojson.is_collection(value):
        k, name, (parts, multi) = geojson.pick_feature(value, feature)
        n = len(value["features"])
        if n == 1 and feature is None:
            return Raw(parts, multi)
        shown = "" if name is None else f" ({excerpt(name)})"
        details = {"feature": k, "id": name, "n_features": n}
        return Raw(parts, multi, f"GeoJSON: feature {k}{shown} of {n}", details)
    _one_object(feature)
    return Raw(*read_json_value(value))


def read_text_all(
    data: bytes, ext: str = "", *, max_vertices: int | None = None, feature: Any = None
) -> Iterator[tuple[int | None, Any, Raw | InputError]]:
    """Read every object of a text file: each feature of a FeatureCollection, else the one.

    Parameters
    ----------
    data, ext, max_vertices, feature
        As for :func:`read_text`; with ``feature``, only that feature.

    Yields
    ------
    index : int or None
        The feature's position in the collection; None for a file of one object.
    name : str, int, float or None
        The feature's ``id``, else its ``properties.name``.
    raw : Raw or icropt.errors.InputError
        Its raw rings, or why this feature does not read (its message
        starting ``feature i: ``); the other features are read all the same.

    Raises
    ------
    icropt.errors.InputError
        The file as a whole does not read (not text, not JSON, a collection
        without a ``features`` list).
    """
    value = _document(data, max_vertices)
    if isinstance(value, tuple):
        _one_object(feature)
        yield None, None, Raw(*value)
        return
    if geojson.is_collection(value):
        if feature is not None:
            k, name, parts_multi = geojson.pick_feature(value, feature)
            yield k, name, Raw(*parts_multi)
            return
        for i, name, item in geojson.features(value):
            yield i, name, item if isinstance(item, InputError) else Raw(*item)
        return
    _one_object(feature)
    name = geojson.feature_name_or_none(value) if _is_feature(value) else None
    yield None, name, Raw(*read_json_value(value))


def _is_feature(value: Any) -> bool:
    """Whether parsed JSON is a GeoJSON Feature."""
    return isinstance(value, Mapping) and value.get("type") == "Feature"


FORMAT = register(
    Format(
        name="text",
        title="text (WKT, GeoJSON, JSON)",
        extensions=(".wkt", ".json", ".geojson", ".txt"),
        options=("feature",),
        read=read_text,
        read_all=read_text_all,
        check_head=check_head,
        searched=(".wkt", ".json", ".geojson"),
    )
)
