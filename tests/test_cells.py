"""Tests of icropt.cells: the graspable pieces G_ij against the wrench-space test.

Every piece is checked against dense random sampling of the configuration
space with the independent wrench test (``support.in_g_by_wrench``): a sample
is in G exactly when it satisfies both half-planes of its cell's piece, for
every sample farther than ``BOUNDARY_RTOL * scale`` from both lines.
"""

from __future__ import annotations

import functools
import zlib

import numpy as np
import pytest
import shapely
from support import (
    BOUNDARY_RTOL,
    EXACT_RTOL,
    SAMPLED_HALF_ANGLES,
    RECT_2x1,
    contacts_on_edges,
    in_g_by_wrench,
    objects_with_holes,
    shoelace_area,
)

import icropt
from icropt import shapes
from icropt.cells import (
    FULL,
    MODES,
    PARTIAL,
    candidate_pairs,
    count_candidate_pairs,
    graspable_cells,
    piece_polygons,
)
from icropt.errors import ParameterError
from icropt.force_closure import SQUEEZE, STRETCH

#: Uniform samples of the whole ring-pair domain per case.
N_UNIFORM = 3000
#: Samples per candidate cell (empty or not) and per piece.
N_PER_CELL = 6
N_PER_PIECE = 8

OBJECTS = {**objects_with_holes(), "rectangle": shapes.rectangle(), "triangle": shapes.triangle()}


@functools.cache
def grasp_object(name):
    return icropt.grasp_object(OBJECTS[name])


@functools.cache
def cells_of(name, rings, deg, mode):
    return graspable_cells(grasp_object(name), rings, np.deg2rad(deg), mode)


def all_ring_pairs():
    out = []
    for name in OBJECTS:
        k = len(grasp_object(name).rings)
        out += [(name, (a, b)) for a in range(k) for b in range(k)]
    return out


CASES = [
    pytest.param(name, rings, deg, mode, id=f"{name}-{rings[0]}{rings[1]}-{deg:g}-{mode}")
    for name, rings in all_ring_pairs()
    for deg in SAMPLED_HALF_ANGLES
    for mode in MODES
]


def evaluate(h, s, s2):
    return h[:, 0] * s + h[:, 1] * s2 + h[:, 2]


def line_distance(h, s, s2):
    return np.abs(evaluate(h, s, s2)) / np.hypot(h[:, 0], h[:, 1])


def piece_index(cells):
    """(n1, n2) array: index of the piece of each cell, -1 where there is none."""
    table = np.full((cells.ring1.n, cells.ring2.n), -1, dtype=np.intp)
    table[cells.i, cells.j] = np.arange(len(cells))
    return table


def distinct_vertices(poly, count, tol):
    """A piece's vertices without consecutive repeats (closing one included)."""
    pts = poly[:count]
    keep = [0]
    for k in range(1, len(pts)):
        if np.hypot(*(pts[k] - pts[keep[-1]])) > tol:
            keep.append(k)
    pts = pts[keep]
    while len(pts) > 1 and np.hypot(*(pts[-1] - pts[0])) <= tol:
        pts = pts[:-1]
    return pts


