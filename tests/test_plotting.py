"""Tests of icropt.plotting: the artists drawn and returned, styles, grid, inset, files."""

from __future__ import annotations

import dataclasses

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
import shapely
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.patches import PathPatch, Rectangle, Wedge
from matplotlib.path import Path
from support import RECT_WRAPPED, RECT_2x1, two_part_object
from support_gripper import COMB, COMB_RADIUS

import icropt
from icropt import shapes
from icropt.errors import ICRError, ParameterError
from icropt.plotting import (
    ALTERNATIVE_COLOURS,
    FINGER_COLOURS,
    GRID_MIN_CELL_POINTS,
    INSET_THRESHOLD,
    THREE_FINGER_COLOURS,
    UNREACHABLE_COLOUR,
    ConfigurationSpacePlot,
    ICRPlot,
    ResultPlot,
    plot_alternatives,
    plot_configuration_space,
    plot_icr,
    plot_result,
    plot_three_finger,
    width_limit_curve,
)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


@pytest.fixture(scope="module")
def rect_result():
    return icropt.optimal_icr(RECT_2x1, 20, certify=False)


def finger_lines(ax: Axes):
    return [ln for ln in ax.get_lines() if ln.get_label().startswith("finger")]


def patches_of(ax: Axes, kind):
    return [p for p in ax.patches if type(p) is kind]


def signed_areas(path: Path) -> list[float]:
    """Signed area of each closed sub-path of a compound path."""
    out = []
    for poly in path.to_polygons(closed_only=True):
        x, y = poly[:, 0], poly[:, 1]
        out.append(0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y)))
    return out


# ---------------------------------------------------------------- plot_icr


def test_plot_icr_artists(ax, rect_result):
    drawn = plot_icr(rect_result, ax)
    assert isinstance(drawn, ICRPlot) and drawn.ax is ax
    lines = finger_lines(ax)
    assert len(lines) == 2
    assert list(drawn.regions) == lines
    assert list(drawn.cones) == patches_of(ax, Wedge)
    assert list(drawn.object) == patches_of(ax, PathPatch)
    assert drawn.legend is ax.get_legend()
    assert [matplotlib.colors.to_hex(ln.get_color()) for ln in lines] == list(FINGER_COLOURS)
    for ln, reg in zip(lines, rect_result.regions, strict=True):
        np.testing.assert_allclose(ln.get_xydata(), reg.points)
        assert f"length {reg.length:.4g}" in ln.get_label()
    legend = ax.get_legend()
    assert legend is not None
    assert [t.get_text() for t in legend.get_texts()] == [ln.get_label() for ln in lines]
    (obj,) = patches_of(ax, PathPatch)
    assert obj.get_facecolor()[:3] != (1.0, 1.0, 1.0)
    assert len(patches_of(ax, Wedge)) == 4
    title = ax.get_title()
    assert "area" in title and "20" in title and f"{rect_result.value:.6g}" in title
    assert ax.get_aspect() == 1.0


def test_plot_icr_cones_open_along_inward_normal(ax, rect_result):
    plot_icr(rect_result, ax)
    wedges = patches_of(ax, Wedge)
    alpha = rect_result.half_angle_deg
    obj = icropt.grasp_object(rect_result.geometry)
    ends = [reg.points[i] for reg in rect_result.regions for i in (0, -1)]
    normals = [
        obj.rings[reg.ring].normals[reg.edges[i]] for reg in rect_result.regions for i in (0, -1)
    ]
    assert len(wedges) == len(ends)
    for w, p, n in zip(wedges, ends, normals, strict=True):
        np.testing.assert_allclose(w.center, p)
        assert w.theta2 - w.theta1 == pytest.approx(2 * alpha)
        mid = np.deg2rad(0.5 * (w.theta1 + w.theta2))
        np.testing.assert_allclose([np.cos(mid), np.sin(mid)], n, atol=1e-9)
        assert w.r > 0


def test_plot_icr_cone_at_a_vertex_uses_the_region_edge(ax):
    # the square criterion on RECT_WRAPPED ends exactly where an edge ends or
    # runs across the ring's start; each cone must use the region's own edge
    res = icropt.optimal_icr(RECT_WRAPPED, 20, criterion="square", certify=False)
    plot_icr(res, ax)
    obj = icropt.grasp_object(res.geometry)
    wedges = patches_of(ax, Wedge)
    k = 0
    for reg in res.regions:
        for i in (0, -1):
            n = obj.rings[reg.ring].normals[reg.edges[i]]
            mid = np.deg2rad(0.5 * (wedges[k].theta1 + wedges[k].theta2))
            np.testing.assert_allclose([np.cos(mid), np.sin(mid)], n, atol=1e-9)
            k += 1


def test_plot_icr_without_cones(ax, rect_result):
    plot_icr(rect_result, ax, show_cones=False)
    assert len(finger_lines(ax)) == 2
    assert patches_of(ax, Wedge) == []


def test_plot_icr_no_grasp(ax):
    res = icropt.optimal_icr(shapes.triangle(), 20)
    assert res.regions is None
    plot_icr(res, ax)
    assert ax.get_title() == "no force-closure grasp (value 0)"
    assert finger_lines(ax) == []
    assert patches_of(ax, Wedge) == []
    assert len(patches_of(ax, PathPatch)) == 1


def test_plot_icr_holes_left_white(ax):
    res = icropt.optimal_icr(shapes.letter_a(), 20, certify=False)
    plot_icr(res, ax)
    (obj,) = patches_of(ax, PathPatch)
    areas = signed_areas(obj.get_path())
    assert len(areas) == 2
    # exterior counter-clockwise, hole clockwise: the hole is not filled
    assert areas[0] > 0 > areas[1]
    assert sum(areas) == pytest.approx(shapes.letter_a().area)


def test_plot_icr_multipolygon(ax):
    res = icropt.optimal_icr(two_part_object(), 20, certify=False)
    plot_icr(res, ax)
    assert len(patches_of(ax, PathPatch)) == 2
    assert len(finger_lines(ax)) == 2
    x0, x1 = ax.get_xlim()
    assert x0 <= 0 and x1 >= 5


