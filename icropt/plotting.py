"""Pictures of ICRs: the object with its contact regions, and the configuration space.

:func:`plot_icr` draws the object, the two fingers' contact regions and their
friction cones; :func:`plot_configuration_space` draws the graspable set G of
a ring pair over its fundamental domain, the grid of edge pairs (while it is
legible) and, when a result is given, its rectangle, optionally magnified in an
inset; :func:`plot_result` puts both side by side in one figure, the picture
``icropt solve --plot`` writes.

Each function draws into a given matplotlib ``Axes`` or ``Figure`` (or a new
pyplot one), takes style keywords (``object_kw``, ``region_kw``, ``g_kw``, ...:
dictionaries of matplotlib properties laid over the defaults) and returns a
frozen record of what it drew (:class:`ICRPlot`, :class:`ConfigurationSpacePlot`,
:class:`ResultPlot`); none calls ``pyplot.show()``.

matplotlib is imported only when a function is called, so ``import icropt``
stays light.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, box
from shapely.geometry.polygon import orient

from .errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure
    from matplotlib.legend import Legend
    from matplotlib.lines import Line2D
    from matplotlib.patches import PathPatch, Rectangle, Wedge

    from .results import ICR

__all__ = [
    "plot_icr",
    "plot_configuration_space",
    "plot_result",
    "ICRPlot",
    "ConfigurationSpacePlot",
    "ResultPlot",
    "FINGER_COLOURS",
    "GRID_MIN_CELL_POINTS",
    "INSET_THRESHOLD",
    "INSET_CONTEXT",
]

#: Colours of finger 1's and finger 2's regions (and cones).
FINGER_COLOURS = ("#d62728", "#1f77b4")
#: Fill and outline of the object.
OBJECT_FACE, OBJECT_EDGE = "#d9d9d9", "#303030"
#: Fill and outline of the graspable set G, colour of the ICR rectangle and of the grid.
G_FACE, G_EDGE, RECT_EDGE, GRID_COLOUR = "#9ecae1", "#3182bd", "#d62728", "#808080"
#: Cone size as a fraction of the object's bounding-box diagonal.
CONE_SIZE = 0.09
#: The vertex lines of one axis of the configuration space are drawn only when
#: its cells are on average at least this wide on the page, in points (1/72
#: inch; 3 points is about 4 pixels at 100 dpi). Below that the lines merge
#: into solid grey and hide G.
GRID_MIN_CELL_POINTS = 3.0
#: ``inset="auto"`` magnifies the rectangle when its larger side, relative to
#: the domain's side along the same axis, is below this fraction.
INSET_THRESHOLD = 0.05
#: The inset shows a window this many times the rectangle's larger relative
#: side (clipped to the domain), with the domain's proportions.
INSET_CONTEXT = 4.0
#: Side of the inset, as a fraction of the axes; it goes to one of the four corners.
INSET_SIZE = 0.36
_INSET_CORNERS = ((0.02, 0.62), (0.62, 0.02), (0.02, 0.02), (0.62, 0.62))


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
        Finger 1's and finger 2's region, in that order; empty when no grasp exists.
    cones : tuple of matplotlib.patches.Wedge
        The friction cones: finger 1's at the start and the end of its region,
        then finger 2's; empty without cones or grasp.
    legend : matplotlib.legend.Legend or None
        The legend naming the regions; None when none was drawn.
    """

    ax: Axes
    object: tuple[PathPatch, ...]
    regions: tuple[Line2D, ...]
    cones: tuple[Wedge, ...]
    legend: Legend | None


@dataclass(frozen=True, eq=False)
class ConfigurationSpacePlot:
    """What :func:`plot_configuration_space` drew.

    Attributes
    ----------
    ax : matplotlib.axes.Axes
        The axes drawn into (for :attr:`inset`, the inset axes).
    rings : (int, int)
        Finger 1's ring (the u axis) and finger 2's ring (the u' axis).
    graspable_set : shapely geometry
        G as computed by :func:`icropt.graspable_set`, so that it need not be
        computed again.
    g : tuple of matplotlib.patches.PathPatch
        One filled patch per polygon of G.
    grid : tuple of matplotlib.collections.LineCollection
        The vertex lines: those of the u axis, then those of the u' axis, each
        only when drawn (see ``grid`` of :func:`plot_configuration_space`).
    rectangle : tuple of matplotlib.patches.Rectangle
        The result's rectangle, one patch per piece (up to four when it wraps
        past ``L`` and ``L'``); empty without a rectangle.
    inset : ConfigurationSpacePlot or None
        The magnified inset around the rectangle, with its own artists, or None.
    indicator : matplotlib.inset.InsetIndicator or None
        The frame and connecting lines of the inset (``Axes.indicate_inset_zoom``).
    """

    ax: Axes
    rings: tuple[int, int]
    graspable_set: Any
    g: tuple[PathPatch, ...]
    grid: tuple[LineCollection, ...]
    rectangle: tuple[Rectangle, ...]
    inset: ConfigurationSpacePlot | None = None
    indicator: Any = None


