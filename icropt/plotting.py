"""Pictures of ICRs: the object with its contact regions, and the configuration space.

:func:`plot_icr` draws the object, the two fingers' contact regions and their
friction cones; :func:`plot_configuration_space` draws the graspable set G of
a ring pair over its fundamental domain, the grid of edge pairs (while it is
legible) and, when a result is given, its rectangle, optionally magnified in an
inset; :func:`plot_result` puts both side by side in one figure, the picture
``icropt solve --plot`` writes. :func:`plot_alternatives` draws the alternative
grasp sites of :func:`icropt.top_icrs`, numbered, and :func:`plot_three_finger`
the three regions of :func:`icropt.three_finger_icr` with their bounds (the
picture of ``icropt solve --fingers 3 --plot``).

The gripper options show in every picture: the boundary a fingertip of the
result's ``finger_radius`` cannot reach is drawn grey over the outline, and in
configuration space as grey bands (``u`` or ``u'`` unreachable); the opening
limit ``max_width`` is the curve ``|p(u) - p'(u')| = W``
(:func:`width_limit_curve`, exact per cell).

Each function draws into a given matplotlib ``Axes`` or ``Figure`` (or a new
pyplot one), takes style keywords (``object_kw``, ``region_kw``, ``g_kw``, ...:
dictionaries of matplotlib properties laid over the defaults) and returns a
frozen record of what it drew (:class:`ICRPlot`, :class:`AlternativesPlot`,
:class:`ConfigurationSpacePlot`, :class:`ResultPlot`); none calls ``pyplot.show()``.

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

from ._typing import Mode
from .errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure
    from matplotlib.legend import Legend
    from matplotlib.lines import Line2D
    from matplotlib.patches import PathPatch, Rectangle, Wedge
    from matplotlib.text import Text

    from .results import ICR
    from .three_finger import ThreeFingerICR

__all__ = [
    "plot_icr",
    "plot_alternatives",
    "plot_three_finger",
    "plot_configuration_space",
    "plot_result",
    "width_limit_curve",
    "ICRPlot",
    "AlternativesPlot",
    "ConfigurationSpacePlot",
    "ResultPlot",
    "FINGER_COLOURS",
    "THREE_FINGER_COLOURS",
    "ALTERNATIVE_COLOURS",
    "UNREACHABLE_COLOUR",
    "WIDTH_COLOUR",
    "GRID_MIN_CELL_POINTS",
    "INSET_THRESHOLD",
    "INSET_CONTEXT",
]

#: Colours of finger 1's and finger 2's regions (and cones).
FINGER_COLOURS = ("#d62728", "#1f77b4")
#: Colours of fingers 1, 2 and 3 in :func:`plot_three_finger` (the first two are
#: :data:`FINGER_COLOURS`).
THREE_FINGER_COLOURS = (*FINGER_COLOURS, "#2ca02c")
#: Colour pairs (finger 1, finger 2) of alternatives 1, 2, ... in :func:`plot_alternatives`,
#: taken in turn (the first is :data:`FINGER_COLOURS`).
ALTERNATIVE_COLOURS = (
    FINGER_COLOURS,
    ("#ff7f0e", "#9467bd"),
    ("#2ca02c", "#8c564b"),
    ("#e377c2", "#17becf"),
    ("#bcbd22", "#393b79"),
)
#: Colour of the boundary a fingertip cannot reach (outline) and of its bands (G).
UNREACHABLE_COLOUR = "#8c8c8c"
#: Colour of the opening limit's curve in configuration space.
WIDTH_COLOUR = "#238b45"
#: Number labels sit this far outside a region's midpoint, times the object's size.
LABEL_OFFSET = 0.035
#: Points per ellipse arc of :func:`width_limit_curve` in one cell.
WIDTH_CURVE_POINTS = 65
#: Cells handled at once by :func:`width_limit_curve` (memory stays below ~100 MB).
WIDTH_CURVE_BLOCK = 1 << 20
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


@dataclass(frozen=True, eq=False)
class AlternativesPlot:
    """What :func:`plot_alternatives` drew.

    Attributes
    ----------
    ax : matplotlib.axes.Axes
        The axes drawn into.
    object : tuple of matplotlib.patches.PathPatch
        One filled patch per part of the object.
    regions : tuple of (Line2D, Line2D)
        Per alternative, in order, finger 1's and finger 2's region.
    labels : tuple of (Text, Text)
        Per alternative, the number written beside each of its two regions.
    cones : tuple of matplotlib.patches.Wedge
        Friction cones (empty unless ``show_cones``).
    unreachable : tuple of matplotlib.lines.Line2D
        The unreachable boundary, one grey line per stretch.
    legend : matplotlib.legend.Legend or None
        One entry per alternative (its number and value).
    """

    ax: Axes
    object: tuple[PathPatch, ...]
    regions: tuple[tuple[Line2D, Line2D], ...]
    labels: tuple[tuple[Text, Text], ...]
    cones: tuple[Wedge, ...]
    unreachable: tuple[Line2D, ...]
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
    width_limit : matplotlib.collections.LineCollection or None
        The curve ``|p(u) - p'(u')| = max_width`` (:func:`width_limit_curve`),
        or None without a limit (or when the curve misses the domain).
    unreachable : tuple of matplotlib.patches.Rectangle
        Grey bands where ``u`` (vertical bands) or ``u'`` (horizontal bands)
        lies on unreachable boundary.
    alternatives : tuple of tuple of matplotlib.patches.Rectangle
        With ``alternatives``: each alternative's rectangle pieces on this ring
        pair, in order (empty for one on another ring pair; the first is
        :attr:`rectangle`).
    labels : tuple of matplotlib.text.Text
        The alternatives' numbers, one at each drawn rectangle.
    legend : matplotlib.legend.Legend or None
        The legend naming the width limit and the bands, when either is drawn.
    """

    ax: Axes
    rings: tuple[int, int]
    graspable_set: Any
    g: tuple[PathPatch, ...]
    grid: tuple[LineCollection, ...]
    rectangle: tuple[Rectangle, ...]
    inset: ConfigurationSpacePlot | None = None
    indicator: Any = None
    width_limit: LineCollection | None = None
    unreachable: tuple[Rectangle, ...] = ()
    alternatives: tuple[tuple[Rectangle, ...], ...] = ()
    labels: tuple[Text, ...] = ()
    legend: Legend | None = None


@dataclass(frozen=True, eq=False)
class ResultPlot:
    """What :func:`plot_result` drew: one figure, two panels.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
    icr : ICRPlot or None
        The left panel, the object with its regions; None when alternatives
        were drawn instead.
    configuration_space : ConfigurationSpacePlot
        The right panel, G with the rectangle (and the alternatives' rectangles).
    alternatives : AlternativesPlot or None
        The left panel when ``plot_result`` was given the results of
        :func:`icropt.top_icrs`, else None.
    """

    figure: Figure
    icr: ICRPlot | None
    configuration_space: ConfigurationSpacePlot
    alternatives: AlternativesPlot | None = None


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


