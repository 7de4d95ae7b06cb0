"""Tests of the three-finger result type: values, exact round trips, GeoJSON, schemas."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import shapely
from support_schema import assert_valid, load_schema

import icropt
from icropt import shapes
from icropt.errors import ParseError
from icropt.three_finger import ThreeFingerICR, check_certificate

#: Seconds per solve (small objects; the results only need to exist).
LIMIT = 1.0


@pytest.fixture(scope="module")
def results():
    return {
        "square": icropt.three_finger_icr(shapes.regular_polygon(4), 20, time_limit=LIMIT),
        "holes": icropt.three_finger_icr(shapes.letter_a(), 20, time_limit=LIMIT),
        "none": icropt.three_finger_icr(shapes.rectangle(), 0),
    }


@pytest.fixture(params=["square", "holes", "none"])
def result(request, results):
    return results[request.param]


def test_exact_json_round_trip(result):
    doc = json.loads(json.dumps(result.to_dict(), allow_nan=False))
    back = ThreeFingerICR.from_dict(doc)
    assert back == result and hash(back) == hash(result)
    assert json.loads(json.dumps(back.to_dict())) == doc
    assert back.history == result.history and dict(back.timings) == dict(result.timings)


def test_documents_follow_the_schemas(result):
    assert_valid(result.to_dict(), "three-finger")
    assert_valid(result.__geo_interface__, "three-finger-geojson")


def test_schema_documents_every_key(results):
    schema = load_schema("three-finger")["$defs"]["three_finger"]
    keys = set(results["square"].to_dict())
    assert keys == set(schema["properties"]) == set(schema["required"])


def test_geo_interface_holds_the_object_and_three_regions_with_cones(results):
    res = results["square"]
    fc = res.__geo_interface__
    assert [f["properties"]["role"] for f in fc["features"]] == [
        "object",
        "finger 1",
        "finger 2",
        "finger 3",
    ]
    geom = shapely.geometry.shape(fc["features"][0]["geometry"])
    assert geom.equals(res.geometry)
    for f, reg in zip(fc["features"][1:], res.regions, strict=True):
        line = shapely.geometry.shape(f["geometry"])
        assert line.length == pytest.approx(reg.length, rel=1e-9)
        cone = f["properties"]["cone"]
        apex = shapely.geometry.Point(cone["apex"])
        assert geom.boundary.distance(apex) < 1e-9
        # the inward normal points into the material
        inside = np.asarray(cone["apex"]) + 1e-6 * np.asarray(cone["normal"])
        assert geom.contains(shapely.geometry.Point(inside))
        rays = np.asarray(cone["rays"])
        cos = rays @ np.asarray(cone["normal"])
        assert np.allclose(cos, np.cos(np.deg2rad(res.half_angle_deg)))


def test_results_are_frozen_values(results):
    res = results["square"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.lower = 1.0
    with pytest.raises(TypeError):
        res.stats["x"] = 1
    assert {res, results["square"]} == {res}
    assert res != results["holes"]
    assert res.value == res.lower and res.found


def test_certificate_is_rechecked_and_tampering_is_caught(results):
    res = results["square"]
    assert check_certificate(res)
    c = res.certificate
    wider = dataclasses.replace(c, hi=(c.hi[0] + 0.3, *c.hi[1:]))
    assert not check_certificate(dataclasses.replace(res, certificate=wider))
    assert not check_certificate(results["none"])


def test_no_grasp_document(results):
    d = results["none"].to_dict()
    assert d["regions"] is None and d["certificate"] is None and d["lower"] == 0
    assert d["status"] == "no force-closure grasp"


@pytest.mark.parametrize(
    "doc",
    [None, [], {"schema_version": "2.0"}, {"schema_version": "1.0", "criterion": "cube"}],
)
def test_from_dict_refuses_other_documents(doc):
    with pytest.raises(ParseError):
        ThreeFingerICR.from_dict(doc)


def test_the_three_finger_page_examples_run():
    import doctest
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "docs" / "three-finger.md"
    test = doctest.DocTestParser().get_doctest(path.read_text(encoding="utf-8"), {}, "p", "p", 0)
    assert test.examples
    runner = doctest.DocTestRunner()
    out: list[str] = []
    assert runner.run(test, out=out.append).failed == 0, "".join(out)
