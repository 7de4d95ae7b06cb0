"""SVG drawings to outlines (needs the optional extra ``io``: svgelements).

Every ``<path>``, ``<polygon>``, ``<polyline>``, ``<rect>`` (rounded corners
too), ``<circle>`` and ``<ellipse>`` counts, filled or only stroked, also
through ``<use>``; ``<line>``, text and images have no area and are ignored
(counted in the note). Each subpath is one closed outline (SVG fills an open
subpath as if closed).

Every shape is read with its whole transform chain: its own ``transform``,
those of the groups and ``<use>`` elements around it and the root's
``viewBox``. The chain is applied to the shape's geometry exactly (an affine
map takes a Bézier curve to the Bézier curve of the mapped control points,
and an ellipse ``c + u cos t + w sin t`` to ``Mc + Mu cos t + Mw sin t``), so
a rotated, skewed or mirrored rect, circle or ellipse is the outline SVG
draws. Curves (Bézier segments, arcs, circles, ellipses, rounded corners) are
flattened into chords that stay within ``flatten_tolerance`` of the mapped
curve; straight segments keep their end points exactly.

The frame: coordinates are in the root's user units (the ``viewBox`` units;
px when there is no ``viewBox``) with the y axis flipped, ``(x, y) =
(x_svg, -y_svg)``, so that the outline is in a right-handed, y-up frame with
the drawing's origin kept (a drawing in the ``viewBox`` ``0 0 W H`` lies in
``[0, W] x [-H, 0]``). The unit is read from the root's ``width`` and
``height`` against its ``viewBox`` (``width="100mm" viewBox="0 0 100 50"``
is in mm) and named in the note and in ``details["unit"]``.

Outlines are nested even-odd (:mod:`icropt.readers.nesting`): one inside
another is a hole; the ``fill-rule`` is not consulted.

Limits, counted on the XML before svgelements builds anything: at most
:data:`MAX_ELEMENTS` elements (``<use>`` copies counted), nested at most
:data:`MAX_DEPTH` deep, and ``max_vertices`` vertices (at least one per
segment end). A singular or non-finite transform, a coordinate that is NaN or
overflows, and a ``<use>`` that refers to itself are errors naming the
element.
"""

from __future__ import annotations

import io
import math
import re
import xml.etree.ElementTree as ET
from collections import Counter
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._messages import excerpt
from ..errors import (
    GeometryError,
    NonFiniteError,
    NotPolygonalError,
    ParseError,
    TooLargeError,
)
from ._curves import MIN_FLATTEN_RTOL, Curve, Element, arc, bounds, flatten, tolerance
from ._raw import Raw
from ._util import missing_extra, plural, positive
from .nesting import nest
from .registry import Format, register
from .validate import MAX_VERTICES, from_shapely

__all__ = [
    "DEFAULT_FLATTEN_RTOL",
    "MAX_DEPTH",
    "MAX_ELEMENTS",
    "MIN_FLATTEN_RTOL",
    "SINGULAR_RTOL",
    "read_svg",
]

DEFAULT_FLATTEN_RTOL = 1e-3
"""Default ``flatten_tolerance``, as a fraction of the diagonal of the drawing's
bounding box (its shapes' control points, in user units)."""

MAX_ELEMENTS = 100_000
"""Most elements of any kind an SVG may hold, each ``<use>`` copy counted
again. svgelements takes about a millisecond per element, so this bounds the
reading to seconds; a part's drawing holds far fewer."""

MAX_DEPTH = 200
"""Deepest nesting of elements, ``<use>`` references included."""

SINGULAR_RTOL = 1e-14
"""A transform whose smaller singular value is at most this times its larger
one is singular: it flattens shapes onto a line (``scale(0)``, ``skewX(90)``)."""

#: Millimetres per CSS unit (1 px = 1/96 in).
_MM_PER = {"mm": 1.0, "cm": 10.0, "q": 0.25, "in": 25.4, "pt": 25.4 / 72, "pc": 25.4 / 6}
_MM_PER["px"] = 25.4 / 96

