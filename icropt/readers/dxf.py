"""DXF drawings to outlines (needs the optional extra ``io``: ezdxf).

Closed ``LWPOLYLINE`` and ``POLYLINE`` entities (bulges are arcs), ``CIRCLE``,
full ``ELLIPSE`` and closed ``SPLINE`` entities of the model space are
outlines, also inside block references (``INSERT`` and ``MINSERT``, expanded
with their scale, rotation, extrusion and the block's base point); other
entities (lines, arcs, open polylines, text, dimensions, hatches) are ignored
and counted in the note. Coordinates are the drawing's x and y (world
coordinates, z dropped), in its own unit (``$INSUNITS``, named in the note and
in ``details["unit"]``).

Arcs, circles and ellipses are exact ellipse arcs under the entity's and its
block references' maps (see :mod:`icropt.readers._curves`), flattened into
chords within ``flatten_tolerance`` drawing units of the curve, every vertex
on it; a spline is ezdxf's Bézier form of it (exact for cubic B-splines);
straight segments keep their vertices exactly.

Outlines are nested even-odd (:mod:`icropt.readers.nesting`): one inside
another is a hole.

Limits, counted on the file's tags before ezdxf loads it and again on what
it loaded: at most :data:`MAX_ENTITIES` entities, block references nested at
most :data:`MAX_INSERT_DEPTH` deep and never inserting themselves, and
``max_vertices`` vertices with every block reference counted before it is
expanded. A zero, NaN or huge scale, bulge, radius or coordinate is an error
naming the entity (by handle) and the value.
"""

from __future__ import annotations

import io
import math
import re
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._messages import excerpt, one_line
from ..errors import (
    GeometryError,
    ICRError,
    NonFiniteError,
    NotPolygonalError,
    ParseError,
    TooLargeError,
)
from ..tolerances import MAX_EXTENT
from ._curves import MIN_FLATTEN_RTOL, Curve, Element, arc, bounds, flatten, tolerance
from ._raw import Raw
from ._util import missing_extra, plural, positive
from .nesting import nest
from .registry import Format, register
from .validate import MAX_VERTICES, from_shapely

__all__ = [
    "DEFAULT_FLATTEN_RTOL",
    "MAX_ENTITIES",
    "MAX_INSERT_DEPTH",
    "MIN_FLATTEN_RTOL",
    "read_dxf",
]

DEFAULT_FLATTEN_RTOL = 1e-3
"""Default ``flatten_tolerance``, as a fraction of the diagonal of the
bounding box of the outlines' control points."""

MAX_ENTITIES = 100_000
"""Most entities (of any kind, block definitions included) a DXF may hold:
ezdxf takes about a millisecond to load each, and a part's drawing holds far
fewer."""

MAX_INSERT_DEPTH = 64
"""Deepest nesting of block references."""

#: Entity types that can be closed outlines.
_OUTLINES = ("LWPOLYLINE", "POLYLINE", "CIRCLE", "ELLIPSE", "SPLINE")
#: The fewest vertices each closed outline entity gives (its closing vertex included).
_FEWEST = {"CIRCLE": 5, "ELLIPSE": 5, "SPLINE": 3}
#: The model space, as a block name.
_MODEL = "*MODEL_SPACE"
#: $INSUNITS codes: (name, millimetres).
_UNITS = {
    1: ("in", 25.4),
    2: ("ft", 304.8),
    4: ("mm", 1.0),
    5: ("cm", 10.0),
    6: ("m", 1000.0),
    9: ("mil", 0.0254),
    10: ("yd", 914.4),
    13: ("um", 1e-3),
    14: ("dm", 100.0),
}


# ---------------------------------------------------------------------------
# the block graph: what each block draws and inserts, counted before expanding


@dataclass
class _Block:
    """What one block (or the model space) holds, before expansion."""

    vertices: int = 0  # of the closed outlines directly in it (a lower bound)
    ignored: Counter = field(default_factory=Counter)
    inserts: list[tuple[str, int, str]] = field(default_factory=list)  # (block, copies, handle)


