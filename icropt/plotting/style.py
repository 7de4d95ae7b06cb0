"""The plots' style defaults in one place: colours, sizes, the inset's rule, the
default matplotlib properties of the outline plots, the two-panel figure's widths.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..errors import ParameterError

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

#: Lower-left corners (axes fractions) of the inset's four places; the one that hides
#: none of the magnified window and the least of G is used.
INSET_CORNERS = ((0.02, 0.62), (0.62, 0.02), (0.02, 0.02), (0.62, 0.62))


def _style(defaults: dict[str, Any], given: Mapping[str, Any] | None, name: str) -> dict:
    """``defaults`` overlaid with the user's ``given`` matplotlib properties."""
    if given is None:
        return dict(defaults)
    if not isinstance(given, Mapping):
        raise ParameterError(f"{name} must be a dict of matplotlib properties; got {given!r}")
    return {**defaults, **given}


def check_colours(colors, default: tuple = FINGER_COLOURS) -> tuple:
    """``colors`` checked to be one matplotlib colour per finger, or ``default`` for None."""
    if colors is None:
        return default
    from matplotlib.colors import is_color_like

    n = len(default)
    if isinstance(colors, str) or len(colors) != n or not all(is_color_like(c) for c in colors):
        what = {2: "two", 3: "three"}[n]
        raise ParameterError(f"colors must be {what} matplotlib colours; got {colors!r}")
    return tuple(colors)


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


def outline_styles(object_kw, region_kw, cone_kw, unreachable_kw, cone_alpha: float):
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


def cspace_styles(g_kw, grid_kw, rect_kw, width_kw, unreachable_kw):
    """G's, the grid's, the rectangle's, the width limit's and the unreachable bands'
    styles in configuration space, defaults updated by the user's keywords (each
    checked, :func:`_style`)."""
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
    return g_style, grid_style, rect_style, width_style, band_style


def number_label_style(label_kw) -> dict:
    """The style of :func:`plot_alternatives`' number labels (``label_kw`` over the defaults)."""
    return _style(
        {"fontsize": "small", "ha": "center", "va": "center", "zorder": 6}, label_kw, "label_kw"
    )


#: Relative widths of a panel: its aspect ratio, clamped to this range.
PANEL_WIDTHS = (0.6, 2.0)
#: Relative width of a configuration-space panel whose domain's aspect ratio is
#: outside [1/3, 3] (drawn at that ratio it would be a sliver).
FAR_DOMAIN_WIDTH = 1.3
#: A figure is this many inches wide for its margins, plus this many per unit of
#: relative panel width, at most this wide, and this high.
FIGURE_MARGIN, FIGURE_PER_PANEL, FIGURE_MAX_WIDTH, FIGURE_HEIGHT = 1.5, 5.0, 16.0, 6.0


def clamped_width(ratio: float) -> float:
    """A relative panel width ``ratio`` clamped to :data:`PANEL_WIDTHS`."""
    lo, hi = PANEL_WIDTHS
    return min(max(ratio, lo), hi)


def panel_width(width: float, height: float) -> float:
    """Relative width of a panel showing a ``width`` x ``height`` box: its aspect ratio
    (1 for a degenerate box), clamped to :data:`PANEL_WIDTHS`."""
    return clamped_width(width / height if width > 0 and height > 0 else 1.0)


def domain_width(L1: float, L2: float) -> float:
    """Relative width of a configuration-space panel over ``[0, L1] x [0, L2]``:
    :func:`panel_width`, or :data:`FAR_DOMAIN_WIDTH` when ``L1 / L2`` is outside [1/3, 3]."""
    return panel_width(L1, L2) if 1 / 3 <= L1 / L2 <= 3 else FAR_DOMAIN_WIDTH


def figure_size(widths) -> tuple[float, float]:
    """Width and height in inches of a figure of panels of relative ``widths``
    (:func:`plot_result` and the pictures of the command line)."""
    return (min(FIGURE_MARGIN + FIGURE_PER_PANEL * sum(widths), FIGURE_MAX_WIDTH), FIGURE_HEIGHT)