#: The shapes with an area, and what svgelements calls them.
_AREA_TAGS = ("rect", "circle", "ellipse", "polygon", "polyline", "path")
#: Containers whose content is never drawn where it stands (only through ``<use>``).
_UNDRAWN = {"defs", "clipPath", "mask", "marker", "pattern", "symbol", "text"}
#: Geometry attributes of each shape (checked for NaN and overflow).
_GEOMETRY = {
    "rect": ("x", "y", "width", "height", "rx", "ry"),
    "circle": ("cx", "cy", "r"),
    "ellipse": ("cx", "cy", "rx", "ry"),
    "line": ("x1", "y1", "x2", "y2"),
    "polygon": ("points",),
    "polyline": ("points",),
    "path": ("d",),
    "use": ("x", "y"),
    "svg": ("width", "height", "viewBox"),
}
_XLINK_HREF = "{http://www.w3.org/1999/xlink}href"
_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
#: Words that are not numbers (svgelements skips them silently).
_NOT_FINITE = re.compile(r"(?i)(?<![a-z])(?:nan|inf(?:inity)?)(?![a-z])")
#: Numbers that may be too large for a float (a 3-digit exponent, or 300 digits).
_HUGE = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)[eE]\+?\d{3,}|\d{300,}")
_LONG_EXPONENT = re.compile(r"[eE]\+?\d{3}")
_LONG_DIGITS = re.compile(r"\d{300}")
_FUNCTION = re.compile(r"\s*,?\s*(matrix|translate|scale|rotate|skewX|skewY)\s*\(([^)]*)\)", re.I)
#: Numbers each path command takes per segment.
_ARITY = {"a": 7, "c": 6, "s": 4, "q": 4, "m": 2, "l": 2, "t": 2, "h": 1, "v": 1}


def _local(tag: Any) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else ""


@dataclass(frozen=True)
class _Unit:
    """The length unit of the root's user units."""

    name: str  # "mm", "px", ..., or "user unit"
    mm: float | None  # one user unit in millimetres, None if the drawing gives no size

    def describe(self) -> str:
        if self.name != "user unit":
            return self.name
        if self.mm is None:
            return "user units (the drawing gives no physical size)"
        return f"user units of {self.mm:.6g} mm"

    def plural(self) -> str:
        return "user units" if self.name == "user unit" else self.name


# ---------------------------------------------------------------------------
# the census: the XML read once, counted and checked before svgelements runs


class _Census:
    """Walk the XML as svgelements will (``<use>`` expanded), counting and checking."""

    def __init__(self, root: ET.Element, max_vertices: int | None) -> None:
        self.max_vertices = max_vertices
        self.ordinal: dict[ET.Element, int] = {}
        seen: dict[str, int] = {}
        self.ids: dict[str, ET.Element] = {}
        for el in root.iter():
            tag = _local(el.tag)
            seen[tag] = seen.get(tag, 0) + 1
            self.ordinal[el] = seen[tag]
            ident = el.get("id")
            if ident is not None:
                self.ids[ident] = el  # svgelements keeps the last element of an id
        self.checked: set[ET.Element] = set()
        self.elements = 0
        self.vertices = 0
        self.shapes = 0
        self.walk(root)

    def name(self, el: ET.Element) -> str:
        tag = _local(el.tag)
        ident = el.get("id")
        if ident is not None:
            return f"<{tag} id={excerpt(ident, 24)}>"
        return f"<{tag}> number {self.ordinal.get(el, 0)}"

    def walk(self, root: ET.Element) -> None:
        # an explicit stack: (element, drawn, depth); None marks leaving the element on top
        active: list[ET.Element] = []
        stack: list[tuple[ET.Element, bool, int] | None] = [(root, True, 1)]
        while stack:
            item = stack.pop()
            if item is None:
                active.pop()
                continue
            el, drawn, depth = item
            self.elements += 1
            if self.elements > MAX_ELEMENTS:
                raise TooLargeError(
                    f"the SVG holds more than {MAX_ELEMENTS} elements (MAX_ELEMENTS, "
                    "<use> copies counted), more than icropt reads; a part's drawing needs "
                    "far fewer"
                )
            if depth > MAX_DEPTH:
                raise ParseError(
                    f"{self.name(el)} is nested {depth} levels deep (<use> references "
                    f"counted), more than icropt reads ({MAX_DEPTH})"
                )
            tag = _local(el.tag)
            if el not in self.checked:
                self.check(el, tag)
                self.checked.add(el)
            drawn = drawn and not _hidden(el)
            if drawn and tag in _AREA_TAGS:
                self.count(el, tag)
            children: list[tuple[ET.Element, bool, int] | None] = [
                (c, drawn and _local(c.tag) not in _UNDRAWN, depth + 1)
                for c in el
                if isinstance(c.tag, str)
            ]
            if tag == "use":
                href = el.get("href", el.get(_XLINK_HREF))
                ref = self.ids.get(href[1:]) if href and href.startswith("#") else None
                if ref is not None:
                    if ref is el or ref in active:
                        raise ParseError(
                            f"{self.name(el)} refers to {excerpt(href, 24)}, which contains "
                            "it: the drawing would repeat itself forever"
                        )
                    # a <symbol> is drawn through <use>; its children as they stand
                    children.append((ref, drawn, depth + 1))
            active.append(el)
            stack.append(None)
            stack.extend(reversed(children))

    def check(self, el: ET.Element, tag: str) -> None:
        """NaN, overflowing numbers and singular transforms, named with the element."""
        for attr in _GEOMETRY.get(tag, ()):
            value = el.get(attr)
            bad = None if value is None else _not_finite(value)
            if bad is not None:
                raise NonFiniteError(
                    f"{self.name(el)}: {attr} holds {excerpt(bad, 24)}, not a finite number"
                )
        text = el.get("transform")
        if text is not None:
            _check_transform(text, self.name(el))

    def count(self, el: ET.Element, tag: str) -> None:
        """Add a lower bound of the vertices the shape gives; refuse past the limit."""
        if tag in ("rect", "circle", "ellipse"):
            sizes = {"rect": ("width", "height"), "circle": ("r",), "ellipse": ("rx", "ry")}[tag]
            if all(_positive_length(el.get(a)) for a in sizes):
                n = 5  # four corners or quarter arcs, and the closing vertex
            else:
                n = 0
        elif tag in ("polygon", "polyline"):
            n = len(_NUMBER.findall(el.get("points", ""))) // 2
        else:
            d = el.get("d", "")
            # each segment takes at most as many numbers as its command's arity
            arity = max((_ARITY[c.lower()] for c in set(d) if c.lower() in _ARITY), default=2)
            n = len(_NUMBER.findall(d)) // arity
        self.shapes += 1
        self.vertices += n
        if self.max_vertices is not None and self.vertices > self.max_vertices:
            raise TooLargeError(
                f"the SVG has at least {self.vertices} vertices ({plural(self.shapes, 'shape')} "
                f"counted), more than icropt reads ({self.max_vertices}); simplify the drawing "
                "first (or --simplify TOL on the command line)"
            )


