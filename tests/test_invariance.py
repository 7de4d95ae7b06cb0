"""The optimal value is a property of the shape, not of its coordinates.

Rigid motions (rotation, translation far from the origin, mirroring), the
ring's direction and starting vertex, the order of the parts and collinear
vertices on the edges leave it unchanged; scaling by k multiplies it by k
(square) or k^2 (area). All to INVARIANCE_RTOL.

Far translations are made exact (the object is snapped to a dyadic grid, the
offset is a multiple of that grid), so that they test icropt and not the
rounding of the input coordinates. What the rounding alone does is measured
separately in :func:`test_far_translation_of_rounded_input`.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import MultiPolygon, Polygon
from support import (
    INVARIANCE_RTOL,
    far_rtol,
    largest_coordinate,
    random_polygon_with_holes,
    snap_to_grid,
    star_with_holes,
)

import icropt
from icropt import shapes

SETTINGS = settings(max_examples=50, deadline=None, derandomize=True, database=None)

#: Input rounding, not icropt: translating unsnapped coordinates by 1e6
#: rounds every vertex by up to ulp(1e6) / 2 = 5.8e-11, which moves the exact
#: optimum of these objects by up to 4.1e-9 relative (measured over 80 seeded
#: objects). Used only by test_far_translation_of_rounded_input; looser than
#: INVARIANCE_RTOL on purpose (reported).
ROUNDED_INPUT_RTOL = 1e-8


def _rel(a: float, b: float) -> float:
    return abs(a - b) / max(abs(b), 1e-300)


def value(geometry, deg: float, criterion: str) -> float:
    return solved(geometry, deg, criterion).value


def solved(geometry, deg: float, criterion: str) -> icropt.ICR:
    return icropt.optimal_icr(geometry, deg, criterion=criterion, certify=False)


def assert_same(a: float, b: float, rtol: float = INVARIANCE_RTOL) -> None:
    if b == 0.0:
        assert a == 0.0
    else:
        assert _rel(a, b) <= rtol, (a, b, _rel(a, b))


# ---------------------------------------------------------------- objects


@st.composite
def objects(draw):
    kind = draw(st.sampled_from(["star", "holes", "letter_a", "letter_o", "two_parts", "random"]))
    seed = draw(st.integers(0, 10_000))
    if kind == "star":
        n = draw(st.integers(4, 40))
        r_min = draw(st.sampled_from([0.2, 0.4, 0.7]))
        return shapes.star(n, seed=seed, r_min=r_min)
    if kind == "holes":
        n = draw(st.integers(6, 30))
        holes = draw(st.lists(st.integers(3, 8), min_size=1, max_size=3))
        return star_with_holes(seed, n, holes)
    if kind == "random":
        return random_polygon_with_holes(seed, n_outer=draw(st.integers(6, 20)), n_holes=2)
    if kind == "letter_a":
        return shapes.letter_a()
    if kind == "letter_o":
        return shapes.letter_o(draw(st.integers(8, 40)))
    return shapes.two_parts()


criteria = st.sampled_from(["area", "square"])
half_angles = st.sampled_from([8.0, 15.0, 20.0, 27.5, 35.0, 44.0])


def _polygons(geom):
    return list(geom.geoms) if isinstance(geom, MultiPolygon) else [geom]


def map_rings(geom, f):
    """Apply ``f(coords, k)`` to every ring's open coordinate array (k: ring number)."""
    out, k = [], 0
    for poly in _polygons(geom):
        rings = []
        for lr in [poly.exterior, *poly.interiors]:
            rings.append(f(np.asarray(lr.coords)[:-1, :2], k))
            k += 1
        out.append(Polygon(rings[0], rings[1:]))
    return MultiPolygon(out) if isinstance(geom, MultiPolygon) else out[0]


# ---------------------------------------------------------------- rigid motions


