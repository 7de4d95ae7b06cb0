"""Tests of icropt.results: values, exact round trips, GeoJSON, and the published schemas."""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from support import RECT_WRAPPED, RECT_2x1, random_polygon_with_holes, two_part_object
from support_schema import DIALECT, assert_valid, errors, load_schema, schema_names

import icropt
from icropt import shapes
from icropt.errors import ParseError
from icropt.results import SCHEMA_VERSION, ContactRegion, FrozenDict

ROOT = Path(__file__).resolve().parents[1]

#: Distance (times the object's scale) within which a region's path lies on the boundary.
ON_BOUNDARY_RTOL = 1e-9
#: Relative tolerance of a region path's length against the region's length.
LENGTH_RTOL = 1e-9


#: (name, object, keywords of optimal_icr): grasps and none, certified and not,
#: holes, several parts, stretching in a hole, a region wrapping past a ring's start.
CASES = [
    ("rectangle", RECT_2x1, {}),
    ("rectangle-square-uncertified", RECT_2x1, {"criterion": "square", "certify": False}),
    ("wrapped", RECT_WRAPPED, {"criterion": "square"}),
    ("triangle-no-grasp", shapes.triangle(), {}),
    ("convex-stretch-no-grasp", RECT_2x1, {"mode": "stretch"}),
    ("letter-a-hole", shapes.letter_a(), {}),
    ("letter-a-rings-0-1", shapes.letter_a(), {"rings": (0, 1), "certify": False}),
    ("letter-o-stretch", shapes.letter_o(16), {"mode": "stretch", "rings": (1, 1)}),
    ("two-parts", two_part_object(), {"mu": 0.5}),
    ("random-two-holes", random_polygon_with_holes(2, n_outer=12, n_holes=2), {}),
]


@pytest.fixture(scope="module")
def results() -> dict[str, icropt.ICR]:
    return {name: icropt.optimal_icr(geom, **kw) for name, geom, kw in CASES}


@pytest.fixture(params=[c[0] for c in CASES])
def result(request, results) -> icropt.ICR:
    return results[request.param]


def test_cases_cover_what_they_claim(results):
    found = {name: r.found for name, r in results.items()}
    assert not found["triangle-no-grasp"] and not found["convex-stretch-no-grasp"]
    assert results["rectangle"].certificate is not None
    assert results["rectangle-square-uncertified"].certificate is None
    assert results["letter-o-stretch"].kind == "stretch"
    assert {r.ring for r in results["letter-a-rings-0-1"].regions} == {0, 1}
    assert len(results["two-parts"].rings) > 2
    assert len(results["random-two-holes"].rings) == 3
    L = results["wrapped"].rings[0]["length"]
    assert any(r.end > L for r in results["wrapped"].regions)


# ---------------------------------------------------------------- round trips


def test_round_trip_exact(result):
    d = result.to_dict()
    back = icropt.ICR.from_dict(d)
    assert back == result
    assert hash(back) == hash(result)
    assert back.timings == result.timings
    assert back.to_dict() == d


def test_round_trip_through_json_text(result):
    text = json.dumps(result.to_dict(), allow_nan=False)
    back = icropt.ICR.from_dict(json.loads(text))
    assert back == result
    # the geometry too, vertex for vertex
    assert shapely.equals_exact(back.geometry, result.geometry, tolerance=0)
    if result.found:
        for a, b in zip(back.regions, result.regions, strict=True):
            np.testing.assert_array_equal(a.points, b.points)
            np.testing.assert_array_equal(a.normals, b.normals)
        np.testing.assert_array_equal(back.rectangle, result.rectangle)


def test_to_dict_is_valid(result):
    d = result.to_dict()
    assert d["schema_version"] == SCHEMA_VERSION
    assert d["icropt_version"] == icropt.__version__
    assert_valid(d, "icr")


def test_contact_region_round_trip(results):
    for reg in results["letter-a-rings-0-1"].regions:
        back = ContactRegion.from_dict(json.loads(json.dumps(reg.to_dict())))
        assert back == reg and hash(back) == hash(reg)


@settings(
    max_examples=12,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(5, 14),
    half_angle=st.floats(2.0, 45.0),
    criterion=st.sampled_from(["area", "square"]),
)
def test_round_trip_property(seed, n, half_angle, criterion):
    geom = shapes.star(n, seed=seed, r_min=0.4)
    res = icropt.optimal_icr(geom, half_angle, criterion=criterion, certify=False)
    d = json.loads(json.dumps(res.to_dict(), allow_nan=False))
    assert icropt.ICR.from_dict(d) == res
    assert not errors(d, "icr"), errors(d, "icr")
    assert not errors(res.__geo_interface__, "icr-geojson")


# ---------------------------------------------------------------- values