def _not_finite(text: str) -> str | None:
    """The first token of ``text`` that is NaN, infinite or overflows a float, or None."""
    low = text.lower()
    if "nan" in low or "inf" in low:  # plain substring tests first: fast on a long path
        m = _NOT_FINITE.search(text)
        if m:
            return m.group(0)
    if _LONG_EXPONENT.search(text) or _LONG_DIGITS.search(text):
        for m in _HUGE.finditer(text):
            if math.isinf(float(m.group(0))):
                return m.group(0)
    return None


def _hidden(el: ET.Element) -> bool:
    if (el.get("display") or "").strip().lower() == "none":
        return True
    style = (el.get("style") or "").replace(" ", "").lower()
    return "display:none" in style


def _positive_length(value: str | None) -> bool:
    if value is None:
        return False
    m = _NUMBER.match(value.strip())
    return m is None or float(m.group(0)) > 0  # a length we cannot judge counts


def _check_transform(text: str, name: str) -> None:
    """Refuse a ``transform`` attribute with a NaN, infinite or singular step, naming it."""
    for m in _FUNCTION.finditer(text):
        kind, args = m.group(1), m.group(2)
        shown = excerpt(m.group(0).strip().lstrip(",").strip(), 40)
        bad = _not_finite(args)
        if bad is not None:
            raise NonFiniteError(
                f"{name}: transform {shown} holds {excerpt(bad, 24)}, not a finite number"
            )
        values = [float(v) for v in _NUMBER.findall(args)]
        step = _function_matrix(kind.lower(), values)
        if step is None:
            continue  # svgelements ignores a function with the wrong count of numbers
        if not np.all(np.isfinite(step)) or _singular(step):
            raise GeometryError(
                f"{name}: transform {shown} is singular (it flattens the shape onto a line "
                "or a point)"
            )


def _singular(m: np.ndarray) -> bool:
    """Whether an affine map's linear part has no inverse in double precision."""
    sigma = np.linalg.svd(m[:2, :2], compute_uv=False)
    return not sigma[1] > SINGULAR_RTOL * sigma[0]


