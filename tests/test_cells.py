"""Tests of icropt.cells: the graspable pieces G_ij, explicit ones and runs of full cells.

Every piece is checked two independent ways:

* against dense random sampling of the configuration space with the wrench
  test (``support.in_g_by_wrench``): a sample is in G exactly when it
  satisfies both half-planes of its cell's piece, for every sample farther
  than ``BOUNDARY_RTOL * scale`` from both lines;
* against a dense reference over *every* edge pair
  (``support_core.reference_pieces``: the cones' angles and shapely
  clipping): the same cells, kinds and labels, the same half-planes to
  rounding.

A :class:`CellSet` keeps the strictly full cells as runs; ``expanded()``
makes them explicit, and that is what the checks above read.
"""

from __future__ import annotations

import functools
import zlib
from dataclasses import replace

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon
from support import (
    BOUNDARY_RTOL,
    EXACT_RTOL,
    SAMPLED_HALF_ANGLES,
    VALUE_RTOL,
    RECT_2x1,
    contacts_on_edges,
    in_g_by_wrench,
    objects_with_holes,
    shoelace_area,
    snap_to_grid,
)
from support_core import (
    G_AREA_RTOL,
    HALF_PLANE_RTOL,
    LINE_ATOL,
    pixel_disc,
    reference_pieces,
    rotate_start,
    subdivided,
)

import icropt
from icropt import shapes
from icropt.cells import (
    FULL,
    MODES,
    PARTIAL,
    graspable_cells,
    piece_polygons,
    transposed,
)
from icropt.cspace import configuration_space, graspable_set_geometry
from icropt.errors import ParameterError, TooLargeError
from icropt.force_closure import SQUEEZE, STRETCH
from icropt.force_closure.half_planes import candidate_pairs
from icropt.two_finger.optimum import optimise

#: Uniform samples of the whole ring-pair domain per case.
N_UNIFORM = 2000
#: Samples per candidate cell (empty or not) and per piece.
N_PER_CELL = 4
N_PER_PIECE = 6
#: Areas of pieces computed two ways (shoelace of clipped polygons, cell sizes).
AREA_RTOL = 1e-9
#: Angles (radians) within which a normal pair may or may not count as a candidate.
ANGLE_ATOL = 1e-7

OBJECTS = {
    **objects_with_holes(),
    "rectangle": shapes.rectangle(),
    "triangle": shapes.triangle(),
    "ellipse": shapes.ellipse(40),
    "pixel_disc": Polygon(rotate_start(pixel_disc(5)[0], 3)),
}


def grasp_object(name, merge=True):
    return _grasp_object(name, bool(merge))


@functools.cache
def _grasp_object(name, merge):
    return icropt.grasp_object(OBJECTS[name], merge_collinear=merge)


def cells_of(name, rings, deg, mode, merge=True):
    return _cells_of(name, tuple(rings), float(deg), mode, bool(merge))


@functools.cache
def _cells_of(name, rings, deg, mode, merge):
    return graspable_cells(grasp_object(name, merge), rings, np.deg2rad(deg), mode)


def reference_of(name, rings, deg, mode, merge=True):
    return _reference_of(name, tuple(rings), float(deg), mode, bool(merge))


@functools.cache
def _reference_of(name, rings, deg, mode, merge):
    obj = grasp_object(name, merge)
    r1, r2 = obj.rings[rings[0]], obj.rings[rings[1]]
    return reference_pieces(r1, r2, np.deg2rad(deg), mode, obj.scale)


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


def pairs(i, j):
    return list(zip(np.asarray(i).tolist(), np.asarray(j).tolist(), strict=True))


def run_cells(cells):
    """The cells of the runs, as (i, j, kind) triples in run order."""
    out = []
    for i, j0, j1, k in zip(cells.run_i, cells.run_j0, cells.run_j1, cells.run_kind, strict=True):
        out += [(int(i), int(j), int(k)) for j in range(j0, j1 + 1)]
    return out


def piece_index(cells):
    """(n1, n2) array: index of the explicit piece of each cell, -1 where there is none."""
    table = np.full((cells.ring1.n, cells.ring2.n), -1, dtype=np.intp)
    table[cells.i, cells.j] = np.arange(cells.n_explicit)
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
    cells are checked to be empty), inside every piece (random convex
    combinations of its vertices, so that thin pieces are hit too) and next
    to both lines of every piece. ``cells`` is expanded (no runs).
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
    k = len(cells)
    if k:
        poly, cnt = piece_polygons(cells)
        w = rng.exponential(1.0, (k, N_PER_PIECE, 6))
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
            m = np.repeat(np.arange(k), N_PER_PIECE)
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
    cells = cells_of(name, rings, deg, mode).expanded()
    alpha = np.deg2rad(deg)
    rng = np.random.default_rng(zlib.crc32(f"{name}{rings}{deg}{mode}".encode()))
    i, s, j, s2 = samples(rng, cells, obj.scale)
    truth = in_g_by_wrench(cells.ring1, i, s, cells.ring2, j, s2, alpha, mode)
    k = piece_index(cells)[i, j]
    has = k >= 0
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
            f"{pairs(i[b], j[b])} at (s, s2) = "
            f"{list(zip(s[b].round(6).tolist(), s2[b].round(6).tolist(), strict=True))}: "
            f"pieces say {inside[b].tolist()}, wrench test says {truth[b].tolist()}"
        )
    # the polygons of the pieces hold the same samples as their half-planes
    if len(cells):
        poly, cnt = piece_polygons(cells)
        geoms = shapely.polygons(np.concatenate([poly, poly[:, :1]], axis=1))
        x = s + cells.ring1.arc[i]
        y = s2 + cells.ring2.arc[j]
        in_poly = has & shapely.contains_xy(geoms[np.where(has, k, 0)], x, y)
        np.testing.assert_array_equal(in_poly[far], inside[far])
        # the sample is meaningful where G is not empty
        assert truth.any()


