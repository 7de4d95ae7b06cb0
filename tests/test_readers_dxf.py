"""Tests of icropt.readers.dxf: DXF drawings to outlines (files written by the tests with ezdxf)."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon
from support_readers import FORMAT_VALUE_RTOL, VERTEX_ATOL, write_dxf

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

ezdxf = pytest.importorskip("ezdxf")

LETTER_A = Path(__file__).resolve().parents[1] / "examples" / "letter-a.wkt"


def test_letter_a_gives_the_value_of_the_wkt(tmp_path):
    a = shapes.letter_a()
    out = read_outline(write_dxf(tmp_path / "a.dxf", [a]))
    assert out.format == "dxf"
    assert out.note.startswith("dxf: 2 outlines (2 LWPOLYLINE); ")
    assert out.geometry.equals_exact(a, 0)
    wkt = icropt.optimal_icr(LETTER_A.read_text(encoding="utf-8"), 20)
    res = icropt.optimal_icr(out.geometry, 20)
    assert res.value == pytest.approx(wkt.value, rel=FORMAT_VALUE_RTOL)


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
    assert res.value == pytest.approx(4 * np.tan(np.deg2rad(20)) ** 2, rel=FORMAT_VALUE_RTOL)


# ---------------------------------------------------------------- exact arcs and block maps

SQUARE = [(0, 0), (2, 0), (2, 1), (0, 1)]


def save(doc, path: Path) -> Path:
    doc.saveas(path)
    return path


def test_bulge_arcs_and_circles_have_every_vertex_on_the_curve(tmp_path):
    def extra(msp):
        msp.add_lwpolyline(
            [(10, 0), (14, 0, 0, 0, 1), (14, 2), (10, 2)], format="xyseb", close=True
        )
        msp.add_circle((0, 0), 3)

    geom = read_geometry_file(write_dxf(tmp_path / "b.dxf", [], extra), flatten_tolerance=1e-3)
    slot = next(p for p in geom.geoms if p.bounds[0] == 10)
    pts = shapely.get_coordinates(slot.exterior)
    on_arc = pts[pts[:, 0] > 14]
    assert len(on_arc) > 10
    assert np.abs(np.hypot(on_arc[:, 0] - 14, on_arc[:, 1] - 1) - 1).max() <= VERTEX_ATOL
    circle = next(p for p in geom.geoms if p.bounds[0] < 0)
    pts = shapely.get_coordinates(circle.exterior)
    assert np.abs(np.hypot(*pts.T) - 3).max() <= VERTEX_ATOL


def affine(rotation_deg: float, sx: float, sy: float, tx: float, ty: float) -> np.ndarray:
    a = np.deg2rad(rotation_deg)
    r = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return np.column_stack([r @ np.diag([sx, sy]), [tx, ty]])


@pytest.mark.parametrize(
    ("attribs", "m"),
    [
        ({"rotation": 30}, affine(30, 1, 1, 5, 2)),
        ({"xscale": 2, "yscale": 0.5}, affine(0, 2, 0.5, 5, 2)),
        ({"xscale": -1}, affine(0, -1, 1, 5, 2)),  # a mirror
        ({"xscale": 1.5, "yscale": -3, "rotation": -70}, affine(-70, 1.5, -3, 5, 2)),
    ],
)
def test_a_block_reference_equals_its_outline_drawn_in_place(tmp_path, attribs, m):
    doc = ezdxf.new()
    block = doc.blocks.new("PART", base_point=(1, 1))
    block.add_lwpolyline(SQUARE, close=True)
    doc.modelspace().add_blockref("PART", (5, 2), dxfattribs=attribs)
    got = read_geometry_file(save(doc, tmp_path / "ref.dxf"))
    local = np.array(SQUARE, dtype=float) - (1, 1)  # the block's base point goes to (5, 2)
    expected = shapely.Polygon(local @ m[:, :2].T + m[:, 2])
    assert got.equals_exact(expected, VERTEX_ATOL)


def test_a_circle_in_a_stretched_block_is_the_mapped_ellipse(tmp_path):
    doc = ezdxf.new()
    doc.blocks.new("HOLE").add_circle((0, 0), 2)
    doc.modelspace().add_blockref("HOLE", (10, 0), dxfattribs={"xscale": 3, "rotation": 45})
    tol = 1e-3
    geom = read_geometry_file(save(doc, tmp_path / "e.dxf"), flatten_tolerance=tol)
    m = affine(45, 3, 1, 10, 0)
    pts = shapely.get_coordinates(geom.exterior)
    local = (pts - m[:, 2]) @ np.linalg.inv(m[:, :2]).T
    assert np.abs(np.hypot(*local.T) - 2).max() <= VERTEX_ATOL  # every vertex on the ellipse
    assert geom.area == pytest.approx(np.pi * 2 * 6, rel=1e-3)


def test_an_entity_with_a_downward_extrusion_is_mirrored(tmp_path):
    """AutoCAD writes mirrored entities with extrusion (0, 0, -1): object x is world -x."""
    doc = ezdxf.new()
    doc.modelspace().add_lwpolyline(
        [(1, 0), (3, 0), (3, 1), (1, 1)], close=True, dxfattribs={"extrusion": (0, 0, -1)}
    )
    geom = read_geometry_file(save(doc, tmp_path / "m.dxf"))
    assert geom.bounds == pytest.approx((-3, 0, -1, 1))


def test_a_minsert_gives_every_copy(tmp_path):
    doc = ezdxf.new()
    doc.blocks.new("SQ").add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    ref = doc.modelspace().add_blockref("SQ", (0, 0))
    ref.grid(size=(2, 3), spacing=(2, 3))  # 2 rows, 3 columns
    geom = read_geometry_file(save(doc, tmp_path / "grid.dxf"))
    assert len(geom.geoms) == 6 and geom.area == 6.0


@pytest.mark.parametrize(
    ("code", "unit", "shown"),
    [(4, "mm", "mm"), (1, "in", "in"), (0, "drawing unit", "drawing units ($INSUNITS not set)")],
)
def test_the_unit_is_named(tmp_path, code, unit, shown):
    doc = ezdxf.new()
    doc.header["$INSUNITS"] = code
    doc.modelspace().add_lwpolyline(SQUARE, close=True)
    out = read_outline(save(doc, tmp_path / "u.dxf"))
    assert out.details["unit"] == unit
    assert f"; coordinates in {shown}; " in out.note


# ---------------------------------------------------------------- bad values, named


def patch_insert(path: Path, tags: str) -> Path:
    """Add group codes to the file's first INSERT, after its insertion point."""
    text = path.read_text(encoding="utf-8")
    pattern = r"(AcDbBlockReference\n  2\n[^\n]+\n 10\n[^\n]*\n 20\n[^\n]*\n 30\n[^\n]*\n)"
    patched, n = re.subn(pattern, lambda m: m.group(1) + tags, text, count=1)
    assert n == 1
    path.write_text(patched, encoding="utf-8")
    return path


