"""SVG drawings to outlines (needs the optional extra ``io``: svgelements).

Every ``<path>``, ``<polygon>``, ``<polyline>``, ``<rect>`` (rounded corners
too), ``<circle>`` and ``<ellipse>`` counts, filled or only stroked; lines,
text and images are ignored. Each subpath is one closed outline (SVG fills
an open subpath as if closed). Transforms are applied. Curves (Bézier
segments, arcs, circles, ellipses, rounded corners) are flattened into chords
that stay within ``flatten_tolerance`` of the curve; straight segments keep
their end points exactly.

The frame: coordinates are in the root's user units (the ``viewBox`` units;
px when there is no ``viewBox``) with the y axis flipped, ``(x, y) =
(x_svg, -y_svg)``, so that the outline is in a right-handed, y-up frame with
the drawing's origin kept (a drawing in the ``viewBox`` ``0 0 W H`` lies in
``[0, W] x [-H, 0]``).

Outlines are nested even-odd (:mod:`icropt.readers.nesting`): one inside
another is a hole; the ``fill-rule`` is not consulted.
"""

from __future__ import annotations

import io
import math
from typing import Any

import numpy as np

from ..errors import NotPolygonalError, ParameterError, ParseError
from ._raw import Raw
from ._util import excerpt, missing_extra, plural, positive
from .nesting import nest
from .registry import Format, register
from .validate import from_shapely

__all__ = ["DEFAULT_FLATTEN_RTOL", "read_svg"]

DEFAULT_FLATTEN_RTOL = 1e-3
"""Default ``flatten_tolerance``, as a fraction of the diagonal of the drawing's
bounding box (its shapes' control points)."""


def _segments_points(segments: list, tol: float) -> np.ndarray:
    """Flatten one subpath's segments into points within ``tol`` of the curves."""
    import svgelements as se

    pts: list[np.ndarray] = []
    for s in segments:
        if isinstance(s, se.Move):
            pts.append(np.array([[s.end.x, s.end.y]]))
            continue
        end = np.array([[s.end.x, s.end.y]])
        n = 1
        if isinstance(s, (se.CubicBezier, se.QuadraticBezier)):
            c = np.array([[p.x, p.y] for p in (s.start, *_controls(s), s.end)])
            second = c[2:] - 2 * c[1:-1] + c[:-2]  # bounds the second derivative
            bound = (len(c) - 1) * (len(c) - 2) * float(np.max(np.hypot(*second.T)))
            n = max(1, math.ceil(math.sqrt(bound / (8 * tol))))
        elif isinstance(s, se.Arc):
            r = max(float(s.rx or 0), float(s.ry or 0))
            sweep = abs(float(s.sweep or 0))
            if r > 0 and sweep > 0:
                n = max(math.ceil(sweep / min(math.sqrt(8 * tol / r), math.pi / 2)), 1)
        if n > 1:
            t = np.arange(1, n) / n
            pts.append(np.asarray(s.npoint(t), dtype=float).reshape(-1, 2))
        pts.append(end)
    return np.concatenate(pts) if pts else np.empty((0, 2))


def _controls(s: Any) -> tuple:
    if hasattr(s, "control2"):
        return (s.control1, s.control2)
    return (s.control,)


