"""Tests of icropt.reach: the boundary a disc fingertip of radius R can touch.

Exact extents on objects whose answer is known in closed form (notches, combs,
reflex vertices of any angle, holes, parts close together, a 5000-vertex
staircase), an independent disc test (shapely distances from sampled
fingertip centres, no code shared with icropt.reach) on many objects and on
hypothesis-generated ones, invariance under rigid motions, and the interface's
conventions and errors.
"""

from __future__ import annotations

import dataclasses
import doctest
import re
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import MultiPolygon, Polygon
from support import U_SHAPE, random_polygon_with_holes

import icropt
from icropt import reach, shapes
from icropt.errors import ParameterError
from icropt.reach import reachable_intervals, unreachable_intervals

# ---------------------------------------------------------------- tolerances
#: Interval ends known in closed form versus computed (times the object's scale).
EXACT_ATOL = 1e-9
#: Interval ends of a moved copy of an object (times the object's scale).
INVARIANCE_ATOL = 1e-9
#: Disc test: samples this close to an interval end (times scale) are not judged.
JUDGE_END_RTOL = 1e-9
#: Disc test: a disc overlapping the object by at most this (times scale) touches it.
JUDGE_TOUCH_RTOL = 1e-13
#: Disc test: a disc overlapping by more than this (times scale) is blocked; between
#: the two the sample is not judged.
JUDGE_BLOCK_RTOL = 1e-9
#: Disc test: fraction of samples that must be judged.
JUDGED_FRACTION = 0.9


# ---------------------------------------------------------------- shapes
def comb(n_teeth: int, tooth: float, slot: float, depth: float, base: float = 1.0) -> Polygon:
    """A comb: a base of height ``base`` with ``n_teeth`` teeth of height ``depth``.

    The vertices run counter-clockwise from (0, 0); the slots (width ``slot``)
    lie between the teeth (width ``tooth``).
    """
    xs = np.arange(n_teeth) * (tooth + slot)
    width = xs[-1] + tooth
    top = base + depth
    pts = [(0.0, 0.0), (width, 0.0)]
    for k in range(n_teeth - 1, -1, -1):
        pts += [(xs[k] + tooth, top), (xs[k], top)]
        if k > 0:
            pts += [(xs[k], base), (xs[k] - slot, base)]
    return Polygon(pts)


def staircase(m: int) -> Polygon:
    """Unit steps from (m, 0) up to (0, m): 2 m + 2 vertices, m - 1 reflex ones."""
    pts = [(0.0, 0.0), (float(m), 0.0)]
    for k in range(m):
        pts += [(m - k, k + 1.0), (m - k - 1.0, k + 1.0)]
    return Polygon(pts)


def vertex_arcs(poly: Polygon) -> np.ndarray:
    """Arc length at each vertex of a counter-clockwise exterior, from its first vertex."""
    v = np.asarray(poly.exterior.coords)
    return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(v, axis=0).T))])


def reflex_vertices(poly: Polygon) -> np.ndarray:
    """Indices of the reflex vertices of a counter-clockwise exterior."""
    v = np.asarray(poly.exterior.coords)[:-1]
    a, b = v - np.roll(v, 1, axis=0), np.roll(v, -1, axis=0) - v
    return np.flatnonzero(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0] < 0)


def close_parts(gap: float = 0.1, shift: float = 0.5) -> MultiPolygon:
    """Unit squares [0, 1]^2 and [1 + gap, 2 + gap] x [shift, 1 + shift]."""
    a = Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    return MultiPolygon([a, affinity.translate(a, 1 + gap, shift)])


def tip_over_square(gap: float) -> MultiPolygon:
    """The unit square and a right-angled tip pointing down at its top edge from ``gap`` above."""
    tip = Polygon([(0.5, 1 + gap), (1.5, 2 + gap), (-0.5, 2 + gap)])
    return MultiPolygon([Polygon([(0, 0), (1, 0), (1, 1), (0, 1)]), tip])


def square_with_hole(side: float) -> Polygon:
    """A 4 x 4 square with a centred square hole of the given side."""
    h = side / 2
    hole = [(2 - h, 2 - h), (2 - h, 2 + h), (2 + h, 2 + h), (2 + h, 2 - h)]
    return Polygon([(0, 0), (4, 0), (4, 4), (0, 4)], [hole])


