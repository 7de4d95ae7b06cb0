"""Tests of icropt.io: reading and validating object outlines."""

from __future__ import annotations

import io
import json
import os
import sys
import time
import warnings

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, MultiPolygon, Point, Polygon

# the tests run from a checkout, whether or not icropt is installed
from icropt import io as icropt_io
from icropt.errors import (
    GeometryError,
    HoleOutsideShellError,
    InputError,
    NonFiniteError,
    NotPolygonalError,
    OverlappingPartsError,
    ParseError,
    SelfIntersectionError,
    TooFewVerticesError,
)
from icropt.io import geometry_to_json, load_geometry, read_geometry_file

# ---------------------------------------------------------------------------
# shapes

RECT = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
RECT_WKT = "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"
SHELL = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]
HOLE = [[1.0, 1.0], [1.0, 2.0], [2.0, 2.0], [2.0, 1.0]]
TWO_PARTS_WKT = "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 0)), ((2 0, 3 0, 3 1, 2 0)))"
GEOJSON_POLYGON = {"type": "Polygon", "coordinates": [[*RECT, RECT[0]]]}
GEOJSON_FEATURE = {
    "type": "Feature",
    "properties": {"name": "rect"},
    "geometry": GEOJSON_POLYGON,
}
GEOJSON_COLLECTION = {"type": "FeatureCollection", "features": [GEOJSON_FEATURE]}
TRIANGLE = [(0, 0), (1, 0), (1, 1)]
BELOW = [(1, 0), (2, 0), (2, -1)]  # touches TRIANGLE at (1, 0)
LAKE = Polygon(shapely.box(0, 0, 10, 10).exterior, [shapely.box(2, 2, 8, 8).exterior])


def coords(ring) -> list[list[float]]:
    """2D coordinates of a shapely ring, closing vertex included."""
    return shapely.get_coordinates(ring).tolist()


def closed(ring: list[list[float]]) -> list[list[float]]:
    return [list(map(float, p)) for p in ring] + [list(map(float, ring[0]))]


