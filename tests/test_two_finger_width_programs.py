"""Unit tests of icropt.two_finger.width_programs: the per-range second-order cone programs."""

from __future__ import annotations

import numpy as np
import pytest
from support import U_SHAPE, VALUE_RTOL, RECT_2x1
from support_gripper import WIDTH_REFERENCE_RTOL

import icropt
from icropt.cells import graspable_cells
from icropt.cspace import configuration_space
from icropt.testing.reference import exhaustive_width_optimum, feasible_ranges
from icropt.two_finger.closed_form import Thresholds, evaluate_ranges
from icropt.two_finger.width_programs import solve_width_ranges, width_touches

ALPHA = float(np.deg2rad(20.0))
#: A program's rectangle may pass the limit by rounding (the pipeline, not the
#: program, shrinks the returned regions into it): this much, times W.
PROGRAM_WIDTH_RTOL = 1e-9


def _space(geometry, max_width):
    obj = icropt.grasp_object(geometry)
    sp = configuration_space(graspable_cells(obj, (0, 0), ALPHA, max_width=max_width))
    return obj, sp, Thresholds(sp)


def _corner_distances(sp, ranges, rect):
    """Distances between the two contacts at the four corners of each rectangle."""
    ring = sp.cells.ring1
    x0 = sp.col_arc[ranges[:, 0]] + rect[:, 0]
    y0 = sp.row_arc[ranges[:, 2]] + rect[:, 1]
    x1 = sp.col_arc[ranges[:, 1]] + rect[:, 2]
    y1 = sp.row_arc[ranges[:, 3]] + rect[:, 3]
    out = []
    for x, y in ((x0, y0), (x1, y0), (x0, y1), (x1, y1)):
        p, _ = ring.point_at(np.mod(x, ring.length))
        q, _ = ring.point_at(np.mod(y, ring.length))
        out.append(np.hypot(*(p - q).T))
    return np.column_stack(out)


@pytest.mark.parametrize("geometry", [RECT_2x1, U_SHAPE])
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_a_limit_beyond_the_diameter_changes_no_range(geometry, criterion):
    _, sp, thr = _space(geometry, None)
    r = feasible_ranges(sp)
    want, _ = evaluate_ranges(sp, thr, *r.T, criterion)
    got, _ = solve_width_ranges(sp, thr, r, criterion, 10.0)
    live = np.isfinite(want) & (want > 0)
    assert live.any()
    np.testing.assert_allclose(got[live], want[live], rtol=VALUE_RTOL)


@pytest.mark.parametrize("criterion", ["area", "square"])
@pytest.mark.parametrize("W", [1.2, 1.6, 2.1])
def test_rectangles_are_within_the_limit_and_their_values_are_their_sides(criterion, W):
    _, sp, thr = _space(RECT_2x1, W)
    r = feasible_ranges(sp)
    val, rect = solve_width_ranges(sp, thr, r, criterion, W)
    live = np.isfinite(val)
    assert live.any()
    d = _corner_distances(sp, r[live], rect[live])
    assert np.all(d <= W * (1.0 + PROGRAM_WIDTH_RTOL))
    a, b, c, e = r[live].T
    wdt = sp.col_arc[b] + rect[live, 2] - sp.col_arc[a] - rect[live, 0]
    hgt = sp.row_arc[e] + rect[live, 3] - sp.row_arc[c] - rect[live, 1]
    want = wdt * hgt if criterion == "area" else np.minimum(wdt, hgt)
    np.testing.assert_allclose(val[live], want, rtol=VALUE_RTOL)


@pytest.mark.parametrize("criterion", ["area", "square"])
def test_values_never_rise_as_the_limit_tightens(criterion):
    _, sp, thr = _space(RECT_2x1, 1.1)  # the tightest limit's cells: every range of the others
    r = feasible_ranges(sp)
    prev = None
    for W in (2.2, 1.8, 1.5, 1.3, 1.1):
        val, _ = solve_width_ranges(sp, thr, r, criterion, W)
        if prev is not None:
            assert np.all(val <= prev * (1.0 + VALUE_RTOL))
        prev = val


@pytest.mark.parametrize("criterion", ["area", "square"])
@pytest.mark.parametrize("W", [1.3, 1.8])
def test_best_range_equals_the_exhaustive_convex_reference(criterion, W):
    obj, sp, thr = _space(RECT_2x1, W)
    r = feasible_ranges(sp)
    val, _ = solve_width_ranges(sp, thr, r, criterion, W)
    want = exhaustive_width_optimum(obj, (0, 0), ALPHA, criterion, W)
    assert want > 0
    assert float(np.max(val)) == pytest.approx(want, rel=WIDTH_REFERENCE_RTOL)


def test_a_limit_below_the_facing_distance_leaves_nothing():
    # the U's nearest facing sides are 1 apart: no grasp fits in 0.9
    _, sp, thr = _space(U_SHAPE, None)
    r = feasible_ranges(sp)
    val, _ = solve_width_ranges(sp, thr, r, "area", 0.9)
    assert np.all(val == -np.inf)


def test_width_touches_finds_exactly_the_ranges_with_a_cut_cell_on_their_border():
    _, sp, _ = _space(RECT_2x1, 1.5)
    touches = width_touches(sp)
    n = min(sp.ncols, sp.nrows, 8)
    r = np.array(
        [(a, b, c, d) for a in range(n) for b in range(a, n) for c in range(n) for d in range(c, n)]
    )
    got = touches(*r.T)
    cut = sp.cells.wcut[sp.src]
    cut_cells = set(zip(sp.col[cut].tolist(), sp.row[cut].tolist(), strict=True))
    assert cut_cells
    want = []
    for a, b, c, d in r.tolist():
        border = {(x, y) for x in (a, b) for y in range(c, d + 1)}
        border |= {(x, y) for x in range(a, b + 1) for y in (c, d)}
        want.append(bool(border & cut_cells))
    assert got.tolist() == want
    assert any(want) and not all(want)
