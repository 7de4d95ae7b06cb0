"""Public entry points: :func:`optimal_icr`, :func:`graspable_set`, :func:`grasp_margin`.

Data flows one way: input -> :class:`~icropt.geometry.GraspObject` (rings) ->
:class:`~icropt.cells.CellSet` (pieces G_ij) ->
:class:`~icropt.cspace.ConfigurationSpace` (G, extended) ->
:func:`~icropt.optimize.optimise` -> :func:`~icropt.certificates.certify` ->
:class:`~icropt.results.ICR`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from .cells import MODES, CellSet, count_candidate_pairs, graspable_cells
from .certificates import certify as _certify
from .cspace import configuration_space, graspable_set_geometry
from .errors import ParameterError, TooLargeError
from .force_closure import friction_half_angle
from .geometry import GraspObject, Ring, grasp_object
from .margin import centred_square
from .optimize import CRITERIA, optimise
from .results import ICR, ContactRegion
from .tolerances import INSET_RTOL

__all__ = ["optimal_icr", "graspable_set", "grasp_margin", "MAX_CANDIDATE_PAIRS"]

MAX_CANDIDATE_PAIRS = 30_000_000
"""Upper limit on candidate edge pairs over all ring pairs (an ellipse of
about 11 000 vertices); beyond it :class:`~icropt.errors.TooLargeError` asks
for a simplified outline, so that no input exhausts memory."""


def _check_choice(name: str, value, choices) -> None:
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(f"{name} must be one of {', '.join(choices)}; got {value!r}")


def _check_rings(obj: GraspObject, rings) -> tuple[int, int]:
    try:
        r1, r2 = rings
    except (TypeError, ValueError):
        raise ParameterError(f"rings must be a pair of ring numbers; got {rings!r}") from None
    k = len(obj.rings)
    for r in (r1, r2):
        if isinstance(r, bool) or not isinstance(r, (int, np.integer)) or not (0 <= r < k):
            raise ParameterError(f"rings must hold ring numbers in 0..{k - 1}; got {rings!r}")
    return int(r1), int(r2)


def _check_size(obj: GraspObject, pairs, alpha: float) -> None:
    total = sum(count_candidate_pairs(obj.rings[a], obj.rings[b], alpha) for a, b in pairs)
    if total > MAX_CANDIDATE_PAIRS:
        raise TooLargeError(
            f"the object has {obj.n_vertices} vertices and would need {total:,} candidate "
            f"edge pairs (limit {MAX_CANDIDATE_PAIRS:,}); simplify the outline first, e.g. "
            "with shapely's simplify(tolerance) or the CLI's --simplify TOL"
        )


def _region(obj: GraspObject, ring: Ring, u0: float, u1: float) -> ContactRegion:
    L = ring.length
    start = float(np.mod(u0, L))
    length = float(u1 - u0)
    pts = obj.to_input(ring.path(start, length))
    edges = ring.input_edges(start, length)
    _, normals = ring.point_at(
        np.array([start + 0.5 * length * 1e-9, start + length * (1 - 5e-10)])
    )
    return ContactRegion(
        ring=ring.index, start=start, length=length, points=pts, edges=edges, normals=normals
    )


def _rings_info(obj: GraspObject) -> tuple[dict, ...]:
    return tuple(
        {"ring": r.index, "polygon": r.polygon, "kind": r.kind, "length": r.length}
        for r in obj.rings
    )


def optimal_icr(
    geometry,
    half_angle_deg: float | None = None,
    *,
    mu: float | None = None,
    criterion: str = "area",
    mode: str = "both",
    rings: Sequence[int] | None = None,
    certify: bool = True,
) -> ICR:
    """The optimal independent contact regions of a polygonal object.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like or GraspObject
        The object: shapely geometry, WKT, GeoJSON, icropt's JSON form, or the
        vertices of a simple polygon.
    half_angle_deg : float, optional
        Friction-cone half-angle in degrees, in [0, 90). Default 20.
    mu : float, optional
        Friction coefficient ``tan(half_angle)``, instead of ``half_angle_deg``.
    criterion : {"area", "square"}
        Maximise ``a * b`` (the rectangle's area in configuration space) or
        ``min(a, b)`` (the largest square), a and b the regions' lengths.
    mode : {"both", "squeeze", "stretch"}
        Which grasps count: fingers pushing towards each other, away from each
        other, or either.
    rings : (int, int), optional
        Restrict the search to finger 1 on ring ``rings[0]`` and finger 2 on
        ``rings[1]``; by default every pair of rings is searched.
    certify : bool
        Cross-check the optimum with its convex program(s) (Clarabel). Turn
        off for batch work; the answer is the same.

    Returns
    -------
    ICR
        Value 0 and no regions when no force-closure grasp exists.

    Raises
    ------
    icropt.errors.InputError
        For an unreadable or invalid object.
    icropt.errors.ParameterError
        For an option out of range.
    icropt.errors.TooLargeError
        When the object needs more than :data:`MAX_CANDIDATE_PAIRS` edge pairs.
    icropt.errors.SolverError
        When the certificate's solver fails.

    Notes
    -----
    For n vertices the pieces take O(n^2) time in the worst case and
    O(n log n + k) for k non-empty pieces; the exact optimiser works on the
    grid vertices interior to G and the pieces on G's boundary (see
    :func:`icropt.optimize.optimise`). Every returned rectangle is moved
    inwards by a relative ``1e-10`` so that all its contact pairs are
    strictly force closure.

    References
    ----------
    .. [1] T. Phoka, P. Vongmasa, C. Nilwatchararang, P. Pipattanasomporn and
       A. Sudsang, "Planning optimal independent contact regions for
       two-fingered force-closure grasp of a polygon", 2007.

    Examples
    --------
    >>> import icropt
    >>> res = icropt.optimal_icr("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", half_angle_deg=20)
    >>> round(res.value, 6)
    0.529897
    >>> [round(r.length, 3) for r in res.regions]
    [0.728, 0.728]
    """
    t_start = time.perf_counter()
    alpha = friction_half_angle(half_angle_deg, mu)
    _check_choice("criterion", criterion, CRITERIA)
    _check_choice("mode", mode, MODES)
    if not isinstance(certify, (bool, np.bool_)):
        raise ParameterError(f"certify must be True or False; got {certify!r}")
    obj = grasp_object(geometry)
    pairs = obj.ring_pairs() if rings is None else [_check_rings(obj, rings)]
    _check_size(obj, pairs, alpha)
    timings = {"geometry": time.perf_counter() - t_start, "cells": 0.0, "optimise": 0.0}
    best = None
    n_pieces = n_cand = 0
    for pair in pairs:
        t0 = time.perf_counter()
        cells = graspable_cells(obj, pair, alpha, mode)
        sp = configuration_space(cells)
        t1 = time.perf_counter()
        opt = optimise(sp, criterion)
        t2 = time.perf_counter()
        timings["cells"] += t1 - t0
        timings["optimise"] += t2 - t1
        n_pieces += len(cells)
        n_cand += opt.n_candidates
        if opt.rect is not None and (best is None or opt.value > best[0].value):
            best = (opt, sp, pair)
    deg = float(np.rad2deg(alpha))
    stats = {
        "n_vertices": obj.n_vertices,
        "n_rings": len(obj.rings),
        "n_ring_pairs": len(pairs),
        "n_pieces": n_pieces,
        "n_candidate_ranges": n_cand,
    }
    common = dict(
        criterion=criterion,
        half_angle_deg=deg,
        mu=float(np.tan(alpha)),
        mode=mode,
        geometry=obj.geometry,
        rings=_rings_info(obj),
        stats=stats,
    )
    if best is None:
        timings["certificate"] = 0.0
        timings["total"] = time.perf_counter() - t_start
        return ICR(value=0.0, regions=None, rectangle=None, timings=timings, **common)
    opt, sp, (r1, r2) = best
    x0, y0, x1, y1 = opt.rect
    ix, iy = INSET_RTOL * (x1 - x0), INSET_RTOL * (y1 - y0)
    x0, x1, y0, y1 = x0 + ix, x1 - ix, y0 + iy, y1 - iy
    reg1 = _region(obj, obj.rings[r1], x0, x1)
    reg2 = _region(obj, obj.rings[r2], y0, y1)
    if r1 == r2 and reg2.start < reg1.start:
        # the fingers are interchangeable on one ring: report them in arc order
        reg1, reg2 = reg2, reg1
        x0, y0, x1, y1 = y0, x0, y1, x1
    a, b = reg1.length, reg2.length
    value = a * b if criterion == "area" else min(a, b)
    cert = None
    t3 = time.perf_counter()
    if certify:
        cert = _certify(sp, opt.cell_range, opt.value, criterion, opt.local)
    timings["certificate"] = time.perf_counter() - t3
    timings["total"] = time.perf_counter() - t_start
    kind = "squeeze" if sp.kind_at(opt.cell_range[0], opt.cell_range[2]) > 0 else "stretch"
    return ICR(
        value=float(value),
        regions=(reg1, reg2),
        rectangle=np.array(
            [reg1.start, reg2.start, reg1.start + reg1.length, reg2.start + reg2.length]
        ),
        kind=kind,
        certificate=cert,
        timings=timings,
        **common,
    )


def graspable_set(
    geometry,
    half_angle_deg: float | None = None,
    *,
    mu: float | None = None,
    rings: Sequence[int] = (0, 0),
    mode: str = "both",
):
    """The graspable set G of a ring pair, as a shapely geometry.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like or GraspObject
        The object, in any form :func:`optimal_icr` accepts.
    half_angle_deg, mu : float, optional
        Friction (see :func:`optimal_icr`).
    rings : (int, int)
        Finger 1's ring (the u axis) and finger 2's ring (the u' axis).
    mode : {"both", "squeeze", "stretch"}
        Which grasps count (see :func:`optimal_icr`).

    Returns
    -------
    shapely Polygon, MultiPolygon or empty GeometryCollection
        G over the fundamental domain ``[0, L] x [0, L']`` (no periodic copies,
        no symmetric reduction): the closure of the set of ``(u, u')`` whose
        contacts are in force closure, with adjacent pieces merged.

    Raises
    ------
    icropt.errors.InputError
        For an unreadable or invalid object.
    icropt.errors.ParameterError
        For bad friction, rings or mode.
    icropt.errors.TooLargeError
        When the ring pair needs more than :data:`MAX_CANDIDATE_PAIRS` edge pairs.

    Notes
    -----
    O(n n' log(n n')) in the worst case (the union of the pieces).

    References
    ----------
    .. [1] T. Phoka et al., 2007, sections III-A and III-C.

    Examples
    --------
    >>> import icropt
    >>> g = icropt.graspable_set("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", half_angle_deg=20)
    >>> g.bounds[0] >= 0 and g.bounds[2] <= 6.0
    True
    """
    alpha = friction_half_angle(half_angle_deg, mu)
    _check_choice("mode", mode, MODES)
    obj = grasp_object(geometry)
    pair = _check_rings(obj, rings)
    _check_size(obj, [pair], alpha)
    return graspable_set_geometry(graspable_cells(obj, pair, alpha, mode))


def _locate(obj: GraspObject, point, name: str) -> tuple[int, float]:
    """Ring and arc length of a boundary point."""
    try:
        p = obj.to_local(np.asarray(point, dtype=float).reshape(2))
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a point (x, y); got {point!r}") from None
    if not np.all(np.isfinite(p)):
        raise ParameterError(f"{name} must have finite coordinates; got {point!r}")
    best = (np.inf, -1, 0.0)
    for ring in obj.rings:
        rel = p - ring.vertices
        s = np.clip(np.einsum("ij,ij->i", rel, ring.tangents), 0.0, ring.edge_lengths)
        foot = ring.vertices + s[:, None] * ring.tangents
        dist = np.hypot(*(p - foot).T)
        k = int(np.argmin(dist))
        if dist[k] < best[0]:
            best = (float(dist[k]), ring.index, float(ring.arc[k] + s[k]))
    dist, ring, s = best
    if dist > 1e-9 * obj.scale:  # distance is translation invariant; p is in input coordinates
        raise ParameterError(
            f"{name} ({p[0]:.6g}, {p[1]:.6g}) is not on the object's boundary (distance {dist:.3g})"
        )
    return ring, float(np.mod(s, obj.rings[ring].length))


def grasp_margin(
    geometry,
    contact_1,
    contact_2,
    half_angle_deg: float | None = None,
    *,
    mu: float | None = None,
    mode: str = "both",
) -> float:
    """Robustness of a grasp: the largest square ICR centred at it.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like or GraspObject
        The object, in any form :func:`optimal_icr` accepts.
    contact_1, contact_2 : (2,) array_like
        The fingers' contact points, on the object's boundary (within
        ``1e-9`` of its size).
    half_angle_deg, mu : float, optional
        Friction (see :func:`optimal_icr`).
    mode : {"both", "squeeze", "stretch"}
        Which grasps count (see :func:`optimal_icr`).

    Returns
    -------
    float
        Half-side r of the largest square ICR centred at the grasp: both
        fingers may move by up to r along the boundary, independently, and
        the grasp stays force closure. 0 when the grasp is not force closure.

    Raises
    ------
    icropt.errors.InputError
        For an unreadable or invalid object.
    icropt.errors.ParameterError
        For bad friction or mode, or a contact that is not on the boundary.

    Notes
    -----
    The L-infinity distance from the grasp to the boundary of G, computed
    exactly (see :func:`icropt.margin.centred_square`).

    References
    ----------
    .. [1] T. Phoka et al., 2007, end of section IV-B.

    Examples
    --------
    >>> import icropt
    >>> rect = "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))"
    >>> round(icropt.grasp_margin(rect, (2, 0.5), (0, 0.5), half_angle_deg=20), 6)
    0.36397
    """
    alpha = friction_half_angle(half_angle_deg, mu)
    _check_choice("mode", mode, MODES)
    obj = grasp_object(geometry)
    r1, s1 = _locate(obj, contact_1, "contact_1")
    r2, s2 = _locate(obj, contact_2, "contact_2")
    if r1 > r2 or (r1 == r2 and s2 < s1):
        (r1, s1), (r2, s2) = (r2, s2), (r1, s1)
    cells: CellSet = graspable_cells(obj, (r1, r2), alpha, mode)
    sp = configuration_space(cells)
    L1, L2 = cells.ring1.length, cells.ring2.length
    if cells.same_ring:
        if s1 == s2:
            return 0.0
        u = s1 + L1 if s1 < L1 / 2 else s1
        v = s2 + (u - s1)
    else:
        u = s1 + L1 if s1 < L1 / 2 else s1
        v = s2 + L2 if s2 < L2 / 2 else s2
    return centred_square(sp, u, v, 0.5 * min(L1, L2))
