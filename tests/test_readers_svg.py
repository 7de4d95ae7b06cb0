"""Tests of icropt.readers.svg: SVG drawings to outlines (files written by the tests)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon, Polygon
from support_readers import FORMAT_VALUE_RTOL, VERTEX_ATOL, svg_path_data, write_svg

import icropt
from icropt import shapes
from icropt.errors import (
    GeometryError,
    NonFiniteError,
    NotPolygonalError,
    ParameterError,
    ParseError,
    SelfIntersectionError,
    TooLargeError,
)
from icropt.readers import read_geometry_file, read_outline

pytest.importorskip("svgelements")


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
    assert res.value == pytest.approx(wkt.value, rel=FORMAT_VALUE_RTOL)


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
    assert "coordinates in px; curves flattened to within 2.83 px;" in out.note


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


# ---------------------------------------------------------------- transforms, exactly


def rotation(deg: float, cx: float = 0.0, cy: float = 0.0) -> np.ndarray:
    a = np.deg2rad(deg)
    r = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
    return translation(cx, cy) @ r @ translation(-cx, -cy)


def translation(tx: float, ty: float) -> np.ndarray:
    return np.array([[1.0, 0.0, tx], [0.0, 1.0, ty], [0.0, 0.0, 1.0]])


def affine(a, b, c, d, e, f) -> np.ndarray:
    return np.array([[a, c, e], [b, d, f], [0.0, 0.0, 1.0]])


#: Each case: how the shape is wrapped (its own transform, groups, <use>), and
#: the matrix SVG applies, written out by hand.
TRANSFORMS = {
    "rotate": ('<g transform="rotate(15 40 20)">{}</g>', rotation(15, 40, 20)),
    "skewX": ('<g transform="skewX(30)">{}</g>', affine(1, 0, np.tan(np.pi / 6), 1, 0, 0)),
    "skewY": ('<g transform="skewY(-20)">{}</g>', affine(1, np.tan(-np.pi / 9), 0, 1, 0, 0)),
    "mirror": ('<g transform="scale(-1, 1)">{}</g>', affine(-1, 0, 0, 1, 0, 0)),
    "matrix": (
        '<g transform="matrix(0.8 0.3 -0.4 0.9 5 7)">{}</g>',
        affine(0.8, 0.3, -0.4, 0.9, 5, 7),
    ),
    "nested groups": (
        '<g transform="translate(10,10)"><g transform="rotate(-30) scale(2 0.5)">{}</g></g>',
        translation(10, 10) @ rotation(-30) @ affine(2, 0, 0, 0.5, 0, 0),
    ),
    "use": (
        '<defs>{}</defs><use href="#s" x="3" y="-4" transform="skewX(-15) rotate(40)"/>',
        affine(1, 0, np.tan(np.deg2rad(-15)), 1, 0, 0) @ rotation(40) @ translation(3, -4),
    ),
}
#: The shape's own transform, composed after the cases' (innermost).
OWN = ' transform="rotate(5)"'
OWN_MATRIX = rotation(5)

#: Polygonal shapes (with id "s") and their vertices in local coordinates.
POLYGONAL = {
    "rect": (
        '<rect id="s" x="2" y="3" width="20" height="10"{}/>',
        [(2, 3), (22, 3), (22, 13), (2, 13)],
    ),
    "polygon": ('<polygon id="s" points="0,0 30,5 12,25"{}/>', [(0, 0), (30, 5), (12, 25)]),
    "polyline": ('<polyline id="s" points="0,0 30,5 12,25"{}/>', [(0, 0), (30, 5), (12, 25)]),
    "path": ('<path id="s" d="M 1 1 h 20 l -5 10 Z"{}/>', [(1, 1), (21, 1), (16, 11)]),
}


def mapped(m: np.ndarray, pts) -> np.ndarray:
    p = np.asarray(pts, dtype=float)
    return p @ m[:2, :2].T + m[:2, 2]


def as_path(pts: np.ndarray) -> str:
    """A <path> through the points (SVG coordinates), closed."""
    return '<path d="M ' + " L ".join(f"{float(x)!r} {float(y)!r}" for x, y in pts) + ' Z"/>'


@pytest.mark.parametrize("case", list(TRANSFORMS))
@pytest.mark.parametrize("shape", list(POLYGONAL))
def test_polygonal_shape_under_transform_equals_the_path(tmp_path, shape, case):
    wrap, m = TRANSFORMS[case]
    element, local = POLYGONAL[shape]
    got = read_outline(write_svg(tmp_path / "s.svg", wrap.format(element.format(OWN))))
    expected = mapped(m @ OWN_MATRIX, local)
    ref = read_geometry_file(write_svg(tmp_path / "p.svg", as_path(expected)))
    assert got.geometry.equals_exact(ref, VERTEX_ATOL)
    assert got.details["elements"] == {shape: 1}


#: Curved shapes (with id "s") and the residual of a local point on their outline.
def _on_circle(p):
    return np.hypot(p[:, 0] - 30, p[:, 1] - 20) - 10


def _on_ellipse(p):
    return np.hypot((p[:, 0] - 30) / 12, (p[:, 1] - 20) / 5) - 1


def _on_rounded_rect(p):
    # x in [2, 42], y in [3, 23], corners rx = 6, ry = 3: scaled to unit-circle corners
    q = np.column_stack([(p[:, 0] - 22) / 6, (p[:, 1] - 13) / 3])
    half = np.array([20 / 6 - 1, 10 / 3 - 1])
    d = np.abs(q) - half
    return np.hypot(*np.maximum(d, 0).T) + np.minimum(d.max(axis=1), 0) - 1


CURVED = {
    "circle": ('<circle id="s" cx="30" cy="20" r="10"{}/>', _on_circle, np.pi * 100),
    "ellipse": ('<ellipse id="s" cx="30" cy="20" rx="12" ry="5"{}/>', _on_ellipse, np.pi * 60),
    "rounded rect": (
        '<rect id="s" x="2" y="3" width="40" height="20" rx="6" ry="3"{}/>',
        _on_rounded_rect,
        800 - (4 - np.pi) * 18,
    ),
}


@pytest.mark.parametrize("case", list(TRANSFORMS))
@pytest.mark.parametrize("shape", list(CURVED))
def test_curved_shape_under_transform_lies_on_the_mapped_curve(tmp_path, shape, case):
    wrap, m = TRANSFORMS[case]
    element, residual, area = CURVED[shape]
    tol = 0.01
    path = write_svg(tmp_path / "s.svg", wrap.format(element.format(OWN)))
    geom = read_geometry_file(path, flatten_tolerance=tol)
    full = m @ OWN_MATRIX
    pts = shapely.get_coordinates(geom.exterior)
    svg_xy = np.column_stack([pts[:, 0], -pts[:, 1]])  # undo the y flip
    local = mapped(np.linalg.inv(full), svg_xy)
    assert np.abs(residual(local)).max() <= VERTEX_ATOL  # every vertex on the mapped curve
    # within the tolerance of the mapped curve (a dense sampling of it), not needlessly fine
    det = abs(np.linalg.det(full[:2, :2]))
    assert geom.area == pytest.approx(area * det, rel=1e-2)
    mid = 0.5 * (local[1:] + local[:-1])
    sagitta = np.abs(residual(mid)) * np.linalg.norm(full[:2, :2], 2)
    assert sagitta.max() <= 1.0001 * tol * max(1.0, np.linalg.cond(full[:2, :2]))


def test_the_same_circle_as_a_path_of_arcs(tmp_path):
    """A skewed circle equals the ellipse SVG would draw for it, written as arcs in place."""
    m = affine(1, 0, np.tan(np.pi / 6), 1, 0, 0) @ rotation(20)
    lin = m[:2, :2] * 10  # the circle's radius 10, centred at (30, 20)
    u, s, _ = np.linalg.svd(lin)
    c = mapped(m, [(30, 20)])[0]
    phi = np.degrees(np.arctan2(u[1, 0], u[0, 0]))
    a, b = c + s[0] * u[:, 0], c - s[0] * u[:, 0]
    arc = f"A {float(s[0])!r} {float(s[1])!r} {float(phi)!r} 0 1"
    a, b = [float(v) for v in a], [float(v) for v in b]
    d = f"M {a[0]!r} {a[1]!r} {arc} {b[0]!r} {b[1]!r} {arc} {a[0]!r} {a[1]!r} Z"
    tol = 1e-3
    circle = read_geometry_file(
        write_svg(
            tmp_path / "c.svg",
            '<g transform="skewX(30)"><circle cx="30" cy="20" r="10" transform="rotate(20)"/></g>',
        ),
        flatten_tolerance=tol,
    )
    path = read_geometry_file(
        write_svg(tmp_path / "p.svg", f'<path d="{d}"/>'), flatten_tolerance=tol
    )
    assert circle.hausdorff_distance(path) <= 2 * tol
    assert circle.area == pytest.approx(path.area, rel=1e-4)
    assert circle.area == pytest.approx(np.pi * s[0] * s[1], rel=1e-4)


def test_a_line_is_ignored_and_counted(tmp_path):
    body = '<rect width="4" height="2"/><line x1="0" y1="0" x2="9" y2="9" transform="skewX(10)"/>'
    out = read_outline(write_svg(tmp_path / "l.svg", body))
    assert out.details["ignored"] == {"line": 1}
    assert out.note.endswith("; ignored: 1 line")
    assert out.geometry.area == 8.0


# ---------------------------------------------------------------- the drawings

MM_ROOT = 'width="100mm" height="100mm" viewBox="0 0 100 100"'


def test_a_rotated_rect_in_a_translated_group(tmp_path):
    """Read before as a 21.17 x 10.58 box at the origin (local coordinates, scaled twice)."""
    body = (
        '<g transform="translate(10,10)">'
        '<rect width="80" height="40" transform="rotate(15 40 20)"/></g>'
    )
    out = read_outline(write_svg(tmp_path / "r.svg", body, MM_ROOT))
    corners = mapped(
        translation(10, 10) @ rotation(15, 40, 20), [(0, 0), (80, 0), (80, 40), (0, 40)]
    )
    expected = Polygon(np.column_stack([corners[:, 0], -corners[:, 1]]))
    assert out.geometry.equals_exact(expected, VERTEX_ATOL)
    assert out.details["unit"] == "mm" and out.details["unit_mm"] == 1.0
    assert "coordinates in mm" in out.note
    res = icropt.optimal_icr(out.geometry, 20, certify=False)
    assert res.value == pytest.approx(icropt.optimal_icr(expected, 20, certify=False).value)


def test_a_skewed_rect_keeps_its_area(tmp_path):
    """Read before with area 14 instead of 200."""
    body = '<rect x="5" y="5" width="20" height="10" transform="skewX(40)"/>'
    geom = read_geometry_file(write_svg(tmp_path / "k.svg", body, MM_ROOT))
    assert geom.area == pytest.approx(200.0, rel=1e-12)


INKSCAPE = """<?xml version="1.0" encoding="UTF-8" standalone="no"?>
<svg xmlns="http://www.w3.org/2000/svg"
   xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape"
   xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd"
   width="210mm" height="297mm" viewBox="0 0 210 297" version="1.1" id="svg1">
  <sodipodi:namedview id="namedview1" inkscape:document-units="mm"/>
  <defs id="defs1"/>
  <g inkscape:label="Layer 1" inkscape:groupmode="layer" id="layer1"
     transform="translate(-12.5,31.75)">
    <rect style="fill:#cccccc;stroke:#000000;stroke-width:0.26"
       id="plate" width="90" height="50" x="40" y="40" transform="rotate(12)"/>
    <ellipse style="fill:#ffffff" id="bore" cx="86" cy="72" rx="9" ry="5"
       transform="rotate(-25 86 72)"/>
  </g>
  <g inkscape:label="Notes" inkscape:groupmode="layer" id="layer2">
    <path style="fill:none;stroke:#ff0000" d="M 10,110 H 90" id="dimension"/>
    <text x="10" y="10" id="text1"><tspan id="tspan1" x="10" y="10">plate, 3 mm</tspan></text>
  </g>