def samples(rng, cells, scale):
    """Edge indices and local arc lengths of the samples of one ring pair.

    Uniform over the domain, plus some in every candidate cell (so that empty
    cells are checked to be empty) and inside every piece (random convex
    combinations of its vertices, so that thin pieces are hit too).
    """
    r1, r2 = cells.ring1, cells.ring2
    u = rng.uniform(0, r1.length, N_UNIFORM)
    u2 = rng.uniform(0, r2.length, N_UNIFORM)
    i = np.clip(np.searchsorted(r1.arc, u, side="right") - 1, 0, r1.n - 1)
    j = np.clip(np.searchsorted(r2.arc, u2, side="right") - 1, 0, r2.n - 1)
    ii, jj = [i], [j]
    ss, ss2 = [u - r1.arc[i]], [u2 - r2.arc[j]]
    ci, cj = candidate_pairs(r1, r2, cells.alpha)
    ci, cj = np.repeat(ci, N_PER_CELL), np.repeat(cj, N_PER_CELL)
    ii.append(ci)
    jj.append(cj)
    ss.append(rng.uniform(0, 1, ci.shape) * r1.edge_lengths[ci])
    ss2.append(rng.uniform(0, 1, cj.shape) * r2.edge_lengths[cj])
    if len(cells):
        poly, cnt = piece_polygons(cells)
        w = rng.exponential(1.0, (len(cells), N_PER_PIECE, 6))
        w *= np.arange(6)[None, None, :] < cnt[:, None, None]
        w /= w.sum(axis=2, keepdims=True)
        pts = np.einsum("kmv,kvd->kmd", w, poly)
        pi, pj = np.repeat(cells.i, N_PER_PIECE), np.repeat(cells.j, N_PER_PIECE)
        ii.append(pi)
        jj.append(pj)
        ss.append(pts[..., 0].ravel() - r1.arc[pi])
        ss2.append(pts[..., 1].ravel() - r2.arc[pj])
        # next to both lines of every piece, on either side, at distances from
        # 1e-8 to 1e-3 of the object's size: the lines are where they should be
        for h in (cells.lower, cells.upper):
            m = np.repeat(np.arange(len(cells)), N_PER_PIECE)
            l1, l2 = r1.edge_lengths[cells.i[m]], r2.edge_lengths[cells.j[m]]
            a, b = rng.uniform(0, 1, m.shape) * l1, rng.uniform(0, 1, m.shape) * l2
            hm = h[m]
            norm = np.hypot(hm[:, 0], hm[:, 1])
            off = evaluate(hm, a, b) / norm
            dist = scale * 10.0 ** rng.uniform(-8, -3, m.shape) * rng.choice([-1, 1], m.shape)
            step = (dist - off) / norm
            a, b = a + step * hm[:, 0], b + step * hm[:, 1]
            ok = (a >= 0) & (a <= l1) & (b >= 0) & (b <= l2)
            ii.append(cells.i[m][ok])
            jj.append(cells.j[m][ok])
            ss.append(a[ok])
            ss2.append(b[ok])
    return tuple(np.concatenate(a) for a in (ii, ss, jj, ss2))


# ---------------------------------------------------------------- against sampling


@pytest.mark.parametrize("name, rings, deg, mode", CASES)
def test_pieces_match_wrench_sampling(name, rings, deg, mode):
    obj = grasp_object(name)
    cells = cells_of(name, rings, deg, mode)
    alpha = np.deg2rad(deg)
    rng = np.random.default_rng(zlib.crc32(f"{name}{rings}{deg}{mode}".encode()))
    i, s, j, s2 = samples(rng, cells, obj.scale)
    truth = in_g_by_wrench(cells.ring1, i, s, cells.ring2, j, s2, alpha, mode)
    k = piece_index(cells)[i, j]
    has = k >= 0
    kk = np.where(has, k, 0)
    pad = np.array([[1.0, 1.0, -np.inf]])  # stands in for a piece where there is none
    lo = np.vstack([cells.lower, pad])[np.where(has, k, -1)]
    up = np.vstack([cells.upper, -pad])[np.where(has, k, -1)]
    inside = has & (evaluate(lo, s, s2) > 0) & (evaluate(up, s, s2) > 0)
    far = ~has | (
        (line_distance(lo, s, s2) > BOUNDARY_RTOL * obj.scale)
        & (line_distance(up, s, s2) > BOUNDARY_RTOL * obj.scale)
    )
    assert far.mean() > 0.95
    bad = far & (inside != truth)
    if bad.any():
        b = np.flatnonzero(bad)[:5]
        pytest.fail(
            f"{bad.sum()} of {far.sum()} samples disagree, e.g. edges (i, j) = "
            f"{list(zip(i[b].tolist(), j[b].tolist(), strict=True))} at (s, s2) = "
            f"{list(zip(s[b].round(6).tolist(), s2[b].round(6).tolist(), strict=True))}: "
            f"pieces say {inside[b].tolist()}, wrench test says {truth[b].tolist()}"
        )
    # the polygons of the pieces hold the same samples as their half-planes
    if len(cells):
        poly, cnt = piece_polygons(cells)
        geoms = shapely.polygons(np.concatenate([poly, poly[:, :1]], axis=1))
        x = s + cells.ring1.arc[i]
        y = s2 + cells.ring2.arc[j]
        in_poly = has & shapely.contains_xy(geoms[kk], x, y)
        np.testing.assert_array_equal(in_poly[far], inside[far])
    # the sample is meaningful where G is not empty
    if len(cells):
        assert truth.any()


