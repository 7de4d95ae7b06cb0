"""The solve, as named stages shared by every entry point.

:func:`icropt.optimal_icr`, :func:`icropt.top_icrs` and the batch runner all
go through the same four stages, in one direction:

1. :func:`check_options` -- every option checked once, into a frozen
   :class:`Options` (both in :mod:`icropt.options`, re-exported here);
2. :func:`prepare` -- the object (rings), the boundary a finger may touch
   (fingertip radius, regions taken by earlier alternatives) and the size guard;
3. :func:`search` -- for each ring pair, best first (ordered and skipped by the
   bounds of :mod:`icropt.two_finger.bounds`): the pieces G_ij
   (:mod:`icropt.cells`), the extended configuration space (:mod:`icropt.cspace`)
   and the exact optimiser (:mod:`icropt.two_finger`);
4. :func:`build_result` -- the regions on the boundary (:mod:`icropt.regions`),
   the certificate (:mod:`icropt.certificates`), the :class:`~icropt.results.ICR`.

This module holds only the stages and their records; each step's work is in
the module named above.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from . import allowed as allowed_sets
from .cells import graspable_cells
from .cspace import ConfigurationSpace, configuration_space
from .errors import CertificateError, ParameterError, TooLargeError
from .force_closure.half_planes import count_candidate_pairs
from .geometry import GraspObject, grasp_object
from .memory import solver_memory
from .options import Options, check_options
from .regions import (
    capped,
    contact_region,
    coordinate_floor,
    inset,
    regions_beyond,
    regions_value,
    within_width,
)
from .results import ICR, BoundaryInterval
from .tolerances import CERTIFICATE_RTOL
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
    "claimed",
    "rings_info",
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


def rings_info(obj: GraspObject) -> tuple[dict, ...]:
    """Each ring's index, polygon, kind and length: the ``rings`` of a result."""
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


def build_result(
    prep: Prepared, options: Options, found: Found, t_start: float, cap: float | None = None
) -> ICR:
    """Stage 4: regions, certificate and the result.

    Each side of the optimal rectangle is moved inwards (:func:`inset`) so that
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
        rings=rings_info(prep.obj),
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
    floor = coordinate_floor(prep.obj, options.alpha)
    pad1 = inset(span_x + s1 - s0, 2 * L1, floor)
    pad2 = inset(span_y + t1 - t0, 2 * L2, floor)
    reg1 = contact_region(obj, r1, a, s0, b, s1, span_x, pad1)
    reg2 = contact_region(obj, r2, c, t0, d, t1, span_y, pad2)
    inset_value = regions_value(options.criterion, reg1, reg2)
    if options.max_width is not None and regions_beyond(obj, reg1, reg2, options.max_width):
        reg1, reg2 = within_width(
            options.max_width,
            lambda e: (
                contact_region(obj, r1, a, s0, b, s1, span_x, pad1 + e * (span_x + s1 - s0)),
                contact_region(obj, r2, c, t0, d, t1, span_y, pad2 + e * (span_y + t1 - t0)),
            ),
            lambda reg1, reg2: regions_beyond(obj, reg1, reg2, options.max_width),
        )
    kept = regions_value(options.criterion, reg1, reg2)  # below inset_value only if shrunk
    if r1 == r2 and reg2.start < reg1.start:
        # the fingers are interchangeable on one ring: report them in arc order
        reg1, reg2 = reg2, reg1
    if cap is not None and regions_value(options.criterion, reg1, reg2) > cap:
        reg1, reg2 = capped(obj, options.criterion, reg1, reg2, cap)
    la, lb = reg1.length, reg2.length
    value = regions_value(options.criterion, reg1, reg2)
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