</svg>
"""


def test_an_inkscape_plate_with_a_rotated_ellipse_hole(tmp_path):
    """Read before with the hole as a separate part outside the plate."""
    path = tmp_path / "part.svg"
    path.write_text(INKSCAPE, encoding="utf-8")
    out = read_outline(path)
    geom = out.geometry
    assert isinstance(geom, Polygon) and len(geom.interiors) == 1
    assert out.note.startswith("svg: 2 outlines from 1 ellipse, 1 rect; coordinates in mm;")
    assert out.note.endswith("1 part, 1 hole; ignored: 1 path without area, 1 text")
    # the plate: the rect rotated, then moved with its layer, y flipped
    m = translation(-12.5, 31.75) @ rotation(12)
    corners = mapped(m, [(40, 40), (130, 40), (130, 90), (40, 90)])
    plate = Polygon(np.column_stack([corners[:, 0], -corners[:, 1]]))
    assert Polygon(geom.exterior).equals_exact(plate, VERTEX_ATOL)
    hole = Polygon(geom.interiors[0])
    tol = out.details["flatten_tolerance"]
    assert np.pi * 45 - 30 * tol <= hole.area <= np.pi * 45  # chords inside the curve
    centre = mapped(translation(-12.5, 31.75), [(86, 72)])[0]
    assert hole.centroid.distance(shapely.Point(centre[0], -centre[1])) < 1e-6


@pytest.mark.parametrize(
    ("root", "unit", "unit_mm", "shown"),
    [
        (
            'width="100mm" height="50mm" viewBox="0 0 200 100"',
            "user unit",
            0.5,
            "user units of 0.5 mm",
        ),
        ('width="4in" height="3in" viewBox="0 0 4 3"', "in", 25.4, "in"),
        ('width="595.3pt" height="841.9pt" viewBox="0 0 595.3 841.9"', "pt", 25.4 / 72, "pt"),
        ('width="100mm" height="50mm"', "px", 25.4 / 96, "px"),  # no viewBox: px
        ('viewBox="0 0 100 50"', "px", 25.4 / 96, "px"),
        ('width="100%" viewBox="0 0 100 50"', "px", 25.4 / 96, "px"),
        (
            'width="100mm" height="100mm" viewBox="0 0 100 50" preserveAspectRatio="none"',
            "user unit",
            None,
            "user units (the drawing gives no physical size)",
        ),
        ('width="100mm" height="100mm" viewBox="0 0 100 50"', "mm", 1.0, "mm"),  # meet
    ],
)
def test_the_unit_is_read_from_the_root(tmp_path, root, unit, unit_mm, shown):
    out = read_outline(write_svg(tmp_path / "u.svg", '<rect width="4" height="2"/>', root))
    assert out.details["unit"] == unit
    assert out.details["unit_mm"] == (None if unit_mm is None else pytest.approx(unit_mm))
    assert f"; coordinates in {shown};" in out.note


# ---------------------------------------------------------------- bad values, named

RECT = '<rect id="r" width="80" height="40"{}/>'


@pytest.mark.parametrize(
    ("body", "error", "match"),
    [
        (
            RECT.format(' transform="scale(0)"'),
            GeometryError,
            r"<rect id='r'>: transform 'scale\(0\)' is singular",
        ),
        (
            RECT.format(' transform="translate(1) scale(2, 0)"'),
            GeometryError,
            r"'scale\(2, 0\)' is singular",
        ),
        (RECT.format(' transform="skewX(90)"'), GeometryError, r"'skewX\(90\)' is singular"),
        (RECT.format(' transform="matrix(1 2 2 4 0 0)"'), GeometryError, "is singular"),
        (
            f'<g id="layer" transform="scale(0 1)">{RECT.format("")}</g>',
            GeometryError,
            r"<g id='layer'>: transform 'scale\(0 1\)' is singular",
        ),
        (
            RECT.format(' transform="scale(1e-200) scale(1e-200)"'),
            GeometryError,
            r"<rect id='r'>: its transform chain 'scale\(1e-200\) scale\(1e-200\)' is singular",
        ),
        (
            RECT.format(' transform="scale(nan)"'),
            NonFiniteError,
            r"<rect id='r'>: transform 'scale\(nan\)' holds 'nan'",
        ),
        (RECT.format(' transform="rotate(Infinity)"'), NonFiniteError, "holds 'Infinity'"),
        ('<rect width="nan" height="40"/>', NonFiniteError, r"<rect> number 1: width holds 'nan'"),
        (
            '<path d="M 0 0 L 1e400 0 L 5 5 Z"/>',
            NonFiniteError,
            r"<path> number 1: d holds '1e400'",
        ),
        (
            '<polygon id="p" points="0,0 5,0 inf,5"/>',
            NonFiniteError,
            r"<polygon id='p'>: points holds 'inf'",
        ),
        (
            '<rect width="1e308" height="1e308" transform="scale(10)"/>',
            NonFiniteError,
            r"<rect> number 1 has a coordinate that overflows once transformed",
        ),
        (
            '<rect width="1e200" height="1e200"/>',
            GeometryError,
            r"<rect> number 1 reaches \(1e\+200, -?0\) once transformed, beyond the largest",
        ),
        (
            f'<g id="a">{RECT.format("")}<use href="#a" x="5"/></g>',
            ParseError,
            r"<use> number 1 refers to '#a', which contains it",
        ),
        ('<use id="u" href="#u"/>', ParseError, r"<use id='u'> refers to '#u'"),
        (
            '<g id="a"><use xlink:href="#b" xmlns:xlink="http://www.w3.org/1999/xlink"/></g>'
            '<g id="b"><use href="#a"/></g>',
            ParseError,
            "which contains it",
        ),
    ],
)
def test_bad_values_are_named(tmp_path, body, error, match):
    with pytest.raises(error, match=match):
        read_geometry_file(write_svg(tmp_path / "bad.svg", body, 'viewBox="0 0 100 100"'))


@pytest.mark.parametrize(
    ("root", "match"),
    [
        ('viewBox="0 0 0 100"', "viewBox '0 0 0 100' is not four numbers"),
        ('viewBox="0 0 nan 100"', "viewBox holds 'nan'"),
        ('width="0" viewBox="0 0 10 10"', "the SVG's width is '0': nothing is drawn"),
    ],
)
def test_bad_roots_are_named(tmp_path, root, match):
    with pytest.raises((ParseError, NonFiniteError), match=match):
        read_geometry_file(write_svg(tmp_path / "bad.svg", '<rect width="4" height="2"/>', root))


@pytest.mark.parametrize(
    ("data", "match"),
    [
        (b"<svg><rect", "not an SVG file: the XML does not parse"),
        (b"<html><body/></html>", r"not an SVG file: its root element is <html>"),
    ],
)
def test_not_svg(data, match):
    from icropt.readers.svg import read_svg

    with pytest.raises(ParseError, match=match):
        read_svg(data)


# ---------------------------------------------------------------- limits, before the work


@pytest.fixture
def no_svgelements_parse(monkeypatch):
    """Make svgelements' parse fail, to show a refusal comes before it."""
    import svgelements

    def refuse(*args, **kwargs):
        raise AssertionError("svgelements was asked to parse")

    monkeypatch.setattr(svgelements.SVG, "parse", staticmethod(refuse))