def square_block(tmp_path: Path, attribs=None, name="r.dxf") -> Path:
    doc = ezdxf.new()
    doc.blocks.new("SQ").add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    doc.modelspace().add_blockref("SQ", (0, 0), dxfattribs=attribs or {})
    return save(doc, tmp_path / name)


@pytest.mark.parametrize(
    ("tags", "match"),
    [
        (" 41\n0.0\n", r"INSERT #\w+ \(block 'SQ'\) has xscale 0: the block would have no area"),
        (" 42\n0\n", r"INSERT #\w+ \(block 'SQ'\) has yscale 0"),
    ],
)
def test_a_zero_scale_is_named(tmp_path, tags, match):
    """Ended in a ZeroDivisionError (41 = 0) or was read at scale 1."""
    path = patch_insert(square_block(tmp_path), tags)
    with pytest.raises(GeometryError, match=match):
        read_geometry_file(path)


def _lwpolyline(bulge):
    def extra(msp):
        msp.add_lwpolyline(
            [(0, 0), (4, 0, 0, 0, bulge), (4, 2), (0, 2)], format="xyseb", close=True
        )

    return extra


@pytest.mark.parametrize(
    ("make", "error", "match"),
    [
        (
            lambda p: square_block(p, {"xscale": float("nan")}),
            NonFiniteError,
            r"\(block 'SQ'\) has xscale nan, not finite",
        ),
        (
            lambda p: square_block(p, {"yscale": 1e300}),
            GeometryError,
            r"has yscale 1e\+300, beyond the largest coordinate",
        ),
        (lambda p: square_block(p, {"rotation": float("inf")}), NonFiniteError, "has rotation inf"),
        (
            lambda p: write_dxf(p / "b.dxf", [], _lwpolyline(float("nan"))),
            NonFiniteError,
            r"LWPOLYLINE #\w+ vertex 1 has bulge nan",
        ),
        (
            lambda p: write_dxf(p / "b.dxf", [], _lwpolyline(1e300)),
            GeometryError,
            r"vertex 1 has bulge 1e\+300: an arc of radius 5e\+299, beyond the largest",
        ),
        (
            lambda p: write_dxf(p / "c.dxf", [], lambda msp: msp.add_circle((0, 0), 1e300)),
            GeometryError,
            r"CIRCLE #\w+ has radius 1e\+300, beyond the largest coordinate icropt supports",
        ),
        (
            lambda p: write_dxf(p / "c.dxf", [], lambda msp: msp.add_circle((float("nan"), 0), 1)),
            NonFiniteError,
            r"CIRCLE #\w+ has centre \(nan, 0, 0\), not finite",
        ),
        (
            lambda p: write_dxf(
                p / "v.dxf",
                [],
                lambda msp: msp.add_lwpolyline([(0, 0), (1e200, 0), (1, 1)], close=True),
            ),
            GeometryError,
            r"LWPOLYLINE #\w+ has vertex 1 at \(1e\+200, 0, 0\), beyond",
        ),
    ],
    ids=[
        "nan xscale",
        "huge yscale",
        "inf rotation",
        "nan bulge",
        "huge bulge",
        "huge radius",
        "nan centre",
        "far vertex",
    ],
)
def test_bad_values_are_named(tmp_path, make, error, match):
    """Each said "no closed outline (1 open LWPOLYLINE)" or the like, or warned of an overflow."""
    with pytest.raises(error, match=match):
        read_geometry_file(make(tmp_path))


