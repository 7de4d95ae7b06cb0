"""Answers that stay right far from the origin and on tiny edges.

Regression tests for outlines translated by up to 1e9 (ring orientation and
every predicate used to be computed on raw coordinates) and for edges down to
1e-9 of the object's size (region ends, insets and certificates used to work
in arc lengths, whose rounding is far larger than such an edge), and a test
of exactly the guarantee ``docs/certificates.md`` states: every contact pair
of the returned regions, end points included, is strictly force closure.
"""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import Polygon
from support import (
    CERT_RTOL,
    VALUE_RTOL,
    RECT_2x1,
    assert_regions_force_closure,
    far_rtol,
    largest_coordinate,
    random_polygon_with_holes,
    reference_value,
    snap_to_grid,
)
from support_gripper import ring_parametrisation

import icropt
from icropt import shapes
from icropt.errors import GeometryError
from icropt.force_closure import NONE, geometric_force_closure

SETTINGS = settings(max_examples=40, deadline=None, derandomize=True, database=None)

#: Grid of the snapped objects translated by integers up to 1e9: 1e9 < 2**30,
#: so 2**30 + k 2**-21 needs 51 bits and every translation is exact.
QUANTUM = 2.0**-21
#: What input rounding alone does at 1e9: each vertex moves by up to
#: ulp(1e9) / 2 = 6e-8; on objects of size about 2 with features of at least
#: about 0.05 that changes the optimum by up to about 2e-6 relative.
ROUNDED_1E9_RTOL = 5e-6


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


def chamfered_pentagon(c: float) -> Polygon:
    """A regular pentagon (circumradius 1) with vertex 0 cut by a chamfer of about 1.18 c."""
    t = 2 * np.pi * np.arange(5) / 5
    v = np.column_stack([np.cos(t), np.sin(t)])
    a = v[0] + c * (v[1] - v[0]) / np.linalg.norm(v[1] - v[0])
    b = v[0] + c * (v[4] - v[0]) / np.linalg.norm(v[4] - v[0])
    return Polygon([a, *v[1:], b])


def end_pairs_force_closure(res: icropt.ICR) -> np.ndarray:
    """The geometric test on the four pairs of region ends, with the end normals."""
    p = [r.points[[0, -1]] for r in res.regions]
    n = [r.normals for r in res.regions]
    i, j = np.meshgrid([0, 1], [0, 1], indexing="ij")
    i, j = i.ravel(), j.ravel()
    alpha = np.deg2rad(res.half_angle_deg)
    return geometric_force_closure(p[0][i], n[0][i], p[1][j], n[1][j], alpha)


# ---------------------------------------------------------------- far from the origin


@pytest.mark.parametrize(
    ("geometry", "offset", "kwargs", "want"),
    [
        # a triangle with a hole: orientation flipped, 3.31 instead of 2.12
        (
            Polygon([(0, 0), (4, 0), (2, 3.5)], [[(1.6, 0.8), (2.4, 0.8), (2.0, 1.6)]]),
            (-8.2e8, 6.8e8),
            {"half_angle_deg": 20.0},
            None,
        ),
        # no squeeze grasp found, grasp labelled "stretch"
        (shapes.rectangle(), (-1.74e8, 2.68e8), {"half_angle_deg": 20.0, "mode": "squeeze"}, None),
        (shapes.rectangle(), (-1.74e8, 2.68e8), {"half_angle_deg": 20.0}, None),
        # 0.0017 instead of 0.113
        (shapes.star(62, seed=1), (2e8, 2e8), {"half_angle_deg": 20.0, "mode": "squeeze"}, None),
    ],
    ids=["triangle-with-hole", "rectangle-squeeze", "rectangle", "star62-squeeze"],
)
def test_far_translations_found_wrong(geometry, offset, kwargs, want):
    g = snap_to_grid(geometry, QUANTUM)
    here = icropt.optimal_icr(g, **kwargs)
    moved_geometry = affinity.translate(g, *offset)
    moved = icropt.optimal_icr(moved_geometry, **kwargs)
    assert moved.found and here.found
    assert _rel(moved.value, here.value) <= far_rtol(here, largest_coordinate(moved_geometry))
    assert moved.kind == here.kind
    if kwargs.get("mode") == "squeeze":
        assert moved.kind == "squeeze"
    assert moved.certificate.max_gap <= CERT_RTOL
    assert_regions_force_closure(moved, 20)
    # the regions are reported in the input's coordinates
    for r in moved.regions:
        assert np.all(np.abs(r.points - np.asarray(offset)) < 10)