@SETTINGS
@given(
    g=objects(),
    angle=st.floats(0.0, 360.0),
    ox=st.floats(-3.0, 3.0),
    oy=st.floats(-3.0, 3.0),
    deg=half_angles,
    criterion=criteria,
)
def test_rotation(g, angle, ox, oy, deg, criterion):
    rotated = affinity.rotate(g, angle, origin=(ox, oy))
    assert_same(value(rotated, deg, criterion), value(g, deg, criterion))


@SETTINGS
@given(
    g=objects(),
    kx=st.integers(-(2**40), 2**40),
    ky=st.integers(-(2**40), 2**40),
    deg=half_angles,
    criterion=criteria,
)
@example(g=shapes.letter_a(), kx=2**20 * 10**6, ky=2**20 * 10**6, deg=20.0, criterion="area")
@example(g=shapes.letter_o(24), kx=-(2**20) * 10**6, ky=0, deg=20.0, criterion="square")
def test_translation_far_from_origin(g, kx, ky, deg, criterion):
    """Exact translations by up to about 1e6 (multiples of 2**-20 of a 2**-30 grid)."""
    g = snap_to_grid(g)
    tx, ty = kx * 2.0**-20, ky * 2.0**-20
    moved = affinity.translate(g, tx, ty)
    back = affinity.translate(moved, -tx, -ty)
    assert np.array_equal(
        np.asarray(
            back.exterior.coords if isinstance(back, Polygon) else back.geoms[0].exterior.coords
        ),
        np.asarray(g.exterior.coords if isinstance(g, Polygon) else g.geoms[0].exterior.coords),
    ), "the translation was not exact"
    here = solved(g, deg, criterion)
    rtol = far_rtol(here, largest_coordinate(moved))
    assert_same(value(moved, deg, criterion), here.value, rtol=rtol)


@SETTINGS
@given(
    g=objects(), axis=st.sampled_from(["x", "y", "diagonal"]), deg=half_angles, criterion=criteria
)
def test_mirror(g, axis, deg, criterion):
    if axis == "x":
        mirrored = affinity.scale(g, -1.0, 1.0, origin=(0, 0))
    elif axis == "y":
        mirrored = affinity.scale(g, 1.0, -1.0, origin=(0, 0))
    else:  # swap x and y: exact as well
        mirrored = map_rings(g, lambda c, k: c[:, ::-1])
    assert_same(value(mirrored, deg, criterion), value(g, deg, criterion))


# ---------------------------------------------------------------- ring description


@SETTINGS
@given(g=objects(), deg=half_angles, criterion=criteria)
def test_reversed_vertex_order(g, deg, criterion):
    reversed_ = map_rings(g, lambda c, k: c[::-1])
    assert_same(value(reversed_, deg, criterion), value(g, deg, criterion))


@SETTINGS
@given(g=objects(), shift=st.integers(1, 1000), deg=half_angles, criterion=criteria)
def test_other_start_vertex(g, shift, deg, criterion):
    rolled = map_rings(g, lambda c, k: np.roll(c, -(shift * (k + 1)) % len(c), axis=0))
    assert_same(value(rolled, deg, criterion), value(g, deg, criterion))


@SETTINGS
@given(deg=half_angles, criterion=criteria, seed=st.integers(0, 1000))
def test_part_order(deg, criterion, seed):
    a = star_with_holes(seed, 9, [4])
    b = affinity.translate(shapes.star(7, seed=seed + 1, r_min=0.4), 3.0, 0.5)
    c = affinity.translate(shapes.rectangle(0.7, 1.3), -2.5, -0.4)
    ref = value(MultiPolygon([a, b, c]), deg, criterion)
    assert_same(value(MultiPolygon([c, a, b]), deg, criterion), ref)
    assert_same(value(MultiPolygon([b, c, a]), deg, criterion), ref)


@SETTINGS
@given(
    g=objects(),
    every=st.integers(1, 4),
    t=st.sampled_from([0.5, 0.25, 0.375]),
    deg=half_angles,
    criterion=criteria,
)
def test_collinear_vertices(g, every, t, deg, criterion):
    """Splitting edges at dyadic fractions adds (nearly exactly) collinear vertices."""

    def split(c, k):
        out = []
        for i in range(len(c)):
            out.append(c[i])
            if i % every == 0:
                out.append(c[i] + t * (c[(i + 1) % len(c)] - c[i]))
        return np.array(out)

    assert_same(value(map_rings(g, split), deg, criterion), value(g, deg, criterion))


