"""Tests of icropt.geometry: rings, their orientation and arc-length parametrisation."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from support import (
    EXACT_RTOL,
    PROBE_RTOL,
    objects_with_holes,
    random_polygon_with_holes,
    shoelace_area,
)

import icropt
from icropt import shapes
from icropt.errors import ParameterError

SHELL_CCW = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)]
HOLE_CW = [(1.0, 1.0), (1.0, 2.0), (2.0, 2.0), (2.0, 1.0)]


def all_objects() -> list:
    objs = list(objects_with_holes().values())
    objs += [shapes.rectangle(), shapes.triangle(), shapes.star(9, seed=4, r_min=0.3)]
    return objs


def rings_of(geom):
    return icropt.grasp_object(geom).rings


# ---------------------------------------------------------------- orientation


@pytest.mark.parametrize("reverse_shell", [False, True])
@pytest.mark.parametrize("reverse_hole", [False, True])
def test_orientation_is_normalised(reverse_shell, reverse_hole):
    shell = SHELL_CCW[::-1] if reverse_shell else SHELL_CCW
    hole = HOLE_CW[::-1] if reverse_hole else HOLE_CW
    ext, h = rings_of(Polygon(shell, [hole]))
    assert shoelace_area(ext.vertices) == pytest.approx(12.0, rel=EXACT_RTOL)
    assert shoelace_area(h.vertices) == pytest.approx(-1.0, rel=EXACT_RTOL)
    assert (ext.kind, h.kind) == ("exterior", "hole")


@pytest.mark.parametrize("index", range(9))
def test_orientation_of_every_ring(index):
    obj = icropt.grasp_object(all_objects()[index])
    for ring in obj.rings:
        area = shoelace_area(ring.vertices)
        assert (area > 0) == (ring.kind == "exterior")


@pytest.mark.parametrize("reverse", [False, True])
def test_first_vertex_is_arc_origin_when_reversed(reverse):
    shell = [(1.0, 0.0), (3.0, 0.0), (3.0, 2.0), (0.0, 2.0), (0.0, 1.0)]
    hole = [(1.0, 0.5), (1.0, 1.5), (2.0, 1.5), (2.5, 0.5)]  # clockwise
    if reverse:
        shell = [shell[0], *shell[:0:-1]]  # clockwise, same first vertex
        hole = [hole[0], *hole[:0:-1]]  # counter-clockwise, same first vertex
    ext, h = rings_of(Polygon(shell, [hole]))
    # whichever way it was given, the ring is the counter-clockwise (clockwise) one from v0
    np.testing.assert_array_equal(
        ext.vertices, [(1.0, 0.0), (3.0, 0.0), (3.0, 2.0), (0.0, 2.0), (0.0, 1.0)]
    )
    np.testing.assert_array_equal(h.vertices, [(1.0, 0.5), (1.0, 1.5), (2.0, 1.5), (2.5, 0.5)])
    for ring, origin in ((ext, (1.0, 0.0)), (h, (1.0, 0.5))):
        p, _ = ring.point_at(0.0)
        np.testing.assert_array_equal(p[0], origin)
        assert ring.arc[0] == 0.0


def test_array_input_clockwise():
    (ring,) = rings_of(np.array([(0.0, 0.0), (0.0, 1.0), (2.0, 1.0), (2.0, 0.0)]))
    np.testing.assert_array_equal(ring.vertices, [(0, 0), (2, 0), (2, 1), (0, 1)])


# ---------------------------------------------------------------- ring numbering


def test_ring_numbering_in_shapely_order():
    p0 = Polygon(
        [(0, 0), (10, 0), (10, 10), (0, 10)],
        [[(1, 1), (1, 3), (3, 3), (3, 1)], [(6, 6), (8, 6), (8, 8), (6, 8)]],
    )
    p1 = Polygon([(20, 0), (30, 0), (30, 5), (20, 5)], [[(22, 1), (22, 2), (23, 2)]])
    p2 = Polygon([(40, 0), (41, 0), (40, 1)])
    geom = MultiPolygon([p0, p1, p2])
    obj = icropt.grasp_object(geom)
    expected = [
        (0, "exterior", p0.exterior),
        (0, "hole", p0.interiors[0]),
        (0, "hole", p0.interiors[1]),
        (1, "exterior", p1.exterior),
        (1, "hole", p1.interiors[0]),
        (2, "exterior", p2.exterior),
    ]
    assert len(obj.rings) == len(expected)
    for k, (ring, (poly, kind, lr)) in enumerate(zip(obj.rings, expected, strict=True)):
        assert (ring.index, ring.polygon, ring.kind) == (k, poly, kind)
        given_coords = np.asarray(lr.coords)[:-1]
        # same vertex set, same first vertex
        assert sorted(map(tuple, ring.vertices)) == sorted(map(tuple, given_coords))
        np.testing.assert_array_equal(ring.vertices[0], given_coords[0])
    assert obj.ring_pairs() == [(a, b) for a in range(6) for b in range(a, 6)]
    assert obj.n_vertices == 4 + 4 + 4 + 4 + 3 + 3


def test_two_parts_numbering():
    obj = icropt.grasp_object(shapes.two_parts())
    assert [(r.polygon, r.kind) for r in obj.rings] == [
        (0, "exterior"),
        (1, "exterior"),
        (1, "hole"),
    ]
    assert [r.length for r in obj.rings] == pytest.approx([6.0, 8.0, 4.0], rel=EXACT_RTOL)


# ---------------------------------------------------------------- cleaning


def test_repeated_vertices_dropped_collinear_kept():
    coords = [(0, 0), (1, 0), (1, 0), (2, 0), (2, 1), (2, 1), (2, 1), (1, 1), (0, 1), (0, 0)]
    (ring,) = rings_of(Polygon(coords))
    np.testing.assert_array_equal(ring.vertices, [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (0, 1)])
    assert ring.n == 6
    assert np.all(ring.edge_lengths > 0)
    # the collinear vertices are edges of their own, with the same direction
    np.testing.assert_allclose(ring.tangents[0], ring.tangents[1])
    np.testing.assert_allclose(ring.edge_lengths, [1, 1, 1, 1, 1, 1])


def test_near_duplicate_vertices_dropped():
    eps = 1e-14  # far below DUPLICATE_VERTEX_RTOL * scale
    coords = [(0, 0), (2 - eps, 0), (2, 0), (2, 1), (0, 1), (0, eps)]
    (ring,) = rings_of(Polygon(coords))
    assert ring.n == 4
    np.testing.assert_allclose(ring.vertices, [(0, 0), (2, 0), (2, 1), (0, 1)], atol=1e-13)
    np.testing.assert_allclose(ring.length, 6.0, rtol=1e-12)


def test_repeated_vertex_in_hole_dropped():
    hole = [(1, 1), (1, 2), (1, 2), (2, 2), (2, 1)]
    _, h = rings_of(Polygon(SHELL_CCW, [hole]))
    np.testing.assert_array_equal(h.vertices, [(1, 1), (1, 2), (2, 2), (2, 1)])


# ---------------------------------------------------------------- arc length, tangents, normals


@pytest.mark.parametrize("index", range(9))
def test_arc_tangents_normals(index):
    geom = all_objects()[index]
    obj = icropt.grasp_object(geom)
    minx, miny, maxx, maxy = obj.geometry.bounds
    assert obj.scale == pytest.approx(np.hypot(maxx - minx, maxy - miny), rel=EXACT_RTOL)
    tol = EXACT_RTOL * obj.scale
    for ring in obj.rings:
        v = np.asarray(ring.vertices)
        edges = np.roll(v, -1, axis=0) - v
        lengths = np.hypot(edges[:, 0], edges[:, 1])
        np.testing.assert_allclose(ring.edge_lengths, lengths, rtol=0, atol=tol)
        assert ring.arc.shape == (ring.n + 1,)
        assert ring.arc[0] == 0.0
        np.testing.assert_allclose(np.diff(ring.arc), lengths, rtol=0, atol=tol)
        assert ring.length == pytest.approx(ring.as_linestring().length, rel=EXACT_RTOL)
        np.testing.assert_allclose(ring.tangents, edges / lengths[:, None], atol=EXACT_RTOL)
        np.testing.assert_allclose(np.hypot(*ring.normals.T), 1.0, atol=EXACT_RTOL)
        # normal = tangent turned a quarter turn counter-clockwise
        np.testing.assert_allclose(ring.normals[:, 0], -ring.tangents[:, 1], atol=EXACT_RTOL)
        np.testing.assert_allclose(ring.normals[:, 1], ring.tangents[:, 0], atol=EXACT_RTOL)
        # normals point into the material
        mid = v + 0.5 * edges
        eps = PROBE_RTOL * obj.scale
        inside = shapely.contains_xy(obj.geometry, *(mid + eps * ring.normals).T)
        outside = shapely.contains_xy(obj.geometry, *(mid - eps * ring.normals).T)
        assert inside.all(), f"ring {ring.index}: normals of edges {np.flatnonzero(~inside)}"
        assert not outside.any()


def test_rectangle_normals():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    np.testing.assert_allclose(ring.normals, [(0, 1), (-1, 0), (0, -1), (1, 0)], atol=1e-15)
    np.testing.assert_allclose(ring.arc, [0, 2, 3, 5, 6])


def test_hole_normals_point_away_from_the_hole():
    _, h = rings_of(Polygon(SHELL_CCW, [HOLE_CW]))
    # hole (1,1)->(1,2)->(2,2)->(2,1): its first edge is the hole's left side
    np.testing.assert_allclose(h.normals, [(-1, 0), (0, 1), (1, 0), (0, -1)], atol=1e-15)


def test_rings_are_read_only():
    (ring,) = rings_of(shapes.rectangle())
    for a in (ring.vertices, ring.arc, ring.normals, ring.tangents, ring.edge_lengths):
        with pytest.raises(ValueError):
            a[0] = 0


# ---------------------------------------------------------------- point_at, edge_at


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_point_at_matches_shapely_interpolation(seed):
    rng = np.random.default_rng(seed)
    obj = icropt.grasp_object(random_polygon_with_holes(seed, n_holes=2))
    for ring in obj.rings:
        s = rng.uniform(0, ring.length, 200)
        pts, nrm = ring.point_at(s)
        assert pts.shape == (200, 2) and nrm.shape == (200, 2)
        line = LineString(np.vstack([ring.vertices, ring.vertices[:1]]))
        ref = shapely.get_coordinates(shapely.line_interpolate_point(line, s))
        np.testing.assert_allclose(pts, ref, rtol=0, atol=1e-12 * obj.scale)
        np.testing.assert_array_equal(nrm, ring.normals[ring.edge_at(s)])
        # periodic in the ring length
        for k in (-2, -1, 1, 3):
            pk, nk = ring.point_at(s + k * ring.length)
            np.testing.assert_allclose(pk, pts, rtol=0, atol=1e-12 * obj.scale)
            np.testing.assert_array_equal(nk, nrm)


def test_point_at_on_edges_and_vertices():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    pts, nrm = ring.point_at(np.array([0.0, 0.5, 2.0, 2.25, 3.0, 4.0, 5.0, 5.5, 6.0, -0.5]))
    np.testing.assert_allclose(
        pts,
        [(0, 0), (0.5, 0), (2, 0), (2, 0.25), (2, 1), (1, 1), (0, 1), (0, 0.5), (0, 0), (0, 0.5)],
        atol=1e-15,
    )
    # a vertex belongs to the edge starting there
    np.testing.assert_array_equal(
        ring.edge_at(np.array([0.0, 2.0, 3.0, 5.0, 6.0])), [0, 1, 2, 3, 0]
    )
    np.testing.assert_allclose(nrm[2], (-1, 0))
    pt, _ = ring.point_at(1.0)  # scalar input
    assert pt.shape == (1, 2)


@settings(max_examples=200, deadline=None, database=None)
@given(st.floats(-50.0, 50.0, allow_nan=False))
def test_edge_at_brackets_the_arc_length(s):
    obj = icropt.grasp_object(random_polygon_with_holes(3))
    ring = obj.rings[0]
    i = int(ring.edge_at(np.array([s]))[0])
    assert 0 <= i < ring.n
    r = np.mod(s, ring.length)
    if r < ring.length:  # mod may round up to L for tiny negative s
        assert ring.arc[i] <= r < ring.arc[i + 1]
    else:
        assert i == ring.n - 1


def test_edge_at_vectorised():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    s = np.array([[0.1, 2.1], [3.1, 5.1]])
    np.testing.assert_array_equal(ring.edge_at(s), [[0, 1], [2, 3]])


# ---------------------------------------------------------------- path


def expected_path(ring, start, length):
    """Independent construction: end points and the unrolled vertices strictly between."""
    L = ring.length
    pts = [ring.point_at(start)[0][0]]
    k = np.floor(start / L) - 1
    while k * L <= start + length:
        for a, v in zip(ring.arc[:-1], ring.vertices, strict=True):
            if start < a + k * L < start + length:
                pts.append(np.asarray(v))
        k += 1
    pts.append(ring.point_at(start + length)[0][0])
    return np.array(pts)


def check_path(ring, start, length, tol):
    path = ring.path(start, length)
    exp = expected_path(ring, start, length)
    assert path.shape == exp.shape, (path, exp)
    np.testing.assert_allclose(path, exp, rtol=0, atol=tol)
    # consecutive points on one edge each: the polyline is as long as the interval
    seg = np.hypot(*np.diff(path, axis=0).T)
    assert seg.sum() == pytest.approx(length, rel=1e-9, abs=tol)
    return path


def test_path_rectangle_passes_every_vertex():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    path = check_path(ring, 1.5, 2.0, 1e-15)
    np.testing.assert_allclose(path, [(1.5, 0), (2, 0), (2, 1), (1.5, 1)])
    path = check_path(ring, 0.5, 5.5, 1e-15)
    np.testing.assert_allclose(path, [(0.5, 0), (2, 0), (2, 1), (0, 1), (0, 0)])


def test_path_wraps_past_the_origin():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    path = check_path(ring, 5.5, 1.25, 1e-15)
    np.testing.assert_allclose(path, [(0, 0.5), (0, 0), (0.75, 0)])
    # start given past one period
    path2 = check_path(ring, 5.5 + 6.0, 1.25, 1e-15)
    np.testing.assert_allclose(path2, path, atol=1e-14)


def test_path_from_a_vertex_and_whole_ring():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    path = check_path(ring, 2.0, 1.0, 1e-15)
    np.testing.assert_allclose(path, [(2, 0), (2, 1)])
    path = check_path(ring, 0.0, 6.0, 1e-15)
    np.testing.assert_allclose(path, [(0, 0), (2, 0), (2, 1), (0, 1), (0, 0)])
    path = ring.path(3.5, 0.0)
    np.testing.assert_allclose(path, [(1.5, 1), (1.5, 1)])


@pytest.mark.parametrize("length", [-0.1, 6.1, np.nan])
def test_path_rejects_bad_length(length):
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    with pytest.raises(ParameterError, match="length must lie in"):
        ring.path(0.0, length)


@settings(max_examples=150, deadline=None, database=None)
@given(
    st.integers(0, 2),
    st.floats(0.0, 1.0, exclude_max=True),
    st.floats(0.0, 1.0),
    st.integers(-2, 2),
)
def test_path_property(ring_index, start_frac, length_frac, periods):
    obj = icropt.grasp_object(random_polygon_with_holes(5, n_outer=11, n_holes=2))
    ring = obj.rings[ring_index]
    start = (start_frac + periods) * ring.length
    length = length_frac * ring.length
    path = check_path(ring, start, length, 1e-9 * obj.scale)
    # every point lies on the ring
    d = shapely.distance(ring.as_linestring(), shapely.points(path))
    assert np.all(d <= 1e-12 * obj.scale)


def test_path_end_at_origin_is_first_vertex():
    obj = icropt.grasp_object(random_polygon_with_holes(7))
    ring = obj.rings[0]
    start = ring.arc[3] + 0.3 * ring.edge_lengths[3]
    path = ring.path(start, ring.length - start)
    np.testing.assert_array_equal(path[-1], ring.vertices[0])
    assert Point(path[0]).distance(ring.as_linestring()) < 1e-12 * obj.scale
    assert len(path) == 2 + (ring.n - 4)