def test_many_rects_are_refused_on_the_xml(tmp_path, no_svgelements_parse):
    body = "".join(f'<rect x="{3 * i}" width="2" height="2"/>' for i in range(30))
    with pytest.raises(
        TooLargeError,
        match=r"at least 105 vertices \(21 shapes counted\), more than icropt reads \(100\)",
    ):
        read_outline(write_svg(tmp_path / "r.svg", body), max_vertices=100)


def test_a_long_path_is_refused_on_the_xml(tmp_path, no_svgelements_parse):
    d = "M 0 0 " + " ".join(f"L {i} {i % 7}" for i in range(1, 400)) + " Z"
    with pytest.raises(TooLargeError, match="at least 400 vertices"):
        read_outline(write_svg(tmp_path / "p.svg", f'<path d="{d}"/>'), max_vertices=300)


def test_a_use_bomb_is_refused_on_the_xml(tmp_path, no_svgelements_parse):
    """Ten levels of ten <use> each: 10^10 copies, refused after MAX_ELEMENTS."""
    from icropt.readers.svg import MAX_ELEMENTS

    body = '<defs><rect id="l0" width="1" height="1"/>'
    for k in range(1, 11):
        body += f'<g id="l{k}">' + f'<use href="#l{k - 1}"/>' * 10 + "</g>"
    body += '</defs><use href="#l10"/>'
    with pytest.raises(TooLargeError, match=f"more than {MAX_ELEMENTS} elements"):
        read_geometry_file(write_svg(tmp_path / "bomb.svg", body))