# ---------------------------------------------------------------- scaling


@SETTINGS
@given(g=objects(), log_k=st.floats(-6.0, 7.0), deg=half_angles, criterion=criteria)
@example(g=shapes.letter_a(), log_k=-6.0, deg=20.0, criterion="area")
@example(g=shapes.letter_a(), log_k=7.0, deg=20.0, criterion="area")
@example(g=shapes.letter_o(16), log_k=-6.0, deg=30.0, criterion="square")
@example(g=shapes.letter_o(16), log_k=7.0, deg=30.0, criterion="square")
@example(g=star_with_holes(3, 20, [5, 6]), log_k=7.0, deg=15.0, criterion="area")
def test_scaling(g, log_k, deg, criterion):
    k = 10.0**log_k
    scaled = affinity.scale(g, k, k, origin=(0, 0))
    power = 2 if criterion == "area" else 1
    assert_same(value(scaled, deg, criterion) / k**power, value(g, deg, criterion))


@SETTINGS
@given(
    g=objects(),
    angle=st.floats(0.0, 360.0),
    log_k=st.floats(-6.0, 7.0),
    far=st.floats(-1e6, 1e6),
    mirror=st.booleans(),
    shift=st.integers(0, 50),
    deg=half_angles,
    criterion=criteria,
)
def test_combined(g, angle, log_k, far, mirror, shift, deg, criterion):
    """Rotation, mirror, new start vertex and scaling, then a far translation.

    The translation rounds the coordinates; it is compared with the object
    translated back (exactly), the rest with the original.
    """
    k = 10.0**log_k
    h = affinity.rotate(g, angle, origin=(0, 0))
    if mirror:
        h = affinity.scale(h, -1.0, 1.0, origin=(0, 0))
    h = map_rings(h, lambda c, i: np.roll(c, -shift % len(c), axis=0))
    h = affinity.scale(h, k, k, origin=(0, 0))
    power = 2 if criterion == "area" else 1
    assert_same(value(h, deg, criterion) / k**power, value(g, deg, criterion))
    moved = affinity.translate(h, far * k, -far * k)
    back = affinity.translate(moved, -far * k, far * k)
    here = solved(back, deg, criterion)
    rtol = far_rtol(here, largest_coordinate(moved))
    assert_same(value(moved, deg, criterion), here.value, rtol=rtol)


# ---------------------------------------------------------------- input rounding


def _rounding_objects():
    objs = [shapes.star(int(n), seed=s, r_min=0.3) for s, n in enumerate([7, 15, 31, 59])]
    objs += [random_polygon_with_holes(s, 12, 2) for s in range(4)]
    objs += [shapes.letter_a(), shapes.letter_o(), shapes.ellipse(64), shapes.two_parts()]
    return objs


@pytest.mark.parametrize("index", range(len(_rounding_objects())))
@pytest.mark.parametrize("criterion", ["area", "square"])
def test_far_translation_of_rounded_input(index, criterion):
    """Translate unsnapped coordinates by +1e6.

    The translated object equals the original rounded to ulp(1e6), exactly
    (the round trip is exact by Sterbenz's lemma), so its value must match
    the round-tripped object's to INVARIANCE_RTOL; against the unrounded
    original only to ROUNDED_INPUT_RTOL.
    """
    g = _rounding_objects()[index]
    far = affinity.translate(g, 1e6, 1e6)
    back = affinity.translate(far, -1e6, -1e6)
    here = solved(back, 20.0, criterion)
    v_far, v = (value(x, 20.0, criterion) for x in (far, g))
    reach = largest_coordinate(far)
    assert_same(v_far, here.value, rtol=far_rtol(here, reach))
    assert_same(v_far, v, rtol=far_rtol(here, reach, ROUNDED_INPUT_RTOL))
