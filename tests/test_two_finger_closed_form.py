"""Tests of icropt.two_finger.closed_form.Thresholds: direct reads and segment trees against
brute force."""

from __future__ import annotations

import numpy as np
import pytest
from support import config_space

import icropt.two_finger.closed_form as ranges
from icropt import shapes
from icropt.two_finger.closed_form import Thresholds

#: (geometry, rings, half-angle) of the spaces queried.
SPACES = [
    (shapes.star(40, seed=3), (0, 0), 30.0),
    (shapes.ellipse(60, 1.5, 1.0), (0, 0), 20.0),
    (shapes.letter_a(), (0, 1), 25.0),
]

#: Queries per space and threshold.
N_QUERIES = 300


def brute(sp, which, line, lo, hi):
    """The same maximum, one cell at a time."""
    thr = Thresholds(sp)
    out = np.full(len(line), -np.inf)
    for q, (ln, a, b) in enumerate(zip(line, lo, hi, strict=True)):
        for k in range(a, b):
            col, row = (ln, k) if which[1] == "x" else (k, ln)
            p = sp.lookup(np.array([col]), np.array([row]))
            if p[0] >= 0:
                out[q] = max(out[q], thr._values(which, p)[0])
    return out


@pytest.mark.parametrize("geometry, rings, deg", SPACES)
@pytest.mark.parametrize("which", ["tx0", "ty0", "tx1", "ty1"])
def test_direct_and_tree_answers_are_the_brute_force_maximum(
    monkeypatch, geometry, rings, deg, which
):
    sp = config_space(geometry, rings, deg)
    rng = np.random.default_rng(7)
    other = sp.nrows if which[1] == "x" else sp.ncols
    # queries around laid pieces, of 0 to 11 cells
    p = rng.integers(0, len(sp), N_QUERIES)
    line, at = (sp.col[p], sp.row[p]) if which[1] == "x" else (sp.row[p], sp.col[p])
    lo = np.maximum(at - rng.integers(0, 6, N_QUERIES), 0)
    hi = np.minimum(lo + rng.integers(0, 12, N_QUERIES), other)
    want = brute(sp, which, line, lo, hi)
    for per_query, least in ((10**9, 10**9), (-1, -1)):  # always direct, always the tree
        monkeypatch.setattr(ranges, "DIRECT_PER_QUERY", per_query)
        monkeypatch.setattr(ranges, "DIRECT_MIN", least)
        got = Thresholds(sp)._query(which, line, lo, hi)
        np.testing.assert_array_equal(got, want)
    # at least some queries meet a cut piece, or the test proves nothing
    assert np.isfinite(want).sum() > N_QUERIES // 10


@pytest.mark.parametrize("geometry, rings, deg", SPACES)
@pytest.mark.parametrize("corner", [0, 1, 2, 3])
def test_special_cells_read_directly_are_those_of_the_sorted_keys(
    monkeypatch, geometry, rings, deg, corner
):
    import icropt.two_finger.trims as trims

    sp = config_space(geometry, rings, deg)
    rng = np.random.default_rng(11)
    p = rng.integers(0, len(sp), N_QUERIES)
    found = []
    for per_query, least in ((10**9, 10**9), (-1, -1)):
        monkeypatch.setattr(trims, "DIRECT_PER_QUERY", per_query)
        monkeypatch.setattr(trims, "DIRECT_MIN", least)
        special = trims.SpecialCells(sp)
        lo = np.maximum(sp.row[p] - rng.integers(0, 6, N_QUERIES), 0)
        hi = np.minimum(lo + rng.integers(-1, 12, N_QUERIES), sp.nrows - 1)
        by_col = special.along_col(corner, sp.col[p], lo, hi)
        lo2 = np.maximum(sp.col[p] - rng.integers(0, 6, N_QUERIES), 0)
        hi2 = np.minimum(lo2 + rng.integers(-1, 12, N_QUERIES), sp.ncols - 1)
        by_row = special.along_row(corner, sp.row[p], lo2, hi2)
        found.append((by_col, by_row))
        rng = np.random.default_rng(11)
        rng.integers(0, len(sp), N_QUERIES)
    for (a_owner, a_pos), (b_owner, b_pos) in zip(found[0], found[1], strict=True):
        np.testing.assert_array_equal(a_owner, b_owner)
        np.testing.assert_array_equal(a_pos, b_pos)
    # brute force for the columns: every piece in the range whose corner is out
    (owner, row), _ = found[0]
    truth = ~(sp.cells.corners[sp.src, corner] > sp.cells.tol)
    rng = np.random.default_rng(11)
    p = rng.integers(0, len(sp), N_QUERIES)
    lo = np.maximum(sp.row[p] - rng.integers(0, 6, N_QUERIES), 0)
    hi = np.minimum(lo + rng.integers(-1, 12, N_QUERIES), sp.nrows - 1)
    want = []
    for q in range(N_QUERIES):
        sel = (sp.col == sp.col[p[q]]) & (sp.row >= lo[q]) & (sp.row <= hi[q]) & truth
        want += [(q, r) for r in sp.row[sel]]
    assert list(zip(owner.tolist(), row.tolist(), strict=True)) == want
    assert len(want) > N_QUERIES // 10
