"""Public entry points: :func:`optimal_icr`, :func:`top_icrs`, :func:`graspable_set`,
:func:`grasp_margin`.

Data flows one way: input -> :class:`~icropt.geometry.GraspObject` (rings) ->
:class:`~icropt.cells.CellSet` (pieces G_ij) ->
:class:`~icropt.cspace.ConfigurationSpace` (G, extended) ->
:func:`~icropt.two_finger.optimum.optimise` -> :func:`~icropt.certificates.certify` ->
:class:`~icropt.results.ICR`, through the stages of :mod:`icropt.pipeline`.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np

from ._checks import real_number
from ._messages import short_repr
from ._typing import Criterion, Mode
from .cells import CellSet, graspable_cells
from .cspace import configuration_space, graspable_set_geometry
from .errors import ParameterError, TooLargeError
from .force_closure.half_planes import count_candidate_pairs
from .geometry import GraspObject, grasp_object
from .options import Options, check_options
from .pipeline import (
    MAX_CANDIDATE_PAIRS,
    MAX_EXPLICIT_PIECES,
    Prepared,
    Reach,
    build_result,
    claimed,
    fingertip_reach,
    prepare,
    search,
    solve,
)
from .results import ICR, BoundaryInterval
from .tolerances import MIN_SITE_RTOL, ON_BOUNDARY_RTOL
from .two_finger.margin import centred_square

__all__ = ["optimal_icr", "top_icrs", "graspable_set", "grasp_margin", "MAX_CANDIDATE_PAIRS"]


def optimal_icr(
    geometry,
    half_angle_deg: float | None = None,
    *,
    mu: float | None = None,
    criterion: Criterion = "area",
    mode: Mode = "both",
    rings: Sequence[int] | None = None,
    certify: bool = True,
    finger_radius: float | None = None,
    max_width: float | None = None,
) -> ICR:
    """The optimal independent contact regions of a polygonal object.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like, os.PathLike or GraspObject
        The object: shapely geometry, WKT, GeoJSON, icropt's JSON form, the
        vertices of a simple polygon, or a path (``pathlib.Path``) to a file
        in any format :func:`icropt.readers.read_outline` reads. A string is
        always the object's text, never a file name.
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
    finger_radius : float, optional
        Fingertips are discs of this radius: contacts only where such a disc
        touches the boundary from outside the material (from inside a hole for
        holes), see :mod:`icropt.reach`; what it cannot reach is reported in
        ``ICR.unreachable``. 0 or None: point fingers.
    max_width : float, optional
        The gripper's maximum opening: every contact pair of the regions is at
        most this far apart (:mod:`icropt.width`). None: no limit.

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
        When the object needs more than :data:`MAX_CANDIDATE_PAIRS` edge pairs
        or its graspable set more than
        :data:`~icropt.pipeline.MAX_EXPLICIT_PIECES` partial pieces.
    icropt.errors.CertificateError
        When the certificate disagrees with the exact optimum (a bug).
    icropt.errors.SolverError
        When the certificate's solver fails.

    Notes
    -----
    For n vertices the pieces take O(n^2) time in the worst case, memory in
    proportion to G's boundary; the exact optimiser works on runs of interior
    grid vertices and on the pieces along G's boundary (see
    :func:`icropt.two_finger.optimum.optimise`). Every returned side is moved inwards
    by a relative ``1e-10`` (and at least a few ulps of its arc lengths) so
    that all its contact pairs are strictly force closure
    (``docs/certificates.md``).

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
    options = check_options(
        half_angle_deg,
        mu,
        criterion=criterion,
        mode=mode,
        certify=certify,
        rings=rings,
        finger_radius=finger_radius,
        max_width=max_width,
    )
    return solve(geometry, options)