def star(n: int, r_in: float = 0.5, r_out: float = 1.0) -> np.ndarray:
    """Return a star with ``n`` vertices alternating between two radii."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = np.where(np.arange(n) % 2 == 0, r_out, r_in)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def assert_rect(geom) -> None:
    assert isinstance(geom, Polygon)
    assert coords(geom.exterior) == closed(RECT)
    assert not shapely.has_z(geom)


# ---------------------------------------------------------------------------
# accepted input forms


def test_shapely_polygon_and_multipolygon():
    assert_rect(load_geometry(Polygon(RECT)))
    mp = shapely.from_wkt(TWO_PARTS_WKT)
    out = load_geometry(mp)
    assert isinstance(out, MultiPolygon)
    assert out.equals_exact(mp, tolerance=0)


@pytest.mark.parametrize(
    "text",
    [
        RECT_WKT,
        "  \n\t" + RECT_WKT + "\r\n",
        "\ufeff" + RECT_WKT,
        "\ufeff\n  " + RECT_WKT.lower() + "\n",
        "POLYGON Z ((0 0 5, 2 0 5, 2 1 5, 0 1 5, 0 0 5))",
    ],
)
def test_wkt_polygon(text):
    assert_rect(load_geometry(text))


def test_wkt_multipolygon():
    out = load_geometry(TWO_PARTS_WKT)
    assert isinstance(out, MultiPolygon)
    assert len(out.geoms) == 2
    assert out.area == pytest.approx(1.0)


def test_bytes_input():
    assert_rect(load_geometry(RECT_WKT.encode()))


@pytest.mark.parametrize("obj", [GEOJSON_POLYGON, GEOJSON_FEATURE, GEOJSON_COLLECTION])
@pytest.mark.parametrize("as_text", [False, True])
def test_geojson(obj, as_text):
    assert_rect(load_geometry(json.dumps(obj, indent=2) if as_text else obj))


def test_geojson_multipolygon_with_hole():
    obj = {
        "type": "MultiPolygon",
        "coordinates": [
            [closed(SHELL), closed(HOLE)],
            [closed([[5, 0], [6, 0], [6, 1]])],
        ],
    }
    out = load_geometry(json.dumps(obj))
    assert isinstance(out, MultiPolygon)
    assert [len(p.interiors) for p in out.geoms] == [1, 0]
    assert coords(out.geoms[0].interiors[0]) == closed(HOLE)


def test_geojson_3d_coordinates():
    obj = {"type": "Polygon", "coordinates": [[[*p, 7.0] for p in closed(RECT)]]}
    assert_rect(load_geometry(obj))


@pytest.mark.parametrize("as_text", [False, True])
def test_json_form_without_holes(as_text):
    obj = {"exterior": RECT}
    assert_rect(load_geometry(json.dumps(obj) if as_text else obj))


@pytest.mark.parametrize("as_text", [False, True])
def test_json_form_with_holes(as_text):
    obj = {"exterior": SHELL, "holes": [HOLE]}
    out = load_geometry(json.dumps(obj) if as_text else obj)
    assert isinstance(out, Polygon)
    assert coords(out.exterior) == closed(SHELL)
    assert [coords(h) for h in out.interiors] == [closed(HOLE)]


def test_json_form_null_holes_and_numpy_rings():
    assert_rect(load_geometry({"exterior": RECT, "holes": None}))
    out = load_geometry({"exterior": np.array(SHELL), "holes": [np.array(HOLE)]})
    assert len(out.interiors) == 1


@pytest.mark.parametrize(
    "obj",
    [
        np.array(RECT),
        np.array(RECT, dtype=np.int64),
        np.array(RECT, dtype=np.float32),
        RECT,
        [tuple(p) for p in RECT],
        tuple(tuple(p) for p in RECT),
        closed(RECT),
        json.dumps(RECT),
        np.column_stack([np.array(RECT), np.full(4, 3.0)]),
        [[*p, 3.0] for p in RECT],
    ],
    ids=[
        "array",
        "int",
        "float32",
        "lists",
        "tuples",
        "tuple",
        "closed",
        "json",
        "3d",
        "3d-list",
    ],
)
def test_vertex_arrays(obj):
    assert_rect(load_geometry(obj))


def test_geo_interface_object():
    class Thing:
        __geo_interface__ = GEOJSON_POLYGON

    assert_rect(load_geometry(Thing()))


def test_collinear_and_repeated_vertices_are_kept():
    ring = [[0, 0], [1, 0], [1, 0], [2, 0], [2, 1], [2, 1], [0, 1], [0, 0], [0, 0]]
    out = load_geometry(ring)
    assert coords(out.exterior) == [list(map(float, p)) for p in ring]


def test_orientation_and_start_are_kept():
    cw = [[2, 1], [2, 0], [0, 0], [0, 1]]  # clockwise, starting at (2, 1)
    out = load_geometry(cw)
    assert coords(out.exterior) == closed(cw)
    assert not out.exterior.is_ccw


def test_island_in_a_lake_is_accepted():
    out = load_geometry(MultiPolygon([LAKE, shapely.box(3, 3, 7, 7)]))
    assert out.area == pytest.approx(100 - 36 + 16)


def test_many_parts_and_holes():
    grid = [(3 * i, 3 * j) for i in range(30) for j in range(30)]
    parts = [shapely.box(x, y, x + 1, y + 1) for x, y in grid]
    assert len(load_geometry(MultiPolygon(parts)).geoms) == 900
    holes = [shapely.box(x + 1, y + 1, x + 2, y + 2).exterior for x, y in grid]
    out = load_geometry(Polygon(shapely.box(0, 0, 91, 91).exterior, holes))
    assert len(out.interiors) == 900


def test_20000_vertex_star_validates_quickly():
    pts = star(20_000)
    start = time.perf_counter()
    out = load_geometry(pts)
    elapsed = time.perf_counter() - start
    assert isinstance(out, Polygon)
    assert len(out.exterior.coords) == 20_001
    assert elapsed < 1.0
    # the same star through JSON text
    assert load_geometry(json.dumps({"exterior": pts.tolist()})).equals_exact(out, 0)


def test_star_with_a_hole_and_a_non_star_ring():
    out = load_geometry({"exterior": star(2_000), "holes": [0.1 * np.array(HOLE)]})
    assert len(out.interiors) == 1
    # a comb is not star-shaped: checked by shapely
    tooth = ((0, 1), (0, 5), (1, 5), (1, 1))
    teeth = [(2 * i + dx, y) for i in range(200) for dx, y in tooth]
    comb = [(0, 0), (400, 0), *teeth[::-1]]
    assert len(load_geometry(comb).exterior.coords) == len(comb) + 1


def test_pentagram_is_not_simple():
    t = np.arange(5) * 4 * np.pi / 5  # winds twice around its centre
    with pytest.raises(SelfIntersectionError, match=r"ring 0 self-intersects near \("):
        load_geometry(np.column_stack([np.cos(t), np.sin(t)]))


# ---------------------------------------------------------------------------
# round trip


def test_round_trip_polygon_with_hole():
    poly = load_geometry({"exterior": SHELL, "holes": [HOLE]})
    obj = geometry_to_json(poly)
    assert set(obj) == {"exterior", "holes"}
    again = load_geometry(json.loads(json.dumps(obj)))
    assert again.equals_exact(poly, tolerance=0)


def test_round_trip_multipolygon():
    mp = load_geometry(TWO_PARTS_WKT)
    obj = geometry_to_json(mp)
    assert obj["type"] == "MultiPolygon"
    assert load_geometry(json.dumps(obj)).equals_exact(mp, tolerance=0)


def test_round_trip_random_stars():
    rng = np.random.default_rng(0)
    for _ in range(20):
        n = int(rng.integers(3, 60))
        t = np.sort(rng.uniform(0, 2 * np.pi, n))
        r = rng.uniform(0.5, 1.0, n)
        pts = np.column_stack([r * np.cos(t), r * np.sin(t)]) * rng.uniform(1e-3, 1e3)
        poly = load_geometry(pts)
        assert load_geometry(geometry_to_json(poly)).equals_exact(poly, tolerance=0)


def test_round_trip_drops_z():
    obj = geometry_to_json(
        shapely.from_wkt("POLYGON Z ((0 0 1, 2 0 1, 2 1 1, 0 1 1, 0 0 1))"),
    )
    assert obj == {"exterior": closed(RECT), "holes": []}


def test_geometry_to_json_rejects_other_things():
    with pytest.raises(NotPolygonalError, match="Point"):
        geometry_to_json(Point(0, 0))
    with pytest.raises(NotPolygonalError, match="empty"):
        geometry_to_json(Polygon())
    with pytest.raises(ParseError, match="list"):
        geometry_to_json(RECT)


# ---------------------------------------------------------------------------
# rejected input: ParseError


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        ("", "empty input"),
        ("   \n\t ", "empty input"),
        ("\ufeff  ", "empty input"),
        ("hello", "not valid WKT: .*HELLO"),
        ("POLYGON ((0 0, 1 0", "not valid WKT"),
        ("POLYGON ((0 0, 1 0, 1 1, 0 0)) trailing", "not valid WKT"),
        (
            '{"exterior": [[0, 0], [1, 0], [1, 1]]',
            r"not valid JSON: .* line 1 column \d+",
        ),
        (
            '{\n  "exterior": [\n    [0, 0],,\n  ]\n}',
            "not valid JSON: .* line 3 column 12",
        ),
        ("[[0, 0], [1, 0], [1, 1]", "not valid JSON"),
        ('{"exterio": [[0, 0], [1, 0], [1, 1]]}', "neither 'exterior'.*'exterio'"),
        ({}, "neither 'exterior'"),
        ({"exterior": RECT, "hole": [HOLE]}, "unexpected key 'hole'"),
        ({"exterior": RECT, "holes": 5}, "'holes' must be a list"),
        ({"exterior": 5}, r"ring 0 \(polygon 0 exterior\): expected a list"),
        (
            {"exterior": [[0, 0], [1, 0], [1]]},
            r"ring 0 \(polygon 0 exterior\) vertex 2: .*pair",
        ),
        ({"exterior": [[0, 0], [1, 0], 7]}, "vertex 2: expected a pair of numbers"),
        ({"exterior": [[0, 0], [1, 0], [1, 2, 3, 4]]}, "vertex 2: expected a pair"),
        (
            '{"exterior": [[0, 0], ["1", 0], [1, 1]]}',
            "vertex 1: expected a number, got a string",
        ),
        (
            {"exterior": [[0, 0], [1, None], [1, 1]]},
            "vertex 1: expected a number, got NoneType",
        ),
        (
            {"exterior": [[0, 0], [True, 0], [1, 1]]},
            "vertex 1: expected a number, got bool",
        ),
        (
            {"exterior": SHELL, "holes": [[[1, 1], [2, "x"], [2, 2]]]},
            r"ring 1 \(polygon 0 hole 0\) vertex 1: expected a number",
        ),
        ({"type": "FeatureCollection", "features": []}, "exactly one feature, got 0"),
        (
            {
                "type": "FeatureCollection",
                "features": [GEOJSON_FEATURE, GEOJSON_FEATURE],
            },
            "exactly one feature, got 2",
        ),
        ({"type": "FeatureCollection"}, "no 'features'"),
        ({"type": "FeatureCollection", "features": [GEOJSON_POLYGON]}, "not a Feature"),
        ({"type": "Feature", "properties": {}}, "no 'geometry'"),
        ({"type": "Blob", "coordinates": []}, "unknown GeoJSON geometry type 'Blob'"),
        ({"type": "Polygon"}, "no 'coordinates'"),
        ({"type": "Polygon", "coordinates": 3}, "expected a list of rings"),
        ({"type": "MultiPolygon", "coordinates": "x"}, "must be a list of polygons"),
        (
            '{"type": "Polygon", "coordinates": [[[0, 0], [1, "a"], [1, 1]]]}',
            "vertex 1",
        ),
        (5, "cannot read a polygon from int 5"),
        (2.5, "from float"),
        (None, "from NoneType"),
        ({1, 2}, "from set"),
        ([[0, 0], [1, 0], [1]], "vertex 2: expected a pair"),
        ([[0, 0], [1, 0, 0], [1, 1]], "vertex 1 has 3 coordinates but vertex 0 has 2"),
        (
            np.array([[0, 0], [1, 0, 0], [1]], dtype=object),
            "vertex 1 has 3 coordinates",
        ),
        (
            np.zeros((5, 4)),
            r"\(N, 2\) array of vertices, got an array of shape \(5, 4\)",
        ),
        (np.zeros(5), r"shape \(5,\)"),
        (np.zeros((2, 3, 2)), r"shape \(2, 3, 2\)"),
        (np.array([["a", "b"], ["c", "d"], ["e", "f"]]), "dtype <U1"),
        (np.ones((3, 2), dtype=bool), "dtype bool"),
        ([[[0, 0], [1, 0], [1, 1]]], "vertex 0: expected a number, got list"),
        (b"\xff\xfe", "not UTF-8"),
    ],
)
def test_parse_errors(obj, match):
    with pytest.raises(ParseError, match=match):
        load_geometry(obj)


def test_parse_error_is_an_input_error():
    with pytest.raises(InputError):
        load_geometry("nonsense")
    with pytest.raises(ValueError, match="from int"):
        load_geometry(42)


def test_messages_are_one_line():
    for obj in ["POLYGON ((0 0,\n 1 0", '{\n"a":\n', "POINT (1 2)", np.zeros((5, 4))]:
        with pytest.raises(InputError) as info:
            load_geometry(obj)
        assert "\n" not in str(info.value)


# ---------------------------------------------------------------------------
# rejected input: not polygonal


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        ("POINT (1 2)", "got a Point"),
        ("LINESTRING (0 0, 1 1)", "got a LineString"),
        (
            "GEOMETRYCOLLECTION (POLYGON ((0 0, 1 0, 1 1, 0 0)))",
            "got a GeometryCollection",
        ),
        ("POLYGON EMPTY", "empty Polygon"),
        ("MULTIPOLYGON EMPTY", "empty MultiPolygon"),
        (
            "MULTIPOLYGON (EMPTY, ((0 0, 1 0, 1 1, 0 0)))",
            "polygon 0 of the MultiPolygon is empty",
        ),
        (Point(1, 2), "got a Point"),
        (LineString([(0, 0), (1, 1)]), "got a LineString"),
        (shapely.LinearRing(RECT), "got a LinearRing"),
        (Polygon(), "empty Polygon"),
        ({"type": "Point", "coordinates": [1, 2]}, "got a GeoJSON Point"),
        (
            '{"type": "LineString", "coordinates": [[0, 0], [1, 1]]}',
            "GeoJSON LineString",
        ),
        (
            {"type": "GeometryCollection", "geometries": []},
            "GeoJSON GeometryCollection",
        ),
        ({"type": "Feature", "geometry": None}, "null"),
        ({"type": "Polygon", "coordinates": []}, "empty Polygon"),
        ({"type": "MultiPolygon", "coordinates": []}, "empty MultiPolygon"),
        (
            {"type": "MultiPolygon", "coordinates": [[closed(RECT)], []]},
            "polygon 1 .* is empty",
        ),
    ],
)
def test_not_polygonal(obj, match):
    with pytest.raises(NotPolygonalError, match=match):
        load_geometry(obj)


# ---------------------------------------------------------------------------
# rejected input: non-finite coordinates


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        (np.array([[0, 0], [1, 0], [np.nan, 1]]), r"vertex 2 .* \(nan, 1\)"),
        ([[0, 0], [1, 0], [1, float("inf")]], r"vertex 2 .* \(1, inf\)"),
        ([[0, 0], [-np.inf, 0], [1, 1]], r"vertex 1 .* \(-inf, 0\)"),
        (
            '{"exterior": [[0, 0], [1, 0], [NaN, 1]]}',
            r"ring 0 \(polygon 0 exterior\) vertex 2",
        ),
        ('{"exterior": [[0, 0], [1, 0], [1e999, 1]]}', "inf"),
        ("POLYGON ((0 0, 1 0, NaN 1, 0 0))", r"ring 0 .*vertex 2 .*nan"),
        (
            {"exterior": SHELL, "holes": [[[1, 1], [2, 1], [2, np.nan]]]},
            r"ring 1 \(polygon 0 hole 0\) vertex 2 has a non-finite coordinate \(2, nan\)",
        ),
        (
            "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 0)), ((5 5, 6 5, Inf 6, 5 5)))",
            r"ring 1 \(polygon 1 exterior\) vertex 2",
        ),
        ([[0, 0], [1, 0], [10**400, 1]], "vertex 2 has a coordinate too large"),
    ],
)
def test_non_finite(obj, match):
    with pytest.raises(NonFiniteError, match=match):
        load_geometry(obj)


def test_non_finite_shapely_polygon():
    with np.errstate(invalid="ignore"):  # shapely warns when it builds it
        poly = Polygon([(0, 0), (1, 0), (1, np.nan)])
    with pytest.raises(NonFiniteError, match=r"vertex 2 .*\(1, nan\)"):
        load_geometry(poly)


@pytest.mark.parametrize(
    "obj",
    [
        "POLYGON ((0 0, 1 0, NaN 1, 0 0))",
        np.array([[0, 0], [1, 0], [np.nan, 1]]),
        '{"exterior": [[0, 0], [1, 0], [NaN, 1]]}',
    ],
)
def test_non_finite_emits_no_warning(obj):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(NonFiniteError):
            load_geometry(obj)


def test_huge_but_finite_coordinates():
    with pytest.raises(GeometryError, match="too large"):
        load_geometry([[-1e308, 0], [1e308, 0], [0, 1e308]])


# ---------------------------------------------------------------------------
# rejected input: too few vertices / no area


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        (
            [[0, 0], [1, 0]],
            r"ring 0 \(polygon 0 exterior\) has fewer than three distinct",
        ),
        ([[0, 0], [1, 0], [0, 0]], r"fewer than three distinct vertices \(2 found\)"),
        ([[0, 0], [1, 0], [1, 0], [1, 0], [0, 0]], "fewer than three distinct"),
        ([[1, 1], [1, 1], [1, 1]], "fewer than three distinct"),
        ([], "fewer than three distinct vertices"),
        ("POLYGON ((0 0, 1 0, 0 0))", "fewer than three distinct"),
        ([[0, 0], [1, 1], [2, 2]], r"ring 0 \(polygon 0 exterior\) has zero area"),
        ([[0, 0], [0.1, 0.3], [0.2, 0.6], [0.3, 0.9]], "zero area"),
        ([[0, 0], [2, 0], [1, 0], [3, 0]], "zero area"),
        (
            {"exterior": SHELL, "holes": [[[1, 1], [2, 2], [3, 3]]]},
            r"ring 1 \(polygon 0 hole 0\) has zero area",
        ),
        (
            "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 0)), ((5 5, 6 6, 5 5)))",
            r"ring 1 \(polygon 1 exterior\) has fewer",
        ),
    ],
)
def test_too_few_vertices(obj, match):
    with pytest.raises(TooFewVerticesError, match=match):
        load_geometry(obj)


# ---------------------------------------------------------------------------
# rejected input: self-intersection


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        # bow tie: edges (3, 0)-(0, 1) and (3, 1)-(0, 0) cross at (1.5, 0.5)
        (
            [[0, 0], [3, 0], [0, 1], [3, 1]],
            r"^ring 0 self-intersects near \(1\.5, 0\.5\)",
        ),
        (
            "POLYGON ((0 0, 3 0, 0 1, 3 1, 0 0))",
            r"ring 0 self-intersects near \(1\.5, 0\.5\)",
        ),
        # a vertex touching another edge
        (
            [[0, 0], [4, 0], [4, 4], [2, 0], [0, 4]],
            r"ring 0 self-intersects near \(2, 0\)",
        ),
        # a ring passing twice through one point
        ([[0, 0], [4, 0], [2, 2], [4, 4], [0, 4], [2, 2]], r"near \(2, 2\)"),
        # a spike retracing an edge
        ([[0, 0], [2, 0], [2, 2], [3, 2], [2, 2], [0, 2]], r"near \(2, 2\)"),
        (
            {"exterior": SHELL, "holes": [[[1, 1], [3, 1], [1, 3], [3, 3]]]},
            r"ring 1 self-intersects near \(2, 2\) \(polygon 0 hole 0\)",
        ),
        (
            {
                "exterior": SHELL,
                "holes": [
                    [[1, 1], [2, 1], [2, 2], [1, 2]],
                    [[1.5, 1.5], [3, 1.5], [3, 3]],
                ],
            },
            r"rings 1 and 2 \(polygon 0 holes 0 and 1\) cross near \(",
        ),
        (
            {
                "exterior": SHELL,
                "holes": [[[1, 1], [2, 1], [2, 2], [1, 2]], [[2, 2], [3, 2], [3, 3]]],
            },
            r"rings 1 and 2 \(polygon 0 holes 0 and 1\) touch near \(2, 2\)",
        ),
        (
            {
                "exterior": SHELL,
                "holes": [[[0.5, 0.5], [3, 0.5], [3, 3], [0.5, 3]], HOLE],
            },
            r"ring 2 \(polygon 0 hole 1\) lies inside ring 1 \(polygon 0 hole 0\)",
        ),
        (
            {
                "exterior": SHELL,
                "holes": [HOLE, [[0.5, 0.5], [3, 0.5], [3, 3], [0.5, 3]]],
            },
            r"ring 1 \(polygon 0 hole 0\) lies inside ring 2 \(polygon 0 hole 1\)",
        ),
    ],
)
def test_self_intersection(obj, match):
    with pytest.raises(SelfIntersectionError, match=match):
        load_geometry(obj)


def test_self_intersection_in_second_polygon():
    wkt = "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 0)), ((5 5, 8 5, 5 6, 8 6, 5 5)))"
    with pytest.raises(
        SelfIntersectionError,
        match=r"ring 1 self-intersects near \(6\.5, 5\.5\)",
    ):
        load_geometry(wkt)


def test_big_star_with_a_crossing():
    pts = star(20_000)
    pts[[100, 102]] = pts[[102, 100]]
    with pytest.raises(
        SelfIntersectionError,
        match=r"ring 0 self-intersects near \(0\.\d+, ",
    ):
        load_geometry(pts)


# ---------------------------------------------------------------------------
# rejected input: holes and shells


@pytest.mark.parametrize(
    ("holes", "match"),
    [
        (
            [[[5, 5], [6, 5], [6, 6]]],
            r"^ring 1 \(polygon 0 hole 0\) lies outside its shell$",
        ),
        (
            [HOLE, [[5, 5], [6, 5], [6, 6]]],
            r"ring 2 \(polygon 0 hole 1\) lies outside its shell",
        ),
        ([[[-1, -1], [5, -1], [5, 5], [-1, 5]]], "ring 1 .* lies outside its shell"),
        (
            [[[3, 1], [5, 1], [5, 2], [3, 2]]],
            r"ring 1 \(polygon 0 hole 0\) crosses its shell near \(",
        ),
        (
            [[[0, 0], [1, 2], [2, 1]]],
            r"ring 1 \(polygon 0 hole 0\) touches its shell near \(0, 0\)",
        ),
        ([[[1, 0], [2, 1], [1, 2]]], r"touches its shell near \(1, 0\)"),
        ([[[0, 1], [1, 1], [1, 2], [0, 2]]], "touches its shell"),
        (
            [[[4, 0], [5, 0], [5, 1], [4, 1]]],
            r"ring 1 \(polygon 0 hole 0\) lies outside its shell, touching it near \(4, 0\)",
        ),
    ],
)
def test_hole_outside_shell(holes, match):
    with pytest.raises(HoleOutsideShellError, match=match):
        load_geometry({"exterior": SHELL, "holes": holes})


def test_hole_outside_shell_in_second_polygon():
    wkt = (
        "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 0)),"
        " ((5 5, 9 5, 9 9, 5 9, 5 5), (6 6, 7 6, 7 7, 6 6), (20 20, 21 20, 21 21, 20 20)))"
    )
    with pytest.raises(
        HoleOutsideShellError,
        match=r"ring 3 \(polygon 1 hole 1\) lies outside",
    ):
        load_geometry(wkt)


# ---------------------------------------------------------------------------
# rejected input: parts of a multipolygon


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        (
            "MULTIPOLYGON (((0 0, 2 0, 2 2, 0 2, 0 0)), ((1 1, 3 1, 3 3, 1 3, 1 1)))",
            r"^polygons 0 and 1 overlap near \(1\.5, 1\.5\)$",
        ),
        (
            "MULTIPOLYGON (((0 0, 4 0, 4 4, 0 4, 0 0)), ((1 1, 2 1, 2 2, 1 2, 1 1)))",
            "polygons 0 and 1 overlap near",
        ),
        (
            "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 1, 0 0)), ((1 0, 2 0, 2 1, 1 1, 1 0)))",
            r"polygons 0 and 1 touch near \(1, [01]\)",
        ),
        (
            "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 1, 0 0)), ((1 1, 2 1, 2 2, 1 2, 1 1)))",
            r"polygons 0 and 1 touch near \(1, 1\)",
        ),
        (
            MultiPolygon([Polygon(TRIANGLE), shapely.box(5, 5, 6, 6), Polygon(BELOW)]),
            r"polygons 0 and 2 touch near \(1, 0\)",
        ),
        (
            MultiPolygon([LAKE, shapely.box(2, 2, 4, 4)]),
            r"polygons 0 and 1 touch near \(",
        ),
    ],
)
def test_overlapping_parts(obj, match):
    with pytest.raises(OverlappingPartsError, match=match):
        load_geometry(obj)


def test_overlapping_parts_geojson_dict():
    obj = {
        "type": "MultiPolygon",
        "coordinates": [[closed(SHELL)], [closed([[3, 3], [5, 3], [5, 5], [3, 5]])]],
    }
    with pytest.raises(
        OverlappingPartsError,
        match=r"polygons 0 and 1 overlap near \(3\.5, ",
    ):
        load_geometry(obj)


def test_many_parts_one_overlap():
    parts = [shapely.box(3 * i, 0, 3 * i + 1, 1) for i in range(1000)]
    parts.append(shapely.box(3 * 500 + 0.5, 0.5, 3 * 500 + 2, 2))
    with pytest.raises(OverlappingPartsError, match="polygons 500 and 1000 overlap"):
        load_geometry(MultiPolygon(parts))


def test_safety_net(monkeypatch):
    monkeypatch.setattr(icropt_io, "_check_parts", lambda polys: None)
    wkt = "MULTIPOLYGON (((0 0, 2 0, 2 2, 0 2, 0 0)), ((1 1, 3 1, 3 3, 1 3, 1 1)))"
    with pytest.raises(GeometryError, match="invalid geometry: Self-intersection"):
        load_geometry(wkt)


# ---------------------------------------------------------------------------
# order of the checks: cheap ones first, over the whole object


def test_non_finite_is_reported_before_a_crossing():
    bow_tie = [[0, 0], [3, 0], [0, 1], [3, 1]]
    with pytest.raises(NonFiniteError, match="ring 1"):
        load_geometry({"exterior": bow_tie, "holes": [[[1, np.inf]]]})


def test_too_few_vertices_is_reported_before_a_crossing():
    wkt = "MULTIPOLYGON (((0 0, 3 0, 0 1, 3 1, 0 0)), ((5 5, 6 5, 5 5)))"
    with pytest.raises(TooFewVerticesError, match=r"ring 1 \(polygon 1 exterior\)"):
        load_geometry(wkt)


def test_crossing_ring_is_reported_before_overlapping_parts():
    wkt = "MULTIPOLYGON (((0 0, 2 0, 2 2, 0 2, 0 0)), ((1 1, 4 1, 1 3, 4 3, 1 1)))"
    with pytest.raises(SelfIntersectionError, match="ring 1 self-intersects"):
        load_geometry(wkt)


# ---------------------------------------------------------------------------
# files and standard input


def test_read_files(tmp_path):
    wkt = tmp_path / "rect.wkt"
    wkt.write_text(RECT_WKT + "\n", encoding="utf-8")
    assert_rect(read_geometry_file(wkt))
    assert_rect(read_geometry_file(str(wkt)))
    geojson = tmp_path / "rect.geojson"
    geojson.write_text(json.dumps(GEOJSON_COLLECTION, indent=2), encoding="utf-8")
    assert_rect(read_geometry_file(geojson))
    form = tmp_path / "holed.json"
    form.write_text(json.dumps({"exterior": SHELL, "holes": [HOLE]}), encoding="utf-8")
    assert len(read_geometry_file(form).interiors) == 1


def test_read_file_with_bom_and_crlf(tmp_path):
    path = tmp_path / "rect.wkt"
    path.write_bytes(b"\xef\xbb\xbf" + RECT_WKT.encode() + b"\r\n")
    assert_rect(read_geometry_file(path))


def test_missing_file(tmp_path):
    path = tmp_path / "x.wkt"
    with pytest.raises(ParseError, match=r"cannot read '.*x\.wkt': no such file"):
        read_geometry_file(path)


def test_directory(tmp_path):
    with pytest.raises(ParseError, match=r"cannot read '.*': it is a directory"):
        read_geometry_file(tmp_path)


@pytest.mark.skipif(
    not hasattr(os, "geteuid") or os.geteuid() == 0,
    reason="needs a user without root rights",
)
def test_unreadable_file(tmp_path):
    path = tmp_path / "secret.wkt"
    path.write_text(RECT_WKT, encoding="utf-8")
    path.chmod(0)
    try:
        with pytest.raises(
            ParseError,
            match=r"cannot read '.*secret\.wkt': permission denied",
        ):
            read_geometry_file(path)
    finally:
        path.chmod(0o600)


def test_unreadable_file_simulated(tmp_path, monkeypatch):
    path = tmp_path / "secret.wkt"
    path.write_text(RECT_WKT, encoding="utf-8")

    def refuse(*args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(icropt_io, "open", refuse, raising=False)
    with pytest.raises(
        ParseError,
        match=r"cannot read '.*secret\.wkt': permission denied",
    ):
        read_geometry_file(path)


def test_not_utf8_file(tmp_path):
    path = tmp_path / "latin1.wkt"
    path.write_bytes("POLYGON ((0 0, 1 0, 1 1, 0 0)) # caf\u00e9".encode("latin-1"))
    with pytest.raises(
        ParseError,
        match=r"cannot read '.*latin1\.wkt': not UTF-8 .*0xe9",
    ):
        read_geometry_file(path)


@pytest.mark.parametrize("content", [b"", b"   \n\t\r\n", b"\xef\xbb\xbf\n"])
def test_empty_file(tmp_path, content):
    path = tmp_path / "x.wkt"
    path.write_bytes(content)
    with pytest.raises(ParseError, match=r"'.*x\.wkt' is empty"):
        read_geometry_file(path)


def test_file_content_errors_keep_their_class_and_name_the_file(tmp_path):
    path = tmp_path / "point.wkt"
    path.write_text("POINT (1 2)", encoding="utf-8")
    with pytest.raises(NotPolygonalError, match=r"'.*point\.wkt': expected a Polygon"):
        read_geometry_file(path)
    path.write_text('{"exterior": [[0, 0], [1, 0]', encoding="utf-8")
    with pytest.raises(
        ParseError,
        match=r"point\.wkt': not valid JSON: .* line 1 column",
    ):
        read_geometry_file(path)


def test_bad_path_type():
    with pytest.raises(ParseError, match="expected a file path, got int"):
        read_geometry_file(3)


def test_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO("\n" + RECT_WKT + "\n"))
    assert_rect(read_geometry_file("-"))


def test_stdin_json(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(json.dumps(GEOJSON_FEATURE)))
    assert_rect(read_geometry_file("-"))


def test_stdin_bytes(monkeypatch):
    stream = io.TextIOWrapper(io.BytesIO(RECT_WKT.encode()), encoding="utf-8")
    monkeypatch.setattr(sys, "stdin", stream)
    assert_rect(read_geometry_file("-"))


def test_empty_stdin(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(" \n"))
    with pytest.raises(ParseError, match="standard input is empty"):
        read_geometry_file("-")


def test_stdin_not_utf8(monkeypatch):
    stream = io.TextIOWrapper(io.BytesIO(b"POLYGON \xff"), encoding="latin-1")
    monkeypatch.setattr(sys, "stdin", stream)
    with pytest.raises(ParseError, match="cannot read standard input: not UTF-8"):
        read_geometry_file("-")


def test_stdin_content_error(monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO("LINESTRING (0 0, 1 1)"))
    with pytest.raises(NotPolygonalError, match=r"standard input: .*LineString"):
        read_geometry_file("-")


@pytest.mark.parametrize("size", [1e-200, 1e-150, 1e150, 1e200])
def test_sizes_outside_the_supported_range_are_rejected(size):
    wkt = f"POLYGON ((0 0, {2 * size} 0, {2 * size} {size}, 0 {size}, 0 0))"
    with pytest.raises(GeometryError, match="outside the supported range"):
        load_geometry(wkt)


@pytest.mark.parametrize("size", [1e-90, 1e90])
def test_sizes_inside_the_supported_range_are_accepted(size):
    wkt = f"POLYGON ((0 0, {2 * size} 0, {2 * size} {size}, 0 {size}, 0 0))"
    assert load_geometry(wkt).area == pytest.approx(2 * size * size)
