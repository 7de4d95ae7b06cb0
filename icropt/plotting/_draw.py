"""Drawing shared by the plots: the record of an outline plot (:class:`ICRPlot`) and its
regions, new axes, filled polygons, friction cones clipped to the object, the
unreachable boundary, titles, legends below the axes, results checked.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from ..errors import ParameterError
from ..geometry import polygon_parts
from ..tolerances import REGION_END_RTOL
from ._labels import with_unit
from .style import CONE_SIZE

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.legend import Legend
    from matplotlib.lines import Line2D
    from matplotlib.patches import PathPatch, Wedge


@dataclass(frozen=True, eq=False)
class ICRPlot:
    """What :func:`plot_icr` drew.

    Attributes
    ----------
    ax : matplotlib.axes.Axes
        The axes drawn into.
    object : tuple of matplotlib.patches.PathPatch
        One filled patch per part of the object (holes left unfilled).
    regions : tuple of matplotlib.lines.Line2D
        Finger 1's and finger 2's region, in that order (and finger 3's, from
        :func:`plot_three_finger`); empty when no grasp exists.
    cones : tuple of matplotlib.patches.Wedge
        The friction cones: finger 1's at the start and the end of its region,
        then finger 2's (then finger 3's); empty without cones or grasp.
    legend : matplotlib.legend.Legend or None
        The legend naming the regions; None when none was drawn.
    unreachable : tuple of matplotlib.lines.Line2D
        The boundary a fingertip of the result's radius cannot reach, one grey
        line per stretch (``result.unreachable``); empty for point fingers.
    """

    ax: Axes
    object: tuple[PathPatch, ...]
    regions: tuple[Line2D, ...]
    cones: tuple[Wedge, ...]
    legend: Legend | None
    unreachable: tuple[Line2D, ...] = ()


def new_axes(ax: Axes | None) -> Axes:
    """``ax``, or the axes of a new figure when it is None."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots()
    return ax


def _polygon_path(poly: Polygon):
    """A matplotlib compound Path of a polygon whose holes stay unfilled."""
    from matplotlib.path import Path

    poly = orient(poly, sign=1.0)  # exterior counter-clockwise, holes clockwise
    verts, codes = [], []
    for ring in [poly.exterior, *poly.interiors]:
        xy = np.asarray(ring.coords)[:, :2]
        verts.append(xy)
        c = np.full(len(xy), Path.LINETO, dtype=Path.code_type)
        c[0], c[-1] = Path.MOVETO, Path.CLOSEPOLY
        codes.append(c)
    return Path(np.concatenate(verts), np.concatenate(codes))


def fill_polygons(ax: Axes, geom, **kwargs) -> tuple:
    """Fill each polygon of ``geom`` on ``ax`` (holes left open), one patch each, returned."""
    from matplotlib.patches import PathPatch

    patches = []
    for poly in polygon_parts(geom):
        patch = PathPatch(_polygon_path(poly), **kwargs)
        ax.add_patch(patch)
        patches.append(patch)
    return tuple(patches)


def draw_cone(ax: Axes, apex, normal, half_angle: float, size: float, style: dict):
    """A filled wedge with apex ``apex`` opening along ``normal``, half-angle in radians."""
    from matplotlib.patches import Wedge

    theta = np.degrees(np.arctan2(normal[1], normal[0]))
    da = np.degrees(half_angle)
    wedge = Wedge((float(apex[0]), float(apex[1])), size, theta - da, theta + da, **style)
    ax.add_patch(wedge)
    return wedge


def clip_to_object(ax: Axes, cones, patches) -> None:
    """Clip the cones to the material (every part, holes left out): on a narrow part a
    cone stops at the opposite side instead of crossing it and the regions there."""
    if not cones or not patches:
        return
    from matplotlib.path import Path

    outline = Path.make_compound_path(*(p.get_path() for p in patches))
    for cone in cones:
        cone.set_clip_path(outline, ax.transData)


