"""Shared test shapes, tolerances and independent checks (defined once, used everywhere)."""

from __future__ import annotations

import numpy as np
from shapely import affinity
from shapely.geometry import MultiPolygon, Polygon

import icropt
from icropt import shapes
from icropt.force_closure import wrench_force_closure

# ---------------------------------------------------------------- tolerances
#: Exact optimum versus reference (closed form or convex program).
VALUE_RTOL = 1e-9
#: Combinatorial optimum versus its convex certificate.
CERT_RTOL = 1e-6
#: Values of transformed copies of one object.
INVARIANCE_RTOL = 1e-9
#: Samples closer than this (times object scale) to G's boundary are not judged.
BOUNDARY_RTOL = 1e-9

# ---------------------------------------------------------------- shapes
RECT_2x1 = "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"
RECT_AREA_20 = 0.529899  # DESIGN.md, to 6 digits
RECT_SQUARE_20 = 0.727940


def random_polygon_with_holes(seed: int, n_outer: int = 14, n_holes: int = 1) -> Polygon:
    """A seeded star polygon with small star-shaped holes well inside it."""
    rng = np.random.default_rng(seed)
    outer = shapes.star(n_outer, seed=seed, r_min=0.7, r_max=1.0)
    holes = []
    if n_holes:
        angles = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(n_holes) / n_holes
        for k in range(n_holes):
            h = shapes.star(int(rng.integers(3, 7)), seed=seed * 31 + k, r_min=0.5, r_max=1.0)
            off = 0.0 if n_holes == 1 else 0.4
            h = affinity.scale(h, 0.18, 0.18, origin=(0, 0))
            h = affinity.translate(h, off * np.cos(angles[k]), off * np.sin(angles[k]))
            holes.append(list(h.exterior.coords))
    return Polygon(outer.exterior.coords, holes)


def small_objects() -> list:
    """Small objects for brute-force comparisons (a few seconds in total)."""
    objs: list = [shapes.rectangle(), shapes.letter_a(), shapes.two_parts(), shapes.letter_o(12)]
    objs += [shapes.star(n, seed=s, r_min=0.3) for s, n in enumerate([5, 6, 7, 8, 9, 10])]
    objs += [random_polygon_with_holes(s, n_outer=10) for s in range(3)]
    return objs


def two_part_object() -> MultiPolygon:
    return shapes.two_parts()


# ---------------------------------------------------------------- checks
def region_samples(res: icropt.ICR, n: int = 25, rng=None):
    """Contact points and normals sampled from both regions of a result.

    Returns ``(p1, n1, p2, n2)`` for all ``n * n`` pairs of ``n`` points per
    region, ends included.
    """
    obj = icropt.grasp_object(res.geometry)
    pts = []
    for reg in res.regions:
        ring = obj.rings[reg.ring]
        t = np.linspace(0.0, 1.0, n)
        if rng is not None:
            t = np.sort(np.concatenate([t, rng.uniform(0, 1, n)]))
        s = reg.start + t * reg.length
        # a point exactly on a vertex belongs to the edge the region runs along there
        p, nrm = ring.point_at(np.minimum(s, reg.start + reg.length * (1 - 1e-12)))
        pts.append((p, nrm))
    (p1, n1), (p2, n2) = pts
    i, j = np.meshgrid(np.arange(len(p1)), np.arange(len(p2)), indexing="ij")
    i, j = i.ravel(), j.ravel()
    return p1[i], n1[i], p2[j], n2[j]


def assert_regions_force_closure(res: icropt.ICR, n: int = 25, seed: int = 0) -> None:
    """Every sampled pair of contacts from the two regions is force closure (wrench test)."""
    assert res.regions is not None
    alpha = np.deg2rad(res.half_angle_deg)
    p1, n1, p2, n2 = region_samples(res, n, np.random.default_rng(seed))
    ok = wrench_force_closure(p1, n1, p2, n2, alpha)
    assert ok.all(), f"{(~ok).sum()} of {ok.size} sampled contact pairs are not force closure"


def implied_value(res: icropt.ICR) -> float:
    a, b = (r.length for r in res.regions)
    return a * b if res.criterion == "area" else min(a, b)
