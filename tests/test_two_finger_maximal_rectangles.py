"""Tests of icropt.two_finger.maximal_rectangles: interior grid vertices (as runs) and maximal
rectangles.

Both are compared with brute forces: interior vertices from a dense
evaluation of every laid cell's corners, maximal rectangles of a dense 0/1
vertex grid by trying every column range.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from shapely.geometry import Polygon
from support import objects_with_holes
from support_core import laid_cells, rotate_start

import icropt
from icropt import shapes
from icropt.cells import graspable_cells
from icropt.cspace import configuration_space
from icropt.two_finger.maximal_rectangles import (
    LL,
    LR,
    UL,
    UR,
    interior_runs,
    interior_vertices,
    maximal_rectangles,
)

SETTINGS = settings(max_examples=150, deadline=None, derandomize=True, database=None)

OBJECTS = {
    **objects_with_holes(),
    "rectangle": shapes.rectangle(),
    "triangle": shapes.triangle(),
    "ellipse": shapes.ellipse(24),
    "star": shapes.star(9, seed=4, r_min=0.3),
}
#: letter_o's rings have 48 edges each: its grids are large for the brute forces.
SMALL = [name for name in OBJECTS if name != "letter_o"]


@functools.cache
def space_of(name, rings, deg, merge=True):
    obj = icropt.grasp_object(OBJECTS[name], merge_collinear=merge)
    return configuration_space(graspable_cells(obj, rings, np.deg2rad(deg)))


def ring_pairs(names):
    out = []
    for name in names:
        out += [(name, rings) for rings in ring_pairs_of(OBJECTS[name])]
    return out


def ring_pairs_of(geometry):
    k = len(icropt.grasp_object(geometry).rings)
    return [(a, b) for a in range(k) for b in range(k)]


CASES = [
    pytest.param(name, rings, deg, id=f"{name}-{rings[0]}{rings[1]}-{deg:g}")
    for name, rings in ring_pairs(SMALL)
    for deg in (20.0, 35.0, 60.0)
]


# ---------------------------------------------------------------- brute forces


def dense_interior(sp, strict: bool = False) -> np.ndarray:
    """(ncols + 1, nrows + 1) bool: the vertices held by the four cells around them.

    Each laid cell's corners are read from its piece in ``cells.expanded()``
    (a corner is held when ``min(lower, upper) >= -tol`` there; with ``strict``,
    when it exceeds ``tol``).
    """
    full = sp.cells.expanded()
    holds = np.zeros((sp.ncols, sp.nrows, 4), dtype=bool)
    for (c, r), m in laid_cells(sp.cells, sp.ncols, sp.nrows).items():
        holds[c, r] = full.corners[m] > full.tol if strict else full.corners[m] >= -full.tol
    grid = np.zeros((sp.ncols + 1, sp.nrows + 1), dtype=bool)
    grid[1:-1, 1:-1] = (
        holds[:-1, :-1, UR] & holds[1:, :-1, UL] & holds[:-1, 1:, LR] & holds[1:, 1:, LL]
    )
    return grid


def column_runs(grid: np.ndarray):
    """The runs of each column of a 0/1 grid, as (v, w0, w1) arrays sorted by (v, w0)."""
    v, w0, w1 = [], [], []
    for col in range(grid.shape[0]):
        x = np.concatenate([[False], grid[col], [False]])
        d = np.diff(x.astype(np.int8))
        starts, ends = np.flatnonzero(d == 1), np.flatnonzero(d == -1) - 1
        v += [col] * len(starts)
        w0 += starts.tolist()
        w1 += ends.tolist()
    return tuple(np.array(a, dtype=np.int64) for a in (v, w0, w1))


def brute_maximal(grid: np.ndarray) -> set:
    """Every maximal all-True rectangle ``(v1, v2, w1, w2)`` of a 0/1 grid."""
    out = set()
    nv = grid.shape[0]
    for v1 in range(nv):
        acc = grid[v1].copy()
        for v2 in range(v1, nv):
            acc &= grid[v2]
            if not acc.any():
                break
            _, lo, hi = column_runs(acc[None, :])
            for w1, w2 in zip(lo.tolist(), hi.tolist(), strict=True):
                left = v1 > 0 and grid[v1 - 1, w1 : w2 + 1].all()
                right = v2 < nv - 1 and grid[v2 + 1, w1 : w2 + 1].all()
                if not left and not right:
                    out.add((v1, v2, w1, w2))
    return out


def batches(runs, **kwargs):
    return [np.column_stack(b) for b in maximal_rectangles(runs, **kwargs)]


def as_set(found) -> set:
    rows = np.vstack(found) if found else np.zeros((0, 4), dtype=np.int64)
    out = {tuple(int(x) for x in r) for r in rows}
    assert len(out) == rows.shape[0], "a rectangle was yielded twice"
    return out


def check_runs_format(v, w0, w1):
    for a in (v, w0, w1):
        assert a.dtype == np.int64
    assert np.all(w0 <= w1)
    same = v[1:] == v[:-1]
    assert np.all((v[1:] > v[:-1]) | same)
    # sorted, disjoint and not adjacent within a column
    assert np.all(w0[1:][same] > w1[:-1][same] + 1)


# ---------------------------------------------------------------- interior vertices


@pytest.mark.parametrize("name, rings, deg", CASES)
def test_interior_vertices_match_dense_corners(name, rings, deg):
    sp = space_of(name, rings, deg)
    grid = dense_interior(sp)
    v, w0, w1 = interior_runs(sp)
    check_runs_format(v, w0, w1)
    vv, ww = interior_vertices(sp)
    want_v, want_w = np.nonzero(grid)  # sorted by (v, w)
    np.testing.assert_array_equal(vv, want_v)
    np.testing.assert_array_equal(ww, want_w)
    # the runs are exactly the dense grid's column runs
    for got, want in zip((v, w0, w1), column_runs(grid), strict=True):
        np.testing.assert_array_equal(got, want)


@pytest.mark.parametrize("name", ["letter_o", "random2", "two_parts"])
def test_interior_vertices_unmerged_and_large(name):
    for rings in ((0, 0), (0, 1), (1, 0)):
        for merge in (True, False):
            sp = space_of(name, rings, 35.0, merge)
            vv, ww = interior_vertices(sp)
            want_v, want_w = np.nonzero(dense_interior(sp))
            np.testing.assert_array_equal(vv, want_v)
            np.testing.assert_array_equal(ww, want_w)


def test_interior_vertices_of_runs_only():
    # at 40 degrees the rectangle's short-edge cells are full; each is alone in
    # its column, so no vertex has four cells around it
    sp = space_of("rectangle", (0, 0), 40.0)
    assert sp.cells.n_full_runs > 0
    v, w = interior_vertices(sp)
    assert not dense_interior(sp).any() and v.size == w.size == 0


def test_interior_vertices_of_an_empty_space():
    sp = space_of("triangle", (0, 0), 20.0)
    v, w0, w1 = interior_runs(sp)
    assert v.size == w0.size == w1.size == 0
    assert list(maximal_rectangles((v, w0, w1))) == []


def rotated(geometry, shift: int):
    """The polygon with its exterior starting ``shift`` vertices later (the seam moves)."""
    coords = np.asarray(geometry.exterior.coords)[:-1]
    return Polygon(rotate_start(coords, shift), [list(h.coords) for h in geometry.interiors])


#: Objects whose first ring starts elsewhere: G crosses the seam between the periods
#: (vertex column n1) at other places.
SEAM_OBJECTS = {
    **{f"ellipse@{k}": rotated(OBJECTS["ellipse"], k) for k in (1, 6, 11)},
    **{f"star@{k}": rotated(OBJECTS["star"], k) for k in (2, 5)},
    "random1@3": rotated(OBJECTS["random1"], 3),
    "letter_o": OBJECTS["letter_o"],
}


@functools.cache
def seam_space_of(name, rings, deg, limited, mode="both"):
    obj = icropt.grasp_object(SEAM_OBJECTS[name])
    width = 0.5 * obj.scale if limited else None
    return configuration_space(graspable_cells(obj, rings, np.deg2rad(deg), mode, max_width=width))


SEAM_CASES = [
    pytest.param(name, rings, deg, limited, id=f"{name}-{rings[0]}{rings[1]}-{deg:g}-{limited}")
    for name in SEAM_OBJECTS
    for rings in ring_pairs_of(SEAM_OBJECTS[name])
    for deg in (35.0, 60.0)
    for limited in (False, True)
]


@pytest.mark.parametrize("name, rings, deg, limited", SEAM_CASES)
def test_interior_runs_of_both_periods(name, rings, deg, limited):
    # the second period's runs are translates of the first's: compare every
    # vertex column with the dense corners, the seam v = n1 on its own too
    sp = seam_space_of(name, rings, deg, limited)
    n1 = sp.cells.ring1.n
    assert sp.ncols == 2 * n1
    grid = dense_interior(sp)
    got = interior_runs(sp)
    check_runs_format(*got)
    vv, ww = interior_vertices(sp)
    # the seam first, then every vertex column
    for col in [n1, *range(sp.ncols + 1)]:
        where = "the seam" if col == n1 else "period 1" if col < n1 else "period 2"
        np.testing.assert_array_equal(
            ww[vv == col],
            np.flatnonzero(grid[col]),
            err_msg=f"vertex column {col} of {sp.ncols} ({where})",
        )
    for a, b in zip(got, column_runs(grid), strict=True):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("name, rings, deg, limited", SEAM_CASES)
def test_strictly_interior_runs(name, rings, deg, limited):
    # the vertices the four cells around hold beyond the tolerance: a subset of the
    # interior ones, and on one mirrored ring symmetric, vertex (v, w) as (w, v + n)
    sp = seam_space_of(name, rings, deg, limited)
    grid = dense_interior(sp, strict=True)
    got = interior_runs(sp, strict=True)
    check_runs_format(*got)
    for a, b in zip(got, column_runs(grid), strict=True):
        np.testing.assert_array_equal(a, b)
    assert not np.any(grid & ~dense_interior(sp))
    if sp.cells.twin is not None:
        # off the grid's edges: the first vertex column and the last hold no runs
        n = sp.cells.ring1.n
        v, w = np.indices(grid.shape)
        v, w = v[1:-1].ravel(), w[1:-1].ravel()
        near = (w >= 1) & (w < 2 * n) & (v + n <= sp.nrows)  # (w, v + n)
        np.testing.assert_array_equal(grid[v[near], w[near]], grid[w[near], v[near] + n])
        far = (w > 2 * n) & (w - n < 2 * n)  # a period back: (w - n, v)
        np.testing.assert_array_equal(grid[v[far], w[far]], grid[w[far] - n, v[far]])


def test_interior_runs_cross_the_seam():
    # the cases above do hold interior vertices on the seam, on one ring and on two
    seen = set()
    for p in SEAM_CASES:
        name, rings, deg, limited = p.values
        sp = seam_space_of(name, rings, deg, limited)
        v, _, _ = interior_runs(sp)
        if np.any(v == sp.cells.ring1.n):
            seen.add(sp.cells.same_ring)
    assert seen == {True, False}


@pytest.mark.parametrize(
    "rings, mode",
    [((0, 0), "squeeze"), ((0, 1), "squeeze"), ((1, 0), "squeeze"), ((1, 1), "stretch")],
)
def test_interior_runs_of_both_periods_by_mode(rings, mode):
    # letter_o: squeezing grasps on the outline and across, stretching ones in the hole
    sp = seam_space_of("letter_o", rings, 60.0, False, mode)
    want = column_runs(dense_interior(sp))
    assert np.any(want[0] == sp.cells.ring1.n)
    for a, b in zip(interior_runs(sp), want, strict=True):
        np.testing.assert_array_equal(a, b)


# ---------------------------------------------------------------- maximal rectangles


def check_batches(found, grid):
    for k, b in enumerate(found):
        # batch k: the rectangles k + 1 columns wide, each all interior
        assert np.all(b[:, 1] - b[:, 0] == k)
        for v1, v2, w1, w2 in b.tolist():
            assert w1 <= w2 and grid[v1 : v2 + 1, w1 : w2 + 1].all()


@pytest.mark.parametrize("name, rings, deg", CASES)
def test_maximal_rectangles_of_g(name, rings, deg):
    sp = space_of(name, rings, deg)
    grid = dense_interior(sp)
    found = batches(interior_runs(sp))
    check_batches(found, grid)
    got = as_set(found)
    assert got == brute_maximal(grid)
    # every all-interior rectangle (here: every interior vertex) lies in one of them
    rows = np.array(sorted(got)).reshape(-1, 4)
    for v, w in zip(*np.nonzero(grid), strict=True):
        assert np.any((rows[:, 0] <= v) & (v <= rows[:, 1]) & (rows[:, 2] <= w) & (w <= rows[:, 3]))


@SETTINGS
@given(
    hnp.arrays(np.bool_, st.tuples(st.integers(1, 9), st.integers(1, 12)), elements=st.booleans())
)
def test_maximal_rectangles_of_random_grids(grid):
    runs = column_runs(grid)
    found = batches(runs)
    check_batches(found, grid)
    assert as_set(found) == brute_maximal(grid)


@SETTINGS
@given(
    hnp.arrays(np.bool_, st.tuples(st.integers(1, 8), st.integers(1, 10)), elements=st.booleans()),
    st.integers(0, 3),
)
def test_maximal_rectangles_keep_filter(grid, parity):
    def keep(v1, v2, w1, w2):
        assert v1.shape == v2.shape == w1.shape == w2.shape
        return (v1 + w2 + parity) % 3 != 0

    runs = column_runs(grid)
    want = {r for r in brute_maximal(grid) if (r[0] + r[3] + parity) % 3 != 0}
    assert as_set(batches(runs, keep=keep)) == want


@SETTINGS
@given(
    hnp.arrays(np.bool_, st.tuples(st.integers(1, 8), st.integers(1, 10)), elements=st.booleans()),
    st.integers(0, 2**16),
)
def test_maximal_rectangles_from_some_starts(grid, seed):
    runs = column_runs(grid)
    v, w0, w1 = runs
    starts = np.random.default_rng(seed).uniform(size=v.shape) < 0.5

    def first_run(r):
        k = np.flatnonzero((v == r[0]) & (w0 <= r[2]) & (w1 >= r[3]))
        assert k.size == 1
        return int(k[0])

    want = {r for r in brute_maximal(grid) if starts[first_run(r)]}
    assert as_set(batches(runs, starts=starts)) == want


def test_maximal_rectangles_small_cases():
    # an L shape: two maximal rectangles, found once each
    grid = np.array([[1, 1, 1], [1, 0, 0], [1, 0, 0]], dtype=bool)
    assert as_set(batches(column_runs(grid))) == {(0, 2, 0, 0), (0, 0, 0, 2)}
    # a full grid: itself
    grid = np.ones((4, 5), dtype=bool)
    assert as_set(batches(column_runs(grid))) == {(0, 3, 0, 4)}
    # a plus sign
    grid = np.zeros((3, 3), dtype=bool)
    grid[1, :] = grid[:, 1] = True
    assert as_set(batches(column_runs(grid))) == {(1, 1, 0, 2), (0, 2, 1, 1)}
