"""Lengths' units in labels, and number labels moved apart so that none hides another."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.axes import Axes
    from matplotlib.text import Text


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


def with_unit(value: str, unit: str | None, power: int = 1) -> str:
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


def separate_labels(ax: Axes, texts) -> None:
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
