"""Convex certificates (icropt.certificates) of the combinatorial optimum."""

from __future__ import annotations

import numpy as np
import pytest
from support import (
    CERT_RTOL,
    EXACT_RTOL,
    VALUE_RTOL,
    RECT_2x1,
    config_space,
    random_polygon_with_holes,
    reference_value,
    small_objects,
)

import icropt
from icropt import shapes
from icropt.certificates import SOLVER, certificate_ok, certify
from icropt.errors import CertificateError, ParameterError
from icropt.testing.range_programs import (
    exhaustive_convex_optimum,
    range_constraints,
    solve_range_program,
)
from icropt.testing.reference import feasible_ranges
from icropt.two_finger.closed_form import Thresholds, range_bounds, solve_ranges
from icropt.two_finger.optimum import optimise

PROGRAMS = {"square": ("lp",), "area": ("geo_mean", "log")}
#: A value this far below its range's optimum (relative; ten times the
#: certificate's tolerance) is refused.
WORSE_RTOL = 1e-5
#: The optimiser's rectangle satisfies its range's rows (unit-scaled) to this.
ROW_ATOL = 1e-9

CERT_OBJECTS = {
    "rectangle": shapes.rectangle(),
    "letter_a": shapes.letter_a(),
    "two_parts": shapes.two_parts(),
    "letter_o": shapes.letter_o(),
    "ellipse64": shapes.ellipse(64),
    "superellipse100": shapes.superellipse(100),
    "star62": shapes.star(62, seed=1),
    "holes": random_polygon_with_holes(5, n_outer=30, n_holes=3),
}


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


@pytest.mark.parametrize("name", list(CERT_OBJECTS))
@pytest.mark.parametrize("criterion", ["area", "square"])
@pytest.mark.parametrize("deg", [12.0, 27.0])
def test_certificate_of_optimum(name, criterion, deg):
    res = icropt.optimal_icr(CERT_OBJECTS[name], deg, criterion=criterion)
    cert = res.certificate
    assert cert is not None
    assert cert.solver == SOLVER == "CLARABEL"
    assert set(cert.gaps) == set(PROGRAMS[criterion])
    assert set(cert.status) == set(PROGRAMS[criterion])
    assert set(cert.values) == {"combinatorial", *PROGRAMS[criterion]}
    for prog in PROGRAMS[criterion]:
        assert cert.status[prog] == "optimal"
        assert cert.gaps[prog] <= CERT_RTOL, (prog, cert.gaps)
        assert _rel(cert.values[prog], cert.values["combinatorial"]) <= CERT_RTOL
    assert cert.max_gap == max(cert.gaps.values())
    assert certificate_ok(cert)
    # the combinatorial value is the exact one; the result's value is the inset rectangle's
    assert _rel(res.value, cert.values["combinatorial"]) <= VALUE_RTOL
    assert res.value <= cert.values["combinatorial"]
    assert len(cert.cell_range) == 4 and all(isinstance(x, int) for x in cert.cell_range)
    a, b, c, d = cert.cell_range
    assert a <= b and c <= d
    # rows come from the range's partial pieces only (full cells hold their whole box)
    assert cert.n_constraints >= 0
    assert cert.solve_seconds >= 0
    d_ = cert.to_dict()
    assert d_["max_gap"] == cert.max_gap and d_["solver"] == "CLARABEL"


@pytest.mark.parametrize("name", ["rectangle", "letter_a", "ellipse64"])
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_certify_false(name, criterion):
    g = CERT_OBJECTS[name]
    on = icropt.optimal_icr(g, 20.0, criterion=criterion, certify=True)
    off = icropt.optimal_icr(g, 20.0, criterion=criterion, certify=False)
    assert off.certificate is None
    assert on.certificate is not None
    assert off.value == on.value
    assert np.array_equal(off.rectangle, on.rectangle)
    assert [r.start for r in off.regions] == [r.start for r in on.regions]