@pytest.mark.parametrize("name, rings, deg, mode", CASES)
def test_piece_structure(name, rings, deg, mode):
    obj = grasp_object(name)
    cells = cells_of(name, rings, deg, mode)
    alpha = np.deg2rad(deg)
    tol = EXACT_RTOL * obj.scale
    r1, r2 = cells.ring1, cells.ring2
    assert r1 is obj.rings[rings[0]] and r2 is obj.rings[rings[1]]
    assert cells.same_ring == (rings[0] == rings[1])
    assert (cells.alpha, cells.mode) == (alpha, mode)
    k = len(cells)
    for a in (cells.i, cells.j, cells.kind, cells.label):
        assert a.shape == (k,)
    assert cells.lower.shape == cells.upper.shape == (k, 3)
    assert cells.corners.shape == (k, 4)
    # one piece per cell, never the same edge twice
    assert len(set(zip(cells.i.tolist(), cells.j.tolist(), strict=True))) == k
    if cells.same_ring:
        assert not np.any(cells.i == cells.j)
    # kinds as asked
    want = {"both": {SQUEEZE, STRETCH}, "squeeze": {SQUEEZE}, "stretch": {STRETCH}}[mode]
    assert set(cells.kind.tolist()) <= want
    assert set(cells.label.tolist()) <= {FULL, PARTIAL}
    if k == 0:
        return
    lo, up = cells.lower, cells.upper
    # lower half-plane: A, B > 0; upper: A, B < 0
    assert np.all(lo[:, :2] > 0) and np.all(up[:, :2] < 0)
    # slopes -A/B of both lines in [-1/cos(alpha), -cos(alpha)] (DESIGN fact 2)
    c = np.cos(alpha)
    for h in (lo, up):
        slope = -h[:, 0] / h[:, 1]
        assert np.all(slope <= -c * (1 - 1e-12)) and np.all(slope >= -(1 + 1e-12) / c)
    # corners: min(lower, upper) at LL, LR, UL, UR
    l1, l2 = cells.sizes
    np.testing.assert_allclose(l1, r1.edge_lengths[cells.i])
    np.testing.assert_allclose(l2, r2.edge_lengths[cells.j])
    z = np.zeros(k)
    corners = np.column_stack(
        [
            np.minimum(evaluate(lo, a, b), evaluate(up, a, b))
            for a, b in ((z, z), (l1, z), (z, l2), (l1, l2))
        ]
    )
    np.testing.assert_allclose(cells.corners, corners, rtol=0, atol=tol)
    # FULL exactly when all four corners are in the piece (the piece is convex)
    full = np.all(corners >= -cells.tol, axis=1)
    np.testing.assert_array_equal(cells.label == FULL, full)
    # piece polygons: inside the cell, convex, counter-clockwise, at most six vertices
    poly, cnt = piece_polygons(cells)
    assert poly.shape == (k, 6, 2) and np.all(cnt <= 6)
    x0, y0 = r1.arc[cells.i], r2.arc[cells.j]
    for m in range(k):
        pts = distinct_vertices(poly[m], cnt[m], tol)
        assert 3 <= len(pts) <= 6, (m, poly[m], cnt[m])
        assert np.all(pts[:, 0] >= x0[m] - tol) and np.all(pts[:, 0] <= x0[m] + l1[m] + tol)
        assert np.all(pts[:, 1] >= y0[m] - tol) and np.all(pts[:, 1] <= y0[m] + l2[m] + tol)
        e = np.roll(pts, -1, axis=0) - pts
        turn = e[:, 0] * np.roll(e[:, 1], -1) - e[:, 1] * np.roll(e[:, 0], -1)
        assert np.all(turn >= -tol * obj.scale), (m, pts)
        assert shoelace_area(pts) > 0
        # every vertex satisfies both half-planes
        loc = pts - [x0[m], y0[m]]
        for h in (lo[m : m + 1], up[m : m + 1]):
            assert np.all(evaluate(h, loc[:, 0], loc[:, 1]) >= -tol)
        # rows past the count repeat the first vertex
        np.testing.assert_array_equal(poly[m, cnt[m] :], np.repeat(poly[m, :1], 6 - cnt[m], 0))
        if cells.label[m] == FULL:
            assert shoelace_area(pts) == pytest.approx(l1[m] * l2[m], rel=1e-9)


