"""Tests of icropt.readers' text input: WKT, GeoJSON, icropt's JSON form, vertex arrays."""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPolygon, Point, Polygon
from support import RECT_2x1
from support_readers import (
    GEOJSON_COLLECTION,
    GEOJSON_FEATURE,
    GEOJSON_POLYGON,
    HOLE,
    LAKE,
    RECT,
    SHELL,
    TWO_PARTS_WKT,
    assert_rect,
    closed,
    coords,
    star,
)

from icropt.errors import (
    InputError,
    NonFiniteError,
    NotPolygonalError,
    ParseError,
    SelfIntersectionError,
    TooLargeError,
)
from icropt.readers import geometry_to_json, load_geometry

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
        RECT_2x1,
        "  \n\t" + RECT_2x1 + "\r\n",
        "\ufeff" + RECT_2x1,
        "\ufeff\n  " + RECT_2x1.lower() + "\n",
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
    assert_rect(load_geometry(RECT_2x1.encode()))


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
        (b"\xc3\x28", r"not a UTF-8 text file \(byte 0xc3 at offset 0\)"),
        (b"\xff\xfe", "not a UTF-8 text file"),  # a byte-order mark and no text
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
# hardening: each of these failed (or crashed) before the readers subpackage

#: Longest message a reader raises, and longest excerpt of the input it quotes.
MESSAGE_CHARS = 300
EXCERPT_CHARS = 32


def test_nul_character_in_text_is_refused_naming_its_offset():
    # text after a NUL byte used to be ignored (the polygon was solved)
    with pytest.raises(ParseError, match="NUL character at offset 35"):
        load_geometry(RECT_2x1 + "\0junk")
    with pytest.raises(ParseError, match=r"not a text file \(NUL byte at offset 35\)"):
        load_geometry((RECT_2x1 + "\0junk").encode())


@pytest.mark.parametrize(
    ("text", "key"),
    [
        (
            '{"exterior": [[0, 0], [1, 0], [1, 1]], "exterior": [[0, 0], [2, 0], [2, 1]]}',
            "exterior",
        ),
        ('{"type": "Polygon", "type": "Point", "coordinates": [[[0, 0], [1, 0], [1, 1]]]}', "type"),
        (
            '{"type": "Feature", "properties": {"a": 1, "a": 2},'
            ' "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1]]]}}',
            "a",
        ),
    ],
)
def test_duplicate_json_keys_are_refused(text, key):
    # the last value used to win silently
    with pytest.raises(ParseError, match=f"duplicate key '{key}'"):
        load_geometry(text)


@pytest.mark.parametrize(
    "text",
    [
        "GEOMETRYCOLLECTION (" * 30_000 + ")" * 30_000,  # used to crash the process (GEOS)
        "POLYGON " + "(" * 30_000 + "0 0, 1 0, 1 1" + ")" * 30_000,
        "MULTIPOLYGON ((((((((((0 0, 1 0, 1 1))))))))))",
    ],
    ids=["collection", "polygon", "ten-levels"],
)
def test_deeply_nested_wkt_is_refused_before_parsing(text):
    with pytest.raises(ParseError, match="nested deeper than 8 levels"):
        load_geometry(text)


def test_deeply_nested_wkt_never_reaches_the_solver():
    import icropt

    with pytest.raises(ParseError, match="nested deeper"):
        icropt.optimal_icr("GEOMETRYCOLLECTION (" * 30_000 + ")" * 30_000, 20)


@pytest.mark.parametrize(
    "text",
    ["[" * 100_000 + "]" * 100_000, '{"a": ' * 100_000 + "1" + "}" * 100_000],
    ids=["arrays", "objects"],
)
def test_deeply_nested_json_is_refused_before_parsing(text):
    with pytest.raises(ParseError, match="nested deeper than 64 levels"):
        load_geometry(text)


def test_deeply_nested_json_is_refused_even_with_a_high_recursion_limit():
    # with a high limit, json's C parser could exhaust the C stack: it is never reached
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(100_000)
    try:
        with pytest.raises(ParseError, match="nested deeper"):
            load_geometry("[" * 20_000 + "]" * 20_000)
    finally:
        sys.setrecursionlimit(old)


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        ('{"type": ["Polygon"], "coordinates": []}', "'type' must be a string, got a list"),
        ({"type": 5}, "'type' must be a string, got a number"),
        ({"type": None}, "'type' must be a string, got null"),
        (
            {"type": "Feature", "geometry": {"type": {"a": 1}}},
            "'type' must be a string, got an object",
        ),
        ({"type": "Feature", "geometry": [1, 2]}, "geometry must be an object, got a list"),
        ({"type": "FeatureCollection", "features": {"a": 1}}, "'features' is an object"),
        ({"type": "FeatureCollection", "features": [5]}, "expected a GeoJSON Feature object"),
        ({"type": "Feature", "geometry": {"coordinates": []}}, "has no 'type'"),
        ({"type": "Polygon", "coordinates": [5]}, "expected a list of"),
        ({"type": "MultiPolygon", "coordinates": [5]}, "expected a list of rings, got a number"),
        ({"exterior": RECT, "holes": [5]}, r"ring 1 \(polygon 0 hole 0\): expected a list"),
    ],
)
def test_wrong_json_types_are_parse_errors(obj, match):
    # {"type": ["Polygon"]} used to be "internal error: TypeError"
    with pytest.raises(ParseError, match=match):
        load_geometry(obj)


