"""Tests of icropt.plotting: the artists drawn, defaults, wrapping, files written."""

from __future__ import annotations

import dataclasses

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.patches import PathPatch, Rectangle, Wedge
from matplotlib.path import Path
from support import RECT_2x1, two_part_object

import icropt
from icropt import shapes
from icropt.errors import ICRError, ParameterError
from icropt.plotting import FINGER_COLOURS, plot_configuration_space, plot_icr

#: The 2x1 rectangle, its first vertex half-way up the left edge: the region on
#: that edge runs past the ring's start, so its rectangle wraps past L.
RECT_WRAPPED = "POLYGON ((0 0.5, 0 0, 2 0, 2 1, 0 1, 0 0.5))"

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
    out = plot_icr(rect_result, ax)
    assert out is ax
    lines = finger_lines(ax)
    assert len(lines) == 2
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


def test_plot_icr_new_figure(rect_result):
    ax = plot_icr(rect_result)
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
    out = plot_configuration_space(RECT_2x1, ax=ax)
    assert out is ax
    assert ax.get_xlim() == (0.0, 6.0) and ax.get_ylim() == (0.0, 6.0)
    assert ax.get_xlabel() == "u (finger 1, ring 0)"
    assert ax.get_ylabel() == "u' (finger 2, ring 0)"
    assert "20" in ax.get_title()
    assert patches_of(ax, Rectangle) == []
    g = icropt.graspable_set(RECT_2x1, 20, rings=(0, 0))
    fills = patches_of(ax, PathPatch)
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
        assert left.get_xlabel() == "u (finger 1, ring 2)"
        assert right.get_xlabel() == "u (finger 1, ring 1)"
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
    assert ax.get_xlabel() == f"u (finger 1, ring {r1})"
    assert ax.get_ylabel() == f"u' (finger 2, ring {r2})"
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
    assert ax.get_xlabel() == "u (finger 1, ring 0)"
    assert patches_of(ax, Rectangle) == []
    assert patches_of(ax, PathPatch) == []  # G is empty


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
    ax = plot_configuration_space(RECT_2x1)
    try:
        assert isinstance(ax, Axes)
    finally:
        plt.close(ax.figure)


# ---------------------------------------------------------------- files


@pytest.mark.parametrize("ext", ["png", "svg"])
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
    else:
        assert b"<svg" in data[:2000]
