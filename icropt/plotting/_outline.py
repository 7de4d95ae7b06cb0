"""Outline plots: :func:`plot_icr` (the object, two regions and their cones) and
:func:`plot_alternatives` (the grasp sites of :func:`icropt.top_icrs`, numbered).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ParameterError
from ._draw import (
    ICRPlot,
    check_results,
    clip_to_object,
    draw_cone,
    draw_regions,
    draw_unreachable,
    fill_polygons,
    gripper_title,
    legend_below,
    length_power,
    new_axes,
)
from ._labels import check_unit, length_label, separate_labels, with_unit
from ._three_finger import plot_three_finger
from .style import (
    ALTERNATIVE_COLOURS,
    CONE_SIZE,
    LABEL_OFFSET,
    check_colours,
    number_label_style,
    outline_styles,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.legend import Legend
    from matplotlib.lines import Line2D
    from matplotlib.patches import PathPatch, Wedge
    from matplotlib.text import Text

    from ..results import ICR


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
    from ..three_finger import ThreeFingerICR

    if isinstance(result, ThreeFingerICR):
        return plot_three_finger(
            result, ax, show_cones=show_cones, colors=colors, object_kw=object_kw,
            region_kw=region_kw, cone_kw=cone_kw, unreachable_kw=unreachable_kw, legend=legend,
            unit=unit,
        )  # fmt: skip
    if getattr(result, "geometry", None) is None:
        raise ParameterError("plot_icr needs a result with its geometry (from optimal_icr)")
    colours = check_colours(colors)
    unit = check_unit(unit)
    object_style, region_style, cone_style, unreachable_style = outline_styles(
        object_kw, region_kw, cone_kw, unreachable_kw, cone_alpha=0.35
    )
    from ..geometry import grasp_object

    ax = new_axes(ax)
    obj = grasp_object(result.geometry)
    patches = fill_polygons(ax, obj.geometry, **object_style)
    grey = draw_unreachable(ax, obj, result, unreachable_style)
    ax.set_aspect("equal")
    ax.set_xlabel(length_label("x", unit))
    ax.set_ylabel(length_label("y", unit))
    if result.regions is None:
        ax.set_title("no force-closure grasp (value 0)" + gripper_title(result))
        leg = legend_below(ax, grey[:1]) if legend and grey else None
        ax.autoscale_view()
        return ICRPlot(ax=ax, object=patches, regions=(), cones=(), legend=leg, unreachable=grey)
    lines, cones = draw_regions(
        ax, obj, result, colours, region_style, cone_style if show_cones else None, unit
    )
    clip_to_object(ax, cones, patches)
    leg = legend_below(ax, [*lines, *grey[:1]]) if legend else None
    ax.set_title(
        f"{result.criterion} criterion, half-angle {result.half_angle_deg:.4g}°, "
        f"value {with_unit(f'{result.value:.6g}', unit, length_power(result))}"
        + gripper_title(result)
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
    results = check_results(results, "results")
    pairs = _check_colour_pairs(colors)
    unit = check_unit(unit)
    object_style, region_style, cone_style, unreachable_style = outline_styles(
        object_kw, region_kw, cone_kw, unreachable_kw, cone_alpha=0.3
    )
    label_style = number_label_style(label_kw)
    from matplotlib.legend_handler import HandlerTuple

    from ..geometry import grasp_object

    first = results[0]
    ax = new_axes(ax)
    obj = grasp_object(first.geometry)
    patches = fill_polygons(ax, obj.geometry, **object_style)
    grey = draw_unreachable(ax, obj, first, unreachable_style)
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
                    cones.append(draw_cone(ax, apex, n, alpha, size, style))
        regions.append(tuple(pair))
        labels.append(tuple(texts))
        value = with_unit(f"{res.value:.4g}", unit, length_power(res))
        handles.append((tuple(pair), f"{k + 1}: value {value}"))
    clip_to_object(ax, cones, patches)
    leg = None
    if legend:
        entries = [h for h, _ in handles] + list(grey[:1])
        names = [t for _, t in handles] + [g.get_label() for g in grey[:1]]
        leg = legend_below(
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
        f"{first.half_angle_deg:.4g}°" + gripper_title(first)
    )
    ax.set_aspect("equal")
    ax.set_xlabel(length_label("x", unit))
    ax.set_ylabel(length_label("y", unit))
    ax.autoscale_view()
    separate_labels(ax, [t for pair in labels for t in pair])
    return AlternativesPlot(
        ax=ax,
        object=patches,
        regions=tuple(regions),
        labels=tuple(labels),
        cones=tuple(cones),
        unreachable=grey,
        legend=leg,
    )