def _function_matrix(kind: str, v: list[float]) -> np.ndarray | None:
    """The matrix of one transform function (angles in degrees), or None if malformed."""
    m = np.eye(3)
    if kind == "matrix" and len(v) == 6:
        m[:2] = [[v[0], v[2], v[4]], [v[1], v[3], v[5]]]
    elif kind == "translate" and len(v) in (1, 2):
        m[0, 2], m[1, 2] = v[0], v[1] if len(v) == 2 else 0.0
    elif kind == "scale" and len(v) in (1, 2):
        m[0, 0], m[1, 1] = v[0], v[1] if len(v) == 2 else v[0]
    elif kind == "rotate" and len(v) in (1, 3):
        a = math.radians(v[0])
        c, s = math.cos(a), math.sin(a)
        cx, cy = (v[1], v[2]) if len(v) == 3 else (0.0, 0.0)
        m[:2] = [[c, -s, cx - c * cx + s * cy], [s, c, cy - s * cx - c * cy]]
    elif kind in ("skewx", "skewy") and len(v) == 1:
        a = math.radians(v[0])
        if abs(math.cos(a)) < 1e-12:
            m[0, 0] = 0.0  # tan 90 degrees: no matrix, as singular
        else:
            m[(0, 1) if kind == "skewx" else (1, 0)] = math.tan(a)
    else:
        return None
    return m


def _unit(root: ET.Element) -> _Unit:
    """The unit of the user units from the root's ``viewBox``, ``width`` and ``height``."""
    px = _Unit("px", _MM_PER["px"])
    vb = root.get("viewBox")
    if vb is None:
        return px  # user units are px, whatever size the root is given
    box = [float(v) for v in _NUMBER.findall(vb)]
    if len(box) != 4 or box[2] <= 0 or box[3] <= 0:
        raise ParseError(
            f"the SVG's viewBox {excerpt(vb, 40)} is not four numbers x y width height "
            "with width and height > 0"
        )
    sizes = []
    for attr, extent in (("width", box[2]), ("height", box[3])):
        value = root.get(attr)
        if value is None:
            continue
        m = re.fullmatch(r"\s*(" + _NUMBER.pattern + r")\s*([a-zA-Z%]*)\s*", value)
        if m is None or m.group(2) == "%":
            continue  # no size: svgelements (and Inkscape) take user units as px
        unit = m.group(2).lower() or "px"
        number = float(m.group(1))
        if number <= 0:
            raise ParseError(f"the SVG's {attr} is {excerpt(value, 24)}: nothing is drawn")
        if unit not in _MM_PER:
            return _Unit("user unit", None)  # em, ex: relative to a font
        sizes.append((number * _MM_PER[unit] / extent, unit))
    if not sizes:
        return px
    mm = [s for s, _ in sizes]
    aspect = (root.get("preserveAspectRatio") or "").split()
    if aspect[:1] == ["none"] and not math.isclose(min(mm), max(mm), rel_tol=1e-9):
        return _Unit("user unit", None)  # x and y scaled differently
    size = max(mm) if aspect[1:2] == ["slice"] else min(mm)
    unit = sizes[0][1]
    if math.isclose(size, _MM_PER[unit], rel_tol=1e-9):
        return _Unit(unit, _MM_PER[unit])
    return _Unit("user unit", size)


# ---------------------------------------------------------------------------
# geometry: svgelements' local segments, mapped by each shape's whole chain


def _matrix(m: Any) -> np.ndarray:
    return np.array([[m.a, m.c, m.e], [m.b, m.d, m.f], [0.0, 0.0, 1.0]], dtype=float)


def _subpaths(segments: list) -> list[list]:
    """svgelements' segments of one shape as subpaths of end points and curves (local)."""
    import svgelements as se

    subpaths: list[list] = []
    cur: list | None = None
    for s in segments:
        if isinstance(s, se.Move):
            cur = [(s.end.x, s.end.y)]
            subpaths.append(cur)
            continue
        if s.end is None:
            continue
        if cur is None:
            cur = [(s.start.x, s.start.y)] if s.start is not None else []
            subpaths.append(cur)
        if isinstance(s, (se.CubicBezier, se.QuadraticBezier)):
            ctrl = (
                [s.start, s.control1, s.control2]
                if hasattr(s, "control1")
                else [s.start, s.control]
            )
            c = np.array([[p.x, p.y] for p in (*ctrl, s.end)], dtype=float)
            cur.append(Curve("bezier", (c,)))
        elif isinstance(s, se.Arc) and s.center is not None and s.sweep:
            # svgelements' own arc mapping assumes the axes stay orthogonal (wrong under a
            # skew), so the arc is taken in local coordinates, where they are
            centre = np.array([s.center.x, s.center.y], dtype=float)
            u = np.array([s.prx.x, s.prx.y], dtype=float) - centre
            w = np.array([s.pry.x, s.pry.y], dtype=float) - centre
            if u @ u > 0 and w @ w > 0:
                start = np.array([s.start.x, s.start.y], dtype=float)
                cur.append(arc(centre, u, w, start, float(s.sweep)))
        cur.append((s.end.x, s.end.y))
        if isinstance(s, se.Close):
            cur = None
    return subpaths