def read_svg(data: bytes, *, flatten_tolerance: float | None = None) -> Raw:
    """Read an SVG file's bytes into outlines (see the module's description).

    Parameters
    ----------
    data : bytes
        The SVG document.
    flatten_tolerance : float, optional
        Largest distance between a curve and its chords, in user units
        (default :data:`DEFAULT_FLATTEN_RTOL` times the drawing's diagonal).

    Returns
    -------
    Raw
        The rings, nested even-odd, and a note naming the shapes read and the
        tolerance used.

    Raises
    ------
    icropt.errors.ParseError
        Not SVG (or svgelements not installed).
    icropt.errors.NotPolygonalError
        No shape with an area.
    icropt.errors.SelfIntersectionError
        Outlines cross themselves or each other (naming the elements).

    Notes
    -----
    A cubic segment with control points ``P0..P3`` gets ``n = ceil(sqrt(M / (8 tol)))``
    chords, where ``M = 6 max |P_i - 2 P_i+1 + P_i+2|`` bounds its second
    derivative (quadratics alike); an arc of radius ``r`` gets chords of
    (parametric) angle at most ``sqrt(8 tol / r)``, ``r`` its larger radius;
    both bounds follow from a chord's distance to a curve being at most
    ``h^2 / 8`` times the curve's largest second derivative over a step ``h``.
    """
    if flatten_tolerance is not None:
        flatten_tolerance = positive("flatten_tolerance", flatten_tolerance)
    try:
        import svgelements as se
    except ImportError:
        raise missing_extra("SVG", "svgelements") from None
    try:
        doc = se.SVG.parse(io.BytesIO(data), reify=True)
        shapes = [
            e
            for e in doc.elements()
            if isinstance(e, (se.Path, se.Rect, se.Circle, se.Ellipse, se.Polygon, se.Polyline))
        ]
        paths = [(e, se.Path(e)) for e in shapes]
        root = se.Matrix(doc.viewbox_transform) if doc.viewbox_transform else se.Matrix()
    except Exception as e:  # a third-party parser on untrusted input: any failure is the file's
        raise ParseError(
            f"not an SVG file svgelements can read ({type(e).__name__}: {excerpt(str(e), 60)})"
        ) from None
    m = np.array([[root.a, root.c, root.e], [root.b, root.d, root.f]], dtype=float)
    lin = m[:, :2]
    det = float(np.linalg.det(lin))
    if not math.isfinite(det) or det == 0:
        raise ParseError("the SVG's viewBox transform is singular")
    sigma_min = float(np.linalg.svd(lin, compute_uv=False).min())
    boxes = [p.bbox() for _, p in paths if len(p)]
    boxes = [b for b in boxes if b is not None]
    if not boxes:
        raise NotPolygonalError("the SVG has no path, polygon, rect, circle or ellipse")
    b = np.array(boxes, dtype=float)
    diagonal = math.hypot(b[:, 2].max() - b[:, 0].min(), b[:, 3].max() - b[:, 1].min()) / sigma_min
    if flatten_tolerance is None:
        flatten_tolerance = DEFAULT_FLATTEN_RTOL * diagonal
    if not flatten_tolerance > 0:
        raise ParameterError("flatten_tolerance: the drawing has no extent; give a tolerance")
    tol = flatten_tolerance * sigma_min  # in the viewport's units, where the curves are
    inv = np.linalg.inv(lin)
    rings, names = [], []
    kinds: dict[str, int] = {}
    for element, path in paths:
        tag = type(element).__name__.lower()
        kinds[tag] = kinds.get(tag, 0) + 1
        ident = element.id
        name = f"<{tag} id={excerpt(ident, 24)}>" if ident else f"<{tag}> number {kinds[tag]}"
        for k, sub in enumerate(path.as_subpaths()):
            pts = _segments_points(list(sub), tol)
            if len(pts) < 3:
                continue
            user = (pts - m[:, 2]) @ inv.T
            rings.append(np.column_stack([user[:, 0], -user[:, 1]]))
            names.append(f"{name} subpath {k}" if path.count_subpaths() > 1 else name)
    if not rings:
        raise NotPolygonalError("the SVG has no closed outline with an area")
    geom = nest(rings, names)
    parts, multi = from_shapely(geom)
    n_holes = sum(len(r) - 1 for r in parts)
    what = ", ".join(f"{v} {k}" for k, v in sorted(kinds.items()))
    note = (
        f"svg: {len(rings)} outline{'s' if len(rings) != 1 else ''} from {what}; "
        f"curves flattened to within {flatten_tolerance:.3g} user units; "
        f"{plural(len(parts), 'part')}, {plural(n_holes, 'hole')}"
    )
    details = {
        "n_outlines": len(rings),
        "elements": dict(kinds),
        "flatten_tolerance": flatten_tolerance,
        "n_parts": len(parts),
        "n_holes": n_holes,
    }
    return Raw(parts, multi, note, details)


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
        read=lambda data, ext, *, max_vertices=None, **options: read_svg(data, **options),
        sniff=_sniff,
        needs="pip install 'icropt[io]' (svgelements)",
    )
)