def _check_colours(colors, default: tuple = FINGER_COLOURS) -> tuple:
    if colors is None:
        return default
    from matplotlib.colors import is_color_like

    n = len(default)
    if isinstance(colors, str) or len(colors) != n or not all(is_color_like(c) for c in colors):
        what = {2: "two", 3: "three"}[n]
        raise ParameterError(f"colors must be {what} matplotlib colours; got {colors!r}")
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


def _clip_to_object(ax: Axes, cones, patches) -> None:
    """Clip the cones to the material (every part, holes left out): on a narrow part a
    cone stops at the opposite side instead of crossing it and the regions there."""
    if not cones or not patches:
        return
    from matplotlib.path import Path

    outline = Path.make_compound_path(*(p.get_path() for p in patches))
    for cone in cones:
        cone.set_clip_path(outline, ax.transData)


#: Number labels moved apart keep this many pixels (at the figure's dpi) between their boxes.
LABEL_GAP_PX = 2.0
#: Label placement tries this many rings of positions around a label's own place.
LABEL_RINGS = 8
_DIRECTIONS = ((0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (-1, 1), (1, -1), (-1, -1))


#: What a length's unit is called when the input does not say it.
UNKNOWN_UNIT = "units of the input"


def check_unit(unit) -> str | None:
    """``unit`` of the plotting functions: a short name such as ``"mm"``, or None.

    Raises
    ------
    icropt.errors.ParameterError
        Naming ``unit``.
    """
    if unit is None:
        return None
    if not isinstance(unit, str) or not unit.strip() or len(unit) > 40 or "\n" in unit:
        raise ParameterError(f"unit must be a short name such as 'mm', or None; got {unit!r}")
    return unit.strip()


def length_label(name: str, unit: str | None, power: int = 1) -> str:
    """An axis label with its unit: ``"x (mm)"``, ``"a * b (mm²)"``, ``"x (units of the
    input)"``, ``"a * b (units of the input, squared)"``."""
    if unit is None:
        return f"{name} ({UNKNOWN_UNIT}{', squared' if power == 2 else ''})"
    return f"{name} ({unit}{'²' if power == 2 else ''})"


def _with_unit(value: str, unit: str | None, power: int = 1) -> str:
    """``value`` followed by its unit when known (``"14.56 mm"``), alone otherwise."""
    return value if unit is None else f"{value} {unit}{'²' if power == 2 else ''}"


def _renderer(fig):
    get = getattr(fig.canvas, "get_renderer", None)
    return get() if get is not None else fig._get_renderer()


def _label_box(text: Text, renderer):
    """The display extent of a label with its box."""
    from matplotlib.transforms import Bbox

    box = text.get_window_extent(renderer)
    patch = text.get_bbox_patch()
    if patch is not None:
        text.update_bbox_position_size(renderer)
        box = Bbox.union([box, patch.get_window_extent(renderer)])
    return box


def _separate_labels(ax: Axes, texts) -> None:
    """Move number labels apart so that no two boxes overlap, for the figure's layout now.

    Each label starts at its own place (where it was first put); one that
    overlaps a label placed before it goes to the nearest free spot of rings of
    positions around that place, inside the axes, joined to it by a thin line
    in the label's colour. Labels without a free spot stay (they still overlap).
    """
    texts = [t for t in texts if t.get_visible() and t.axes is ax]
    if len(texts) < 2:
        return
    fig = ax.figure
    renderer = _renderer(fig)
    frame = ax.get_window_extent(renderer)
    to_data = ax.transData.inverted()
    placed = []
    for t in texts:
        anchor = getattr(t, "_icropt_anchor", None)
        if anchor is None:
            anchor = t._icropt_anchor = tuple(float(v) for v in t.get_position())
        t.set_position(anchor)
        leader = getattr(t, "_icropt_leader", None)
        if leader is not None:
            leader.set_visible(False)
        box = _label_box(t, renderer)
        if any(box.padded(LABEL_GAP_PX).overlaps(b) for b in placed):
            at = ax.transData.transform(anchor)
            w, h = box.width + LABEL_GAP_PX, box.height + LABEL_GAP_PX
            for m in range(1, LABEL_RINGS + 1):
                free = None
                for dx, dy in _DIRECTIONS:
                    cand = box.translated(dx * m * w, dy * m * h)
                    if not (frame.contains(cand.x0, cand.y0) and frame.contains(cand.x1, cand.y1)):
                        continue
                    if any(cand.padded(LABEL_GAP_PX).overlaps(b) for b in placed):
                        continue
                    free = (dx * m * w, dy * m * h)
                    break
                if free is not None:
                    pos = to_data.transform((at[0] + free[0], at[1] + free[1]))
                    t.set_position((float(pos[0]), float(pos[1])))
                    box = box.translated(*free)
                    _leader(ax, t, anchor, pos)
                    break
        placed.append(box)


def _leader(ax: Axes, text: Text, anchor, pos) -> None:
    """A thin line from a moved label back to its own place."""
    patch = text.get_bbox_patch()
    colour = patch.get_edgecolor() if patch is not None else text.get_color()
    xy = ([anchor[0], pos[0]], [anchor[1], pos[1]])
    leader = getattr(text, "_icropt_leader", None)
    if leader is None:
        (leader,) = ax.plot(*xy, color=colour, linewidth=0.7, zorder=text.get_zorder() - 0.1)
        leader.set_label("_nolegend_")
        leader.set_clip_on(text.get_clip_on())
        text._icropt_leader = leader
    else:
        leader.set_data(*xy)
    leader.set_visible(True)


def _draw_unreachable(ax: Axes, obj, result, style: dict) -> tuple:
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


def _power(result) -> int:
    """The value's power of length: 2 for the area criterion, 1 for the square."""
    return 2 if result.criterion == "area" else 1


def _gripper_title(result) -> str:
    """A second title line naming the gripper options, or ''."""
    parts = []
    if getattr(result, "max_width", None) is not None:
        parts.append(f"max width {result.max_width:.4g}")
    if getattr(result, "finger_radius", None):
        parts.append(f"fingertip radius {result.finger_radius:.4g}")
    return ("\n" + ", ".join(parts)) if parts else ""


def _unreachable_style(given) -> dict:
    return _style(
        {
            "color": UNREACHABLE_COLOUR,
            "linewidth": 4,
            "solid_capstyle": "butt",
            "alpha": 0.9,
            "zorder": 2,
        },
        given,
        "unreachable_kw",
    )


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
    unreachable_kw: Mapping[str, Any] | None = None,
    legend: bool = True,
    unit: str | None = None,
) -> ICRPlot:
    """Draw an object with its optimal contact regions and the fingers' friction cones.

    Parameters
    ----------
    result : ICR
        A result of :func:`icropt.optimal_icr`; its ``geometry`` (a shapely
        Polygon or MultiPolygon) is the object drawn. A
        :class:`~icropt.three_finger.ThreeFingerICR` is drawn by
        :func:`plot_three_finger` (the same keywords, three colours).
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
    unreachable_kw : dict, optional
        matplotlib properties of the lines marking the unreachable boundary.
    legend : bool
        Add the legend naming both regions (and the unreachable boundary),
        below the axes.
    unit : str, optional
        The object's length unit (``"mm"``; ``source["unit"]`` of the command
        line's JSON): in the axis labels, the regions' lengths and the value.
        None: the axes say "units of the input".

    Returns
    -------
    ICRPlot
        The axes and the artists drawn: the object filled light grey (holes
        white), region k as a thick line of colour ``colors[k]`` labelled
        with its ring and length, the cones as filled wedges, the boundary a
        fingertip of ``result.finger_radius`` cannot reach as grey lines over
        the outline (``result.unreachable``), the legend; equal aspect, and a
        title with the criterion, the half-angle, the value and the gripper
        options.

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
    from .three_finger import ThreeFingerICR

    if isinstance(result, ThreeFingerICR):
        return plot_three_finger(
            result, ax, show_cones=show_cones, colors=colors, object_kw=object_kw,
            region_kw=region_kw, cone_kw=cone_kw, unreachable_kw=unreachable_kw, legend=legend,
            unit=unit,
        )  # fmt: skip
    if getattr(result, "geometry", None) is None:
        raise ParameterError("plot_icr needs a result with its geometry (from optimal_icr)")
    colours = _check_colours(colors)
    unit = check_unit(unit)
    object_style, region_style, cone_style, unreachable_style = _outline_styles(
        object_kw, region_kw, cone_kw, unreachable_kw, cone_alpha=0.35
    )
    from .geometry import grasp_object

    ax = _new_axes(ax)
    obj = grasp_object(result.geometry)
    patches = _fill_polygons(ax, obj.geometry, **object_style)
    grey = _draw_unreachable(ax, obj, result, unreachable_style)
    ax.set_aspect("equal")
    ax.set_xlabel(length_label("x", unit))
    ax.set_ylabel(length_label("y", unit))
    if result.regions is None:
        ax.set_title("no force-closure grasp (value 0)" + _gripper_title(result))
        leg = _legend_below(ax, grey[:1]) if legend and grey else None
        ax.autoscale_view()
        return ICRPlot(ax=ax, object=patches, regions=(), cones=(), legend=leg, unreachable=grey)
    lines, cones = _draw_regions(
        ax, obj, result, colours, region_style, cone_style if show_cones else None, unit
    )
    _clip_to_object(ax, cones, patches)
    leg = _legend_below(ax, [*lines, *grey[:1]]) if legend else None
    ax.set_title(
        f"{result.criterion} criterion, half-angle {result.half_angle_deg:.4g}°, "
        f"value {_with_unit(f'{result.value:.6g}', unit, _power(result))}" + _gripper_title(result)
    )
    ax.autoscale_view()
    return ICRPlot(
        ax=ax,
        object=patches,
        regions=tuple(lines),
        cones=tuple(cones),
        legend=leg,
        unreachable=grey,
    )


def _draw_regions(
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
            label=f"finger {k + 1}: ring {reg.ring}, "
            f"length {_with_unit(f'{reg.length:.4g}', unit)}",
        )
        lines.append(line)
        if cone_style is not None:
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
    return lines, cones


# ---------------------------------------------------------------- plot_three_finger


def plot_three_finger(
    result: ThreeFingerICR,
    ax: Axes | None = None,
    *,
    show_cones: bool = True,
    colors: Sequence[Any] | None = None,
    object_kw: Mapping[str, Any] | None = None,
    region_kw: Mapping[str, Any] | None = None,
    cone_kw: Mapping[str, Any] | None = None,
    unreachable_kw: Mapping[str, Any] | None = None,
    legend: bool = True,
    unit: str | None = None,
) -> ICRPlot:
    """Draw an object with its three-finger contact regions, their friction cones and bounds.

    Parameters
    ----------
    result : ThreeFingerICR
        A result of :func:`icropt.three_finger_icr`; its ``geometry`` is the
        object drawn.
    ax : matplotlib.axes.Axes, optional
        Where to draw; by default a new figure's axes (``pyplot.subplots()``).
    show_cones : bool
        Draw each finger's friction cone (half-angle ``result.half_angle_deg``,
        along the inward normal) at both ends of its region.
    colors : (colour, colour, colour), optional
        Fingers 1, 2 and 3's colours (regions and cones); default
        :data:`THREE_FINGER_COLOURS`.
    object_kw, region_kw, cone_kw, unreachable_kw : dict, optional
        matplotlib properties laid over the defaults, as for :func:`plot_icr`.
    legend : bool
        Add the legend naming the three regions (and the unreachable
        boundary), below the axes.
    unit : str, optional
        The object's length unit, as for :func:`plot_icr`: in the axis labels,
        the regions' lengths and the bounds. None: the axes say "units of the
        input".

    Returns
    -------
    ICRPlot
        The axes and the artists drawn, as for :func:`plot_icr`: the object,
        the three regions in finger order, two cones per region (at its
        start, then at its end), the unreachable boundary, the legend. The
        title gives the half-angle, the certified lower bound, the upper
        bound, the gap (absolute and relative) and why the search stopped
        (``result.status``).

    Raises
    ------
    icropt.errors.ParameterError
        If ``result`` is not a three-finger result with its geometry, or for
        a bad colour or style dictionary.

    Notes
    -----
    O(n) artists for an object of n vertices. A result without regions
    (``lower`` 0) draws the object alone, titled with its upper bound and
    status. Every region drawn is certified: each contact triple of the
    three is force closure (``docs/three-finger.md``).

    References
    ----------
    .. [1] B. Mishra, J. Schwartz, M. Sharir, "On the existence and synthesis
       of multifinger positive grips", Algorithmica 2(4), 1987.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> import icropt
    >>> res = icropt.three_finger_icr(icropt.shapes.regular_polygon(4), 20, time_limit=0.5)
    >>> drawn = icropt.plot_three_finger(res)
    >>> len(drawn.regions), len(drawn.cones)
    (3, 6)
    >>> plt.close(drawn.ax.figure)
    """
    from .three_finger import ThreeFingerICR

    if not isinstance(result, ThreeFingerICR):
        raise ParameterError(
            "plot_three_finger draws a ThreeFingerICR (from three_finger_icr); got "
            f"{type(result).__name__} (plot_icr draws two-finger results)"
        )
    if result.geometry is None:
        raise ParameterError("plot_three_finger needs a result with its geometry")
    colours = _check_colours(colors, THREE_FINGER_COLOURS)
    unit = check_unit(unit)
    object_style, region_style, cone_style, unreachable_style = _outline_styles(
        object_kw, region_kw, cone_kw, unreachable_kw, cone_alpha=0.35
    )
    from .geometry import grasp_object

    ax = _new_axes(ax)
    obj = grasp_object(result.geometry)
    patches = _fill_polygons(ax, obj.geometry, **object_style)
    grey = _draw_unreachable(ax, obj, result, unreachable_style)
    ax.set_aspect("equal")
    ax.set_xlabel(length_label("x", unit))
    ax.set_ylabel(length_label("y", unit))
    bounds = (
        f"upper bound {_with_unit(f'{result.upper:.6g}', unit)}, "
        f"gap {_with_unit(f'{result.gap:.3g}', unit)} ({100 * result.rel_gap:.3g} %), "
        f"stopped: {result.status}"
    )
    head = f"three fingers, half-angle {result.half_angle_deg:.4g}°:"
    if result.regions is None:
        ax.set_title(f"{head} no regions certified\n{bounds}" + _gripper_title(result))
        leg = _legend_below(ax, grey[:1]) if legend and grey else None
        ax.autoscale_view()
        return ICRPlot(ax=ax, object=patches, regions=(), cones=(), legend=leg, unreachable=grey)
    lines, cones = _draw_regions(
        ax, obj, result, colours, region_style, cone_style if show_cones else None, unit
    )
    _clip_to_object(ax, cones, patches)
    leg = _legend_below(ax, [*lines, *grey[:1]], ncol=3) if legend else None
    ax.set_title(
        f"{head} certified lower bound {_with_unit(f'{result.lower:.6g}', unit)}\n{bounds}"
        + _gripper_title(result)
    )
    ax.autoscale_view()
    return ICRPlot(
        ax=ax,
        object=patches,
        regions=tuple(lines),
        cones=tuple(cones),
        legend=leg,
        unreachable=grey,
    )


def _outline_styles(object_kw, region_kw, cone_kw, unreachable_kw, cone_alpha: float):
    """The object's, regions', cones' and unreachable boundary's styles, defaults
    updated by the user's keywords (each checked, :func:`_style`)."""
    object_style = _style(
        {"facecolor": OBJECT_FACE, "edgecolor": OBJECT_EDGE, "linewidth": 1.2, "zorder": 1},
        object_kw,
        "object_kw",
    )
    region_style = _style(
        {"linewidth": 5, "solid_capstyle": "round", "zorder": 4}, region_kw, "region_kw"
    )
    cone_style = _style({"alpha": cone_alpha, "linewidth": 1.0, "zorder": 3}, cone_kw, "cone_kw")
    return object_style, region_style, cone_style, _unreachable_style(unreachable_kw)