def _expand_counts(
    blocks: dict[str, _Block], max_vertices: int | None
) -> tuple[dict[str, int], Counter]:
    """Each block's vertices, and the model space's ignored entities, references expanded.

    Raises
    ------
    icropt.errors.ParseError
        A block inserts itself (directly or through others), or references
        nest deeper than :data:`MAX_INSERT_DEPTH`.
    icropt.errors.TooLargeError
        More than ``max_vertices`` vertices.
    """
    memo: dict[str, tuple[int, Counter]] = {}
    path: list[str] = []

    def count(name: str) -> tuple[int, Counter]:
        block = blocks.get(name)
        if block is None:
            return 0, Counter()
        if name in memo:
            return memo[name]
        path.append(name)
        if len(path) > MAX_INSERT_DEPTH + 1:
            raise ParseError(
                f"block references nest more than {MAX_INSERT_DEPTH} deep "
                f"({_chain(path[:3])} > ...)"
            )
        vertices, ignored = block.vertices, Counter(block.ignored)
        for child, copies, handle in block.inserts:
            if child in path:
                loop = path[path.index(child) :] + [child]
                raise ParseError(
                    f"block {excerpt(child, 24)} inserts itself ({_chain(loop)}, INSERT "
                    f"#{handle}): the drawing would repeat forever"
                )
            v, ign = count(child)
            vertices += copies * v
            for k, n in ign.items():
                ignored[k] += copies * n
        path.pop()
        memo[name] = (vertices, ignored)
        return memo[name]

    vertices, ignored = count(_MODEL)
    if max_vertices is not None and vertices > max_vertices:
        copies = sum(c for _, c, _ in blocks[_MODEL].inserts)
        raise TooLargeError(
            f"the DXF has at least {vertices:.4g} vertices once its block references "
            f"({copies} in the model space) are expanded, more than icropt reads "
            f"({max_vertices}); simplify the drawing first"
        )
    return {k: v for k, (v, _) in memo.items()}, ignored


def _chain(names: list[str]) -> str:
    return " > ".join(excerpt(n, 24) for n in names)


# ---------------------------------------------------------------------------
# the census: the file's tags counted before ezdxf loads it

#: One group-code / value pair of an ASCII DXF.
_TAG = re.compile(rb"[ \t]*(-?\d{1,4})[ \t]*\r?\n([^\r\n]*)(?:\r?\n|\Z)")


def _tags(data: bytes) -> Iterator[tuple[int, Any]]:
    """The (code, value) pairs of the file, as far as they read as tags."""
    if data.startswith(b"AutoCAD Binary DXF"):
        from ezdxf.lldxf.tagger import binary_tags_loader

        try:
            for tag in binary_tags_loader(data):
                yield tag.code, tag.value
        except Exception:  # ezdxf's loader on untrusted input: its own load will say why
            return
        return
    pos = 0
    for m in _TAG.finditer(data):
        if m.start() != pos:
            return  # not a tag stream from here on: ezdxf's recovery will judge it
        pos = m.end()
        yield int(m.group(1)), m.group(2)


def _copies(value: float) -> int:
    """A MINSERT's column or row count (1 for a plain INSERT, or a bad value)."""
    return max(int(value), 1) if math.isfinite(value) else 1


def _text(value: Any) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace").strip()
    return str(value).strip()


def _number(value: Any, default: float) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return default


