"""Rich reprs of the results for Jupyter: a small SVG picture and an HTML table.

``ICR._repr_svg_`` and ``ThreeFingerICR._repr_svg_`` draw the object (grey),
each finger's region (a thick line in its colour, with the region's numbers
in a tooltip) and the value; ``_repr_html_`` shows the same picture beside a
table of the value, the kind, the regions and the certificate. Both are
written by hand (no matplotlib): a notebook cell shows a result at once.

A picture draws at most :data:`MAX_REPR_VERTICES` vertices: beyond that the
outline (and a long region's path) is drawn with every k-th vertex, and the
picture says so. Coordinates are written in the picture's own pixels, to
:data:`PIXEL_DECIMALS` decimals, so a picture's size does not depend on the
object's coordinates.
"""

from __future__ import annotations

import html
import math
from typing import Any

import numpy as np

from ._text import edge_ranges, fmt_angle, fmt_g, fmt_xy, ring_label, zero_of
from .tolerances import INSET_SHOWN

__all__ = ["MAX_REPR_VERTICES", "svg", "html_table"]

#: Most vertices a result's picture draws (object and regions together).
MAX_REPR_VERTICES = 200_000
#: Largest side of the picture's drawing area, in pixels.
REPR_SIZE = 280.0
#: Margin around the object, in pixels (room for the regions' thick lines).
REPR_MARGIN = 8.0
#: Height of a text line under the drawing, in pixels.
REPR_LINE = 15.0
#: Decimals of the picture's pixel coordinates.
PIXEL_DECIMALS = 2
#: Colours of fingers 1, 2 and 3 (those of :data:`icropt.plotting.FINGER_COLOURS`, then green).
REPR_COLOURS = ("#d62728", "#1f77b4", "#2ca02c")
OBJECT_FILL, OBJECT_STROKE = "#d9d9d9", "#303030"


def _rings_of(geometry: Any) -> list[np.ndarray]:
    """Every ring's coordinates (closed), shapely order."""
    if geometry is None:
        return []
    polys = list(getattr(geometry, "geoms", [geometry]))
    out = []
    for p in polys:
        out.append(np.asarray(p.exterior.coords, dtype=float)[:, :2])
        out.extend(np.asarray(h.coords, dtype=float)[:, :2] for h in p.interiors)
    return out


def _thinned(a: np.ndarray, step: int) -> np.ndarray:
    """Every ``step``-th row of ``a``, its last row kept."""
    if step <= 1 or len(a) <= 2:
        return a
    idx = np.arange(0, len(a), step)
    if idx[-1] != len(a) - 1:
        idx = np.append(idx, len(a) - 1)
    return a[idx]


class _Frame:
    """Object coordinates -> picture pixels (y up becomes y down), uniform scale."""

    def __init__(self, bounds: tuple[float, float, float, float]) -> None:
        x0, y0, x1, y1 = (float(b) for b in bounds)
        w, h = max(x1 - x0, 0.0), max(y1 - y0, 0.0)
        side = max(w, h)
        self.scale = REPR_SIZE / side if side > 0 and math.isfinite(side) else 1.0
        self.x0, self.y1 = x0, y1
        self.width = w * self.scale + 2 * REPR_MARGIN
        self.height = h * self.scale + 2 * REPR_MARGIN

    def pixels(self, pts: np.ndarray) -> str:
        """``"x,y x,y ..."`` of the points in pixels."""
        px = REPR_MARGIN + (pts[:, 0] - self.x0) * self.scale
        py = REPR_MARGIN + (self.y1 - pts[:, 1]) * self.scale
        d = PIXEL_DECIMALS
        return " ".join(
            f"{x:.{d}f},{y:.{d}f}" for x, y in zip(px.tolist(), py.tolist(), strict=True)
        )


def _value_line(res: Any) -> str:
    if not res.found:
        return "no force-closure grasp (value 0)"
    if hasattr(res, "lower"):
        return f"cube {res.lower:.6g} (upper bound {res.upper:.6g}, gap {100 * res.rel_gap:.3g} %)"
    what = "a * b" if res.criterion == "area" else "min(a, b)"
    kind = f", {res.kind}" if res.kind else ""
    return f"{res.criterion} {res.value:.6g} ({what}{kind})"


def _region_title(res: Any, k: int, reg: Any) -> str:
    zero = zero_of(res)
    pts = reg.points
    return (
        f"finger {k + 1}: ring {reg.ring}, start {fmt_g(reg.start, zero=zero)}, length "
        f"{reg.length:.7g}, from {fmt_xy(pts[0], zero)} to {fmt_xy(pts[-1], zero)}"
    )


