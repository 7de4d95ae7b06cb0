"""Tests of icropt.readers.iter_features: each feature of a FeatureCollection on its own."""

from __future__ import annotations

import json

import pytest
import shapely
from shapely.geometry import MultiPolygon, Polygon
from support import RECT_2x1
from support_readers import GEOJSON_FEATURE, GEOJSON_POLYGON, RECT, assert_rect

from icropt.errors import (
    NotPolygonalError,
    ParameterError,
    ParseError,
    SelfIntersectionError,
    TooLargeError,
)
from icropt.readers import iter_features, load_geometry

BOW_TIE = {"type": "Polygon", "coordinates": [[[0, 0], [2, 2], [2, 0], [0, 2], [0, 0]]]}
TWO = {
    "type": "MultiPolygon",
    "coordinates": [[[[0, 0], [1, 0], [1, 1]]], [[[3, 0], [4, 0], [4, 1]]]],
}


def feature(geometry, **extra):
    return {
        "type": "Feature",
        "properties": extra.pop("properties", {}),
        "geometry": geometry,
        **extra,
    }


COLLECTION = {
    "type": "FeatureCollection",
    "features": [
        feature(GEOJSON_POLYGON, id="rect"),
        feature(TWO, properties={"name": "two"}),
        feature(None, id=7),
        feature(BOW_TIE, properties={"name": "bow"}),
        {"type": "Polygon", "coordinates": []},
        feature(GEOJSON_POLYGON),
    ],
}


def test_every_feature_is_yielded_with_its_name_or_its_error():
    items = list(iter_features(COLLECTION, errors="yield"))
    assert [i for i, _, _ in items] == list(range(6))
    assert [name for _, name, _ in items] == ["rect", "two", 7, "bow", None, None]
    geoms = [g for *_, g in items]
    assert_rect(geoms[0])
    assert isinstance(geoms[1], MultiPolygon) and len(geoms[1].geoms) == 2
    assert isinstance(geoms[2], NotPolygonalError)
    assert str(geoms[2]).startswith("feature 2: ") and "null" in str(geoms[2])
    assert isinstance(geoms[3], SelfIntersectionError)
    assert str(geoms[3]) == "feature 3: ring 0 self-intersects near (1, 1) (polygon 0 exterior)"
    assert isinstance(geoms[4], ParseError) and "feature 4: " in str(geoms[4])
    assert_rect(geoms[5])


def test_errors_raise_by_default():
    it = iter_features(COLLECTION)
    assert next(it)[1] == "rect"
    assert next(it)[1] == "two"
    with pytest.raises(NotPolygonalError, match="feature 2: "):
        next(it)


def test_each_feature_is_validated_on_its_own():
    # overlapping features are separate objects, not overlapping parts
    fc = {
        "type": "FeatureCollection",
        "features": [feature(GEOJSON_POLYGON), feature(GEOJSON_POLYGON)],
    }
    assert [g.area for *_, g in iter_features(fc)] == [2.0, 2.0]
    with pytest.raises(ParseError, match="exactly one feature, got 2 .*iter_features"):
        load_geometry(fc)


def test_a_file_of_features(tmp_path):
    path = tmp_path / "objects.geojson"
    path.write_text(json.dumps(COLLECTION), encoding="utf-8")
    names = [name for name, g in ((n, g) for _, n, g in iter_features(path, errors="yield"))]
    assert names == ["rect", "two", 7, "bow", None, None]
    assert len(list(iter_features(json.dumps(COLLECTION).encode(), errors="yield"))) == 6


@pytest.mark.parametrize(
    "source",
    [GEOJSON_FEATURE, GEOJSON_POLYGON, {"exterior": RECT}, RECT_2x1.encode(), Polygon(RECT)],
    ids=["feature", "geometry", "json-form", "wkt-bytes", "shapely"],
)
def test_a_single_object_is_one_feature(source):
    ((i, name, geom),) = list(iter_features(source))
    assert i == 0
    assert name == ("rect" if source is GEOJSON_FEATURE else None)
    assert_rect(geom)


def test_single_object_files(tmp_path):
    wkt = tmp_path / "rect.wkt"
    wkt.write_text(RECT_2x1, encoding="utf-8")
    ((_, _, geom),) = list(iter_features(wkt))
    assert_rect(geom)
    with pytest.raises(ParameterError, match="pixel_size does not apply"):
        list(iter_features(wkt, pixel_size=2))


def test_geo_interface_source():
    class Frame:
        __geo_interface__ = COLLECTION

    assert len(list(iter_features(Frame(), errors="yield"))) == 6


@pytest.mark.parametrize(
    ("source", "match"),
    [
        ({"type": "FeatureCollection", "features": 5}, "'features' is a number"),
        ({"type": "FeatureCollection"}, "no 'features' list"),
        (b"{not json", "not valid JSON"),
        (42, "cannot read features from int"),
    ],
)
def test_collection_level_errors_always_raise(source, match):
    with pytest.raises(ParseError, match=match):
        list(iter_features(source, errors="yield"))


def test_bad_ids_and_names():
    fc = {
        "type": "FeatureCollection",
        "features": [
            feature(GEOJSON_POLYGON, id=[1]),
            feature(GEOJSON_POLYGON, properties={"name": {"a": 1}}),
        ],
    }
    (_, n0, e0), (_, n1, g1) = list(iter_features(fc, errors="yield"))
    assert n0 is None and isinstance(e0, ParseError)
    assert str(e0) == "feature 0: GeoJSON Feature 'id' must be a string or a number, got a list [1]"
    assert n1 is None and g1.area == 2.0  # properties are the user's: a name that is no name


def test_vertex_cap_per_feature():
    ring = shapely.get_coordinates(shapely.Point(0, 0).buffer(1, 300).exterior).tolist()
    big = {"type": "Polygon", "coordinates": [ring]}
    fc = {"type": "FeatureCollection", "features": [feature(big), feature(GEOJSON_POLYGON)]}
    (_, _, error), (_, _, small) = list(iter_features(fc, errors="yield", max_vertices=100))
    assert isinstance(error, TooLargeError)
    assert str(error).startswith("feature 0: the object has 1201 vertices")
    assert small.area == 2.0


def test_errors_argument_is_checked():
    with pytest.raises(ParameterError, match="errors must be 'raise' or 'yield'"):
        list(iter_features(COLLECTION, errors="ignore"))