@dataclass(frozen=True, eq=False)
class ResultPlot:
    """What :func:`plot_result` drew: one figure, two panels.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
    icr : ICRPlot
        The left panel, the object with its regions.
    configuration_space : ConfigurationSpacePlot
        The right panel, G with the rectangle.
    """

    figure: Figure
    icr: ICRPlot
    configuration_space: ConfigurationSpacePlot


# ---------------------------------------------------------------- helpers


def _new_axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots()
    return ax


def _style(defaults: dict[str, Any], given: Mapping[str, Any] | None, name: str) -> dict:
    """``defaults`` overlaid with the user's ``given`` matplotlib properties."""
    if given is None:
        return dict(defaults)
    if not isinstance(given, Mapping):
        raise ParameterError(f"{name} must be a dict of matplotlib properties; got {given!r}")
    return {**defaults, **given}


def _check_colours(colors) -> tuple:
    if colors is None:
        return FINGER_COLOURS
    from matplotlib.colors import is_color_like

    if isinstance(colors, str) or len(colors) != 2 or not all(is_color_like(c) for c in colors):
        raise ParameterError(f"colors must be two matplotlib colours; got {colors!r}")
    return tuple(colors)


def _polygons(geom) -> list[Polygon]:
    """The non-empty polygons of a (possibly mixed or empty) shapely geometry."""
    if geom is None or geom.is_empty:
        return []
    if isinstance(geom, Polygon):
        return [geom]
    out: list[Polygon] = []
    for part in shapely.get_parts(geom):
        if isinstance(part, Polygon):
            if not part.is_empty:
                out.append(part)
        elif isinstance(part, MultiPolygon) or part.geom_type == "GeometryCollection":
            out.extend(_polygons(part))
    return out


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


def _fill_polygons(ax: Axes, geom, **kwargs) -> tuple:
    from matplotlib.patches import PathPatch

    patches = []
    for poly in _polygons(geom):
        patch = PathPatch(_polygon_path(poly), **kwargs)
        ax.add_patch(patch)
        patches.append(patch)
    return tuple(patches)


def _cone(ax: Axes, apex, normal, half_angle: float, size: float, style: dict):
    """A filled wedge with apex ``apex`` opening along ``normal``, half-angle in radians."""
    from matplotlib.patches import Wedge

    theta = np.degrees(np.arctan2(normal[1], normal[0]))
    da = np.degrees(half_angle)
    wedge = Wedge((float(apex[0]), float(apex[1])), size, theta - da, theta + da, **style)
    ax.add_patch(wedge)
    return wedge


# ---------------------------------------------------------------- plot_icr