# ---------------------------------------------------------------- plot_three_finger


@pytest.fixture(scope="module")
def three_result():
    return icropt.three_finger_icr(shapes.letter_a(), 20, time_limit=0.5)


def test_plot_three_finger_artists(ax, three_result):
    res = three_result
    drawn = plot_three_finger(res, ax)
    assert isinstance(drawn, ICRPlot) and drawn.ax is ax
    assert len(drawn.regions) == 3 and finger_lines(ax) == list(drawn.regions)
    assert [ln.get_color() for ln in drawn.regions] == list(THREE_FINGER_COLOURS)
    for line, reg in zip(drawn.regions, res.regions, strict=True):
        assert np.array_equal(line.get_xydata(), np.asarray(reg.points))
        assert f"length {reg.length:.4g}" in line.get_label()
    # two cones per region, at its ends, opening along the end normals
    assert len(drawn.cones) == 6 and patches_of(ax, Wedge) == list(drawn.cones)
    for k, reg in enumerate(res.regions):
        for end, cone in zip((0, -1), drawn.cones[2 * k : 2 * k + 2], strict=True):
            assert np.allclose(cone.center, reg.points[end])
            mid = np.deg2rad(0.5 * (cone.theta1 + cone.theta2))
            assert np.allclose([np.cos(mid), np.sin(mid)], reg.normals[end])
            assert cone.theta2 - cone.theta1 == pytest.approx(2 * res.half_angle_deg)
    assert len(drawn.object) == 1
    title = ax.get_title()
    for text in (f"{res.lower:.6g}", f"{res.upper:.6g}", res.status, "20°"):
        assert text in title, text
    assert len(drawn.legend.get_texts()) == 3


def test_plot_icr_draws_a_three_finger_result_the_same(ax, three_result):
    drawn = plot_icr(three_result, ax, show_cones=False, legend=False)
    assert len(drawn.regions) == 3 and drawn.cones == () and drawn.legend is None


def test_plot_three_finger_without_regions(ax):
    res = icropt.three_finger_icr(RECT_2x1, 0)
    drawn = plot_three_finger(res, ax)
    assert drawn.regions == () and drawn.cones == ()
    assert "no regions certified" in ax.get_title() and "upper bound 0" in ax.get_title()


def test_plot_three_finger_fingertip_and_styles(ax):
    res = icropt.three_finger_icr(shapes.letter_a(), 20, finger_radius=0.05, time_limit=0.3)
    drawn = plot_three_finger(res, ax, colors=("k", "y", "m"), region_kw={"linewidth": 2})
    assert [ln.get_color() for ln in drawn.regions] == ["k", "y", "m"]
    assert {ln.get_linewidth() for ln in drawn.regions} == {2.0}
    assert drawn.unreachable and "fingertip radius 0.05" in ax.get_title()


def test_plot_three_finger_refuses_what_it_cannot_draw(ax, rect_result, three_result):
    with pytest.raises(ParameterError, match="three matplotlib colours"):
        plot_three_finger(three_result, ax, colors=FINGER_COLOURS)
    with pytest.raises(ParameterError, match="plot_icr draws two-finger results"):
        plot_three_finger(rect_result, ax)
    with pytest.raises(ParameterError, match="plot_three_finger"):
        plot_result(three_result, matplotlib.figure.Figure())


def test_plot_three_finger_is_exported_lazily():
    assert icropt.plot_three_finger is plot_three_finger
    assert "plot_three_finger" in icropt.__all__


def test_plot_icr_new_figure(rect_result):
    ax = plot_icr(rect_result).ax
    try:
        assert isinstance(ax, Axes)
        assert len(finger_lines(ax)) == 2
    finally:
        plt.close(ax.figure)


def test_plot_icr_needs_geometry(rect_result):
    with pytest.raises(ParameterError, match="geometry"):
        plot_icr(dataclasses.replace(rect_result, geometry=None))


# ---------------------------------------------------------------- plot_configuration_space


def test_cspace_defaults_without_result(ax):
    drawn = plot_configuration_space(RECT_2x1, ax=ax)
    assert isinstance(drawn, ConfigurationSpacePlot) and drawn.ax is ax
    assert drawn.rings == (0, 0) and drawn.inset is None and drawn.rectangle == ()
    assert ax.get_xlim() == (0.0, 6.0) and ax.get_ylim() == (0.0, 6.0)
    assert ax.get_xlabel() == "u, finger 1 on ring 0 (units of the input)"
    assert ax.get_ylabel() == "u', finger 2 on ring 0 (units of the input)"
    assert "20" in ax.get_title()
    assert patches_of(ax, Rectangle) == []
    g = icropt.graspable_set(RECT_2x1, 20, rings=(0, 0))
    fills = patches_of(ax, PathPatch)
    assert list(drawn.g) == fills
    assert drawn.graspable_set.equals(g)
    assert len(fills) == len(g.geoms)
    assert sum(sum(signed_areas(p.get_path())) for p in fills) == pytest.approx(g.area)


def test_cspace_edge_grid(ax):
    plot_configuration_space(shapes.letter_a(), rings=(0, 1), ax=ax)
    obj = icropt.grasp_object(shapes.letter_a())
    grids = [c for c in ax.collections if isinstance(c, LineCollection)]
    assert len(grids) == 2
    xs = sorted(seg[0, 0] for seg in grids[0].get_segments())
    ys = sorted(seg[0, 1] for seg in grids[1].get_segments())
    np.testing.assert_allclose(xs, obj.rings[0].arc)
    np.testing.assert_allclose(ys, obj.rings[1].arc)


