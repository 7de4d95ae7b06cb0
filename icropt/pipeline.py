"""The solve, as named stages shared by every entry point.

:func:`icropt.optimal_icr`, :func:`icropt.top_icrs` and the batch runner all
go through the same four stages, in one direction:

1. :func:`check_options` -- every option checked once, into a frozen
   :class:`Options` (both in :mod:`icropt.options`, re-exported here);
2. :func:`prepare` -- the object (rings), the boundary a finger may touch
   (fingertip radius, regions taken by earlier alternatives) and the size guard;
3. :func:`search` -- for each ring pair, best first: the pieces G_ij, the
   extended configuration space and the exact optimiser;
4. :func:`build_result` -- the regions on the boundary, the certificate, the
   :class:`~icropt.results.ICR`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import allowed as allowed_sets
from .cells import (
    count_candidate_pairs,
    graspable_cells,
)
from .cspace import ConfigurationSpace, configuration_space
from .errors import CertificateError, ParameterError, SolverError, TooLargeError
from .geometry import GraspObject, grasp_object
from .memory import solver_memory
from .options import Options, check_options
from .results import ICR, BoundaryInterval, ContactRegion
from .tolerances import CERTIFICATE_RTOL, INSET_RTOL
from .two_finger.bounds import (
    CANDIDATE_BOUND_PAIRS,
    candidate_bound,
    isolated_bound,
    pair_bound,
)
from .two_finger.optimum import Optimum, optimise

__all__ = [
    "MAX_CANDIDATE_PAIRS",
    "MAX_EXPLICIT_PIECES",
    "Options",
    "Prepared",
    "Reach",
    "fingertip_reach",
    "Found",
    "check_options",
    "prepare",
    "search",
    "build_result",
    "solve",
]

MAX_CANDIDATE_PAIRS = 60_000_000
"""Most candidate edge pairs over all ring pairs (the pieces stage takes time in
proportion to them: about 10 s at the limit); beyond it
:class:`~icropt.errors.TooLargeError` asks for a simplified outline."""

MAX_EXPLICIT_PIECES = 3_000_000
"""Most explicit (not full) pieces over all ring pairs, a run of full cells
counting as a third of one: they hold the memory (about 300 bytes per explicit
piece with its copies on the extended grid, so about 1 GB at the limit). On
smooth objects full cells come in long runs and cost next to nothing."""


@dataclass(frozen=True, eq=False)
class Prepared:
    """The object ready to search.

    Attributes
    ----------
    obj : GraspObject
        The object as given (its rings whole).
    solver_obj : GraspObject
        The same rings with the boundary no finger may touch blocked.
    pairs : tuple of (int, int)
        Ring pairs to search.
    unreachable : tuple of BoundaryInterval
        Boundary a fingertip of the given radius cannot touch.
    excluded : tuple of BoundaryInterval
        Boundary taken by earlier alternatives.
    seconds : float
        Time spent.
    """

    obj: GraspObject
    solver_obj: GraspObject
    pairs: tuple[tuple[int, int], ...]
    unreachable: tuple[BoundaryInterval, ...] = ()
    excluded: tuple[BoundaryInterval, ...] = ()
    seconds: float = 0.0


@dataclass(frozen=True, eq=False)
class Reach:
    """The boundary a disc fingertip can touch (:mod:`icropt.reach`), of one object.

    It depends on neither the friction nor the criterion: a sweep or
    :func:`icropt.top_icrs` computes it once (:func:`fingertip_reach`) and
    hands it to every :func:`prepare`.
    """

    obj: GraspObject
    radius: float
    allowed: tuple[np.ndarray, ...]
    unreachable: tuple[BoundaryInterval, ...]


def fingertip_reach(obj: GraspObject, radius: float) -> Reach:
    """The reachable and unreachable boundary of ``obj`` for a fingertip of ``radius``."""
    from .reach import reachable_intervals, unreachable_intervals

    allowed = tuple(reachable_intervals(obj, radius))
    lost = allowed_sets.as_boundary_intervals(obj, unreachable_intervals(obj, radius))
    return Reach(obj=obj, radius=float(radius), allowed=allowed, unreachable=lost)


def prepare(geometry, options: Options, excluded=(), reach: Reach | None = None) -> Prepared:
    """Stage 2: rings and allowed boundary.

    Parameters
    ----------
    geometry : anything :func:`icropt.grasp_object` accepts
    options : Options
    excluded : iterable of BoundaryInterval or ContactRegion
        Stretches no region may overlap (regions already chosen).
    reach : Reach, optional
        The fingertip's reach, computed before for this object and
        ``options.finger_radius`` (:func:`fingertip_reach`); computed here
        otherwise.

    Raises
    ------
    icropt.errors.InputError, icropt.errors.ParameterError, icropt.errors.TooLargeError
    """
    t0 = time.perf_counter()
    obj = grasp_object(geometry)
    if options.rings is not None:
        k = len(obj.rings)
        if max(options.rings) >= k:
            raise ParameterError(
                f"rings must hold ring numbers in 0..{k - 1}; got {options.rings!r}"
            )
        pairs = (options.rings,)
    else:
        pairs = tuple(obj.ring_pairs())
    allowed = allowed_sets.whole(obj)
    unreachable: tuple[BoundaryInterval, ...] = ()
    if options.finger_radius:
        if reach is None or reach.obj is not obj or reach.radius != options.finger_radius:
            reach = fingertip_reach(obj, options.finger_radius)
        allowed, unreachable = reach.allowed, reach.unreachable
    excluded = tuple(
        BoundaryInterval(int(e.ring), float(e.start), float(e.length)) for e in excluded
    )
    if excluded:
        allowed = allowed_sets.subtract(obj, allowed, excluded)
    solver_obj = obj if allowed_sets.is_whole(obj, allowed) else obj.restricted(allowed)
    return Prepared(
        obj=obj,
        solver_obj=solver_obj,
        pairs=pairs,
        unreachable=unreachable,
        excluded=excluded,
        seconds=time.perf_counter() - t0,
    )


@dataclass(frozen=True, eq=False)
class Found:
    """The best rectangle over the ring pairs searched."""

    optimum: Optimum | None
    space: ConfigurationSpace | None
    pair: tuple[int, int] | None
    timings: dict[str, float] = field(default_factory=dict)
    stats: dict[str, int] = field(default_factory=dict)


@solver_memory()
def search(prep: Prepared, options: Options, spaces: dict | None = None) -> Found:
    """Stage 3: the exact optimum over the ring pairs, best first.

    Ring pairs are taken in decreasing order of a bound on what they can hold
    and skipped once it cannot beat the best value found: an object with many
    small holes costs little more than its outline.

    ``spaces``, a dict kept by the caller for one ``prep``, holds the pieces and
    configuration spaces built, by ring pair, friction, mode and width limit:
    searches of other criteria on the same ``prep`` reuse them (a sweep solves
    both criteria at every friction on one G).

    Raises
    ------
    icropt.errors.TooLargeError
        When the ring pairs searched would need more than
        :data:`MAX_CANDIDATE_PAIRS` candidate edge pairs, or their explicit
        pieces exceed :data:`MAX_EXPLICIT_PIECES` (checked as they are made,
        so that the work and memory spent before the error are bounded too).

    Notes
    -----
    Runs without numpy's huge-page advice (:func:`icropt.memory.solver_memory`).
    """
    obj = prep.solver_obj
    timings = {"cells": 0.0, "optimise": 0.0}
    n_pieces = n_explicit = n_cand = searched = 0
    best: tuple[Optimum, ConfigurationSpace, tuple[int, int]] | None = None
    # ring pairs best first: the rings' lengths bound what a pair can hold (cheap,
    # for all pairs), the area of its candidate cells more tightly (for the pairs
    # that pass the first)
    crit = options.criterion
    lengths = np.array([r.length for r in obj.rings])
    pairs = list(prep.pairs)
    L1, L2 = lengths[[p[0] for p in pairs]], lengths[[p[1] for p in pairs]]
    cheap = L1 * L2 if crit == "area" else np.minimum(L1, L2)
    order = np.argsort(-cheap, kind="stable")
    candidates = 0
    for k in order:
        pair = pairs[k]
        if best is not None and cheap[k] <= best[0].value:
            break
        if best is not None and pair_bound(obj, pair, options.alpha, crit) <= best[0].value:
            continue
        # the work of a pair grows with its candidate edge pairs: bound the total
        n_pairs = count_candidate_pairs(obj.rings[pair[0]], obj.rings[pair[1]], options.alpha)
        candidates += n_pairs
        if candidates > MAX_CANDIDATE_PAIRS:
            raise TooLargeError(
                f"the object has {prep.obj.n_vertices} vertices on {len(obj.rings)} rings and "
                f"would need more than {MAX_CANDIDATE_PAIRS:,} candidate edge pairs; simplify "
                "the outline first, e.g. with shapely's simplify(tolerance) or the CLI's "
                "--simplify TOL"
            )
        t0 = time.perf_counter()
        if best is not None and n_pairs <= CANDIDATE_BOUND_PAIRS:
            bound = candidate_bound(obj, pair, options.alpha, crit)
            if bound is not None and bound <= best[0].value:
                timings["cells"] += time.perf_counter() - t0
                continue
        # G does not depend on the criterion: a sweep builds it once for both
        key = (pair, options.alpha, options.mode, options.max_width)
        cells, sp = spaces.get(key, (None, None)) if spaces is not None else (None, None)
        if cells is None:
            cells = graspable_cells(
                obj,
                pair,
                options.alpha,
                options.mode,
                max_explicit=MAX_EXPLICIT_PIECES - n_explicit,
                max_width=options.max_width,
            )
        searched += 1
        n_pieces += len(cells)
        n_explicit += cells.n_explicit + cells.n_full_runs // 3
        if best is not None:
            isolated = isolated_bound(cells, crit)
            if isolated is not None and isolated <= best[0].value:
                if spaces is not None:
                    spaces.setdefault(key, (cells, None))
                timings["cells"] += time.perf_counter() - t0
                continue
        if sp is None:
            sp = configuration_space(cells)
            if spaces is not None:
                spaces[key] = (cells, sp)
        t1 = time.perf_counter()
        opt = optimise(sp, options.criterion)
        t2 = time.perf_counter()
        timings["cells"] += t1 - t0
        timings["optimise"] += t2 - t1
        n_cand += opt.n_candidates
        if opt.rect is not None and (best is None or opt.value > best[0].value):
            best = (opt, sp, pair)
    stats = {
        "n_vertices": prep.obj.n_vertices,
        "n_edges": obj.n_edges,
        "n_rings": len(obj.rings),
        "n_ring_pairs": len(prep.pairs),
        "n_ring_pairs_searched": searched,
        "n_pieces": n_pieces,
        "n_explicit_pieces": n_explicit,
        "n_candidate_ranges": n_cand,
    }
    if best is None:
        return Found(None, None, None, timings, stats)
    return Found(best[0], best[1], best[2], timings, stats)


def _inset(side: float, arc: float, floor: float = 0.0) -> float:
    """How far each end of a side moves inwards.

    A relative :data:`~icropt.tolerances.INSET_RTOL` of the side, at least
    four ulps of the arc lengths ``arc`` where it ends (so that its ends,
    rounded to arc lengths, still lie strictly inside the exact optimum) and
    at least ``floor`` (:func:`_coordinate_floor`); at most an eighth of the
    side.
    """
    ulps = 4.0 * float(np.spacing(max(abs(arc), 1e-300)))
    return float(min(max(INSET_RTOL * side, ulps, floor), side / 8.0))


def _coordinate_floor(obj: GraspObject, alpha: float) -> float:
    """The least inset that survives rounding the regions' points to local coordinates.

    A point's coordinates are rounded by up to half an ulp of the object's
    largest local coordinate; that moves it off a force-closure boundary line
    by at most ``sqrt(2)`` ulps, while moving an end inwards by ``pad`` moves
    it away by at least ``cos(alpha) pad`` (the lines' coefficients,
    ``docs/algorithms.md``). Four ulps over ``cos(alpha)`` leave a margin. It
    is taken in the solver's local coordinates (the object centred on the
    origin when it lies far from it, :func:`icropt.geometry.grasp_object`),
    so it is a relative 1e-15 or so of the object, wherever the object lies:
    what the input's own coordinates can resolve far from the origin is theirs.
    """
    # the bounding box's corners in local coordinates bound every vertex's
    far = float(np.max(np.abs(np.asarray(obj.geometry.bounds).reshape(2, 2) - obj.origin)))
    return 4.0 * float(np.spacing(far)) / max(float(np.cos(alpha)), 1e-3)


def _region(obj: GraspObject, ring_index: int, col: int, s0: float, col_end: int, s1: float,
            span: float, pad: float) -> ContactRegion:  # fmt: skip
    """The region from offset ``s0`` in extended column ``col`` to ``s1`` in ``col_end``."""
    ring = obj.rings[ring_index]
    n, L = ring.n, ring.length
    start = float(np.mod(ring.arc[col % n] + (s0 + pad), L))
    length = float(span + (s1 - pad) - (s0 + pad))
    pts = obj.to_input(ring.path(start, length))
    edges = ring.input_edges(start, length)
    e0, e1 = col % n, col_end % n
    normals = ring.normals[[e0, e1]]
    return ContactRegion(
        ring=ring.index, start=start, length=length, points=pts, edges=edges, normals=normals
    )


def _widest(reg1: ContactRegion, reg2: ContactRegion) -> float:
    """Largest distance between a contact of one region and one of the other."""
    d = reg1.points[:, None, :] - reg2.points[None, :, :]
    return float(np.hypot(d[..., 0], d[..., 1]).max())


#: The regions' contact pairs may exceed the opening by this many ulps of their
#: coordinates: the rounding of the points themselves, which lie on the object's
#: edges only to an ulp (docs/algorithms.md, "From the rectangle to the regions").
WIDTH_ULPS = 4.0


def _beyond(obj: GraspObject, reg1: ContactRegion, reg2: ContactRegion, width: float) -> bool:
    """Whether some contact pair of the two regions is more than ``width`` apart.

    Decided in the solver's local coordinates on the regions' path points (the
    largest distance between two paths is between two of their points),
    exactly (:func:`icropt.width.beyond_width`): near tangency the inset moves
    the regions' widest pair less than an ulp of ``width`` inside the limit,
    where ``hypot`` would decide by its own rounding. The points themselves are
    rounded to their coordinates' ulp, off the edges by up to that: pairs within
    :data:`WIDTH_ULPS` ulps beyond the limit count as within it (shortening the
    regions for the rounding would cost near tangency more than the inset).
    """
    p = obj.rings[reg1.ring].path(reg1.start, reg1.length)
    q = obj.rings[reg2.ring].path(reg2.start, reg2.length)
    return _points_beyond(p, q, width)


def _points_beyond(p: np.ndarray, q: np.ndarray, width: float) -> bool:
    """Whether some point of ``p`` (k, 2) is more than ``width`` (and
    :data:`WIDTH_ULPS` ulps of the coordinates) from some point of ``q`` (m, 2)."""
    from .width import beyond_width

    big = max(float(np.abs(p).max()), float(np.abs(q).max()))
    slack = WIDTH_ULPS * float(np.spacing(big))
    return bool(beyond_width(p[:, None, :], q[None, :, :], width + slack).any())


#: :func:`icropt.top_icrs` stops before a site whose regions are shorter than this
#: fraction of the object's size: slivers, not places for a fingertip.
MIN_SITE_RTOL = 1e-9

#: Most a side may shrink (a fraction at each end) to bring the regions within the
#: width limit when the width programs' rounding leaves them just beyond it.
MAX_WIDTH_SHRINK = 0.25
#: Bisection steps of that shrink (its excess over the least one is below 2^-60).
WIDTH_SHRINK_STEPS = 60


def _within_width(max_width: float, regions_at, beyond=None):
    """The regions ``regions_at(e)`` for the least shrink ``e`` that keeps every
    contact pair within ``max_width``, by bisection (the regions are nested, so
    their widest pair shrinks with ``e``). ``beyond(reg1, reg2)`` says whether
    a pair is beyond the limit; by default on the regions' own points
    (:func:`_points_beyond`).

    Raises
    ------
    icropt.errors.SolverError
        When even :data:`MAX_WIDTH_SHRINK` does not suffice: the width
        programs' answer is far from feasible.
    """
    if beyond is None:

        def beyond(reg1, reg2):
            return _points_beyond(reg1.points, reg2.points, max_width)

    lo, hi = 0.0, MAX_WIDTH_SHRINK
    best = regions_at(hi)
    if beyond(*best):
        raise SolverError(
            "the width programs (Clarabel) left the regions of the width-limited optimum "
            f"{_widest(*best) - max_width:.3g} beyond max_width={max_width:g} even when "
            "shrunk by half; try a slightly smaller max_width, or report the object"
        )
    for _ in range(WIDTH_SHRINK_STEPS):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:
            break
        regs = regions_at(mid)
        if beyond(*regs):
            lo = mid
        else:
            hi, best = mid, regs
    return best


def _rings_info(obj: GraspObject) -> tuple[dict, ...]:
    return tuple(
        {"ring": r.index, "polygon": r.polygon, "kind": r.kind, "length": r.length}
        for r in obj.rings
    )


def claimed(prep: Prepared, found: Found) -> tuple[BoundaryInterval, ...]:
    """The stretches of boundary the optimum's rectangle covers, before the inset.

    What a next grasp site must not overlap (:func:`icropt.top_icrs`): the
    returned regions lie inside them, and excluding the regions themselves would
    leave slivers as thin as the inset between them and the optimum.
    """
    if found.optimum is None:
        return ()
    opt, sp = found.optimum, found.space
    a, b, c, d = opt.cell_range
    s0, t0, s1, t1 = (float(x) for x in opt.local)
    out = []
    for ring_index, col, lo, hi, span in (
        (found.pair[0], a, s0, s1, sp.col_span(np.array([a]), np.array([b]))[0]),
        (found.pair[1], c, t0, t1, sp.row_span(np.array([c]), np.array([d]))[0]),
    ):
        ring = prep.solver_obj.rings[ring_index]
        start = float(np.mod(ring.arc[col % ring.n] + lo, ring.length))
        out.append(BoundaryInterval(ring.index, start, float(span + hi - lo)))
    return tuple(out)


def _trimmed(obj: GraspObject, reg: ContactRegion, delta: float) -> ContactRegion:
    """``reg`` shortened by ``delta`` at each end (``delta`` at least an ulp of its end)."""
    ring = obj.rings[reg.ring]
    start = reg.start + delta
    length = reg.length - 2.0 * delta
    pts = obj.to_input(ring.path(start, length))
    return ContactRegion(
        ring=reg.ring, start=float(start), length=float(length), points=pts,
        edges=ring.input_edges(start, length), normals=reg.normals,
    )  # fmt: skip


def _value(criterion: str, reg1: ContactRegion, reg2: ContactRegion) -> float:
    la, lb = reg1.length, reg2.length
    return la * lb if criterion == "area" else min(la, lb)


def _capped(obj: GraspObject, criterion: str, reg1, reg2, cap: float):
    """The regions shortened, both by the same least amount, until their value is at
    most ``cap`` (:func:`icropt.top_icrs`: an alternative whose exact value equals an
    earlier one's may come out a few ulps above it)."""
    value = _value(criterion, reg1, reg2)
    excess = value - cap
    total = reg1.length + reg2.length if criterion == "area" else 1.0
    delta = max(
        excess / (2.0 * total),
        float(np.spacing(max(abs(reg1.start) + reg1.length, abs(reg2.start) + reg2.length))),
    )
    while True:
        r1, r2 = _trimmed(obj, reg1, delta), _trimmed(obj, reg2, delta)
        if _value(criterion, r1, r2) <= cap:
            return r1, r2
        delta *= 2.0


def build_result(
    prep: Prepared, options: Options, found: Found, t_start: float, cap: float | None = None
) -> ICR:
    """Stage 4: regions, certificate and the result.

    Each side of the optimal rectangle is moved inwards (:func:`_inset`) so that
    every contact pair of the returned regions is strictly force closure, and
    the value is that of the returned regions. With ``cap``, regions whose value
    would exceed it are shortened, both by the same least amount, until it does
    not (the alternatives of :func:`icropt.top_icrs`, exact to rounding, never
    rise).
    """
    timings = {"geometry": prep.seconds, **found.timings}
    common = dict(
        criterion=options.criterion,
        half_angle_deg=options.half_angle_deg,
        mu=options.mu,
        mode=options.mode,
        geometry=prep.obj.geometry,
        rings=_rings_info(prep.obj),
        stats=found.stats,
        finger_radius=options.finger_radius,
        max_width=options.max_width,
        unreachable=prep.unreachable,
        excluded=prep.excluded,
    )
    opt, sp = found.optimum, found.space
    if opt is None:
        timings["certificate"] = 0.0
        timings["total"] = time.perf_counter() - t_start
        return ICR(value=0.0, regions=None, rectangle=None, timings=timings, **common)
    r1, r2 = found.pair
    a, b, c, d = opt.cell_range
    s0, t0, s1, t1 = (float(x) for x in opt.local)
    span_x = float(sp.col_span(np.array([a]), np.array([b]))[0])
    span_y = float(sp.row_span(np.array([c]), np.array([d]))[0])
    obj = prep.solver_obj
    L1, L2 = obj.rings[r1].length, obj.rings[r2].length
    floor = _coordinate_floor(prep.obj, options.alpha)
    pad1 = _inset(span_x + s1 - s0, 2 * L1, floor)
    pad2 = _inset(span_y + t1 - t0, 2 * L2, floor)
    reg1 = _region(obj, r1, a, s0, b, s1, span_x, pad1)
    reg2 = _region(obj, r2, c, t0, d, t1, span_y, pad2)
    inset_value = _value(options.criterion, reg1, reg2)
    if options.max_width is not None and _beyond(obj, reg1, reg2, options.max_width):
        reg1, reg2 = _within_width(
            options.max_width,
            lambda e: (
                _region(obj, r1, a, s0, b, s1, span_x, pad1 + e * (span_x + s1 - s0)),
                _region(obj, r2, c, t0, d, t1, span_y, pad2 + e * (span_y + t1 - t0)),
            ),
            lambda reg1, reg2: _beyond(obj, reg1, reg2, options.max_width),
        )
    kept = _value(options.criterion, reg1, reg2)  # below inset_value only if shrunk
    if r1 == r2 and reg2.start < reg1.start:
        # the fingers are interchangeable on one ring: report them in arc order
        reg1, reg2 = reg2, reg1
    if cap is not None and _value(options.criterion, reg1, reg2) > cap:
        reg1, reg2 = _capped(obj, options.criterion, reg1, reg2, cap)
    la, lb = reg1.length, reg2.length
    value = _value(options.criterion, reg1, reg2)
    cert = None
    t3 = time.perf_counter()
    if options.certify:
        from .certificates import certify

        cert = certify(sp, opt.cell_range, opt.value, options.criterion, opt.local)
        if kept < inset_value * (1 - CERTIFICATE_RTOL):
            # the value printed must be the one certified, up to the inset
            raise CertificateError(
                f"the regions of the width-limited optimum of cell range {cert.cell_range} "
                f"had to be shortened to keep every contact pair within "
                f"max_width={options.max_width:g}: they hold {kept:.12g}, the certified "
                f"optimum is {opt.value:.12g} (relative gap {1 - kept / inset_value:.2g} > "
                f"{CERTIFICATE_RTOL:g}); this is a bug: please report the input; "
                "certify=False returns the shortened regions unchecked"
            )
    timings["certificate"] = time.perf_counter() - t3
    timings["total"] = time.perf_counter() - t_start
    kind = "squeeze" if sp.kind_at(a, c) > 0 else "stretch"
    return ICR(
        value=float(value),
        regions=(reg1, reg2),
        rectangle=np.array([reg1.start, reg2.start, reg1.start + la, reg2.start + lb]),
        kind=kind,
        certificate=cert,
        timings=timings,
        **common,
    )


def solve(geometry, options: Options, excluded=()) -> ICR:
    """All four stages: the optimal ICR of ``geometry`` under ``options``."""
    t_start = time.perf_counter()
    prep = prepare(geometry, options, excluded)
    found = search(prep, options)
    return build_result(prep, options, found, t_start)