def plot_icr(
    result: ICR,
    ax: Axes | None = None,
    *,
    show_cones: bool = True,
    colors: Sequence[Any] | None = None,
    object_kw: Mapping[str, Any] | None = None,
    region_kw: Mapping[str, Any] | None = None,
    cone_kw: Mapping[str, Any] | None = None,
    legend: bool = True,
) -> ICRPlot:
    """Draw an object with its optimal contact regions and the fingers' friction cones.

    Parameters
    ----------
    result : ICR
        A result of :func:`icropt.optimal_icr`; its ``geometry`` (a shapely
        Polygon or MultiPolygon) is the object drawn.
    ax : matplotlib.axes.Axes, optional
        Where to draw; by default a new figure's axes (``pyplot.subplots()``).
    show_cones : bool
        Draw each finger's friction cone (half-angle ``result.half_angle_deg``,
        along the inward normal) at both ends of its region.
    colors : (colour, colour), optional
        Finger 1's and finger 2's colour (regions and cones); default
        :data:`FINGER_COLOURS`.
    object_kw, region_kw, cone_kw : dict, optional
        matplotlib properties laid over the defaults of the object's
        ``PathPatch`` (e.g. ``{"facecolor": "wheat"}``), the regions' lines
        (``Axes.plot``, e.g. ``{"linewidth": 3}``) and the cones' ``Wedge``
        (e.g. ``{"alpha": 0.2}``).
    legend : bool
        Add the legend naming both regions, below the axes.

    Returns
    -------
    ICRPlot
        The axes and the artists drawn: the object filled light grey (holes
        white), region k as a thick line of colour ``colors[k]`` labelled
        with its ring and length, the cones as filled wedges, the legend; equal
        aspect, and a title with the criterion, the half-angle and the value.

    Raises
    ------
    icropt.errors.ParameterError
        If ``result`` carries no geometry, or for a bad colour or style dictionary.

    Notes
    -----
    O(n) artists for an object of n vertices. A result with no grasp
    (value 0) draws the object alone, titled "no force-closure grasp". The
    legend sits below the axes so that it never hides the object; leave room
    for it under the axes (``layout="constrained"`` usually does). To draw the
    regions' graspable set beside it, see :func:`plot_configuration_space` or
    :func:`plot_result`.

    References
    ----------
    .. [1] T. Phoka et al., "Planning optimal independent contact regions for
       two-fingered force-closure grasp of a polygon", 2007, Fig. 5 and 6.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> import icropt
    >>> res = icropt.optimal_icr("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", certify=False)
    >>> drawn = icropt.plot_icr(res, region_kw={"linewidth": 3})
    >>> len(drawn.regions), len(drawn.cones), drawn.regions[0].get_linewidth()
    (2, 4, 3.0)
    >>> plt.close(drawn.ax.figure)
    """
    if getattr(result, "geometry", None) is None:
        raise ParameterError("plot_icr needs a result with its geometry (from optimal_icr)")
    colours = _check_colours(colors)
    object_style = _style(
        {"facecolor": OBJECT_FACE, "edgecolor": OBJECT_EDGE, "linewidth": 1.2, "zorder": 1},
        object_kw,
        "object_kw",
    )
    region_style = _style(
        {"linewidth": 5, "solid_capstyle": "round", "zorder": 4}, region_kw, "region_kw"
    )
    cone_style = _style({"alpha": 0.35, "linewidth": 1.0, "zorder": 3}, cone_kw, "cone_kw")
    from .geometry import grasp_object

    ax = _new_axes(ax)
    obj = grasp_object(result.geometry)
    patches = _fill_polygons(ax, obj.geometry, **object_style)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if result.regions is None:
        ax.set_title("no force-closure grasp (value 0)")
        ax.autoscale_view()
        return ICRPlot(ax=ax, object=patches, regions=(), cones=(), legend=None)
    alpha = np.deg2rad(result.half_angle_deg)
    size = CONE_SIZE * obj.scale
    lines, cones = [], []
    for k, reg in enumerate(result.regions):
        pts = np.asarray(reg.points, dtype=float)
        (line,) = ax.plot(
            pts[:, 0],
            pts[:, 1],
            **{"color": colours[k], **region_style},
            label=f"finger {k + 1}: ring {reg.ring}, length {reg.length:.4g}",
        )
        lines.append(line)
        if show_cones:
            normals = reg.normals
            if normals is None:
                # the normal of the edge inside the region at each end
                eps = 1e-9 * reg.length
                _, normals = obj.rings[reg.ring].point_at(
                    np.array([reg.start + eps, reg.start + reg.length - eps])
                )
            style = {"facecolor": colours[k], "edgecolor": colours[k], **cone_style}
            for apex, nrm in zip((pts[0], pts[-1]), normals, strict=True):
                cones.append(_cone(ax, apex, nrm, alpha, size, style))
    leg = None
    if legend:
        # below the axes, so that it never hides the object; offset in font
        # sizes, so it clears the tick labels and x label at any panel height
        leg = ax.legend(
            handles=lines,
            loc="upper center",
            bbox_to_anchor=(0.5, 0.0),
            borderaxespad=3.6,
            ncol=2,
            fontsize="small",
        )
    ax.set_title(
        f"{result.criterion} criterion, half-angle {result.half_angle_deg:.4g}°, "
        f"value {result.value:.6g}"
    )
    ax.autoscale_view()
    return ICRPlot(ax=ax, object=patches, regions=tuple(lines), cones=tuple(cones), legend=leg)