def test_cspace_rectangle_of_result(ax, rect_result):
    plot_configuration_space(RECT_2x1, result=rect_result, ax=ax)
    (rect,) = patches_of(ax, Rectangle)
    a, b = rect_result.regions
    assert rect.get_x() == pytest.approx(a.start)
    assert rect.get_y() == pytest.approx(b.start)
    assert rect.get_width() == pytest.approx(a.length)
    assert rect.get_height() == pytest.approx(b.length)
    assert not rect.get_fill() and rect.get_linewidth() >= 2
    # the rectangle lies inside the drawn G
    g = icropt.graspable_set(RECT_2x1, 20, rings=(0, 0))
    from shapely.geometry import box

    r = box(rect.get_x(), rect.get_y(), rect.get_x() + a.length, rect.get_y() + b.length)
    assert g.buffer(1e-9).contains(r)


@pytest.mark.parametrize("criterion", ["area", "square"])
def test_cspace_rectangle_wraps(ax, criterion):
    res = icropt.optimal_icr(RECT_WRAPPED, 20, criterion=criterion, certify=False)
    L = res.rings[0]["length"]
    assert any(r.start + r.length > L for r in res.regions)  # the premise of this test
    plot_configuration_space(RECT_WRAPPED, result=res, ax=ax)
    rects = patches_of(ax, Rectangle)
    assert len(rects) == 2
    widths = {round(r.get_width(), 9) for r in rects}
    heights = {round(r.get_height(), 9) for r in rects}
    a, b = res.regions
    wrapped_x = a.start + a.length > L
    total = sum(r.get_width() if wrapped_x else r.get_height() for r in rects)
    assert total == pytest.approx(a.length if wrapped_x else b.length)
    assert len(heights if wrapped_x else widths) == 1
    for r in rects:
        assert 0 <= r.get_x() and r.get_x() + r.get_width() <= L + 1e-9
        assert 0 <= r.get_y() and r.get_y() + r.get_height() <= L + 1e-9


def test_cspace_two_rings_explicit_and_swapped():
    geom = two_part_object()
    res = icropt.optimal_icr(geom, 20, rings=(2, 1), certify=False)
    a, b = res.regions
    assert (a.ring, b.ring) == (2, 1)
    fig, (left, right) = plt.subplots(1, 2)
    try:
        plot_configuration_space(geom, rings=(2, 1), result=res, ax=left)
        plot_configuration_space(geom, rings=(1, 2), result=res, ax=right)
        assert left.get_xlim() == (0.0, 4.0) and left.get_ylim() == (0.0, 8.0)
        assert right.get_xlim() == (0.0, 8.0) and right.get_ylim() == (0.0, 4.0)
        assert left.get_xlabel() == "u, finger 1 on ring 2 (units of the input)"
        assert right.get_xlabel() == "u, finger 1 on ring 1 (units of the input)"
        (r1,) = patches_of(left, Rectangle)
        (r2,) = patches_of(right, Rectangle)
        assert (r1.get_x(), r1.get_width()) == pytest.approx((a.start, a.length))
        assert (r1.get_y(), r1.get_height()) == pytest.approx((b.start, b.length))
        # axes swapped
        assert (r2.get_x(), r2.get_width()) == pytest.approx((b.start, b.length))
        assert (r2.get_y(), r2.get_height()) == pytest.approx((a.start, a.length))
    finally:
        plt.close(fig)


def test_cspace_default_rings_from_result(ax):
    geom = two_part_object()
    res = icropt.optimal_icr(geom, 25, certify=False)
    r1, r2 = (r.ring for r in res.regions)
    plot_configuration_space(geom, result=res, ax=ax)
    assert ax.get_xlabel() == f"u, finger 1 on ring {r1} (units of the input)"
    assert ax.get_ylabel() == f"u', finger 2 on ring {r2} (units of the input)"
    assert "25" in ax.get_title()
    assert len(patches_of(ax, Rectangle)) >= 1


def test_cspace_result_on_other_rings_draws_no_rectangle(ax):
    geom = two_part_object()
    res = icropt.optimal_icr(geom, 20, rings=(2, 1), certify=False)
    plot_configuration_space(geom, rings=(0, 0), result=res, ax=ax)
    assert patches_of(ax, Rectangle) == []


def test_cspace_geometry_from_result_and_no_grasp(ax):
    res = icropt.optimal_icr(shapes.triangle(), 20)
    plot_configuration_space(result=res, ax=ax)
    assert ax.get_xlabel() == "u, finger 1 on ring 0 (units of the input)"
    assert patches_of(ax, Rectangle) == []
    assert patches_of(ax, PathPatch) == []  # G is empty


def _drawn_rectangles(drawn: ConfigurationSpacePlot):
    return [(r.get_xy(), r.get_width(), r.get_height()) for r in drawn.rectangle]


def test_cspace_result_positionally(rect_result):
    # plot_configuration_space(res), as plot_icr(res): the same picture as result=res
    fig, (left, right) = plt.subplots(1, 2)
    try:
        first = plot_configuration_space(rect_result, ax=left)
        named = plot_configuration_space(result=rect_result, ax=right)
        assert first.rectangle and _drawn_rectangles(first) == _drawn_rectangles(named)
        assert first.graspable_set.equals(named.graspable_set)
        assert left.get_title() == right.get_title()
        plt.close(plot_configuration_space(rect_result, result=rect_result).ax.figure)
    finally:
        plt.close(fig)


def test_cspace_refuses_results_it_cannot_take(rect_result):
    other = icropt.optimal_icr(RECT_2x1, 30, certify=False)
    with pytest.raises(ParameterError, match=r"a result first and another as result=; pass one"):
        plot_configuration_space(rect_result, result=other)
    with pytest.raises(ParameterError, match=r"sequence of results first; pass them as alt"):
        plot_configuration_space(icropt.top_icrs(RECT_2x1, k=2, certify=False))
    with pytest.raises(ParameterError, match=r"result must be an ICR .*; got str"):
        plot_configuration_space(RECT_2x1, result=RECT_2x1)
    three = icropt.three_finger_icr(shapes.regular_polygon(4), 20, time_limit=1.0)
    with pytest.raises(ParameterError, match=r"a ThreeFingerICR has none: draw it with plot_res"):
        plot_configuration_space(three)