def test_nesting_too_deep(tmp_path, no_svgelements_parse):
    from icropt.readers.svg import MAX_DEPTH

    body = "<g>" * MAX_DEPTH + '<rect width="1" height="1"/>' + "</g>" * MAX_DEPTH
    with pytest.raises(
        ParseError, match=f"levels deep .*, more than icropt reads \\({MAX_DEPTH}\\)"
    ):
        read_geometry_file(write_svg(tmp_path / "deep.svg", body))


def test_hidden_and_defined_shapes_are_not_counted(tmp_path):
    """The count is a lower bound: shapes never drawn do not count against the limit."""
    many = '<rect width="2" height="2"/>' * 30
    body = f'<defs>{many}</defs><g style="display: none">{many}</g><rect width="4" height="2"/>'
    out = read_outline(write_svg(tmp_path / "h.svg", body), max_vertices=100)
    assert out.geometry.area == 8.0


@pytest.mark.parametrize("tol", [1e-300, 1e-11])
def test_a_tiny_tolerance_is_refused_not_run(tmp_path, tol):
    """1e-300 ended in a traceback (an array of 1e150 points)."""
    path = write_svg(
        tmp_path / "c.svg", '<circle cx="50" cy="50" r="40"/>', 'viewBox="0 0 100 100"'
    )
    with pytest.raises(ParameterError, match="below what double precision resolves"):
        read_geometry_file(path, flatten_tolerance=tol)


def test_a_small_tolerance_is_refused_from_the_count(tmp_path):
    path = write_svg(
        tmp_path / "c.svg", '<circle cx="50" cy="50" r="40"/>', 'viewBox="0 0 100 100"'
    )
    with pytest.raises(
        ParameterError,
        match=r"flatten_tolerance 1e-08: the SVG would have about 1\.4.e\+05 vertices",
    ):
        read_geometry_file(path, flatten_tolerance=1e-8, max_vertices=100_000)