# ---------------------------------------------------------------- limits, before expanding


@pytest.fixture
def no_ezdxf_load(monkeypatch):
    """Make ezdxf's loading fail, to show a refusal comes before it."""
    from ezdxf import recover

    def refuse(*args, **kwargs):
        raise AssertionError("ezdxf was asked to load the file")

    monkeypatch.setattr(recover, "read", refuse)


def recursive(tmp_path: Path, mutual: bool) -> Path:
    doc = ezdxf.new()
    a = doc.blocks.new("A")
    a.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    if mutual:
        doc.blocks.new("B").add_blockref("A", (2, 0))
        a.add_blockref("B", (2, 0))
    else:
        a.add_blockref("A", (2, 0))
    doc.modelspace().add_blockref("A", (0, 0))
    return save(doc, tmp_path / "rec.dxf")


@pytest.mark.parametrize(("mutual", "chain"), [(False, "'A' > 'A'"), (True, "'A' > 'B' > 'A'")])
def test_a_block_that_inserts_itself_is_refused(tmp_path, no_ezdxf_load, mutual, chain):
    """Ended in a RecursionError traceback."""
    path = recursive(tmp_path, mutual)
    match = rf"block '(A|B)' inserts itself \({chain}, INSERT #\w+\): the drawing would repeat"
    with pytest.raises(ParseError, match=match.replace("'A' > ", "'(A|B)' > ", 0)):
        read_geometry_file(path)


def test_recursion_is_refused_on_what_ezdxf_loaded_too(tmp_path, monkeypatch):
    """Without the census (a binary DXF, or tags it cannot follow), ezdxf's audit refuses it."""
    from icropt.readers import dxf

    monkeypatch.setattr(dxf, "_Census", lambda data, max_vertices: None)
    for mutual in (False, True):
        with pytest.raises(ParseError, match="block reference cycle"):
            read_geometry_file(recursive(tmp_path, mutual))


