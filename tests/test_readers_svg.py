"""Tests of icropt.readers.svg: SVG drawings to outlines (files written by the tests)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon, Polygon
from support_readers import svg_path_data, write_svg

import icropt
from icropt import shapes
from icropt.errors import NotPolygonalError, ParameterError, ParseError, SelfIntersectionError
from icropt.readers import read_geometry_file, read_outline

pytest.importorskip("svgelements")

#: The same object through two formats.
VALUE_RTOL = 1e-9


def test_letter_a_gives_the_value_of_the_wkt(tmp_path):
    a = shapes.letter_a()
    path = write_svg(tmp_path / "a.svg", f'<path id="A" d="{svg_path_data(a)}"/>')
    out = read_outline(path)
    assert out.format == "svg"
    assert out.note.startswith("svg: 2 outlines from 1 path; ")
    assert out.geometry.equals_exact(a, 0)  # y flipped back, vertices exact
    text = (Path(__file__).resolve().parents[1] / "examples" / "letter-a.wkt").read_text()
    wkt = icropt.optimal_icr(text, 20)
    res = icropt.optimal_icr(out.geometry, 20)
    assert res.value == pytest.approx(wkt.value, rel=VALUE_RTOL)


def test_every_shape_element_and_the_y_flip(tmp_path):
    body = (
        '<rect x="0" y="0" width="100" height="60"/>'
        '<circle cx="30" cy="30" r="10"/>'
        '<ellipse cx="70" cy="30" rx="15" ry="8"/>'
        '<polygon points="120,0 160,0 140,40"/>'
        '<polyline points="170,0 200,0 200,30"/>'
        '<line x1="0" y1="0" x2="300" y2="300"/>'
    )
    out = read_outline(write_svg(tmp_path / "shapes.svg", body), flatten_tolerance=0.001)
    geom = out.geometry
    assert isinstance(geom, MultiPolygon) and len(geom.geoms) == 3
    rect = max(geom.geoms, key=lambda p: p.area)
    assert rect.bounds == (0.0, -60.0, 100.0, 0.0)  # y = -y_svg
    assert len(rect.interiors) == 2  # the circle and the ellipse nest inside: holes
    assert out.details["elements"] == {
        "circle": 1,
        "ellipse": 1,
        "polygon": 1,
        "polyline": 1,
        "rect": 1,
    }
    holes = sorted(Polygon(h).area for h in rect.interiors)
    assert holes == pytest.approx(sorted([np.pi * 100, np.pi * 120]), rel=1e-3)


@pytest.mark.parametrize("tol", [1.0, 0.1, 0.01])
def test_curves_stay_within_the_flatten_tolerance(tmp_path, tol):
    path = write_svg(tmp_path / "c.svg", '<circle cx="0" cy="0" r="50"/>')
    geom = read_geometry_file(path, flatten_tolerance=tol)
    pts = shapely.get_coordinates(geom.exterior)
    assert np.allclose(np.hypot(*pts.T), 50, atol=1e-9)  # vertices on the circle
    mid = 0.5 * (pts[1:] + pts[:-1])
    sagitta = 50 - np.hypot(*mid.T)
    assert sagitta.max() <= tol
    assert sagitta.max() > tol / 5  # not needlessly fine


def test_bezier_curves_are_flattened(tmp_path):
    path = write_svg(tmp_path / "b.svg", '<path d="M 0 0 C 0 -100 100 -100 100 0 Q 50 50 0 0 Z"/>')
    coarse = read_geometry_file(path, flatten_tolerance=1.0)
    fine = read_geometry_file(path, flatten_tolerance=0.001)
    assert len(fine.exterior.coords) > len(coarse.exterior.coords) > 8
    assert coarse.hausdorff_distance(fine) <= 1.0
    assert coarse.area == pytest.approx(fine.area, rel=0.02)


def test_transforms_and_view_box(tmp_path):
    body = '<g transform="translate(10 20) scale(2)"><rect x="0" y="0" width="5" height="3"/></g>'
    root = 'width="100mm" height="50mm" viewBox="0 0 200 100"'
    geom = read_geometry_file(write_svg(tmp_path / "t.svg", body, root))
    # user units (the viewBox's), not millimetres or pixels
    assert geom.bounds == pytest.approx((10.0, -26.0, 20.0, -20.0))


def test_default_tolerance_is_relative_to_the_drawing(tmp_path):
    out = read_outline(write_svg(tmp_path / "c.svg", '<circle cx="0" cy="0" r="1000"/>'))
    assert out.details["flatten_tolerance"] == pytest.approx(1e-3 * 2000 * np.sqrt(2))
    assert "curves flattened to within 2.83 user units" in out.note


def test_crossing_outlines_are_named(tmp_path):
    body = (
        '<rect id="left" x="0" y="0" width="10" height="10"/>'
        '<rect x="5" y="5" width="10" height="10"/>'
    )
    match = r"<rect id='left'> and <rect> number 2 cross"
    with pytest.raises(SelfIntersectionError, match=match):
        read_geometry_file(write_svg(tmp_path / "x.svg", body))


def test_self_crossing_path(tmp_path):
    body = '<path id="bow" d="M 0 0 L 10 10 L 10 0 L 0 10 Z"/>'
    with pytest.raises(
        SelfIntersectionError, match=r"<path id='bow'> crosses itself near \(5, -5\)"
    ):
        read_geometry_file(write_svg(tmp_path / "bow.svg", body))


@pytest.mark.parametrize(
    ("content", "error", "match"),
    [
        (
            "<svg xmlns='http://www.w3.org/2000/svg'><text>hi</text></svg>",
            NotPolygonalError,
            "no path",
        ),
        (
            "<svg xmlns='http://www.w3.org/2000/svg'><path d='M 0 0 L 5 5 L 0 0'/></svg>",
            NotPolygonalError,
            "area",
        ),
        ("<svg><rect", ParseError, "not an SVG file"),
    ],
)
def test_bad_drawings(tmp_path, content, error, match):
    path = tmp_path / "bad.svg"
    path.write_text(content, encoding="utf-8")
    with pytest.raises(error, match=match):
        read_geometry_file(path)


def test_bad_tolerance(tmp_path):
    path = write_svg(tmp_path / "c.svg", '<circle cx="0" cy="0" r="1"/>')
    with pytest.raises(ParameterError, match="flatten_tolerance must be > 0"):
        read_geometry_file(path, flatten_tolerance=0)


def test_missing_extra(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "svgelements", None)
    path = write_svg(tmp_path / "c.svg", '<circle cx="0" cy="0" r="1"/>')
    with pytest.raises(
        ParseError, match=r"reading SVG needs the optional extra: pip install 'icropt\[io\]'"
    ):
        read_geometry_file(path)


def test_an_outline_drawn_twice_counts_once(tmp_path):
    body = '<rect x="0" y="0" width="4" height="2"/><rect x="0" y="0" width="4" height="2"/>'
    geom = read_geometry_file(write_svg(tmp_path / "twice.svg", body))
    assert isinstance(geom, Polygon) and geom.area == 8.0