@pytest.mark.parametrize("name, rings, deg, mode", CASES)
def test_labels_against_sampling(name, rings, deg, mode):
    obj = grasp_object(name)
    cells = cells_of(name, rings, deg, mode).expanded()
    if len(cells) == 0:
        return
    alpha = np.deg2rad(deg)
    r1, r2 = cells.ring1, cells.ring2
    l1, l2 = cells.sizes
    lo, up = cells.lower, cells.upper
    rng = np.random.default_rng(1)
    bound = BOUNDARY_RTOL * obj.scale
    # FULL (in particular every cell of a run): samples anywhere in the cell,
    # its corners included, are all force closure
    full = np.flatnonzero(cells.label == FULL)
    if len(full):
        m = np.repeat(full, 20)
        t = rng.uniform(0, 1, (m.shape[0], 2))
        t[::5] = np.round(t[::5])  # the corners too
        s, s2 = t[:, 0] * l1[m], t[:, 1] * l2[m]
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


# ---------------------------------------------------------------- against the dense reference


def check_against_reference(cells, ref, scale):
    """The expanded pieces are the reference's: cells, kinds, half-planes, labels."""
    full = cells.expanded()
    where = {p: t for t, p in enumerate(pairs(ref["i"], ref["j"]))}
    got = set()
    for m, (i, j) in enumerate(pairs(full.i, full.j)):
        q = 0 if full.kind[m] == SQUEEZE else 1
        t = where.get((i, j))
        assert t is not None, f"piece ({i}, {j}) where the cones do not overlap"
        assert ref["area"][t, q] > 0, f"piece ({i}, {j}) of kind {full.kind[m]} is empty"
        for h, name in ((full.lower, "lower"), (full.upper, "upper")):
            np.testing.assert_allclose(h[m, :2], ref[name][t, q, :2], rtol=0, atol=HALF_PLANE_RTOL)
            assert abs(h[m, 2] - ref[name][t, q, 2]) <= HALF_PLANE_RTOL * scale
        np.testing.assert_allclose(
            full.corners[m], ref["corners"][t, q], rtol=0, atol=HALF_PLANE_RTOL * scale
        )
        # the label is FULL exactly when every corner is in the piece
        clear = np.all(np.abs(ref["corners"][t, q] + full.tol) > HALF_PLANE_RTOL * scale)
        if clear:
            assert (full.label[m] == FULL) == np.all(ref["corners"][t, q] >= -full.tol)
        got.add((i, j, int(full.kind[m])))
    # every piece of a size no rounding can explain is there, of its kind
    must = {
        (int(ref["i"][t]), int(ref["j"][t]), int(ref["kind"][q]))
        for t, q in zip(*np.nonzero(ref["must"]), strict=True)
    }
    assert must <= got, f"missing pieces {sorted(must - got)[:5]}"
    return got


@pytest.mark.parametrize("name, rings, deg, mode", CASES)
def test_pieces_match_reference(name, rings, deg, mode):
    obj = grasp_object(name)
    cells = cells_of(name, rings, deg, mode)
    check_against_reference(cells, reference_of(name, rings, deg, mode), obj.scale)


@pytest.mark.parametrize("name", ["letter_o", "pixel_disc", "random2", "two_parts"])
@pytest.mark.parametrize("deg", [15.0, 60.0])
def test_unmerged_pieces_match_reference(name, deg):
    obj = grasp_object(name, merge=False)
    for rings in [(a, b) for a in range(len(obj.rings)) for b in range(len(obj.rings))]:
        cells = cells_of(name, rings, deg, "both", merge=False)
        check_against_reference(cells, reference_of(name, rings, deg, "both", False), obj.scale)