def _legend_below(ax: Axes, handles, **kw):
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


# ---------------------------------------------------------------- plot_alternatives


def _result_first(geometry, result):
    """``(geometry, result)`` of :func:`plot_configuration_space`, a result given first
    (``plot_configuration_space(res)``, as ``plot_icr(res)``) moved to ``result``."""
    from .results import ICR

    if result is not None and not isinstance(result, ICR):
        raise ParameterError(
            f"result must be an ICR (from optimal_icr or top_icrs); got {type(result).__name__}"
        )
    if isinstance(geometry, ICR):
        if result is not None and result is not geometry:
            raise ParameterError(
                "plot_configuration_space got a result first and another as result=; "
                "pass one: plot_configuration_space(result=res)"
            )
        return None, geometry
    if type(geometry).__name__ == "ThreeFingerICR":
        raise ParameterError(
            "plot_configuration_space draws a two-finger result's configuration space; "
            "a ThreeFingerICR has none: draw it with plot_result"
        )
    if isinstance(geometry, (list, tuple)) and geometry and isinstance(geometry[0], ICR):
        raise ParameterError(
            "plot_configuration_space got a sequence of results first; pass them as "
            "alternatives= (and a result as result=)"
        )
    return geometry, result


def _check_results(results, name: str) -> tuple:
    """``results`` as a non-empty tuple of found ICRs of one object."""
    from .results import ICR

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