def top_icrs(
    geometry,
    k: int,
    half_angle_deg: float | None = None,
    *,
    mu: float | None = None,
    criterion: Criterion = "area",
    mode: Mode = "both",
    rings: Sequence[int] | None = None,
    certify: bool = True,
    finger_radius: float | None = None,
    max_width: float | None = None,
    separation: float = 0.0,
) -> tuple[ICR, ...]:
    """The best ICR and up to ``k - 1`` alternative grasp sites.

    The first result is :func:`optimal_icr`'s. Each next one is the best ICR
    whose two regions overlap none of the regions already chosen (they may
    touch at an end), and with ``separation=d`` keep at least ``d`` along the
    boundary from them: exact given the previous ones. A planner that finds
    one site blocked or unreachable takes the next.

    Parameters
    ----------
    geometry : as for :func:`optimal_icr`
    k : int
        Most results wanted, >= 1.
    half_angle_deg, mu, criterion, mode, rings, certify, finger_radius, max_width
        As for :func:`optimal_icr`.
    separation : float
        Least arc length, along the boundary, between every contact of a site
        and every contact of the sites before it (a finite length >= 0, in
        the object's units). Both regions of each earlier site, grown by
        ``separation`` at both ends on their rings, are taken out of the
        boundary the later fingers may touch; contacts on another ring are
        never near. 0 (the default): sites may touch at an end. A fraction of
        the perimeter (a few per cent) or the fingertip's width is a sensible
        choice (``docs/gripper.md``).

    Returns
    -------
    tuple of ICR
        In order; the first is :func:`optimal_icr`'s answer whenever it
        finds a grasp; fewer than ``k`` when no further force-closure grasp
        exists (never a result with value 0) or the next one's regions would
        be shorter than :data:`~icropt.tolerances.MIN_SITE_RTOL` times the
        object's size (slivers, not grasp sites: none is returned). Values
        never increase, exactly: a site whose exact value equals the one
        before it (mirror sites of a symmetric object) is shortened by the
        few ulps it would otherwise come out above it. Each result's
        ``excluded`` holds the stretches it had to avoid: those of the
        earlier optimal rectangles, each holding an earlier region, grown by
        ``separation`` at both ends (a whole ring when that covers it).

    Raises
    ------
    icropt.errors.ParameterError
        For ``k`` or an option out of range; other errors as
        :func:`optimal_icr`.

    Notes
    -----
    ``k`` solves, each on the object with the chosen regions (grown by
    ``separation``) taken out of the boundary a finger may touch (the same
    mechanism as ``finger_radius``, whose reach is computed once for all of
    them). The allowed boundary is closed, so a later contact may lie at
    exactly ``separation`` from an earlier site's rectangle; the returned
    regions, inset into their rectangles, lie a little farther.

    Examples
    --------
    >>> import icropt
    >>> sites = icropt.top_icrs("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 3, 20, certify=False)
    >>> [round(s.value, 4) for s in sites]
    [0.5299, 0.1325, 0.1325]
    >>> sites = icropt.top_icrs(
    ...     "POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 3, 20, certify=False, separation=0.5
    ... )
    >>> [round(s.value, 4) for s in sites]
    [0.5299, 0.1325, 0.0495]
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ParameterError(f"k must be an integer >= 1; got {k!r}")
    gap = check_separation(separation)
    options = check_options(
        half_angle_deg,
        mu,
        criterion=criterion,
        mode=mode,
        certify=certify,
        rings=rings,
        finger_radius=finger_radius,
        max_width=max_width,
    )
    obj = grasp_object(geometry)
    # the fingertip's reach depends on the object alone: once for every site
    reach = fingertip_reach(obj, options.finger_radius) if options.finger_radius else None
    return _alternatives(prepare(obj, options, reach=reach), options, int(k), reach, None, gap)


def check_separation(separation) -> float:
    """``separation`` of :func:`top_icrs`, checked: a finite length >= 0.

    Raises
    ------
    icropt.errors.ParameterError
        Naming ``separation``.
    """
    d = real_number("separation", separation)
    if not np.isfinite(d) or d < 0:
        raise ParameterError(
            f"separation must be a finite length >= 0; got {short_repr(separation)}"
        )
    return d


def _grown(obj: GraspObject, claims, d: float) -> list[BoundaryInterval]:
    """Each stretch of ``claims`` grown by ``d`` at both ends on its ring (the whole
    ring when that covers it): what later sites avoid under ``separation=d``."""
    if d <= 0.0:
        return list(claims)
    out = []
    for c in claims:
        L = obj.rings[c.ring].length
        length = float(c.length) + 2.0 * d
        if length >= L:
            out.append(BoundaryInterval(int(c.ring), 0.0, float(L)))
        else:
            out.append(BoundaryInterval(int(c.ring), float(np.mod(c.start - d, L)), length))
    return out


def _alternatives(
    first: Prepared,
    options: Options,
    k: int,
    reach: Reach | None = None,
    spaces=None,
    separation: float = 0.0,
) -> tuple[ICR, ...]:
    """:func:`top_icrs`'s sites, the first on ``first`` (and its ``spaces``, see
    :func:`icropt.pipeline.search`), the next ones on the object without them
    (grown by ``separation``)."""
    obj = first.obj
    out: list[ICR] = []
    taken: list = []
    for _ in range(k):
        t_start = time.perf_counter()
        prep = prepare(obj, options, excluded=taken, reach=reach) if taken else first
        found = search(prep, options, None if taken else spaces)
        claims = claimed(prep, found)
        # the first site is the optimum, however small (as optimal_icr); later
        # ones stop at slivers
        if not claims or (out and min(c.length for c in claims) < MIN_SITE_RTOL * obj.scale):
            break
        # values never rise: a site as good as the one before it (exactly, as
        # often on symmetric objects) is held to its value, not a few ulps above
        res = build_result(prep, options, found, t_start, cap=out[-1].value if out else None)
        if not res.found:
            break
        out.append(res)
        # the next site avoids the whole optimum, not only its inset regions,
        # and keeps `separation` from it along the boundary
        taken.extend(_grown(obj, claims, separation))
    return tuple(out)


def solve_criteria(
    prep: Prepared,
    options: Sequence[Options],
    top: int | None = None,
    reach: Reach | None = None,
    separation: float = 0.0,
) -> tuple[tuple[ICR, ...], ...]:
    """Several solves of one prepared object at one friction: what ``icropt sweep`` runs.

    Parameters
    ----------
    prep : Prepared
        The object and its allowed boundary (:func:`icropt.pipeline.prepare`,
        made once for a whole sweep: it depends on neither the friction nor
        the criterion).
    options : sequence of Options
        One per solve, alike but for their criterion
        (:func:`icropt.pipeline.check_options`).
    top : int, optional
        Up to this many sites per solve (:func:`top_icrs`); default one,
        the optimum (:func:`optimal_icr`, value 0 when none exists).
    reach : Reach, optional
        The fingertip's reach the ``prep`` was made with, for the later sites.
    separation : float
        As for :func:`top_icrs` (checked by :func:`check_separation`).

    Returns
    -------
    tuple of tuple of ICR
        Per option set, its result (or its sites with ``top``): each the
        same as :func:`optimal_icr` (:func:`top_icrs`) with those options.

    Notes
    -----
    The pieces of G and the configuration spaces, which do not depend on the
    criterion, are built once for all option sets
    (:func:`icropt.pipeline.search`'s ``spaces``); a sweep over frictions
    then costs about one G and one optimiser run per criterion at each
    friction (``benchmarks/sweep.py``).
    """
    spaces: dict = {}
    out = []
    for opts in options:
        if top is None:
            t_start = time.perf_counter()
            found = search(prep, opts, spaces)
            out.append((build_result(prep, opts, found, t_start),))
        else:
            out.append(_alternatives(prep, opts, int(top), reach, spaces, separation))
    return tuple(out)


def graspable_set(
    geometry,
    half_angle_deg: float | None = None,
    *,
    mu: float | None = None,
    rings: Sequence[int] = (0, 0),
    mode: Mode = "both",
):
    """The graspable set G of a ring pair, as a shapely geometry.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like, os.PathLike or GraspObject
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
    options = check_options(half_angle_deg, mu, mode=mode, rings=rings)
    prep = prepare(geometry, options)
    obj = prep.solver_obj
    r1, r2 = (obj.rings[r] for r in options.rings)
    total = count_candidate_pairs(r1, r2, options.alpha)
    if total > MAX_CANDIDATE_PAIRS:
        raise TooLargeError(
            f"rings {options.rings} would need {total:,} candidate edge pairs (limit "
            f"{MAX_CANDIDATE_PAIRS:,}); simplify the outline first, e.g. with shapely's "
            "simplify(tolerance) or the CLI's --simplify TOL"
        )
    cells = graspable_cells(
        obj, options.rings, options.alpha, options.mode, max_explicit=MAX_EXPLICIT_PIECES
    )
    return graspable_set_geometry(cells)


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
    # the distance is translation invariant; p is in input coordinates
    if dist > ON_BOUNDARY_RTOL * obj.scale:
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
    mode: Mode = "both",
) -> float:
    """Robustness of a grasp: the largest square ICR centred at it.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like, os.PathLike or GraspObject
        The object, in any form :func:`optimal_icr` accepts.
    contact_1, contact_2 : (2,) array_like
        The fingers' contact points, on the object's boundary (within
        :data:`~icropt.tolerances.ON_BOUNDARY_RTOL` of its size, ``1e-9``).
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
    exactly (see :func:`icropt.two_finger.margin.centred_square`).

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
    options = check_options(half_angle_deg, mu, mode=mode)
    alpha = options.alpha
    obj = grasp_object(geometry)
    r1, s1 = _locate(obj, contact_1, "contact_1")
    r2, s2 = _locate(obj, contact_2, "contact_2")
    if r1 > r2 or (r1 == r2 and s2 < s1):
        (r1, s1), (r2, s2) = (r2, s2), (r1, s1)
    cells: CellSet = graspable_cells(obj, (r1, r2), alpha, options.mode)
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