def test_no_grasp_has_no_certificate():
    res = icropt.optimal_icr(shapes.triangle(), 20.0, certify=True)
    assert res.certificate is None and res.value == 0.0


def _optimum(g, pair, deg, criterion):
    sp = config_space(g, pair, deg)
    opt = optimise(sp, criterion)
    return sp, opt


@pytest.mark.parametrize("criterion", ["area", "square"])
def test_programs_on_optimum_range(criterion):
    """Each program of the optimum's range reproduces the combinatorial value."""
    for g in small_objects()[:8]:
        sp, opt = _optimum(g, (0, 0), 25.0, criterion)
        for prog in PROGRAMS[criterion]:
            v, status, n = solve_range_program(sp, opt.cell_range, prog)
            assert status == "optimal" and n >= 0
            assert _rel(v, opt.value) <= CERT_RTOL, (prog, v, opt.value)


@pytest.mark.parametrize("criterion", ["area", "square"])
def test_certificate_detects_a_wrong_value(criterion):
    """A certificate that disagrees is an error, never a result marked as certified."""
    sp, opt = _optimum(shapes.star(9, seed=8, r_min=0.3), (0, 0), 25.0, criterion)
    good = certify(sp, opt.cell_range, opt.value, criterion, opt.local)
    assert certificate_ok(good)
    assert good.n_constraints > 0  # this optimum's range has partial pieces
    with pytest.raises(CertificateError, match="relative gap") as err:
        certify(sp, opt.cell_range, opt.value * 1.01, criterion, opt.local)
    assert "report the input" in str(err.value) and "certify=False" in str(err.value)
    # a rectangle that is not the range's optimum: the program finds better nearby
    worse = opt.local.copy()
    worse[2] -= 0.1 * (opt.rect[2] - opt.rect[0])  # the right side moved in
    x0, y0, x1, y1 = opt.rect
    a, b = (x1 - x0) * 0.9, y1 - y0
    v = a * b if criterion == "area" else min(a, b)
    if v < opt.value * (1 - WORSE_RTOL):
        with pytest.raises(CertificateError):
            certify(sp, opt.cell_range, v, criterion, worse)


def test_optimum_satisfies_range_constraints():
    """The optimiser's rectangle satisfies the certificate's affine constraints."""
    for g in small_objects()[:8]:
        for criterion in ("area", "square"):
            sp, opt = _optimum(g, (0, 0), 25.0, criterion)
            G, h, origin, box, scale = range_constraints(sp, opt.cell_range)
            x0, y0, x1, y1 = opt.rect
            z = np.array([x0 - origin[0], y0 - origin[1], x1 - origin[0], y1 - origin[1]]) / scale
            assert np.all(G @ z + h >= -ROW_ATOL)
            lo, hi = box[0::2], box[1::2]
            assert np.all(z >= lo - EXACT_RTOL) and np.all(z <= hi + EXACT_RTOL)


def test_range_with_empty_cell_returns_zero():
    sp = config_space(RECT_2x1, (0, 0), 20.0)
    # same ring: cell (0, 0) is on the diagonal, never laid
    assert sp.lookup(np.array([0]), np.array([0]))[0] == -1
    for prog in ("lp", "geo_mean", "log"):
        v, status, n = solve_range_program(sp, (0, 0, 0, 0), prog)
        assert v == 0.0
        assert n == 0
        assert "infeasible" in status
    assert range_constraints(sp, (0, 0, 0, 0)) is None


def _ranges_without_rectangle(sp):
    """Ranges of non-empty cells with constraints, but no rectangle (closed form: -inf)."""
    r = feasible_ranges(sp)
    ll, lo, ur, up, shift, ok = range_bounds(sp, Thresholds(sp), *r.T)
    val, _ = solve_ranges(ll, lo, ur, up, "square", shift)
    out = []
    for rng, v, good in zip(r, val, ok, strict=True):
        rng = tuple(int(x) for x in rng)
        if (not good or not np.isfinite(v)) and range_constraints(sp, rng) is not None:
            out.append(rng)
    return out