def _check_colour_pairs(colors) -> tuple:
    if colors is None:
        return ALTERNATIVE_COLOURS
    from matplotlib.colors import is_color_like

    try:
        pairs = tuple(tuple(c) if not isinstance(c, str) else (c,) for c in colors)
    except TypeError:
        pairs = ()
    if (
        isinstance(colors, str)
        or not pairs
        or not all(len(p) == 2 and all(is_color_like(c) for c in p) for p in pairs)
    ):
        raise ParameterError(
            f"colors must be a sequence of pairs of matplotlib colours; got {colors!r}"
        )
    return pairs


def _midpoint(obj, reg) -> tuple[np.ndarray, np.ndarray]:
    """A region's midpoint (input coordinates) and the inward normal there."""
    ring = obj.rings[reg.ring]
    p, nrm = ring.point_at(np.array([np.mod(reg.start + 0.5 * reg.length, ring.length)]))
    return obj.to_input(p)[0], nrm[0]


def plot_alternatives(
    results: Sequence[ICR],
    ax: Axes | None = None,
    *,
    show_cones: bool = False,
    colors: Sequence[Sequence[Any]] | None = None,
    object_kw: Mapping[str, Any] | None = None,
    region_kw: Mapping[str, Any] | None = None,
    cone_kw: Mapping[str, Any] | None = None,
    unreachable_kw: Mapping[str, Any] | None = None,
    label_kw: Mapping[str, Any] | None = None,
    legend: bool = True,
    unit: str | None = None,
) -> AlternativesPlot:
    """Draw alternative grasp sites (:func:`icropt.top_icrs`), numbered, on their object.

    Parameters
    ----------
    results : sequence of ICR
        Results of one object, in order (``top_icrs``'s tuple); each must
        have regions.
    ax : matplotlib.axes.Axes, optional
        Where to draw; by default a new figure's axes.
    show_cones : bool
        Draw the friction cones at both ends of every region.
    colors : sequence of (colour, colour), optional
        Finger 1's and finger 2's colour of alternative 1, 2, ..., taken in
        turn; default :data:`ALTERNATIVE_COLOURS`.
    object_kw, region_kw, cone_kw, unreachable_kw : dict, optional
        matplotlib properties as for :func:`plot_icr`.
    label_kw : dict, optional
        Properties of the number labels (``Axes.text``, e.g. ``{"fontsize": 12}``).
    legend : bool
        Add a legend below the axes: each alternative's number and value.
    unit : str, optional
        The object's length unit, as for :func:`plot_icr`.

    Returns
    -------
    AlternativesPlot
        The object, the unreachable boundary of the first result (the same
        for all: it depends on the object and the radius only), alternative k's
        two regions in its colour pair, and the number k beside each region's
        midpoint, outside the material.

    Raises
    ------
    icropt.errors.ParameterError
        If ``results`` is empty, holds something else than found ICRs of one
        object, or for a bad colour or style dictionary.

    Notes
    -----
    O(n + k) artists for an object of n vertices and k alternatives.

    Examples
    --------
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> import icropt
    >>> sites = icropt.top_icrs("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 3, certify=False)
    >>> drawn = icropt.plotting.plot_alternatives(sites)
    >>> len(drawn.regions), [t.get_text() for t in drawn.labels[2]]
    (3, ['3', '3'])
    >>> plt.close(drawn.ax.figure)
    """
    results = _check_results(results, "results")
    pairs = _check_colour_pairs(colors)
    unit = check_unit(unit)
    object_style, region_style, cone_style, unreachable_style = _outline_styles(
        object_kw, region_kw, cone_kw, unreachable_kw, cone_alpha=0.3
    )
    label_style = _style(
        {"fontsize": "small", "ha": "center", "va": "center", "zorder": 6}, label_kw, "label_kw"
    )
    from matplotlib.legend_handler import HandlerTuple

    from .geometry import grasp_object

    first = results[0]
    ax = _new_axes(ax)
    obj = grasp_object(first.geometry)
    patches = _fill_polygons(ax, obj.geometry, **object_style)
    grey = _draw_unreachable(ax, obj, first, unreachable_style)
    alpha = np.deg2rad(first.half_angle_deg)
    size = CONE_SIZE * obj.scale
    regions, labels, cones, handles = [], [], [], []
    for k, res in enumerate(results):
        colours = pairs[k % len(pairs)]
        pair, texts = [], []
        for f, reg in enumerate(res.regions):
            pts = np.asarray(reg.points, dtype=float)
            (line,) = ax.plot(pts[:, 0], pts[:, 1], **{"color": colours[f], **region_style})
            pair.append(line)
            mid, nrm = _midpoint(obj, reg)
            at = mid - LABEL_OFFSET * obj.scale * nrm  # outside the material
            box = {"boxstyle": "round,pad=0.2", "facecolor": "white", "edgecolor": colours[f]}
            texts.append(ax.text(at[0], at[1], str(k + 1), **{"bbox": box, **label_style}))
            if show_cones and reg.normals is not None:
                style = {"facecolor": colours[f], "edgecolor": colours[f], **cone_style}
                for apex, n in zip((pts[0], pts[-1]), reg.normals, strict=True):
                    cones.append(_cone(ax, apex, n, alpha, size, style))
        regions.append(tuple(pair))
        labels.append(tuple(texts))
        value = _with_unit(f"{res.value:.4g}", unit, _power(res))
        handles.append((tuple(pair), f"{k + 1}: value {value}"))
    _clip_to_object(ax, cones, patches)
    leg = None
    if legend:
        entries = [h for h, _ in handles] + list(grey[:1])
        names = [t for _, t in handles] + [g.get_label() for g in grey[:1]]
        leg = _legend_below(
            ax,
            entries,
            labels=names,
            handler_map={tuple: HandlerTuple(ndivide=None)},
            ncol=min(3, len(entries)),
        )
    # the labels sit outside the outline: keep them inside the view
    ax.update_datalim([t.get_position() for pair in labels for t in pair])
    n = len(results)
    ax.set_title(
        f"{n} grasp site{'s' if n != 1 else ''}, {first.criterion} criterion, half-angle "
        f"{first.half_angle_deg:.4g}°" + _gripper_title(first)
    )
    ax.set_aspect("equal")
    ax.set_xlabel(length_label("x", unit))
    ax.set_ylabel(length_label("y", unit))
    ax.autoscale_view()
    _separate_labels(ax, [t for pair in labels for t in pair])
    return AlternativesPlot(
        ax=ax,
        object=patches,
        regions=tuple(regions),
        labels=tuple(labels),
        cones=tuple(cones),
        unreachable=grey,
        legend=leg,
    )