def family_object(family: str, seed: int, n: int, size: float, quantum: float):
    """A star, a polygon with holes or two parts, ``size`` times the shapes' own,
    snapped to a grid of ``quantum``."""
    if family == "star":
        g = shapes.star(n, seed=seed, r_min=0.3)
    elif family == "holes":
        g = random_polygon_with_holes(seed, n_outer=n + 6, n_holes=1 + seed % 3)
    else:
        g = affinity.rotate(shapes.two_parts(), seed % 360, origin=(0, 0))
    return snap_to_grid(affinity.scale(g, size, size, origin=(0, 0)), quantum)


def assert_same_when_moved(g, kx: int, ky: int, **kw) -> None:
    """The object moved by ``(kx, ky)`` (exactly) has the value it has here, to 1e-9."""
    moved = affinity.translate(g, float(kx), float(ky))
    np.testing.assert_array_equal(
        shapely.get_coordinates(moved), shapely.get_coordinates(g) + [kx, ky]
    )  # the translation is exact
    a = icropt.optimal_icr(g, certify=False, **kw)
    b = icropt.optimal_icr(moved, certify=False, **kw)
    assert a.found == b.found
    if a.found:
        assert _rel(b.value, a.value) <= far_rtol(a, largest_coordinate(moved)), (a.value, b.value)
        assert a.kind == b.kind


@SETTINGS
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(5, 30),
    kx=st.integers(-(10**9), 10**9),
    ky=st.integers(-(10**9), 10**9),
    deg=st.sampled_from([10.0, 20.0, 35.0]),
    criterion=st.sampled_from(["area", "square"]),
    mode=st.sampled_from(["both", "squeeze"]),
    family=st.sampled_from(["star", "holes", "parts"]),
)
def test_exact_translations_up_to_1e9(seed, n, kx, ky, deg, criterion, mode, family):
    """Stars, polygons with holes and two-part objects, moved by up to 1e9 exactly."""
    g = family_object(family, seed, n, 1.0, QUANTUM)
    assert_same_when_moved(g, kx, ky, half_angle_deg=deg, criterion=criterion, mode=mode)


#: Grid of the objects translated by integers up to 1e15 < 2**50: every
#: coordinate below 2**50 is a multiple of 2**-3, so such a translation is exact.
QUANTUM_1E15 = 2.0**-3


@pytest.mark.parametrize("offset", [1e8, 1e9, 1.2e12, 1e13, 1e14, 1e15, -1e15, 2.2e15])
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_far_rectangle_has_its_value_at_the_origin(offset, criterion):
    """The exact 2 x 1 rectangle far away: the value it has at the origin, to the
    last bit, certified, the certificate's optimum the same; the regions in the
    input's coordinates. (It used to lose 0.57 % at 1.2e12, 33 % at 1e14 and 44 %
    at 1e15 to an inset floor taken on the absolute coordinates.)"""
    here = icropt.optimal_icr(RECT_2x1, 20.0, criterion=criterion)
    g = affinity.translate(icropt.load_geometry(RECT_2x1), offset, offset)
    res = icropt.optimal_icr(g, 20.0, criterion=criterion)
    assert res.value == here.value
    assert res.certificate.values == here.certificate.values
    assert res.certificate.max_gap <= CERT_RTOL
    assert res.value <= res.certificate.values["combinatorial"] <= res.value * (1 + 1e-9)
    for r, h in zip(res.regions, here.regions, strict=True):
        assert (r.start, r.length, r.edges) == (h.start, h.length, h.edges)
        assert np.all(np.abs(r.points - offset - h.points) <= np.spacing(abs(offset)))


@pytest.mark.parametrize("offset", [2.3e15, 1e16, -4e15, 1.5e16])
def test_objects_too_far_for_float64_are_refused(offset):
    """Beyond what float64 coordinates can hold (fewer than MIN_RESOLUTION steps
    across the object) a clear refusal naming the problem, not "fewer than three
    distinct vertices" or a value."""
    g = affinity.translate(icropt.load_geometry(RECT_2x1), offset, offset)
    with pytest.raises(GeometryError, match=r"float64 coordinates are .* apart.*nearer the origin"):
        icropt.optimal_icr(g, 20.0)


