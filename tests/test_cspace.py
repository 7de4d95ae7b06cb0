"""Tests of icropt.cspace and icropt.graspable_set: G on the extended grid and merged.

G itself is judged by the independent wrench test: random samples of the ring
pair's domain farther than ``BOUNDARY_RTOL * scale`` from G's boundary must
agree with it.
"""

from __future__ import annotations

import functools
import zlib

import numpy as np
import pytest
import shapely
from shapely import affinity
from support import (
    BOUNDARY_RTOL,
    EXACT_RTOL,
    in_g_at_arc,
    objects_with_holes,
    random_polygon_with_holes,
    shoelace_area,
)

import icropt
from icropt import shapes
from icropt.cells import MODES, graspable_cells, piece_polygons
from icropt.cspace import configuration_space
from icropt.errors import ParameterError

#: Agreement required between G and the wrench test away from G's boundary.
AGREEMENT = 0.999
#: Uniform samples per ring pair for graspable_set, and extra ones inside each piece.
N_UNIFORM = 20_000
N_PER_PIECE = 20

OBJECTS = {
    **objects_with_holes(),
    "random3": random_polygon_with_holes(3, n_outer=16, n_holes=2),
    "rectangle": shapes.rectangle(),
    "triangle": shapes.triangle(),
}
RANDOM = ["random0", "random1", "random2", "random3"]


@functools.cache
def grasp_object(name):
    return icropt.grasp_object(OBJECTS[name])


@functools.cache
def cells_of(name, rings, deg, mode="both"):
    return graspable_cells(grasp_object(name), rings, np.deg2rad(deg), mode)


@functools.cache
def space_of(name, rings, deg):
    return configuration_space(cells_of(name, rings, deg))


def ring_pairs(names):
    out = []
    for name in names:
        k = len(grasp_object(name).rings)
        out += [(name, (a, b)) for a in range(k) for b in range(k)]
    return out


SPACE_CASES = [
    pytest.param(name, rings, deg, id=f"{name}-{rings[0]}{rings[1]}-{deg:g}")
    for name, rings in ring_pairs(list(OBJECTS))
    for deg in (20.0, 35.0)
]


def evaluate(h, s, s2):
    return h[:, 0] * s + h[:, 1] * s2 + h[:, 2]


def line_distance(h, s, s2):
    return np.abs(evaluate(h, s, s2)) / np.hypot(h[:, 0], h[:, 1])


def swap_axes(g):
    return affinity.affine_transform(g, [0, 1, 1, 0, 0, 0])


# ---------------------------------------------------------------- extended grid


