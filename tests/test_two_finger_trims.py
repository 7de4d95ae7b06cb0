"""Tests of icropt.two_finger.trims: the trims of maximal rectangles that the optimiser forms.

* the search with its pruning (rules, pins, shared trims, bounds) equals the
  exhaustive closed form on small filleted outlines, and the search without
  the pruning (``PRUNE_TRIMS = False``, every trim) on larger ones, with the
  gripper options too;
* the moves read from the rectangles' sides are those of the special cells;
* every bound is at least the closed-form value of every trim it bounds;
* the blocks: lowered block sizes give the same answers, and no block is
  larger than its limit (the pruning applies to every block here, however few
  its trims: ``FEW_TRIMS = 0``);
* the guards: lowered limits raise TooLargeError.
"""

from __future__ import annotations

import numpy as np
import pytest
from support import VALUE_RTOL, config_space, filleted_objects

import icropt
import icropt.two_finger.maximal_rectangles as rectangles
import icropt.two_finger.optimum as optimize
import icropt.two_finger.trims as trims
from icropt import shapes
from icropt.errors import TooLargeError
from icropt.testing.reference import exhaustive_optimum
from icropt.two_finger.closed_form import Thresholds, evaluate_ranges
from icropt.two_finger.maximal_rectangles import interior_runs, maximal_rectangles

CRITERIA = ("area", "square")
SMALL = {**filleted_objects(1), **{f"{k}-2": g for k, g in filleted_objects(2).items()}}
SMALL.pop("tbracket-2")  # 18 vertices: the brute force takes seconds
SMALL.pop("bracket-hole-2")
MEDIUM = filleted_objects(8)


@pytest.fixture(autouse=True)
def _always_prune(monkeypatch):
    # the pruning even where the trims are few (by default a block with at most
    # FEW_TRIMS trims forms them all): these small outlines test it
    monkeypatch.setattr(trims, "FEW_TRIMS", 0)


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


def _live_rectangles(sp) -> np.ndarray:
    """The maximal rectangles of the first period, as ranges (A, B, C, D)."""
    runs = interior_runs(sp)
    M = [np.column_stack([v1 - 1, v2, w1 - 1, w2]) for v1, v2, w1, w2 in maximal_rectangles(runs)]
    M = np.concatenate(M) if M else np.zeros((0, 4), dtype=np.int64)
    return M[M[:, 0] < sp.period]


# ---------------------------------------------------------------- exactness


@pytest.mark.parametrize("name", list(SMALL))
def test_equals_exhaustive_reference(name):
    g = SMALL[name]
    obj = icropt.grasp_object(g)
    checked = 0
    for pair in obj.ring_pairs():
        for deg in (10.0, 25.0, 40.0):
            sp = config_space(g, pair, deg)
            for criterion in CRITERIA:
                ref, _, _ = exhaustive_optimum(sp, criterion)
                res = icropt.optimal_icr(g, deg, criterion=criterion, rings=pair, certify=False)
                if ref == 0.0:
                    assert res.value == 0.0, (pair, deg, criterion)
                    continue
                assert _rel(res.value, ref) <= VALUE_RTOL, (pair, deg, criterion, res.value, ref)
                checked += 1
    assert checked > 0


def _both_searches(monkeypatch, g, deg, criterion, **options):
    pruned = icropt.optimal_icr(g, deg, criterion=criterion, certify=False, **options)
    with monkeypatch.context() as m:
        m.setattr(trims, "PRUNE_TRIMS", False)
        full = icropt.optimal_icr(g, deg, criterion=criterion, certify=False, **options)
    return pruned, full


@pytest.mark.parametrize("name", list(MEDIUM))
@pytest.mark.parametrize("deg", [10.0, 25.0, 40.0])
def test_equals_the_search_without_pruning(monkeypatch, name, deg):
    for criterion in CRITERIA:
        pruned, full = _both_searches(monkeypatch, MEDIUM[name], deg, criterion)
        assert full.value > 0
        assert _rel(pruned.value, full.value) <= VALUE_RTOL, (criterion, pruned.value, full.value)
        # fewer ranges evaluated, never more than a few extra
        assert pruned.stats["n_candidate_ranges"] <= full.stats["n_candidate_ranges"] + 64


