"""Tests of box certification (icropt.three_finger._certify), checked independently."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from support_three_finger import plane_force_closure

import icropt
from icropt import shapes
from icropt.three_finger._certify import certify_box, context, leaf_test, replay, split_rule

ALPHA = np.deg2rad(20)
#: Contacts per interval of a box sampled for the independent check.
SAMPLES = 7


def box_triples(ctx, rings, lo, hi):
    """Dense contact triples of a box: every vertex inside with both normals, ends, steps."""
    per = []
    for m in range(3):
        b = ctx.bounds[rings[m]]
        u = np.linspace(lo[m], hi[m], SAMPLES)
        inner = b.arc[(b.arc > lo[m]) & (b.arc < hi[m])]
        u = np.concatenate([u, inner])
        e_after = np.searchsorted(b.arc, u, side="right") - 1
        e_before = np.searchsorted(b.arc, u, side="left") - 1
        e = np.concatenate([e_after, e_before])
        uu = np.concatenate([u, u])
        inside = (b.arc[e] < hi[m]) & (b.arc[e + 1] > lo[m])  # the edge meets (lo, hi)
        e, uu = e[inside], uu[inside]
        pts = b.vertices[e] + (uu - b.arc[e])[:, None] * b.tangents[e]
        per.append((pts, b.normals[e]))
    idx = np.stack(np.meshgrid(*[np.arange(len(p[0])) for p in per], indexing="ij"), -1).reshape(
        -1, 3
    )
    pts = np.stack([per[m][0][idx[:, m]] for m in range(3)], axis=1)
    nrm = np.stack([per[m][1][idx[:, m]] for m in range(3)], axis=1)
    return pts, nrm


@pytest.fixture(scope="module", params=["square", "triangle", "star"])
def ctx(request):
    g = {
        "square": shapes.regular_polygon(4),
        "triangle": shapes.regular_polygon(3),
        "star": shapes.star(10, seed=3, r_min=0.5),
    }[request.param]
    return context(icropt.grasp_object(g), ALPHA)


def random_boxes(ctx, seed, k):
    rng = np.random.default_rng(seed)
    L = ctx.bounds[0].length
    lo = np.sort(rng.uniform(0, L, size=(k, 3)), axis=1)
    size = rng.uniform(0.002, 0.3, size=(k, 3)) * L / 4
    return np.zeros((k, 3), dtype=int), lo, lo + size


def test_certified_boxes_are_force_closure_everywhere(ctx):
    rings, lo, hi = random_boxes(ctx, 5, 3000)
    ok, up, down = leaf_test(ctx, rings, lo, hi)
    assert 10 < ok.sum() < len(ok)  # some certify, some do not
    assert np.all((up >= 0) == ok) and np.all((down >= 0) == ok)
    for k in np.flatnonzero(ok)[:40]:
        pts, nrm = box_triples(ctx, rings[k], lo[k], hi[k])
        fc = plane_force_closure(pts, nrm, ctx.alpha)
        assert fc.all(), (k, lo[k], hi[k])


def test_certify_box_and_its_replay(ctx):
    rings, lo, hi = random_boxes(ctx, 9, 400)
    ok, _, _ = leaf_test(ctx, rings, lo, hi)
    done = 0
    for k in range(len(ok)):
        # a box whose centre triple is force closure, large enough to need splits
        c = 0.5 * (lo[k] + hi[k])
        pts, nrm = box_triples(ctx, rings[k], c - 1e-9, c + 1e-9)
        if ok[k] or not plane_force_closure(pts, nrm, ctx.alpha).all():
            continue
        cert = certify_box(ctx, rings[k], c - 0.02, c + 0.02, max_leaves=20000)
        if cert is None:
            continue
        done += 1
        assert replay(ctx, cert)
        assert cert.splits.count("0") == cert.n_leaves == len(cert.up) // 2
        # every leaf's triples are the proof: a wrong one is refused
        bad = "ff" + cert.up[2:] if cert.up[:2] != "ff" else "00" + cert.up[2:]
        assert not replay(ctx, dataclasses.replace(cert, up=bad))
        assert not replay(ctx, dataclasses.replace(cert, splits=cert.splits + "0"))
        pts, nrm = box_triples(ctx, rings[k], c - 0.02, c + 0.02)
        assert plane_force_closure(pts, nrm, ctx.alpha).all()
        if done >= 5:
            break
    assert done >= 1


def test_split_rule_splits_at_sharp_vertices():
    ctx = context(icropt.grasp_object(shapes.regular_polygon(4)), ALPHA)
    e = ctx.bounds[0].arc[1]
    lo = np.array([[0.5 * e, 0.1 * e, 2.1 * e]])
    hi = np.array([[1.5 * e, 0.3 * e, 2.2 * e]])
    axis, at = split_rule(ctx, np.zeros((1, 3), dtype=int), lo, hi)
    assert axis[0] == 0 and at[0] == e  # at the square's vertex, not the middle
    # without a vertex: the middle of the longest interval
    hi2 = np.array([[0.9 * e, 0.3 * e, 2.2 * e]])
    axis, at = split_rule(ctx, np.zeros((1, 3), dtype=int), lo, hi2)
    assert axis[0] == 0 and at[0] == pytest.approx(0.7 * e)


def test_a_box_across_a_sharp_vertex_is_never_certified_whole():
    ctx = context(icropt.grasp_object(shapes.regular_polygon(4)), ALPHA)
    e = ctx.bounds[0].arc[1]
    lo = np.array([[0.9 * e, 2.2 * e, 2.6 * e]])
    hi = np.array([[1.1 * e, 2.4 * e, 2.8 * e]])
    ok, _, _ = leaf_test(ctx, np.zeros((1, 3), dtype=int), lo, hi)
    assert not ok[0]  # a 90 degree turn leaves no common cone at 20 degrees


def test_intervals_outside_the_unrolled_ring_are_never_certified():
    # the triangle's best piece at 20 degrees, one finger per edge, certifies as one
    # leaf; the same numbers a ring length lower name arc lengths below 0, where the
    # boundary tables would extend edge 0 past vertex 0 off the object (a cube the
    # search once reported there was half not force closure): refused, as beyond 3 L
    # (a whole copy up is still the same grasps: 2 L is inside)
    ctx = context(icropt.grasp_object(shapes.regular_polygon(3)), ALPHA)
    L = ctx.bounds[0].length
    lo = np.array([[0.001, 3.013, 4.105]])
    hi = lo + 0.45
    rings = np.zeros((1, 3), dtype=int)
    assert leaf_test(ctx, rings, lo, hi)[0][0]
    assert leaf_test(ctx, rings, lo + L, hi + L)[0][0]  # another copy: the same grasps
    assert leaf_test(ctx, rings, lo + [[0, 0, 2 * L]], hi + [[0, 0, 2 * L]])[0][0]
    for shift in ([-L, 0.0, 0.0], [-0.01, 0.0, 0.0], [0.0, 0.0, 3 * L]):
        s = np.array([shift])
        assert not leaf_test(ctx, rings, lo + s, hi + s)[0][0], shift
    assert certify_box(ctx, [0, 0, 0], lo[0] - [L, 0, 0], hi[0] - [L, 0, 0]) is None
    # the box the search reported (its first region 0.32 before vertex 0): certified
    # once, on the line of edge 0 beyond its start
    bad = np.array([[-0.3247549256592069, 3.004030220137229, 4.384258207418679]])
    assert not leaf_test(ctx, rings, bad, bad + 0.46)[0][0]
    cert = certify_box(ctx, [0, 0, 0], lo[0], hi[0])
    moved = dataclasses.replace(cert, lo=tuple(lo[0] - [L, 0, 0]), hi=tuple(hi[0] - [L, 0, 0]))
    assert replay(ctx, cert) and not replay(ctx, moved)