# ---------------------------------------------------------------- plot_configuration_space


def _wrapped(start: float, length: float, period: float) -> list[tuple[float, float]]:
    """Pieces of ``[start, start + length]`` taken modulo ``period``, within [0, period]."""
    s = float(np.mod(start, period))
    e = s + length
    if e <= period * (1 + 1e-12):
        return [(s, min(e, period))]
    return [(s, period), (0.0, e - period)]


def _rectangle_pieces(regions, r1: int, r2: int, L1: float, L2: float) -> list:
    """The result's rectangle on the ring pair ``(r1, r2)`` as ``(x0, y0, x1, y1)`` pieces."""
    if regions is None:
        return []
    a, b = regions
    if (a.ring, b.ring) == (r1, r2):
        xs, ys = (a.start, a.length), (b.start, b.length)
    elif (a.ring, b.ring) == (r2, r1):
        xs, ys = (b.start, b.length), (a.start, a.length)
    else:
        return []
    return [(x0, y0, x1, y1) for x0, x1 in _wrapped(*xs, L1) for y0, y1 in _wrapped(*ys, L2)]


def _axes_points(ax: Axes) -> tuple[float, float]:
    """Width and height of ``ax`` on the page, in points."""
    bbox = ax.get_window_extent()
    dpi = ax.figure.dpi
    return 72.0 * bbox.width / dpi, 72.0 * bbox.height / dpi


def _grid_lines(arc: np.ndarray, lo: float, hi: float, points: float, grid) -> np.ndarray | None:
    """The vertex arc lengths to draw in the view ``[lo, hi]``, or None for no lines."""
    inside = arc[(arc >= lo) & (arc <= hi)]
    if grid is True:
        return inside
    cells = max(len(inside) - 1, 1)
    return inside if points / cells >= GRID_MIN_CELL_POINTS else None


def _draw_cspace(ax, G, ring1, ring2, pieces, window, *, grid, g_style, grid_style, rect_style):
    """G, the legible vertex lines and the rectangle pieces over ``window`` (x0, x1, y0, y1)."""
    from matplotlib.patches import Rectangle

    x0, x1, y0, y1 = window
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    grids = []
    if grid is not False:
        w, h = _axes_points(ax)
        xs = _grid_lines(ring1.arc, x0, x1, w, grid)
        ys = _grid_lines(ring2.arc, y0, y1, h, grid)
        if xs is not None:
            grids.append(ax.vlines(xs, y0, y1, **grid_style))
        if ys is not None:
            grids.append(ax.hlines(ys, x0, x1, **grid_style))
    g = _fill_polygons(ax, G, **g_style)
    rects = []
    for k, (a0, b0, a1, b1) in enumerate(pieces):
        patch = Rectangle(
            (a0, b0), a1 - a0, b1 - b0, **rect_style, label="ICR" if k == 0 else "_nolegend_"
        )
        ax.add_patch(patch)
        rects.append(patch)
    return g, tuple(grids), tuple(rects)


def _inset_window(pieces, L1: float, L2: float) -> tuple[float, float, float, float, float]:
    """The zoom window around the largest piece, and the piece's larger relative side."""
    x0, y0, x1, y1 = max(pieces, key=lambda r: (r[2] - r[0]) * (r[3] - r[1]))
    rel = max((x1 - x0) / L1, (y1 - y0) / L2)
    k = min(INSET_CONTEXT * rel, 1.0)
    wx, wy = k * L1, k * L2
    cx = min(max(0.5 * (x0 + x1), 0.5 * wx), L1 - 0.5 * wx)
    cy = min(max(0.5 * (y0 + y1), 0.5 * wy), L2 - 0.5 * wy)
    return cx - wx / 2, cx + wx / 2, cy - wy / 2, cy + wy / 2, rel


def _inset_corner(G, window, L1: float, L2: float) -> tuple[float, float]:
    """The corner (axes fraction) whose inset hides none of the window and the least of G."""
    x0, x1, y0, y1 = window
    seen = box(x0, y0, x1, y1)
    best = None
    for fx, fy in _INSET_CORNERS:
        spot = box(fx * L1, fy * L2, (fx + INSET_SIZE) * L1, (fy + INSET_SIZE) * L2)
        cost = (spot.intersects(seen), spot.intersection(G).area if not G.is_empty else 0.0)
        if best is None or cost < best[0]:
            best = (cost, fx, fy)
    return best[1], best[2]


