"""The exact optimiser through :func:`icropt.optimal_icr`.

* analytic cases (rectangles, the equilateral triangle);
* exactness against the two brute forces (closed form over every feasible
  cell range, convex program over every range) on small objects, every ring
  pair, several half-angles, both criteria, every mode;
* regions that run across vertices beat every single edge pair;
* a conservative raster lower bound, computed with the wrench test only.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import Polygon
from support import (
    CERT_RTOL,
    RECT_SQUARE_20,
    VALUE_RTOL,
    RECT_2x1,
    assert_regions_force_closure,
    assert_result_consistent,
    best_single_cell_value,
    config_space,
    implied_value,
    objects_with_holes,
    raster_lower_bounds,
    reference_value,
    small_objects,
)

import icropt
from icropt import shapes
from icropt.testing.range_programs import exhaustive_convex_optimum
from icropt.testing.reference import exhaustive_optimum

CRITERIA = ("area", "square")
MODES = ("both", "squeeze", "stretch")

#: The rectangle with its short edges each split into two slightly bent edges:
#: single edge pairs lose most of the band, regions across the bend keep it.
BENT_RECTANGLE = Polygon([(0, 0), (2, 0), (2.03, 0.5), (2, 1), (0, 1), (-0.03, 0.5)])


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


def rectangle_values(width: float, height: float, half_angle_deg: float) -> dict[str, float]:
    """Closed form for a W x H rectangle, alpha < 45 degrees.

    Fingers on the two edges of length H (separation W) close for contacts
    whose heights differ by less than ``c = W tan(alpha)``; two intervals of
    lengths a, b <= H fit exactly when ``a + b <= 2c``, so the best square and
    the best area both take ``a = b = min(c, H)``. Likewise for the other pair.
    """
    t = np.tan(np.deg2rad(half_angle_deg))
    side = max(min(width * t, height), min(height * t, width))
    return {"square": side, "area": side * side}


# ---------------------------------------------------------------- analytic cases


class TestRectangle:
    def test_area_20(self):
        res = icropt.optimal_icr(RECT_2x1, half_angle_deg=20, criterion="area")
        side = 2 * np.tan(np.deg2rad(20))
        assert _rel(res.value, side**2) <= VALUE_RTOL
        assert abs(res.value - 0.5298973) < 5e-8  # (2 tan 20 deg)^2 to 7 digits
        assert_result_consistent(res)
        self._check_short_edges(res, side)

    def test_square_20(self):
        res = icropt.optimal_icr(RECT_2x1, half_angle_deg=20, criterion="square")
        side = 2 * np.tan(np.deg2rad(20))
        assert _rel(res.value, side) <= VALUE_RTOL
        assert abs(res.value - RECT_SQUARE_20) < 5e-7
        assert_result_consistent(res)
        self._check_short_edges(res, side)

    @staticmethod
    def _check_short_edges(res, side):
        # ring 0 runs (0,0) (2,0) (2,1) (0,1): edge 1 is x = 2, edge 3 is x = 0
        r1, r2 = res.regions
        assert {r1.edges, r2.edges} == {(1,), (3,)}
        for reg in res.regions:
            assert reg.ring == 0
            assert _rel(reg.length, side) <= VALUE_RTOL
            assert np.ptp(reg.points[:, 0]) == 0.0
            assert reg.points[0, 0] in (0.0, 2.0)
        # a + b <= 2c forces the same height interval on both edges
        h1 = np.sort(r1.points[:, 1])
        h2 = np.sort(r2.points[:, 1])
        assert np.allclose(h1, h2, rtol=0, atol=1e-9)

    @pytest.mark.parametrize("criterion", CRITERIA)
    def test_30_degrees_saturates(self, criterion):
        # 2 tan 30 > 1: the whole short edges
        res = icropt.optimal_icr(RECT_2x1, half_angle_deg=30, criterion=criterion)
        assert _rel(res.value, 1.0) <= VALUE_RTOL
        assert_result_consistent(res)
        assert sorted(r.edges for r in res.regions) == [(1,), (3,)]
        for reg in res.regions:
            assert _rel(reg.length, 1.0) <= VALUE_RTOL

    @pytest.mark.parametrize(
        ("width", "height", "deg"),
        [
            (2.0, 1.0, 20.0),
            (2.0, 1.0, 30.0),
            (3.0, 1.0, 10.0),
            (1.0, 3.0, 10.0),
            (1.5, 1.0, 40.0),
            (4.0, 0.5, 5.0),
            (1.0, 1.0, 25.0),
            (5.0, 2.0, 15.0),
            (0.3, 2.0, 44.0),  # the pair of long edges wins
            (2.0, 1.0, 0.01),  # tiny friction
            (2.0, 1.0, 44.9),
        ],
    )
    @pytest.mark.parametrize("criterion", CRITERIA)
    def test_formula(self, width, height, deg, criterion):
        # values only: the certificates of rectangles (including 0.01 degrees)
        # are tested in test_certificates.py
        res = icropt.optimal_icr(
            shapes.rectangle(width, height), deg, criterion=criterion, certify=False
        )
        want = rectangle_values(width, height, deg)[criterion]
        assert _rel(res.value, want) <= VALUE_RTOL
        assert_result_consistent(res)

    @settings(max_examples=40, deadline=None, derandomize=True, database=None)
    @given(
        width=st.floats(0.2, 5.0),
        height=st.floats(0.2, 5.0),
        deg=st.floats(1.0, 44.0),
        criterion=st.sampled_from(CRITERIA),
    )
    def test_formula_property(self, width, height, deg, criterion):
        res = icropt.optimal_icr(
            shapes.rectangle(width, height), deg, criterion=criterion, certify=False
        )
        want = rectangle_values(width, height, deg)[criterion]
        assert _rel(res.value, want) <= VALUE_RTOL
        assert_regions_force_closure(res, n=9)


def _triangle_variants():
    tri = shapes.triangle()
    (a, b, c) = [np.array(p) for p in list(tri.exterior.coords)[:3]]
    repeated = Polygon([a, a, b, b, b, c, a])
    collinear = Polygon(
        [a, 0.75 * a + 0.25 * b, 0.5 * (a + b), b, 0.5 * (b + c), c, 0.7 * c + 0.3 * a]
    )
    scaled = affinity.scale(tri, 137.5, 137.5, origin=(0, 0))
    small = affinity.translate(affinity.scale(tri, 1e-3, 1e-3), 5.0, -2.0)
    return {"plain": tri, "repeated": repeated, "collinear": collinear, "scaled": scaled,
            "small": small}  # fmt: skip


class TestTriangle:
    @pytest.mark.parametrize("variant", list(_triangle_variants()))
    @pytest.mark.parametrize("deg", [20.0, 30.0])
    @pytest.mark.parametrize("criterion", CRITERIA)
    @pytest.mark.parametrize("mode", MODES)
    def test_no_grasp(self, variant, deg, criterion, mode):
        g = _triangle_variants()[variant]
        res = icropt.optimal_icr(g, deg, criterion=criterion, mode=mode)
        assert res.value == 0.0
        assert res.regions is None
        assert res.certificate is None
        assert res.rectangle is None
        assert res.kind is None
        assert not res.found
        assert res.to_dict()["regions"] is None

    @pytest.mark.parametrize("variant", list(_triangle_variants()))
    def test_graspable_just_above_30(self, variant):
        # normals 120 degrees apart: force closure appears for alpha > 30
        g = _triangle_variants()[variant]
        res = icropt.optimal_icr(g, 31.0)
        assert res.value > 0
        assert_result_consistent(res)


# ---------------------------------------------------------------- exactness


def _small_ids():
    return [f"{k}-{icropt.grasp_object(g).n_vertices}v" for k, g in enumerate(small_objects())]


@pytest.mark.parametrize("index", range(len(small_objects())), ids=_small_ids())
def test_equals_exhaustive_reference(index):
    """optimal_icr equals the closed form over every feasible range, per ring pair."""
    g = small_objects()[index]
    obj = icropt.grasp_object(g)
    pairs = list(obj.ring_pairs())
    pairs += [(b, a) for a, b in obj.ring_pairs() if a != b]
    checked = 0
    for pair in pairs:
        for deg in (10.0, 25.0, 40.0):
            for mode in MODES:
                sp = config_space(obj, pair, deg, mode)
                for criterion in CRITERIA:
                    ref, _, _ = exhaustive_optimum(sp, criterion)
                    res = icropt.optimal_icr(
                        g, deg, criterion=criterion, mode=mode, rings=pair, certify=False
                    )
                    where = f"rings={pair} deg={deg} mode={mode} {criterion}"
                    if ref == 0.0:
                        assert res.value == 0.0 and res.regions is None, where
                        continue
                    assert _rel(res.value, ref) <= VALUE_RTOL, (where, res.value, ref)
                    assert tuple(r.ring for r in res.regions) == pair, where
                    assert_result_consistent(res, n=11)
                    checked += 1
    assert checked > 0


@pytest.mark.parametrize("index", range(len(small_objects())), ids=_small_ids())
@pytest.mark.parametrize("criterion", CRITERIA)
def test_all_ring_pairs_equals_best_pair(index, criterion):
    """Without rings=, the value is the best over every ring pair (and certified)."""
    g = small_objects()[index]
    res = icropt.optimal_icr(g, 20.0, criterion=criterion)
    ref = reference_value(g, 20.0, criterion)
    assert _rel(res.value, ref) <= VALUE_RTOL
    assert_result_consistent(res)
    assert res.certificate is not None and res.certificate.max_gap <= CERT_RTOL


def _tiny_objects():
    return [g for g in small_objects() if icropt.grasp_object(g).n_vertices <= 8] + [BENT_RECTANGLE]


@pytest.mark.parametrize("index", range(len(_tiny_objects())))
@pytest.mark.parametrize("criterion", CRITERIA)
def test_equals_exhaustive_convex_program(index, criterion):
    """Agreement with the convex program over every range (shares no optimiser code).

    The convex reference is a numerical solver: it agrees to CERT_RTOL, not
    to VALUE_RTOL (measured gaps up to 8e-9).
    """
    g = _tiny_objects()[index]
    obj = icropt.grasp_object(g)
    for deg in (15.0, 30.0):
        best = 0.0
        for pair in obj.ring_pairs():
            best = max(best, exhaustive_convex_optimum(config_space(obj, pair, deg), criterion)[0])
        res = icropt.optimal_icr(g, deg, criterion=criterion, certify=False)
        assert _rel(res.value, best) <= CERT_RTOL, (deg, res.value, best)


# ---------------------------------------------------------------- across vertices

# (shape, criterion, half-angle, measured optimum / best single edge pair)
ACROSS_VERTICES = [
    ("bent", "area", 20.0, 3.03),
    ("bent", "square", 20.0, 1.74),
    ("bent", "area", 10.0, 3.77),
    ("ellipse16", "area", 20.0, 3.40),
    ("ellipse16", "square", 20.0, 1.84),
    ("ellipse16", "square", 30.0, 1.75),
    ("ellipse64", "area", 20.0, 24.87),
    ("ellipse64", "square", 20.0, 4.99),
    ("letter_o12", "area", 30.0, 3.51),
]


def _across_shape(name):
    return {
        "bent": BENT_RECTANGLE,
        "ellipse16": shapes.ellipse(16),
        "ellipse64": shapes.ellipse(64),
        "letter_o12": shapes.letter_o(12),
    }[name]


@pytest.mark.parametrize(("name", "criterion", "deg", "ratio"), ACROSS_VERTICES)
def test_regions_across_vertices_beat_single_edge_pairs(name, criterion, deg, ratio):
    g = _across_shape(name)
    res = icropt.optimal_icr(g, deg, criterion=criterion)
    assert_result_consistent(res)
    single = best_single_cell_value(g, deg, criterion)
    assert single > 0
    # the measured gain, less 2 % (it is far above any rounding)
    assert res.value >= 0.98 * ratio * single, (res.value, single, res.value / single)
    assert all(len(r.edges) >= 2 for r in res.regions)
    assert all(len(r.points) >= 3 for r in res.regions)
    if icropt.grasp_object(g).n_vertices <= 16:
        assert _rel(res.value, reference_value(g, deg, criterion)) <= VALUE_RTOL


def test_bent_rectangle_single_pair_is_the_bent_band():
    """Hand check of the bent rectangle's single-pair value at 20 degrees.

    The four short half-edges are tilted by atan(0.06) ~ 3.4 degrees, so the
    best single pair is at most a half-edge long (~0.5), while the regions
    across the bend keep nearly the rectangle's 0.728 x 0.728 band.
    """
    single = best_single_cell_value(BENT_RECTANGLE, 20.0, "square")
    half_edge = float(np.hypot(0.03, 0.5))
    assert single <= half_edge * (1 + VALUE_RTOL)
    res = icropt.optimal_icr(BENT_RECTANGLE, 20.0, criterion="square")
    assert res.value > 0.85


# ---------------------------------------------------------------- raster lower bound

RASTER = {
    "rectangle": shapes.rectangle(),
    "star8": shapes.star(8, seed=3, r_min=0.3),
    "ellipse16": shapes.ellipse(16),
}


@pytest.mark.parametrize("name", list(RASTER))
def test_raster_lower_bound(name):
    """The exact value is at least the largest rectangle of a conservative raster of G.

    The raster uses nothing from icropt but the ring parametrisation and the
    wrench test; measured raster / exact ratios are 0.94-0.98 at n = 160.
    """
    g = RASTER[name]
    lb = raster_lower_bounds(g, 20.0, ring=0, n=160)
    for criterion in CRITERIA:
        res = icropt.optimal_icr(g, 20.0, criterion=criterion, rings=(0, 0), certify=False)
        assert res.value >= lb[criterion] * (1 - VALUE_RTOL), (criterion, res.value, lb)
        assert lb[criterion] >= 0.9 * res.value, "raster too coarse to mean anything"
        if name == "ellipse16":
            # independent evidence that crossing vertices pays
            assert lb[criterion] > 1.5 * best_single_cell_value(g, 20.0, criterion)


# ---------------------------------------------------------------- misc properties


@pytest.mark.parametrize("criterion", CRITERIA)
def test_value_monotone_in_friction(criterion):
    g = shapes.star(9, seed=8, r_min=0.3)
    values = [
        icropt.optimal_icr(g, d, criterion=criterion, certify=False).value
        for d in (5, 10, 15, 20, 25, 30, 40, 50)
    ]
    assert all(b >= a * (1 - VALUE_RTOL) for a, b in zip(values[:-1], values[1:], strict=True))


@pytest.mark.parametrize("criterion", CRITERIA)
def test_both_modes_is_best_of_squeeze_and_stretch(criterion):
    g = shapes.letter_a()
    v = {
        m: icropt.optimal_icr(g, 25.0, criterion=criterion, mode=m, certify=False).value
        for m in MODES
    }
    assert _rel(v["both"], max(v["squeeze"], v["stretch"])) <= VALUE_RTOL


def test_square_value_bounds_area_value():
    # min(a, b)^2 <= a * b for the area optimum's own regions, and the square
    # optimum's regions give an area no better than the area optimum
    for g in small_objects()[:6]:
        sq = icropt.optimal_icr(g, 20.0, criterion="square", certify=False)
        ar = icropt.optimal_icr(g, 20.0, criterion="area", certify=False)
        a, b = (r.length for r in sq.regions)
        assert a * b <= ar.value * (1 + VALUE_RTOL)
        assert implied_value(sq) ** 2 <= ar.value * (1 + VALUE_RTOL)


#: One-ring spaces with many maximal rectangles on both sides of the band's middle.
MIRRORED = {
    "star": shapes.star(60, 3),
    "ellipse": shapes.ellipse(40, 2.0, 1.0),
    "letter_o": objects_with_holes()["letter_o"],
}


@pytest.mark.parametrize("name", list(MIRRORED))
@pytest.mark.parametrize("criterion", CRITERIA)
def test_a_range_and_its_mirror_image_are_one_candidate(name, criterion):
    # on one ring's mirrored space, _mirror_nearer maps a range and its mirror
    # image to one range nearer the diagonal, holding the same best value
    from icropt.two_finger.closed_form import Thresholds, evaluate_ranges
    from icropt.two_finger.maximal_rectangles import interior_runs, maximal_rectangles
    from icropt.two_finger.optimum import _mirror_nearer, _unique_ranges

    sp = config_space(MIRRORED[name], (0, 0), 35.0)
    assert sp.cells.twin is not None
    n = sp.cells.ring1.n
    M = np.concatenate(
        [
            np.column_stack([v1 - 1, v2, w1 - 1, w2])
            for v1, v2, w1, w2 in maximal_rectangles(interior_runs(sp))
        ]
    )
    M = M[M[:, 0] < n]  # the optimiser starts in the first period only
    a, b, c, d = M.T
    far = (c + d) - (a + b) > n
    assert far.any() and (~far).any()
    near = _mirror_nearer(sp, M)
    np.testing.assert_array_equal(near[~far], M[~far])
    na, nb, nc, nd = near.T
    assert np.all((nc + nd) - (na + nb) <= n)
    assert np.all((na >= 0) & (na < n) & (nb < sp.ncols) & (nd < sp.nrows) & (na < nb) & (nc < nd))
    # the image of a range nearer than the middle maps back onto that range
    back = np.where(nc >= n, n, 0)
    image = np.column_stack([nc - back, nd - back, na + n - back, nb + n - back])
    inner = (nc + nd) - (na + nb) < n
    assert inner.any()
    np.testing.assert_array_equal(_mirror_nearer(sp, image[inner]), near[inner])
    thr = Thresholds(sp)
    v_far, _ = evaluate_ranges(sp, thr, *M[far].T, criterion)
    v_near, _ = evaluate_ranges(sp, thr, *near[far].T, criterion)
    assert np.any(v_far > 0)
    np.testing.assert_allclose(
        v_near, v_far, rtol=VALUE_RTOL, atol=VALUE_RTOL * sp.cells.ring1.arc[-1] ** 2
    )
    # both halves collapse: fewer unique candidates than maximal rectangles
    assert _unique_ranges(sp, near).shape[0] < _unique_ranges(sp, M).shape[0]


#: One-ring objects mapped onto themselves by a rotation (period < n).
SYMMETRIC = {
    "hexagon": shapes.regular_polygon(6),
    "15-gon": shapes.regular_polygon(15),
    "rectangle": shapes.rectangle(3.0, 1.0),
    "ellipse": shapes.ellipse(12, 2.0, 1.0),
    "rounded-square": shapes.regular_polygon(4).buffer(0.3, quad_segs=3),
}


@pytest.mark.parametrize("name", list(SYMMETRIC))
def test_symmetric_rings_equal_the_exhaustive_reference(name):
    # the optimiser starts only in the first rotation period; the brute force
    # reads every range of the laid space
    g = SYMMETRIC[name]
    sp0 = config_space(g, (0, 0), 20.0)
    assert sp0.period < sp0.cells.ring1.n
    for deg in (8.0, 20.0, 35.0):
        for mode in MODES:
            sp = config_space(g, (0, 0), deg, mode)
            for criterion in CRITERIA:
                ref, _, _ = exhaustive_optimum(sp, criterion)
                res = icropt.optimal_icr(g, deg, criterion=criterion, mode=mode, certify=False)
                where = f"deg={deg} mode={mode} {criterion}"
                if ref == 0.0:
                    assert res.value == 0.0, where
                    continue
                assert _rel(res.value, ref) <= VALUE_RTOL, (where, res.value, ref)
                assert_result_consistent(res, n=11)


@pytest.mark.parametrize(
    ("geometry", "deg"),
    [(shapes.regular_polygon(200), 20.0), (shapes.ellipse(120, 1.5, 1.0), 30.0)],
    ids=["200-gon", "ellipse-120"],
)
@pytest.mark.parametrize("criterion", CRITERIA)
def test_searching_one_rotation_period_loses_nothing(monkeypatch, geometry, deg, criterion):
    from icropt import cells as cells_module

    reduced = icropt.optimal_icr(geometry, deg, criterion=criterion, certify=False)
    monkeypatch.setattr(cells_module, "rotation_period", lambda ring, tol: ring.n)
    full = icropt.optimal_icr(geometry, deg, criterion=criterion, certify=False)
    # the translates' pieces agree to rounding only: the values to rounding too
    assert _rel(reduced.value, full.value) <= VALUE_RTOL
    assert reduced.stats["n_candidate_ranges"] < full.stats["n_candidate_ranges"]
    assert_result_consistent(reduced, n=11)


def _regular_star(points: int = 6, inner: float = 0.55) -> Polygon:
    """A star with ``points`` equal tips: six-fold symmetric, concave between the tips."""
    k = np.arange(2 * points)
    r = np.where(k % 2 == 0, 1.0, inner)
    a = np.pi * k / points
    return Polygon(np.column_stack([r * np.cos(a), r * np.sin(a)]))


@pytest.mark.parametrize(
    "options",
    [
        {"max_width": 1.2},
        {"finger_radius": 0.3},
        {"mode": "squeeze", "criterion": "square"},
    ],
    ids=["width-limit", "fingertip", "squeeze-square"],
)
def test_searching_one_rotation_period_with_gripper_options(monkeypatch, options):
    # the fingertip splits the edges where its reach ends: still six-fold symmetric
    from icropt import cells as cells_module

    g = _regular_star()
    real = cells_module.rotation_period
    periods = []

    def spy(ring, tol):
        periods.append((real(ring, tol), ring.n))
        return periods[-1][0]

    monkeypatch.setattr(cells_module, "rotation_period", spy)
    reduced = icropt.optimal_icr(g, 25.0, certify=False, **options)
    reduced_sites = icropt.top_icrs(g, 3, 25.0, certify=False, **options)
    assert periods and all(p < n for p, n in periods[:1])
    monkeypatch.setattr(cells_module, "rotation_period", lambda ring, tol: ring.n)
    full = icropt.optimal_icr(g, 25.0, certify=False, **options)
    full_sites = icropt.top_icrs(g, 3, 25.0, certify=False, **options)
    assert reduced.value > 0
    assert _rel(reduced.value, full.value) <= VALUE_RTOL
    assert len(reduced_sites) == len(full_sites) > 1
    for a, b in zip(reduced_sites, full_sites, strict=True):
        assert _rel(a.value, b.value) <= VALUE_RTOL
    assert_result_consistent(reduced, n=11)