@pytest.mark.parametrize(
    "options",
    [{"max_width": 1.3}, {"finger_radius": 0.05}, {"mode": "squeeze"}],
    ids=["width-limit", "fingertip", "squeeze"],
)
@pytest.mark.parametrize("name", ["lbracket", "stadium", "bracket-hole"])
def test_equals_the_search_without_pruning_with_options(monkeypatch, name, options):
    for deg in (15.0, 35.0):
        pruned, full = _both_searches(monkeypatch, MEDIUM[name], deg, "area", **options)
        assert full.value > 0
        assert _rel(pruned.value, full.value) <= VALUE_RTOL, (deg, pruned.value, full.value)


def test_a_staircase_shares_its_trims():
    # the maximal rectangles along a fillet keep two sides in common: their shared
    # two-side trims are formed once, and far fewer trims than without pruning
    sp = config_space(filleted_objects(24)["stadium"], (0, 0), 30.0)
    M = _live_rectangles(sp)
    _, shared = np.unique(M[:, 0] * sp.nrows + M[:, 3], return_counts=True)
    assert shared.max() >= 10  # a staircase: ten rectangles or more keep A and D
    special = trims.SpecialCells(sp)
    every = sum(t.shape[0] for t in trims._unpruned(special, M))
    # no bound (every trim may win): only the rules, the pins and the sharing prune
    formed = sum(t.shape[0] for t in trims.trims(special, M, "area", lambda: 0.0))
    assert formed < every // 3


# ---------------------------------------------------------------- the parts


def _spaces():
    gs = {**MEDIUM, "star": shapes.star(80, seed=1, r_min=0.8), "ellipse": shapes.ellipse(60)}
    out = []
    for name, g in gs.items():
        for pair in icropt.grasp_object(g).ring_pairs()[:2]:
            out.append(pytest.param(g, pair, id=f"{name}-{pair[0]}{pair[1]}"))
    return out


def _sides_of(geometry, rings):
    """(space, rectangles, special cells, sides) at 15 and 35 degrees, where there are
    maximal rectangles."""
    for deg in (15.0, 35.0):
        sp = config_space(geometry, rings, deg)
        M = _live_rectangles(sp)
        if M.shape[0]:
            special = trims.SpecialCells(sp)
            yield sp, M, special, trims._Sides(special, trims._Vertices(sp), M)


@pytest.mark.parametrize("geometry, rings", _spaces())
def test_the_sides_read_the_special_cells(geometry, rings):
    # every cell along and just outside each rectangle's sides, against its piece
    checked = 0
    for sp, M, _special, sides in _sides_of(geometry, rings):
        A, B, C, D = M.T
        corners, tol = sp.cells.corners, sp.cells.tol
        for name, line, lo, hi, is_row in (
            ("c-1", C - 1, A, B, True), ("c", C, A, B, True), ("d", D, A, B, True),
            ("d+1", D + 1, A, B, True), ("a-1", A - 1, C, D, False), ("a", A, C, D, False),
            ("b", B, C, D, False), ("b+1", B + 1, C, D, False),
        ):  # fmt: skip
            o, pos = trims._spread(lo, hi)
            col, row = (pos, line[o]) if is_row else (line[o], pos)
            p = sp.lookup(col, row)
            for corner in range(4):
                want = np.zeros(p.shape, dtype=bool)
                want[p >= 0] = ~(corners[sp.src[p[p >= 0]], corner] > tol)
                np.testing.assert_array_equal(sides.bit(name, o, pos, corner), want)
                checked += int(want.sum())
    assert checked > 0


def _trims_with_owners(special, M):
    """Every one- and two-side trim of ``M``: (moved sides, owner, first, second, ranges)."""
    moves = trims._moves(special, *M.T)
    out = []
    for side in range(4):
        o, x, _ = moves[side]
        r = M[o].copy()
        r[:, side] = x
        out.append(((side,), o, x, None, r))
    for s1 in range(4):
        for s2 in range(s1 + 1, 4):
            o, x, y = trims._pairs(moves[s1][:2], moves[s2][:2], M.shape[0])
            r = M[o].copy()
            r[:, s1], r[:, s2] = x, y
            out.append(((s1, s2), o, x, y, r))
    return out