def test_cspace_mu_and_mode(ax):
    plot_configuration_space(shapes.letter_o(16), rings=(1, 1), mu=0.5, mode="stretch", ax=ax)
    assert "mu 0.5" in ax.get_title() and "stretch" in ax.get_title()
    assert len(patches_of(ax, PathPatch)) >= 1


def test_cspace_bad_arguments(ax):
    with pytest.raises(ICRError, match="rings"):
        plot_configuration_space(RECT_2x1, rings=(0, 1), ax=ax)
    with pytest.raises(ICRError, match="mode"):
        plot_configuration_space(RECT_2x1, mode="pinch", ax=ax)
    with pytest.raises(ParameterError):
        plot_configuration_space(ax=ax)


def test_cspace_new_figure():
    ax = plot_configuration_space(RECT_2x1).ax
    try:
        assert isinstance(ax, Axes)
    finally:
        plt.close(ax.figure)


# ---------------------------------------------------------------- styles


def test_plot_icr_style_keywords(ax, rect_result):
    drawn = plot_icr(
        rect_result,
        ax,
        colors=("black", "#00ff00"),
        object_kw={"facecolor": "wheat", "linewidth": 0.5},
        region_kw={"linewidth": 2},
        cone_kw={"alpha": 0.1},
    )
    (obj,) = drawn.object
    assert matplotlib.colors.to_hex(obj.get_facecolor()) == matplotlib.colors.to_hex("wheat")
    assert obj.get_linewidth() == 0.5
    assert [ln.get_linewidth() for ln in drawn.regions] == [2, 2]
    assert [matplotlib.colors.to_hex(ln.get_color()) for ln in drawn.regions] == [
        "#000000",
        "#00ff00",
    ]
    assert all(w.get_alpha() == 0.1 for w in drawn.cones)
    assert matplotlib.colors.to_hex(drawn.cones[-1].get_facecolor()) == "#00ff00"


def test_plot_icr_without_legend(ax, rect_result):
    drawn = plot_icr(rect_result, ax, legend=False)
    assert drawn.legend is None and ax.get_legend() is None


@pytest.mark.parametrize(
    "kw",
    [
        {"object_kw": 5},
        {"region_kw": "thick"},
        {"cone_kw": [1]},
        {"colors": ("red",)},
        {"colors": "red"},
        {"colors": ("red", "no-such-colour")},
    ],
    ids=lambda kw: next(iter(kw)),
)
def test_plot_icr_bad_style(ax, rect_result, kw):
    name = next(iter(kw))
    with pytest.raises(ParameterError, match=name):
        plot_icr(rect_result, ax, **kw)


def test_cspace_style_keywords(ax, rect_result):
    drawn = plot_configuration_space(
        RECT_2x1,
        result=rect_result,
        ax=ax,
        g_kw={"facecolor": "gold"},
        grid_kw={"linewidths": 2.0},
        rect_kw={"edgecolor": "black", "linestyle": "--"},
    )
    assert all(matplotlib.colors.to_hex(p.get_facecolor()) == "#ffd700" for p in drawn.g)
    assert all(float(c.get_linewidths()[0]) == 2.0 for c in drawn.grid)
    (rect,) = drawn.rectangle
    assert matplotlib.colors.to_hex(rect.get_edgecolor()) == "#000000"
    assert rect.get_linestyle() == "--" and not rect.get_fill()


@pytest.mark.parametrize(
    "kw",
    [{"g_kw": 1}, {"grid_kw": "x"}, {"rect_kw": 2.0}, {"inset": "sometimes"}, {"grid": 3}],
    ids=lambda kw: next(iter(kw)),
)
def test_cspace_bad_style(ax, kw):
    with pytest.raises(ParameterError, match=next(iter(kw))):
        plot_configuration_space(RECT_2x1, ax=ax, **kw)


# ---------------------------------------------------------------- grid lines


def cell_points(ax: Axes, n_cells: int) -> float:
    """Average width of ``n_cells`` cells across ``ax``, in points."""
    bbox = ax.get_window_extent()
    return 72.0 * bbox.width / ax.figure.dpi / n_cells


def test_grid_dropped_when_cells_are_too_narrow():
    # 400 edges across a 2-inch panel: well under GRID_MIN_CELL_POINTS per cell
    fig, ax = plt.subplots(figsize=(2.5, 2.5))
    try:
        assert cell_points(ax, 400) < GRID_MIN_CELL_POINTS
        drawn = plot_configuration_space(shapes.ellipse(400), ax=ax)
        assert drawn.grid == ()
        assert [c for c in ax.collections if isinstance(c, LineCollection)] == []
        assert len(drawn.g) >= 1  # G is still drawn
    finally:
        plt.close(fig)


def test_grid_kept_while_cells_are_wide_enough():
    # 40 edges across a 6-inch panel: about 10 points per cell
    fig, ax = plt.subplots(figsize=(7, 7))
    try:
        assert cell_points(ax, 40) >= GRID_MIN_CELL_POINTS
        drawn = plot_configuration_space(shapes.ellipse(40), ax=ax)
        assert len(drawn.grid) == 2
        assert len(drawn.grid[0].get_segments()) == 41  # every vertex, 0 and L included
    finally:
        plt.close(fig)


def test_grid_forced_on_and_off():
    fig, (a, b) = plt.subplots(1, 2, figsize=(3, 2))
    try:
        on = plot_configuration_space(shapes.ellipse(200), ax=a, grid=True)
        off = plot_configuration_space(RECT_2x1, ax=b, grid=False)
        assert len(on.grid) == 2 and len(on.grid[1].get_segments()) == 201
        assert off.grid == ()
    finally:
        plt.close(fig)