def draw_unreachable(ax: Axes, obj, result, style: dict) -> tuple:
    """The result's unreachable boundary stretches as grey lines over the outline."""
    stretches = tuple(getattr(result, "unreachable", ()) or ())
    lines = []
    for k, iv in enumerate(stretches):
        ring = obj.rings[iv.ring]
        pts = obj.to_input(ring.path(float(iv.start), min(float(iv.length), ring.length)))
        label = "_nolegend_"
        if k == 0:
            radius = getattr(result, "finger_radius", None)
            label = "unreachable" + (f" (fingertip radius {radius:.4g})" if radius else "")
        (line,) = ax.plot(pts[:, 0], pts[:, 1], **style, label=label)
        lines.append(line)
    return tuple(lines)


def length_power(result) -> int:
    """The value's power of length: 2 for the area criterion, 1 for the square."""
    return 2 if result.criterion == "area" else 1


def gripper_title(result) -> str:
    """A second title line naming the gripper options, or ''."""
    parts = []
    if getattr(result, "max_width", None) is not None:
        parts.append(f"max width {result.max_width:.4g}")
    if getattr(result, "finger_radius", None):
        parts.append(f"fingertip radius {result.finger_radius:.4g}")
    return ("\n" + ", ".join(parts)) if parts else ""


def draw_regions(
    ax: Axes, obj, result, colours, region_style: dict, cone_style: dict | None, unit: str | None
):
    """Each region of ``result`` as a thick line of its finger's colour labelled with its
    length (in ``unit`` when known), and (unless ``cone_style`` is None) its friction
    cones at both ends: ``(lines, cones)``."""
    alpha = np.deg2rad(result.half_angle_deg)
    size = CONE_SIZE * obj.scale
    lines, cones = [], []
    for k, reg in enumerate(result.regions):
        pts = np.asarray(reg.points, dtype=float)
        (line,) = ax.plot(
            pts[:, 0],
            pts[:, 1],
            **{"color": colours[k], **region_style},
            label=f"finger {k + 1}: ring {reg.ring}, length {with_unit(f'{reg.length:.4g}', unit)}",
        )
        lines.append(line)
        if cone_style is not None:
            normals = reg.normals
            if normals is None:
                # the normal of the edge inside the region at each end
                eps = REGION_END_RTOL * reg.length
                _, normals = obj.rings[reg.ring].point_at(
                    np.array([reg.start + eps, reg.start + reg.length - eps])
                )
            style = {"facecolor": colours[k], "edgecolor": colours[k], **cone_style}
            for apex, nrm in zip((pts[0], pts[-1]), normals, strict=True):
                cones.append(draw_cone(ax, apex, nrm, alpha, size, style))
    return lines, cones


def legend_below(ax: Axes, handles, **kw):
    """A legend below the axes, so that it never hides the object; offset in font
    sizes, so it clears the tick labels and x label at any panel height."""
    return ax.legend(
        handles=list(handles),
        loc="upper center",
        bbox_to_anchor=(0.5, 0.0),
        borderaxespad=4.6,
        ncol=kw.pop("ncol", 2),
        fontsize="small",
        **kw,
    )


def check_results(results, name: str) -> tuple:
    """``results`` as a non-empty tuple of found ICRs of one object."""
    from ..results import ICR

    if isinstance(results, ICR) or isinstance(results, (str, bytes)):
        raise ParameterError(f"{name} must be a sequence of ICR results (from top_icrs)")
    try:
        out = tuple(results)
    except TypeError:
        raise ParameterError(
            f"{name} must be a sequence of ICR results (from top_icrs); got {results!r}"
        ) from None
    if not out:
        raise ParameterError(f"{name} is empty: there is nothing to draw")
    for k, r in enumerate(out):
        if not isinstance(r, ICR):
            raise ParameterError(f"{name}[{k}] is not an ICR; got {type(r).__name__}")
        if r.geometry is None:
            raise ParameterError(f"{name}[{k}] carries no geometry (from top_icrs)")
        if r.regions is None:
            raise ParameterError(f"{name}[{k}] has no regions (value 0)")
    first = out[0].geometry
    for k, r in enumerate(out[1:], start=1):
        if r.geometry is not first and not r.geometry.equals(first):
            raise ParameterError(f"{name}[{k}] is a result for another object than {name}[0]")
    return out