@pytest.mark.parametrize("name, rings, deg, mode", CASES)
def test_labels_against_sampling(name, rings, deg, mode):
    obj = grasp_object(name)
    cells = cells_of(name, rings, deg, mode)
    if len(cells) == 0:
        return
    alpha = np.deg2rad(deg)
    r1, r2 = cells.ring1, cells.ring2
    l1, l2 = cells.sizes
    lo, up = cells.lower, cells.upper
    rng = np.random.default_rng(1)
    bound = BOUNDARY_RTOL * obj.scale
    # FULL: random samples anywhere in the cell are all force closure
    full = np.flatnonzero(cells.label == FULL)
    if len(full):
        m = np.repeat(full, 16)
        s, s2 = rng.uniform(0, 1, m.shape) * l1[m], rng.uniform(0, 1, m.shape) * l2[m]
        ok = in_g_by_wrench(r1, cells.i[m], s, r2, cells.j[m], s2, alpha, mode)
        far = (line_distance(lo[m], s, s2) > bound) & (line_distance(up[m], s, s2) > bound)
        assert ok[far].all()
    # PARTIAL: the worst corner is clearly outside and is not force closure there
    part = np.flatnonzero(cells.label == PARTIAL)
    if len(part):
        cs = np.array([[0, 0], [1, 0], [0, 1], [1, 1]], dtype=float)
        worst = np.argmin(cells.corners[part], axis=1)
        s, s2 = cs[worst, 0] * l1[part], cs[worst, 1] * l2[part]
        assert np.all(cells.corners[part, worst] < -cells.tol)
        depth = np.minimum(
            evaluate(lo[part], s, s2) / np.hypot(lo[part, 0], lo[part, 1]),
            evaluate(up[part], s, s2) / np.hypot(up[part, 0], up[part, 1]),
        )
        clear = depth < -bound
        ok = in_g_by_wrench(r1, cells.i[part], s, r2, cells.j[part], s2, alpha, mode)
        assert not ok[clear].any()


# ---------------------------------------------------------------- candidates


@pytest.mark.parametrize("deg", [0.0, 1.0, 10.0, 20.0, 35.0, 60.0, 85.0])
@pytest.mark.parametrize("name", ["random2", "letter_o", "two_parts", "rectangle"])
def test_count_candidate_pairs(name, deg):
    # no normal pair of these objects lies within rounding of 2 alpha: the count is exact
    obj = grasp_object(name)
    alpha = np.deg2rad(deg)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            r1, r2 = obj.rings[a], obj.rings[b]
            i, j = candidate_pairs(r1, r2, alpha)
            assert count_candidate_pairs(r1, r2, alpha) == len(i), (a, b)


@pytest.mark.parametrize("name", ["random2", "letter_o", "two_parts", "rectangle"])
def test_count_candidate_pairs_near_90_degrees(name):
    # documented: an upper bound, exceeding the exact count only by pairs within
    # rounding of the cones' edges and by same-edge pairs
    obj = grasp_object(name)
    alpha = np.deg2rad(89.99999999)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            r1, r2 = obj.rings[a], obj.rings[b]
            i, j = candidate_pairs(r1, r2, alpha)
            ang = np.arccos(np.clip(-r1.normals @ r2.normals.T, -1, 1))
            edge = np.abs(ang - 2 * alpha) < 1e-8
            if a == b:
                np.fill_diagonal(edge, True)
            count = count_candidate_pairs(r1, r2, alpha)
            assert len(i) <= count <= len(i) + edge.sum(), (a, b)
            assert len(i) == np.sum((ang < 2 * alpha) & ~edge)