def test_grid_is_decided_per_axis():
    # an ellipse of 200 edges with a square hole: on a small panel only the
    # hole's 4 cells are wide enough
    from shapely.geometry import Polygon

    hole = [(-0.2, -0.2), (-0.2, 0.2), (0.2, 0.2), (0.2, -0.2)]
    geom = Polygon(shapes.ellipse(200).exterior.coords, [hole])
    obj = icropt.grasp_object(geom)
    fig, ax = plt.subplots(figsize=(2.2, 2.2))
    try:
        pts = cell_points(ax, 1)
        assert pts / obj.rings[0].n < GRID_MIN_CELL_POINTS <= pts / obj.rings[1].n
        drawn = plot_configuration_space(geom, rings=(0, 1), ax=ax)
        (hlines,) = drawn.grid
        ys = sorted(seg[0, 1] for seg in hlines.get_segments())
        np.testing.assert_allclose(ys, obj.rings[1].arc)
    finally:
        plt.close(fig)


# ---------------------------------------------------------------- inset


@pytest.fixture(scope="module")
def small_rect_result():
    """The letter O's ring pair (0, 1): a rectangle about 2.6 % of the domain."""
    return icropt.optimal_icr(shapes.letter_o(), 20, rings=(0, 1), certify=False)


def relative_size(res) -> float:
    lengths = {r["ring"]: r["length"] for r in res.rings}
    return max(r.length / lengths[r.ring] for r in res.regions)


def test_inset_auto_magnifies_a_small_rectangle(ax, small_rect_result):
    assert relative_size(small_rect_result) < INSET_THRESHOLD  # the premise
    drawn = plot_configuration_space(result=small_rect_result, ax=ax, inset="auto")
    zoom = drawn.inset
    assert isinstance(zoom, ConfigurationSpacePlot)
    assert zoom.ax in ax.child_axes and drawn.indicator is not None
    assert zoom.graspable_set is drawn.graspable_set  # G computed once
    # the same rectangle, seen through a window a few times its size
    assert len(zoom.rectangle) == len(drawn.rectangle) >= 1
    for main, inner in zip(drawn.rectangle, zoom.rectangle, strict=True):
        assert inner.get_bbox().bounds == pytest.approx(main.get_bbox().bounds)
    # (it wraps past L: the window is around its largest piece)
    main = max(drawn.rectangle, key=lambda r: r.get_width() * r.get_height())
    x0, x1 = zoom.ax.get_xlim()
    y0, y1 = zoom.ax.get_ylim()
    bx0, by0, w, h = main.get_bbox().bounds
    assert x0 <= bx0 and bx0 + w <= x1 and y0 <= by0 and by0 + h <= y1
    L1, L2 = ax.get_xlim()[1], ax.get_ylim()[1]
    zoom_factor = min(L1 / (x1 - x0), L2 / (y1 - y0))
    assert zoom_factor > 2
    # G at that zoom: as many patches as G has polygons
    assert len(zoom.g) == len(drawn.g)
    # the inset does not hide its own window (both in figure fractions, once drawn)
    ax.figure.canvas.draw()
    corner = zoom.ax.get_position()
    (wx0, wy0), (wx1, wy1) = (ax.transData + ax.figure.transFigure.inverted()).transform(
        [(x0, y0), (x1, y1)]
    )
    overlap_x = min(corner.x1, wx1) - max(corner.x0, wx0)
    overlap_y = min(corner.y1, wy1) - max(corner.y0, wy0)
    assert overlap_x <= 0 or overlap_y <= 0
    assert zoom.ax.get_title() == "" and zoom.ax.get_xlabel() == ""


def test_inset_auto_leaves_a_large_rectangle_alone(ax, rect_result):
    assert relative_size(rect_result) >= INSET_THRESHOLD
    drawn = plot_configuration_space(result=rect_result, ax=ax, inset="auto")
    assert drawn.inset is None and drawn.indicator is None and ax.child_axes == []


def test_inset_true_draws_one_for_any_rectangle(ax, rect_result):
    drawn = plot_configuration_space(result=rect_result, ax=ax, inset=True)
    assert drawn.inset is not None and len(drawn.inset.rectangle) == 1


def test_inset_off_by_default(ax, small_rect_result):
    assert plot_configuration_space(result=small_rect_result, ax=ax).inset is None


def test_inset_true_needs_a_rectangle(ax):
    with pytest.raises(ParameterError, match="inset=True"):
        plot_configuration_space(RECT_2x1, ax=ax, inset=True)
    res = icropt.optimal_icr(shapes.triangle(), 20)
    with pytest.raises(ParameterError, match="inset=True"):
        plot_configuration_space(result=res, ax=ax, inset=True)
    assert plot_configuration_space(result=res, ax=ax, inset="auto").inset is None


def test_inset_of_a_wrapped_rectangle(ax):
    res = icropt.optimal_icr(RECT_WRAPPED, 20, certify=False)
    drawn = plot_configuration_space(result=res, ax=ax, inset=True)
    assert len(drawn.rectangle) == 2 and len(drawn.inset.rectangle) == 2


# ---------------------------------------------------------------- plot_result


def test_plot_result_into_an_offscreen_figure(small_rect_result):
    from matplotlib.figure import Figure

    fig = Figure(layout="constrained")
    drawn = plot_result(small_rect_result, fig)
    assert isinstance(drawn, ResultPlot) and drawn.figure is fig
    left, right = fig.axes[:2]
    assert drawn.icr.ax is left and drawn.configuration_space.ax is right
    assert len(drawn.icr.regions) == 2
    assert drawn.configuration_space.inset is not None  # "auto" by default
    w, h = fig.get_size_inches()
    assert h == 6.0 and 1.5 + 5 * 1.2 <= w <= 16.0


def test_plot_result_options(rect_result):
    drawn = plot_result(
        rect_result,
        figsize=(8, 4),
        inset=True,
        icr_kw={"show_cones": False},
        configuration_space_kw={"g_kw": {"facecolor": "gold"}},
    )
    try:
        assert tuple(drawn.figure.get_size_inches()) == (8.0, 4.0)
        assert drawn.icr.cones == () and drawn.configuration_space.inset is not None
        assert matplotlib.colors.to_hex(drawn.configuration_space.g[0].get_facecolor()) == (
            "#ffd700"
        )
    finally:
        plt.close(drawn.figure)


