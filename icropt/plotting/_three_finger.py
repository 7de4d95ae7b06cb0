""":func:`plot_three_finger`: the three regions of :func:`icropt.three_finger_icr`
on the outline, with their bounds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from ..errors import ParameterError
from ._draw import (
    ICRPlot,
    clip_to_object,
    draw_regions,
    draw_unreachable,
    fill_polygons,
    gripper_title,
    legend_below,
    new_axes,
)
from ._labels import check_unit, length_label, with_unit
from .style import THREE_FINGER_COLOURS, check_colours, outline_styles

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from ..three_finger import ThreeFingerICR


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
    from ..three_finger import ThreeFingerICR

    if not isinstance(result, ThreeFingerICR):
        raise ParameterError(
            "plot_three_finger draws a ThreeFingerICR (from three_finger_icr); got "
            f"{type(result).__name__} (plot_icr draws two-finger results)"
        )
    if result.geometry is None:
        raise ParameterError("plot_three_finger needs a result with its geometry")
    colours = check_colours(colors, THREE_FINGER_COLOURS)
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
    bounds = (
        f"upper bound {with_unit(f'{result.upper:.6g}', unit)}, "
        f"gap {with_unit(f'{result.gap:.3g}', unit)} ({100 * result.rel_gap:.3g} %), "
        f"stopped: {result.status}"
    )
    head = f"three fingers, half-angle {result.half_angle_deg:.4g}°:"
    if result.regions is None:
        ax.set_title(f"{head} no regions certified\n{bounds}" + gripper_title(result))
        leg = legend_below(ax, grey[:1]) if legend and grey else None
        ax.autoscale_view()
        return ICRPlot(ax=ax, object=patches, regions=(), cones=(), legend=leg, unreachable=grey)
    lines, cones = draw_regions(
        ax, obj, result, colours, region_style, cone_style if show_cones else None, unit
    )
    clip_to_object(ax, cones, patches)
    leg = legend_below(ax, [*lines, *grey[:1]], ncol=3) if legend else None
    ax.set_title(
        f"{head} certified lower bound {with_unit(f'{result.lower:.6g}', unit)}\n{bounds}"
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