@pytest.mark.parametrize("prog", ["lp", "geo_mean", "log"])
def test_infeasible_range_returns_zero(prog):
    """A range of non-empty cells holding no rectangle is infeasible: value 0.

    Documented contract ("0 when the range is infeasible"). Found failing
    for "lp": the LP lets x1 < x0 (its side variable t goes negative) and
    returns a negative "optimal" value, e.g. -0.1226 for the range
    (1, 2, 4, 4) of star(5, seed=0, r_min=0.3) at 30 degrees.
    """
    g = shapes.star(5, seed=0, r_min=0.3)
    sp = config_space(g, (0, 0), 30.0)
    bad = _ranges_without_rectangle(sp)
    assert (1, 2, 4, 4) in bad
    values = {rng: solve_range_program(sp, rng, prog)[0] for rng in bad}
    wrong = {rng: v for rng, v in values.items() if v != 0.0}
    assert not wrong, f"{len(wrong)} of {len(bad)} infeasible ranges give nonzero {prog}: {wrong}"


def test_unknown_program():
    sp = config_space(RECT_2x1, (0, 0), 20.0)
    with pytest.raises(ParameterError, match="program"):
        solve_range_program(sp, (1, 1, 3, 3), "qp")


def test_exhaustive_convex_max_ranges():
    sp = config_space(RECT_2x1, (0, 0), 20.0)
    n = len(feasible_ranges(sp))
    assert n > 1
    with pytest.raises(ParameterError, match="max_ranges"):
        exhaustive_convex_optimum(sp, "square", max_ranges=n - 1)
    value, rng = exhaustive_convex_optimum(sp, "square", max_ranges=n)
    assert _rel(value, 2 * np.tan(np.deg2rad(20))) <= CERT_RTOL
    assert rng is not None and len(rng) == 4


#: Found by tests/test_fuzz.py (a seeded star with two star holes).
FUZZ_FOUND_WKT = (
    "POLYGON ((0.0965704901953701 0.7145130553080249, -0.6707163010013975 0.711108250267824, "
    "-0.2474862468283371 -0.8532220736112763, 0.5643867269615346 -1.382348797309389e-16, "
    "0.0965704901953701 0.7145130553080249), (-0.1510007597887395 0.2996144885749978, "
    "-0.161068641990518 0.0719121151397537, -0.0069108106974029 0.142614969495361, "
    "-0.1510007597887395 0.2996144885749978), (0.0330449999154892 -0.0764119732794591, "
    "0.1140576906857248 -0.2258008150613331, 0.1892763671408767 -0.1426149694953611, "
    "0.0330449999154892 -0.0764119732794591))"
)


@pytest.mark.parametrize(
    ("geometry", "deg", "criterion"),
    [
        (RECT_2x1, 0.01, "area"),  # geo_mean gap 2.7e-6
        (shapes.regular_polygon(4), 0.01, "square"),  # lp gap 1.2e-6
        (FUZZ_FOUND_WKT, 1.0, "area"),  # geo_mean gap 2.3e-6
    ],
    ids=["rectangle-0.01-area", "square-0.01-square", "fuzz_found-1.0-area"],
)
def test_certificate_small_friction(geometry, deg, criterion):
    """Small half-angles (small ICRs inside large cells) must certify too.

    Found failing: the programs are normalised by the cell range's size, not
    the rectangle's, so Clarabel's default tolerances are large relative to
    the rectangle and the gap exceeds CERTIFICATE_RTOL (the combinatorial
    value itself agrees with the exhaustive reference).
    """
    res = icropt.optimal_icr(geometry, deg, criterion=criterion)
    assert res.found
    assert _rel(res.value, reference_value(geometry, deg, criterion)) <= VALUE_RTOL
    for prog in PROGRAMS[criterion]:
        assert res.certificate.status[prog] == "optimal"
    assert res.certificate.max_gap <= CERT_RTOL, res.certificate.gaps
