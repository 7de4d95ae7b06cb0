"""Tests of the corner LP (icropt.three_finger._pieces): its simplex against scipy's
HiGHS, the exact best cube of the triangle's piece, and its cubes certified and
force closure (checked independently)."""

from __future__ import annotations

from itertools import product

import numpy as np
import pytest
from scipy.optimize import linprog
from support_three_finger import plane_force_closure

import icropt
from icropt import shapes
from icropt.three_finger._certify import certify_box, context
from icropt.three_finger._pieces import PIECE_SHRINK, piece_cubes, piece_lp, simplex_max

#: Agreement of optimal values with HiGHS (relative).
VALUE_RTOL = 1e-7
#: Feasibility slack allowed in the simplex's optimum.
FEAS_ATOL = 1e-7
#: Contacts per region of the independent check.
SAMPLES = 9


def test_simplex_agrees_with_highs_on_random_programs():
    rng = np.random.default_rng(23)
    solved = 0
    for _ in range(200):
        m, n = int(rng.integers(3, 30)), int(rng.integers(2, 12))
        A = rng.normal(size=(m, n))
        b = rng.normal(size=m) + 0.5
        free = rng.random(n) < 0.3
        c = rng.normal(size=n)
        bounds = [(None, None) if f else (0, None) for f in free]
        ref = linprog(-c, A_ub=A, b_ub=b, bounds=bounds, method="highs")
        x = simplex_max(c, A, b, free)
        if ref.status == 0:
            solved += 1
            assert x is not None
            assert c @ x == pytest.approx(-ref.fun, rel=VALUE_RTOL, abs=VALUE_RTOL)
            assert np.all(A @ x <= b + FEAS_ATOL)
            assert np.all(x[~free] >= -FEAS_ATOL)
        else:  # infeasible or unbounded: no answer
            assert x is None
    assert 20 < solved < 180  # both kinds occur


def triangle_piece(deg):
    ring = icropt.grasp_object(shapes.regular_polygon(3)).rings[0]
    return ring, [
        piece_lp(ring.vertices, ring.tangents, ring.edge_lengths, ring.normals, np.deg2rad(deg), s)
        for s in product((1.0, -1.0), repeat=3)
    ]


def test_triangle_piece_is_the_studies_value():
    # the exact best cube of one finger per edge of the triangle (circumradius 1) at
    # 20 degrees, one LP per sign pattern: 0.4518 to four places
    _, sols = triangle_piece(20)
    best = max(s[1] for s in sols if s is not None)
    assert round(best, 4) == 0.4518


def test_piece_cube_is_inside_its_edges_and_force_closure():
    ring, sols = triangle_piece(20)
    a, t = max((s for s in sols if s is not None), key=lambda s: s[1])
    assert np.all(a >= -FEAS_ATOL) and np.all(a + t <= ring.edge_lengths + FEAS_ATOL)
    # dense contact triples of the cube, shrunk by a hair: all force closure
    u = np.linspace(1e-9, 1 - 1e-9, SAMPLES)
    idx = np.stack(np.meshgrid(u, u, u, indexing="ij"), -1).reshape(-1, 3)
    s = a + idx * t
    pts = ring.vertices[None, :3] + s[..., None] * ring.tangents[None, :3]
    nrm = np.broadcast_to(ring.normals[None, :3], pts.shape)
    assert plane_force_closure(pts, nrm, np.deg2rad(20)).all()


@pytest.mark.parametrize("deg", [10, 20])
def test_piece_cubes_certify(deg):
    ctx = context(icropt.grasp_object(shapes.regular_polygon(3)), np.deg2rad(deg))
    cubes = piece_cubes(ctx, 0.0)
    assert cubes
    rings, starts, t = cubes[0]
    _, sols = triangle_piece(deg)
    assert t <= max(s[1] for s in sols if s is not None)  # narrowed cones: never above
    pad = 1e-5 * t
    cert = certify_box(ctx, rings, starts + pad, starts + t - pad, max_leaves=4000)
    assert cert is not None
    assert PIECE_SHRINK < 1e-4


def test_no_pieces_on_many_edges():
    ctx = context(icropt.grasp_object(shapes.regular_polygon(80)), np.deg2rad(20))
    assert piece_cubes(ctx, 0.0) == []


def test_the_triangle_reaches_the_piece_value():
    res = icropt.three_finger_icr(shapes.regular_polygon(3), 20, time_limit=0.5)
    assert res.lower >= 0.4517  # the piece's cube, certified (the studies' 0.4518 rounded)
    assert res.stats["n_piece_starts"] == 1