@settings(max_examples=30, deadline=None, derandomize=True, database=None)
@given(
    seed=st.integers(0, 10_000),
    n=st.integers(5, 24),
    kx=st.integers(-(10**15), 10**15),
    ky=st.integers(-(10**15), 10**15),
    deg=st.sampled_from([10.0, 20.0, 35.0]),
    criterion=st.sampled_from(["area", "square"]),
    family=st.sampled_from(["star", "holes", "parts"]),
)
def test_exact_translations_up_to_1e15(seed, n, kx, ky, deg, criterion, family):
    """Objects about 130 across on a grid of 1/8, moved by integers up to 1e15
    (exactly): the value they have at the origin, to 1e-9 (it used to lose up to
    44 % there to an inset floor taken on the absolute coordinates)."""
    g = family_object(family, seed, n, 64.0, QUANTUM_1E15)
    assert_same_when_moved(g, kx, ky, half_angle_deg=deg, criterion=criterion)


@pytest.mark.parametrize("seed", range(6))
def test_rounded_translation_by_1e9(seed):
    """Unsnapped coordinates: the input's own rounding at 1e9 is all that changes."""
    g = shapes.star(24, seed=seed, r_min=0.4)
    moved = affinity.translate(g, 1e9, -1e9)
    a = icropt.optimal_icr(g, 20.0, certify=False)
    b = icropt.optimal_icr(moved, 20.0)
    assert _rel(b.value, a.value) <= far_rtol(a, largest_coordinate(moved), ROUNDED_1E9_RTOL)
    assert b.certificate.max_gap <= CERT_RTOL
    assert_regions_force_closure(b, 20)


# ---------------------------------------------------------------- tiny edges


@pytest.mark.parametrize("c", [1e-5, 1e-6, 1.6e-7, 1e-8, 1e-9])
@pytest.mark.parametrize("criterion", ["square", "area"])
def test_chamfer_far_shorter_than_the_object(c, criterion):
    """The regions stay on the chamfer, are no longer than it, and certify to 1e-6."""
    g = chamfered_pentagon(c)
    coords = np.asarray(g.exterior.coords)[:-1]
    chamfer = float(np.hypot(*(coords[0] - coords[-1])))  # input edge 5
    res = icropt.optimal_icr(g, 5.0, criterion=criterion)
    assert res.certificate.max_gap <= CERT_RTOL, res.certificate.gaps
    on_chamfer = [r for r in res.regions if 5 in r.edges]
    assert len(on_chamfer) == 1
    (r,) = on_chamfer
    assert r.edges == (5,)
    assert r.length <= chamfer
    # the optimum is the chamfer itself, up to the inset at each end: a relative
    # 1e-10, and at least four ulps of the arc lengths (about 7e-15 here)
    ring_length = res.rings[r.ring]["length"]
    inset = max(1e-10 * chamfer, 4 * np.spacing(2 * ring_length))
    assert r.length >= chamfer - 2 * inset * (1 + 1e-9)
    assert end_pairs_force_closure(res).all()
    assert_regions_force_closure(res, 30)


@st.composite
def chamfered_stars(draw):
    n = draw(st.integers(5, 12))
    seed = draw(st.integers(0, 5000))
    g = shapes.star(n, seed=seed, r_min=0.5)
    c = np.asarray(g.exterior.coords)[:-1]
    k = draw(st.integers(0, n - 1))
    rel = 10.0 ** -draw(st.integers(3, 9))
    p, q, r = c[k - 1], c[k], c[(k + 1) % n]
    a = q + rel * (p - q) / np.linalg.norm(p - q)
    b = q + rel * (r - q) / np.linalg.norm(r - q)
    return Polygon(np.vstack([c[:k], [a, b], c[k + 1 :]]))


@SETTINGS
@given(
    g=chamfered_stars(),
    deg=st.sampled_from([5.0, 20.0, 40.0]),
    criterion=st.sampled_from(["area", "square"]),
)
def test_tiny_edges_exact_and_certified(g, deg, criterion):
    res = icropt.optimal_icr(g, deg, criterion=criterion)
    ref = reference_value(g, deg, criterion)
    if not res.found:
        assert ref == 0.0
        return
    # never above the exact optimum; below it only by the insets
    assert res.value <= ref * (1 + VALUE_RTOL)
    lengths = [r.length for r in res.regions]
    slack = sum(8 * np.spacing(2 * ring["length"]) for ring in res.rings)
    lost = (slack * max(lengths)) if criterion == "area" else slack
    assert res.value >= ref * (1 - 1e-9) - lost
    assert res.certificate.max_gap <= CERT_RTOL
    assert end_pairs_force_closure(res).all()
    assert_regions_force_closure(res, 15)


