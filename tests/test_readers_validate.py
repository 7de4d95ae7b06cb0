"""Tests of icropt.readers.validate: the one validation path, its order and its messages."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import shapely
import shapely.affinity
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from support_readers import (
    BELOW,
    HOLE,
    LAKE,
    RECT,
    SHELL,
    TRIANGLE,
    TWO_PARTS_WKT,
    closed,
    star,
)

from icropt.errors import (
    GeometryError,
    HoleOutsideShellError,
    NonFiniteError,
    NotPolygonalError,
    OverlappingPartsError,
    SelfIntersectionError,
    TooFewVerticesError,
    TooLargeError,
)
from icropt.readers import load_geometry
from icropt.readers import validate as readers_validate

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
    monkeypatch.setattr(readers_validate, "_check_parts", lambda polys: None)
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


@pytest.mark.parametrize("size", [1e-200, 1e-150, 1e150, 1e200])
def test_sizes_outside_the_supported_range_are_rejected(size):
    wkt = f"POLYGON ((0 0, {2 * size} 0, {2 * size} {size}, 0 {size}, 0 0))"
    with pytest.raises(GeometryError, match="outside the supported range"):
        load_geometry(wkt)


@pytest.mark.parametrize("size", [1e-90, 1e90])
def test_sizes_inside_the_supported_range_are_accepted(size):
    wkt = f"POLYGON ((0 0, {2 * size} 0, {2 * size} {size}, 0 {size}, 0 0))"
    assert load_geometry(wkt).area == pytest.approx(2 * size * size)


# ---------------------------------------------------------------------------
# hardening: translation invariance, messages, validating once

OFFSETS = [0.0, 1e5, 1e8, 1e9, -1e9]


@pytest.mark.parametrize("offset", OFFSETS)
def test_objects_far_from_the_origin_are_accepted(offset):
    # rectangles around 1e8-1e9 used to be refused as "zero area"
    from icropt import shapes

    for obj in (shapes.rectangle(), shapes.letter_a(), shapes.two_parts(), shapes.star(62)):
        moved = shapely.affinity.translate(obj, offset, -offset)
        out = load_geometry(shapely.to_wkt(moved, rounding_precision=-1))
        assert out.area == pytest.approx(obj.area, rel=1e-6)
        assert len(shapely.get_parts(out)) == len(shapely.get_parts(obj))


@pytest.mark.parametrize("offset", OFFSETS)
@pytest.mark.parametrize(
    ("ring", "error", "match"),
    [
        ([[0, 0], [3, 0], [0, 1], [3, 1]], SelfIntersectionError, r"self-intersects near \("),
        ([[0, 0], [1, 1], [2, 2]], TooFewVerticesError, "zero area"),
        ([[0, 0], [1, 0], [0, 0]], TooFewVerticesError, "fewer than three distinct"),
    ],
)
def test_errors_are_found_far_from_the_origin(offset, ring, error, match):
    moved = (np.array(ring, dtype=float) + offset).tolist()
    with pytest.raises(error, match=match):
        load_geometry(moved)


@pytest.mark.parametrize("offset", OFFSETS)
def test_hole_checks_far_from_the_origin(offset):
    shell = (np.array(SHELL) + offset).tolist()
    inside = (np.array(HOLE) + offset).tolist()
    outside = (np.array([[5, 5], [6, 5], [6, 6]]) + offset).tolist()
    assert len(load_geometry({"exterior": shell, "holes": [inside]}).interiors) == 1
    with pytest.raises(HoleOutsideShellError, match="lies outside its shell"):
        load_geometry({"exterior": shell, "holes": [outside]})


def test_merged_vertices_name_the_tolerance():
    # four distinct vertices, two pairs closer than 1e-12 x the size
    ring = [[0, 0], [1e-13, 0], [1, 1e-13], [1, 0]]
    with pytest.raises(
        TooFewVerticesError,
        match=r"\(2 found; vertices closer than 1e-12 x the object's size count as one\)$",
    ):
        load_geometry(ring)


def test_plain_duplicates_do_not_mention_the_tolerance():
    with pytest.raises(TooFewVerticesError, match=r"\(2 found\)$"):
        load_geometry([[0, 0], [1, 0], [0, 0]])


def test_a_validated_geometry_is_not_validated_again(monkeypatch):
    from icropt import readers

    geom = load_geometry(star(20_000))
    calls = []
    monkeypatch.setattr(readers, "_validate", lambda *a, **k: calls.append(a))
    assert load_geometry(geom) is geom
    import icropt

    assert icropt.grasp_object(geom).geometry is geom
    assert calls == []


def test_a_valid_2d_shapely_input_is_returned_as_it_is():
    poly = Polygon(RECT)
    assert load_geometry(poly) is poly
    z = shapely.force_3d(poly)
    assert load_geometry(z) is not z and not shapely.has_z(load_geometry(z))


def test_the_cache_still_applies_the_vertex_cap():
    geom = load_geometry(star(2_000))
    with pytest.raises(TooLargeError, match="2001 vertices"):
        load_geometry(geom, max_vertices=1_000)


def test_n_vertices_counts_distinct_vertices():
    from icropt.readers import n_vertices

    ring = [[0, 0], [1, 0], [1, 0], [2, 0], [2, 1], [0, 1], [0, 0]]
    assert n_vertices(load_geometry(ring)) == 5
    assert n_vertices(load_geometry(TWO_PARTS_WKT)) == 6


def test_solving_far_from_the_origin():
    from support import far_rtol, largest_coordinate

    import icropt

    here = icropt.optimal_icr(shapely.box(0, 0, 2, 1), 20, certify=False)
    moved = shapely.affinity.translate(shapely.box(0, 0, 2, 1), 1e9, 1e9)
    # the regions keep off G's boundary by a few ulps of 1e9 (docs/certificates.md)
    rtol = far_rtol(here, largest_coordinate(moved))
    assert icropt.optimal_icr(moved, 20, certify=False).value == pytest.approx(
        0.5298973255, rel=rtol
    )
