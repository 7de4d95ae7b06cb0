"""Tests of icropt.two_finger.bounds: every bound at least the value it bounds.

The bounds of cell ranges against the closed form on every sub-range of
sampled ranges; :func:`sides_bound` against a brute force on a grid; the
bounds of ring pairs against the optimum of the pair (the brute forces of
``icropt.testing`` check the optimiser that the bounds prune).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from shapely import affinity
from shapely.geometry import Polygon, box
from support import config_space, plate_with_holes, random_polygon_with_holes

import icropt
from icropt import shapes
from icropt.testing.reference import feasible_ranges
from icropt.two_finger.bounds import (
    box_bound,
    candidate_bound,
    isolated_bound,
    pair_bound,
    sides_bound,
    trim_bound,
)
from icropt.two_finger.closed_form import Thresholds, evaluate_ranges
from icropt.two_finger.maximal_rectangles import interior_vertices

CRITERIA = ("area", "square")

#: A bound may fall below the value it bounds by this much of the space's size (rounding).
BOUND_RTOL = 1e-12

#: Grid points per unit of side in the brute force of :func:`sides_bound`.
GRID = 400


def _brute_sides(W: float, H: float, S: float, criterion: str) -> float:
    a = np.linspace(0.0, W, GRID + 1)[:, None]
    b = np.linspace(0.0, H, GRID + 1)[None, :]
    v = a * b if criterion == "area" else np.minimum(a, b)
    return float(np.max(np.where(a + b <= S, v, 0.0)))


@pytest.mark.parametrize("criterion", CRITERIA)
def test_sides_bound_is_the_maximum_over_the_sides_and_their_sum(criterion):
    rng = np.random.default_rng(3)
    W, H = rng.uniform(0.0, 2.0, 300), rng.uniform(0.0, 2.0, 300)
    S = rng.uniform(0.0, 4.5, 300)
    got = sides_bound(W, H, S, criterion)
    for w, h, s, g in zip(W, H, S, got, strict=True):
        want = _brute_sides(w, h, s, criterion)
        step = 2.0 * max(w, h) / GRID  # how far the grid's best may stay below the maximum
        slack = step * (w + h) if criterion == "area" else step
        assert want - BOUND_RTOL <= g <= want + slack, (w, h, s, g, want)


def _holding(sp):
    """The test of which ranges ``(k, 4)`` hold a rectangle touching all their cells:
    non-empty cells, and every grid vertex strictly inside interior (as the exhaustive
    reference decides); the space's grids made once."""
    inner = np.zeros((sp.ncols + 1, sp.nrows + 1), dtype=bool)
    inner[interior_vertices(sp)] = True
    occupied = sp.occupancy() > 0

    def holds(r: np.ndarray) -> np.ndarray:
        return np.array(
            [
                bool(occupied[a : b + 1, c : d + 1].all())
                and bool(inner[a + 1 : b + 1, c + 1 : d + 1].all())
                for a, b, c, d in r
            ],
            dtype=bool,
        )

    return holds


def _sampled_ranges(sp, holds, rng, n: int, max_span: int = 5) -> np.ndarray:
    """Up to n ranges with a < b and c < d spanning at most ``max_span`` cells each way."""
    r = feasible_ranges(sp)
    r = r[(r[:, 0] < r[:, 1]) & (r[:, 2] < r[:, 3])]
    r = r[holds(r)]
    r = r[(r[:, 1] - r[:, 0] < max_span) & (r[:, 3] - r[:, 2] < max_span)]
    return r[rng.choice(r.shape[0], size=min(n, r.shape[0]), replace=False)]


@pytest.mark.parametrize("criterion", CRITERIA)
@pytest.mark.parametrize(
    "geometry",
    [shapes.ellipse(12), shapes.regular_polygon(9), shapes.star(12, seed=1, r_min=0.8)],
    ids=["ellipse", "9-gon", "star"],
)
def test_range_bounds_hold_every_sub_range(geometry, criterion):
    rng = np.random.default_rng(11)
    checked = 0
    for deg in (20.0, 35.0):
        sp = config_space(geometry, (0, 0), deg)
        thr = Thresholds(sp)
        holds = _holding(sp)
        tol = BOUND_RTOL * float(sp.col_arc[-1] + sp.row_arc[-1]) ** (
            2 if criterion == "area" else 1
        )
        for a, b, c, d in _sampled_ranges(sp, holds, rng, 40):
            box_b = box_bound(sp, *(np.array([x]) for x in (a, b, c, d)), criterion)[0]
            own = trim_bound(sp, *(np.array([x]) for x in (a, b, c, d)), criterion, trims=False)
            every = trim_bound(sp, *(np.array([x]) for x in (a, b, c, d)), criterion)
            assert own[0] <= box_b + tol and own[0] <= every[0] + tol
            subs = np.array(
                [
                    s
                    for s in itertools.product(
                        range(a, b + 1), range(a, b + 1), range(c, d + 1), range(c, d + 1)
                    )
                    if s[0] < s[1] and s[2] < s[3]  # what the trims are
                ]
            )
            subs = subs[holds(subs)]
            val, _ = evaluate_ranges(sp, thr, *subs.T, criterion)
            whole = (subs == [a, b, c, d]).all(axis=1)
            finite = np.isfinite(val)
            assert np.all(val[finite] <= every[0] + tol), (a, b, c, d)
            assert np.all(val[finite & whole] <= own[0] + tol)
            checked += int(finite.sum())
    assert checked >= 10


def _pair_optimum(obj, pair, alpha, criterion):
    from icropt.cells import graspable_cells
    from icropt.cspace import configuration_space
    from icropt.two_finger.optimum import optimise

    cells = graspable_cells(obj, pair, alpha, "both")
    return cells, optimise(configuration_space(cells), criterion).value


@pytest.mark.parametrize("criterion", CRITERIA)
@pytest.mark.parametrize("deg", [5.0, 10.0, 25.0])
def test_pair_bounds_are_never_below_the_pair_optimum(criterion, deg):
    """The rings' bound, the isolated pieces' bound and the isolated candidate cells' bound."""
    alpha = np.radians(deg)
    used = {"rings": 0, "pieces": 0, "candidates": 0}
    for g in (
        plate_with_holes(3),
        random_polygon_with_holes(2, n_outer=12, n_holes=3),
        shapes.letter_o(8),
    ):
        obj = icropt.grasp_object(g)
        for pair in obj.ring_pairs():
            cells, value = _pair_optimum(obj, pair, alpha, criterion)
            bounds = {
                "rings": pair_bound(obj, pair, alpha, criterion),
                "pieces": isolated_bound(cells, criterion),
                "candidates": candidate_bound(obj, pair, alpha, criterion),
            }
            if pair[0] == pair[1]:
                assert (bounds["pieces"], bounds["candidates"]) == (None, None)
            for name, bound in bounds.items():
                if bound is not None:
                    used[name] += 1
                    assert bound >= value, (name, pair, bound, value)
    # the outline-hole pairs of the plate are isolated, pieces and candidates
    assert all(n > 0 for n in used.values()), used


def test_candidate_bound_is_none_where_candidate_cells_touch():
    # a ring with many short edges facing the outline: neighbouring candidate cells
    disc = affinity.translate(shapes.regular_polygon(64, radius=2.0), 5.0, 5.0)
    g = Polygon(box(0, 0, 10, 10).exterior.coords, [disc.exterior.coords[::-1]])
    obj = icropt.grasp_object(g)
    assert candidate_bound(obj, (0, 1), np.radians(20.0), "area") is None