@pytest.mark.parametrize(
    "text",
    [
        '{"exterior": [[0, 0], [' + "1" * 5000 + ", 0], [1, 1]]}",
        '{"exterior": [[0, 0], [-' + "1" * 5000 + ", 0], [1, 1]]}",
        "POLYGON ((0 0, " + "1" * 5000 + " 0, 1 1, 0 0))",
        "POLYGON ((0 0, 1e400 0, 1 1, 0 0))",
    ],
    ids=["json", "json-negative", "wkt", "wkt-exponent"],
)
def test_coordinates_too_large_for_a_float(text):
    # a 5000-digit integer used to be "internal error: ValueError" (int-string limit)
    with pytest.raises(NonFiniteError, match=r"vertex 1 has a coordinate too large for a float"):
        load_geometry(text)


@pytest.mark.parametrize(
    "text",
    [
        "POLYGON ((0 0, 2 0, 2 1, 0 1))",
        "polygon((0 0,2 0,2 1,0 1))",
        "MULTIPOLYGON (((0 0, 2 0, 2 1, 0 1)))",
        '{"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 1], [0, 1]]]}',
        '{"exterior": [[0, 0], [2, 0], [2, 1], [0, 1]]}',
        "[[0, 0], [2, 0], [2, 1], [0, 1]]",
    ],
)
def test_unclosed_rings_are_accepted_in_every_text_form(text):
    # WKT used to be refused ("Points of LinearRing do not form a closed linestring")
    geom = load_geometry(text)
    poly = geom.geoms[0] if isinstance(geom, MultiPolygon) else geom
    assert coords(poly.exterior) == closed(RECT)


def test_unclosed_hole_in_wkt():
    geom = load_geometry("POLYGON ((0 0, 4 0, 4 4, 0 4), (1 1, 1 2, 2 2, 2 1))")
    assert coords(geom.interiors[0]) == closed(HOLE)


@pytest.mark.parametrize(
    "codec", ["utf-16", "utf-16-le", "utf-16-be", "utf-32", "utf-32-le", "utf-32-be"]
)
def test_utf16_and_utf32_text_is_decoded(codec):
    # UTF-16 without a byte-order mark used to be "Unknown type: 'P'"
    data = RECT_2x1.encode(codec)
    assert_rect(load_geometry(data))
    assert_rect(load_geometry(json.dumps(GEOJSON_FEATURE).encode(codec)))


@pytest.mark.parametrize(
    "obj",
    [
        "X" * 5000,
        "POLYGON ((0 0, 1 " + "y" * 5000 + "))",
        "POLYGON ((0 0, 1 0, 1 1)) " + "z" * 5000,
        '{"type": "' + "x" * 5000 + '"}',
        '{"' + "k" * 5000 + '": 1}',
        {"exterior": [[0, 0], [1, 0], ["s" * 5000, 0]]},
        {"exterior": [[0, 0], [1, 0], [[[[[[[[[[1]]]]]]]]]]]},
        {"exterior": [[0, 0], [1, 0], [10**5000, 0]]},
        {"type": "Polygon", "coordinates": "c" * 5000},
        "\x1b[31m" * 500,
    ],
    ids=range(10),
)
def test_messages_quote_only_a_short_sanitised_excerpt(obj):
    with pytest.raises(InputError) as info:
        load_geometry(obj)
    message = str(info.value)
    assert len(message) <= MESSAGE_CHARS, message
    assert "\n" not in message and "\x1b" not in message
    for run in ("X", "y", "z", "x", "k", "s", "c"):
        assert run * (EXCERPT_CHARS + 1) not in message, message


@settings(max_examples=300, deadline=None, database=None, derandomize=True)
@given(
    st.one_of(
        st.text(max_size=200),
        st.text(alphabet="POLYGNMUTI ()[]{},.0123456789-eE:\"'\x00\t\n", max_size=200),
        st.binary(max_size=200),
    )
)
def test_any_text_gives_a_geometry_or_a_short_one_line_error(data):
    try:
        geom = load_geometry(data)
    except (InputError, TooLargeError) as e:
        message = str(e)
        assert message and len(message) <= MESSAGE_CHARS and "\n" not in message, message
    else:
        assert isinstance(geom, (Polygon, MultiPolygon))


def test_vertex_cap_is_checked_before_parsing_json_and_wkt():
    n = 2_000_000  # about 24 MB of text: refused from a count, not parsed
    json_text = '{"exterior": [' + "[0, 0], " * n + "[1, 1]]}"
    wkt = "POLYGON ((" + "0 0, " * n + "1 1))"
    for text in (json_text, wkt):
        start = time.perf_counter()
        with pytest.raises(TooLargeError, match=r"more than .*200000.*--simplify TOL"):
            load_geometry(text)
        assert time.perf_counter() - start < 2.0


def test_vertex_cap_is_a_parameter():
    pts = star(1_002).tolist()
    with pytest.raises(TooLargeError, match="1002 vertices, more than icropt reads"):
        load_geometry(pts, max_vertices=1_000)
    with pytest.raises(TooLargeError, match="more than"):
        load_geometry(json.dumps(pts), max_vertices=1_000)
    with pytest.raises(TooLargeError, match="1003 vertices"):  # shapely closes the ring
        load_geometry(Polygon(pts), max_vertices=1_000)
    assert len(load_geometry(pts, max_vertices=None).exterior.coords) == 1_003