@pytest.mark.parametrize("deg", [1.0, 10.0, 20.0, 35.0, 60.0, 85.0])
@pytest.mark.parametrize("name", ["random0", "random2", "letter_a", "letter_o", "two_parts"])
def test_candidate_pairs_are_the_near_opposite_normals(name, deg):
    obj = grasp_object(name)
    alpha = np.deg2rad(deg)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            r1, r2 = obj.rings[a], obj.rings[b]
            i, j = candidate_pairs(r1, r2, alpha)
            pairs = set(zip(i.tolist(), j.tolist(), strict=True))
            assert len(pairs) == len(i)
            # angle between n_i and -n'_j for every edge pair
            cosang = np.clip(-r1.normals @ r2.normals.T, -1, 1)
            ang = np.arccos(cosang)
            must = ang < 2 * alpha - 1e-7
            may = ang < 2 * alpha + 1e-7
            if a == b:
                np.fill_diagonal(must, False)
                np.fill_diagonal(may, False)
            for p, q in zip(*np.nonzero(must), strict=True):
                assert (p, q) in pairs
            assert all(may[p, q] for p, q in pairs)
            # every non-empty piece is a candidate
            for mode in MODES:
                cells = graspable_cells(obj, (a, b), alpha, mode)
                assert set(zip(cells.i.tolist(), cells.j.tolist(), strict=True)) <= pairs


def test_graspable_cells_rejects_bad_mode():
    obj = grasp_object("rectangle")
    with pytest.raises(ParameterError, match="mode must be one of both, squeeze, stretch"):
        graspable_cells(obj, (0, 0), 0.3, "pinch")


@pytest.mark.parametrize("name", ["random0", "letter_a", "two_parts"])
def test_alpha_zero_has_no_pieces(name):
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            for mode in MODES:
                assert len(graspable_cells(obj, (a, b), 0.0, mode)) == 0


@pytest.mark.parametrize("name", ["random0", "random2", "letter_o", "two_parts"])
def test_both_is_squeeze_union_stretch(name):
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            both, sq, st = (cells_of(name, (a, b), 20.0, m) for m in MODES)
            key = {
                (int(p), int(q)): (int(k), tuple(h))
                for p, q, k, h in zip(both.i, both.j, both.kind, both.lower.round(12), strict=True)
            }
            other = {}
            for c in (sq, st):
                for p, q, k, h in zip(c.i, c.j, c.kind, c.lower.round(12), strict=True):
                    assert (int(p), int(q)) not in other  # never both kinds in one cell
                    other[(int(p), int(q))] = (int(k), tuple(h))
            assert key == other


# ---------------------------------------------------------------- analytic cases

RECT_W, RECT_H = 2.0, 1.0
# rectangle 2 x 1 edges: 0 bottom (arc 0-2), 1 right (2-3), 2 top (3-5), 3 left (5-6)


def rectangle_band(i, j, t):
    """The exact piece of the 2 x 1 rectangle on opposite edges i, j, as a shapely polygon.

    Mirror positions: bottom x = u and top x = 5 - u'; right y = u - 2 and
    left y = 6 - u'. The grasp closes iff the contacts are less than
    separation * tan(alpha) apart along the edges.
    """
    big = 100.0
    if {i, j} == {0, 2}:
        centre, half = 5.0, RECT_H * t
    else:
        centre, half = 8.0, RECT_W * t
    # the band centre - half < u + u' < centre + half, as a polygon
    band = shapely.Polygon(
        [
            (-big, centre - half + big),
            (centre - half + big, -big),
            (centre + half + big, -big),
            (-big, centre + half + big),
        ]
    )
    arc = [0.0, 2.0, 3.0, 5.0, 6.0]
    cell = shapely.box(arc[i], arc[j], arc[i + 1], arc[j + 1])
    return cell.intersection(band)