def test_plot_result_no_grasp():
    from matplotlib.figure import Figure

    res = icropt.optimal_icr(shapes.triangle(), 20)
    drawn = plot_result(res, Figure())
    assert drawn.icr.regions == () and drawn.configuration_space.rectangle == ()
    assert drawn.configuration_space.inset is None


@pytest.mark.parametrize(
    "kw, words",
    [
        ({"figsize": (0, 3)}, "figsize"),
        ({"figsize": "big"}, "figsize"),
        ({"figsize": (float("nan"), 3)}, "figsize"),
        ({"icr_kw": 1}, "icr_kw"),
        ({"configuration_space_kw": [1]}, "configuration_space_kw"),
        ({"inset": "often"}, "inset"),
    ],
)
def test_plot_result_bad_arguments(rect_result, kw, words):
    from matplotlib.figure import Figure

    with pytest.raises(ParameterError, match=words):
        plot_result(rect_result, Figure(), **kw)


def test_plot_result_needs_an_empty_figure_and_a_geometry(rect_result):
    from matplotlib.figure import Figure

    fig = Figure()
    fig.subplots()
    with pytest.raises(ParameterError, match="empty figure"):
        plot_result(rect_result, fig)
    with pytest.raises(ParameterError, match="geometry"):
        plot_result(dataclasses.replace(rect_result, geometry=None), Figure())


# ---------------------------------------------------------------- files


@pytest.mark.parametrize("ext", ["png", "svg", "pdf"])
def test_savefig(tmp_path, rect_result, ext):
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    try:
        plot_icr(rect_result, left)
        plot_configuration_space(RECT_2x1, result=rect_result, ax=right)
        path = tmp_path / f"icr.{ext}"
        fig.savefig(path)
    finally:
        plt.close(fig)
    data = path.read_bytes()
    assert len(data) > 1000
    if ext == "png":
        assert data.startswith(PNG_MAGIC)
    elif ext == "pdf":
        assert data.startswith(b"%PDF")
    else:
        assert b"<svg" in data[:2000]


# ---------------------------------------------------------------- the gripper

#: Points of the width limit's curve lie this close to |p(u) - p'(u')| = W (times W).
CURVE_RTOL = 1e-12


@pytest.fixture(scope="module")
def comb_result():
    return icropt.optimal_icr(COMB, 20, max_width=4.0, finger_radius=COMB_RADIUS, certify=False)


@pytest.fixture(scope="module")
def comb_sites():
    return icropt.top_icrs(COMB, 3, 20, finger_radius=COMB_RADIUS, certify=False)


def grey_lines(ax: Axes):
    return [ln for ln in ax.get_lines() if ln.get_color() == UNREACHABLE_COLOUR]


def test_plot_icr_greys_the_unreachable_boundary(ax, comb_result):
    drawn = plot_icr(comb_result, ax)
    assert len(drawn.unreachable) == len(comb_result.unreachable) == 2
    assert grey_lines(ax) == list(drawn.unreachable)
    obj = icropt.grasp_object(COMB)
    boundary = obj.geometry.boundary
    for line, iv in zip(drawn.unreachable, comb_result.unreachable, strict=True):
        xy = np.column_stack(line.get_data())
        # on the outline, as long as the stretch, under the regions
        assert max(boundary.distance(shapely.Point(p)) for p in xy) < 1e-12
        assert shapely.LineString(xy).length == pytest.approx(iv.length, rel=1e-12)
        assert line.get_zorder() < drawn.regions[0].get_zorder()
    labels = [t.get_text() for t in drawn.legend.get_texts()]
    assert labels[-1] == f"unreachable (fingertip radius {COMB_RADIUS:g})"
    assert "max width 4, fingertip radius 0.6" in ax.get_title()


def test_plot_icr_point_fingers_draw_no_grey(ax, rect_result):
    drawn = plot_icr(rect_result, ax, unreachable_kw={"color": "black"})
    assert drawn.unreachable == () and grey_lines(ax) == []


def test_plot_icr_unreachable_without_grasp(ax):
    res = icropt.optimal_icr(COMB, 20, mode="stretch", finger_radius=COMB_RADIUS, certify=False)
    assert not res.found
    drawn = plot_icr(res, ax)
    assert len(drawn.unreachable) == 2 and drawn.legend is not None


def test_plot_icr_unreachable_style(ax, comb_result):
    drawn = plot_icr(comb_result, ax, unreachable_kw={"color": "gold", "linewidth": 7})
    assert all(ln.get_linewidth() == 7 for ln in drawn.unreachable)
    with pytest.raises(ParameterError, match="unreachable_kw"):
        plot_icr(comb_result, ax, unreachable_kw=["gold"])


def test_plot_alternatives_numbers_each_region(ax, comb_sites):
    drawn = plot_alternatives(comb_sites, ax)
    assert len(drawn.regions) == len(drawn.labels) == 3
    geom = comb_sites[0].geometry
    for k, (pair, texts) in enumerate(zip(drawn.regions, drawn.labels, strict=True)):
        colours = ALTERNATIVE_COLOURS[k]
        assert [ln.get_color() for ln in pair] == list(colours)
        assert [t.get_text() for t in texts] == [str(k + 1)] * 2
        for line, text, reg in zip(pair, texts, comb_sites[k].regions, strict=True):
            assert np.allclose(np.column_stack(line.get_data()), reg.points)
            # beside the region's middle, outside the material
            at = shapely.Point(text.get_position())
            assert not geom.contains(at)
            assert at.distance(reg.linestring) < 0.05 * icropt.grasp_object(geom).scale
    names = [t.get_text() for t in drawn.legend.get_texts()]
    assert names[:3] == [f"{k + 1}: value {s.value:.4g}" for k, s in enumerate(comb_sites)]
    assert names[3].startswith("unreachable")
    assert len(drawn.unreachable) == 2 and drawn.cones == ()
    assert ax.get_title().startswith("3 grasp sites")


