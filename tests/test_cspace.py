"""Tests of icropt.cspace and icropt.graspable_set: G on the extended grid and merged.

The layout is checked against its definition, cell by cell
(``support_core.laid_cells``: copies shifted by whole periods, on one ring
only those in the band ``c < r < c + n``); G itself is judged by the
independent wrench test: random samples farther than ``BOUNDARY_RTOL * scale``
from G's boundary must agree with it.
"""

from __future__ import annotations

import functools
import zlib

import numpy as np
import pytest
import shapely
from shapely import affinity
from shapely.geometry import Polygon
from support import (
    BOUNDARY_RTOL,
    EXACT_RTOL,
    in_g_at_arc,
    objects_with_holes,
    random_polygon_with_holes,
    shoelace_area,
)
from support_core import G_AREA_RTOL, LINE_ATOL, laid_cells, pixel_disc, rotate_start

import icropt
from icropt import shapes
from icropt.cells import FULL, MODES, graspable_cells, piece_polygons, transposed
from icropt.cspace import configuration_space
from icropt.errors import ParameterError

#: Agreement required between G and the wrench test away from G's boundary.
AGREEMENT = 0.999
#: Uniform samples per ring pair for graspable_set, and extra ones inside each piece.
N_UNIFORM = 10_000
N_PER_PIECE = 10
#: Areas of graspable sets and their differences: support_core.G_AREA_RTOL times the
#: domain's area (absolute part) and this times the set's area (relative part,
#: shapely's overlay rounding).
G_OVERLAY_RTOL = 1e-9