# ---------------------------------------------------------------- structure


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
    k, r = cells.n_explicit, cells.n_full_runs
    for a in (cells.i, cells.j, cells.kind, cells.label):
        assert a.shape == (k,)
    assert cells.lower.shape == cells.upper.shape == (k, 3)
    assert cells.corners.shape == (k, 4)
    for a in (cells.run_i, cells.run_j0, cells.run_j1, cells.run_kind):
        assert a.shape == (r,)
    # explicit pieces sorted by (i, j), one per cell; runs sorted by (i, j0)
    key = cells.i * r2.n + cells.j
    assert np.all(np.diff(key) > 0)
    assert np.all(np.diff(cells.run_i * r2.n + cells.run_j0) > 0)
    assert np.all(cells.run_j0 <= cells.run_j1)
    # runs and explicit pieces are disjoint; len counts every non-empty piece
    explicit = set(pairs(cells.i, cells.j))
    in_runs = run_cells(cells)
    assert len({(i, j) for i, j, _ in in_runs}) == len(in_runs)
    assert not explicit & {(i, j) for i, j, _ in in_runs}
    assert len(cells) == k + len(in_runs)
    # never the same edge twice; kinds as asked
    if cells.same_ring:
        assert not np.any(cells.i == cells.j)
        assert all(i != j for i, j, _ in in_runs)
    want = {"both": {SQUEEZE, STRETCH}, "squeeze": {SQUEEZE}, "stretch": {STRETCH}}[mode]
    assert set(cells.kind.tolist()) | {kd for _, _, kd in in_runs} <= want
    assert set(cells.label.tolist()) <= {FULL, PARTIAL}
    if k == 0:
        return
    lo, up = cells.lower, cells.upper
    # lower half-plane: A, B > 0; upper: A, B < 0
    assert np.all(lo[:, :2] > 0) and np.all(up[:, :2] < 0)
    # slopes -A/B of both lines in [-1/cos(alpha), -cos(alpha)]
    c = np.cos(alpha)
    for h in (lo, up):
        slope = -h[:, 0] / h[:, 1]
        assert np.all(slope <= -c * (1 - EXACT_RTOL)) and np.all(slope >= -(1 + EXACT_RTOL) / c)
    # corners: min(lower, upper) at LL, LR, UL, UR
    l1, l2 = cells.sizes
    np.testing.assert_array_equal(l1, r1.edge_lengths[cells.i])
    np.testing.assert_array_equal(l2, r2.edge_lengths[cells.j])
    z = np.zeros(k)
    corners = np.column_stack(
        [
            np.minimum(evaluate(lo, a, b), evaluate(up, a, b))
            for a, b in ((z, z), (l1, z), (z, l2), (l1, l2))
        ]
    )
    np.testing.assert_allclose(cells.corners, corners, rtol=0, atol=tol)
    # FULL exactly when all four corners are in the piece (the piece is convex);
    # a strictly full cell is never explicit: it belongs to a run
    np.testing.assert_array_equal(cells.label == FULL, np.all(corners >= -cells.tol, axis=1))
    assert not np.any(np.all(cells.corners > cells.tol, axis=1))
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
            assert shoelace_area(pts) == pytest.approx(l1[m] * l2[m], rel=AREA_RTOL)


@pytest.mark.parametrize("name, rings, deg, mode", CASES)
def test_runs_are_the_strictly_full_cells(name, rings, deg, mode):
    cells = cells_of(name, rings, deg, mode)
    ref = reference_of(name, rings, deg, mode)
    scale = grasp_object(name).scale
    where = {p: t for t, p in enumerate(pairs(ref["i"], ref["j"]))}
    margin = HALF_PLANE_RTOL * scale
    # every cell of a run: all four corners strictly inside its kind's piece
    for i, j, kd in run_cells(cells):
        t = where[(i, j)]
        q = 0 if kd == SQUEEZE else 1
        assert np.all(ref["corners"][t, q] > cells.tol - margin), (i, j, kd)
        assert ref["area"][t, q] == pytest.approx(ref["l1"][t] * ref["l2"][t], rel=AREA_RTOL)
    # and every cell whose corners are all clearly strictly inside is in a run
    runs = {(i, j): kd for i, j, kd in run_cells(cells)}
    for q, kd in enumerate((SQUEEZE, STRETCH)):
        if mode != "both" and (kd == SQUEEZE) != (mode == "squeeze"):
            continue
        strict = np.all(ref["corners"][:, q] > cells.tol + margin, axis=1)
        for t in np.flatnonzero(strict):
            assert runs.get((int(ref["i"][t]), int(ref["j"][t]))) == kd


@pytest.mark.parametrize("name, rings, deg, mode", CASES)
def test_expanded(name, rings, deg, mode):
    cells = cells_of(name, rings, deg, mode)
    full = cells.expanded()
    assert full.n_full_runs == 0 and full.expanded() is full
    assert len(full) == full.n_explicit == len(cells)
    assert full.ring1 is cells.ring1 and full.ring2 is cells.ring2
    assert (full.tol, full.alpha, full.mode) == (cells.tol, cells.alpha, cells.mode)
    assert np.all(np.diff(full.i * cells.ring2.n + full.j) > 0)
    # the explicit pieces unchanged, the run cells added as FULL pieces of their kind
    index = {p: m for m, p in enumerate(pairs(full.i, full.j))}
    for m, p in enumerate(pairs(cells.i, cells.j)):
        t = index[p]
        assert (full.kind[t], full.label[t]) == (cells.kind[m], cells.label[m])
        for f in ("lower", "upper", "corners"):
            np.testing.assert_array_equal(getattr(full, f)[t], getattr(cells, f)[m])
    rc = run_cells(cells)
    assert {(i, j) for i, j, _ in rc} == set(index) - set(pairs(cells.i, cells.j))
    for i, j, kd in rc:
        t = index[(i, j)]
        assert full.kind[t] == kd and full.label[t] == FULL
        assert np.all(full.corners[t] > cells.tol)
    if len(full):
        assert np.all(full.lower[:, :2] > 0) and np.all(full.upper[:, :2] < 0)