def test_equal_results_hash_equal(results):
    a = icropt.optimal_icr(shapes.letter_a(), 20)
    b = icropt.optimal_icr(shapes.letter_a(), 20)
    assert a is not b and a.timings is not b.timings
    assert a == b and hash(a) == hash(b)
    assert a == results["letter-a-hole"]
    assert len({a, b, results["letter-a-hole"]}) == 1


def test_timings_are_not_part_of_the_value(results):
    r = results["rectangle"]
    slower = dataclasses.replace(r, timings={k: v + 1.0 for k, v in r.timings.items()})
    assert slower == r and hash(slower) == hash(r)


def test_different_results_differ(results):
    r = results["rectangle"]
    assert dataclasses.replace(r, value=r.value * (1 + 1e-15)) != r
    assert dataclasses.replace(r, mode="squeeze") != r
    assert results["rectangle"] != results["rectangle-square-uncertified"]
    assert r != r.to_dict()


def test_arrays_are_read_only(results):
    r = results["letter-a-hole"]
    arrays = [r.rectangle] + [a for reg in r.regions for a in (reg.points, reg.normals)]
    for a in arrays:
        assert not a.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.value = 2.0  # type: ignore[misc]


def _mappings(r):
    """Every mapping a result holds, with a name for the failure message."""
    out = {"stats": r.stats, "timings": r.timings}
    out |= {f"rings[{i}]": m for i, m in enumerate(r.rings)}
    if r.certificate is not None:
        c = r.certificate
        out |= {"certificate.values": c.values, "certificate.gaps": c.gaps}
        out |= {"certificate.status": c.status}
    return out


def test_mappings_are_read_only_and_the_hash_cannot_change(results):
    r = results["letter-a-hole"]
    assert r.certificate is not None
    before = hash(r)
    copy = icropt.ICR.from_dict(r.to_dict())
    for name, m in _mappings(r).items():
        key = next(iter(m))
        for method, args in (
            ("__setitem__", (key, 0)),
            ("__delitem__", (key,)),
            ("update", ({key: 0},)),
            ("pop", (key,)),
            ("setdefault", ("new", 0)),
            ("clear", ()),
            ("popitem", ()),
            ("__ior__", ({key: 0},)),
        ):
            with pytest.raises(TypeError, match="read-only"):
                getattr(m, method)(*args)
        before_init = dict(m)
        m.__init__({key: 0}, extra=1)  # filled once, at construction
        assert dict(m) == before_init, name
        assert key in m, name
    assert hash(r) == before
    assert r == copy


def test_frozen_dict_is_a_dict_that_stays_put():
    m = FrozenDict({"a": 1}, b=2)
    assert m == {"a": 1, "b": 2} and isinstance(m, dict)
    assert FrozenDict.fromkeys("xy", 0) == {"x": 0, "y": 0}
    assert type(FrozenDict.fromkeys("xy")) is FrozenDict
    with pytest.raises(TypeError, match="read-only"):
        m |= {"c": 3}
    assert m | {"c": 3} == {"a": 1, "b": 2, "c": 3} and m == {"a": 1, "b": 2}
    assert json.loads(json.dumps(m)) == m


def test_certificate_equality_ignores_key_order(results):
    c = results["letter-a-hole"].certificate
    flipped = dataclasses.replace(
        c,
        values=dict(reversed(list(c.values.items()))),
        gaps=dict(reversed(list(c.gaps.items()))),
        status=dict(reversed(list(c.status.items()))),
    )
    assert list(flipped.values) != list(c.values) or len(c.values) < 2
    assert flipped == c and hash(flipped) == hash(c)


def test_frozen_results_pickle_copy_and_dump(results):
    import copy
    import pickle

    r = results["letter-a-hole"]
    back = pickle.loads(pickle.dumps(r))
    assert back == r and hash(back) == hash(r)
    assert all(type(m).__name__ == "FrozenDict" for m in _mappings(back).values())
    assert copy.deepcopy(r) == r
    json.dumps(r.to_dict())
    json.dumps(dict(r.stats))
    changed = dict(r.stats)
    changed["n_vertices"] = -1
    assert dataclasses.replace(r, stats=changed) != r


# ---------------------------------------------------------------- GeoJSON


def test_geo_interface_read_back_by_shapely(result):
    gi = result.__geo_interface__
    assert_valid(gi, "icr-geojson")
    collection = shapely.from_geojson(json.dumps(gi))
    parts = list(shapely.get_parts(collection))
    assert len(parts) == (3 if result.found else 1)
    obj = parts[0]
    assert obj.geom_type in ("Polygon", "MultiPolygon")
    assert obj.normalize().equals_exact(result.geometry.normalize(), tolerance=0)
    props = gi["features"][0]["properties"]
    assert props["role"] == "object" and props["value"] == result.value
    if not result.found:
        return
    scale = icropt.grasp_object(result.geometry).scale
    for k, (line, reg) in enumerate(zip(parts[1:], result.regions, strict=True)):
        assert line.geom_type == "LineString"
        # every point of the path lies on the boundary, not just its vertices
        dense = shapely.segmentize(line, reg.length / 50)
        pts = shapely.points(shapely.get_coordinates(dense))
        assert float(np.max(shapely.distance(pts, obj.boundary))) <= ON_BOUNDARY_RTOL * scale
        assert line.length == pytest.approx(reg.length, rel=LENGTH_RTOL)
        f = gi["features"][k + 1]["properties"]
        assert f["role"] == f"finger {k + 1}" and f["ring"] == reg.ring
        assert f["kind"] == result.kind and f["edges"] == list(reg.edges)