def test_the_block_count_names_the_cycle():
    from icropt.readers.dxf import _MODEL, _Block, _expand_counts

    graph = {
        _MODEL: _Block(inserts=[("A", 1, "1F")]),
        "A": _Block(vertices=5, inserts=[("B", 2, "20")]),
        "B": _Block(inserts=[("C", 1, "21")]),
        "C": _Block(inserts=[("B", 3, "22")]),
    }
    with pytest.raises(
        ParseError, match=r"block 'B' inserts itself \('B' > 'C' > 'B', INSERT #22\)"
    ):
        _expand_counts(graph, None)
    del graph["C"].inserts[0]
    counts, _ = _expand_counts(graph, None)
    assert counts == {"C": 0, "B": 0, "A": 5, _MODEL: 5}


def nested(tmp_path: Path, levels: int, fanout: int, what: str = "square") -> Path:
    doc = ezdxf.new()
    b = doc.blocks.new("L0")
    if what == "square":
        b.add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    else:
        b.add_line((0, 0), (1, 1))
    for k in range(1, levels + 1):
        b = doc.blocks.new(f"L{k}")
        for j in range(fanout):
            b.add_blockref(f"L{k - 1}", (j * 2 * fanout ** (k - 1), 0))
    doc.modelspace().add_blockref(f"L{levels}", (0, 0))
    return save(doc, tmp_path / "nested.dxf")


def test_nested_references_are_counted_before_they_are_expanded(tmp_path, no_ezdxf_load):
    """Eight levels of ten references, 10^8 squares in a 26 KB file: ran past 120 s."""
    with pytest.raises(TooLargeError, match=r"at least 5e\+08 vertices once its block references"):
        read_geometry_file(nested(tmp_path, 8, 10))


def test_references_to_blocks_that_draw_nothing_are_not_expanded(tmp_path):
    """10^8 lines through eight levels of references: counted, never expanded."""
    path = nested(tmp_path, 8, 10, what="line")
    doc = ezdxf.readfile(path)
    doc.modelspace().add_lwpolyline([(0, 0), (1, 0), (1, 1), (0, 1)], close=True)
    doc.saveas(path)
    out = read_outline(path)
    assert out.details["ignored"] == {"LINE": 10**8}
    assert out.geometry.area == 1.0


def test_too_deep_references(tmp_path, no_ezdxf_load):
    from icropt.readers.dxf import MAX_INSERT_DEPTH

    with pytest.raises(
        ParseError, match=f"block references nest more than {MAX_INSERT_DEPTH} deep"
    ):
        read_geometry_file(nested(tmp_path, MAX_INSERT_DEPTH + 1, 1))


def test_a_large_model_space_is_refused_on_the_tags(tmp_path, no_ezdxf_load):
    t = np.linspace(0, 2 * np.pi, 20, endpoint=False)
    polys = [shapely.Polygon(np.column_stack([3 * i + np.cos(t), np.sin(t)])) for i in range(30)]
    path = write_dxf(tmp_path / "big.dxf", polys)
    with pytest.raises(
        TooLargeError,
        match=r"at least 5\d\d vertices in its model space, more than icropt reads \(500\)",
    ):
        read_outline(path, max_vertices=500)


def test_too_many_entities(tmp_path, monkeypatch, no_ezdxf_load):
    from icropt.readers import dxf

    monkeypatch.setattr(dxf, "MAX_ENTITIES", 10)

    def extra(msp):
        for i in range(20):
            msp.add_line((0, i), (1, i))

    with pytest.raises(TooLargeError, match="more than 10 entities"):
        read_geometry_file(write_dxf(tmp_path / "lines.dxf", [], extra))


def test_a_tiny_tolerance_is_refused_not_run(tmp_path):
    path = write_dxf(tmp_path / "c.dxf", [], lambda msp: msp.add_circle((0, 0), 40))
    with pytest.raises(ParameterError, match="below what double precision resolves"):
        read_geometry_file(path, flatten_tolerance=1e-300)
    with pytest.raises(ParameterError, match="flatten_tolerance 1e-09: the DXF would have about"):
        read_geometry_file(path, flatten_tolerance=1e-9)
