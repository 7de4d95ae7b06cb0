"""The public API: optimal_icr, graspable_set, grasp_margin and the result types."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon, Point, Polygon
from support import (
    VALUE_RTOL,
    RECT_2x1,
    assert_result_consistent,
    random_polygon_with_holes,
)
from support_schema import assert_valid

import icropt
from icropt import shapes
from icropt.errors import ICRError, ParameterError
from icropt.force_closure import wrench_force_closure

T20 = float(np.tan(np.deg2rad(20.0)))
RECT_COORDS = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (0.0, 1.0)]


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


# ---------------------------------------------------------------- input forms


def _holed_forms():
    shell = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)]
    hole = [(1.0, 1.0), (1.0, 2.0), (2.5, 2.0), (2.5, 1.0)]
    poly = Polygon(shell, [hole])
    return {
        "shapely": poly,
        "wkt": poly.wkt,
        "json_dict": {"exterior": [list(p) for p in shell], "holes": [[list(p) for p in hole]]},
        "json_text": json.dumps({"exterior": shell, "holes": [hole]}),
        "geojson": shapely.geometry.mapping(poly),
        "grasp_object": icropt.grasp_object(poly),
    }


def _simple_forms():
    return {
        "wkt": RECT_2x1,
        "shapely": Polygon(RECT_COORDS),
        "array": np.array(RECT_COORDS),
        "array_closed": np.array([*RECT_COORDS, RECT_COORDS[0]]),
        "list": [list(p) for p in RECT_COORDS],
        "json_dict": {"exterior": [list(p) for p in RECT_COORDS]},
        "json_text": json.dumps({"exterior": RECT_COORDS, "holes": []}),
        "geojson": {"type": "Polygon", "coordinates": [[*map(list, RECT_COORDS), [0.0, 0.0]]]},
    }


@pytest.mark.parametrize("form", list(_simple_forms()))
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_input_forms_simple(form, criterion):
    ref = icropt.optimal_icr(RECT_2x1, 20, criterion=criterion, certify=False)
    res = icropt.optimal_icr(_simple_forms()[form], 20, criterion=criterion, certify=False)
    assert res.value == ref.value
    assert_result_consistent(res)


@pytest.mark.parametrize("form", list(_holed_forms()))
def test_input_forms_with_hole(form):
    forms = _holed_forms()
    ref = icropt.optimal_icr(forms["shapely"], 25, certify=False)
    res = icropt.optimal_icr(forms[form], 25, certify=False)
    assert res.value == ref.value
    assert len(res.rings) == 2
    assert [r["kind"] for r in res.rings] == ["exterior", "hole"]
    assert_result_consistent(res)


def test_mu_equals_half_angle():
    g = shapes.letter_a()
    for mu in (0.1, 0.36, 0.7, 1.5):
        deg = float(np.degrees(np.arctan(mu)))
        for criterion in ("area", "square"):
            a = icropt.optimal_icr(g, mu=mu, criterion=criterion, certify=False)
            b = icropt.optimal_icr(g, half_angle_deg=deg, criterion=criterion, certify=False)
            assert _rel(a.value, b.value) <= VALUE_RTOL
            assert a.mu == pytest.approx(mu, rel=1e-12)
            assert a.half_angle_deg == pytest.approx(deg, rel=1e-12)
            assert b.mu == pytest.approx(mu, rel=1e-12)


def test_default_half_angle_is_20():
    a = icropt.optimal_icr(RECT_2x1, certify=False)
    b = icropt.optimal_icr(RECT_2x1, 20.0, certify=False)
    assert a.value == b.value and a.half_angle_deg == pytest.approx(20.0)
    assert a.criterion == "area" and a.mode == "both"


@pytest.mark.parametrize("kwargs", [{"half_angle_deg": 0.0}, {"mu": 0.0}, {"mu": 0}])
def test_no_friction_no_grasp(kwargs):
    res = icropt.optimal_icr(RECT_2x1, **kwargs)
    assert res.value == 0.0 and res.regions is None and res.certificate is None


def test_numpy_scalars_accepted():
    a = icropt.optimal_icr(RECT_2x1, np.float32(20.0), certify=np.bool_(False))
    b = icropt.optimal_icr(RECT_2x1, np.int64(20), certify=False)
    c = icropt.optimal_icr(RECT_2x1, 20, rings=(np.int64(0), np.int64(0)), certify=False)
    assert _rel(a.value, b.value) <= 1e-6 and b.value == c.value


# ---------------------------------------------------------------- parameter errors

BAD_PARAMETERS = [
    ({"half_angle_deg": 20.0, "mu": 0.3}, "half_angle_deg or mu"),
    ({"half_angle_deg": 90.0}, "half_angle_deg"),
    ({"half_angle_deg": 90}, "half_angle_deg"),
    ({"half_angle_deg": 120.0}, "half_angle_deg"),
    ({"half_angle_deg": -1.0}, "half_angle_deg"),
    ({"half_angle_deg": float("nan")}, "half_angle_deg"),
    ({"half_angle_deg": float("inf")}, "half_angle_deg"),
    ({"half_angle_deg": "20"}, "half_angle_deg"),
    ({"half_angle_deg": 10**400}, "half_angle_deg"),  # too large for a float
    ({"mu": 10**400}, "mu"),
    ({"half_angle_deg": True}, "half_angle_deg"),
    ({"mu": -0.1}, "mu"),
    ({"mu": float("nan")}, "mu"),
    ({"mu": float("inf")}, "mu"),
    ({"mu": "0.3"}, "mu"),
    ({"mu": True}, "mu"),
    ({"criterion": "perimeter"}, "criterion"),
    ({"criterion": None}, "criterion"),
    ({"criterion": "AREA"}, "criterion"),
    ({"mode": "pinch"}, "mode"),
    ({"mode": None}, "mode"),
    ({"certify": "yes"}, "certify"),
    ({"certify": 1}, "certify"),
    ({"certify": None}, "certify"),
    ({"rings": (0,)}, "rings"),
    ({"rings": (0, 1)}, "rings"),
    ({"rings": (-1, 0)}, "rings"),
    ({"rings": (0.0, 0)}, "rings"),
    ({"rings": (True, 0)}, "rings"),
    ({"rings": (0, 0, 0)}, "rings"),
    ({"rings": 0}, "rings"),
    ({"rings": "ab"}, "rings"),
]


@pytest.mark.parametrize(
    ("kwargs", "match"), BAD_PARAMETERS, ids=[repr(k) for k, _ in BAD_PARAMETERS]
)
def test_parameter_errors(kwargs, match):
    with pytest.raises(ParameterError, match=match) as info:
        icropt.optimal_icr(RECT_2x1, **kwargs)
    assert isinstance(info.value, ICRError) and isinstance(info.value, ValueError)


def test_bad_rings_names_range():
    with pytest.raises(ParameterError, match=r"rings must hold ring numbers in 0\.\.2"):
        icropt.optimal_icr(shapes.two_parts(), rings=(0, 3))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"mode": "pinch"}, "mode"),
        ({"rings": (0, 1)}, "rings"),
        ({"rings": (0,)}, "rings"),
        ({"half_angle_deg": 90.0}, "half_angle_deg"),
        ({"mu": -1.0}, "mu"),
    ],
)
def test_graspable_set_parameter_errors(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        icropt.graspable_set(RECT_2x1, **kwargs)


@pytest.mark.parametrize(
    ("c1", "c2", "kwargs", "match"),
    [
        ((1.0, 0.5), (0.0, 0.5), {}, "contact_1"),
        ((2.0, 0.5), (0.5, 0.5), {}, "contact_2"),
        ((2.0, 0.5), (1e-6, 0.5), {}, "contact_2"),  # a hair inside
        ((np.nan, 0.5), (0.0, 0.5), {}, "contact_1"),
        (("a", "b"), (0.0, 0.5), {}, "contact_1"),
        ((2.0, 0.5, 1.0), (0.0, 0.5), {}, "contact_1"),
        ((2.0, 0.5), (0.0, 0.5), {"mode": "pinch"}, "mode"),
        ((2.0, 0.5), (0.0, 0.5), {"half_angle_deg": -1.0}, "half_angle_deg"),
    ],
)
def test_grasp_margin_parameter_errors(c1, c2, kwargs, match):
    with pytest.raises(ParameterError, match=match):
        icropt.grasp_margin(RECT_2x1, c1, c2, **kwargs)


# ---------------------------------------------------------------- results


def test_results_are_frozen():
    res = icropt.optimal_icr(RECT_2x1, 20)
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.value = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.regions = None
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.regions[0].start = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.regions[1].length = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        res.certificate.solver = "OTHER"
    none = icropt.optimal_icr(shapes.triangle(), 20)
    with pytest.raises(dataclasses.FrozenInstanceError):
        none.value = 1.0
    for obj in (res, res.regions[0], res.certificate):
        assert dataclasses.is_dataclass(obj)


@pytest.mark.parametrize("criterion", ["area", "square"])
def test_to_dict_is_json(criterion):
    res = icropt.optimal_icr(RECT_2x1, 20, criterion=criterion)
    d = json.loads(json.dumps(res.to_dict()))
    assert_valid(d, "icr")
    assert d["criterion"] == criterion
    assert d["half_angle_deg"] == pytest.approx(20.0)
    assert d["mode"] == "both"
    assert d["value"] == res.value
    assert d["rings"] == [{"ring": 0, "polygon": 0, "kind": "exterior", "length": 6.0}]
    assert len(d["regions"]) == 2
    for rd, reg in zip(d["regions"], res.regions, strict=True):
        assert rd["ring"] == reg.ring == 0
        assert rd["start"] == reg.start and rd["length"] == reg.length
        assert np.array_equal(np.array(rd["points"]), reg.points)
        assert rd["edges"] == list(reg.edges)
        # the 2 x 1 rectangle: both regions 2 tan 20 = 0.728 long, on x = 2 and x = 0
        assert rd["length"] == pytest.approx(2 * T20, rel=1e-9)
    assert sorted(p[0][0] for p in (r["points"] for r in d["regions"])) == [0.0, 2.0]
    assert d["certificate"]["solver"] == "CLARABEL"
    assert d["certificate"]["max_gap"] <= 1e-6
    assert d["kind"] == "squeeze"
    assert np.allclose(d["rectangle"], res.rectangle)


def test_to_dict_no_grasp_is_json():
    res = icropt.optimal_icr(shapes.triangle(), 20)
    d = json.loads(json.dumps(res.to_dict()))
    assert_valid(d, "icr")
    assert d["value"] == 0.0 and d["regions"] is None and d["certificate"] is None
    assert d["rectangle"] is None


def test_to_dict_several_rings_is_json():
    res = icropt.optimal_icr(shapes.letter_o(16), 25, criterion="square")
    d = json.loads(json.dumps(res.to_dict()))
    assert_valid(d, "icr")
    assert [r["kind"] for r in d["rings"]] == ["exterior", "hole"]
    assert {r["ring"] for r in d["regions"]} <= {0, 1}


def test_region_linestring_and_end():
    res = icropt.optimal_icr(shapes.ellipse(32), 25)
    for reg in res.regions:
        ls = reg.linestring
        assert ls.geom_type == "LineString"
        assert ls.length == pytest.approx(reg.length, rel=1e-9)
        assert reg.end == reg.start + reg.length


# ---------------------------------------------------------------- rings, parts


@pytest.mark.parametrize("name", ["two_parts", "letter_o", "letter_a", "holes"])
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_rings_argument_and_best_pair(name, criterion):
    g = {
        "two_parts": shapes.two_parts(),
        "letter_o": shapes.letter_o(16),
        "letter_a": shapes.letter_a(),
        "holes": random_polygon_with_holes(4, n_outer=12, n_holes=2),
    }[name]
    obj = icropt.grasp_object(g)
    full = icropt.optimal_icr(g, 25, criterion=criterion)
    assert_result_consistent(full)
    per_pair = {}
    for pair in obj.ring_pairs():
        res = icropt.optimal_icr(g, 25, criterion=criterion, rings=pair, certify=False)
        per_pair[pair] = res.value
        if res.found:
            assert tuple(r.ring for r in res.regions) == pair
            assert_result_consistent(res, n=11)
        # swapping the fingers' rings gives the same value
        swapped = icropt.optimal_icr(g, 25, criterion=criterion, rings=pair[::-1], certify=False)
        assert _rel(swapped.value, res.value) <= VALUE_RTOL if res.value else swapped.value == 0
    assert full.value == max(per_pair.values())
    pair = tuple(sorted(r.ring for r in full.regions))
    assert per_pair[pair] == full.value
    assert full.stats["n_ring_pairs"] == len(obj.ring_pairs())


def test_two_parts_rings():
    res = icropt.optimal_icr(shapes.two_parts(), 20)
    assert [(r["ring"], r["polygon"], r["kind"]) for r in res.rings] == [
        (0, 0, "exterior"),
        (1, 1, "exterior"),
        (2, 1, "hole"),
    ]
    assert [r["length"] for r in res.rings] == [6.0, 8.0, 4.0]
    # the hole ring alone: stretching grasps between opposite hole edges (1 apart)
    hole = icropt.optimal_icr(shapes.two_parts(), 20, rings=(2, 2), criterion="square")
    assert hole.kind == "stretch"
    assert _rel(hole.value, T20) <= VALUE_RTOL
    assert_result_consistent(hole)
    squeeze_only = icropt.optimal_icr(shapes.two_parts(), 20, rings=(2, 2), mode="squeeze")
    assert squeeze_only.value == 0.0


def test_ring_orientation_and_start():
    """Exterior counter-clockwise, holes clockwise, arc length from the first input vertex."""
    g = shapes.letter_o(12)
    obj = icropt.grasp_object(g)
    for ring, lr in zip(obj.rings, [g.exterior, *g.interiors], strict=True):
        x, y = ring.vertices.T
        area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
        assert (area > 0) == (ring.kind == "exterior")
        assert np.array_equal(ring.vertices[0], np.asarray(lr.coords[0]))
        assert ring.length == pytest.approx(lr.length, rel=1e-12)


# ---------------------------------------------------------------- graspable_set


def _sample_g_check(geometry, deg, rings, n=4000, seed=0):
    """Points of [0, L) x [0, L') are in G exactly when they are force closure."""
    obj = icropt.grasp_object(geometry)
    g = icropt.graspable_set(geometry, deg, rings=rings)
    r1, r2 = (obj.rings[k] for k in rings)
    rng = np.random.default_rng(seed)
    u = rng.uniform(0, r1.length, n)
    v = rng.uniform(0, r2.length, n)
    p1, n1 = r1.point_at(u)
    p2, n2 = r2.point_at(v)
    fc = wrench_force_closure(p1, n1, p2, n2, np.deg2rad(deg))
    pts = shapely.points(u, v)
    inside = shapely.contains(g, pts) if not g.is_empty else np.zeros(n, dtype=bool)
    far = shapely.distance(g.boundary, pts) > 1e-9 * obj.scale if not g.is_empty else True
    far = far & (np.abs(u - v) > 0)
    assert np.array_equal(inside[far], fc[far])
    return g, fc


def test_graspable_set_rectangle():
    g, fc = _sample_g_check(RECT_2x1, 20.0, (0, 0))
    assert g.geom_type in ("Polygon", "MultiPolygon")
    minx, miny, maxx, maxy = g.bounds
    assert 0.0 <= minx and 0.0 <= miny and maxx <= 6.0 and maxy <= 6.0
    # short edges: band of width 2 tan20 in a unit square; long edges: band tan20 in 2 x 2;
    # each ordered pair once
    want = 2 * (1 - (1 - 2 * T20) ** 2) + 2 * (4 - (2 - T20) ** 2)
    assert g.area == pytest.approx(want, rel=1e-9)
    # symmetric about u = u'
    mirror = shapely.transform(g, lambda c: c[:, ::-1])
    assert g.symmetric_difference(mirror).area <= 1e-9 * g.area
    assert fc.any()


@pytest.mark.parametrize(
    ("name", "rings"),
    [("two_parts", (0, 1)), ("two_parts", (1, 2)), ("letter_o", (0, 1)), ("star", (0, 0))],
)
def test_graspable_set_bounds_and_membership(name, rings):
    geometry = {
        "two_parts": shapes.two_parts(),
        "letter_o": shapes.letter_o(16),
        "star": shapes.star(9, seed=8, r_min=0.3),
    }[name]
    g, _ = _sample_g_check(geometry, 25.0, rings)
    obj = icropt.grasp_object(geometry)
    L1, L2 = (obj.rings[k].length for k in rings)
    minx, miny, maxx, maxy = g.bounds
    assert 0.0 <= minx and 0.0 <= miny
    assert maxx <= L1 * (1 + 1e-12) and maxy <= L2 * (1 + 1e-12)
    assert isinstance(g, (Polygon, MultiPolygon))
    # the optimum of that pair is a rectangle inside G (mod the periods)
    res = icropt.optimal_icr(geometry, 25.0, rings=rings, certify=False)
    x0, y0, x1, y1 = res.rectangle
    box = shapely.box(x0, y0, x1, y1)
    tiles = [
        shapely.transform(g, lambda c, a=a, b=b: c + [a * L1, b * L2])
        for a in range(3)
        for b in range(3)
    ]
    covered = shapely.union_all(tiles).buffer(1e-9 * obj.scale)
    assert covered.contains(box)


def test_graspable_set_empty_and_options():
    g = icropt.graspable_set(shapes.triangle(), 20.0)
    assert g.is_empty
    a = icropt.graspable_set(RECT_2x1, mu=T20)
    b = icropt.graspable_set(RECT_2x1, 20.0)
    assert a.symmetric_difference(b).area <= 1e-9 * b.area
    assert icropt.graspable_set(RECT_2x1, 20.0, mode="stretch").is_empty
    sq = icropt.graspable_set(RECT_2x1, 20.0, mode="squeeze")
    assert sq.area == pytest.approx(b.area, rel=1e-12)


# ---------------------------------------------------------------- grasp_margin


def test_grasp_margin_rectangle_centred():
    # fingers at mid-height of the short edges: each may move by r with 2 r < 2 tan 20
    r = icropt.grasp_margin(RECT_2x1, (2, 0.5), (0, 0.5), half_angle_deg=20)
    assert _rel(r, 0.5 * min(2 * T20, 1.0)) <= VALUE_RTOL
    assert _rel(r, 0.3639702342662) <= 1e-12


@pytest.mark.parametrize(
    ("c1", "c2", "deg", "want"),
    [
        ((2, 0.2), (0, 0.9), 20.0, T20 - 0.35),  # off centre: 2 r = 2 tan20 - 0.7
        ((2, 0.1), (0, 0.1), 20.0, 0.1),  # capped by the corner
        ((1, 0), (1, 1), 20.0, 0.5 * T20),  # long edges, separation 1
        ((1, 0), (1, 1), 30.0, 0.5 * np.tan(np.deg2rad(30))),
        ((2, 0.5), (0, 0.5), 40.0, 0.5),  # whole short edges
    ],
)
def test_grasp_margin_rectangle_cases(c1, c2, deg, want):
    r = icropt.grasp_margin(RECT_2x1, c1, c2, half_angle_deg=deg)
    assert _rel(r, want) <= VALUE_RTOL


@pytest.mark.parametrize(
    ("c1", "c2"),
    [
        ((2, 0.5), (1, 1)),  # perpendicular edges
        ((2, 0.1), (0, 0.95)),  # heights differ by more than 2 tan 20
        ((2, 0.5), (2, 0.7)),  # same edge
        ((2, 0.5), (2, 0.5)),  # same point
        ((1, 0), (1.5, 0)),
    ],
)
def test_grasp_margin_not_force_closure(c1, c2):
    assert icropt.grasp_margin(RECT_2x1, c1, c2, half_angle_deg=20) == 0.0


def test_grasp_margin_symmetric_and_mu():
    g = shapes.star(9, seed=8, r_min=0.3)
    obj = icropt.grasp_object(g)
    ring = obj.rings[0]
    rng = np.random.default_rng(3)
    s = rng.uniform(0, ring.length, (30, 2))
    for s1, s2 in s:
        p1 = ring.point_at(s1)[0][0]
        p2 = ring.point_at(s2)[0][0]
        a = icropt.grasp_margin(g, p1, p2, 25.0)
        b = icropt.grasp_margin(g, p2, p1, 25.0)
        c = icropt.grasp_margin(g, p1, p2, mu=float(np.tan(np.deg2rad(25.0))))
        assert a == b
        assert _rel(c, a) <= VALUE_RTOL if a else c == 0.0


def _margin_brute_force(geometry, ring1, ring2, s1, s2, r, alpha, grid=81, edge=2001):
    """(all in at 0.999 r, some out at 1.01 r): the squares sampled with the wrench test."""

    def samples(h, n, m):
        t = np.linspace(-h, h, n)
        du, dv = np.meshgrid(t, t, indexing="ij")
        du, dv = du.ravel(), dv.ravel()
        e = np.linspace(-h, h, m)
        one = np.full(m, h)
        du = np.concatenate([du, e, e, one, -one])
        dv = np.concatenate([dv, one, -one, e, e])
        p1, n1 = ring1.point_at(s1 + du)
        p2, n2 = ring2.point_at(s2 + dv)
        return wrench_force_closure(p1, n1, p2, n2, alpha)

    inside = samples(0.999 * r, grid, edge)
    outside = samples(1.01 * r, grid, edge)
    return bool(inside.all()), bool((~outside).any())


@pytest.mark.parametrize("seed", range(4))
def test_grasp_margin_brute_force(seed):
    """The margin r: the square of half-side 0.999 r is in G, that of 1.01 r is not."""
    g = shapes.star(7, seed=seed, r_min=0.4)
    obj = icropt.grasp_object(g)
    ring = obj.rings[0]
    deg = 25.0
    alpha = np.deg2rad(deg)
    rng = np.random.default_rng(100 + seed)
    found = 0
    for _ in range(400):
        s1, s2 = rng.uniform(0, ring.length, 2)
        p1, n1 = ring.point_at(s1)
        p2, n2 = ring.point_at(s2)
        if not wrench_force_closure(p1, n1, p2, n2, alpha)[0]:
            continue
        r = icropt.grasp_margin(g, p1[0], p2[0], deg)
        if r < 1e-4 * obj.scale:
            continue
        ok_in, fails_out = _margin_brute_force(g, ring, ring, s1, s2, r, alpha)
        assert ok_in, (s1, s2, r)
        assert fails_out, (s1, s2, r)
        found += 1
        if found == 5:
            break
    assert found >= 3


@pytest.mark.parametrize("name", ["star", "letter_a", "two_parts", "ellipse"])
def test_grasp_margin_at_optimal_square_centre(name):
    """At the centre of the optimal square, the margin is half its side (and never more)."""
    g = {
        "star": shapes.star(9, seed=8, r_min=0.3),
        "letter_a": shapes.letter_a(),
        "two_parts": shapes.two_parts(),
        "ellipse": shapes.ellipse(24),
    }[name]
    res = icropt.optimal_icr(g, 25.0, criterion="square", certify=False)
    obj = icropt.grasp_object(g)
    a, b = res.regions
    # the rectangle centred at the regions' midpoints holds the centred square of side value
    side = res.value
    c1 = obj.rings[a.ring].point_at(a.start + 0.5 * a.length)[0][0]
    c2 = obj.rings[b.ring].point_at(b.start + 0.5 * b.length)[0][0]
    r = icropt.grasp_margin(g, c1, c2, 25.0)
    assert _rel(r, 0.5 * side) <= VALUE_RTOL
    # any grasp: 2 r is the side of a square ICR, so at most the optimum
    rng = np.random.default_rng(1)
    for _ in range(20):
        k1, k2 = rng.integers(0, len(obj.rings), 2)
        r1, r2 = obj.rings[k1], obj.rings[k2]
        q1 = r1.point_at(rng.uniform(0, r1.length))[0][0]
        q2 = r2.point_at(rng.uniform(0, r2.length))[0][0]
        m = icropt.grasp_margin(g, q1, q2, 25.0)
        assert 0.0 <= 2 * m <= side * (1 + VALUE_RTOL) + 1e-12


def test_grasp_margin_point_must_be_on_boundary():
    g = shapes.letter_a()
    with pytest.raises(ParameterError, match="not on the object's boundary"):
        icropt.grasp_margin(g, (2.0, 4.0), (1.0, 0.0), 20.0)
    # points on the hole's boundary are fine
    r = icropt.grasp_margin(g, (2.0, 2.0), (2.0, 5.0), 20.0)
    assert r >= 0.0
    assert Point(2.0, 2.0).distance(g.boundary) == 0.0


# ---------------------------------------------------------------- paths


def test_path_like_is_read_as_a_file(tmp_path):
    import pathlib

    path = tmp_path / "rect.wkt"
    path.write_text(RECT_2x1 + "\n", encoding="utf-8")
    want = icropt.optimal_icr(RECT_2x1)

    class Fspath:  # any os.PathLike, not only pathlib
        def __fspath__(self):
            return str(path)

    for p in (path, pathlib.PurePath(path), Fspath()):
        got = icropt.optimal_icr(p)
        assert got.value == want.value and got.kind == want.kind
    assert icropt.top_icrs(path, k=1)[0].value == want.value
    assert icropt.graspable_set(path).area == icropt.graspable_set(RECT_2x1).area
    assert icropt.load_geometry(path).equals(icropt.load_geometry(RECT_2x1))


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("examples/letter-a.wkt", r"looks like a file path \(that file exists\).*pathlib\.Path"),
        ("letter-a.wkt", r"'letter-a\.wkt' is not WKT or JSON but looks like a file path: "),
        ("C:\\parts\\a.dxf", "looks like a file path"),
        ("example:letter-a", r"names a bundled example: pass icropt\.shapes\.example\('letter-a"),
    ],
)
def test_path_looking_string_says_so(text, match, monkeypatch):
    import pathlib

    monkeypatch.chdir(pathlib.Path(__file__).resolve().parents[1])
    with pytest.raises(icropt.errors.ParseError, match=match):
        icropt.optimal_icr(text)


@pytest.mark.parametrize("text", ["POLYGN ((0 0, 1 0, 1 1))", "hello", '{"exterior": 3}'])
def test_text_that_is_no_path_keeps_its_message(text):
    with pytest.raises(icropt.errors.ParseError) as info:
        icropt.optimal_icr(text)
    assert "file path" not in str(info.value)
