"""Tests of icropt.regions: from the optimum's rectangle to the contact regions."""

from __future__ import annotations

import numpy as np
import pytest
from support import U_SHAPE

import icropt
from icropt import regions
from icropt.errors import SolverError
from icropt.tolerances import INSET_RTOL, WIDTH_ULPS

#: Excess over the cap removed in the cap test (a relative 1e-6 of the value).
EXCESS_RTOL = 1e-6
#: How far below its cap a capped value may land: the shortening doubles from the
#: least one, so at most about the excess again.
CAP_RTOL = 10 * EXCESS_RTOL


def test_the_inset_is_relative_at_least_the_floor_and_at_most_an_eighth():
    for side in (1e-6, 1e-3, 1.0, 1e3):
        # a side ending at arc lengths of its own size: the relative inset wins
        assert regions.inset(side, side) == pytest.approx(INSET_RTOL * side, rel=1e-12)
        assert regions.inset(side, side, floor=side / 4) == side / 8  # the cap wins
        assert regions.inset(side, side, floor=side / 100) == side / 100
    # at least four ulps of the arc length where the side ends
    assert regions.inset(1e-6, 1e6) == 4.0 * np.spacing(1e6)


def test_capped_regions_are_at_most_the_cap_and_just_below_it():
    obj = icropt.grasp_object(U_SHAPE)
    res = icropt.optimal_icr(U_SHAPE, 20.0, certify=False)
    reg1, reg2 = res.regions
    for criterion in ("area", "square"):
        value = regions.regions_value(criterion, reg1, reg2)
        cap = value * (1 - EXCESS_RTOL)
        r1, r2 = regions.capped(obj, criterion, reg1, reg2, cap)
        got = regions.regions_value(criterion, r1, r2)
        assert got <= cap
        assert got >= cap * (1 - CAP_RTOL)
        # nested: shortened at both ends by the same amount
        for new, old in ((r1, reg1), (r2, reg2)):
            assert new.start > old.start and new.start + new.length < old.start + old.length
            assert (new.start - old.start) == pytest.approx(
                (old.start + old.length) - (new.start + new.length), rel=1e-6
            )


def _regions_at(e):
    """Two regions whose widest pair is hypot(0.1 (1 - e), 1): shrinking by e helps."""
    region = icropt.ContactRegion(
        ring=0, start=0.0, length=1.0, points=np.array([[0.0, 0.0], [0.1 * (1 - e), 0.0]]),
        edges=(0,), normals=np.array([[0.0, 1.0], [0.0, 1.0]]),
    )  # fmt: skip
    other = icropt.ContactRegion(
        ring=0, start=2.0, length=1.0, points=np.array([[0.0, 1.0], [0.0, 1.0]]),
        edges=(2,), normals=np.array([[0.0, -1.0], [0.0, -1.0]]),
    )  # fmt: skip
    return region, other


def test_width_shrink_is_the_least_that_fits():
    """Regions beyond the limit shrink by the least fraction (bisection), not more."""
    width = float(np.hypot(0.1 * 0.9, 1.0))  # fits from e = 0.1 on
    reg, other = regions.within_width(width, _regions_at)
    # within the limit up to the points' own rounding (WIDTH_ULPS of their coordinates)
    assert not regions.points_beyond(reg.points, other.points, width)
    assert regions.widest(reg, other) <= width + WIDTH_ULPS * np.spacing(1.0)
    assert reg.points[1, 0] == pytest.approx(0.09, abs=1e-12)


def test_width_shrink_refuses_rather_than_return_regions_beyond_the_limit():
    with pytest.raises(SolverError, match="max_width"):
        regions.within_width(0.999, _regions_at)