def plot_configuration_space(
    geometry: Any = None,
    rings: Sequence[int] | None = None,
    result: ICR | None = None,
    ax: Axes | None = None,
    *,
    half_angle_deg: float | None = None,
    mu: float | None = None,
    mode: str | None = None,
    inset: bool | str = False,
    grid: bool | str = "auto",
    g_kw: Mapping[str, Any] | None = None,
    grid_kw: Mapping[str, Any] | None = None,
    rect_kw: Mapping[str, Any] | None = None,
) -> ConfigurationSpacePlot:
    """Draw the graspable set G of a ring pair, its edge grid and a result's rectangle.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like or GraspObject
        The object (anything :func:`icropt.optimal_icr` accepts); None takes
        ``result.geometry``.
    rings : (int, int), optional
        Finger 1's ring (the u axis) and finger 2's ring (the u' axis). Default:
        the rings of ``result``'s regions, else ``(0, 0)``.
    result : ICR, optional
        A result of :func:`icropt.optimal_icr` for this object. Its friction
        and mode are the defaults; when its regions lie on ``rings`` (in
        either order) its rectangle is outlined, each piece wrapped past L or
        L' drawn separately.
    ax : matplotlib.axes.Axes, optional
        Where to draw; by default a new figure's axes.
    half_angle_deg, mu : float, optional
        Friction (see :func:`icropt.optimal_icr`); default ``result``'s, else 20°.
    mode : {"both", "squeeze", "stretch"}, optional
        Default ``result.mode``, else "both".
    inset : bool or "auto"
        Magnify the rectangle in an inset in a corner of the axes: a window
        :data:`INSET_CONTEXT` times the rectangle's size around it, with the
        same G, rectangle and (legible) grid lines at that zoom, linked to the
        main view by ``indicate_inset_zoom``'s frame and lines. True needs a
        rectangle; "auto" draws the inset only when the rectangle's larger side
        is below :data:`INSET_THRESHOLD` of the domain's.
    grid : bool or "auto"
        Draw a line at every vertex arc length of each ring. "auto" draws an
        axis's lines only when its cells are on average at least
        :data:`GRID_MIN_CELL_POINTS` points wide (in the inset: within its
        window), so that a large ring does not paint the picture grey.
    g_kw, grid_kw, rect_kw : dict, optional
        matplotlib properties laid over the defaults of G's ``PathPatch``
        (e.g. ``{"facecolor": "gold"}``), the grid's ``LineCollection``
        (``{"colors": ..., "linewidths": ...}``) and the rectangle's ``Rectangle``.

    Returns
    -------
    ConfigurationSpacePlot
        The axes over ``[0, L] x [0, L']`` and the artists drawn: G filled,
        the grid lines, the rectangle's pieces with a thick outline, and the
        inset with its own artists.

    Raises
    ------
    icropt.errors.ICRError
        For an invalid object, ring pair or parameter (see
        :func:`icropt.graspable_set`).
    icropt.errors.ParameterError
        For ``inset=True`` without a rectangle on ``rings``, or a bad ``inset``,
        ``grid`` or style dictionary.

    Notes
    -----
    G is computed once by :func:`icropt.graspable_set` (its cost dominates)
    and drawn in both the main view and the inset. Each grid cell is one edge
    pair ``(E_i, E'_j)``. The axes keep equal aspect unless one ring is more
    than three times as long as the other. When both fingers share a ring, G
    is symmetric about the diagonal ``u = u'``. The inset goes to the corner
    of the four that hides none of its window and the least of G.

    References
    ----------
    .. [1] T. Phoka et al., "Planning optimal independent contact regions for
       two-fingered force-closure grasp of a polygon", 2007, sections III-A
       to III-C and Fig. 3 and 4.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> import icropt
    >>> rect = "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"
    >>> res = icropt.optimal_icr(rect, certify=False)
    >>> drawn = icropt.plot_configuration_space(rect, result=res, inset=True)
    >>> [float(v) for v in drawn.ax.get_xlim() + drawn.ax.get_ylim()]
    [0.0, 6.0, 0.0, 6.0]
    >>> len(drawn.rectangle), len(drawn.inset.rectangle), drawn.graspable_set.area > 0
    (1, 1, True)
    >>> plt.close(drawn.ax.figure)
    """
    if inset not in (True, False, "auto"):
        raise ParameterError(f"inset must be True, False or 'auto'; got {inset!r}")
    if grid not in (True, False, "auto"):
        raise ParameterError(f"grid must be True, False or 'auto'; got {grid!r}")
    g_style = _style(
        {"facecolor": G_FACE, "edgecolor": G_EDGE, "linewidth": 0.8, "zorder": 2}, g_kw, "g_kw"
    )
    grid_style = _style(
        {"colors": GRID_COLOUR, "linewidths": 0.5, "alpha": 0.8, "zorder": 1}, grid_kw, "grid_kw"
    )
    rect_style = _style(
        {"fill": False, "edgecolor": RECT_EDGE, "linewidth": 2.5, "zorder": 4}, rect_kw, "rect_kw"
    )
    from .api import graspable_set
    from .geometry import grasp_object

    if geometry is None:
        if result is None or getattr(result, "geometry", None) is None:
            raise ParameterError("plot_configuration_space needs a geometry or a result")
        geometry = result.geometry
    obj = grasp_object(geometry)
    regions = None if result is None else result.regions
    if rings is None:
        rings = (0, 0) if regions is None else (regions[0].ring, regions[1].ring)
    if half_angle_deg is None and mu is None:
        half_angle_deg = 20.0 if result is None else float(result.half_angle_deg)
    if mode is None:
        mode = "both" if result is None else result.mode
    G = graspable_set(obj, half_angle_deg, mu=mu, rings=rings, mode=mode)
    r1, r2 = (int(r) for r in rings)
    ring1, ring2 = obj.rings[r1], obj.rings[r2]
    L1, L2 = ring1.length, ring2.length
    pieces = _rectangle_pieces(regions, r1, r2, L1, L2)
    if inset is True and not pieces:
        raise ParameterError(
            f"inset=True needs a result whose regions lie on rings ({r1}, {r2}); "
            "use inset='auto' to draw one only when there is a rectangle"
        )

    ax = _new_axes(ax)
    ratio = max(L1, L2) / min(L1, L2)
    ax.set_aspect("equal" if ratio <= 3 else "auto")
    styles = dict(grid=grid, g_style=g_style, grid_style=grid_style, rect_style=rect_style)
    g, grids, rects = _draw_cspace(ax, G, ring1, ring2, pieces, (0.0, L1, 0.0, L2), **styles)
    ax.set_xlabel(f"u (finger 1, ring {r1})")
    ax.set_ylabel(f"u' (finger 2, ring {r2})")
    friction = f"mu {mu:.4g}" if mu is not None else f"half-angle {half_angle_deg:.4g}°"
    extra = "" if mode == "both" else f", {mode}"
    ax.set_title(f"graspable set G, rings ({r1}, {r2}), {friction}{extra}")

    zoom, indicator = None, None
    if pieces:
        *window, rel = _inset_window(pieces, L1, L2)
        if inset is True or (inset == "auto" and rel < INSET_THRESHOLD):
            fx, fy = _inset_corner(G, window, L1, L2)
            iax = ax.inset_axes([fx, fy, INSET_SIZE, INSET_SIZE])
            iax.set_facecolor("white")
            ig, igrids, irects = _draw_cspace(iax, G, ring1, ring2, pieces, window, **styles)
            # no tick labels: they would collide with the main plot's; its axes give the scale
            iax.tick_params(labelbottom=False, labelleft=False, length=0)
            indicator = ax.indicate_inset_zoom(iax, edgecolor="black", alpha=0.8)
            zoom = ConfigurationSpacePlot(
                ax=iax, rings=(r1, r2), graspable_set=G, g=ig, grid=igrids, rectangle=irects
            )
    return ConfigurationSpacePlot(
        ax=ax,
        rings=(r1, r2),
        graspable_set=G,
        g=g,
        grid=grids,
        rectangle=rects,
        inset=zoom,
        indicator=indicator,
    )