def read_svg(
    data: bytes,
    *,
    flatten_tolerance: float | None = None,
    max_vertices: int | None = MAX_VERTICES,
) -> Raw:
    """Read an SVG file's bytes into outlines (see the module's description).

    Parameters
    ----------
    data : bytes
        The SVG document.
    flatten_tolerance : float, optional
        Largest distance between a curve and its chords, in user units
        (default :data:`DEFAULT_FLATTEN_RTOL` times the drawing's diagonal; at
        least :data:`MIN_FLATTEN_RTOL` times it).
    max_vertices : int or None, optional
        Refuse a drawing of more vertices than this, counted on the XML
        before it is built and again as the curves are flattened (default
        :data:`~icropt.readers.validate.MAX_VERTICES`); None for no limit.

    Returns
    -------
    Raw
        The rings, nested even-odd, and a note naming the shapes read, the
        unit and the tolerance used; ``details["unit"]`` is the unit's name
        (``"mm"``, ``"px"``, ... or ``"user unit"``) and ``details["unit_mm"]``
        one unit in millimetres (None when the drawing gives no size).

    Raises
    ------
    icropt.errors.ParseError
        Not SVG (or svgelements not installed), a bad ``viewBox``, a
        ``<use>`` that refers to itself, nesting deeper than :data:`MAX_DEPTH`.
    icropt.errors.NonFiniteError
        A coordinate or transform is NaN or infinite, or overflows once
        transformed (naming the element).
    icropt.errors.GeometryError
        A singular transform (``scale(0)``), naming the element and the
        transform; a coordinate beyond :data:`~icropt.tolerances.MAX_EXTENT`.
    icropt.errors.TooLargeError
        More than :data:`MAX_ELEMENTS` elements or ``max_vertices`` vertices.
    icropt.errors.ParameterError
        ``flatten_tolerance`` out of range, or so small that the curves would
        need more than ``max_vertices`` vertices.
    icropt.errors.NotPolygonalError
        No shape with an area.
    icropt.errors.SelfIntersectionError
        Outlines cross themselves or each other (naming the elements).

    Notes
    -----
    Chord counts follow :func:`icropt.readers._curves.set_chords` and are
    known before any point is made, so the work is O(max_vertices) whatever
    the tolerance. An element without an id is named by its tag and rank
    (``<rect> number 3``): errors found on the XML count every element of the
    tag in the file, those found later the shapes svgelements yields (each
    ``<use>`` copy again).
    """
    if flatten_tolerance is not None:
        flatten_tolerance = positive("flatten_tolerance", flatten_tolerance)
    try:
        import svgelements as se
    except ImportError:
        raise missing_extra("SVG", "svgelements") from None
    try:
        root = ET.fromstring(data)
    except ET.ParseError as e:
        raise ParseError(
            f"not an SVG file: the XML does not parse ({excerpt(str(e), 60)})"
        ) from None
    if _local(root.tag) != "svg":
        tag = "".join(c for c in _local(root.tag)[:24] if c.isprintable())
        raise ParseError(f"not an SVG file: its root element is <{tag}>")
    _Census(root, max_vertices)
    unit = _unit(root)
    try:
        doc = se.SVG.parse(io.BytesIO(data), reify=False)
        elements = list(doc.elements())
        view = _matrix(se.Matrix(doc.viewbox_transform or ""))
    except Exception as e:  # a third-party parser on untrusted input: any failure is the file's
        raise ParseError(
            f"not an SVG file svgelements can read ({type(e).__name__}: {excerpt(str(e), 60)})"
        ) from None
    ignored: dict[str, int] = {}
    shapes = _shapes(elements, np.linalg.inv(view), doc, ignored)
    if not shapes:
        raise NotPolygonalError("the SVG has no path, polygon, rect, circle or ellipse")
    given = flatten_tolerance is not None
    tol = tolerance(flatten_tolerance, bounds(shapes), DEFAULT_FLATTEN_RTOL, unit.plural())
    rings, names, empty = flatten(
        shapes, tol, max_vertices=max_vertices, given=given, what="SVG", units=unit.plural()
    )
    for tag, k in Counter(empty).items():
        ignored[f"{tag} without area"] = k
    kinds = dict(Counter(e.tag for e in shapes) - Counter(empty))
    if not rings:
        raise NotPolygonalError("the SVG has no closed outline with an area")
    geom = nest(rings, names)
    parts, multi = from_shapely(geom)
    n_holes = sum(len(r) - 1 for r in parts)
    what = ", ".join(f"{v} {k}" for k, v in sorted(kinds.items()))
    skipped = ", ".join(f"{v} {k}" for k, v in sorted(ignored.items()))
    note = (
        f"svg: {len(rings)} outline{'s' if len(rings) != 1 else ''} from {what}; "
        f"coordinates in {unit.describe()}; "
        f"curves flattened to within {tol:.3g} {unit.plural()}; "
        f"{plural(len(parts), 'part')}, {plural(n_holes, 'hole')}"
        + (f"; ignored: {skipped}" if skipped else "")
    )
    details = {
        "n_outlines": len(rings),
        "elements": kinds,
        "ignored": dict(ignored),
        "flatten_tolerance": tol,
        "unit": unit.name,
        "unit_mm": unit.mm,
        "n_parts": len(parts),
        "n_holes": n_holes,
    }
    return Raw(parts, multi, note, details)