def svg(res: Any) -> str:
    """A small SVG picture of ``res``: the object, each finger's region and the value.

    Parameters
    ----------
    res : ICR or ThreeFingerICR

    Returns
    -------
    str
        An ``<svg>`` element. The object is one ``<path class="object">``
        (even-odd filled, holes open); finger k's region a ``<polyline
        class="region finger-k">`` with a ``<title>`` giving its ring, start,
        length and end points; then a text line with the value, and one
        saying how the outline was thinned when it had more than
        :data:`MAX_REPR_VERTICES` vertices.
    """
    rings = _rings_of(res.geometry)
    regions = list(res.regions or ())
    n_object = sum(len(r) for r in rings)
    n_regions = sum(len(r.points) for r in regions)
    total = n_object + n_regions
    step = max(1, math.ceil(total / MAX_REPR_VERTICES))
    if rings:
        allpts = np.concatenate(rings)
        bounds = (*allpts.min(axis=0), *allpts.max(axis=0))
    elif regions:
        allpts = np.concatenate([r.points for r in regions])
        bounds = (*allpts.min(axis=0), *allpts.max(axis=0))
    else:
        bounds = (0.0, 0.0, 1.0, 1.0)
    frame = _Frame(bounds)
    notes = [_value_line(res)]
    if step > 1:
        notes.append(f"simplified: 1 vertex in {step} drawn ({total:,} vertices)")
    width = max(frame.width, 200.0)
    height = frame.height + REPR_LINE * len(notes) + 4
    dx = 0.5 * (width - frame.width)
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="icropt-result" width="{width:.0f}" '
        f'height="{height:.0f}" viewBox="0 0 {width:.2f} {height:.2f}">',
        f'<g transform="translate({dx:.2f} 0)">',
    ]
    if rings:
        d = " ".join(f"M {frame.pixels(_thinned(r, step))} Z" for r in rings)
        parts.append(
            f'<path class="object" d="{d}" fill="{OBJECT_FILL}" fill-rule="evenodd" '
            f'stroke="{OBJECT_STROKE}" stroke-width="1" stroke-linejoin="round"/>'
        )
    for k, reg in enumerate(regions):
        colour = REPR_COLOURS[k % len(REPR_COLOURS)]
        points = frame.pixels(_thinned(reg.points, step))
        parts.append(
            f'<polyline class="region finger-{k + 1}" points="{points}" '
            f'fill="none" stroke="{colour}" stroke-width="5" stroke-linecap="butt" '
            f'stroke-linejoin="round" stroke-opacity="0.9">'
            f"<title>{html.escape(_region_title(res, k, reg))}</title></polyline>"
        )
    parts.append("</g>")
    for i, line in enumerate(notes):
        y = frame.height + REPR_LINE * (i + 1)
        parts.append(
            f'<text class="{"value" if i == 0 else "note"}" x="{width / 2:.2f}" y="{y:.2f}" '
            f'text-anchor="middle" font-family="sans-serif" font-size="12">'
            f"{html.escape(line)}</text>"
        )
    parts.append("</svg>")
    return "".join(parts)


def _certificate_cell(res: Any) -> str:
    cert = res.certificate
    if cert is None:
        return "not computed (certify=False)" if res.found else "none (no grasp)"
    if hasattr(cert, "n_leaves"):
        n = cert.n_leaves
        return (
            f"box of {n} certified {'leaf' if n == 1 else 'leaves'} on rings "
            f"{', '.join(str(r) for r in cert.rings)}"
        )
    progs = [
        f"{name} {float(v):.10g} (gap {float(cert.gaps.get(name, math.nan)):.2g}, "
        f"{cert.status.get(name, '?')})"
        for name, v in cert.values.items()
        if name != "combinatorial"
    ]
    comb = float(cert.values.get("combinatorial", res.value))
    inset = "" if res.value >= comb * (1 - INSET_SHOWN) else " before the inset"
    return f"combinatorial {comb:.10g}{inset}; {'; '.join(progs)}; solver {cert.solver}"


def _rows(res: Any) -> list[tuple[str, str]]:
    zero = zero_of(res)
    three = hasattr(res, "lower")
    if three:
        value = (
            f"{res.lower:.10g} (certified lower bound); upper bound {res.upper:.10g}, "
            f"gap {100 * res.rel_gap:.3g} %, {res.status}"
        )
    elif res.found:
        what = "a * b" if res.criterion == "area" else "min(a, b)"
        value = f"{res.value:.10g} ({what})"
    else:
        value = "0 (no force-closure grasp exists)"
    rows = [("value", value)]
    problem = (
        f"{res.criterion}, half-angle {fmt_angle(res.half_angle_deg)} deg (mu {fmt_g(res.mu)})"
    )
    if not three:
        problem += f", mode {res.mode}"
        rows.append(("kind", res.kind or "none"))
    rows.append(("problem", problem))
    gripper = []
    if getattr(res, "max_width", None) is not None:
        gripper.append(f"max width {fmt_g(res.max_width)}")
    if res.finger_radius:
        gripper.append(f"fingertip radius {fmt_g(res.finger_radius)}")
    if three and res.min_separation:
        gripper.append(f"min separation {fmt_g(res.min_separation)}")
    if gripper:
        rows.append(("gripper", ", ".join(gripper)))
    infos = {int(r["ring"]): r for r in res.rings}
    for k, reg in enumerate(res.regions or ()):
        info = infos.get(reg.ring, {"ring": reg.ring, "polygon": "?", "kind": "?"})
        pts = reg.points
        edges = edge_ranges(reg.edges)
        rows.append(
            (
                f"finger {k + 1}",
                f"{ring_label(info)}, start {fmt_g(reg.start, zero=zero)}, length "
                f"{reg.length:.7g}, from {fmt_xy(pts[0], zero)} to {fmt_xy(pts[-1], zero)}, "
                f"edge{'s' if len(reg.edges) != 1 else ''} {edges}",
            )
        )
    rows.append(("certificate", _certificate_cell(res)))
    n_rings = res.stats.get("n_rings", len(res.rings))
    rings = f"{n_rings} ring{'s' if n_rings != 1 else ''}"
    rows.append(("object", f"{res.stats.get('n_vertices', '?')} vertices, {rings}"))
    return rows


def html_table(res: Any) -> str:
    """The HTML repr: :func:`svg`'s picture beside a table of value, kind, regions and
    certificate (one row each)."""
    name = type(res).__name__
    cells = "".join(
        f'<tr><th style="text-align:left;padding-right:1em">{html.escape(k)}</th>'
        f'<td style="text-align:left">{html.escape(v)}</td></tr>'
        for k, v in _rows(res)
    )
    return (
        '<div class="icropt-result" style="display:flex;gap:1em;align-items:flex-start">'
        f"<div>{svg(res)}</div>"
        f'<table><caption style="text-align:left"><b>{name}</b></caption>{cells}</table></div>'
    )