def test_plot_alternatives_cones_and_colours(ax, comb_sites):
    drawn = plot_alternatives(comb_sites, ax, show_cones=True, colors=[("k", "m")], legend=False)
    assert len(drawn.cones) == 12 and drawn.legend is None
    assert all(pair[0].get_color() == "k" for pair in drawn.regions)


@pytest.mark.parametrize(
    "results, words",
    [
        ((), "empty"),
        (None, "sequence"),
        ("sites", "sequence"),
        ((1, 2), "not an ICR"),
    ],
)
def test_plot_alternatives_bad_results(ax, results, words):
    with pytest.raises(ParameterError, match=words):
        plot_alternatives(results, ax)


def test_plot_alternatives_refuses_mixed_and_empty_results(ax, comb_sites, rect_result):
    with pytest.raises(ParameterError, match="another object"):
        plot_alternatives([comb_sites[0], rect_result], ax)
    none = icropt.optimal_icr(shapes.triangle(), 20, certify=False)
    with pytest.raises(ParameterError, match="no regions"):
        plot_alternatives([none], ax)
    with pytest.raises(ParameterError, match="sequence of ICR"):
        plot_alternatives(comb_sites[0], ax)
    with pytest.raises(ParameterError, match="colors"):
        plot_alternatives(comb_sites, ax, colors=["red"])


def assert_on_width_curve(geometry, rings, width, segments) -> None:
    obj = icropt.grasp_object(geometry)
    r1, r2 = (obj.rings[r] for r in rings)
    pts = np.concatenate([np.asarray(s) for s in segments])
    assert pts.shape[0] > 0
    assert pts[:, 0].min() >= 0 and pts[:, 0].max() <= r1.length
    assert pts[:, 1].min() >= 0 and pts[:, 1].max() <= r2.length
    p, _ = r1.point_at(pts[:, 0])
    q, _ = r2.point_at(pts[:, 1])
    dist = np.hypot(*(p - q).T)
    assert np.abs(dist - width).max() <= CURVE_RTOL * width * 10


@pytest.mark.parametrize(
    "geometry, rings, width",
    [
        (RECT_2x1, (0, 0), 1.5),  # parallel edges: straight lines
        (COMB, (0, 0), 4.0),
        (shapes.letter_a(), (0, 1), 2.0),
        (shapes.star(9, seed=3), (0, 0), 0.8),
    ],
)
def test_width_limit_curve_is_exact(geometry, rings, width):
    curve = width_limit_curve(geometry, rings, width)
    assert not curve.is_empty
    assert_on_width_curve(geometry, rings, width, [g.coords for g in curve.geoms])
    # it separates the pairs within the limit from those beyond: sample both sides
    obj = icropt.grasp_object(geometry)
    r1, r2 = (obj.rings[r] for r in rings)
    rng = np.random.default_rng(7)
    u, v = rng.uniform(0, r1.length, 400), rng.uniform(0, r2.length, 400)
    d = np.hypot(*(r1.point_at(u)[0] - r2.point_at(v)[0]).T)
    assert (d < width).any() and (d > width).any()


def test_width_limit_curve_rectangle_lines():
    # bottom (u in 0..2, x = u) against top (u' in 3..5, x' = 5 - u'): parallel
    # edges 1 apart, so the curve is the lines |x - x'| = sqrt(1.5^2 - 1)
    curve = width_limit_curve(RECT_2x1, (0, 0), 1.5)
    half = np.sqrt(1.5**2 - 1)
    cell = []
    for g in curve.geoms:
        xy = np.asarray(g.coords)
        if np.all(xy[:, 0] <= 2) and np.all((xy[:, 1] >= 3) & (xy[:, 1] <= 5)):
            cell.append(xy)
    assert len(cell) == 2
    for xy in cell:
        assert np.allclose(np.abs(xy[:, 0] - (5 - xy[:, 1])), half)


def test_width_limit_curve_empty_beyond_the_object():
    assert width_limit_curve(RECT_2x1, (0, 0), 10.0).is_empty
    assert width_limit_curve(two_part_object(), (0, 1), 0.5).is_empty


@pytest.mark.parametrize(
    "kw, words",
    [
        ({"max_width": 0}, "max_width"),
        ({"max_width": -1}, "max_width"),
        ({"max_width": float("nan")}, "max_width"),
        ({"max_width": "1"}, "max_width"),
        ({"rings": (0, 3)}, "rings"),
        ({"rings": 0}, "rings"),
    ],
)
def test_width_limit_curve_bad_arguments(kw, words):
    with pytest.raises(ParameterError, match=words):
        width_limit_curve(RECT_2x1, **{"rings": (0, 0), "max_width": 1.5, **kw})


def test_cspace_draws_the_width_limit_and_bands(ax, comb_result):
    drawn = plot_configuration_space(result=comb_result, ax=ax)
    assert isinstance(drawn.width_limit, LineCollection)
    assert_on_width_curve(COMB, (0, 0), 4.0, drawn.width_limit.get_segments())
    # slots on both axes: two vertical and two horizontal bands over the domain
    bands = [(p.get_x(), p.get_y(), p.get_width(), p.get_height()) for p in drawn.unreachable]
    want = [(9, 0, 5, 24), (15, 0, 5, 24), (0, 9, 24, 5), (0, 15, 24, 5)]
    assert np.allclose(bands, want, atol=1e-9)
    assert all(p.get_facecolor()[:3] == matplotlib.colors.to_rgb(UNREACHABLE_COLOUR)
               for p in drawn.unreachable)  # fmt: skip
    names = [t.get_text() for t in drawn.legend.get_texts()]
    assert names == [
        "|p(u) - p'(u')| = 4 (max width)",
        f"unreachable (fingertip radius {COMB_RADIUS:g})",
    ]
    # the optimal rectangle misses the bands and lies within the limit
    (rect,) = drawn.rectangle
    x0, y0 = rect.get_xy()
    for a, _, w, _ in bands[:2]:
        assert x0 + rect.get_width() <= a or x0 >= a + w
        assert y0 + rect.get_height() <= a or y0 >= a + w