# ---------------------------------------------------------------- candidates


@pytest.mark.parametrize("deg", [1.0, 10.0, 20.0, 35.0, 60.0, 85.0])
@pytest.mark.parametrize("name", ["random0", "random2", "letter_a", "letter_o", "two_parts"])
def test_candidate_pairs_are_the_near_opposite_normals(name, deg):
    obj = grasp_object(name)
    alpha = np.deg2rad(deg)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            r1, r2 = obj.rings[a], obj.rings[b]
            i, j = candidate_pairs(r1, r2, alpha)
            found = set(pairs(i, j))
            assert len(found) == len(i)
            # sorted by i
            assert np.all(np.diff(i) >= 0)
            # angle between n_i and -n'_j for every edge pair
            ang = np.arccos(np.clip(-r1.normals @ r2.normals.T, -1, 1))
            must = ang < 2 * alpha - ANGLE_ATOL
            may = ang < 2 * alpha + ANGLE_ATOL
            if a == b:
                np.fill_diagonal(must, False)
                np.fill_diagonal(may, False)
            assert set(pairs(*np.nonzero(must))) <= found
            assert all(may[p, q] for p, q in found)
            # every non-empty piece is a candidate
            for mode in MODES:
                cells = graspable_cells(obj, (a, b), alpha, mode)
                assert set(pairs(cells.i, cells.j)) <= found
                assert {(i, j) for i, j, _ in run_cells(cells)} <= found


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
                cells = graspable_cells(obj, (a, b), 0.0, mode)
                assert len(cells) == 0 and cells.n_full_runs == 0


def piece_table(cells):
    """(i, j) -> (kind, label, rounded lower) over the expanded pieces."""
    full = cells.expanded()
    return {
        (int(p), int(q)): (int(k), int(lab), tuple(h))
        for p, q, k, lab, h in zip(
            full.i, full.j, full.kind, full.label, full.lower.round(12), strict=True
        )
    }


@pytest.mark.parametrize("name", ["random0", "random2", "letter_o", "two_parts", "ellipse"])
def test_both_is_squeeze_union_stretch(name):
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            both, sq, st = (piece_table(cells_of(name, (a, b), 35.0, m)) for m in MODES)
            assert not set(sq) & set(st)  # never both kinds in one cell
            assert both == {**sq, **st}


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
    full = cells.expanded()
    t = np.tan(np.deg2rad(deg))
    assert sorted(pairs(full.i, full.j)) == [(0, 2), (1, 3), (2, 0), (3, 1)]
    assert np.all(full.kind == SQUEEZE)
    # the short edges' cells are strictly full once 2 tan(alpha) > 1: runs of one cell
    short_full = bool(2 * t > 1)
    assert sorted((i, j) for i, j, _ in run_cells(cells)) == ([(1, 3), (3, 1)] * short_full)
    poly, cnt = piece_polygons(full)
    for m, (i, j) in enumerate(pairs(full.i, full.j)):
        exact = rectangle_band(i, j, t)
        piece = shapely.Polygon(poly[m, : cnt[m]])
        assert piece.symmetric_difference(exact).area < EXACT_RTOL
        assert piece.area == pytest.approx(exact.area, rel=EXACT_RTOL)
        if {i, j} == {1, 3}:
            assert (full.label[m] == FULL) == short_full
        else:
            assert full.label[m] == PARTIAL
    # no stretch grasps on a convex object
    assert len(graspable_cells(obj, (0, 0), np.deg2rad(deg), "stretch")) == 0


def test_rectangle_bands_exact_at_20_degrees():
    obj = grasp_object("rectangle")
    cells = graspable_cells(obj, (0, 0), np.deg2rad(20.0), "both")
    assert cells.n_full_runs == 0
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
    for m, (i, j) in enumerate(pairs(cells.i, cells.j)):
        pts = distinct_vertices(poly[m], cnt[m], EXACT_RTOL)
        want = np.array(expected[(i, j)])
        assert len(pts) == 6
        # same vertex set, to rounding
        dist = np.hypot(*(pts[:, None, :] - want[None, :, :]).transpose(2, 0, 1))
        assert np.all(dist.min(axis=1) < EXACT_RTOL) and np.all(dist.min(axis=0) < EXACT_RTOL)
        assert shoelace_area(pts) == pytest.approx(areas[(i, j)], abs=EXACT_RTOL)
        assert cells.label[m] == PARTIAL
        # both lines of slope -1 here (normals exactly opposite)
        for h in (cells.lower[m], cells.upper[m]):
            assert h[0] == pytest.approx(h[1], rel=EXACT_RTOL)
        # the half-planes are the band edges, in local coordinates
        centre = 5.0 if {i, j} == {0, 2} else 8.0
        half = t if {i, j} == {0, 2} else 2 * t
        x0, y0 = [0.0, 2.0, 3.0, 5.0][i], [0.0, 2.0, 3.0, 5.0][j]
        lo, up = cells.lower[m], cells.upper[m]
        assert -lo[2] / lo[0] == pytest.approx(centre - half - x0 - y0, abs=EXACT_RTOL)
        assert -up[2] / up[0] == pytest.approx(centre + half - x0 - y0, abs=EXACT_RTOL)