OBJECTS = {
    **objects_with_holes(),
    "random3": random_polygon_with_holes(3, n_outer=16, n_holes=2),
    "rectangle": shapes.rectangle(),
    "triangle": shapes.triangle(),
    "ellipse": shapes.ellipse(24),
    "pixel_disc": Polygon(rotate_start(pixel_disc(4)[0], 2)),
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


def triples(*arrays):
    return list(zip(*(np.asarray(a).tolist() for a in arrays), strict=True))


def laid_run_cells(sp):
    """The full cells of the laid runs: (col, row, run_src) triples in order."""
    out = []
    for c, r0, r1, t in zip(sp.run_col, sp.run_r0, sp.run_r1, sp.run_src, strict=True):
        out += [(int(c), int(r), int(t)) for r in range(r0, r1 + 1)]
    return out


def run_of_cell(cells):
    """(i, j) -> index of the run holding the full cell (i, j)."""
    out = {}
    for t, (i, j0, j1) in enumerate(triples(cells.run_i, cells.run_j0, cells.run_j1)):
        out.update({(i, j): t for j in range(j0, j1 + 1)})
    return out


# ---------------------------------------------------------------- extended grid


@pytest.mark.parametrize("name, rings, deg", SPACE_CASES)
def test_extended_grid_layout(name, rings, deg):
    cells = cells_of(name, rings, deg)
    sp = space_of(name, rings, deg)
    r1, r2 = cells.ring1, cells.ring2
    n1, n2 = r1.n, r2.n
    same = rings[0] == rings[1]
    assert (sp.ncols, sp.nrows) == ((2 * n1, 3 * n1) if same else (2 * n1, 2 * n2))
    assert sp.cells is cells and sp.tol == cells.tol
    # arc length at every extended column / row boundary
    c = np.arange(sp.ncols + 1)
    np.testing.assert_allclose(sp.col_arc, r1.arc[c % n1] + (c // n1) * r1.length, rtol=EXACT_RTOL)
    r = np.arange(sp.nrows + 1)
    np.testing.assert_allclose(sp.row_arc, r2.arc[r % n2] + (r // n2) * r2.length, rtol=EXACT_RTOL)
    # every copy of every non-empty cell, by the definition, and nothing else
    full = cells.expanded()
    want = laid_cells(cells, sp.ncols, sp.nrows)
    explicit = {(int(i), int(j)): m for m, (i, j) in enumerate(triples(cells.i, cells.j))}
    runs = run_of_cell(cells)
    want_explicit, want_full = set(), set()
    for (cc, rr), m in want.items():
        key = (int(full.i[m]), int(full.j[m]))
        if key in explicit:
            want_explicit.add((cc, rr, explicit[key]))
        else:
            want_full.add((cc, rr, runs[key]))
    got = triples(sp.col, sp.row, sp.src)
    assert len(got) == len(set(got)) == len(sp)
    assert set(got) == want_explicit
    got_full = laid_run_cells(sp)
    assert len(got_full) == len(set(got_full))
    assert set(got_full) == want_full
    assert sp.n_laid == len(want) == len(sp) + len(got_full)
    # one ring: each cell twice in the band (u in [0, L) and [L, 2L)); two rings: four times
    assert sp.n_laid == len(cells) * (2 if same else 4)
    # explicit pieces sorted by (col, row); runs by (col, r0), within one column
    keys = sp.piece_keys
    np.testing.assert_array_equal(keys, sp.col * sp.nrows + sp.row)
    assert np.all(np.diff(keys) > 0)
    assert np.all(np.diff(sp.run_col * sp.nrows + sp.run_r0) > 0)
    assert np.all(sp.run_r0 <= sp.run_r1)
    # each copy reads its source's data, and its cell has the source's size
    idx = np.arange(len(sp))
    np.testing.assert_array_equal(sp.lower_of(idx), cells.lower[sp.src])
    np.testing.assert_array_equal(sp.upper_of(idx), cells.upper[sp.src])
    for corner in range(4):
        for strict in (False, True):
            v = cells.corners[sp.src, corner]
            want_in = v > cells.tol if strict else v >= -cells.tol
            np.testing.assert_array_equal(sp.corner_in(corner, strict), want_in)
    tol = EXACT_RTOL * grasp_object(name).scale
    np.testing.assert_allclose(sp.widths, r1.edge_lengths[cells.i[sp.src]], rtol=0, atol=tol)
    np.testing.assert_allclose(sp.heights, r2.edge_lengths[cells.j[sp.src]], rtol=0, atol=tol)


@pytest.mark.parametrize("name, rings, deg", SPACE_CASES)
def test_occupancy_lookup_and_kinds(name, rings, deg):
    cells = cells_of(name, rings, deg)
    sp = space_of(name, rings, deg)
    full = cells.expanded()
    want = laid_cells(cells, sp.ncols, sp.nrows)
    explicit = set(triples(cells.i, cells.j))
    grid = np.zeros((sp.ncols, sp.nrows), dtype=np.int8)
    for (c, r), m in want.items():
        grid[c, r] = 1 if (full.i[m], full.j[m]) in explicit else 2
    occ = sp.occupancy()
    assert occ.dtype == np.int8 and occ.shape == (sp.ncols, sp.nrows)
    np.testing.assert_array_equal(occ, grid)
    # lookup: the explicit piece of every cell, -1 elsewhere (outside the grid too)
    c, r = np.meshgrid(np.arange(-2, sp.ncols + 2), np.arange(-2, sp.nrows + 2), indexing="ij")
    where = {(a, b): m for m, (a, b) in enumerate(triples(sp.col, sp.row))}
    want_k = np.vectorize(lambda a, b: where.get((int(a), int(b)), -1))(c, r)
    got = sp.lookup(c, r)
    assert got.shape == c.shape
    np.testing.assert_array_equal(got, want_k)
    np.testing.assert_array_equal(sp.lookup(sp.col, sp.row), np.arange(len(sp)))
    # keys of other rows and columns never alias (row == nrows is not the next column)
    assert np.all(sp.lookup(sp.col, np.full_like(sp.row, sp.nrows)) == -1)
    assert np.all(sp.lookup(sp.col - sp.ncols, sp.row) == -1)
    # full_at: exactly the cells of the runs
    padded = np.zeros((sp.ncols + 4, sp.nrows + 4), dtype=np.int8)
    padded[2:-2, 2:-2] = grid
    np.testing.assert_array_equal(sp.full_at(c, r), padded == 2)
    # kind_at: every non-empty cell's kind, explicit or full
    for (cc, rr), m in want.items():
        assert sp.kind_at(cc, rr) == full.kind[m], (cc, rr)


def test_lookup_in_an_empty_space():
    sp = space_of("triangle", (0, 0), 20.0)
    assert len(sp) == 0 and sp.n_laid == 0
    np.testing.assert_array_equal(sp.lookup(np.arange(6), np.arange(6)), -1)
    assert not sp.full_at(np.arange(6), np.arange(6)).any()
    assert not sp.occupancy().any()
    assert sp.sums.shape == (0, 2)


@pytest.mark.parametrize("name, rings, deg", SPACE_CASES)
def test_extended_grid_is_periodic_g(name, rings, deg):
    """Samples of the extended domain: in a laid piece iff force closure (mod the periods)."""
    obj = grasp_object(name)
    sp = space_of(name, rings, deg)
    rng = np.random.default_rng(zlib.crc32(f"{name}{rings}{deg}".encode()))
    x = rng.uniform(0, sp.col_arc[-1], 3000)
    y = rng.uniform(0, sp.row_arc[-1], 3000)
    occ = sp.occupancy()
    cc, rr = np.nonzero(occ)
    if cc.size:  # and some inside every laid cell
        m = np.repeat(np.arange(cc.size), 3)
        w = sp.col_arc[cc + 1] - sp.col_arc[cc]
        h = sp.row_arc[rr + 1] - sp.row_arc[rr]
        x = np.concatenate([x, sp.col_arc[cc[m]] + rng.uniform(0, 1, m.shape) * w[m]])
        y = np.concatenate([y, sp.row_arc[rr[m]] + rng.uniform(0, 1, m.shape) * h[m]])
    c = np.clip(np.searchsorted(sp.col_arc, x, side="right") - 1, 0, sp.ncols - 1)
    r = np.clip(np.searchsorted(sp.row_arc, y, side="right") - 1, 0, sp.nrows - 1)
    k = sp.lookup(c, r)
    has = k >= 0
    full = sp.full_at(c, r)
    assert not (has & full).any()
    pad = np.array([[1.0, 1.0, -np.inf]])
    lo = np.vstack([sp.lower_of(np.arange(len(sp))), pad])[k]
    up = np.vstack([sp.upper_of(np.arange(len(sp))), -pad])[k]
    s, s2 = x - sp.col_arc[c], y - sp.row_arc[r]
    inside = full | (has & (evaluate(lo, s, s2) > 0) & (evaluate(up, s, s2) > 0))
    bound = BOUNDARY_RTOL * obj.scale
    far = ~has | ((line_distance(lo, s, s2) > bound) & (line_distance(up, s, s2) > bound))
    truth = in_g_at_arc(obj, rings, np.deg2rad(deg), x, y)
    n = sp.cells.ring1.n
    band = (c < r) & (r < c + n) if rings[0] == rings[1] else np.ones(c.shape, dtype=bool)
    judged = far & band
    np.testing.assert_array_equal(inside[judged], truth[judged])
    # full cells are in G everywhere, however close to their sides
    assert truth[full].all()
    if rings[0] == rings[1]:
        # outside the band nothing is laid
        assert not (has | full)[~band].any()
        cg, rg = np.meshgrid(np.arange(sp.ncols), np.arange(sp.nrows), indexing="ij")
        assert not occ[~((cg < rg) & (rg < cg + n))].any()


@pytest.mark.parametrize("name, rings, deg", SPACE_CASES)
def test_sums(name, rings, deg):
    sp = space_of(name, rings, deg)
    cells = sp.cells
    ext = sp.sums
    assert ext.shape == (cells.n_explicit, 2)
    if cells.n_explicit == 0:
        return
    # from the vertices of each explicit piece's polygon, in its cell's coordinates
    poly, _ = piece_polygons(cells)
    x = poly[..., 0] - cells.ring1.arc[cells.i][:, None]
    y = poly[..., 1] - cells.ring2.arc[cells.j][:, None]
    t = x + y
    want = np.column_stack([t.max(axis=1), t.min(axis=1)])
    tol = LINE_ATOL * grasp_object(name).scale
    np.testing.assert_allclose(ext, want, rtol=0, atol=tol)


@pytest.mark.parametrize("name", ["random2", "two_parts", "letter_a", "random3", "letter_o"])
def test_transposed_cells_give_the_swapped_space(name):
    # for two rings, the space of the transposed pieces is the swapped ring pair's
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            if a == b:
                continue
            tr = configuration_space(transposed(cells_of(name, (a, b), 35.0)))
            sw = space_of(name, (b, a), 35.0)
            assert (tr.ncols, tr.nrows) == (sw.ncols, sw.nrows)
            np.testing.assert_array_equal(tr.col_arc, sw.col_arc)
            np.testing.assert_array_equal(tr.row_arc, sw.row_arc)
            for f in ("col", "row", "run_col", "run_r0", "run_r1"):
                np.testing.assert_array_equal(getattr(tr, f), getattr(sw, f), err_msg=f)
            np.testing.assert_array_equal(tr.occupancy(), sw.occupancy())
            for corner in range(4):
                np.testing.assert_array_equal(tr.corner_in(corner), sw.corner_in(corner))
            idx = np.arange(len(tr))
            for x, y in (
                (tr.lower_of(idx), sw.lower_of(idx)),
                (tr.upper_of(idx), sw.upper_of(idx)),
            ):
                nx = x / np.hypot(x[:, 0], x[:, 1])[:, None]
                ny = y / np.hypot(y[:, 0], y[:, 1])[:, None]
                np.testing.assert_allclose(nx, ny, rtol=0, atol=LINE_ATOL)


# ---------------------------------------------------------------- graspable_set

G_CASES = [
    pytest.param(name, rings, deg, id=f"{name}-{rings[0]}{rings[1]}-{deg:g}")
    for name, rings in ring_pairs(RANDOM + ["ellipse"])
    for deg in (10.0, 20.0, 35.0)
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
    cells = cells_of(name, rings, deg).expanded()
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


@pytest.mark.parametrize("name", RANDOM + ["letter_a", "letter_o", "two_parts", "ellipse"])
@pytest.mark.parametrize("deg", [10.0, 20.0, 35.0])
def test_graspable_set_same_ring_symmetric(name, deg):
    obj = grasp_object(name)
    for r in range(len(obj.rings)):
        g = g_of(name, (r, r), deg)
        L = obj.rings[r].length
        diff = g.symmetric_difference(swap_axes(g)).area
        assert diff <= G_AREA_RTOL * L * L + G_OVERLAY_RTOL * g.area


@pytest.mark.parametrize("name", RANDOM + ["two_parts"])
def test_graspable_set_swapped_rings(name):
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(a + 1, len(obj.rings)):
            g = g_of(name, (a, b), 20.0)
            h = g_of(name, (b, a), 20.0)
            scale = obj.rings[a].length * obj.rings[b].length
            assert (
                g.symmetric_difference(swap_axes(h)).area
                <= G_AREA_RTOL * scale + G_OVERLAY_RTOL * g.area
            )


@pytest.mark.parametrize("name, rings, deg", G_CASES)
def test_graspable_set_area_is_the_sum_of_the_pieces(name, rings, deg):
    g = g_of(name, rings, deg)
    cells = cells_of(name, rings, deg).expanded()
    poly, cnt = piece_polygons(cells)
    total = sum(shoelace_area(poly[m, : cnt[m]]) for m in range(len(cells)))
    assert g.area == pytest.approx(total, rel=G_OVERLAY_RTOL, abs=G_AREA_RTOL**2)
    # the full pieces (the runs' cells among them) are whole cells
    l1, l2 = cells.sizes
    full = cells.label == FULL
    areas = np.array([shoelace_area(poly[m, : cnt[m]]) for m in np.flatnonzero(full)])
    np.testing.assert_allclose(areas, (l1 * l2)[full], rtol=G_OVERLAY_RTOL)


@pytest.mark.parametrize("name", ["random0", "random2", "letter_o"])
def test_graspable_set_modes(name):
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            both, sq, st = (g_of(name, (a, b), 20.0, mode) for mode in MODES)
            assert sq.intersection(st).area <= G_AREA_RTOL
            diff = both.symmetric_difference(sq.union(st)).area
            assert diff <= G_AREA_RTOL + G_OVERLAY_RTOL * both.area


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
        np.testing.assert_allclose(part.bounds, box, atol=EXACT_RTOL)
        assert part.area == pytest.approx(area, rel=EXACT_RTOL)
        assert len(part.interiors) == 0
    assert g.area == pytest.approx(2 * long_edges + 2 * short_edges, rel=EXACT_RTOL)
    # the same with mu, and with the polygon given as WKT or an array
    g_mu = icropt.graspable_set(shapes.rectangle(), mu=t)
    g_wkt = icropt.graspable_set("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", half_angle_deg=20.0)
    g_arr = icropt.graspable_set(np.array([(0, 0), (2, 0), (2, 1), (0, 1)]), half_angle_deg=20.0)
    for other in (g_mu, g_wkt, g_arr):
        assert g.symmetric_difference(other).area < G_AREA_RTOL


def test_graspable_set_rectangle_merges_at_30_degrees():
    # at 30 degrees the short-edge cells are full (runs); the long-edge bands reach their corners
    cells = graspable_cells(icropt.grasp_object(shapes.rectangle()), (0, 0), np.deg2rad(30.0))
    assert cells.n_full_runs == 2
    g = icropt.graspable_set(shapes.rectangle(), half_angle_deg=30.0)
    t = np.tan(np.deg2rad(30.0))
    assert g.area == pytest.approx(2 * (4 - (2 - t) ** 2) + 2 * 1.0, rel=EXACT_RTOL)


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
    assert g.area == pytest.approx(4 * (1 - (1 - t) ** 2), rel=EXACT_RTOL)
    assert g.symmetric_difference(st).area < G_AREA_RTOL


def test_graspable_set_of_a_pixel_contour_is_merged_and_unmerged_alike():
    geom = OBJECTS["pixel_disc"]
    g = icropt.graspable_set(geom, half_angle_deg=35.0)
    raw = icropt.grasp_object(geom, merge_collinear=False)
    h = icropt.graspable_set(raw, half_angle_deg=35.0)
    L = raw.rings[0].length
    assert g.area > 0 and g.symmetric_difference(h).area <= G_AREA_RTOL * L * L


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
