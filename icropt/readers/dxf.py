"""DXF drawings to outlines (needs the optional extra ``io``: ezdxf).

Closed ``LWPOLYLINE`` and ``POLYLINE`` entities (bulges are arcs), ``CIRCLE``,
full ``ELLIPSE`` and closed ``SPLINE`` entities of the model space are
outlines, also inside block references (``INSERT``, expanded recursively);
other entities (lines, open polylines, text, dimensions, hatches) are ignored
and counted in the note. Curves are flattened by ezdxf to chords within
``flatten_tolerance`` drawing units of the curve; straight segments keep their
vertices exactly. Coordinates are the drawing's x and y (world coordinates,
z dropped), in its own units.

Outlines are nested even-odd (:mod:`icropt.readers.nesting`): one inside
another is a hole.
"""

from __future__ import annotations

import io

import numpy as np

from ..errors import NotPolygonalError, ParameterError, ParseError
from ._raw import Raw
from ._util import excerpt, missing_extra, plural, positive
from .nesting import nest
from .registry import Format, register
from .validate import from_shapely

__all__ = ["DEFAULT_FLATTEN_RTOL", "read_dxf"]

DEFAULT_FLATTEN_RTOL = 1e-3
"""Default ``flatten_tolerance``, as a fraction of the diagonal of the
bounding box of the outlines' control points."""

#: Entity types that can be closed outlines.
_OUTLINES = ("LWPOLYLINE", "POLYLINE", "CIRCLE", "ELLIPSE", "SPLINE")


def read_dxf(data: bytes, *, flatten_tolerance: float | None = None) -> Raw:
    """Read a DXF file's bytes into outlines (see the module's description).

    Parameters
    ----------
    data : bytes
        The DXF document (ASCII or binary DXF).
    flatten_tolerance : float, optional
        Largest distance between a curve and its chords, in drawing units
        (default :data:`DEFAULT_FLATTEN_RTOL` times the outlines' diagonal).

    Returns
    -------
    Raw
        The rings, nested even-odd, and a note naming the entities read and
        the tolerance used.

    Raises
    ------
    icropt.errors.ParseError
        Not DXF (or ezdxf not installed).
    icropt.errors.NotPolygonalError
        No closed outline.
    icropt.errors.SelfIntersectionError
        Outlines cross themselves or each other (naming the entities by handle).
    """
    if flatten_tolerance is not None:
        flatten_tolerance = positive("flatten_tolerance", flatten_tolerance)
    try:
        import ezdxf
        from ezdxf import path as ezpath
        from ezdxf import recover
        from ezdxf.disassemble import recursive_decompose
    except ImportError:
        raise missing_extra("DXF", "ezdxf") from None
    try:
        doc, auditor = recover.read(io.BytesIO(data))
        entities = list(recursive_decompose(doc.modelspace()))
    except (ezdxf.DXFError, ValueError, TypeError, UnicodeDecodeError, EOFError) as e:
        raise ParseError(
            f"not a DXF file ezdxf can read ({type(e).__name__}: {excerpt(str(e), 60)})"
        ) from None
    if auditor.has_errors:
        raise ParseError(f"not a valid DXF file: {excerpt(str(auditor.errors[0].message), 60)}")
    paths, names = [], []
    ignored: dict[str, int] = {}
    read: dict[str, int] = {}
    for e in entities:
        kind = e.dxftype()
        if kind not in _OUTLINES:
            ignored[kind] = ignored.get(kind, 0) + 1
            continue
        try:
            p = ezpath.make_path(e)
        except (TypeError, ValueError, ZeroDivisionError):
            ignored[kind] = ignored.get(kind, 0) + 1
            continue
        if len(p) == 0 or not p.is_closed:
            ignored[f"open {kind}"] = ignored.get(f"open {kind}", 0) + 1
            continue
        read[kind] = read.get(kind, 0) + 1
        paths.append(p)
        names.append(f"{kind} #{e.dxf.handle}" if e.dxf.hasattr("handle") else kind)
    if not paths:
        what = ", ".join(f"{v} {k}" for k, v in sorted(ignored.items())) or "no entities"
        raise NotPolygonalError(f"the DXF has no closed outline ({what})")
    if flatten_tolerance is None:
        box = ezpath.bbox(paths)
        diagonal = float(np.hypot(box.size.x, box.size.y))
        if not diagonal > 0:
            raise ParameterError("flatten_tolerance: the drawing has no extent; give a tolerance")
        flatten_tolerance = DEFAULT_FLATTEN_RTOL * diagonal
    rings = []
    for p in paths:
        pts = np.array([(v.x, v.y) for v in p.flattening(flatten_tolerance)], dtype=float)
        rings.append(pts)
    geom = nest(rings, names)
    parts, multi = from_shapely(geom)
    n_holes = sum(len(r) - 1 for r in parts)
    what = ", ".join(f"{v} {k}" for k, v in sorted(read.items()))
    skipped = ", ".join(f"{v} {k}" for k, v in sorted(ignored.items()))
    note = (
        f"dxf: {len(rings)} outline{'s' if len(rings) != 1 else ''} ({what}); "
        f"curves flattened to within {flatten_tolerance:.3g} drawing units; "
        f"{plural(len(parts), 'part')}, {plural(n_holes, 'hole')}"
        + (f"; ignored: {skipped}" if skipped else "")
    )
    details = {
        "n_outlines": len(rings),
        "entities": dict(read),
        "ignored": dict(ignored),
        "flatten_tolerance": flatten_tolerance,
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
        read=lambda data, ext, *, max_vertices=None, **options: read_dxf(data, **options),
        sniff=_sniff,
        needs="pip install 'icropt[io]' (ezdxf)",
    )
)