@pytest.mark.parametrize("deg", [2.0, 10.0, 20.0, 26.0, 27.0, 30.0, 40.0, 44.9])
@pytest.mark.parametrize("mode", ["both", "squeeze"])
def test_rectangle_pieces_are_the_bands(deg, mode):
    obj = grasp_object("rectangle")
    cells = graspable_cells(obj, (0, 0), np.deg2rad(deg), mode)
    t = np.tan(np.deg2rad(deg))
    got = sorted(zip(cells.i.tolist(), cells.j.tolist(), strict=True))
    assert got == [(0, 2), (1, 3), (2, 0), (3, 1)]  # perpendicular edges give nothing
    assert np.all(cells.kind == SQUEEZE)
    poly, cnt = piece_polygons(cells)
    for m, (i, j) in enumerate(zip(cells.i.tolist(), cells.j.tolist(), strict=True)):
        exact = rectangle_band(i, j, t)
        piece = shapely.Polygon(poly[m, : cnt[m]])
        assert piece.symmetric_difference(exact).area < 1e-12
        assert piece.area == pytest.approx(exact.area, rel=1e-12)
        full = exact.area == pytest.approx(
            RECT_W * RECT_H if {i, j} == {1, 3} else RECT_W * RECT_W, rel=1e-15
        )
        if {i, j} == {1, 3}:
            # short edges, separation 2: full once 2 tan(alpha) >= 1
            assert (cells.label[m] == FULL) == (2 * t >= 1)
        else:
            assert cells.label[m] == PARTIAL
        assert not full or cells.label[m] == FULL
    # no stretch grasps on a convex object
    assert len(graspable_cells(obj, (0, 0), np.deg2rad(deg), "stretch")) == 0


def test_rectangle_bands_exact_at_20_degrees():
    obj = grasp_object("rectangle")
    cells = graspable_cells(obj, (0, 0), np.deg2rad(20.0), "both")
    t = np.tan(np.deg2rad(20.0))
    # long edges (bottom, top): |u + u' - 5| < t in [0, 2] x [3, 5]
    # short edges (right, left): |u + u' - 8| < 2t in [2, 3] x [5, 6]
    expected = {
        (0, 2): [(0, 5 - t), (2 - t, 3), (2, 3), (2, 3 + t), (t, 5), (0, 5)],
        (1, 3): [(2, 6 - 2 * t), (3 - 2 * t, 5), (3, 5), (3, 5 + 2 * t), (2 + 2 * t, 6), (2, 6)],
    }
    expected[(2, 0)] = [(y, x) for x, y in expected[(0, 2)]]
    expected[(3, 1)] = [(y, x) for x, y in expected[(1, 3)]]
    areas = {
        (0, 2): 4 - (2 - t) ** 2,
        (2, 0): 4 - (2 - t) ** 2,
        (1, 3): 1 - (1 - 2 * t) ** 2,
        (3, 1): 1 - (1 - 2 * t) ** 2,
    }
    poly, cnt = piece_polygons(cells)
    assert len(cells) == 4
    for m, (i, j) in enumerate(zip(cells.i.tolist(), cells.j.tolist(), strict=True)):
        pts = distinct_vertices(poly[m], cnt[m], 1e-12)
        want = np.array(expected[(i, j)])
        assert len(pts) == 6
        # same vertex set, to 1e-12
        dist = np.hypot(*(pts[:, None, :] - want[None, :, :]).transpose(2, 0, 1))
        assert np.all(dist.min(axis=1) < 1e-12) and np.all(dist.min(axis=0) < 1e-12)
        assert shoelace_area(pts) == pytest.approx(areas[(i, j)], abs=1e-12)
        assert cells.label[m] == PARTIAL
        # both lines of slope -1 here (normals exactly opposite)
        for h in (cells.lower[m], cells.upper[m]):
            assert h[0] == pytest.approx(h[1], rel=1e-12)
        # the half-planes are the band edges, in local coordinates
        centre = 5.0 if {i, j} == {0, 2} else 8.0
        half = t if {i, j} == {0, 2} else 2 * t
        x0, y0 = [0.0, 2.0, 3.0, 5.0][i], [0.0, 2.0, 3.0, 5.0][j]
        lo, up = cells.lower[m], cells.upper[m]
        assert -lo[2] / lo[0] == pytest.approx(centre - half - x0 - y0, abs=1e-12)
        assert -up[2] / up[0] == pytest.approx(centre + half - x0 - y0, abs=1e-12)