def oracle_objects() -> dict:
    """Objects for the disc test: stars, letters, combs, holes, several parts."""
    return {
        "star-40": shapes.star(40, seed=3, r_min=0.3),
        "star-300": shapes.star(300, seed=1),
        "letter-a": shapes.letter_a(),
        "letter-o": shapes.letter_o(24),
        "two-parts": shapes.two_parts(),
        "comb": comb(5, 0.6, 0.25, 1.3),
        "comb-wide": comb(3, 0.3, 0.9, 0.5, base=0.2),
        "holes": random_polygon_with_holes(2, n_outer=20, n_holes=3),
        "close-parts": MultiPolygon(
            [shapes.star(12, seed=5, r_min=0.6), affinity.translate(shapes.letter_a(), 2.05, -2)]
        ),
        "staircase": staircase(30),
    }


# ---------------------------------------------------------------- helpers
def frame_geometry(obj: icropt.GraspObject) -> Polygon | MultiPolygon:
    """The object rebuilt from its rings, in the rings' own frame."""
    parts: dict[int, list] = {}
    for ring in obj.rings:
        parts.setdefault(ring.polygon, []).append(np.asarray(ring.vertices))
    polys = [Polygon(rings[0], rings[1:]) for rings in parts.values()]
    return polys[0] if len(polys) == 1 else MultiPolygon(polys)


