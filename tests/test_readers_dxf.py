"""Tests of icropt.readers.dxf: DXF drawings to outlines (files written by the tests with ezdxf)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon
from support_readers import write_dxf

import icropt
from icropt import shapes
from icropt.errors import NotPolygonalError, ParseError, SelfIntersectionError
from icropt.readers import read_geometry_file, read_outline

ezdxf = pytest.importorskip("ezdxf")

#: The same object through two formats.
VALUE_RTOL = 1e-9
LETTER_A = Path(__file__).resolve().parents[1] / "examples" / "letter-a.wkt"


def test_letter_a_gives_the_value_of_the_wkt(tmp_path):
    a = shapes.letter_a()
    out = read_outline(write_dxf(tmp_path / "a.dxf", [a]))
    assert out.format == "dxf"
    assert out.note.startswith("dxf: 2 outlines (2 LWPOLYLINE); ")
    assert out.geometry.equals_exact(a, 0)
    wkt = icropt.optimal_icr(LETTER_A.read_text(encoding="utf-8"), 20)
    res = icropt.optimal_icr(out.geometry, 20)
    assert res.value == pytest.approx(wkt.value, rel=VALUE_RTOL)


def test_curved_entities_nesting_and_ignored_ones(tmp_path):
    def extra(msp):
        msp.add_lwpolyline(
            [(10, 0), (14, 0, 0, 0, 1), (14, 2), (10, 2)], format="xyseb", close=True
        )
        msp.add_circle((1, 1), 0.5)  # a hole of the square below
        msp.add_ellipse((12, 1), major_axis=(0.5, 0), ratio=0.5)  # a hole of the polyline
        spline = msp.add_spline([(20, 0), (22, 2), (24, 0), (22, -1), (20, 0)])
        spline.closed = True
        msp.add_line((0, 0), (30, 30))
        msp.add_lwpolyline([(0, 5), (1, 6)])  # open

    square = shapely.box(0, 0, 2, 2)
    out = read_outline(write_dxf(tmp_path / "parts.dxf", [square], extra), flatten_tolerance=1e-3)
    geom = out.geometry
    assert isinstance(geom, MultiPolygon) and len(geom.geoms) == 3
    assert sorted(len(p.interiors) for p in geom.geoms) == [0, 1, 1]
    assert out.details["ignored"] == {"LINE": 1, "open LWPOLYLINE": 1}
    assert "ignored: 1 LINE, 1 open LWPOLYLINE" in out.note
    # the bulge 1 edge is a half circle of radius 1 bulging out of x = 14
    poly = next(p for p in geom.geoms if p.bounds[0] == 10)
    assert poly.bounds == pytest.approx((10, 0, 15, 2), abs=2e-3)
    assert (
        poly.exterior.hausdorff_distance(
            shapely.box(10, 0, 14, 2).union(shapely.Point(14, 1).buffer(1, 256)).exterior
        )
        <= 2e-3
    )


@pytest.mark.parametrize("tol", [0.1, 0.01, 0.001])
def test_circle_within_tolerance(tmp_path, tol):
    def extra(msp):
        msp.add_circle((0, 0), 10)

    geom = read_geometry_file(write_dxf(tmp_path / "c.dxf", [], extra), flatten_tolerance=tol)
    pts = shapely.get_coordinates(geom.exterior)
    mid = 0.5 * (pts[1:] + pts[:-1])
    assert (10 - np.hypot(*mid.T)).max() <= tol * 1.0001


def test_block_references_are_expanded(tmp_path):
    doc = ezdxf.new()
    block = doc.blocks.new("SQUARE")
    block.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    msp = doc.modelspace()
    msp.add_blockref("SQUARE", (5, 0))
    msp.add_blockref("SQUARE", (0, 0), dxfattribs={"xscale": 2, "yscale": 2})
    doc.saveas(tmp_path / "blocks.dxf")
    geom = read_geometry_file(tmp_path / "blocks.dxf")
    assert sorted(p.bounds for p in geom.geoms) == [(0, 0, 2, 2), (5, 0, 6, 1)]


def test_crossing_entities(tmp_path):
    path = write_dxf(tmp_path / "x.dxf", [shapely.box(0, 0, 2, 2), shapely.box(1, 1, 3, 3)])
    with pytest.raises(SelfIntersectionError, match=r"LWPOLYLINE #\w+ and LWPOLYLINE #\w+ cross"):
        read_geometry_file(path)


def test_no_closed_outline(tmp_path):
    def extra(msp):
        msp.add_line((0, 0), (1, 1))

    with pytest.raises(NotPolygonalError, match=r"no closed outline \(1 LINE\)"):
        read_geometry_file(write_dxf(tmp_path / "l.dxf", [], extra))


def test_not_dxf(tmp_path):
    path = tmp_path / "bad.dxf"
    path.write_text("0\nSECTION\n2\nENTITIES\n0\nCIRCLE\n10\nxx\n", encoding="utf-8")
    with pytest.raises((ParseError, NotPolygonalError), match="bad.dxf"):
        read_geometry_file(path)


def test_missing_extra(tmp_path, monkeypatch):
    path = write_dxf(tmp_path / "a.dxf", [shapely.box(0, 0, 1, 1)])
    monkeypatch.setitem(sys.modules, "ezdxf", None)
    with pytest.raises(ParseError, match=r"reading DXF needs the optional extra"):
        read_geometry_file(path)


@pytest.mark.parametrize("kind", ["polyline2d", "polyline3d"])
def test_old_style_polylines(tmp_path, kind):
    """POLYLINE entities (2-D, and 3-D at z = 0) read like LWPOLYLINE."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    square = [(0, 0), (2, 0), (2, 1), (0, 1)]
    if kind == "polyline2d":
        msp.add_polyline2d(square, close=True)
    else:
        msp.add_polyline3d([(x, y, 0.0) for x, y in square], close=True)
    path = tmp_path / f"{kind}.dxf"
    doc.saveas(path)
    out = read_outline(path)
    assert "POLYLINE" in out.note
    assert out.geometry.equals_exact(shapes.rectangle(), 1e-12) or shapely.equals(
        out.geometry, shapes.rectangle()
    )
    res = icropt.optimal_icr(out.geometry, 20, certify=False)
    assert res.value == pytest.approx(4 * np.tan(np.deg2rad(20)) ** 2, rel=VALUE_RTOL)