def test_cspace_gripper_options_without_result(ax):
    drawn = plot_configuration_space(COMB, (0, 0), ax=ax, max_width=4.0, finger_radius=0.6)
    assert drawn.width_limit is not None and len(drawn.unreachable) == 4
    plain = plot_configuration_space(COMB, (0, 0), ax=ax, finger_radius=0)
    assert plain.unreachable == () and plain.width_limit is None and plain.legend is None
    with pytest.raises(ParameterError, match="finger_radius"):
        plot_configuration_space(COMB, (0, 0), ax=ax, finger_radius=-1)
    with pytest.raises(ParameterError, match="max_width"):
        plot_configuration_space(COMB, (0, 0), ax=ax, max_width=0)


def test_cspace_numbers_the_alternatives(ax, comb_sites):
    drawn = plot_configuration_space(alternatives=comb_sites, ax=ax)
    assert len(drawn.alternatives) == 3 and drawn.alternatives[0] == drawn.rectangle
    on_pair = [s for s in comb_sites if {r.ring for r in s.regions} == {0}]
    assert sorted(t.get_text() for t in drawn.labels) == [str(k + 1) for k in range(len(on_pair))]
    for k, rects in enumerate(drawn.alternatives[1:], start=1):
        assert all(r.get_edgecolor()[:3] == matplotlib.colors.to_rgb(ALTERNATIVE_COLOURS[k][0])
                   for r in rects)  # fmt: skip


def test_plot_result_of_alternatives(comb_sites):
    from matplotlib.figure import Figure

    drawn = plot_result(comb_sites, Figure())
    assert drawn.icr is None and len(drawn.alternatives.regions) == 3
    assert drawn.configuration_space.inset is None
    assert len(drawn.configuration_space.labels) == 3
    with pytest.raises(ParameterError, match="empty"):
        plot_result((), Figure())


# ---------------------------------------------------------------- labels apart, cones behind

WRENCH_FILE = "examples/wrench.wkt"


def wrench_sites(k: int = 3, **kw):
    from pathlib import Path as FilePath

    geom = (FilePath(__file__).resolve().parent.parent / WRENCH_FILE).read_text()
    return icropt.top_icrs(geom, k, 20, max_width=100.0, certify=False, **kw)


def label_boxes(fig, texts):
    """Each label's box (its text and its round frame) in display pixels, as drawn."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.transforms import Bbox

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    boxes = []
    for t in texts:
        extent = t.get_window_extent(renderer)
        patch = t.get_bbox_patch()
        if patch is not None:
            extent = Bbox.union([extent, patch.get_window_extent(renderer)])
        boxes.append(extent)
    return boxes


def assert_apart(boxes) -> None:
    for i in range(len(boxes)):
        for j in range(i):
            a, b = boxes[i], boxes[j]
            inter = min(a.x1, b.x1) - max(a.x0, b.x0), min(a.y1, b.y1) - max(a.y0, b.y0)
            assert min(inter) <= 0, (i, j, a, b)


def test_top_labels_do_not_overlap_on_the_wrench():
    """The wrench's three sites touch along the handle: their rectangles in
    configuration space touch too, and their numbers were drawn on each other."""
    from matplotlib.figure import Figure

    sites = wrench_sites()
    fig = Figure(layout="constrained")
    drawn = plot_result(sites, fig)
    cs = drawn.configuration_space.labels
    alt = [t for pair in drawn.alternatives.labels for t in pair]
    assert [t.get_text() for t in cs] == ["1", "2", "3"]
    assert_apart(label_boxes(fig, cs))
    assert_apart(label_boxes(fig, alt))
    # each label stays inside its panel (they are clipped to it)
    for ax, texts in ((drawn.configuration_space.ax, cs), (drawn.alternatives.ax, alt)):
        frame = ax.get_window_extent()
        for box in label_boxes(fig, texts):
            assert frame.x0 <= box.x0 and box.x1 <= frame.x1
            assert frame.y0 <= box.y0 and box.y1 <= frame.y1


def test_alternatives_alone_keep_labels_apart():
    sites = wrench_sites(5)
    fig, ax = plt.subplots(figsize=(8, 3))
    try:
        drawn = plot_alternatives(sites, ax=ax)
        assert_apart(label_boxes(fig, [t for pair in drawn.labels for t in pair]))
    finally:
        plt.close(fig)


@pytest.mark.parametrize("top", [False, True])
def test_cones_are_drawn_behind_the_regions_and_inside_the_material(top):
    """On the wrench's 40-wide handle a cone 37 long crossed the handle and the
    other finger's region: now behind every region and clipped to the material."""
    from matplotlib.figure import Figure

    sites = wrench_sites()
    fig = Figure()
    if top:
        drawn = plot_alternatives(sites, fig.subplots(), show_cones=True)
        regions = [ln for pair in drawn.regions for ln in pair]
        labels = [t for pair in drawn.labels for t in pair]
    else:
        drawn = plot_icr(sites[0], fig.subplots())
        regions, labels = list(drawn.regions), []
    assert drawn.cones
    top_cone = max(c.get_zorder() for c in drawn.cones)
    assert top_cone < min(r.get_zorder() for r in regions)
    assert all(top_cone < t.get_zorder() for t in labels)
    assert all(p.get_zorder() < min(c.get_zorder() for c in drawn.cones) for p in drawn.object)
    # clipped to the object: no point of a cone's visible part outside the material
    outline = drawn.object[0].get_path()
    for cone in drawn.cones:
        clip = cone.get_clip_path()
        assert clip is not None
        path, _ = clip.get_transformed_path_and_affine()
        assert np.allclose(path.vertices, outline.vertices)
