"""Tests of icropt.geometry: rings, orientation, arc length, paths, merging, centring.

A ring has two descriptions: the *path* (the input as given, oriented,
repeated vertices dropped, in the input's numbering) and the *solver ring*
(collinear edges merged, possibly split by :meth:`GraspObject.restricted`).
Both share one arc-length parametrisation.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from support import (
    EXACT_RTOL,
    PROBE_RTOL,
    input_rings,
    objects_with_holes,
    random_polygon_with_holes,
    shoelace_area,
    snap_to_grid,
)
from support_core import pixel_disc, reverse_ring, rotate_start, subdivided, turning

import icropt
from icropt import shapes
from icropt.errors import ParameterError
from icropt.tolerances import CENTRE_RATIO, COLLINEAR_RTOL, DUPLICATE_VERTEX_RTOL

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True, database=None)

SHELL_CCW = [(0.0, 0.0), (4.0, 0.0), (4.0, 3.0), (0.0, 3.0)]
HOLE_CW = [(1.0, 1.0), (1.0, 2.0), (2.0, 2.0), (2.0, 1.0)]
#: A 2 x 2 square with a vertex in the middle of every side, counter-clockwise.
SQUARE_MIDPOINTS = [(0, 0), (1, 0), (2, 0), (2, 1), (2, 2), (1, 2), (0, 2), (0, 1)]
#: Coordinates far from the origin: a power-of-two grid keeps translations exact.
GRID_QUANTUM = 2.0**-20
#: Hand-computed coordinates of unit-size shapes: rounding only.
ROUNDING_ATOL = 1e-15
#: Sums of many segment lengths and points located on the boundary, times the size.
PATH_RTOL = 1e-9
#: Area of an object a billion units out whose input coordinates were rounded there.
FAR_AREA_RTOL = 1e-6


def all_objects() -> list:
    objs = list(objects_with_holes().values())
    objs += [shapes.rectangle(), shapes.triangle(), shapes.star(9, seed=4, r_min=0.3)]
    objs += [Polygon(pixel_disc(6)[0])]
    return objs


def rings_of(geom, **kwargs):
    return icropt.grasp_object(geom, **kwargs).rings


def polygon_edges(coords):
    """Input edges of a ring given without its closing vertex: (k, 2, 2)."""
    c = np.asarray(coords, dtype=float)
    return np.stack([c, np.roll(c, -1, axis=0)], axis=1)


def on_segment(p, a, b, tol) -> bool:
    return LineString([a, b]).distance(Point(p)) <= tol


# ---------------------------------------------------------------- orientation


@pytest.mark.parametrize("reverse_shell", [False, True])
@pytest.mark.parametrize("reverse_hole", [False, True])
def test_orientation_is_normalised(reverse_shell, reverse_hole):
    shell = SHELL_CCW[::-1] if reverse_shell else SHELL_CCW
    hole = HOLE_CW[::-1] if reverse_hole else HOLE_CW
    ext, h = rings_of(Polygon(shell, [hole]))
    for pts in (ext.vertices, ext.path_vertices):
        assert shoelace_area(pts) == pytest.approx(12.0, rel=EXACT_RTOL)
    for pts in (h.vertices, h.path_vertices):
        assert shoelace_area(pts) == pytest.approx(-1.0, rel=EXACT_RTOL)
    assert (ext.kind, h.kind) == ("exterior", "hole")
    assert (ext.reversed, h.reversed) == (reverse_shell, reverse_hole)


@pytest.mark.parametrize("index", range(10))
def test_orientation_of_every_ring(index):
    obj = icropt.grasp_object(all_objects()[index])
    for ring in obj.rings:
        for pts in (ring.vertices, ring.path_vertices):
            assert (shoelace_area(pts) > 0) == (ring.kind == "exterior")


@pytest.mark.parametrize("reverse", [False, True])
def test_first_vertex_is_arc_origin_when_reversed(reverse):
    shell = [(1.0, 0.0), (3.0, 0.0), (3.0, 2.0), (0.0, 2.0), (0.0, 1.0)]
    hole = [(1.0, 0.5), (1.0, 1.5), (2.0, 1.5), (2.5, 0.5)]  # clockwise
    if reverse:
        shell = reverse_ring(shell).tolist()  # clockwise, same first vertex
        hole = reverse_ring(hole).tolist()  # counter-clockwise, same first vertex
    ext, h = rings_of(Polygon(shell, [hole]))
    # whichever way it was given, the ring is the counter-clockwise (clockwise) one from v0
    want_ext = [(1.0, 0.0), (3.0, 0.0), (3.0, 2.0), (0.0, 2.0), (0.0, 1.0)]
    want_hole = [(1.0, 0.5), (1.0, 1.5), (2.0, 1.5), (2.5, 0.5)]
    for ring, want in ((ext, want_ext), (h, want_hole)):
        np.testing.assert_array_equal(ring.vertices, want)
        np.testing.assert_array_equal(ring.path_vertices, want)
        n = len(want)
        # input numbering: reversed rings are walked n-1, n-2, ... after vertex 0
        ids = [0, *range(n - 1, 0, -1)] if reverse else list(range(n))
        np.testing.assert_array_equal(ring.path_ids, ids)
        assert ring.n_input == n and ring.reversed == reverse
        p, _ = ring.point_at(0.0)
        np.testing.assert_array_equal(p[0], want[0])
        assert ring.arc[0] == 0.0 and ring.path_arc[0] == 0.0


def test_array_input_clockwise():
    (ring,) = rings_of(np.array([(0.0, 0.0), (0.0, 1.0), (2.0, 1.0), (2.0, 0.0)]))
    np.testing.assert_array_equal(ring.vertices, [(0, 0), (2, 0), (2, 1), (0, 1)])
    np.testing.assert_array_equal(ring.path_ids, [0, 3, 2, 1])
    assert ring.reversed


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
        local = obj.to_input(ring.path_vertices)
        # same vertex set, same first vertex, input numbers pointing at the input vertices
        assert sorted(map(tuple, local)) == sorted(map(tuple, given_coords))
        np.testing.assert_array_equal(local[0], given_coords[0])
        np.testing.assert_array_equal(local, given_coords[ring.path_ids])
        assert ring.n_input == len(given_coords)
    assert obj.ring_pairs() == [(a, b) for a in range(6) for b in range(a, 6)]
    assert obj.n_vertices == 4 + 4 + 4 + 4 + 3 + 3
    assert obj.n_edges == obj.n_vertices  # nothing to merge


def test_two_parts_numbering():
    obj = icropt.grasp_object(shapes.two_parts())
    assert [(r.polygon, r.kind) for r in obj.rings] == [
        (0, "exterior"),
        (1, "exterior"),
        (1, "hole"),
    ]
    assert [r.length for r in obj.rings] == pytest.approx([6.0, 8.0, 4.0], rel=EXACT_RTOL)


def test_grasp_object_passes_a_grasp_object_through():
    obj = icropt.grasp_object(shapes.letter_a())
    assert icropt.grasp_object(obj) is obj


# ---------------------------------------------------------------- cleaning


def test_repeated_vertices_dropped_collinear_merged():
    coords = [(0, 0), (1, 0), (1, 0), (2, 0), (2, 1), (2, 1), (2, 1), (1, 1), (0, 1), (0, 0)]
    (ring,) = rings_of(Polygon(coords))
    # the path keeps the collinear vertices, in the input's numbering
    np.testing.assert_array_equal(
        ring.path_vertices, [(0, 0), (1, 0), (2, 0), (2, 1), (1, 1), (0, 1)]
    )
    np.testing.assert_array_equal(ring.path_ids, [0, 1, 3, 4, 7, 8])
    np.testing.assert_allclose(ring.path_arc, [0, 1, 2, 3, 4, 5, 6])
    assert ring.n_input == 9
    # the solver ring merges them
    np.testing.assert_array_equal(ring.vertices, [(0, 0), (2, 0), (2, 1), (0, 1)])
    np.testing.assert_allclose(ring.arc, [0, 2, 3, 5, 6])
    np.testing.assert_allclose(ring.edge_lengths, [2, 1, 2, 1])
    assert ring.n == 4
    # unless told not to: then the solver ring is the path
    (raw,) = rings_of(Polygon(coords), merge_collinear=False)
    np.testing.assert_array_equal(raw.vertices, raw.path_vertices)
    np.testing.assert_array_equal(raw.arc, raw.path_arc)
    np.testing.assert_allclose(raw.tangents[0], raw.tangents[1])
    np.testing.assert_array_equal(raw.path_ids, ring.path_ids)


def test_near_duplicate_vertices_dropped():
    eps = 1e-14  # far below DUPLICATE_VERTEX_RTOL * scale
    coords = [(0, 0), (2 - eps, 0), (2, 0), (2, 1), (0, 1), (0, eps)]
    (ring,) = rings_of(Polygon(coords))
    assert ring.n == 4
    np.testing.assert_allclose(ring.vertices, [(0, 0), (2, 0), (2, 1), (0, 1)], atol=10 * eps)
    np.testing.assert_allclose(ring.length, 6.0, rtol=EXACT_RTOL)
    # the first of the near-duplicates is kept
    np.testing.assert_array_equal(ring.path_ids, [0, 1, 3, 4])
    assert ring.n_input == 6


def test_repeated_vertex_in_hole_dropped():
    hole = [(1, 1), (1, 2), (1, 2), (2, 2), (2, 1)]
    _, h = rings_of(Polygon(SHELL_CCW, [hole]))
    np.testing.assert_array_equal(h.vertices, [(1, 1), (1, 2), (2, 2), (2, 1)])
    np.testing.assert_array_equal(h.path_ids, [0, 1, 3, 4])


# ---------------------------------------------------------------- arc length, tangents, normals


def kept_path_index(ring) -> np.ndarray:
    """Path index of each solver vertex (solver vertices are path vertices)."""
    k = np.searchsorted(ring.path_arc, ring.arc[:-1])
    assert np.all(ring.path_arc[k] == ring.arc[:-1])
    return k


@pytest.mark.parametrize("merge", [True, False])
@pytest.mark.parametrize("index", range(10))
def test_arc_tangents_normals(index, merge):
    geom = all_objects()[index]
    obj = icropt.grasp_object(geom, merge_collinear=merge)
    minx, miny, maxx, maxy = obj.geometry.bounds
    assert obj.scale == pytest.approx(np.hypot(maxx - minx, maxy - miny), rel=EXACT_RTOL)
    tol = EXACT_RTOL * obj.scale
    for ring in obj.rings:
        # the path: its arc length is the cumulated segment length
        p = ring.path_vertices
        seg = np.hypot(*(np.roll(p, -1, axis=0) - p).T)
        assert ring.path_arc[0] == 0.0
        np.testing.assert_allclose(np.diff(ring.path_arc), seg, rtol=0, atol=tol)
        assert ring.length == ring.path_arc[-1]
        assert ring.length == pytest.approx(ring.as_linestring().length, rel=EXACT_RTOL)
        # the solver ring: its vertices are path vertices with the path's arc lengths
        v = np.asarray(ring.vertices)
        np.testing.assert_array_equal(v, p[kept_path_index(ring)])
        assert ring.arc.shape == (ring.n + 1,) and ring.arc[0] == 0.0
        # each edge's length is summed from its own path segments (full precision
        # for tiny edges), the arc lengths from all of them: equal up to rounding
        np.testing.assert_allclose(ring.edge_lengths, np.diff(ring.arc), rtol=0, atol=tol)
        seg = np.hypot(*np.diff(np.vstack([p, p[:1]]), axis=0).T)
        k = kept_path_index(ring)
        np.testing.assert_array_equal(ring.edge_lengths, np.add.reduceat(seg, k))
        edges = np.roll(v, -1, axis=0) - v
        lengths = np.hypot(edges[:, 0], edges[:, 1])
        np.testing.assert_allclose(ring.edge_lengths, lengths, rtol=0, atol=tol)
        np.testing.assert_allclose(ring.tangents, edges / lengths[:, None], atol=EXACT_RTOL)
        np.testing.assert_allclose(np.hypot(*ring.normals.T), 1.0, atol=EXACT_RTOL)
        # normal = tangent turned a quarter turn counter-clockwise
        np.testing.assert_array_equal(ring.normals[:, 0], -ring.tangents[:, 1])
        np.testing.assert_array_equal(ring.normals[:, 1], ring.tangents[:, 0])
        assert not ring.blocked.any() and ring.blocked.shape == (ring.n,)
        # normals point into the material
        mid = v + 0.5 * edges
        eps = PROBE_RTOL * obj.scale
        local = obj.to_input(mid)
        inside = shapely.contains_xy(obj.geometry, *(local + eps * ring.normals).T)
        outside = shapely.contains_xy(obj.geometry, *(local - eps * ring.normals).T)
        assert inside.all(), f"ring {ring.index}: normals of edges {np.flatnonzero(~inside)}"
        assert not outside.any()


def test_rectangle_normals():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    np.testing.assert_allclose(ring.normals, [(0, 1), (-1, 0), (0, -1), (1, 0)], atol=ROUNDING_ATOL)
    np.testing.assert_allclose(ring.arc, [0, 2, 3, 5, 6])


def test_hole_normals_point_away_from_the_hole():
    _, h = rings_of(Polygon(SHELL_CCW, [HOLE_CW]))
    # hole (1,1)->(1,2)->(2,2)->(2,1): its first edge is the hole's left side
    np.testing.assert_allclose(h.normals, [(-1, 0), (0, 1), (1, 0), (0, -1)], atol=ROUNDING_ATOL)


def test_rings_and_objects_are_read_only():
    obj = icropt.grasp_object(shapes.rectangle())
    (ring,) = obj.rings
    arrays = (ring.vertices, ring.arc, ring.normals, ring.tangents, ring.edge_lengths)
    arrays += (ring.blocked, ring.path_vertices, ring.path_arc, ring.path_ids, obj.origin)
    for a in arrays:
        with pytest.raises(ValueError):
            a[0] = 0


# ---------------------------------------------------------------- point_at, edge_at


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_point_at_matches_shapely_interpolation(seed):
    rng = np.random.default_rng(seed)
    corners = shapes.star(7, seed=seed).exterior.coords[:-1]
    pts, _ = subdivided(rng, corners)
    geoms = [random_polygon_with_holes(seed, n_holes=2), Polygon(pts)]
    for geom in geoms:
        obj = icropt.grasp_object(geom)
        for ring in obj.rings:
            s = rng.uniform(0, ring.length, 200)
            pts, nrm = ring.point_at(s)
            assert pts.shape == (200, 2) and nrm.shape == (200, 2)
            ref = shapely.get_coordinates(shapely.line_interpolate_point(ring.as_linestring(), s))
            np.testing.assert_allclose(pts, ref, rtol=0, atol=EXACT_RTOL * obj.scale)
            np.testing.assert_array_equal(nrm, ring.normals[ring.edge_at(s)])
            # periodic in the ring length
            for k in (-2, -1, 1, 3):
                pk, nk = ring.point_at(s + k * ring.length)
                np.testing.assert_allclose(pk, pts, rtol=0, atol=EXACT_RTOL * obj.scale)
                np.testing.assert_array_equal(nk, nrm)


def test_point_at_on_edges_and_vertices():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    pts, nrm = ring.point_at(np.array([0.0, 0.5, 2.0, 2.25, 3.0, 4.0, 5.0, 5.5, 6.0, -0.5]))
    np.testing.assert_allclose(
        pts,
        [(0, 0), (0.5, 0), (2, 0), (2, 0.25), (2, 1), (1, 1), (0, 1), (0, 0.5), (0, 0), (0, 0.5)],
        atol=ROUNDING_ATOL,
    )
    # a vertex belongs to the edge starting there
    np.testing.assert_array_equal(
        ring.edge_at(np.array([0.0, 2.0, 3.0, 5.0, 6.0])), [0, 1, 2, 3, 0]
    )
    np.testing.assert_allclose(nrm[2], (-1, 0))
    pt, _ = ring.point_at(1.0)  # scalar input
    assert pt.shape == (1, 2)


@settings(max_examples=200, deadline=None, derandomize=True, database=None)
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
    """Independent construction: end points and the unrolled path vertices strictly between."""
    L = ring.length
    pts = [ring.point_at(start)[0][0]]
    k = np.floor(start / L) - 1
    while k * L <= start + length:
        for a, v in zip(ring.path_arc[:-1], ring.path_vertices, strict=True):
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
    assert seg.sum() == pytest.approx(length, rel=PATH_RTOL, abs=tol)
    return path


def test_path_rectangle_passes_every_vertex():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    path = check_path(ring, 1.5, 2.0, ROUNDING_ATOL)
    np.testing.assert_allclose(path, [(1.5, 0), (2, 0), (2, 1), (1.5, 1)])
    path = check_path(ring, 0.5, 5.5, ROUNDING_ATOL)
    np.testing.assert_allclose(path, [(0.5, 0), (2, 0), (2, 1), (0, 1), (0, 0)])


def test_path_passes_merged_input_vertices():
    (ring,) = rings_of(Polygon(SQUARE_MIDPOINTS))
    assert ring.n == 4 and ring.path_vertices.shape == (8, 2)
    path = check_path(ring, 0.5, 2.0, ROUNDING_ATOL)
    np.testing.assert_allclose(path, [(0.5, 0), (1, 0), (2, 0), (2, 0.5)])
    path = check_path(ring, 7.5, 1.0, ROUNDING_ATOL)
    np.testing.assert_allclose(path, [(0, 0.5), (0, 0), (0.5, 0)])


def test_path_wraps_past_the_origin():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    path = check_path(ring, 5.5, 1.25, ROUNDING_ATOL)
    np.testing.assert_allclose(path, [(0, 0.5), (0, 0), (0.75, 0)])
    # start given past one period
    path2 = check_path(ring, 5.5 + 6.0, 1.25, ROUNDING_ATOL)
    np.testing.assert_allclose(path2, path, atol=10 * ROUNDING_ATOL)


def test_path_from_a_vertex_and_whole_ring():
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    path = check_path(ring, 2.0, 1.0, ROUNDING_ATOL)
    np.testing.assert_allclose(path, [(2, 0), (2, 1)])
    path = check_path(ring, 0.0, 6.0, ROUNDING_ATOL)
    np.testing.assert_allclose(path, [(0, 0), (2, 0), (2, 1), (0, 1), (0, 0)])
    path = ring.path(3.5, 0.0)
    np.testing.assert_allclose(path, [(1.5, 1), (1.5, 1)])


@pytest.mark.parametrize("length", [-0.1, 6.1, np.nan])
def test_path_rejects_bad_length(length):
    (ring,) = rings_of(shapes.rectangle(2.0, 1.0))
    with pytest.raises(ParameterError, match="length must lie in"):
        ring.path(0.0, length)


@SETTINGS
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
    path = check_path(ring, start, length, PATH_RTOL * obj.scale)
    # every point lies on the ring
    d = shapely.distance(ring.as_linestring(), shapely.points(path))
    assert np.all(d <= EXACT_RTOL * obj.scale)


def test_path_end_at_origin_is_first_vertex():
    obj = icropt.grasp_object(random_polygon_with_holes(7))
    ring = obj.rings[0]
    start = ring.arc[3] + 0.3 * ring.edge_lengths[3]
    path = ring.path(start, ring.length - start)
    np.testing.assert_array_equal(path[-1], ring.vertices[0])
    assert Point(path[0]).distance(ring.as_linestring()) < EXACT_RTOL * obj.scale
    assert len(path) == 2 + (ring.n - 4)


# ---------------------------------------------------------------- input edges


def check_input_edges(obj, ring, coords, start, length):
    """Each segment of the path lies on the input edge reported for it, of non-zero length."""
    tol = PATH_RTOL * obj.scale
    path = obj.to_input(ring.path(start, length))
    edges = ring.input_edges(start, length)
    assert len(edges) == len(path) - 1
    segs = polygon_edges(coords)
    for k, e in enumerate(edges):
        a, b = segs[e]
        assert np.hypot(*(b - a)) > DUPLICATE_VERTEX_RTOL * obj.scale, f"edge {e} is degenerate"
        assert on_segment(path[k], a, b, tol) and on_segment(path[k + 1], a, b, tol), (k, e)
    return edges


@pytest.mark.parametrize("reverse", [False, True])
def test_input_edges_square_with_midpoints(reverse):
    coords = np.array(SQUARE_MIDPOINTS, dtype=float)
    if reverse:
        coords = reverse_ring(coords)
    obj = icropt.grasp_object(Polygon(coords))
    (ring,) = obj.rings
    assert ring.reversed == reverse and ring.n == 4 and ring.n_input == 8
    # counter-clockwise from (0, 0): (0,0)-(1,0) is input edge 0, or 7 when given clockwise
    cases = {
        (0.5, 1.0): ((0, 1), (7, 6)),
        (0.5, 3.0): ((0, 1, 2, 3), (7, 6, 5, 4)),
        (7.5, 1.0): ((7, 0), (0, 7)),
        (0.0, 8.0): (tuple(range(8)), (7, 6, 5, 4, 3, 2, 1, 0)),
        (1.0, 1.0): ((1,), (6,)),
        (2.0, 0.5): ((2,), (5,)),
    }
    for (start, length), want in cases.items():
        assert check_input_edges(obj, ring, coords, start, length) == want[reverse], start


def test_input_edges_skip_repeated_vertices():
    coords = np.array([(0, 0), (1, 0), (1, 0), (2, 0), (2, 2), (0, 2)], dtype=float)
    obj = icropt.grasp_object(Polygon(coords))
    (ring,) = obj.rings
    assert ring.n_input == 6 and not ring.reversed
    # (1, 0)-(1, 0) is input edge 1, of length 0: never reported
    assert check_input_edges(obj, ring, coords, 0.5, 1.0) == (0, 2)
    assert check_input_edges(obj, ring, coords, 0.0, ring.length) == (0, 2, 3, 4, 5)


def test_input_edges_reversed_ring_with_a_repeated_vertex():
    coords = np.array([(0, 0), (0, 2), (2, 2), (2, 2), (2, 0)], dtype=float)
    obj = icropt.grasp_object(Polygon(coords))
    (ring,) = obj.rings
    assert ring.reversed
    # (2,0)-(2,2) is input edge 3; edge 2 joins the two copies of (2, 2)
    assert check_input_edges(obj, ring, coords, 0.0, ring.length) == (4, 3, 1, 0)


def test_input_edges_last_vertex_repeats_the_first():
    coords = np.array([(0, 0), (2, 0), (2, 2), (0, 2), (0, 0)], dtype=float)
    obj = icropt.grasp_object(Polygon([*coords, coords[0]]))
    (ring,) = obj.rings
    assert ring.n_input == 5 and not ring.reversed
    # (0,2)-(0,0) is input edge 3; edge 4 joins the two copies of (0, 0)
    assert check_input_edges(obj, ring, coords, 0.0, ring.length) == (0, 1, 2, 3)


@SETTINGS
@given(
    st.integers(0, 40),
    st.booleans(),
    st.integers(0, 200),
    st.floats(0.0, 1.0, exclude_max=True),
    st.floats(0.001, 1.0),
)
def test_input_edges_property(seed, reverse, shift, start_frac, length_frac):
    rng = np.random.default_rng(seed)
    if seed % 2:
        coords, _ = pixel_disc(3 + seed % 5)
    else:
        coords, _ = subdivided(rng, shapes.star(6, seed=seed).exterior.coords[:-1])
    coords = rotate_start(np.asarray(coords, dtype=float), shift % len(coords))
    if reverse:
        coords = reverse_ring(coords)
    obj = icropt.grasp_object(Polygon(coords))
    (ring,) = obj.rings
    start, length = start_frac * ring.length, length_frac * ring.length
    edges = check_input_edges(obj, ring, coords, start, length)
    # consecutive input edges, walked backwards through the input when it was reversed
    step = -1 if ring.reversed else 1
    n = len(coords)
    assert all((f - e) % n == step % n for e, f in zip(edges[:-1], edges[1:], strict=True))


# ---------------------------------------------------------------- merging collinear edges


@pytest.mark.parametrize("radius", [2, 5, 9])
@pytest.mark.parametrize("reverse", [False, True])
@pytest.mark.parametrize("shift", [0, 1, 7])
def test_pixel_contour_merges_to_its_corners(radius, reverse, shift):
    pts, _ = pixel_disc(radius)
    pts = rotate_start(pts, shift % len(pts))
    if reverse:
        pts = reverse_ring(pts)
    obj = icropt.grasp_object(Polygon(pts))
    raw = icropt.grasp_object(Polygon(pts), merge_collinear=False)
    (ring,), (unmerged,) = obj.rings, raw.rings
    oriented = reverse_ring(pts) if reverse else pts
    keep = turning(oriented)
    keep[0] = True  # vertex 0 is never merged
    np.testing.assert_array_equal(ring.vertices, oriented[keep])
    np.testing.assert_array_equal(ring.path_vertices, oriented)
    np.testing.assert_array_equal(unmerged.vertices, oriented)
    # the same path, numbering and parametrisation either way
    for f in ("path_vertices", "path_arc", "path_ids"):
        np.testing.assert_array_equal(getattr(ring, f), getattr(unmerged, f))
    assert (ring.n_input, ring.reversed, ring.length) == (len(pts), reverse, unmerged.length)
    np.testing.assert_array_equal(ring.arc[:-1], unmerged.arc[:-1][keep])
    # every unit pixel side lies on one solver edge with the same normal
    e = ring.edge_at(unmerged.arc[:-1] + 0.5)
    np.testing.assert_array_equal(ring.normals[e], unmerged.normals)
    assert obj.n_edges == int(keep.sum()) and obj.n_vertices == len(pts)


@pytest.mark.parametrize("seed", range(6))
def test_subdivided_edges_merge_back(seed):
    rng = np.random.default_rng(seed)
    corners = np.asarray(shapes.star(int(rng.integers(3, 9)), seed=seed).exterior.coords[:-1])
    pts, is_corner = subdivided(rng, corners, max_pieces=5)
    # rotated and moved: collinear only up to rounding
    geom = affinity.translate(
        affinity.rotate(Polygon(pts), rng.uniform(0, 360), origin=(0, 0)), *rng.uniform(-5, 5, 2)
    )
    given_coords = np.asarray(geom.exterior.coords)[:-1]
    shift = int(rng.integers(len(given_coords)))
    geom = Polygon(rotate_start(given_coords, shift))
    is_corner = rotate_start(is_corner, shift)
    obj = icropt.grasp_object(geom)
    (ring,) = obj.rings
    keep = is_corner.copy()
    keep[0] = True
    np.testing.assert_array_equal(
        obj.to_input(ring.vertices), np.asarray(geom.exterior.coords)[:-1][keep]
    )
    assert ring.n == keep.sum()


def test_vertex_zero_is_never_merged():
    # vertex 0 in the middle of the bottom side
    coords = [(1, 0), (2, 0), (2, 1), (0, 1), (0, 0)]
    (ring,) = rings_of(Polygon(coords))
    np.testing.assert_array_equal(ring.vertices, coords)
    assert ring.arc[0] == 0.0 and ring.n == 5


@pytest.mark.parametrize("factor, merged", [(0.1, True), (0.9, True), (10.0, False)])
def test_merge_tolerance(factor, merged):
    # a vertex off the chord of its neighbours by factor x COLLINEAR_RTOL x scale
    scale = np.hypot(2.0, 1.0)
    off = factor * COLLINEAR_RTOL * scale
    coords = [(0, 0), (1, -off), (2, 0), (2, 1), (0, 1)]
    (ring,) = rings_of(Polygon(coords))
    assert ring.n == (4 if merged else 5)
    assert ring.path_vertices.shape == (5, 2)


@pytest.mark.parametrize(
    "height, merged", [(1e3 * COLLINEAR_RTOL, False), (1e-2 * COLLINEAR_RTOL, True)]
)
def test_merge_never_moves_the_boundary_beyond_the_tolerance(height, merged):
    # a shallow arc of many vertices: each is within the tolerance of its
    # neighbours' chord, the whole arc is not unless it is flat enough
    t = np.linspace(0.0, 1.0, 1001)
    arc = np.column_stack([t, -height * 4 * t * (1 - t)])
    coords = np.vstack([arc, [(1.0, 1.0), (0.0, 1.0)]])
    (ring,) = rings_of(Polygon(coords))
    assert ring.n == (4 if merged else len(coords))


# ---------------------------------------------------------------- centring


def test_objects_near_the_origin_are_not_moved():
    obj = icropt.grasp_object(random_polygon_with_holes(1))
    np.testing.assert_array_equal(obj.origin, [0.0, 0.0])
    for ring, coords in zip(obj.rings, input_rings(obj.geometry), strict=True):
        np.testing.assert_array_equal(ring.path_vertices, coords[ring.path_ids])


@pytest.mark.parametrize(
    "ratio, moved", [(CENTRE_RATIO * 0.99, False), (CENTRE_RATIO * 1.01, True)]
)
def test_centre_ratio_threshold_per_coordinate(ratio, moved):
    g = shapes.rectangle(2.0, 1.0)
    scale = np.hypot(2.0, 1.0)
    # centre (1, 0.5) moved to (ratio x scale, 0.5) and (1, -ratio x scale)
    for dx, dy, axis in ((ratio * scale - 1.0, 0.0, 0), (0.0, -ratio * scale - 0.5, 1)):
        obj = icropt.grasp_object(affinity.translate(g, dx, dy))
        centre = np.array([1.0 + dx, 0.5 + dy])
        want = np.zeros(2)
        if moved:
            want[axis] = aligned_centre(centre, scale)[axis]
        np.testing.assert_array_equal(obj.origin, want)


def aligned_centre(centre: np.ndarray, scale: float) -> np.ndarray:
    """The centre rounded to a multiple of the largest power of two not above ``scale``."""
    step = 2.0 ** np.floor(np.log2(scale))
    out = step * np.round(np.asarray(centre) / step)
    assert np.all(np.abs(out - centre) <= step / 2)
    return out


@SETTINGS
@given(
    st.integers(0, 30),
    st.integers(2, 9),
    st.sampled_from([(1, 1), (1, -1), (-1, 1), (-1, -1), (1, 0), (0, -1)]),
    st.booleans(),
)
def test_far_objects_have_the_same_local_rings(seed, exponent, direction, reverse):
    g = random_polygon_with_holes(seed, n_outer=8, n_holes=seed % 3)
    if reverse:
        g = shapely.reverse(g)
    g = snap_to_grid(g, GRID_QUANTUM)
    shift = np.array(direction, dtype=float) * 10.0**exponent
    far = affinity.translate(g, *shift)
    near_obj, far_obj = icropt.grasp_object(g), icropt.grasp_object(far)
    np.testing.assert_array_equal(near_obj.origin, [0.0, 0.0])
    minx, miny, maxx, maxy = far.bounds
    centre = np.array([(minx + maxx) / 2, (miny + maxy) / 2])
    moved = np.abs(centre) > CENTRE_RATIO * far_obj.scale
    want = np.where(moved, aligned_centre(centre, far_obj.scale), 0.0)
    np.testing.assert_array_equal(far_obj.origin, want)
    assert far_obj.scale == pytest.approx(near_obj.scale, rel=EXACT_RTOL)
    tol = EXACT_RTOL * near_obj.scale
    offset = far_obj.origin - shift  # local far = near - offset
    for a, b, coords in zip(near_obj.rings, far_obj.rings, input_rings(far), strict=True):
        assert (a.kind, a.reversed, a.n, a.n_input) == (b.kind, b.reversed, b.n, b.n_input)
        np.testing.assert_array_equal(a.path_ids, b.path_ids)
        np.testing.assert_allclose(b.vertices, a.vertices - offset, rtol=0, atol=tol)
        np.testing.assert_allclose(b.path_vertices, a.path_vertices - offset, rtol=0, atol=tol)
        np.testing.assert_allclose(b.arc, a.arc, rtol=0, atol=tol)
        np.testing.assert_allclose(b.normals, a.normals, rtol=0, atol=EXACT_RTOL)
        assert (shoelace_area(b.vertices) > 0) == (b.kind == "exterior")
        # the subtraction of the origin is exact: back in input coordinates, the
        # input's own vertices to the last bit
        np.testing.assert_array_equal(b.path_vertices, coords[b.path_ids] - far_obj.origin)
        np.testing.assert_array_equal(far_obj.to_input(b.path_vertices), coords[b.path_ids])
        np.testing.assert_allclose(
            far_obj.to_local(far_obj.to_input(b.vertices)), b.vertices, rtol=0, atol=tol
        )


@pytest.mark.parametrize("seed", range(10))
@pytest.mark.parametrize("offset", [1e8, 3e8, 1e9])
def test_orientation_far_from_the_origin(seed, offset):
    # shoelace on raw coordinates cancels catastrophically this far out
    g = shapes.star(7, seed=seed, r_min=0.3)
    for geom in (g, shapely.reverse(g)):
        obj = icropt.grasp_object(affinity.translate(geom, offset, -offset))
        (ring,) = obj.rings
        assert shoelace_area(ring.vertices) > 0
        assert ring.reversed == (geom is not g)
        assert shoelace_area(ring.vertices) == pytest.approx(g.area, rel=FAR_AREA_RTOL)


# ---------------------------------------------------------------- restricted boundaries


def test_restricted_splits_and_blocks():
    obj = icropt.grasp_object(shapes.rectangle(2.0, 1.0))
    res = obj.restricted([[[0.5, 2.5], [4.0, 5.0]]])
    (ring,), (base,) = res.rings, obj.rings
    np.testing.assert_allclose(ring.arc, [0, 0.5, 2, 2.5, 3, 4, 5, 6])
    np.testing.assert_array_equal(ring.blocked, [True, False, False, True, True, False, True])
    np.testing.assert_allclose(
        ring.vertices, [(0, 0), (0.5, 0), (2, 0), (2, 0.5), (2, 1), (1, 1), (0, 1)]
    )
    np.testing.assert_array_equal(ring.normals, base.normals[[0, 0, 1, 1, 2, 2, 3]])
    np.testing.assert_array_equal(ring.tangents, base.tangents[[0, 0, 1, 1, 2, 2, 3]])
    np.testing.assert_allclose(ring.edge_lengths, np.diff(ring.arc))
    # the path, numbering and the object itself are unchanged
    for f in ("path_vertices", "path_arc", "path_ids"):
        np.testing.assert_array_equal(getattr(ring, f), getattr(base, f))
    assert ring.length == base.length and res.scale == obj.scale
    assert res.geometry is obj.geometry
    # the original object is untouched
    assert base.n == 4 and not base.blocked.any()


def test_restricted_snaps_interval_ends_onto_vertices():
    obj = icropt.grasp_object(shapes.rectangle(2.0, 1.0))
    tol = DUPLICATE_VERTEX_RTOL * obj.scale
    (ring,) = obj.restricted([[[2.0 + 0.5 * tol, 3.0 - 0.5 * tol]]]).rings
    np.testing.assert_array_equal(ring.arc, obj.rings[0].arc)
    np.testing.assert_array_equal(ring.blocked, [True, False, True, True])
    (ring,) = obj.restricted([[[2.0 + 4 * tol, 3.0]]]).rings
    np.testing.assert_allclose(ring.arc, [0, 2, 2 + 4 * tol, 3, 5, 6], rtol=0, atol=ROUNDING_ATOL)
    np.testing.assert_array_equal(ring.blocked, [True, True, False, True, True])


def test_restricted_whole_and_no_boundary():
    obj = icropt.grasp_object(shapes.two_parts())
    lengths = [r.length for r in obj.rings]
    res = obj.restricted([[[0.0, lengths[0]]], [], [[0.0, lengths[2]]]])
    for ring, base in zip(res.rings, obj.rings, strict=True):
        np.testing.assert_array_equal(ring.arc, base.arc)
    assert [r.blocked.tolist() for r in res.rings] == [[False] * 4, [True] * 4, [False] * 4]


def test_restricted_rejects_a_wrong_number_of_lists():
    obj = icropt.grasp_object(shapes.two_parts())
    with pytest.raises(ParameterError, match=r"one interval list per ring \(3\), got 2"):
        obj.restricted([[], []])


@pytest.mark.parametrize(
    "intervals",
    [
        [[1.0, 1.5], [0.2, 0.6]],  # not sorted
        [[1.5, 1.0]],  # start after end
        [[0.2, np.nan]],
        [[0.1, 0.2, 0.3]],  # not pairs
    ],
    ids=["unsorted", "reversed", "nan", "shape"],
)
def test_restricted_rejects_bad_intervals(intervals):
    obj = icropt.grasp_object(shapes.rectangle(2.0, 1.0))
    with pytest.raises(ParameterError, match="allowed"):
        obj.restricted([intervals])


def random_intervals(rng, length: float, k: int) -> np.ndarray:
    ends = np.sort(rng.uniform(0.0, length, 2 * k))
    return ends.reshape(-1, 2)


def allowed_at(intervals: np.ndarray, s: np.ndarray) -> np.ndarray:
    return np.any((intervals[:, :1] <= s) & (s <= intervals[:, 1:]), axis=0)


@SETTINGS
@given(st.integers(0, 200), st.integers(0, 5), st.integers(0, 5))
def test_restricted_property(seed, k1, k2):
    rng = np.random.default_rng(seed)
    obj = icropt.grasp_object(random_polygon_with_holes(seed % 7, n_outer=9))
    allowed = [random_intervals(rng, r.length, k) for r, k in zip(obj.rings, (k1, k2), strict=True)]
    res = obj.restricted(allowed)
    tol = DUPLICATE_VERTEX_RTOL * obj.scale
    for ring, base, a in zip(res.rings, obj.rings, allowed, strict=True):
        assert ring.length == base.length
        # the old vertices stay; new ones only at interval ends away from the old ones
        assert set(base.arc.tolist()) <= set(ring.arc.tolist())
        new = np.setdiff1d(ring.arc, base.arc)
        if new.size:
            assert np.min(np.abs(new[:, None] - a.ravel()[None, :]), axis=1).max() == 0.0
            assert np.min(np.abs(new[:, None] - base.arc[None, :])) > tol
        ends = a.ravel()
        far = np.min(np.abs(ends[:, None] - base.arc[None, :]), axis=1) > tol
        assert set(ends[far].tolist()) <= set(ring.arc.tolist())
        # the same boundary: points, normals and tangents of the split edges
        s = rng.uniform(0, ring.length, 300)
        p, nrm = ring.point_at(s)
        p0, nrm0 = base.point_at(s)
        np.testing.assert_allclose(p, p0, rtol=0, atol=EXACT_RTOL * obj.scale)
        np.testing.assert_array_equal(nrm, nrm0)
        # an edge is blocked exactly when it lies outside the allowed intervals
        mids = 0.5 * (ring.arc[:-1] + ring.arc[1:])
        clear = np.min(np.abs(mids[:, None] - ends[None, :]), axis=1, initial=np.inf) > tol
        np.testing.assert_array_equal(ring.blocked[clear], ~allowed_at(a, mids[clear]))


def test_restricted_twice_is_the_intersection():
    obj = icropt.grasp_object(shapes.rectangle(2.0, 1.0))
    once = obj.restricted([[[0.5, 4.0]]])
    twice = once.restricted([[[1.0, 2.5], [3.5, 5.5]]])
    (ring,) = twice.rings
    np.testing.assert_allclose(ring.arc, [0, 0.5, 1, 2, 2.5, 3, 3.5, 4, 5, 5.5, 6])
    mids = 0.5 * (ring.arc[:-1] + ring.arc[1:])
    want = ~(((mids > 1.0) & (mids < 2.5)) | ((mids > 3.5) & (mids < 4.0)))
    np.testing.assert_array_equal(ring.blocked, want)


# ---------------------------------------------------------------- rotation period


def _period(geometry, ring: int = 0) -> int:
    from icropt.geometry import rotation_period
    from icropt.tolerances import SYMMETRY_RTOL

    obj = icropt.grasp_object(geometry)
    return rotation_period(obj.rings[ring], SYMMETRY_RTOL * obj.scale)


#: A hexagon with three-fold symmetry only: sides alternate 2 and 1 (all angles 120 deg).
def _alternating_hexagon() -> Polygon:
    pts, p, ang = [], np.zeros(2), 0.0
    for side in (2.0, 1.0) * 3:
        pts.append(p.copy())
        p = p + side * np.array([np.cos(ang), np.sin(ang)])
        ang += np.pi / 3
    return Polygon(pts)


@pytest.mark.parametrize(
    ("geometry", "expected"),
    [
        (shapes.regular_polygon(3), 1),
        (shapes.regular_polygon(12), 1),
        (shapes.regular_polygon(1000), 1),
        (shapes.rectangle(2.0, 1.0), 2),
        (shapes.rectangle(1.0, 1.0), 1),
        (shapes.ellipse(40, 2.0, 1.0), 20),
        (shapes.ellipse(41, 2.0, 1.0), 41),
        (_alternating_hexagon(), 2),
        (shapes.star(60, 3), 60),
    ],
    ids=[
        "triangle",
        "12-gon",
        "1000-gon",
        "rectangle",
        "square",
        "ellipse-40",
        "ellipse-41",
        "hexagon-3-fold",
        "star",
    ],  # fmt: skip
)
def test_rotation_period(geometry, expected):
    assert _period(geometry) == expected


def test_rotation_period_holds_and_is_the_smallest():
    from icropt.geometry import rotation_period

    obj = icropt.grasp_object(_alternating_hexagon())
    ring = obj.rings[0]
    p = rotation_period(ring, 1e-12 * obj.scale)
    assert ring.n % p == 0
    # the rotation about the vertex mean by the angle of edge 0 to edge p
    # maps vertex k onto vertex k + p
    centre = ring.vertices.mean(axis=0)
    t0, tp = ring.tangents[0], ring.tangents[p]
    ang = np.arctan2(t0[0] * tp[1] - t0[1] * tp[0], t0 @ tp)
    rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    image = (ring.vertices - centre) @ rot.T + centre
    np.testing.assert_allclose(image, np.roll(ring.vertices, -p, axis=0), atol=1e-12)
    # a smaller shift is no symmetry: the edge lengths differ
    assert all(np.abs(np.roll(ring.edge_lengths, -q) - ring.edge_lengths).max() > 0.5
               for q in range(1, p))  # fmt: skip


def test_rotation_period_tolerance():
    from icropt.tolerances import SYMMETRY_RTOL

    rng = np.random.default_rng(5)
    pts = np.asarray(shapes.regular_polygon(24).exterior.coords)[:-1]
    scale = icropt.grasp_object(shapes.regular_polygon(24)).scale
    # moved by a tenth of the tolerance: still symmetric
    noise = rng.uniform(-1, 1, pts.shape)
    assert _period(Polygon(pts + noise * 0.1 * SYMMETRY_RTOL * scale / np.sqrt(2))) == 1
    # one vertex moved by ten times the tolerance: refused
    moved = pts.copy()
    moved[5] += [10 * SYMMETRY_RTOL * scale, 0.0]
    assert _period(Polygon(moved)) == 24


def test_rotation_period_errors_do_not_add_up_over_turns():
    # a near-circle: one step of 1/4000 turn is within the tolerance, but a
    # quarter turn misses by 3.5e-11 of the size; only the half turn is exact
    assert _period(shapes.ellipse(4000, 1.0 + 1e-10, 1.0)) == 2000
    assert _period(shapes.ellipse(4000, 1.0, 1.0)) == 1


def test_rotation_period_respects_blocked_edges():
    obj = icropt.grasp_object(shapes.rectangle(1.0, 1.0))
    L = obj.rings[0].length
    from icropt.geometry import rotation_period

    # contact allowed on two opposite sides only: a half turn, not a quarter one
    half = obj.restricted([np.array([[0.0, 0.25 * L], [0.5 * L, 0.75 * L]])])
    assert rotation_period(half.rings[0], 1e-12 * obj.scale) == 2
    # on one side only: no symmetry
    one = obj.restricted([np.array([[0.0, 0.25 * L]])])
    assert rotation_period(one.rings[0], 1e-12 * obj.scale) == 4