class _Census:
    """Count the file's entities and outline vertices, block by block, from its tags."""

    def __init__(self, data: bytes, max_vertices: int | None) -> None:
        self.max_vertices = max_vertices
        self.blocks: dict[str, _Block] = {_MODEL: _Block()}
        self.entities = 0
        self.section = ""
        self.owner: str | None = None  # the block being defined, or the model space
        self.entity: dict | None = None
        self.polyline: dict | None = None  # the POLYLINE whose VERTEX entities follow
        expect_section = False
        for code, value in _tags(data):
            if code == 0:
                self.finish()
                kind = _text(value).upper()
                if kind == "SECTION":
                    expect_section = True
                elif kind == "ENDSEC":
                    self.section, self.owner = "", None
                elif kind == "BLOCK" and self.section == "BLOCKS":
                    self.owner = ""  # named by the BLOCK entity's code 2
                    self.entity = {"kind": "BLOCK"}
                elif kind == "ENDBLK":
                    self.owner = None
                elif self.section in ("ENTITIES", "BLOCKS") and self.owner is not None:
                    self.start(kind)
                continue
            if expect_section and code == 2:
                self.section = _text(value).upper()
                self.owner = _MODEL if self.section == "ENTITIES" else None
                expect_section = False
                continue
            e = self.entity
            if e is None:
                continue
            if e["kind"] == "BLOCK":
                if code == 2 and "name" not in e:
                    e["name"] = _text(value).upper()
                continue
            if code == 10:
                e["n10"] = e.get("n10", 0) + 1
            elif code in (2, 5) and code not in e:
                e[code] = _text(value)
            elif code in (41, 42, 67, 70, 71) and code not in e:
                e[code] = _number(value, 0.0)
        self.finish()
        _expand_counts(self.blocks, max_vertices)

    def start(self, kind: str) -> None:
        self.entities += 1
        if self.entities > MAX_ENTITIES:
            raise TooLargeError(
                f"the DXF holds more than {MAX_ENTITIES} entities (MAX_ENTITIES), more than "
                "icropt reads; a part's drawing needs far fewer"
            )
        self.entity = {"kind": kind, "owner": self.owner}

    def finish(self) -> None:
        """Count the entity that just ended."""
        e, self.entity = self.entity, None
        if e is None:
            return
        kind = e["kind"]
        if kind == "BLOCK":
            self.owner = e.get("name", "")
            self.blocks.setdefault(self.owner, _Block())
            return
        if kind == "VERTEX" and self.polyline is not None:
            self.polyline["vertices"] += 1
            return
        if kind == "SEQEND":
            if self.polyline is not None:
                self.polyline, p = None, self.polyline
                self.add(p["owner"], p["vertices"] + 1)
            return
        owner = e["owner"]
        if owner == _MODEL and e.get(67) == 1:
            return  # paper space
        flags = int(e.get(70, 0)) if math.isfinite(e.get(70, 0)) else 0
        if kind == "LWPOLYLINE" and flags & 1:
            self.add(owner, e.get("n10", 0) + 1)
        elif kind == "POLYLINE" and flags & 1 and not flags & (16 | 64):
            self.polyline = {"owner": owner, "vertices": 0}
        elif kind == "INSERT" and 2 in e:
            copies = _copies(e.get(70, 1)) * _copies(e.get(71, 1))
            self.blocks.setdefault(owner, _Block()).inserts.append(
                (e[2].upper(), copies, e.get(5, "?"))
            )
        elif kind in ("CIRCLE", "SPLINE") and (kind == "CIRCLE" or flags & 1):
            self.add(owner, _FEWEST[kind])
        elif kind == "ELLIPSE" and math.isclose(
            e.get(42, 2 * math.pi) - e.get(41, 0.0), 2 * math.pi, abs_tol=1e-9
        ):
            self.add(owner, _FEWEST[kind])

    def add(self, owner: str, vertices: int) -> None:
        self.blocks.setdefault(owner, _Block()).vertices += vertices
        model = self.blocks[_MODEL]
        if owner == _MODEL and self.max_vertices is not None and model.vertices > self.max_vertices:
            raise TooLargeError(
                f"the DXF has at least {model.vertices} vertices in its model space, more "
                f"than icropt reads ({self.max_vertices}); simplify the drawing first"
            )


# ---------------------------------------------------------------------------
# entities: checked, and turned into elements in their own coordinates


def _name(e: Any) -> str:
    handle = e.dxf.get("handle")
    return f"{e.dxftype()} #{handle}" if handle else e.dxftype()


def _finite(name: str, what: str, value: Any) -> None:
    """Refuse a NaN, infinite or too large number or point, naming it."""
    v = np.atleast_1d(np.asarray(value, dtype=float))
    shown = f"{v[0]:.6g}" if len(v) == 1 else "(" + ", ".join(f"{x:.6g}" for x in v) + ")"
    if not np.all(np.isfinite(v)):
        raise NonFiniteError(f"{name} has {what} {shown}, not finite")
    if np.abs(v).max(initial=0) > MAX_EXTENT:
        raise GeometryError(
            f"{name} has {what} {shown}, beyond the largest coordinate icropt supports "
            f"({MAX_EXTENT:g})"
        )