def test_region_geo_interface(results):
    reg = results["rectangle"].regions[0]
    line = shapely.geometry.shape(reg.__geo_interface__["geometry"])
    assert line.equals(reg.linestring)


# ---------------------------------------------------------------- bad documents

BAD_DOCUMENTS = [
    ("not a dict", lambda d: [d], "needs a dict"),
    ("missing value", lambda d: {k: v for k, v in d.items() if k != "value"}, "value"),
    ("missing criterion", lambda d: {k: v for k, v in d.items() if k != "criterion"}, "criterion"),
    ("major version 2", lambda d: {**d, "schema_version": "2.0"}, "schema_version '2.0'"),
    ("value not a number", lambda d: {**d, "value": "big"}, "not an ICR document"),
    ("region without points", lambda d: {**d, "regions": [{"ring": 0}] * 2}, "not an ICR"),
    ("regions not a list", lambda d: {**d, "regions": 5}, "not an ICR document"),
    ("rectangle of three", lambda d: {**d, "rectangle": [0, 1, 2]}, "not an ICR document"),
    ("certificate empty", lambda d: {**d, "certificate": {}}, "not an ICR document"),
    ("geometry not GeoJSON", lambda d: {**d, "geometry": {"type": "Circle"}}, "not an ICR"),
    ("geometry a number", lambda d: {**d, "geometry": 5}, "not an ICR document"),
    ("timings a list", lambda d: {**d, "timings": [1.0]}, "not an ICR document"),
    (
        "certificate values a list",
        lambda d: {**d, "certificate": {**d["certificate"], "values": [1]}},
        "not an ICR",
    ),
]


@pytest.mark.parametrize("case, change, words", BAD_DOCUMENTS, ids=[b[0] for b in BAD_DOCUMENTS])
def test_from_dict_of_a_wrong_document(results, case, change, words):
    d = json.loads(json.dumps(results["rectangle"].to_dict()))
    bad = change(d)
    with pytest.raises(ParseError, match=words.replace("(", r"\(")):
        icropt.ICR.from_dict(bad)
    # and the published schema refuses it too
    assert errors(bad, "icr"), case


def test_a_newer_minor_version_is_read(results):
    d = results["rectangle"].to_dict()
    d["schema_version"] = "1.99"
    assert icropt.ICR.from_dict(d) == results["rectangle"]
    assert_valid(d, "icr")


# ---------------------------------------------------------------- the schemas themselves


def repository_url() -> str:
    """``[project.urls] Repository`` of pyproject.toml (read without tomllib, for Python 3.10)."""
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    urls = text.split("[project.urls]", 1)[1].split("\n[", 1)[0]
    (url,) = re.findall(r'^Repository\s*=\s*"([^"]+)"', urls, re.M)
    return url


def test_published_schemas_are_2020_12_with_ids_under_the_repository():
    names = schema_names()
    assert {"icr", "solve", "icr-geojson", "solve-geojson", "gspace"} <= set(names)
    base = f"{repository_url()}/raw/main/icropt/schemas/"
    for name in names:
        schema = load_schema(name)
        assert schema["$schema"] == DIALECT, name
        assert schema["$id"] == f"{base}{name}.schema.json", name
        assert schema.get("title") and schema.get("description"), name


def test_schema_documents_every_key_of_to_dict(results):
    # a key added to ICR.to_dict() must be added to the schema (and documented)
    icr = load_schema("icr")["$defs"]["icr"]
    keys = set(results["rectangle"].to_dict())
    assert keys == set(icr["properties"]) == set(icr["required"])
    region = load_schema("icr")["$defs"]["region"]
    assert set(results["rectangle"].regions[0].to_dict()) == set(region["properties"])


def test_schema_version_pattern_follows_the_library():
    major = SCHEMA_VERSION.split(".")[0]
    pattern = load_schema("icr")["$defs"]["schema_version"]["pattern"]
    assert pattern == rf"^{major}\.[0-9]+$"


def test_every_schema_is_documented():
    text = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
    missing = [n for n in schema_names() if f"schemas/{n}.schema.json" not in text]
    assert not missing, f"docs/cli.md does not link {missing}"