@pytest.mark.parametrize("name, rings, deg", SPACE_CASES)
def test_extended_grid_layout(name, rings, deg):
    cells = cells_of(name, rings, deg)
    sp = space_of(name, rings, deg)
    r1, r2 = cells.ring1, cells.ring2
    n1, n2 = r1.n, r2.n
    same = rings[0] == rings[1]
    assert (sp.ncols, sp.nrows) == ((2 * n1, 3 * n1) if same else (2 * n1, 2 * n2))
    assert sp.cells is cells and not sp.transposed
    # arc length at every extended column / row boundary
    c = np.arange(sp.ncols + 1)
    np.testing.assert_allclose(sp.col_arc, r1.arc[c % n1] + (c // n1) * r1.length, rtol=1e-15)
    r = np.arange(sp.nrows + 1)
    np.testing.assert_allclose(sp.row_arc, r2.arc[r % n2] + (r // n2) * r2.length, rtol=1e-15)
    # the copies: (i + k n, j + m n') for two rings; the band c < r < c + n for one ring
    want = set()
    for m, (i, j) in enumerate(zip(cells.i.tolist(), cells.j.tolist(), strict=True)):
        if same:
            for cc in (i, i + n1):
                want |= {(cc, rr, m) for rr in range(j, sp.nrows, n1) if cc < rr < cc + n1}
        else:
            want |= {(i + k * n1, j + q * n2, m) for k in (0, 1) for q in (0, 1)}
    got = list(zip(sp.col.tolist(), sp.row.tolist(), sp.src.tolist(), strict=True))
    assert len(got) == len(set(got)) == len(sp)
    assert set(got) == want
    assert len(sp) == len(cells) * (2 if same else 4)
    # sorted by (col, row), one piece per cell
    keys = sp.keys()
    np.testing.assert_array_equal(keys, sp.col * sp.nrows + sp.row)
    assert np.all(np.diff(keys) > 0)
    # each copy carries its source's half-planes and corners and its cell's size
    np.testing.assert_array_equal(sp.lower, cells.lower[sp.src])
    np.testing.assert_array_equal(sp.upper, cells.upper[sp.src])
    np.testing.assert_array_equal(sp.corners, cells.corners[sp.src])
    np.testing.assert_array_equal(sp.col % n1, cells.i[sp.src])
    np.testing.assert_array_equal(sp.row % n2, cells.j[sp.src])
    tol = EXACT_RTOL * grasp_object(name).scale
    np.testing.assert_allclose(sp.widths, r1.edge_lengths[cells.i[sp.src]], rtol=0, atol=tol)
    np.testing.assert_allclose(sp.heights, r2.edge_lengths[cells.j[sp.src]], rtol=0, atol=tol)
    assert sp.tol == cells.tol


@pytest.mark.parametrize("name, rings, deg", SPACE_CASES)
def test_extended_grid_is_periodic_g(name, rings, deg):
    """Samples of the extended domain: in a laid piece iff force closure (mod the periods)."""
    obj = grasp_object(name)
    sp = space_of(name, rings, deg)
    rng = np.random.default_rng(zlib.crc32(f"{name}{rings}{deg}".encode()))
    x = rng.uniform(0, sp.col_arc[-1], 4000)
    y = rng.uniform(0, sp.row_arc[-1], 4000)
    if len(sp):  # and some inside every laid cell
        m = np.repeat(np.arange(len(sp)), 4)
        x = np.concatenate([x, sp.col_arc[sp.col[m]] + rng.uniform(0, 1, m.shape) * sp.widths[m]])
        y = np.concatenate([y, sp.row_arc[sp.row[m]] + rng.uniform(0, 1, m.shape) * sp.heights[m]])
    c = np.clip(np.searchsorted(sp.col_arc, x, side="right") - 1, 0, sp.ncols - 1)
    r = np.clip(np.searchsorted(sp.row_arc, y, side="right") - 1, 0, sp.nrows - 1)
    k = sp.lookup(c, r)
    has = k >= 0
    pad = np.array([[1.0, 1.0, -np.inf]])
    lo = np.vstack([sp.lower, pad])[k]
    up = np.vstack([sp.upper, -pad])[k]
    s, s2 = x - sp.col_arc[c], y - sp.row_arc[r]
    inside = has & (evaluate(lo, s, s2) > 0) & (evaluate(up, s, s2) > 0)
    bound = BOUNDARY_RTOL * obj.scale
    far = ~has | ((line_distance(lo, s, s2) > bound) & (line_distance(up, s, s2) > bound))
    truth = in_g_at_arc(obj, rings, np.deg2rad(deg), x, y)
    n = sp.cells.ring1.n
    judged = far & ((c < r) & (r < c + n) if rings[0] == rings[1] else True)
    np.testing.assert_array_equal(inside[judged], truth[judged])
    if rings[0] == rings[1]:
        # outside the band nothing is laid
        out = ~((c < r) & (r < c + n))
        assert not has[out].any()


@pytest.mark.parametrize("name, rings, deg", SPACE_CASES)
def test_lookup(name, rings, deg):
    sp = space_of(name, rings, deg)
    np.testing.assert_array_equal(sp.lookup(sp.col, sp.row), np.arange(len(sp)))
    rng = np.random.default_rng(2)
    c = rng.integers(-3, sp.ncols + 3, (50, 40))
    r = rng.integers(-3, sp.nrows + 3, (50, 40))
    where = {
        (a, b): m for m, (a, b) in enumerate(zip(sp.col.tolist(), sp.row.tolist(), strict=True))
    }
    want = np.vectorize(lambda a, b: where.get((int(a), int(b)), -1))(c, r)
    got = sp.lookup(c, r)
    assert got.shape == (50, 40)
    np.testing.assert_array_equal(got, want)
    # keys of other rows and columns never alias (row == nrows is not the next column)
    assert np.all(sp.lookup(sp.col, np.full_like(sp.row, sp.nrows)) == -1)
    assert np.all(sp.lookup(sp.col - sp.ncols, sp.row) == -1)


def test_lookup_in_an_empty_space():
    sp = space_of("triangle", (0, 0), 20.0)
    assert len(sp) == 0
    got = sp.lookup(np.arange(6), np.arange(6))
    np.testing.assert_array_equal(got, -1)
    np.testing.assert_array_equal(sp.transpose().lookup(np.arange(6), np.arange(6)), -1)


@pytest.mark.parametrize("name, rings, deg", SPACE_CASES)
def test_transpose(name, rings, deg):
    sp = space_of(name, rings, deg)
    tr = sp.transpose()
    assert tr.transposed and not sp.transposed
    assert (tr.ncols, tr.nrows) == (sp.nrows, sp.ncols)
    np.testing.assert_array_equal(tr.col_arc, sp.row_arc)
    np.testing.assert_array_equal(tr.row_arc, sp.col_arc)
    assert len(tr) == len(sp)
    assert np.all(np.diff(tr.keys()) > 0)
    assert set(zip(tr.col.tolist(), tr.row.tolist(), tr.src.tolist(), strict=True)) == set(
        zip(sp.row.tolist(), sp.col.tolist(), sp.src.tolist(), strict=True)
    )
    # lookup is consistent both ways
    rng = np.random.default_rng(4)
    c = rng.integers(0, sp.ncols, 3000)
    r = rng.integers(0, sp.nrows, 3000)
    a, b = sp.lookup(c, r), tr.lookup(r, c)
    np.testing.assert_array_equal(a >= 0, b >= 0)
    np.testing.assert_array_equal(sp.src[a[a >= 0]], tr.src[b[b >= 0]])
    if len(sp):
        # each transposed piece, at (s2, s), is the original one at (s, s2)
        ka, kb = a[a >= 0], b[b >= 0]
        s = rng.uniform(0, 1, ka.shape) * sp.widths[ka]
        s2 = rng.uniform(0, 1, ka.shape) * sp.heights[ka]
        for h0, h1 in ((sp.lower, tr.lower), (sp.upper, tr.upper)):
            np.testing.assert_allclose(evaluate(h1[kb], s2, s), evaluate(h0[ka], s, s2))
        # lower stays lower (A, B > 0), upper stays upper
        assert np.all(tr.lower[:, :2] > 0) and np.all(tr.upper[:, :2] < 0)
        # corners in the transposed order LL, LR, UL, UR
        w, h = tr.widths, tr.heights
        z = np.zeros(len(tr))
        corners = np.column_stack(
            [
                np.minimum(evaluate(tr.lower, p, q), evaluate(tr.upper, p, q))
                for p, q in ((z, z), (w, z), (z, h), (w, h))
            ]
        )
        np.testing.assert_allclose(tr.corners, corners, rtol=0, atol=1e-12)
    # twice is the identity
    tt = tr.transpose()
    assert not tt.transposed
    for f in ("col", "row", "src", "lower", "upper", "corners", "col_arc", "row_arc"):
        np.testing.assert_array_equal(getattr(tt, f), getattr(sp, f))


@pytest.mark.parametrize("name", ["random2", "two_parts", "letter_a", "random3"])
def test_transpose_is_the_swapped_ring_pair(name):
    # for two rings, swapping the fingers gives the transposed space
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            if a == b:
                continue
            tr = space_of(name, (a, b), 20.0).transpose()
            sw = space_of(name, (b, a), 20.0)
            np.testing.assert_array_equal(tr.col, sw.col)
            np.testing.assert_array_equal(tr.row, sw.row)
            for f in ("lower", "upper"):
                x, y = getattr(tr, f), getattr(sw, f)
                nx = x / np.hypot(x[:, 0], x[:, 1])[:, None]
                ny = y / np.hypot(y[:, 0], y[:, 1])[:, None]
                np.testing.assert_allclose(nx, ny, rtol=0, atol=1e-9)


# ---------------------------------------------------------------- graspable_set

G_CASES = [
    pytest.param(name, rings, deg, id=f"{name}-{rings[0]}{rings[1]}-{deg:g}")
    for name, rings in ring_pairs(RANDOM)
    for deg in (10.0, 20.0, 30.0)
]


@functools.cache
def g_of(name, rings, deg, mode="both"):
    return icropt.graspable_set(OBJECTS[name], half_angle_deg=deg, rings=rings, mode=mode)


@pytest.mark.parametrize("name, rings, deg", G_CASES)
def test_graspable_set_matches_wrench_test(name, rings, deg):
    obj = grasp_object(name)
    g = g_of(name, rings, deg)
    r1, r2 = (obj.rings[r] for r in rings)
    L1, L2 = r1.length, r2.length
    tol = EXACT_RTOL * obj.scale
    assert g.is_valid
    if not g.is_empty:
        x0, y0, x1, y1 = g.bounds
        assert x0 >= -tol and y0 >= -tol and x1 <= L1 + tol and y1 <= L2 + tol
    rng = np.random.default_rng(zlib.crc32(f"{name}{rings}{deg}".encode()))
    x = rng.uniform(0, L1, N_UNIFORM)
    y = rng.uniform(0, L2, N_UNIFORM)
    cells = cells_of(name, rings, deg)
    if len(cells):  # and some inside every piece, so that small G are hit too
        poly, cnt = piece_polygons(cells)
        w = rng.exponential(1.0, (len(cells), N_PER_PIECE, 6))
        w *= np.arange(6)[None, None, :] < cnt[:, None, None]
        w /= w.sum(axis=2, keepdims=True)
        pts = np.einsum("kmv,kvd->kmd", w, poly).reshape(-1, 2)
        x, y = np.concatenate([x, pts[:, 0]]), np.concatenate([y, pts[:, 1]])
    truth = in_g_at_arc(obj, rings, np.deg2rad(deg), x, y)
    if g.is_empty:
        inside = np.zeros(x.shape, dtype=bool)
        far = np.ones(x.shape, dtype=bool)
    else:
        shapely.prepare(g)
        boundary = g.boundary
        shapely.prepare(boundary)
        inside = shapely.contains_xy(g, x, y)
        far = ~shapely.dwithin(boundary, shapely.points(x, y), BOUNDARY_RTOL * obj.scale)
    assert far.mean() > 0.99
    agree = (inside == truth)[far]
    bad = np.flatnonzero(far & (inside != truth))
    assert agree.mean() >= AGREEMENT, (
        f"{len(bad)} of {far.sum()} samples disagree, e.g. (u, u') = "
        f"{list(zip(x[bad[:5]].round(6).tolist(), y[bad[:5]].round(6).tolist(), strict=True))}: "
        f"G says {inside[bad[:5]].tolist()}"
    )
    if len(cells):
        assert truth.any() and inside.any()
    else:
        assert g.is_empty and not truth[far].any()


@pytest.mark.parametrize("name", RANDOM + ["letter_a", "letter_o", "two_parts"])
@pytest.mark.parametrize("deg", [10.0, 20.0, 30.0])
def test_graspable_set_same_ring_symmetric(name, deg):
    obj = grasp_object(name)
    for r in range(len(obj.rings)):
        g = g_of(name, (r, r), deg)
        L = obj.rings[r].length
        diff = g.symmetric_difference(swap_axes(g)).area
        assert diff <= 1e-12 * L * L + 1e-9 * g.area


@pytest.mark.parametrize("name", RANDOM + ["two_parts"])
def test_graspable_set_swapped_rings(name):
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(a + 1, len(obj.rings)):
            g = g_of(name, (a, b), 20.0)
            h = g_of(name, (b, a), 20.0)
            scale = obj.rings[a].length * obj.rings[b].length
            assert g.symmetric_difference(swap_axes(h)).area <= 1e-12 * scale + 1e-9 * g.area


@pytest.mark.parametrize("name, rings, deg", G_CASES)
def test_graspable_set_area_is_the_sum_of_the_pieces(name, rings, deg):
    g = g_of(name, rings, deg)
    cells = cells_of(name, rings, deg)
    poly, cnt = piece_polygons(cells)
    total = sum(shoelace_area(poly[m, : cnt[m]]) for m in range(len(cells)))
    assert g.area == pytest.approx(total, rel=1e-9, abs=1e-15)


@pytest.mark.parametrize("name", ["random0", "random2", "letter_o"])
def test_graspable_set_modes(name):
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            both, sq, st = (g_of(name, (a, b), 20.0, mode) for mode in MODES)
            assert sq.intersection(st).area <= 1e-12
            assert both.symmetric_difference(sq.union(st)).area <= 1e-12 + 1e-9 * both.area


def test_graspable_set_rectangle_has_four_components():
    t = np.tan(np.deg2rad(20.0))
    g = icropt.graspable_set(shapes.rectangle(), half_angle_deg=20.0)
    assert g.geom_type == "MultiPolygon"
    parts = sorted(g.geoms, key=lambda p: p.bounds)
    assert len(parts) == 4
    long_edges, short_edges = 4 - (2 - t) ** 2, 1 - (1 - 2 * t) ** 2
    boxes = [(0, 3, 2, 5), (2, 5, 3, 6), (3, 0, 5, 2), (5, 2, 6, 3)]
    areas = [long_edges, short_edges, long_edges, short_edges]
    for part, box, area in zip(parts, boxes, areas, strict=True):
        np.testing.assert_allclose(part.bounds, box, atol=1e-12)
        assert part.area == pytest.approx(area, rel=1e-12)
        assert len(part.interiors) == 0
    assert g.area == pytest.approx(2 * long_edges + 2 * short_edges, rel=1e-12)
    # the same with mu, and with the polygon given as WKT or an array
    g_mu = icropt.graspable_set(shapes.rectangle(), mu=t)
    g_wkt = icropt.graspable_set("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", half_angle_deg=20.0)
    g_arr = icropt.graspable_set(np.array([(0, 0), (2, 0), (2, 1), (0, 1)]), half_angle_deg=20.0)
    for other in (g_mu, g_wkt, g_arr):
        assert g.symmetric_difference(other).area < 1e-12


def test_graspable_set_rectangle_merges_at_30_degrees():
    # at 30 degrees the short-edge cells are full; the long-edge bands reach their corners
    g = icropt.graspable_set(shapes.rectangle(), half_angle_deg=30.0)
    t = np.tan(np.deg2rad(30.0))
    assert g.area == pytest.approx(2 * (4 - (2 - t) ** 2) + 2 * 1.0, rel=1e-12)


def test_graspable_set_triangle_is_empty():
    for deg in (10.0, 20.0, 30.0):
        g = icropt.graspable_set(shapes.triangle(), half_angle_deg=deg)
        assert g.is_empty and g.area == 0.0
    assert not icropt.graspable_set(shapes.triangle(), half_angle_deg=31.0).is_empty


def test_graspable_set_hole_pair_is_stretch():
    # two_parts ring 2 is the square hole of side 1: opposite hole sides stretch
    g = icropt.graspable_set(shapes.two_parts(), half_angle_deg=20.0, rings=(2, 2))
    st = icropt.graspable_set(shapes.two_parts(), half_angle_deg=20.0, rings=(2, 2), mode="stretch")
    sq = icropt.graspable_set(shapes.two_parts(), half_angle_deg=20.0, rings=(2, 2), mode="squeeze")
    t = np.tan(np.deg2rad(20.0))
    assert sq.is_empty
    assert g.area == pytest.approx(4 * (1 - (1 - t) ** 2), rel=1e-12)
    assert g.symmetric_difference(st).area < 1e-12


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"rings": (0, 3)}, r"rings must hold ring numbers in 0\.\.2"),
        ({"rings": (-1, 0)}, "rings must hold ring numbers"),
        ({"rings": (0,)}, "rings must be a pair of ring numbers"),
        ({"rings": (0.0, 1)}, "rings must hold ring numbers"),
        ({"mode": "pinch"}, "mode must be one of both, squeeze, stretch"),
        ({"half_angle_deg": 90.0}, r"half_angle_deg must lie in \[0, 90\)"),
        ({"half_angle_deg": 20.0, "mu": 0.3}, "not both"),
    ],
)
def test_graspable_set_parameter_errors(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        icropt.graspable_set(shapes.two_parts(), **kwargs)