def _finite_points(name: str, what: str, points: Any) -> np.ndarray:
    """The points as an array; refuse the first that is NaN, infinite or too large."""
    if not len(points):
        return np.empty((0, 3))
    p = np.asarray(points, dtype=float).reshape(len(points), -1)
    bad = ~np.all(np.isfinite(p) & (np.abs(p) <= MAX_EXTENT), axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        _finite(name, f"{what} {i} at", p[i])
    return p


def _ocs(e: Any) -> np.ndarray:
    """The 4 x 4 map of the entity's object coordinates to world coordinates."""
    from ezdxf.math import OCS

    extrusion = tuple(e.dxf.get("extrusion", (0.0, 0.0, 1.0)))
    _finite(_name(e), "extrusion", extrusion)
    if not any(extrusion):
        raise GeometryError(f"{_name(e)} has extrusion (0, 0, 0): no plane to draw in")
    ocs = OCS(extrusion)
    m = np.eye(4)
    m[:3, :3] = np.column_stack([tuple(ocs.ux), tuple(ocs.uy), tuple(ocs.uz)])
    return m


def _m44(m: Any) -> np.ndarray:
    """ezdxf's Matrix44 (row vectors) as a 4 x 4 array acting on column vectors."""
    return np.array(list(m), dtype=float).reshape(4, 4).T


def _polyline(name: str, points: list, bulges: list, closed: bool) -> list[list]:
    """The subpath of a polyline: its vertices, and an arc for each non-zero bulge."""
    p = _finite_points(name, "vertex", points)
    sub: list = [tuple(p[0])]
    n = len(p)
    for i in range(n if closed else n - 1):
        a, b = p[i], p[(i + 1) % n]
        bulge = float(bulges[i])
        if not math.isfinite(bulge):
            raise NonFiniteError(f"{name} vertex {i} has bulge {bulge:g}, not finite")
        chord = b[:2] - a[:2]
        c = math.hypot(*chord)
        if bulge != 0 and c > 0:
            # radius c (1 + b^2) / (4 |b|), written so that a huge bulge does not overflow
            radius = c / 4 * (abs(bulge) + 1 / abs(bulge))
            if not radius <= MAX_EXTENT:
                raise GeometryError(
                    f"{name} vertex {i} has bulge {bulge:.6g}: an arc of radius {radius:.3g}, "
                    f"beyond the largest coordinate icropt supports ({MAX_EXTENT:g})"
                )
            theta = 4 * math.atan(bulge)
            offset = (1 - bulge * bulge) / (4 * bulge) if abs(bulge) < 1e150 else -bulge / 4
            perp = np.array([-chord[1], chord[0]])
            centre = np.array([*(0.5 * (a[:2] + b[:2]) + offset * perp), a[2]])
            u = a - centre
            u[2] = 0.0
            w = np.array([-u[1], u[0], 0.0])
            sub.append(arc(centre, u, w, a, theta))
        sub.append(tuple(b))
    return [sub]


def _element(e: Any) -> tuple[np.ndarray, list[list]] | None:
    """An outline entity's map to its owner's coordinates and its subpaths, or None if open."""
    kind = e.dxftype()
    name = _name(e)
    if kind == "LWPOLYLINE":
        pts = [tuple(v) for v in e.get_points("xyb")]
        if len(pts) < 2:
            return None
        xy = [(x, y) for x, y, _ in pts]
        elevation = float(e.dxf.get("elevation", 0.0))
        _finite(name, "elevation", elevation)
        closed = bool(e.closed) or (len(xy) > 2 and xy[0] == xy[-1])
        if not closed:
            return None
        points = [(x, y, elevation) for x, y in xy]
        return _ocs(e), _polyline(name, points, [b for *_, b in pts], closed)
    if kind == "POLYLINE":
        if e.is_poly_face_mesh or e.is_polygon_mesh:
            return None
        verts = list(e.vertices)
        if len(verts) < 2:
            return None
        points = [tuple(v.dxf.location) for v in verts]
        closed = bool(e.is_closed) or (len(points) > 2 and points[0] == points[-1])
        if not closed:
            return None
        if e.is_3d_polyline:
            return np.eye(4), _polyline(name, points, [0.0] * len(points), closed)
        bulges = [float(v.dxf.get("bulge", 0.0)) for v in verts]
        z = float(e.dxf.get("elevation", (0, 0, 0))[2])
        points = [(x, y, z) for x, y, _ in points]
        return _ocs(e), _polyline(name, points, bulges, closed)
    if kind == "CIRCLE":
        centre = np.array(tuple(e.dxf.center), dtype=float)
        r = float(e.dxf.radius)
        _finite(name, "centre", centre)
        _finite(name, "radius", r)
        if not r > 0:
            raise GeometryError(f"{name} has radius {r:.6g}: a circle needs a radius > 0")
        u, w = np.array([r, 0.0, 0.0]), np.array([0.0, r, 0.0])
        return _ocs(e), [
            [tuple(centre + u), arc(centre, u, w, centre + u, 2 * math.pi), tuple(centre + u)]
        ]
    if kind == "ELLIPSE":
        start, end = (
            float(e.dxf.get("start_param", 0.0)),
            float(e.dxf.get("end_param", 2 * math.pi)),
        )
        if not math.isclose(abs(end - start), 2 * math.pi, abs_tol=1e-9):
            return None
        centre = np.array(tuple(e.dxf.center), dtype=float)
        u = np.array(tuple(e.dxf.major_axis), dtype=float)
        _finite(name, "centre", centre)
        _finite(name, "major axis", u)
        _finite(name, "ratio", float(e.dxf.get("ratio", 1.0)))
        w = np.array(tuple(e.minor_axis), dtype=float)
        if not (u @ u > 0 and w @ w > 0):
            raise GeometryError(f"{name} has a zero axis: an ellipse needs both axes > 0")
        p0 = centre + u * math.cos(start) + w * math.sin(start)
        return np.eye(4), [[tuple(p0), Curve("arc", (centre, u, w, start, 2 * math.pi)), tuple(p0)]]
    if kind == "SPLINE":
        from ezdxf import path as ezpath

        _finite_points(name, "control point", [tuple(v) for v in e.control_points])
        _finite_points(name, "fit point", [tuple(v) for v in e.fit_points])
        p = ezpath.make_path(e)
        if len(p) == 0 or not p.is_closed:
            return None
        return np.eye(4), [_path_pieces(p)]
    return None


def _path_pieces(p: Any) -> list:
    """An ezdxf path (lines and Bézier curves) as end points and curves."""
    from ezdxf.path import Command

    sub: list = [tuple(p.start)]
    prev = np.array(tuple(p.start), dtype=float)
    for cmd in p.commands():
        end = np.array(tuple(cmd.end), dtype=float)
        if cmd.type == Command.CURVE3_TO:
            sub.append(Curve("bezier", (np.array([prev, tuple(cmd.ctrl), end], dtype=float),)))
        elif cmd.type == Command.CURVE4_TO:
            ctrl = [prev, tuple(cmd.ctrl1), tuple(cmd.ctrl2), end]
            sub.append(Curve("bezier", (np.array(ctrl, dtype=float),)))
        sub.append(tuple(end))
        prev = end
    return sub


def _insert_maps(e: Any, name: str) -> list[np.ndarray]:
    """The 4 x 4 maps of a block reference (one per copy of a MINSERT), its values checked."""
    name = f"{name} (block {excerpt(e.dxf.name, 24)})"
    for attr in ("xscale", "yscale", "zscale", "rotation"):
        value = float(e.dxf.get(attr, 0.0 if attr == "rotation" else 1.0))
        _finite(name, attr, value)
        if attr in ("xscale", "yscale") and value == 0:
            raise GeometryError(f"{name} has {attr} 0: the block would have no area")
    _finite(name, "insertion point", tuple(e.dxf.get("insert", (0.0, 0.0, 0.0))))
    copies = e.multi_insert() if e.mcount > 1 else [e]
    maps = []
    for copy in copies:
        m = _m44(copy.matrix44())
        if not np.all(np.isfinite(m)):
            raise NonFiniteError(f"{name}: its transform overflows")
        maps.append(m)
    return maps


class _Drawing:
    """The loaded drawing: each block's outlines once, and the model space expanded."""

    def __init__(self, doc: Any) -> None:
        self.doc = doc
        self.local: dict[str, list[tuple[str, str, np.ndarray, list]]] = {}
        self.graph: dict[str, _Block] = {}
        self.inserts: dict[str, list[Any]] = {}
        self.read_block(_MODEL, doc.modelspace())
        for block in doc.blocks:
            key = block.name.upper()
            if key not in self.graph:
                self.read_block(key, block)

    def read_block(self, key: str, layout: Any) -> None:
        node, local, inserts = _Block(), [], []
        for e in layout:
            kind = e.dxftype()
            if kind == "INSERT":
                node.inserts.append(
                    (e.dxf.name.upper(), max(e.mcount, 1), e.dxf.get("handle", "?"))
                )
                inserts.append(e)
                continue
            if kind not in _OUTLINES:
                node.ignored[kind] += 1
                continue
            try:
                got = _element(e)
            except ICRError:
                raise
            except Exception as err:  # ezdxf on untrusted input: any failure is the file's
                raise ParseError(
                    f"{_name(e)} does not read ({type(err).__name__}: {excerpt(str(err), 40)})"
                ) from None
            if got is None:
                node.ignored[f"open {kind}"] += 1
                continue
            m, subpaths = got
            node.vertices += sum(1 + sum(not isinstance(i, Curve) for i in s) for s in subpaths)
            local.append((_name(e), kind, m, subpaths))
        self.graph[key], self.local[key], self.inserts[key] = node, local, inserts

    def elements(self, counts: dict[str, int]) -> list[Element]:
        """Every outline of the model space, block references expanded.

        ``counts`` are the blocks' expanded vertex counts: a block that draws
        nothing is not expanded, so the work is bounded by the vertices drawn.
        """
        out: list[Element] = []
        stack: list[tuple[str, np.ndarray, str]] = [(_MODEL, np.eye(4), "")]
        while stack:
            key, m, via = stack.pop()
            for name, kind, local_map, subpaths in self.local.get(key, []):
                full = m @ local_map
                label = f"{name} ({via})" if via else name
                out.append(Element(label, kind, full[:2], subpaths))
            for e in self.inserts.get(key, []):
                child = e.dxf.name.upper()
                if not counts.get(child):
                    continue
                name = _name(e)
                inner = (f"{via} > " if via else "") + f"block {excerpt(e.dxf.name, 24)} by {name}"
                for copy in _insert_maps(e, name):
                    full = m @ copy
                    if _singular_xy(full):
                        raise GeometryError(
                            f"{name} (block {excerpt(e.dxf.name, 24)}) maps the block onto a line "
                            "in the x-y plane (a zero scale or an extrusion in the plane)"
                        )
                    stack.append((child, full, inner))
        return out


def _singular_xy(m: np.ndarray) -> bool:
    sigma = np.linalg.svd(m[:2, :2], compute_uv=False)
    return not sigma[1] > 1e-14 * sigma[0]


def _unit(doc: Any) -> tuple[str, float | None]:
    code = doc.header.get("$INSUNITS", 0)
    if code in _UNITS:
        return _UNITS[code]
    if code:
        from ezdxf import units

        try:
            return units.unit_name(code).lower(), float(units.conversion_factor(code, 4))
        except (ValueError, KeyError, TypeError):
            pass
    return "drawing unit", None


def read_dxf(
    data: bytes,
    *,
    flatten_tolerance: float | None = None,
    max_vertices: int | None = MAX_VERTICES,
) -> Raw:
    """Read a DXF file's bytes into outlines (see the module's description).

    Parameters
    ----------
    data : bytes
        The DXF document (ASCII or binary DXF).
    flatten_tolerance : float, optional
        Largest distance between a curve and its chords, in drawing units
        (default :data:`DEFAULT_FLATTEN_RTOL` times the outlines' diagonal; at
        least :data:`MIN_FLATTEN_RTOL` times it).
    max_vertices : int or None, optional
        Refuse a drawing of more vertices than this, counted on the file's
        tags with every block reference expanded, before ezdxf loads it, and
        again as the curves are flattened (default
        :data:`~icropt.readers.validate.MAX_VERTICES`); None for no limit.

    Returns
    -------
    Raw
        The rings, nested even-odd, and a note naming the entities read, the
        unit and the tolerance used; ``details["unit"]`` is the unit's name
        (``"mm"``, ``"in"``, ... or ``"drawing unit"`` when ``$INSUNITS`` is
        not set) and ``details["unit_mm"]`` one unit in millimetres (or None).

    Raises
    ------
    icropt.errors.ParseError
        Not DXF (or ezdxf not installed); a block that inserts itself, or
        references nested deeper than :data:`MAX_INSERT_DEPTH`.
    icropt.errors.NonFiniteError
        A NaN or infinite coordinate, scale, bulge or radius (naming the
        entity by handle and the value).
    icropt.errors.GeometryError
        A block reference of scale 0, a radius or bulge whose arc reaches
        beyond :data:`~icropt.tolerances.MAX_EXTENT`.
    icropt.errors.TooLargeError
        More than :data:`MAX_ENTITIES` entities or ``max_vertices`` vertices.
    icropt.errors.ParameterError
        ``flatten_tolerance`` out of range, or so small that the curves would
        need more than ``max_vertices`` vertices.
    icropt.errors.NotPolygonalError
        No closed outline.
    icropt.errors.SelfIntersectionError
        Outlines cross themselves or each other (naming the entities by handle).

    Notes
    -----
    The census of the tags takes about a microsecond a tag, so an oversized
    or exploding drawing is refused before ezdxf's load (about ten times
    slower) starts; block counts are memoised, so a reference is counted in
    O(1) however often its block is inserted.
    """
    if flatten_tolerance is not None:
        flatten_tolerance = positive("flatten_tolerance", flatten_tolerance)
    try:
        import ezdxf
        from ezdxf import recover
    except ImportError:
        raise missing_extra("DXF", "ezdxf") from None
    _Census(data, max_vertices)
    try:
        doc, auditor = recover.read(io.BytesIO(data))
    except (ezdxf.DXFError, ValueError, TypeError, UnicodeDecodeError, EOFError) as e:
        raise ParseError(
            f"not a DXF file ezdxf can read ({type(e).__name__}: {excerpt(str(e), 60)})"
        ) from None
    if auditor.has_errors:
        message = one_line(str(auditor.errors[0].message), 120)
        raise ParseError(f"not a valid DXF file (ezdxf's audit: {message})")
    drawing = _Drawing(doc)
    counts, ignored = _expand_counts(drawing.graph, max_vertices)
    elements = drawing.elements(counts)
    unit, unit_mm = _unit(doc)
    units = unit + "s" if unit == "drawing unit" else unit
    if not elements:
        what = ", ".join(f"{v} {k}" for k, v in sorted(ignored.items())) or "no entities"
        raise NotPolygonalError(f"the DXF has no closed outline ({what})")
    given = flatten_tolerance is not None
    tol = tolerance(flatten_tolerance, bounds(elements), DEFAULT_FLATTEN_RTOL, units)
    rings, names, empty = flatten(
        elements, tol, max_vertices=max_vertices, given=given, what="DXF", units=units
    )
    if not rings:
        raise NotPolygonalError("the DXF has no closed outline with an area")
    geom = nest(rings, names)
    parts, multi = from_shapely(geom)
    n_holes = sum(len(r) - 1 for r in parts)
    read = dict(Counter(e.tag for e in elements) - Counter(empty))
    for kind, k in Counter(empty).items():
        ignored[f"{kind} without area"] += k
    what = ", ".join(f"{v} {k}" for k, v in sorted(read.items()))
    skipped = ", ".join(f"{v} {k}" for k, v in sorted(ignored.items()))
    shown = unit if unit_mm is not None else "drawing units ($INSUNITS not set)"
    note = (
        f"dxf: {len(rings)} outline{'s' if len(rings) != 1 else ''} ({what}); "
        f"coordinates in {shown}; curves flattened to within {tol:.3g} {units}; "
        f"{plural(len(parts), 'part')}, {plural(n_holes, 'hole')}"
        + (f"; ignored: {skipped}" if skipped else "")
    )
    details = {
        "n_outlines": len(rings),
        "entities": read,
        "ignored": dict(ignored),
        "flatten_tolerance": tol,
        "unit": unit,
        "unit_mm": unit_mm,
        "n_parts": len(parts),
        "n_holes": n_holes,
    }
    return Raw(parts, multi, note, details)


# ---------------------------------------------------------------------------
# registration (see icropt.readers.registry)


def _sniff(head: bytes) -> bool:
    start = head.lstrip()[:256].lower()
    return start.startswith(b"0") and b"section" in start[:32]


FORMAT = register(
    Format(
        name="dxf",
        title="DXF",
        extensions=(".dxf",),
        options=("flatten_tolerance",),
        read=lambda data, ext, *, max_vertices=None, **options: read_dxf(
            data, max_vertices=max_vertices, **options
        ),
        sniff=_sniff,
        needs="pip install 'icropt[io]' (ezdxf)",
    )
)
