"""Pictures of ICRs: the object with its contact regions, and the configuration space.

:func:`plot_icr` draws the object, the two fingers' contact regions and their
friction cones; :func:`plot_configuration_space` draws the graspable set G of
a ring pair over its fundamental domain, the grid of edge pairs and, when a
result is given, its rectangle. Both draw into a given matplotlib ``Axes`` (or
a new figure's) and return it; neither calls ``pyplot.show()``.

matplotlib is imported only when a function is called, so ``import icropt``
stays light.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.polygon import orient

from .errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes

    from .results import ICR

__all__ = ["plot_icr", "plot_configuration_space", "FINGER_COLOURS"]

#: Colours of finger 1's and finger 2's regions (and cones, and rectangle).
FINGER_COLOURS = ("#d62728", "#1f77b4")
#: Fill and outline of the object.
OBJECT_FACE, OBJECT_EDGE = "#d9d9d9", "#303030"
#: Fill of the graspable set G and colour of the ICR rectangle.
G_FACE, G_EDGE, RECT_EDGE = "#9ecae1", "#3182bd", "#d62728"
#: Cone size as a fraction of the object's bounding-box diagonal.
CONE_SIZE = 0.09


def _new_axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots()
    return ax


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


def _fill_polygons(ax: Axes, geom, **kwargs) -> list:
    from matplotlib.patches import PathPatch

    patches = []
    for poly in _polygons(geom):
        patch = PathPatch(_polygon_path(poly), **kwargs)
        ax.add_patch(patch)
        patches.append(patch)
    return patches


def _cone(ax: Axes, apex: np.ndarray, normal: np.ndarray, half_angle: float, size: float, colour):
    """A filled wedge with apex ``apex`` opening along ``normal``, half-angle in radians."""
    from matplotlib.patches import Wedge

    theta = np.degrees(np.arctan2(normal[1], normal[0]))
    da = np.degrees(half_angle)
    wedge = Wedge(
        (float(apex[0]), float(apex[1])),
        size,
        theta - da,
        theta + da,
        facecolor=colour,
        edgecolor=colour,
        alpha=0.35,
        linewidth=1.0,
        zorder=3,
    )
    ax.add_patch(wedge)
    return wedge


def plot_icr(result: ICR, ax: Axes | None = None, *, show_cones: bool = True) -> Axes:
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

    Returns
    -------
    matplotlib.axes.Axes
        The axes drawn into: the object filled light grey (holes white),
        region k as a thick line of colour ``FINGER_COLOURS[k]`` labelled with
        its length in the legend, the cones as filled wedges, equal aspect,
        and a title with the criterion, the half-angle and the value.

    Raises
    ------
    icropt.errors.ParameterError
        If ``result`` carries no geometry.

    Notes
    -----
    O(n) artists for an object of n vertices. A result with no grasp
    (value 0) draws the object alone, titled "no force-closure grasp". The
    legend sits below the axes so that it never hides the object; leave room
    for it under the axes (``layout="constrained"`` usually does). To draw the regions'
    graspable set beside it, see :func:`plot_configuration_space`.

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
    >>> ax = icropt.plot_icr(res)
    >>> len([ln for ln in ax.get_lines() if ln.get_label().startswith("finger")])
    2
    >>> plt.close(ax.figure)
    """
    if getattr(result, "geometry", None) is None:
        raise ParameterError("plot_icr needs a result with its geometry (from optimal_icr)")
    from .geometry import grasp_object

    ax = _new_axes(ax)
    obj = grasp_object(result.geometry)
    _fill_polygons(
        ax,
        obj.geometry,
        facecolor=OBJECT_FACE,
        edgecolor=OBJECT_EDGE,
        linewidth=1.2,
        zorder=1,
    )
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if result.regions is None:
        ax.set_title("no force-closure grasp (value 0)")
        ax.autoscale_view()
        return ax
    alpha = np.deg2rad(result.half_angle_deg)
    size = CONE_SIZE * obj.scale
    for k, reg in enumerate(result.regions):
        colour = FINGER_COLOURS[k]
        pts = np.asarray(reg.points, dtype=float)
        ax.plot(
            pts[:, 0],
            pts[:, 1],
            color=colour,
            linewidth=5,
            solid_capstyle="round",
            zorder=4,
            label=f"finger {k + 1}: ring {reg.ring}, length {reg.length:.4g}",
        )
        if show_cones:
            ring = obj.rings[reg.ring]
            # the normal of the edge inside the region at each end
            eps = 1e-9 * reg.length
            s = np.array([reg.start + eps, reg.start + reg.length - eps])
            _, normals = ring.point_at(s)
            for apex, nrm in zip((pts[0], pts[-1]), normals, strict=True):
                _cone(ax, apex, nrm, alpha, size, colour)
    # below the axes, so that it never hides the object
    # offset in font sizes, so it clears the tick labels and x label at any panel height
    ax.legend(
        loc="upper center", bbox_to_anchor=(0.5, 0.0), borderaxespad=3.6, ncol=2, fontsize="small"
    )
    ax.set_title(
        f"{result.criterion} criterion, half-angle {result.half_angle_deg:.4g}°, "
        f"value {result.value:.6g}"
    )
    ax.autoscale_view()
    return ax


