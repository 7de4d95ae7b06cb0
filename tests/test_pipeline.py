"""Tests of icropt.pipeline: the size guards, ring-pair pruning and the result stage."""

from __future__ import annotations

import time

import numpy as np
import pytest
from support import VALUE_RTOL, plate_with_holes

import icropt
from icropt import pipeline, shapes
from icropt.errors import TooLargeError

#: Seconds a refused object may take before its error (the guards stop the work early).
GUARD_SECONDS = 5.0


def test_explicit_pieces_guard_stops_while_the_pieces_are_made(monkeypatch):
    star = shapes.star(600, seed=0)
    full = icropt.optimal_icr(star, 30.0, certify=False)
    assert full.stats["n_explicit_pieces"] > 20_000
    monkeypatch.setattr(pipeline, "MAX_EXPLICIT_PIECES", 5_000)
    t0 = time.perf_counter()
    with pytest.raises(TooLargeError, match=r"more than 5,000 partial pieces.*--simplify"):
        icropt.optimal_icr(star, 30.0, certify=False)
    assert time.perf_counter() - t0 < GUARD_SECONDS


def test_candidate_pairs_guard_counts_the_pairs_searched(monkeypatch):
    star = shapes.star(400, seed=1)
    monkeypatch.setattr(pipeline, "MAX_CANDIDATE_PAIRS", 1_000)
    with pytest.raises(TooLargeError, match=r"more than 1,000 candidate edge pairs"):
        icropt.optimal_icr(star, 20.0, certify=False)


def test_many_holes_cost_little_more_than_the_outline():
    """Ring pairs are pruned by bounds: of 401 x 401 pairs only a few are searched."""
    g = plate_with_holes(20)
    res = icropt.optimal_icr(g, 20.0, certify=False)
    assert res.stats["n_ring_pairs"] > 80_000
    assert res.stats["n_ring_pairs_searched"] <= 4
    # the outline alone holds the optimum: the same value
    outline = icropt.optimal_icr(g, 20.0, rings=(0, 0), certify=False)
    assert res.value == pytest.approx(outline.value, rel=VALUE_RTOL)


def test_claimed_stretches_hold_the_regions():
    g = shapes.letter_a()
    options = pipeline.check_options(20.0, None, certify=False)
    prep = pipeline.prepare(g, options)
    found = pipeline.search(prep, options)
    res = pipeline.build_result(prep, options, found, time.perf_counter())
    claims = pipeline.claimed(prep, found)
    assert len(claims) == 2
    for claim, reg in zip(sorted(claims, key=lambda c: c.start), res.regions, strict=True):
        assert claim.ring == reg.ring
        assert claim.start <= reg.start
        assert reg.start + reg.length <= claim.start + claim.length
        assert claim.length - reg.length < 1e-8 * claim.length


# ---------------------------------------------------------------- isolated pieces


#: Each pair bound switched off: (name in icropt.pipeline, its stand-in).
NO_BOUND = {
    "isolated_bound": lambda cells, criterion: None,
    "candidate_bound": lambda obj, pair, alpha, criterion: None,
}


def _with_and_without(monkeypatch, g, bound, stage):
    """Per criterion at 10 degrees: the result, how often ``stage`` of icropt.pipeline
    ran, and the same with ``bound`` switched off."""
    calls = []
    real = getattr(pipeline, stage)
    monkeypatch.setattr(pipeline, stage, lambda *a, **k: calls.append(1) or real(*a, **k))
    out = []
    for c in ("area", "square"):
        calls.clear()
        res = icropt.optimal_icr(g, 10.0, criterion=c, certify=False)
        n_res = len(calls)
        with monkeypatch.context() as m:
            m.setattr(pipeline, bound, NO_BOUND[bound])
            calls.clear()
            ref = icropt.optimal_icr(g, 10.0, criterion=c, certify=False)
        assert (res.value, res.regions, res.kind) == (ref.value, ref.regions, ref.kind)
        out.append((c, res, n_res, ref, len(calls)))
    return out


def test_isolated_bound_changes_no_answer_and_skips_the_hole_pairs(monkeypatch):
    """A plate at 10 degrees: the outline-hole pairs cannot be pruned by their lengths or
    candidate area, but their pieces are isolated thin bands."""
    # the pieces' bound alone (the candidate cells' bound would skip the pairs first)
    monkeypatch.setattr(pipeline, "CANDIDATE_BOUND_PAIRS", -1)
    for c, res, optimised, ref, ref_optimised in _with_and_without(
        monkeypatch, plate_with_holes(6), "isolated_bound", "optimise"
    ):
        assert res.stats["n_ring_pairs_searched"] == ref.stats["n_ring_pairs_searched"]
        if c == "area":
            assert optimised < ref_optimised == ref.stats["n_ring_pairs_searched"]


@pytest.mark.parametrize("bound", list(NO_BOUND))
@pytest.mark.parametrize("seed", range(8))
def test_pair_bounds_agree_on_random_objects_with_holes(seed, bound, monkeypatch):
    from support import random_polygon_with_holes

    rng = np.random.default_rng(seed)
    g = random_polygon_with_holes(seed, n_outer=int(rng.integers(6, 20)), n_holes=1 + seed % 4)
    for deg in (3.0, 8.0, 20.0):
        for c in ("area", "square"):
            res = icropt.optimal_icr(g, deg, criterion=c, certify=False)
            with monkeypatch.context() as m:
                m.setattr(pipeline, bound, NO_BOUND[bound])
                ref = icropt.optimal_icr(g, deg, criterion=c, certify=False)
            assert (res.value, res.regions) == (ref.value, ref.regions), (deg, c)


# ---------------------------------------------------------------- isolated candidate cells


def test_candidate_bound_skips_small_holes_before_their_pieces(monkeypatch):
    """A plate at 10 degrees: the pairs of the outline and a small hole are skipped by
    their candidate cells, with the same answer as when every pair's pieces are made."""
    g = plate_with_holes(6, side=0.2)  # a hole's edge times the outline's is below the optimum
    for c, _, made, _, ref_made in _with_and_without(
        monkeypatch, g, "candidate_bound", "graspable_cells"
    ):
        if c == "area":
            assert made < ref_made