@pytest.mark.parametrize("geometry, rings", _spaces())
@pytest.mark.parametrize("criterion", CRITERIA)
def test_bounds_hold_every_trim(geometry, rings, criterion):
    checked = 0
    for sp, M, special, sides in _sides_of(geometry, rings):
        bnd = trims._Bounds(sides, criterion, lambda: -np.inf)
        thr = Thresholds(sp)
        for moved, o, x, y, r in _trims_with_owners(special, M):
            ok = (r[:, 0] < r[:, 1]) & (r[:, 2] < r[:, 3])
            o, x, r = o[ok], x[ok], r[ok]
            if r.shape[0] == 0:
                continue
            val, _ = evaluate_ranges(sp, thr, *r.T, criterion)
            if len(moved) == 1:
                bound = bnd.single(moved[0], o, x)
            else:
                y = y[ok]
                if moved in ((0, 1), (2, 3)):
                    first, second = bnd.opposite(moved[0], o, x, o, y)
                else:
                    first, second = bnd.adjacent(*moved, o, x, o, y)
                bound = bnd.of(**first, **second)
            finite = np.isfinite(val)
            assert np.all(bound[finite] >= val[finite]), moved
            checked += int(finite.sum())
    assert checked > 0


def test_running_extremes_restart_per_owner():
    rng = np.random.default_rng(5)
    owner = np.sort(rng.integers(0, 7, 200))
    values = rng.normal(size=200)
    values[rng.uniform(size=200) < 0.1] = -np.inf
    for low in (True, False):
        for reverse in (False, True):
            got = trims._running(values, owner, low, reverse)
            want = np.empty_like(values)
            for k in np.unique(owner):
                sel = np.flatnonzero(owner == k)
                v = values[sel][::-1] if reverse else values[sel]
                acc = np.maximum.accumulate(v) if low else np.minimum.accumulate(v)
                want[sel] = acc[::-1] if reverse else acc
            np.testing.assert_array_equal(got, want)


# ---------------------------------------------------------------- blocks and guards


def test_lowered_blocks_give_the_same_answers(monkeypatch):
    sizes = []
    real = trims._bounded_pairs

    def spy(*args, **kwargs):
        for item, k in real(*args, **kwargs):
            sizes.append(item.shape[0])
            yield item, k

    names = ("lbracket", "stadium", "tbracket")
    cases = [(MEDIUM[name], deg) for name in names for deg in (25, 40)]
    want = [icropt.optimal_icr(g, deg, certify=False).value for g, deg in cases]
    monkeypatch.setattr(trims, "TRIM_BLOCK", 3)
    monkeypatch.setattr(trims, "SIDE_BLOCK", 40)
    monkeypatch.setattr(trims, "PARTNER_CHUNK", 2)
    monkeypatch.setattr(trims, "_bounded_pairs", spy)
    got = [icropt.optimal_icr(g, deg, certify=False).value for g, deg in cases]
    assert got == want
    # every block of pairs within the limit (or one move's chunk of partners)
    assert sizes and max(sizes) <= max(trims.TRIM_BLOCK, trims.PARTNER_CHUNK)
    assert sum(1 for s in sizes if s > 0) > 20
    # the search without pruning, in blocks of 5 trims
    monkeypatch.setattr(trims, "PRUNE_TRIMS", False)
    monkeypatch.setattr(trims, "TRIM_BLOCK", 5)
    got = [icropt.optimal_icr(g, deg, certify=False).value for g, deg in cases]
    np.testing.assert_allclose(got, want, rtol=VALUE_RTOL)


def test_walk_guard(monkeypatch):
    # an ellipse's walks: more than 16 at once refused before they are formed
    g = shapes.ellipse(60, 1.3, 1.0)
    assert icropt.optimal_icr(g, 30.0, certify=False).value > 0
    monkeypatch.setattr(rectangles, "MAX_WALKS", 16)
    with pytest.raises(TooLargeError, match="walks would need"):
        icropt.optimal_icr(g, 30.0, certify=False)


def test_rectangle_guard(monkeypatch):
    # an ellipse holds many maximal rectangles that may win: refreshed every 4, at
    # most 4 held
    g = shapes.ellipse(120, 1.3, 1.0)
    assert icropt.optimal_icr(g, 30.0, certify=False).value > 0
    monkeypatch.setattr(optimize, "REFRESH", 4)
    monkeypatch.setattr(optimize, "MAX_RECTANGLES", 4)
    with pytest.raises(TooLargeError, match="maximal rectangles"):
        icropt.optimal_icr(g, 30.0, certify=False)