@pytest.mark.parametrize("deg", [0.0, 10.0, 20.0, 29.0, 29.9999999, 29.99999999, 30.0])
def test_equilateral_triangle_has_no_pieces_up_to_30_degrees(deg):
    obj = grasp_object("triangle")
    for mode in MODES:
        cells = graspable_cells(obj, (0, 0), np.deg2rad(deg), mode)
        assert len(cells) == 0, (
            f"{len(cells)} pieces at {deg} deg ({mode}): edges "
            f"{pairs(cells.i, cells.j)}, kinds {cells.kind.tolist()}"
        )


@pytest.mark.parametrize("deg", [30.5, 31.0, 40.0])
def test_equilateral_triangle_has_pieces_beyond_30_degrees(deg):
    obj = grasp_object("triangle")
    cells = graspable_cells(obj, (0, 0), np.deg2rad(deg), "both")
    # each pair of adjacent edges, both ways, squeezing near their common vertex
    assert sorted(pairs(cells.i, cells.j)) == [(0, 1), (0, 2), (1, 0), (1, 2), (2, 0), (2, 1)]
    assert cells.n_full_runs == 0
    assert np.all(cells.kind == SQUEEZE)
    assert np.all(cells.label == PARTIAL)
    # the grasp symmetric about the corner's bisector, close to the corner, closes
    ring = obj.rings[0]
    for i, j in pairs(cells.i, cells.j):
        if (i + 1) % 3 == j:  # corner at the end of edge i, the start of edge j
            s, s2 = ring.edge_lengths[i] - 0.05, 0.05
        else:  # corner at the start of edge i, the end of edge j
            s, s2 = 0.05, ring.edge_lengths[j] - 0.05
        p1, n1 = contacts_on_edges(ring, [i], [s])
        p2, n2 = contacts_on_edges(ring, [j], [s2])
        assert icropt.wrench_force_closure(p1, n1, p2, n2, np.deg2rad(deg))[0]
    assert len(graspable_cells(obj, (0, 0), np.deg2rad(deg), "stretch")) == 0


@pytest.mark.parametrize("name", ["random0", "random2", "letter_o", "ellipse"])
def test_same_ring_pieces_are_symmetric(name):
    # G is symmetric about u = u': piece (i, j) is piece (j, i) with the axes swapped
    obj = grasp_object(name)
    for r in range(len(obj.rings)):
        cells = cells_of(name, (r, r), 35.0, "both")
        tr = transposed(cells)
        assert tr.ring1 is cells.ring2 and tr.ring2 is cells.ring1
        np.testing.assert_array_equal(tr.i, cells.i)
        np.testing.assert_array_equal(tr.j, cells.j)
        np.testing.assert_array_equal(tr.kind, cells.kind)
        np.testing.assert_array_equal(tr.label, cells.label)
        for f in ("lower", "upper", "corners"):
            np.testing.assert_allclose(
                getattr(tr, f), getattr(cells, f), rtol=LINE_ATOL, atol=EXACT_RTOL
            )
        assert run_cells(tr) == run_cells(cells)


@pytest.mark.parametrize("name", ["random2", "two_parts", "letter_o"])
def test_transposed_is_the_swapped_ring_pair(name):
    obj = grasp_object(name)
    for a in range(len(obj.rings)):
        for b in range(len(obj.rings)):
            if a == b:
                continue
            tr = transposed(cells_of(name, (a, b), 35.0, "both"))
            sw = cells_of(name, (b, a), 35.0, "both")
            assert tr.ring1 is sw.ring1 and tr.ring2 is sw.ring2
            for f in ("i", "j", "kind", "label", "run_i", "run_j0", "run_j1", "run_kind"):
                np.testing.assert_array_equal(getattr(tr, f), getattr(sw, f), err_msg=f)
            # the same lines, up to a positive factor
            for f in ("lower", "upper"):
                x, y = getattr(tr, f), getattr(sw, f)
                nx = x / np.hypot(x[:, 0], x[:, 1])[:, None]
                ny = y / np.hypot(y[:, 0], y[:, 1])[:, None]
                np.testing.assert_allclose(nx, ny, rtol=0, atol=LINE_ATOL)