def _wrapped(start: float, length: float, period: float) -> list[tuple[float, float]]:
    """Pieces of ``[start, start + length]`` taken modulo ``period``, within [0, period]."""
    s = float(np.mod(start, period))
    e = s + length
    if e <= period * (1 + 1e-12):
        return [(s, min(e, period))]
    return [(s, period), (0.0, e - period)]


def plot_configuration_space(
    geometry: Any = None,
    rings: Sequence[int] | None = None,
    result: ICR | None = None,
    ax: Axes | None = None,
    *,
    half_angle_deg: float | None = None,
    mu: float | None = None,
    mode: str | None = None,
) -> Axes:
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

    Returns
    -------
    matplotlib.axes.Axes
        The axes over ``[0, L] x [0, L']``: G filled, thin lines at every
        vertex arc length of both rings, the rectangle (if any) as
        ``matplotlib.patches.Rectangle`` patches with a thick outline.

    Raises
    ------
    icropt.errors.ICRError
        For an invalid object, ring pair or parameter (see
        :func:`icropt.graspable_set`).

    Notes
    -----
    G is computed by :func:`icropt.graspable_set` (its cost dominates); the
    grid has one line per vertex of each ring, so each cell is one edge pair
    ``(E_i, E'_j)``. The axes keep equal aspect unless one ring is more than
    three times as long as the other. When both fingers share a ring, G is
    symmetric about the diagonal ``u = u'``.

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
    >>> ax = icropt.plot_configuration_space(rect, result=res)
    >>> [float(v) for v in ax.get_xlim() + ax.get_ylim()]
    [0.0, 6.0, 0.0, 6.0]
    >>> plt.close(ax.figure)
    """
    from matplotlib.patches import Rectangle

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

    ax = _new_axes(ax)
    n_lines = ring1.n + ring2.n
    lw = 0.6 if n_lines <= 100 else (0.3 if n_lines <= 600 else 0.1)
    grid = dict(colors="#808080", linewidths=lw, alpha=0.8, zorder=1)
    ax.vlines(ring1.arc, 0.0, L2, **grid)
    ax.hlines(ring2.arc, 0.0, L1, **grid)
    _fill_polygons(ax, G, facecolor=G_FACE, edgecolor=G_EDGE, linewidth=0.8, zorder=2)

    if regions is not None:
        a, b = regions
        pair = (a.ring, b.ring)
        if pair == (r1, r2):
            xs, ys = (a.start, a.length), (b.start, b.length)
        elif pair == (r2, r1):
            xs, ys = (b.start, b.length), (a.start, a.length)
        else:
            xs = ys = None
        if xs is not None:
            first = True
            for x0, x1 in _wrapped(*xs, L1):
                for y0, y1 in _wrapped(*ys, L2):
                    ax.add_patch(
                        Rectangle(
                            (x0, y0),
                            x1 - x0,
                            y1 - y0,
                            fill=False,
                            edgecolor=RECT_EDGE,
                            linewidth=2.5,
                            zorder=4,
                            label="ICR" if first else "_nolegend_",
                        )
                    )
                    first = False

    ax.set_xlim(0.0, L1)
    ax.set_ylim(0.0, L2)
    ratio = max(L1, L2) / min(L1, L2)
    ax.set_aspect("equal" if ratio <= 3 else "auto")
    ax.set_xlabel(f"u (finger 1, ring {r1})")
    ax.set_ylabel(f"u' (finger 2, ring {r2})")
    friction = f"mu {mu:.4g}" if mu is not None else f"half-angle {half_angle_deg:.4g}°"
    extra = "" if mode == "both" else f", {mode}"
    ax.set_title(f"graspable set G, rings ({r1}, {r2}), {friction}{extra}")
    return ax
