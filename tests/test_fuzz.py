"""Random simple polygons with holes: the optimiser terminates and its answer checks out.

Objects are seeded star polygons with scaled, translated star holes placed
inside (:func:`support.star_with_holes`), optionally with collinear vertices
added; up to about 200 vertices in total. Every found result must pass the
independent checks (force closure of sampled contact pairs, region geometry,
certificate gap); objects of at most 16 vertices are also compared with the
exhaustive closed-form reference.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon
from support import (
    CERT_RTOL,
    VALUE_RTOL,
    assert_result_consistent,
    reference_value,
    star_with_holes,
)

import icropt

FUZZ = settings(
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)


def _with_collinear(poly: Polygon, every: int) -> Polygon:
    """Add the midpoint of every ``every``-th edge of each ring (0: none)."""
    if every == 0:
        return poly

    def split(lr):
        c = np.asarray(lr.coords)[:-1]
        out = []
        for i in range(len(c)):
            out.append(c[i])
            if i % every == 0:
                out.append(0.5 * (c[i] + c[(i + 1) % len(c)]))
        return out

    return Polygon(split(poly.exterior), [split(h) for h in poly.interiors])


@st.composite
def holed_polygons(draw, max_vertices: int, max_hole: int, min_outer: int = 4):
    """A seeded star with 0-4 star holes, at most ``max_vertices`` vertices before splitting."""
    seed = draw(st.integers(0, 2**31 - 1))
    n_holes = draw(st.integers(0, 4))
    hole_sizes = draw(st.lists(st.integers(3, max_hole), min_size=n_holes, max_size=n_holes))
    budget = max_vertices - 5
    kept = []
    for m in hole_sizes:
        if m <= budget - 3:
            kept.append(m)
            budget -= m
    n_outer = draw(st.integers(min(min_outer, budget + 5), budget + 5))
    return star_with_holes(seed, n_outer, kept)


def _check(res):
    assert isinstance(res, icropt.ICR)
    if not res.found:
        assert res.value == 0.0 and res.certificate is None and res.regions is None
        return
    assert_result_consistent(res, n=13)


def _check_certificate(res):
    if not res.found:
        assert res.certificate is None
        return
    cert = res.certificate
    assert cert is not None
    assert set(cert.status.values()) == {"optimal"}
    assert cert.max_gap <= CERT_RTOL, cert.gaps


small_cases = {
    "g": holed_polygons(max_vertices=16, max_hole=6),
    "deg": st.floats(1.0, 60.0),
    "criterion": st.sampled_from(["area", "square"]),
    "mode": st.sampled_from(["both", "squeeze", "stretch"]),
}
large_cases = {
    "g": holed_polygons(max_vertices=200, max_hole=60, min_outer=24),
    "every": st.sampled_from([0, 0, 1, 3]),
    "deg": st.floats(1.0, 60.0),
    "criterion": st.sampled_from(["area", "square"]),
    "mode": st.sampled_from(["both", "both", "squeeze", "stretch"]),
}


@settings(FUZZ, max_examples=150)
@given(**small_cases)
def test_small_objects_agree_with_exhaustive_reference(g, deg, criterion, mode):
    res = icropt.optimal_icr(g, deg, criterion=criterion, mode=mode, certify=False)
    _check(res)
    ref = reference_value(g, deg, criterion, mode)
    if ref == 0.0:
        assert res.value == 0.0
    else:
        assert abs(res.value - ref) <= VALUE_RTOL * ref, (res.value, ref)


@settings(FUZZ, max_examples=150)
@given(**small_cases)
def test_small_objects_certificate(g, deg, criterion, mode):
    res = icropt.optimal_icr(g, deg, criterion=criterion, mode=mode, certify=True)
    _check_certificate(res)


@settings(FUZZ, max_examples=80)
@given(**large_cases)
def test_large_objects_terminate_and_check_out(g, every, deg, criterion, mode):
    g = _with_collinear(g, every)
    assert icropt.grasp_object(g).n_vertices <= 400
    res = icropt.optimal_icr(g, deg, criterion=criterion, mode=mode, certify=False)
    _check(res)
    if res.found:
        # restricted to the answer's ring pair, the optimiser finds the same value
        pair = tuple(r.ring for r in res.regions)
        again = icropt.optimal_icr(
            g, deg, criterion=criterion, mode=mode, rings=pair, certify=False
        )
        assert again.value == res.value


@settings(FUZZ, max_examples=80)
@given(**large_cases)
def test_large_objects_certificate(g, every, deg, criterion, mode):
    g = _with_collinear(g, every)
    res = icropt.optimal_icr(g, deg, criterion=criterion, mode=mode, certify=True)
    _check_certificate(res)
