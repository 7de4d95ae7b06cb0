""":func:`plot_configuration_space`: G of a ring pair over its domain, the grid of edge
pairs while legible, the result's rectangle (magnified in an inset when small), the
width limit's curve and the unreachable bands.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import box

from .._typing import Mode
from ..errors import ParameterError
from ..tolerances import WRAP_RTOL
from ..width import width_limit_curve
from ._draw import check_results, fill_polygons, legend_below, new_axes
from ._labels import check_unit, length_label, separate_labels, with_unit
from .style import (
    ALTERNATIVE_COLOURS,
    GRID_MIN_CELL_POINTS,
    INSET_CONTEXT,
    INSET_CORNERS,
    INSET_SIZE,
    INSET_THRESHOLD,
    RECT_EDGE,
    cspace_styles,
)

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.collections import LineCollection
    from matplotlib.legend import Legend
    from matplotlib.patches import PathPatch, Rectangle
    from matplotlib.text import Text

    from ..results import ICR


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


def _result_first(geometry, result):
    """``(geometry, result)`` of :func:`plot_configuration_space`, a result given first
    (``plot_configuration_space(res)``, as ``plot_icr(res)``) moved to ``result``."""
    from ..results import ICR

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


def _wrapped(start: float, length: float, period: float) -> list[tuple[float, float]]:
    """Pieces of ``[start, start + length]`` taken modulo ``period``, within [0, period]."""
    s = float(np.mod(start, period))
    e = s + length
    if e <= period * (1 + WRAP_RTOL):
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


@dataclass(frozen=True)
class _Scene:
    """What a configuration-space panel shows, the same in the main axes and the inset.

    ``pieces`` are the result's rectangle pieces, ``curve`` the width limit's
    curve (or None), ``bands`` the unreachable stretches along ``u`` and along
    ``u'``, ``others`` the other alternatives as ``(number, pieces, style)``.
    """

    G: Any
    ring1: Any
    ring2: Any
    pieces: list
    grid: Any
    g_style: dict
    grid_style: dict
    rect_style: dict
    curve: Any = None
    width_style: dict | None = None
    bands: tuple = ((), ())
    band_style: dict | None = None
    others: tuple = ()


@dataclass(frozen=True)
class _Drawn:
    """The artists :func:`_draw_cspace` drew (the fields of :class:`ConfigurationSpacePlot`)."""

    g: tuple
    grid: tuple
    rectangle: tuple
    width_limit: Any
    unreachable: tuple
    alternatives: tuple
    labels: tuple


def _draw_cspace(ax, scene: _Scene, window) -> _Drawn:
    """G, the legible vertex lines, the rectangle pieces, the gripper's limits and the
    other alternatives' rectangles of ``scene`` over ``window`` (x0, x1, y0, y1)."""
    from matplotlib.collections import LineCollection
    from matplotlib.patches import Rectangle

    G, ring1, ring2, pieces, grid = scene.G, scene.ring1, scene.ring2, scene.pieces, scene.grid
    g_style, grid_style, rect_style = scene.g_style, scene.grid_style, scene.rect_style
    curve, width_style, band_style, others = (
        scene.curve, scene.width_style, scene.band_style, scene.others
    )  # fmt: skip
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
    g = fill_polygons(ax, G, **g_style)
    grey = []
    along_u, along_v = scene.bands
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
    return _Drawn(
        g=g,
        grid=tuple(grids),
        rectangle=tuple(rects),
        width_limit=lc,
        unreachable=tuple(grey),
        alternatives=tuple(alt_rects),
        labels=tuple(labels),
    )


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
    for fx, fy in INSET_CORNERS:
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
    g_style, grid_style, rect_style, width_style, band_style = cspace_styles(
        g_kw, grid_kw, rect_kw, width_kw, unreachable_kw
    )
    from ..api import graspable_set
    from ..geometry import grasp_object

    geometry, result = _result_first(geometry, result)
    if alternatives is not None:
        alternatives = check_results(alternatives, "alternatives")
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
        from .. import allowed as allowed_sets
        from ..reach import unreachable_intervals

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
            "label": f"|p(u) - p'(u')| = {with_unit(f'{max_width:.4g}', unit)} (max width)",
            **width_style,
        }
    others = []
    for k, alt in enumerate(alternatives or ()):
        if k == 0:
            continue
        colour = ALTERNATIVE_COLOURS[k % len(ALTERNATIVE_COLOURS)][0]
        style = {**rect_style, "edgecolor": colour, "linewidth": 1.8}
        others.append((k + 1, _rectangle_pieces(alt.regions, r1, r2, L1, L2), style))

    ax = new_axes(ax)
    ratio = max(L1, L2) / min(L1, L2)
    ax.set_aspect("equal" if ratio <= 3 else "auto")
    scene = _Scene(
        G=G,
        ring1=ring1,
        ring2=ring2,
        pieces=pieces,
        grid=grid,
        g_style=g_style,
        grid_style=grid_style,
        rect_style=rect_style,
        curve=curve,
        width_style=width_style,
        bands=bands,
        band_style=band_style,
        others=tuple(others),
    )
    drawn = _draw_cspace(ax, scene, (0.0, L1, 0.0, L2))
    ax.set_xlabel(length_label(f"u, finger 1 on ring {r1}", unit))
    ax.set_ylabel(length_label(f"u', finger 2 on ring {r2}", unit))
    friction = f"mu {mu:.4g}" if mu is not None else f"half-angle {half_angle_deg:.4g}°"
    extra = "" if mode == "both" else f", {mode}"
    ax.set_title(f"graspable set G, rings ({r1}, {r2}), {friction}{extra}")
    leg = None
    lc = drawn.width_limit
    handles = ([lc] if lc is not None else []) + list(drawn.unreachable[:1])
    if legend and handles:
        leg = legend_below(ax, handles, ncol=1)
    separate_labels(ax, drawn.labels)

    zoom, indicator = None, None
    if pieces:
        *window, rel = _inset_window(pieces, L1, L2)
        if inset is True or (inset == "auto" and rel < INSET_THRESHOLD):
            fx, fy = _inset_corner(G, window, L1, L2)
            iax = ax.inset_axes([fx, fy, INSET_SIZE, INSET_SIZE])
            iax.set_facecolor("white")
            inner = _draw_cspace(iax, replace(scene, others=()), window)
            # no tick labels: they would collide with the main plot's; its axes give the scale
            iax.tick_params(labelbottom=False, labelleft=False, length=0)
            indicator = ax.indicate_inset_zoom(iax, edgecolor="black", alpha=0.8)
            zoom = ConfigurationSpacePlot(
                ax=iax,
                rings=(r1, r2),
                graspable_set=G,
                g=inner.g,
                grid=inner.grid,
                rectangle=inner.rectangle,
                width_limit=inner.width_limit,
                unreachable=inner.unreachable,
            )
    return ConfigurationSpacePlot(
        ax=ax,
        rings=(r1, r2),
        graspable_set=G,
        g=drawn.g,
        grid=drawn.grid,
        rectangle=drawn.rectangle,
        inset=zoom,
        indicator=indicator,
        width_limit=lc,
        unreachable=drawn.unreachable,
        alternatives=drawn.alternatives if alternatives is not None else (),
        labels=drawn.labels,
        legend=leg,
    )