# ---------------------------------------------------------------- plot_result


def _panel_width(width: float, height: float, lo: float = 0.6, hi: float = 2.0) -> float:
    ratio = width / height if width > 0 and height > 0 else 1.0
    return min(max(ratio, lo), hi)


def plot_result(
    result: ICR,
    fig: Figure | None = None,
    *,
    inset: bool | str = "auto",
    figsize: tuple[float, float] | None = None,
    icr_kw: Mapping[str, Any] | None = None,
    configuration_space_kw: Mapping[str, Any] | None = None,
) -> ResultPlot:
    """Draw the picture ``icropt solve --plot`` writes: the object beside G.

    Parameters
    ----------
    result : ICR
        A result of :func:`icropt.optimal_icr`, with its geometry.
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw into, e.g. ``matplotlib.figure.Figure()`` to
        stay off pyplot; by default a new pyplot figure with
        ``layout="constrained"``. Its size is set to ``figsize``.
    inset : bool or "auto"
        The configuration-space panel's inset (see
        :func:`plot_configuration_space`); "auto" magnifies small rectangles.
    figsize : (float, float), optional
        Width and height in inches; default 6 inches high and as wide as the
        object's and the configuration space's proportions ask (at most 16).
    icr_kw, configuration_space_kw : dict, optional
        Further keywords of :func:`plot_icr` and :func:`plot_configuration_space`
        (e.g. ``{"show_cones": False}``, ``{"g_kw": {"facecolor": "gold"}}``).

    Returns
    -------
    ResultPlot
        The figure and both panels' :class:`ICRPlot` and :class:`ConfigurationSpacePlot`.

    Raises
    ------
    icropt.errors.ParameterError
        If ``result`` carries no geometry, ``fig`` already holds axes, or for
        a bad ``figsize`` or keyword.

    Notes
    -----
    The right panel shows the ring pair of the result's regions ((0, 0) when
    no grasp exists); computing its G dominates the running time (see
    :func:`icropt.graspable_set`). Panel widths follow the object's bounding
    box and the domain ``L x L'``, each clipped to a ratio in [0.6, 2].

    References
    ----------
    .. [1] T. Phoka et al., 2007, Fig. 5 and 6 (the same two views).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> import icropt
    >>> res = icropt.optimal_icr(icropt.shapes.letter_a(), 20, certify=False)
    >>> drawn = icropt.plot_result(res, Figure())
    >>> len(drawn.figure.axes), drawn.configuration_space.inset is None
    (2, True)
    """
    if getattr(result, "geometry", None) is None:
        raise ParameterError("plot_result needs a result with its geometry (from optimal_icr)")
    if figsize is not None:
        try:
            w, h = (float(v) for v in figsize)
        except (TypeError, ValueError):
            raise ParameterError(
                f"figsize must be (width, height) in inches; got {figsize!r}"
            ) from None
        if not (np.isfinite([w, h]).all() and w > 0 and h > 0):
            raise ParameterError(f"figsize must be two positive numbers; got {figsize!r}")
    for name, kw in (("icr_kw", icr_kw), ("configuration_space_kw", configuration_space_kw)):
        if kw is not None and not isinstance(kw, Mapping):
            raise ParameterError(f"{name} must be a dict of keywords; got {kw!r}")
    if fig is not None and fig.axes:
        raise ParameterError("plot_result needs an empty figure; this one already has axes")
    icr_kw = dict(icr_kw or {})
    cspace_kw = {"inset": inset, **(configuration_space_kw or {})}

    minx, miny, maxx, maxy = result.geometry.bounds
    widths = [_panel_width(maxx - minx, maxy - miny), 1.0]
    if result.regions is not None:
        lengths = {int(r["ring"]): float(r["length"]) for r in result.rings}
        L1 = lengths.get(result.regions[0].ring, 1.0)
        L2 = lengths.get(result.regions[1].ring, 1.0)
        domain = L1 / L2
        widths[1] = _panel_width(L1, L2) if 1 / 3 <= domain <= 3 else 1.3
    if figsize is None:
        figsize = (min(1.5 + 5.0 * sum(widths), 16.0), 6.0)
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(layout="constrained")
    fig.set_size_inches(*figsize)
    left, right = fig.subplots(1, 2, width_ratios=widths)
    icr = plot_icr(result, ax=left, **icr_kw)
    cspace = plot_configuration_space(result=result, ax=right, **cspace_kw)
    return ResultPlot(figure=fig, icr=icr, configuration_space=cspace)