# ---------------------------------------------------------------- the width limit in (u, u')


def _box_min_distance(D, t1, t2, l1, l2) -> np.ndarray:
    """Smallest ``|D + s t1 - s' t2|`` over ``[0, l1] x [0, l2]``, per cell, (k,).

    The function is convex: its minimum is 0 where ``D + s t1 - s' t2 = 0``
    has a solution in the box, else on one of the box's four sides, where it
    is a one-dimensional convex quadratic (minimised by clamping).
    """
    best = np.full(D.shape[0], np.inf)
    for base, direction, length in (
        (D, t1, l1),  # s' = 0, s from 0 to l1
        (D - l2[:, None] * t2, t1, l1),  # s' = l2
        (D, -t2, l2),  # s = 0, s' from 0 to l2
        (D + l1[:, None] * t1, -t2, l2),  # s = l1
    ):
        u = np.clip(-np.einsum("kd,kd->k", base, direction), 0.0, length)
        q = base + u[:, None] * direction
        best = np.minimum(best, np.hypot(q[:, 0], q[:, 1]))
    det = -t1[:, 0] * t2[:, 1] + t1[:, 1] * t2[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        # s t1 - s' t2 = -D by Cramer's rule
        s = (-D[:, 0] * -t2[:, 1] + t2[:, 0] * -D[:, 1]) / det
        s2 = (t1[:, 0] * -D[:, 1] - t1[:, 1] * -D[:, 0]) / det
    inside = (det != 0) & (s >= 0) & (s <= l1) & (s2 >= 0) & (s2 <= l2)
    return np.where(inside, 0.0, best)


def _cell_curves(D, t1, t2, l1, l2, width: float, n: int) -> list[np.ndarray]:
    """The level set ``|D + s t1 - s' t2| = width`` in one cell ``[0, l1] x [0, l2]``.

    Non-parallel edges: ``q = D + s t1 - s' t2`` is an invertible affine map
    of ``(s, s')``, and the level set is the preimage of the circle
    ``|q| = width`` (an ellipse). The circle meets the cell's image, a
    parallelogram, in arcs between the points where it crosses the
    parallelogram's sides (roots of a quadratic per side); each arc inside is
    sampled at ``n`` angles from one crossing to the next, so every point
    returned lies on the curve. Parallel edges: two lines, clipped by shapely.
    Returns polylines in ``(s, s')``.
    """
    M = np.column_stack([t1, -t2])
    det = float(M[0, 0] * M[1, 1] - M[0, 1] * M[1, 0])
    if abs(det) > 1e-12:
        cross = []
        for q0, d, length in (
            (D, t1, l1),
            (D - l2 * t2, t1, l1),
            (D, -t2, l2),
            (D + l1 * t1, -t2, l2),
        ):
            b = float(np.dot(q0, d))
            c = float(np.dot(q0, q0)) - width * width
            disc = b * b - c
            if disc < 0:
                continue
            root = np.sqrt(disc)
            for u in (-b - root, -b + root):
                if 0.0 <= u <= length:
                    q = q0 + u * d
                    cross.append(float(np.arctan2(q[1], q[0])))
        Minv = np.linalg.inv(M)

        def to_cell(theta):
            q = width * np.column_stack([np.cos(theta), np.sin(theta)])
            return (Minv @ (q - D).T).T

        def inside(theta) -> bool:
            st = to_cell(np.array([theta]))[0]
            return bool(0.0 <= st[0] <= l1 and 0.0 <= st[1] <= l2)

        if not cross:
            # the circle lies wholly inside the parallelogram, or wholly outside
            return [to_cell(np.linspace(-np.pi, np.pi, 4 * n))] if inside(0.0) else []
        angles = np.sort(np.array(cross))
        out = []
        for k, a in enumerate(angles):
            b = angles[k + 1] if k + 1 < len(angles) else angles[0] + 2 * np.pi
            if b - a <= 0.0 or not inside(0.5 * (a + b)):
                continue
            out.append(to_cell(np.linspace(a, b, n)))
        return out
    # parallel: t2 = sigma t1, |q|^2 = h^2 + (c + s - sigma s')^2
    sigma = float(np.sign(np.dot(t1, t2)))
    nrm = np.array([-t1[1], t1[0]])
    h, c = float(np.dot(D, nrm)), float(np.dot(D, t1))
    if width <= abs(h):
        return []
    r = np.sqrt(width * width - h * h)
    reach = l1 + l2 + abs(c) + r + 1.0
    cell = box(0.0, 0.0, l1, l2)
    out = []
    for rho in (r, -r):
        # c + s - sigma s' = rho  <=>  s' = sigma (c + s - rho)
        s = np.array([-reach, reach])
        piece = shapely.LineString(np.column_stack([s, sigma * (c + s - rho)])).intersection(cell)
        out.extend(
            np.asarray(seg.coords)
            for seg in shapely.get_parts(piece)
            if seg.geom_type == "LineString" and not seg.is_empty
        )
    return out


def width_limit_curve(geometry, rings: Sequence[int] = (0, 0), max_width: float = 1.0):
    """The curve ``|p(u) - p'(u')| = max_width`` over a ring pair's domain.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like or GraspObject
        The object.
    rings : (int, int)
        Finger 1's ring (``u``) and finger 2's ring (``u'``).
    max_width : float
        The opening limit W, > 0.

    Returns
    -------
    shapely MultiLineString
        The curve in ``(u, u')`` over ``[0, L] x [0, L']``, empty when no
        contact pair is exactly W apart: on one side of it the contacts are
        within W, on the other beyond.

    Raises
    ------
    icropt.errors.ParameterError
        For a bad ring pair or width.

    Notes
    -----
    Exact per cell: in the cell of edges ``(i, j)`` the contacts are
    ``p = v_i + s t_i`` and ``p' = v'_j + s' t'_j``, and ``p - p'`` is an
    affine map of ``(s, s')``, so the curve is the preimage of a circle of
    radius W (an ellipse; two lines for parallel edges). Its points are
    computed in closed form: where the circle crosses the cell's sides (a
    quadratic per side), and :data:`WIDTH_CURVE_POINTS` angles along each arc
    in between, so every vertex of the polyline lies on the curve. Only cells whose
    largest distance (at a corner, by convexity) exceeds W and whose smallest
    is below it are visited: O(n n') for the corners, then time in proportion
    to the cells the curve crosses.

    Examples
    --------
    >>> import icropt
    >>> from icropt.plotting import width_limit_curve
    >>> curve = width_limit_curve("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", (0, 0), 1.5)
    >>> curve.is_empty, curve.bounds[2] <= 6.0
    (False, True)
    """
    from .force_closure import real_number
    from .geometry import GraspObject, grasp_object

    W = real_number("max_width", max_width)
    if not np.isfinite(W) or W <= 0:
        raise ParameterError(f"max_width must be a finite length > 0; got {max_width!r}")
    obj = geometry if isinstance(geometry, GraspObject) else grasp_object(geometry)
    try:
        r1, r2 = (int(r) for r in rings)
    except (TypeError, ValueError):
        raise ParameterError(f"rings must be a pair of ring numbers; got {rings!r}") from None
    if not (0 <= r1 < len(obj.rings) and 0 <= r2 < len(obj.rings)):
        raise ParameterError(
            f"rings must hold ring numbers in 0..{len(obj.rings) - 1}; got {rings!r}"
        )
    ring1, ring2 = obj.rings[r1], obj.rings[r2]
    n1, n2 = ring1.n, ring2.n
    parts = []
    step = max(1, WIDTH_CURVE_BLOCK // max(n2, 1))
    for i0 in range(0, n1, step):
        i = np.repeat(np.arange(i0, min(n1, i0 + step)), n2)
        j = np.tile(np.arange(n2), len(i) // n2)
        D = ring1.vertices[i] - ring2.vertices[j]
        t1, t2 = ring1.tangents[i], ring2.tangents[j]
        l1, l2 = ring1.edge_lengths[i], ring2.edge_lengths[j]
        far = np.zeros(len(i))
        for a, b in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)):
            q = D + (a * l1)[:, None] * t1 - (b * l2)[:, None] * t2
            far = np.maximum(far, np.hypot(q[:, 0], q[:, 1]))
        near = _box_min_distance(D, t1, t2, l1, l2)
        for k in np.flatnonzero((far > W) & (near < W)):
            x0, y0 = ring1.arc[i[k]], ring2.arc[j[k]]
            for line in _cell_curves(D[k], t1[k], t2[k], l1[k], l2[k], W, WIDTH_CURVE_POINTS):
                # clip rounding: the cell's own box, exactly
                xy = np.column_stack(
                    [np.clip(line[:, 0], 0.0, l1[k]), np.clip(line[:, 1], 0.0, l2[k])]
                )
                parts.append(shapely.LineString(xy + (x0, y0)))
    return shapely.MultiLineString(parts) if parts else shapely.MultiLineString()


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


def _band_pieces(intervals, ring: int, period: float) -> list[tuple[float, float]]:
    """The stretches of ``intervals`` on ``ring``, wrapped into ``[0, period]``."""
    out = []
    for iv in intervals:
        if iv.ring == ring:
            out.extend(_wrapped(float(iv.start), float(iv.length), period))
    return out


def _draw_cspace(
    ax,
    G,
    ring1,
    ring2,
    pieces,
    window,
    *,
    grid,
    g_style,
    grid_style,
    rect_style,
    curve=None,
    width_style=None,
    bands=((), ()),
    band_style=None,
    others=(),
):
    """G, the legible vertex lines, the rectangle pieces, the gripper's limits and the
    other alternatives' rectangles over ``window`` (x0, x1, y0, y1)."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Rectangle

    x0, x1, y0, y1 = window
    L1, L2 = ring1.length, ring2.length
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
    grey = []
    along_u, along_v = bands
    for a, b in along_u:
        grey.append(Rectangle((a, 0.0), b - a, L2, **band_style))
    for a, b in along_v:
        grey.append(Rectangle((0.0, a), L1, b - a, **band_style))
    for k, patch in enumerate(grey):
        if k == 0:
            patch.set_label(band_style.get("label", "unreachable"))
        else:
            patch.set_label("_nolegend_")
        ax.add_patch(patch)
    lc = None
    if curve is not None and not curve.is_empty:
        segs = [np.asarray(line.coords) for line in shapely.get_parts(curve)]
        lc = LineCollection(segs, **width_style)
        ax.add_collection(lc)
    rects = []
    for k, (a0, b0, a1, b1) in enumerate(pieces):
        patch = Rectangle(
            (a0, b0), a1 - a0, b1 - b0, **rect_style, label="ICR" if k == 0 else "_nolegend_"
        )
        ax.add_patch(patch)
        rects.append(patch)
    alt_rects, labels = [tuple(rects)], []
    for _number, other_pieces, style in others:
        drawn = []
        for a0, b0, a1, b1 in other_pieces:
            patch = Rectangle((a0, b0), a1 - a0, b1 - b0, **style, label="_nolegend_")
            ax.add_patch(patch)
            drawn.append(patch)
        alt_rects.append(tuple(drawn))
    for number, other_pieces, style in ((1, pieces, rect_style), *others):
        if not other_pieces or not others:
            continue
        a0, b0, a1, b1 = max(other_pieces, key=lambda r: (r[2] - r[0]) * (r[3] - r[1]))
        box_style = {
            "boxstyle": "round,pad=0.15",
            "facecolor": "white",
            "edgecolor": style.get("edgecolor", RECT_EDGE),
            "alpha": 0.9,
        }
        labels.append(
            ax.text(
                0.5 * (a0 + a1),
                0.5 * (b0 + b1),
                str(number),
                ha="center",
                va="center",
                fontsize="x-small",
                zorder=6,
                bbox=box_style,
                clip_on=True,
            )
        )
    return g, tuple(grids), tuple(rects), lc, tuple(grey), tuple(alt_rects), tuple(labels)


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
    geometry: ICR | Any = None,
    rings: Sequence[int] | None = None,
    result: ICR | None = None,
    ax: Axes | None = None,
    *,
    half_angle_deg: float | None = None,
    mu: float | None = None,
    mode: Mode | None = None,
    inset: bool | str = False,
    grid: bool | str = "auto",
    g_kw: Mapping[str, Any] | None = None,
    grid_kw: Mapping[str, Any] | None = None,
    rect_kw: Mapping[str, Any] | None = None,
    alternatives: Sequence[ICR] | None = None,
    max_width: float | None = None,
    finger_radius: float | None = None,
    width_kw: Mapping[str, Any] | None = None,
    unreachable_kw: Mapping[str, Any] | None = None,
    legend: bool = True,
    unit: str | None = None,
) -> ConfigurationSpacePlot:
    """Draw the graspable set G of a ring pair, its edge grid and a result's rectangle.

    Parameters
    ----------
    geometry : ICR, shapely (Multi)Polygon, str, dict, (N, 2) array_like or GraspObject
        The object (anything :func:`icropt.optimal_icr` accepts); None takes
        ``result.geometry``. A result here is ``result`` (as :func:`plot_icr`
        takes it first): ``plot_configuration_space(res)`` is
        ``plot_configuration_space(result=res)``.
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
    alternatives : sequence of ICR, optional
        Results of :func:`icropt.top_icrs` for this object: every one whose
        regions lie on ``rings`` has its rectangle outlined in its colour
        (:data:`ALTERNATIVE_COLOURS`) and numbered. ``result`` defaults to
        the first.
    max_width : float, optional
        Draw the opening limit, the curve ``|p(u) - p'(u')| = max_width``
        (:func:`width_limit_curve`); default ``result.max_width``.
    finger_radius : float, optional
        Shade the bands where ``u`` or ``u'`` lies on boundary a fingertip of
        this radius cannot reach (:func:`icropt.reach.unreachable_intervals`);
        default: the bands of ``result.unreachable``.
    width_kw, unreachable_kw : dict, optional
        matplotlib properties of the width curve's ``LineCollection`` and of
        the bands' ``Rectangle`` patches.
    legend : bool
        Name the width limit and the bands in a legend below the axes (when
        either is drawn).
    unit : str, optional
        The object's length unit, in the axis labels (arc lengths); None:
        "units of the input".

    Returns
    -------
    ConfigurationSpacePlot
        The axes over ``[0, L] x [0, L']`` and the artists drawn: G filled,
        the grid lines, the rectangle's pieces with a thick outline, the width
        limit's curve (dashed), the unreachable bands (grey), the alternatives'
        rectangles and numbers, and the inset with its own artists.

    Raises
    ------
    icropt.errors.ICRError
        For an invalid object, ring pair or parameter (see
        :func:`icropt.graspable_set`).
    icropt.errors.ParameterError
        For ``inset=True`` without a rectangle on ``rings``, or a bad ``inset``,
        ``grid``, ``alternatives``, ``max_width``, ``finger_radius`` or style
        dictionary.

    Notes
    -----
    G is computed once by :func:`icropt.graspable_set` (its cost dominates)
    and drawn in both the main view and the inset. Each grid cell is one edge
    pair ``(E_i, E'_j)``. The axes keep equal aspect unless one ring is more
    than three times as long as the other. When both fingers share a ring, G
    is symmetric about the diagonal ``u = u'``. The inset goes to the corner
    of the four that hides none of its window and the least of G.

    G itself ignores the gripper options: the width limit and the bands show
    which part of it a gripper of that opening and fingertip radius can use
    (contacts on the near side of the curve, outside the bands). The curve is
    exact per cell (see :func:`width_limit_curve`), not a contour of samples.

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

    With the gripper options, the width limit and the unreachable bands:

    >>> res = icropt.optimal_icr(rect, max_width=1.5, finger_radius=0.1, certify=False)
    >>> drawn = icropt.plot_configuration_space(res)  # the result first, as plot_icr(res)
    >>> drawn.width_limit is not None, len(drawn.unreachable)
    (True, 0)
    >>> plt.close(drawn.ax.figure)
    """
    if inset not in (True, False, "auto"):
        raise ParameterError(f"inset must be True, False or 'auto'; got {inset!r}")
    if grid not in (True, False, "auto"):
        raise ParameterError(f"grid must be True, False or 'auto'; got {grid!r}")
    unit = check_unit(unit)
    g_style = _style(
        {"facecolor": G_FACE, "edgecolor": G_EDGE, "linewidth": 0.8, "zorder": 2}, g_kw, "g_kw"
    )
    grid_style = _style(
        {"colors": GRID_COLOUR, "linewidths": 0.5, "alpha": 0.8, "zorder": 1}, grid_kw, "grid_kw"
    )
    rect_style = _style(
        {"fill": False, "edgecolor": RECT_EDGE, "linewidth": 2.5, "zorder": 4}, rect_kw, "rect_kw"
    )
    width_style = _style(
        {"colors": WIDTH_COLOUR, "linewidths": 1.6, "linestyles": "--", "zorder": 3.5},
        width_kw,
        "width_kw",
    )
    band_style = _style(
        {"facecolor": UNREACHABLE_COLOUR, "edgecolor": "none", "alpha": 0.35, "zorder": 3},
        unreachable_kw,
        "unreachable_kw",
    )
    from .api import graspable_set
    from .geometry import grasp_object

    geometry, result = _result_first(geometry, result)
    if alternatives is not None:
        alternatives = _check_results(alternatives, "alternatives")
        if result is None:
            result = alternatives[0]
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
    # the gripper: the opening limit's curve and the unreachable bands
    if max_width is None and result is not None:
        max_width = result.max_width
    curve = None if max_width is None else width_limit_curve(obj, (r1, r2), max_width)
    unreachable = ()
    radius = None
    if finger_radius is not None:
        from . import allowed as allowed_sets
        from .reach import unreachable_intervals

        arrays = unreachable_intervals(obj, finger_radius)  # checks the value
        radius = float(finger_radius) or None
        if radius:
            unreachable = allowed_sets.as_boundary_intervals(obj, arrays)
    elif result is not None:
        unreachable, radius = tuple(result.unreachable), result.finger_radius
    bands = (_band_pieces(unreachable, r1, L1), _band_pieces(unreachable, r2, L2))
    if radius:
        band_style = {"label": f"unreachable (fingertip radius {radius:.4g})", **band_style}
    if curve is not None:
        width_style = {
            "label": f"|p(u) - p'(u')| = {_with_unit(f'{max_width:.4g}', unit)} (max width)",
            **width_style,
        }
    others = []
    for k, alt in enumerate(alternatives or ()):
        if k == 0:
            continue
        colour = ALTERNATIVE_COLOURS[k % len(ALTERNATIVE_COLOURS)][0]
        style = {**rect_style, "edgecolor": colour, "linewidth": 1.8}
        others.append((k + 1, _rectangle_pieces(alt.regions, r1, r2, L1, L2), style))

    ax = _new_axes(ax)
    ratio = max(L1, L2) / min(L1, L2)
    ax.set_aspect("equal" if ratio <= 3 else "auto")
    styles = dict(
        grid=grid,
        g_style=g_style,
        grid_style=grid_style,
        rect_style=rect_style,
        curve=curve,
        width_style=width_style,
        bands=bands,
        band_style=band_style,
        others=others,
    )
    g, grids, rects, lc, grey, alt_rects, labels = _draw_cspace(
        ax, G, ring1, ring2, pieces, (0.0, L1, 0.0, L2), **styles
    )
    ax.set_xlabel(length_label(f"u, finger 1 on ring {r1}", unit))
    ax.set_ylabel(length_label(f"u', finger 2 on ring {r2}", unit))
    friction = f"mu {mu:.4g}" if mu is not None else f"half-angle {half_angle_deg:.4g}°"
    extra = "" if mode == "both" else f", {mode}"
    ax.set_title(f"graspable set G, rings ({r1}, {r2}), {friction}{extra}")
    leg = None
    handles = ([lc] if lc is not None else []) + list(grey[:1])
    if legend and handles:
        leg = _legend_below(ax, handles, ncol=1)
    _separate_labels(ax, labels)

    zoom, indicator = None, None
    if pieces:
        *window, rel = _inset_window(pieces, L1, L2)
        if inset is True or (inset == "auto" and rel < INSET_THRESHOLD):
            fx, fy = _inset_corner(G, window, L1, L2)
            iax = ax.inset_axes([fx, fy, INSET_SIZE, INSET_SIZE])
            iax.set_facecolor("white")
            ig, igrids, irects, ilc, igrey, _, ilabels = _draw_cspace(
                iax, G, ring1, ring2, pieces, window, **{**styles, "others": ()}
            )
            # no tick labels: they would collide with the main plot's; its axes give the scale
            iax.tick_params(labelbottom=False, labelleft=False, length=0)
            indicator = ax.indicate_inset_zoom(iax, edgecolor="black", alpha=0.8)
            zoom = ConfigurationSpacePlot(
                ax=iax,
                rings=(r1, r2),
                graspable_set=G,
                g=ig,
                grid=igrids,
                rectangle=irects,
                width_limit=ilc,
                unreachable=igrey,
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
        width_limit=lc,
        unreachable=grey,
        alternatives=alt_rects if alternatives is not None else (),
        labels=labels,
        legend=leg,
    )


# ---------------------------------------------------------------- plot_result


def _panel_width(width: float, height: float, lo: float = 0.6, hi: float = 2.0) -> float:
    ratio = width / height if width > 0 and height > 0 else 1.0
    return min(max(ratio, lo), hi)


def plot_result(
    result: ICR | Sequence[ICR],
    fig: Figure | None = None,
    *,
    inset: bool | str = "auto",
    figsize: tuple[float, float] | None = None,
    icr_kw: Mapping[str, Any] | None = None,
    configuration_space_kw: Mapping[str, Any] | None = None,
    unit: str | None = None,
) -> ResultPlot:
    """Draw the picture ``icropt solve --plot`` writes: the object beside G.

    Parameters
    ----------
    result : ICR or sequence of ICR
        A result of :func:`icropt.optimal_icr`, with its geometry; or the
        results of :func:`icropt.top_icrs` (at least one), drawn numbered
        (:func:`plot_alternatives`) beside G of the first one's ring pair with
        every alternative's rectangle on it.
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw into, e.g. ``matplotlib.figure.Figure()`` to
        stay off pyplot; by default a new pyplot figure with
        ``layout="constrained"``. Its size is set to ``figsize``.
    inset : bool or "auto"
        The configuration-space panel's inset (see
        :func:`plot_configuration_space`); "auto" magnifies small rectangles
        (and draws none for a sequence, where it would hide the others).
    figsize : (float, float), optional
        Width and height in inches; default 6 inches high and as wide as the
        object's and the configuration space's proportions ask (at most 16).
    icr_kw, configuration_space_kw : dict, optional
        Further keywords of :func:`plot_icr` (of :func:`plot_alternatives` for
        a sequence) and :func:`plot_configuration_space` (e.g.
        ``{"show_cones": False}``, ``{"g_kw": {"facecolor": "gold"}}``).
    unit : str, optional
        The object's length unit (``"mm"``), in both panels (see
        :func:`plot_icr`); None: "units of the input".

    Returns
    -------
    ResultPlot
        The figure and both panels' :class:`ICRPlot` (or :class:`AlternativesPlot`)
        and :class:`ConfigurationSpacePlot`.

    Raises
    ------
    icropt.errors.ParameterError
        If ``result`` carries no geometry (or is an empty sequence), ``fig``
        already holds axes, or for a bad ``figsize`` or keyword.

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

    The alternatives of :func:`icropt.top_icrs`, numbered:

    >>> sites = icropt.top_icrs("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 3, certify=False)
    >>> drawn = icropt.plot_result(sites, Figure())
    >>> drawn.icr is None, len(drawn.alternatives.regions), len(drawn.configuration_space.labels)
    (True, 3, 3)
    """
    from .results import ICR
    from .three_finger import ThreeFingerICR

    if isinstance(result, ThreeFingerICR):
        raise ParameterError(
            "plot_result draws a two-finger result beside its configuration space; "
            "draw a three-finger result with plot_three_finger"
        )
    alternatives = None
    if not isinstance(result, ICR) and isinstance(result, (list, tuple)):
        alternatives = _check_results(result, "result")
        result = alternatives[0]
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
    unit = check_unit(unit)
    icr_kw = {"unit": unit, **(icr_kw or {})}
    cspace_kw = {"inset": inset, "unit": unit, **(configuration_space_kw or {})}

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
    if alternatives is not None:
        alt = plot_alternatives(alternatives, ax=left, **icr_kw)
        if inset == "auto" and "inset" not in (configuration_space_kw or {}):
            cspace_kw["inset"] = False  # it would hide the other alternatives' rectangles
        cspace = plot_configuration_space(
            result=result, ax=right, alternatives=alternatives, **cspace_kw
        )
        # the labels apart for the final layout (constrained layout moves the panels)
        fig.draw_without_rendering()
        _separate_labels(left, [t for pair in alt.labels for t in pair])
        _separate_labels(right, cspace.labels)
        return ResultPlot(figure=fig, icr=None, configuration_space=cspace, alternatives=alt)
    icr = plot_icr(result, ax=left, **icr_kw)
    cspace = plot_configuration_space(result=result, ax=right, **cspace_kw)
    return ResultPlot(figure=fig, icr=icr, configuration_space=cspace)
