"""Reading polygonal WKT: ``POLYGON`` and ``MULTIPOLYGON`` text into raw rings.

icropt parses WKT itself rather than handing it to GEOS, so that it can

* accept rings without their closing vertex (the docs say it is optional);
* report a coordinate too large for a float (``1e400``, a 5000-digit integer)
  as such, naming the ring and vertex;
* refuse deeply nested text (GEOS recurses once per parenthesis and can crash
  the process) with a clear message;
* name the offset of every syntax error, quoting only a short excerpt.

Grammar (case-insensitive; ``Z``, ``M`` or ``ZM`` and an ``SRID=n;`` prefix
are accepted and ignored; each vertex has 2 to 4 numbers, the first two are
x and y)::

    wkt          := [SRID=n;] (POLYGON [dims] polygon | MULTIPOLYGON [dims] multipolygon)
    multipolygon := EMPTY | "(" polygon ("," polygon)* ")"
    polygon      := EMPTY | "(" ring ("," ring)* ")"
    ring         := EMPTY | "(" x y [z [m]] ("," x y [z [m]])* ")"

Numbers are decimal (``-1.5e3``, ``.5``, ``+2``), ``nan`` or ``inf``. Other
geometry types (``POINT``, ``LINESTRING``, ``GEOMETRYCOLLECTION``, ...) are
reported as not polygonal without reading further.
"""

from __future__ import annotations

import re

import numpy as np

from .._messages import excerpt
from ..errors import NonFiniteError, NotPolygonalError, ParseError
from ._util import Parts, RingCounter, max_depth

__all__ = ["MAX_WKT_DEPTH", "parse_wkt"]

MAX_WKT_DEPTH = 8
"""Deepest nesting of parentheses accepted in WKT (polygonal WKT needs 3)."""

#: WKT geometry types that are not polygonal, and their shapely names.
_NOT_POLYGONAL = {
    "POINT": "Point",
    "MULTIPOINT": "MultiPoint",
    "LINESTRING": "LineString",
    "LINEARRING": "LinearRing",
    "MULTILINESTRING": "MultiLineString",
    "GEOMETRYCOLLECTION": "GeometryCollection",
    "CIRCULARSTRING": "CircularString",
    "COMPOUNDCURVE": "CompoundCurve",
    "MULTICURVE": "MultiCurve",
    "CURVEPOLYGON": "CurvePolygon",
    "MULTISURFACE": "MultiSurface",
    "TRIANGLE": "Triangle",
    "TIN": "Tin",
    "POLYHEDRALSURFACE": "PolyhedralSurface",
}

_NUM = r"[-+]?(?:(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|(?i:nan|inf(?:inity)?))"
_VERTEX = rf"{_NUM}(?:\s+{_NUM}){{1,3}}"
_RING_BODY = re.compile(rf"\s*{_VERTEX}(?:\s*,\s*{_VERTEX})*\s*")
_NUM_RE = re.compile(_NUM)
_WORD = re.compile(r"[A-Za-z]+")
_SRID = re.compile(r"SRID\s*=\s*-?\d+\s*;", re.I)
_WS = re.compile(r"\s*")


class _Reader:
    """A cursor over WKT text."""

    def __init__(self, text: str) -> None:
        self.text = text
        self.pos = 0

    def skip(self) -> None:
        self.pos = _WS.match(self.text, self.pos).end()

    def error(self, expected: str) -> ParseError:
        self.skip()
        rest = self.text[self.pos : self.pos + 20]
        found = f"found {excerpt(rest)}" if rest else "found the end of the text"
        return ParseError(f"not valid WKT: expected {expected} at offset {self.pos}, {found}")

    def word(self) -> str | None:
        self.skip()
        m = _WORD.match(self.text, self.pos)
        if m is None:
            return None
        self.pos = m.end()
        return m[0].upper()

    def peek_word(self) -> str | None:
        self.skip()
        m = _WORD.match(self.text, self.pos)
        return None if m is None else m[0].upper()

    def take(self, char: str) -> bool:
        self.skip()
        if self.text.startswith(char, self.pos):
            self.pos += 1
            return True
        return False

    def expect(self, char: str, expected: str) -> None:
        if not self.take(char):
            raise self.error(expected)

    def empty(self) -> bool:
        """Consume ``EMPTY`` if it comes next."""
        if self.peek_word() == "EMPTY":
            self.word()
            return True
        return False


_PLAIN_BODY = re.compile(r"[0-9eE+\-.,\s]*")


def _fast_coordinates(body: str) -> np.ndarray | None:
    """Convert a ring body of plain decimal numbers at C speed, or None to take the slow path."""
    if _PLAIN_BODY.fullmatch(body) is None:
        return None  # nan, inf or something to report
    n_commas = body.count(",")
    flat = body.replace(",", " , ").split()
    n = n_commas + 1
    total = len(flat) - n_commas
    if total % n or not 2 <= total // n <= 4:
        return None
    dim = total // n
    if flat[dim :: dim + 1].count(",") != n_commas:
        return None
    del flat[dim :: dim + 1]
    try:
        a = np.array(flat, dtype=float).reshape(n, dim)
    except ValueError:
        return None
    return a[:, :2] if np.isfinite(a).all() else None