#: The y flip from SVG's user units to the reader's frame.
_FLIP = np.diag([1.0, -1.0, 1.0])


def _shapes(
    elements: list, to_user: np.ndarray, doc: Any, ignored: dict[str, int]
) -> list[Element]:
    """Every shape that may have an area, mapped to the reader's frame (y up).

    Lines, text and images are counted in ``ignored``; a transform chain that
    overflows or is singular is refused, naming the shape.
    """
    import svgelements as se

    seen: dict[str, int] = {}
    shapes = []
    for e in elements:
        if isinstance(e, (se.SimpleLine, se.Text, se.Image)):
            tag = str(e.values.get("tag") or type(e).__name__.lower())
            if tag != "tspan":  # a part of its text
                ignored[tag] = ignored.get(tag, 0) + 1
            continue
        if not isinstance(e, (se.Path, se.Rect, se.Circle, se.Ellipse, se.Polygon, se.Polyline)):
            continue
        tag = type(e).__name__.lower()
        seen[tag] = seen.get(tag, 0) + 1
        name = f"<{tag} id={excerpt(e.id, 24)}>" if e.id else f"<{tag}> number {seen[tag]}"
        with np.errstate(all="ignore"):
            m = _FLIP @ to_user @ _matrix(e.transform)
        if not np.all(np.isfinite(m)):
            raise NonFiniteError(f"{name}: its transform chain {_own_chain(e, doc)} overflows")
        if _singular(m):
            raise GeometryError(f"{name}: its transform chain {_own_chain(e, doc)} is singular")
        try:
            subpaths = _subpaths(list(e.segments(transformed=False)))
        except Exception as err:  # svgelements on untrusted input
            raise ParseError(
                f"{name} does not read ({type(err).__name__}: {excerpt(str(err), 40)})"
            ) from None
        shapes.append(Element(name, tag, m[:2], subpaths))
    return shapes


def _own_chain(e: Any, doc: Any) -> str:
    """The element's transform chain as written (the viewBox's part left out)."""
    text = str(e.values.get("transform") or "")
    view = str(doc.values.get("viewport_transform") or "")
    if view and text.startswith(view):
        text = text[len(view) :]
    return excerpt(text.strip(), 60) if text.strip() else "(none)"


# ---------------------------------------------------------------------------
# registration (see icropt.readers.registry)


def _sniff(head: bytes) -> bool:
    start = head.lstrip()[:256].lower()
    return start.startswith((b"<?xml", b"<svg", b"<!doctype svg"))


FORMAT = register(
    Format(
        name="svg",
        title="SVG",
        extensions=(".svg",),
        options=("flatten_tolerance",),
        read=lambda data, ext, *, max_vertices=None, **options: read_svg(
            data, max_vertices=max_vertices, **options
        ),
        sniff=_sniff,
        needs="pip install 'icropt[io]' (svgelements)",
    )
)