@pytest.mark.parametrize("deg", [0.0, 10.0, 20.0, 29.0, 29.9999999, 29.99999999, 30.0])
def test_equilateral_triangle_has_no_pieces_up_to_30_degrees(deg):
    obj = grasp_object("triangle")
    for mode in MODES:
        cells = graspable_cells(obj, (0, 0), np.deg2rad(deg), mode)
        assert len(cells) == 0, (
            f"{len(cells)} pieces at {deg} deg ({mode}): edges "
            f"{list(zip(cells.i.tolist(), cells.j.tolist(), strict=True))}, "
            f"kinds {cells.kind.tolist()}"
        )


@pytest.mark.parametrize("deg", [30.5, 31.0, 40.0])
def test_equilateral_triangle_has_pieces_beyond_30_degrees(deg):
    obj = grasp_object("triangle")
    cells = graspable_cells(obj, (0, 0), np.deg2rad(deg), "both")
    # each pair of adjacent edges, both ways, squeezing near their common vertex
    assert sorted(zip(cells.i.tolist(), cells.j.tolist(), strict=True)) == [
        (0, 1),
        (0, 2),
        (1, 0),
        (1, 2),
        (2, 0),
        (2, 1),
    ]
    assert np.all(cells.kind == SQUEEZE)
    assert np.all(cells.label == PARTIAL)
    # the grasp symmetric about the corner's bisector, close to the corner, closes
    ring = obj.rings[0]
    for i, j in zip(cells.i.tolist(), cells.j.tolist(), strict=True):
        if (i + 1) % 3 == j:  # corner at the end of edge i, the start of edge j
            s, s2 = ring.edge_lengths[i] - 0.05, 0.05
        else:  # corner at the start of edge i, the end of edge j
            s, s2 = 0.05, ring.edge_lengths[j] - 0.05
        p1, n1 = contacts_on_edges(ring, [i], [s])
        p2, n2 = contacts_on_edges(ring, [j], [s2])
        assert icropt.wrench_force_closure(p1, n1, p2, n2, np.deg2rad(deg))[0]
    assert len(graspable_cells(obj, (0, 0), np.deg2rad(deg), "stretch")) == 0


def test_same_ring_pieces_are_symmetric():
    # G is symmetric about u = u': piece (i, j) is piece (j, i) with the axes swapped
    for name in ("random0", "random2", "letter_o"):
        obj = grasp_object(name)
        for r in range(len(obj.rings)):
            cells = cells_of(name, (r, r), 20.0, "both")
            index = piece_index(cells)
            for m in range(len(cells)):
                i, j = cells.i[m], cells.j[m]
                t = index[j, i]
                assert t >= 0
                assert cells.kind[t] == cells.kind[m]
                assert cells.label[t] == cells.label[m]
                np.testing.assert_allclose(
                    cells.lower[t], cells.lower[m][[1, 0, 2]], rtol=1e-9, atol=1e-12
                )
                np.testing.assert_allclose(
                    cells.upper[t], cells.upper[m][[1, 0, 2]], rtol=1e-9, atol=1e-12
                )


@pytest.mark.parametrize("deg", [10.0, 20.0])
def test_pieces_scale_and_translate(deg):
    # lengths scale with the object, so the local half-planes do up to a factor
    base = grasp_object("random1")
    geom = shapely.affinity.translate(shapely.affinity.scale(OBJECTS["random1"], 3.0, 3.0), 5, -2)
    moved = icropt.grasp_object(geom)
    for rings in ((0, 0), (0, 1), (1, 1)):
        a = graspable_cells(base, rings, np.deg2rad(deg))
        b = graspable_cells(moved, rings, np.deg2rad(deg))
        np.testing.assert_array_equal(a.i, b.i)
        np.testing.assert_array_equal(a.j, b.j)
        np.testing.assert_array_equal(a.label, b.label)
        pa, ca = piece_polygons(a)
        pb, cb = piece_polygons(b)
        np.testing.assert_array_equal(ca, cb)
        np.testing.assert_allclose(3.0 * pa, pb, rtol=0, atol=1e-9)


@pytest.mark.parametrize("mu", [1e-9, 1e-10])
def test_tiny_friction_keeps_opposite_edges(mu):
    # the cone-overlap test must not round cos(2 alpha) to 1 (DESIGN: W tan(alpha))
    res = icropt.optimal_icr(RECT_2x1, mu=mu, criterion="square")
    assert res.value == pytest.approx(2 * mu, rel=1e-3)