@pytest.mark.parametrize("deg", [10.0, 35.0])
def test_pieces_scale_and_translate(deg):
    # lengths scale with the object, so the local half-planes do up to a factor
    base = grasp_object("random1")
    geom = shapely.affinity.translate(shapely.affinity.scale(OBJECTS["random1"], 3.0, 3.0), 5, -2)
    moved = icropt.grasp_object(geom)
    for rings in ((0, 0), (0, 1), (1, 1)):
        a = graspable_cells(base, rings, np.deg2rad(deg))
        b = graspable_cells(moved, rings, np.deg2rad(deg))
        for f in ("i", "j", "kind", "label", "run_i", "run_j0", "run_j1", "run_kind"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
        pa, ca = piece_polygons(a.expanded())
        pb, cb = piece_polygons(b.expanded())
        np.testing.assert_array_equal(ca, cb)
        np.testing.assert_allclose(3.0 * pa, pb, rtol=0, atol=LINE_ATOL)


@pytest.mark.parametrize("offset", [1e6, 1e9])
def test_pieces_far_from_the_origin(offset):
    # centred local coordinates: the same pieces a billion units out
    geom = snap_to_grid(OBJECTS["random1"], 2.0**-20)
    near = icropt.grasp_object(geom)
    far = icropt.grasp_object(shapely.affinity.translate(geom, offset, -offset))
    assert np.all(far.origin != 0)
    for rings in ((0, 0), (0, 1), (1, 0)):
        a = graspable_cells(near, rings, np.deg2rad(35.0))
        b = graspable_cells(far, rings, np.deg2rad(35.0))
        for f in ("i", "j", "kind", "label", "run_i", "run_j0", "run_j1", "run_kind"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
        for f in ("lower", "upper"):
            np.testing.assert_allclose(getattr(a, f), getattr(b, f), rtol=0, atol=EXACT_RTOL)


#: The optimum 2 mu at tiny friction, to the precision of tan(atan(mu)) and the inset.
TINY_FRICTION_RTOL = 1e-3


@pytest.mark.parametrize("mu", [1e-9, 1e-10])
def test_tiny_friction_keeps_opposite_edges(mu):
    # the cone-overlap test must not round cos(2 alpha) to 1 (a chord test instead)
    res = icropt.optimal_icr(RECT_2x1, mu=mu, criterion="square", certify=False)
    assert res.value == pytest.approx(2 * mu, rel=TINY_FRICTION_RTOL)


# ---------------------------------------------------------------- merged edges, restrictions


def same_g(g, h, scale_area):
    return g.symmetric_difference(h).area <= G_AREA_RTOL * scale_area


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("deg", [10.0, 35.0])
def test_merged_edges_give_the_same_graspable_set(seed, deg):
    rng = np.random.default_rng(seed)
    if seed % 2:
        pts, _ = pixel_disc(4 + seed)
    else:
        pts, _ = subdivided(rng, shapes.star(7, seed=seed, r_min=0.4).exterior.coords[:-1])
    geom = Polygon(rotate_start(pts, int(rng.integers(len(pts)))))
    merged = icropt.grasp_object(geom)
    raw = icropt.grasp_object(geom, merge_collinear=False)
    assert merged.n_edges < raw.n_edges
    alpha = np.deg2rad(deg)
    for mode in MODES:
        a = graspable_cells(merged, (0, 0), alpha, mode)
        b = graspable_cells(raw, (0, 0), alpha, mode)
        L = merged.rings[0].length
        assert same_g(graspable_set_geometry(a), graspable_set_geometry(b), L * L)
        assert len(a) <= len(b)


def allowed_boxes(res, rings):
    """The allowed part of the ring pair's domain, as a shapely geometry."""
    r1, r2 = (res.rings[r] for r in rings)

    def spans(ring):
        free = ~ring.blocked
        return [(ring.arc[e], ring.arc[e + 1]) for e in np.flatnonzero(free)]

    boxes = [shapely.box(a, c, b, d) for a, b in spans(r1) for c, d in spans(r2)]
    return shapely.union_all(boxes) if boxes else shapely.GeometryCollection()


@pytest.mark.parametrize("seed", range(6))
def test_restricted_boundary(seed):
    rng = np.random.default_rng(seed)
    name = ["random0", "random2", "letter_o"][seed % 3]
    obj = grasp_object(name)
    allowed = []
    for ring in obj.rings:
        k = int(rng.integers(0, 4))
        allowed.append(np.sort(rng.uniform(0, ring.length, 2 * k)).reshape(-1, 2))
    res = obj.restricted(allowed)
    alpha = np.deg2rad(35.0)
    for rings in [(a, b) for a in range(len(obj.rings)) for b in range(len(obj.rings))]:
        cells = graspable_cells(res, rings, alpha, "both")
        full = cells.expanded()
        r1, r2 = res.rings[rings[0]], res.rings[rings[1]]
        # blocked edges take part in no piece, no candidate pair
        assert not r1.blocked[full.i].any() and not r2.blocked[full.j].any()
        ci, cj = candidate_pairs(r1, r2, alpha)
        assert not r1.blocked[ci].any() and not r2.blocked[cj].any()
        # G of the restricted object is G cut to the allowed boundary
        g = graspable_set_geometry(cells)
        base = graspable_set_geometry(graspable_cells(obj, rings, alpha, "both"))
        want = base.intersection(allowed_boxes(res, rings))
        area = r1.length * r2.length
        assert same_g(g, want, area)
        # and the pieces are still those of the reference
        ref = reference_pieces(r1, r2, alpha, "both", res.scale)
        keep = ~(r1.blocked[ref["i"]] | r2.blocked[ref["j"]])
        ref = {key: (v[keep] if key != "kind" else v) for key, v in ref.items()}
        check_against_reference(cells, ref, res.scale)


# ---------------------------------------------------------------- one ring: mirrored pieces

#: One-ring shapes for the mirror tests: holes, many short edges, a smooth outline.
MIRROR_NAMES = ["random0", "random2", "letter_o", "ellipse"]
MIRROR_DEGS = (10.0, 35.0, 60.0)
#: Fields a mirrored cell set must reproduce bit for bit.
EXACT_FIELDS = ("i", "j", "kind", "label", "run_i", "run_j0", "run_j1", "run_kind")
#: Half-plane coefficients with the axes swapped, and corners LL, LR, UL, UR -> LL, UL, LR, UR.
SWAP_AXES = [1, 0, 2]
SWAP_CORNERS = [0, 2, 1, 3]


def one_ring_cases(name):
    """(ring, half-angle, mode) of every one-ring pair of an object, for the mirror tests."""
    return [
        (r, deg, mode)
        for r in range(len(grasp_object(name).rings))
        for deg in MIRROR_DEGS
        for mode in MODES
    ]


def mirror_width(name, limited):
    """The width limit of the mirror tests: half the object's size, or none."""
    return 0.5 * grasp_object(name).scale if limited else None


def mirrored_cells(name, r, deg, mode, limited, mirror=True):
    return _mirrored_cells(name, int(r), float(deg), mode, bool(limited), bool(mirror))


@functools.cache
def _mirrored_cells(name, r, deg, mode, limited, mirror):
    width = mirror_width(name, limited)
    obj = grasp_object(name)
    return graspable_cells(obj, (r, r), np.deg2rad(deg), mode, max_width=width, mirror=mirror)


@pytest.mark.parametrize("limited", [False, True], ids=["free", "width"])
@pytest.mark.parametrize("name", MIRROR_NAMES)
def test_mirrored_pieces_are_the_computed_ones(name, limited):
    # mirroring the pieces (i, j), i < j, gives the pieces computing every pair gives
    n_explicit = n_runs = 0
    for r, deg, mode in one_ring_cases(name):
        where = f"ring {r}, {deg:g} deg, {mode}"
        mir = mirrored_cells(name, r, deg, mode, limited)
        full = mirrored_cells(name, r, deg, mode, limited, mirror=False)
        assert mir.twin is not None and full.twin is None
        assert mir.max_width == full.max_width == mirror_width(name, limited)
        for f in EXACT_FIELDS:
            np.testing.assert_array_equal(
                getattr(mir, f), getattr(full, f), err_msg=f"{f}, {where}"
            )
        for f in ("lower", "upper", "corners"):
            np.testing.assert_allclose(
                getattr(mir, f), getattr(full, f), rtol=LINE_ATOL, atol=EXACT_RTOL, err_msg=where
            )
        if limited:
            np.testing.assert_array_equal(mir.wcut, full.wcut, err_msg=where)
        else:
            assert mir.wcut is None and full.wcut is None
        n_explicit += mir.n_explicit
        n_runs += mir.n_full_runs
    # the comparison is not vacuous
    assert n_explicit > 0 and n_runs > 0


@pytest.mark.parametrize("band", [1, 7, 64])
def test_runs_transposed_in_bands(monkeypatch, band):
    # the full cells are transposed a band of columns at a time: any band size
    # gives the runs of computing every pair (one column or a few per band here)
    import icropt.cells as cells_module

    obj = icropt.grasp_object(shapes.ellipse(120, 1.2, 1.0))
    full = graspable_cells(obj, (0, 0), np.deg2rad(30.0), mirror=False)
    assert int(np.sum(full.run_j1 - full.run_j0 + 1)) > 20 * band
    monkeypatch.setattr(cells_module, "TRANSPOSE_CELLS", band)
    mir = graspable_cells(obj, (0, 0), np.deg2rad(30.0))
    for f in EXACT_FIELDS:
        np.testing.assert_array_equal(getattr(mir, f), getattr(full, f), err_msg=f)
    tr = transposed(full)
    for f in ("run_i", "run_j0", "run_j1", "run_kind"):
        np.testing.assert_array_equal(getattr(tr, f), getattr(full, f), err_msg=f)


@pytest.mark.parametrize("limited", [False, True], ids=["free", "width"])
@pytest.mark.parametrize("name", MIRROR_NAMES)
def test_twin_is_the_mirror_image(name, limited):
    for r, deg, mode in one_ring_cases(name):
        c = mirrored_cells(name, r, deg, mode, limited)
        k = c.n_explicit
        twin = c.twin
        assert twin.shape == (k,) and np.issubdtype(twin.dtype, np.integer)
        # an involution without fixed points, onto the pieces (j, i)
        np.testing.assert_array_equal(twin[twin], np.arange(k))
        assert not np.any(twin == np.arange(k))
        np.testing.assert_array_equal(c.i[twin], c.j)
        np.testing.assert_array_equal(c.j[twin], c.i)
        assert 2 * np.sum(c.i < c.j) == k
        # the mirror image is the twin with its axes swapped, bit for bit
        np.testing.assert_array_equal(c.lower[twin], c.lower[:, SWAP_AXES])
        np.testing.assert_array_equal(c.upper[twin], c.upper[:, SWAP_AXES])
        np.testing.assert_array_equal(c.corners[twin], c.corners[:, SWAP_CORNERS])
        np.testing.assert_array_equal(c.kind[twin], c.kind)
        np.testing.assert_array_equal(c.label[twin], c.label)
        if c.wcut is not None:
            np.testing.assert_array_equal(c.wcut[twin], c.wcut)


@pytest.mark.parametrize("limited", [False, True], ids=["free", "width"])
@pytest.mark.parametrize("name", MIRROR_NAMES)
def test_mirrored_pieces_are_sorted_and_exactly_symmetric(name, limited):
    for r, deg, mode in one_ring_cases(name):
        c = mirrored_cells(name, r, deg, mode, limited)
        n = c.ring1.n
        # explicit pieces sorted by (i, j), one per cell
        assert np.all(np.diff(c.i * n + c.j) > 0)
        # runs sorted by (i, j0), not overlapping within a column
        assert np.all(np.diff(c.run_i * n + c.run_j0) > 0)
        assert np.all(c.run_j0 <= c.run_j1)
        same = c.run_i[1:] == c.run_i[:-1]
        assert np.all(c.run_j0[1:][same] > c.run_j1[:-1][same])
        # never across the diagonal
        assert not np.any((c.run_j0 <= c.run_i) & (c.run_i <= c.run_j1))
        # G exactly symmetric about u = u': transposing changes no bit
        tr = transposed(c)
        for f in (*EXACT_FIELDS, "lower", "upper", "corners"):
            np.testing.assert_array_equal(getattr(tr, f), getattr(c, f), err_msg=f)
        if c.wcut is not None:
            np.testing.assert_array_equal(tr.wcut, c.wcut)


@pytest.mark.parametrize(
    "name, rings",
    [("random0", (0, 1)), ("random0", (1, 0)), ("letter_o", (0, 1)), ("two_parts", (0, 2))],
)
def test_no_twin_on_two_rings(name, rings):
    obj = grasp_object(name)
    for mirror in (True, False):
        c = graspable_cells(obj, rings, np.deg2rad(60.0), "both", mirror=mirror)
        assert not c.same_ring and c.twin is None
        assert c.n_explicit > 0


@pytest.mark.parametrize("name", MIRROR_NAMES)
def test_no_twin_without_mirroring(name):
    for r, deg, mode in one_ring_cases(name):
        assert mirrored_cells(name, r, deg, mode, False, mirror=False).twin is None


@pytest.mark.parametrize("name", MIRROR_NAMES)
def test_expanded_and_transposed_have_no_twin(name):
    with_runs = 0
    for r, deg, mode in one_ring_cases(name):
        c = mirrored_cells(name, r, deg, mode, False)
        assert c.twin is not None
        assert transposed(c).twin is None
        full = c.expanded()
        if c.n_full_runs:
            # the run cells join without twins: the indices no longer hold
            assert full.twin is None
            with_runs += 1
        else:
            # nothing added, nothing moved: the same cell set, its twins still right
            assert full is c
    assert with_runs > 0


@pytest.mark.parametrize("name, deg", [("random0", 35.0), ("letter_o", 60.0), ("ellipse", 35.0)])
def test_explicit_limit_counts_the_mirror_images(name, deg):
    obj = grasp_object(name)
    alpha = np.deg2rad(deg)
    everything = graspable_cells(obj, (0, 0), alpha, "both", mirror=False)
    mir = graspable_cells(obj, (0, 0), alpha, "both")
    total = everything.n_explicit
    computed = int(np.sum(mir.i < mir.j))
    computed_runs = int(np.sum(mir.run_i < mir.run_j0))
    assert 2 * computed == total
    # a limit the computed half stays within, the whole does not
    limit = total - 1
    assert computed + computed_runs <= limit
    with pytest.raises(TooLargeError, match=f"more than {limit:,} partial pieces"):
        graspable_cells(obj, (0, 0), alpha, "both", max_explicit=limit)
    with pytest.raises(TooLargeError):
        graspable_cells(obj, (0, 0), alpha, "both", max_explicit=limit, mirror=False)
    # a limit above everything held passes
    roomy = total + everything.n_full_runs
    kept = graspable_cells(obj, (0, 0), alpha, "both", max_explicit=roomy)
    np.testing.assert_array_equal(kept.i, everything.i)
    np.testing.assert_array_equal(kept.j, everything.j)


@pytest.mark.parametrize("limited", [False, True], ids=["free", "width"])
@pytest.mark.parametrize("name", MIRROR_NAMES)
def test_twin_sums_are_the_computed_ones(name, limited):
    # the extremes of x + y shared with the twins are those computed piece by piece
    n_pieces = 0
    for r, deg, mode in one_ring_cases(name):
        c = mirrored_cells(name, r, deg, mode, limited)
        got = configuration_space(c).sums
        want = configuration_space(replace(c, twin=None)).sums
        assert got.shape == (c.n_explicit, 2)
        np.testing.assert_array_equal(got, want)
        n_pieces += c.n_explicit
    assert n_pieces > 0


@pytest.mark.parametrize("limited", [False, True], ids=["free", "width"])
@pytest.mark.parametrize("name", MIRROR_NAMES)
def test_optimum_does_not_depend_on_mirroring(name, limited):
    found = 0
    for r, deg, mode in one_ring_cases(name):
        for criterion in ("area", "square"):
            values = [
                optimise(
                    configuration_space(mirrored_cells(name, r, deg, mode, limited, mirror=m)),
                    criterion,
                ).value
                for m in (True, False)
            ]
            a, b = values
            assert a == pytest.approx(b, rel=VALUE_RTOL, abs=0), (r, deg, mode, criterion)
            found += b > 0
    assert found > 0