# ---------------------------------------------------------------- the guarantee


def exact_path(geometry, region, origin: np.ndarray) -> np.ndarray:
    """A region's path on the object moved by ``-origin`` (exactly: icropt's local
    coordinates), from its ring, start and length alone: its two ends and the
    input vertices between them (independent of icropt's own path code)."""
    v, arc = ring_parametrisation(geometry, region.ring)
    v = v - origin
    L = arc[-1]
    a, b = region.start, region.start + region.length
    ks = np.arange(int(np.floor(a / L)), int(np.floor(b / L)) + 1)
    inner = (arc[:-1][None, :] + L * ks[:, None]).ravel()
    s = np.concatenate([[a], np.sort(inner[(inner > a) & (inner < b)]), [b]])
    t = np.mod(s, L)
    k = np.clip(np.searchsorted(arc, t, side="right") - 1, 0, len(v) - 1)
    k = np.where((s == b) & (t == 0) & (b > 0), len(v) - 1, k)  # the end on the first vertex
    f = (np.where(k == len(v) - 1, np.where(t == 0, L, t), t) - arc[k]) / (arc[k + 1] - arc[k])
    return v[k] + f[:, None] * (v[(k + 1) % len(v)] - v[k])


@pytest.mark.parametrize(
    "geometry",
    [
        shapes.rectangle(),
        shapes.letter_a(),
        shapes.two_parts(),
        shapes.star(62, seed=1),
        shapes.ellipse(300, 1.3, 1.0),
        affinity.translate(shapes.star(40, seed=3), 1e6, 1e6),
        # the rounding of far coordinates used to undo the inset
        affinity.translate(shapes.rectangle(), -1.74e8, 2.68e8),
        affinity.translate(shapes.rectangle(), 3e6, 2.1e6),
        affinity.translate(shapes.two_parts(), 1e8, 7e7),
    ],
    ids=[
        "rectangle",
        "letter-a",
        "two-parts",
        "star62",
        "ellipse300",
        "star40-at-1e6",
        "rectangle-at-3e8",
        "rectangle-at-3e6",
        "two-parts-at-1e8",
    ],  # fmt: skip
)
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_strictly_force_closure(geometry, criterion):
    """``docs/certificates.md``: every pair of contacts of the two regions,
    end points included, is strictly force closure (geometric test, no tolerance).

    Near the origin on the returned points themselves; far from it on the
    regions' exact points in icropt's local coordinates (the object moved by
    its origin, exactly), and the returned points are those rounded to the
    input's coordinates. (The inset used to grow with the offset to cover that
    rounding too, at a cost of up to 44 % of the value at 1e15.)"""
    res = icropt.optimal_icr(geometry, 20.0, criterion=criterion)
    origin = icropt.grasp_object(geometry).origin
    if not np.any(origin):
        assert (end_pairs_force_closure(res) != NONE).all()
        paths = [r.points for r in res.regions]
    else:
        paths = [exact_path(geometry, r, origin) for r in res.regions]
        for r, path in zip(res.regions, paths, strict=True):
            assert r.points.shape == path.shape
            ulp = np.spacing(largest_coordinate(geometry))
            assert np.all(np.abs(r.points - (path + origin)) <= ulp), r.points - (path + origin)
    # along the paths (not only at vertices): 40 points per region, ends included
    pts, nrm = [], []
    for path in paths:
        t = np.linspace(0, 1, 40)
        seg = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(path, axis=0).T))])
        s = t * seg[-1]
        k = np.clip(np.searchsorted(seg, s, side="right") - 1, 0, len(seg) - 2)
        f = (s - seg[k]) / (seg[k + 1] - seg[k])
        p = path[k] + f[:, None] * (path[k + 1] - path[k])
        p[[0, -1]] = path[[0, -1]]
        d = path[k + 1] - path[k]
        d /= np.hypot(d[:, 0], d[:, 1])[:, None]
        pts.append(p)
        nrm.append(np.column_stack([-d[:, 1], d[:, 0]]))
    i, j = np.meshgrid(np.arange(40), np.arange(40), indexing="ij")
    ok = geometric_force_closure(
        pts[0][i.ravel()], nrm[0][i.ravel()], pts[1][j.ravel()], nrm[1][j.ravel()],
        np.deg2rad(20.0),
    )  # fmt: skip
    assert (ok != NONE).all(), f"{(ok == NONE).sum()} pairs are not force closure"