def inside(intervals: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Whether each arc length ``s`` lies in one of the closed intervals."""
    return np.any((s[:, None] >= intervals[:, 0]) & (s[:, None] <= intervals[:, 1]), axis=1)


def near_end(intervals: np.ndarray, s: np.ndarray, tol: float) -> np.ndarray:
    """Whether each arc length ``s`` lies within ``tol`` of an interval's end."""
    ends = intervals.ravel()
    return np.any(np.abs(s[:, None] - ends) <= tol, axis=1)


def disc_test(geom, radius: float, seed: int = 0, per_edge: int = 10):
    """Judge sampled contacts with shapely distances; return (mismatches, judged, total).

    On every edge ``per_edge`` random points (plus a uniform sweep over the
    ring) are placed, the fingertip's centre is put at ``radius`` along the
    edge's outward normal (computed here from the vertices), and the contact
    is reachable when the centre is at distance >= radius from the object.
    """
    obj = icropt.grasp_object(geom)
    body = frame_geometry(obj)
    shapely.prepare(body)
    rng = np.random.default_rng(seed)
    found = reachable_intervals(obj, radius)
    touch, block = JUDGE_TOUCH_RTOL * obj.scale, JUDGE_BLOCK_RTOL * obj.scale
    mismatches = judged = total = 0
    for ring, intervals in zip(obj.rings, found, strict=True):
        v = np.asarray(ring.vertices)
        w = np.roll(v, -1, axis=0) - v
        lengths = np.hypot(w[:, 0], w[:, 1])
        arcs = np.concatenate([[0.0], np.cumsum(lengths)])
        n = len(v)
        sweep = np.linspace(0, arcs[-1], 400, endpoint=False)
        swept = np.searchsorted(arcs, sweep, "right") - 1
        edge = np.concatenate([np.repeat(np.arange(n), per_edge), swept])
        t = np.concatenate(
            [rng.uniform(0, 1, n * per_edge), (sweep - arcs[swept]) / lengths[swept]]
        )
        s = arcs[edge] + t * lengths[edge]
        outward = np.column_stack([w[:, 1], -w[:, 0]]) / lengths[:, None]  # material on the left
        centres = v[edge] + t[:, None] * w[edge] + radius * outward[edge]
        d = shapely.distance(shapely.points(centres), body)
        truth = d >= radius - touch
        unsure = (d < radius - touch) & (d >= radius - block)
        unsure |= near_end(intervals, s, JUDGE_END_RTOL * obj.scale)
        claim = inside(intervals, s)
        mismatches += int(np.sum(truth[~unsure] != claim[~unsure]))
        judged += int(np.sum(~unsure))
        total += len(s)
    return mismatches, judged, total


def assert_disc_test(geom, radius: float, seed: int = 0) -> None:
    mismatches, judged, total = disc_test(geom, radius, seed)
    assert mismatches == 0, f"{mismatches} of {judged} judged contacts disagree"
    assert judged >= JUDGED_FRACTION * total


def assert_ends(actual: np.ndarray, expected, geom) -> None:
    """Interval ends agree to EXACT_ATOL times the object's scale."""
    atol = EXACT_ATOL * icropt.grasp_object(geom).scale
    np.testing.assert_allclose(actual, np.reshape(expected, (-1, 2)), rtol=0, atol=atol)


def reachable_length(geom, radius: float) -> float:
    return float(sum(np.sum(a[:, 1] - a[:, 0]) for a in reachable_intervals(geom, radius)))


# ---------------------------------------------------------------- simple cases
@pytest.mark.parametrize("name", list(oracle_objects()))
def test_radius_zero_gives_whole_rings(name):
    obj = icropt.grasp_object(oracle_objects()[name])
    for ring, r, u in zip(
        obj.rings, reachable_intervals(obj, 0.0), unreachable_intervals(obj, 0), strict=True
    ):
        np.testing.assert_array_equal(r, [[0.0, ring.length]])
        assert u.shape == (0, 2)


def test_radius_below_tolerance_is_a_point_finger():
    obj = icropt.grasp_object(U_SHAPE)
    tiny = 0.5 * reach.REACH_RTOL * obj.scale
    np.testing.assert_array_equal(reachable_intervals(obj, tiny)[0], [[0.0, 12.0]])


@pytest.mark.parametrize(
    "geom",
    [shapes.rectangle(), shapes.triangle(), shapes.regular_polygon(7), shapes.ellipse(250)],
    ids=["rectangle", "triangle", "heptagon", "ellipse-250"],
)
@pytest.mark.parametrize("factor", [1e-3, 0.1, 1.0, 100.0])
def test_convex_polygons_are_reachable_everywhere(geom, factor):
    obj = icropt.grasp_object(geom)
    (r,) = reachable_intervals(obj, factor * obj.scale)
    np.testing.assert_array_equal(r, [[0.0, obj.rings[0].length]])


def test_collinear_vertices_lose_nothing():
    square = [(0, 0), (0.5, 0), (1, 0), (1, 1 / 3), (1, 1), (0, 1), (0, 0.7)]
    (r,) = reachable_intervals(square, 0.3)
    np.testing.assert_array_equal(r, [[0.0, 4.0]])


def test_accepts_any_object_input():
    wkt = reachable_intervals(U_SHAPE, 0.25)
    obj = reachable_intervals(icropt.grasp_object(U_SHAPE), 0.25)
    np.testing.assert_array_equal(wkt[0], obj[0])


# ---------------------------------------------------------------- exact extents
@pytest.mark.parametrize("radius", [0.05, 0.25, 0.49])
def test_notch_loses_radius_on_each_side_of_its_reflex_corners(radius):
    # slot walls at arc [6, 7] and [8, 9], bottom [7, 8]; reflex corners at 7 and 8
    expected = [[7 - radius, 7 + radius], [8 - radius, 8 + radius]]
    (u,) = unreachable_intervals(U_SHAPE, radius)
    assert_ends(u, expected, U_SHAPE)
    (r,) = reachable_intervals(U_SHAPE, radius)
    assert_ends(r, [[0, 7 - radius], [7 + radius, 8 - radius], [8 + radius, 12]], U_SHAPE)


@pytest.mark.parametrize("radius", [0.51, 0.9, 3.0, 1e3])
def test_notch_narrower_than_the_disc_is_lost(radius):
    (u,) = unreachable_intervals(U_SHAPE, radius)
    assert_ends(u, [[6.0, 9.0]], U_SHAPE)


def comb_slots(poly: Polygon) -> np.ndarray:
    """Per slot the arc lengths of its top-right, bottom-right, bottom-left, top-left corners."""
    arcs = vertex_arcs(poly)
    # vertices: (0, 0), (W, 0), then per tooth from the right: 2 top corners, and
    # before every tooth but the last, the slot's 2 bottom corners
    n_teeth = (len(arcs) - 1 + 2) // 4
    first = 3 + 4 * np.arange(n_teeth - 1)
    return np.column_stack([arcs[first], arcs[first + 1], arcs[first + 2], arcs[first + 3]])


@pytest.mark.parametrize(("slot", "radius"), [(0.25, 0.2), (0.25, 0.6), (0.5, 0.3)])
def test_comb_slots_narrower_than_the_disc_are_lost(slot, radius):
    poly = comb(5, 0.6, slot, 1.3)
    slots = comb_slots(poly)
    (u,) = unreachable_intervals(poly, radius)
    assert_ends(u, slots[:, [0, 3]], poly)
    # the outer faces (base, sides and tooth tops) stay reachable
    (r,) = reachable_intervals(poly, radius)
    assert len(r) == len(slots) + 1
    assert_ends(r[:1], [0.0, slots[0, 0]], poly)


@pytest.mark.parametrize(("slot", "radius"), [(0.25, 0.1), (0.9, 0.3), (0.9, 0.449)])
def test_comb_walls_of_wide_slots_are_lost_only_near_the_bottom(slot, radius):
    poly = comb(4, 0.5, slot, 1.0)
    slots = comb_slots(poly)
    corners = slots[:, [1, 2]].ravel()  # the reflex corners of 90 degrees
    (u,) = unreachable_intervals(poly, radius)
    assert_ends(u, np.column_stack([corners - radius, corners + radius]), poly)


@pytest.mark.parametrize("angle", [0.0, 17.0, 90.0, 123.0])
def test_slot_exactly_as_wide_as_the_disc(angle):
    # the disc touches both walls and the bottom at once: the walls are reachable down
    # to R from the bottom, and the single touching position on the bottom is dropped
    poly = affinity.rotate(comb(3, 0.5, 0.5, 1.0), angle, origin=(0, 0))
    slots = comb_slots(comb(3, 0.5, 0.5, 1.0))
    (u,) = unreachable_intervals(poly, 0.25)
    assert_ends(u, np.column_stack([slots[:, 1] - 0.25, slots[:, 2] + 0.25]), poly)


@pytest.mark.parametrize("h", [0.1, 1.0, 2.0])
@pytest.mark.parametrize("radius", [0.05, 0.2])
def test_reflex_vertex_loses_r_tan_half_turn_on_each_side(h, radius):
    # the edges (2, 3) -> (1, 3 - h) -> (0, 3) turn by 2 atan(h) at the reflex vertex
    poly = Polygon([(0, 0), (2, 0), (2, 3), (1, 3 - h), (0, 3)])
    vertex = vertex_arcs(poly)[3]
    extent = radius * np.tan(np.arctan(h))  # R tan(turn / 2) = R h
    (u,) = unreachable_intervals(poly, radius)
    assert_ends(u, [[vertex - extent, vertex + extent]], poly)


def test_hole_narrower_than_the_disc_is_lost_whole():
    obj = icropt.grasp_object(square_with_hole(0.2))
    r = reachable_intervals(obj, 0.15)
    np.testing.assert_array_equal(r[0], [[0.0, 16.0]])
    assert r[1].shape == (0, 2)
    assert_ends(unreachable_intervals(obj, 0.15)[1], [[0, 0.8]], obj)


@pytest.mark.parametrize("radius", [0.1, 0.3])
def test_large_hole_is_lost_only_near_its_corners(radius):
    obj = icropt.grasp_object(square_with_hole(1.0))
    # the hole ring starts at one of its four (reflex) corners: arc 0, 1, 2, 3; length 4
    u = unreachable_intervals(obj, radius)
    assert u[0].shape == (0, 2)
    expected = [[0, radius], [1 - radius, 1 + radius], [2 - radius, 2 + radius]]
    expected += [[3 - radius, 3 + radius], [4 - radius, 4]]
    assert_ends(u[1], expected, obj)


def test_facing_edges_of_close_parts_are_lost():
    # squares [0, 1]^2 and [1.1, 2.1] x [0.5, 1.5], R = 0.2: worked out by hand
    obj = icropt.grasp_object(close_parts(0.1, 0.5))
    u = unreachable_intervals(obj, 0.2)
    assert_ends(u[0], [[1.3, 2.1]], obj)
    assert_ends(u[1], [[0.0, 0.1], [3.3, 4.0]], obj)


def test_a_tip_blocks_through_its_vertex():
    # the square's top edge (arc 2 to 3, x = 3 - s) passes below the tip (0.5, 1.3) at
    # centre height 1.2: blocked by the tip's vertex in the middle and by its edges
    # (45 degrees) farther out, up to |x - 0.5| < R sqrt(2) - (gap - R)
    gap, radius = 0.3, 0.2
    half = radius * np.sqrt(2) - (gap - radius)
    obj = icropt.grasp_object(tip_over_square(gap))
    assert_ends(unreachable_intervals(obj, radius)[0], [[2.5 - half, 2.5 + half]], obj)


def test_parts_farther_apart_than_the_disc_do_not_interact():
    u = unreachable_intervals(close_parts(0.41, 0.5), 0.2)
    assert [a.shape for a in u] == [(0, 2), (0, 2)]


@pytest.mark.parametrize("radius", [0.3, 0.7])
def test_staircase_of_5000_vertices_exact(radius):
    poly = staircase(2499)
    assert len(poly.exterior.coords) - 1 == 5000
    corners = vertex_arcs(poly)[reflex_vertices(poly)]
    assert len(corners) == 2498
    (u,) = unreachable_intervals(poly, radius)
    assert_ends(u, np.column_stack([corners - radius, corners + radius]), poly)


# ---------------------------------------------------------------- independent disc test
@pytest.mark.parametrize("name", list(oracle_objects()))
@pytest.mark.parametrize("factor", [0.003, 0.02, 0.06, 0.2, 0.7])
def test_disc_test_agrees(name, factor):
    geom = oracle_objects()[name]
    assert_disc_test(geom, factor * icropt.grasp_object(geom).scale, seed=7)


def test_disc_test_sees_a_wrong_answer(monkeypatch):
    # the oracle has teeth: dropping the end-point discs must be caught
    def no_disc(mid, eta, radius, tol):
        return np.full(mid.shape, np.inf), np.full(mid.shape, -np.inf)

    monkeypatch.setattr(reach, "_disc", no_disc)
    mismatches, _, _ = disc_test(tip_over_square(0.3), 0.2)
    assert mismatches > 0


@st.composite
def star_polygons(draw):
    n = draw(st.integers(3, 24))
    gaps = np.array(draw(st.lists(st.floats(0.2, 1.0), min_size=n, max_size=n)))
    radii = np.array(draw(st.lists(st.floats(0.15, 1.0), min_size=n, max_size=n)))
    t = 2 * np.pi * np.cumsum(gaps) / gaps.sum()
    return Polygon(np.column_stack([radii * np.cos(t), radii * np.sin(t)]))


@st.composite
def random_combs(draw):
    n = draw(st.integers(2, 5))
    return comb(
        n,
        draw(st.floats(0.05, 1.0)),
        draw(st.floats(0.05, 1.0)),
        draw(st.floats(0.05, 2.0)),
        base=draw(st.floats(0.05, 1.0)),
    )


@settings(derandomize=True, max_examples=100, deadline=None)
@given(geom=st.one_of(star_polygons(), random_combs()), factor=st.floats(1e-3, 0.8))
def test_disc_test_agrees_on_generated_polygons(geom, factor):
    assert_disc_test(geom, factor * icropt.grasp_object(geom).scale)


# ---------------------------------------------------------------- invariance
def moved(geom, angle: float, offset: tuple[float, float], factor: float = 1.0):
    g = affinity.rotate(geom, angle, origin=(0, 0))
    g = affinity.scale(g, factor, factor, origin=(0, 0))
    return affinity.translate(g, *offset)


@pytest.mark.parametrize("name", ["star-40", "comb", "holes", "close-parts", "letter-a"])
@pytest.mark.parametrize(
    ("angle", "offset", "factor"),
    [(0.0, (1e3, -700.0), 1.0), (37.0, (0.0, 0.0), 1.0), (-123.4, (-55.5, 8.0), 1.0),
     (10.0, (3.0, 4.0), 1e-3), (200.0, (0.0, 0.0), 1e4)],
)  # fmt: skip
def test_moving_the_object_does_not_change_the_intervals(name, angle, offset, factor):
    geom = oracle_objects()[name]
    obj = icropt.grasp_object(geom)
    radius = 0.04 * obj.scale
    base = reachable_intervals(obj, radius)
    other = reachable_intervals(moved(geom, angle, offset, factor), radius * factor)
    assert len(other) == len(base)
    for a, b in zip(base, other, strict=True):
        np.testing.assert_allclose(b / factor, a, rtol=0, atol=INVARIANCE_ATOL * obj.scale)


def test_only_the_rings_are_read():
    # rings given in another frame (as a centred object would have them), and no
    # geometry at all: the answer is the same
    obj = icropt.grasp_object(oracle_objects()["close-parts"])
    shift = np.array([-3.25, 1.5])
    rings = tuple(dataclasses.replace(r, vertices=r.vertices + shift) for r in obj.rings)
    other = dataclasses.replace(obj, rings=rings, geometry=None)
    for a, b in zip(reachable_intervals(obj, 0.2), reachable_intervals(other, 0.2), strict=True):
        np.testing.assert_allclose(b, a, rtol=0, atol=INVARIANCE_ATOL * obj.scale)


@pytest.mark.parametrize("name", ["star-300", "holes", "close-parts", "comb"])
@pytest.mark.parametrize("neighbours", [(), (1, 2, 64)])
def test_shortcuts_do_not_change_the_answer(name, neighbours, monkeypatch):
    obj = icropt.grasp_object(oracle_objects()[name])
    radius = 0.05 * obj.scale
    base = unreachable_intervals(obj, radius)
    # other neighbour passes (or none), and tiny blocks of pairs through the index
    monkeypatch.setattr(reach, "_NEIGHBOURS", neighbours)
    monkeypatch.setattr(reach, "PAIR_BLOCK", 7)
    monkeypatch.setattr(reach, "_FIRST_BLOCK_EDGES", 3)
    for a, b in zip(base, unreachable_intervals(obj, radius), strict=True):
        np.testing.assert_allclose(b, a, rtol=0, atol=EXACT_ATOL * obj.scale)


# ---------------------------------------------------------------- conventions
@pytest.mark.parametrize("name", list(oracle_objects()))
@pytest.mark.parametrize("factor", [0.01, 0.1, 0.5])
def test_intervals_follow_the_conventions(name, factor):
    obj = icropt.grasp_object(oracle_objects()[name])
    radius = factor * obj.scale
    reach_, lost = reachable_intervals(obj, radius), unreachable_intervals(obj, radius)
    assert len(reach_) == len(lost) == len(obj.rings)
    for ring, r, u in zip(obj.rings, reach_, lost, strict=True):
        # no reachable sliver, unless it is half of a piece over the ring's start
        size = r[:, 1] - r[:, 0]
        wraps = (r[:, 0] == 0.0) | (r[:, 1] == ring.length)
        assert np.all(wraps | (size > reach.MIN_PIECE_RTOL * obj.scale))
        for a in (r, u):
            assert a.dtype == float and a.ndim == 2 and a.shape[1] == 2
            assert not a.flags.writeable
            assert np.all(a[:, 0] < a[:, 1])
            assert np.all(a[1:, 0] > a[:-1, 1])  # sorted and disjoint
            assert np.all((a >= 0) & (a <= ring.length))
        # complements of each other on [0, L]
        bounds = np.sort(np.concatenate([r.ravel(), u.ravel()]))
        assert bounds[0] == 0.0 and bounds[-1] == ring.length
        np.testing.assert_array_equal(bounds[1:-1:2], bounds[2:-1:2])


@pytest.mark.parametrize("name", ["star-40", "comb", "holes", "letter-a"])
def test_a_larger_disc_reaches_less(name):
    geom = oracle_objects()[name]
    obj = icropt.grasp_object(geom)
    rng = np.random.default_rng(3)
    radii = np.sort(np.append(rng.uniform(0.01, 0.5, 5), 0.001)) * obj.scale
    found = [reachable_intervals(obj, r) for r in radii]
    for small, large in zip(found[:-1], found[1:], strict=True):
        for ring, a, b in zip(obj.rings, small, large, strict=True):
            s = rng.uniform(0, ring.length, 2000)
            assert not np.any(inside(b, s) & ~inside(a, s))
    assert reachable_length(obj, radii[-1]) < reachable_length(obj, radii[0])


@pytest.mark.parametrize(
    "bad",
    [-1.0, -1e-300, 1e101, float("nan"), float("inf"), "0.1", None, True, 1j, np.array([0.1])],
)
def test_bad_radius_is_a_parameter_error_naming_finger_radius(bad):
    with pytest.raises(ParameterError, match="finger_radius"):
        reachable_intervals(U_SHAPE, bad)
    with pytest.raises(ParameterError, match="finger_radius"):
        unreachable_intervals(U_SHAPE, bad)


@pytest.mark.parametrize("good", [0, 1, np.float32(0.25), np.int64(2), 0.25])
def test_radius_may_be_any_real_number(good):
    (r,) = reachable_intervals(U_SHAPE, good)
    assert r[0, 0] == 0.0 and r[-1, 1] == 12.0


# ---------------------------------------------------------------- documentation
def test_algorithms_page_examples_run():
    page = Path(__file__).resolve().parent.parent / "docs" / "algorithms.md"
    text = page.read_text()
    section = text[text.index("Reachable boundary for a disc fingertip") :]
    section = re.split(r"\n## ", section)[0]
    test = doctest.DocTestParser().get_doctest(section, {}, "reach-section", str(page), 0)
    assert test.examples, "the section has no examples"
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    assert runner.failures == 0