def _ring_coordinates(body: str, where: str, offset: int) -> np.ndarray:
    """Return the (n, 2) coordinates of a ring's text between its parentheses."""
    fast = _fast_coordinates(body)
    if fast is not None:
        return np.ascontiguousarray(fast)
    if _RING_BODY.fullmatch(body) is None:
        # find the first vertex that does not read, for the message
        for i, vertex in enumerate(body.split(",")):
            tokens = vertex.split()
            bad = [t for t in tokens if _NUM_RE.fullmatch(t) is None]
            if bad:
                raise ParseError(
                    f"not valid WKT: {where} vertex {i}: {excerpt(bad[0])} is not a number "
                    f"(ring at offset {offset})"
                )
            if not 2 <= len(tokens) <= 4:
                raise ParseError(
                    f"not valid WKT: {where} vertex {i}: expected 2 to 4 numbers, "
                    f"got {len(tokens)} (ring at offset {offset})"
                )
        raise ParseError(f"not valid WKT: {where} does not read (ring at offset {offset})")
    rows = [v.split() for v in body.split(",")]
    dim = len(rows[0])
    for i, row in enumerate(rows):
        if len(row) != dim:
            raise ParseError(
                f"not valid WKT: {where} vertex {i} has {len(row)} coordinates "
                f"but vertex 0 has {dim}"
            )
    a = np.array([row[:2] for row in rows], dtype=float)
    overflow = np.isinf(a)
    if overflow.any():
        for i, j in zip(*np.nonzero(overflow), strict=True):
            token = rows[i][j]
            if "inf" not in token.lower():
                digits = sum(ch.isdigit() for ch in token)
                raise NonFiniteError(
                    f"{where} vertex {i} has a coordinate too large for a float "
                    f"({excerpt(token, 16)}, {digits} digits)"
                )
    return a


def parse_wkt(text: str) -> tuple[Parts, bool]:
    """Read polygonal WKT into raw rings.

    Parameters
    ----------
    text : str
        ``POLYGON`` or ``MULTIPOLYGON`` WKT (see the module's grammar).

    Returns
    -------
    parts : list of list of (n, 2) ndarray
        For each polygon its shell, then its holes, coordinates as written.
    multi : bool
        True for ``MULTIPOLYGON``.

    Raises
    ------
    icropt.errors.ParseError
        Not WKT, or nested deeper than :data:`MAX_WKT_DEPTH`; the message
        names the offset and quotes a short excerpt.
    icropt.errors.NotPolygonalError
        Another geometry type, or an empty polygon.
    icropt.errors.NonFiniteError
        A coordinate too large for a float.

    Notes
    -----
    O(n) for n characters; ring bodies are checked by one regular expression
    each and converted by numpy.
    """
    if text.count("(") > MAX_WKT_DEPTH and max_depth(text, b"(", b")") > MAX_WKT_DEPTH:
        raise ParseError(
            f"not valid WKT: parentheses nested deeper than {MAX_WKT_DEPTH} levels "
            "(a polygon needs 2, a multipolygon 3)"
        )
    r = _Reader(text)
    r.skip()
    m = _SRID.match(text, r.pos)
    if m:
        r.pos = m.end()
    start = r.pos
    kind = r.word()
    if kind is None:
        raise r.error("a geometry type such as POLYGON")
    if kind in _NOT_POLYGONAL:
        raise NotPolygonalError(f"expected a Polygon or MultiPolygon, got a {_NOT_POLYGONAL[kind]}")
    if kind not in ("POLYGON", "MULTIPOLYGON"):
        raise ParseError(f"not valid WKT: unknown geometry type {excerpt(kind)} at offset {start}")
    if r.peek_word() in ("Z", "M", "ZM"):
        r.word()
    counter = RingCounter()
    multi = kind == "MULTIPOLYGON"
    parts: Parts = []
    if multi:
        if r.empty():
            raise NotPolygonalError("empty MultiPolygon")
        r.expect("(", "'(' or EMPTY after MULTIPOLYGON")
        p = 0
        while True:
            if r.empty():
                raise NotPolygonalError(f"polygon {p} of the MultiPolygon is empty")
            parts.append(_polygon(r, p, counter))
            p += 1
            if not r.take(","):
                break
        r.expect(")", "',' or ')' after a polygon")
    else:
        if r.empty():
            raise NotPolygonalError("empty Polygon")
        parts.append(_polygon(r, 0, counter))
    r.skip()
    if r.pos != len(text):
        raise ParseError(
            f"not valid WKT: unexpected text after the geometry at offset {r.pos}: "
            f"{excerpt(text[r.pos : r.pos + 20])}"
        )
    return parts, multi


def _polygon(r: _Reader, p: int, counter: RingCounter) -> list[np.ndarray]:
    r.expect("(", "'(' opening a polygon")
    rings = []
    while True:
        where = counter.next(p, None if not rings else len(rings) - 1)
        if r.empty():
            rings.append(np.empty((0, 2)))
        else:
            r.expect("(", f"'(' opening {where}")
            end = r.text.find(")", r.pos)
            body = r.text[r.pos : end if end >= 0 else len(r.text)]
            if end < 0 or "(" in body:
                raise r.error(f"vertices and ')' closing {where}")
            rings.append(_ring_coordinates(body, where, r.pos - 1))
            r.pos = end + 1
        if not r.take(","):
            break
    r.expect(")", "',' or ')' after a ring")
    return rings
