"""The entry point :func:`three_finger_icr` and the re-check :func:`check_certificate`."""

from __future__ import annotations

import math
import time

import numpy as np

from .._checks import real_number
from .._messages import short_repr
from .._typing import ThreeFingerCriterion
from ..errors import ParameterError
from ..force_closure import friction_half_angle
from ..geometry import GraspObject, grasp_object, rotation_period
from ..options import Options
from ..pipeline import prepare, rings_info
from ..regions import coordinate_floor
from ..results import BoundaryInterval, ContactRegion
from ..tolerances import INSET_RTOL, SYMMETRY_RTOL
from ._certify import BoxCertificate, certify_box, context, replay
from ._pieces import piece_cubes
from ._result import ThreeFingerCertificate, ThreeFingerICR
from ._search import Search, branch_and_bound, domains

__all__ = ["three_finger_icr", "check_certificate", "CRITERIA", "FINAL_LEAVES"]

#: Objectives :func:`three_finger_icr` optimises.
CRITERIA = ("cube",)

#: Most leaves of the final certificate of the returned regions (per try).
FINAL_LEAVES = 50_000

#: Tries at certifying the returned cube, each with a ten times larger inset.
FINAL_TRIES = 4

#: The first try's inset of each end, relative to the side: the search's cube
#: may touch the boundary of the force-closure set, where no finite subdivision
#: certifies it.
FINAL_RTOL = 1e-5


#: Most leaves of the certificate of a piece LP's cube (per try, two tries: the
#: LP's cube may press against the force-closure set's boundary along a face,
#: where the corner-wrench test would need very many leaves).
PIECE_LEAVES = 4000

#: The first inset of the two-finger start, relative to its side: its two
#: regions touch the boundary of the two-finger graspable set along its sides.
INCUMBENT_RTOL = 1e-4


def check_parameters(gap_tol, time_limit, min_separation, finger_radius, criterion):
    """The search parameters of :func:`three_finger_icr`, validated.

    Returns ``(gap_tol, time_limit, min_separation, finger_radius)`` as floats
    (``time_limit`` None for no limit, ``finger_radius`` None for point
    fingers, 0 included); raises
    :class:`~icropt.errors.ParameterError` naming the first bad one.
    :func:`icropt.solve_many` checks its three-finger options with it too.
    """
    if not isinstance(criterion, str) or criterion not in CRITERIA:
        raise ParameterError(
            f"criterion must be one of {', '.join(CRITERIA)} (the shortest of the three "
            f"regions); got {criterion!r}"
        )
    g = real_number("gap_tol", gap_tol)
    if not (math.isfinite(g) and 0.0 < g < 1.0):
        raise ParameterError(f"gap_tol must lie in (0, 1); got {short_repr(gap_tol)}")
    tl = None
    if time_limit is not None:
        tl = real_number("time_limit", time_limit)
        if not (math.isfinite(tl) and tl > 0):
            raise ParameterError(
                f"time_limit must be a number of seconds > 0 or None; got {short_repr(time_limit)}"
            )
    sep = real_number("min_separation", min_separation)
    if not (math.isfinite(sep) and sep >= 0):
        raise ParameterError(f"min_separation must be a finite length >= 0; got {short_repr(sep)}")
    radius = None
    if finger_radius is not None:
        radius = real_number("finger_radius", finger_radius)
        if not (math.isfinite(radius) and radius >= 0):
            raise ParameterError(
                "finger_radius must be a finite length >= 0 or None; "
                f"got {short_repr(finger_radius)}"
            )
    return g, tl, sep, (radius or None)


def _incumbent(obj: GraspObject, alpha: float, sep: float, radius: float | None):
    """The two-finger square ICR with a free third finger, as a cube ``(rings, starts, t)``.

    Two contacts in force closure stay so whatever the third finger does, so
    the exact two-finger square optimum's side (trimmed to the longest stretch
    of allowed boundary left for the third finger, ``sep`` away from both) is a
    three-finger lower bound. None when there is no two-finger grasp.
    """
    from .. import allowed as allowed_sets
    from ..api import optimal_icr

    res = optimal_icr(
        obj, half_angle_deg=math.degrees(alpha), criterion="square", certify=False,
        finger_radius=radius,
    )  # fmt: skip
    if not res.found:
        return None
    r1, r2 = res.regions
    t = min(r1.length, r2.length)
    if r1.ring == r2.ring:
        L = obj.rings[r1.ring].length
        a, b = sorted([r1.start, r2.start])
        if min(b - a, a + L - b) - t < sep:
            return None
    if radius:
        from ..reach import reachable_intervals

        free = reachable_intervals(obj, radius)
    else:
        free = allowed_sets.whole(obj)
    taken = [BoundaryInterval(r.ring, r.start - sep, t + 2 * sep) for r in (r1, r2)]
    free = allowed_sets.subtract(obj, free, taken)
    stretches = allowed_sets.as_boundary_intervals(obj, free)
    if not stretches:
        return None
    third = max(stretches, key=lambda b: b.length)
    t = min(t, third.length, obj.rings[third.ring].length - sep)
    if t <= 0:
        return None
    fingers = sorted([(r1.ring, r1.start), (r2.ring, r2.start), (third.ring, third.start)])
    rings = np.array([f[0] for f in fingers])
    starts = np.array([f[1] for f in fingers], dtype=float)
    return rings, starts, float(t)


def _periods(obj: GraspObject) -> np.ndarray:
    """Arc length of each ring's rotation period (its length when it has none).

    A ring that a rotation of the plane carries onto itself, vertex ``k`` to
    ``k + p`` within :data:`~icropt.tolerances.SYMMETRY_RTOL` of the object's
    size (:func:`icropt.geometry.rotation_period`, blocked edges onto blocked
    edges), has the same force-closure grasps after every contact moves along
    it by the arc length of ``p`` edges.
    """
    out = []
    for ring in obj.rings:
        p = rotation_period(ring, SYMMETRY_RTOL * float(obj.scale))
        out.append(float(ring.arc[p]) if p < ring.n else float(ring.length))
    return np.array(out)


def _pad(t: float, L: float, floor: float, rtol: float = FINAL_RTOL) -> float:
    """How far each end of a region moves in at the first try: ``rtol`` of the
    side, at least the two-finger code's floors (four ulps of the arc lengths,
    the coordinate floor: ``docs/certificates.md``), at most an eighth of the side."""
    ulps = 4.0 * float(np.spacing(3.0 * L))
    return float(min(max(rtol * t, INSET_RTOL * t, ulps, floor), t / 8.0))


def _final(ctx, rings, starts, t, floor, rtol: float = FINAL_RTOL, tries: int = FINAL_TRIES,
           max_leaves: int = FINAL_LEAVES):  # fmt: skip
    """The returned cube, inset, certified from scratch; None when it cannot be."""
    lengths = np.array([ctx.bounds[r].length for r in rings])
    grow = 1.0
    for _ in range(tries):
        pad = _pad(t, float(lengths.max()), floor, rtol) * grow
        if 4 * pad >= t:
            return None
        cert = certify_box(ctx, rings, starts + pad, starts + t - pad, max_leaves=max_leaves)
        if cert is not None:
            return cert
        grow *= 10.0
    return None


def _share(t_start: float, deadline: float | None) -> float | None:
    """When the piece LPs must stop: a tenth of the time limit."""
    return None if deadline is None else t_start + 0.1 * (deadline - t_start)


def _in_domain(doms, rings, starts, t):
    """A cube ``(rings, starts, t)`` as ``(domain index, corner, side)``: the fingers
    sorted by ring and start, the side trimmed to the domain's constraints
    (order, separation); ``(None, None, 0)`` when no domain holds it."""
    order = np.lexsort((np.asarray(starts, dtype=float), np.asarray(rings)))
    r = np.asarray(rings)[order]
    for k, dom in enumerate(doms):
        if np.array_equal(dom.rings, r):
            corner = dom.wrap(np.asarray(starts, dtype=float)[order][None, :])
            return k, corner[0], float(min(t, dom.corner_bound(corner)[0]))
    return None, None, 0.0


def _side(cert: BoxCertificate) -> float:
    """The shortest certified interval."""
    return float(min(h - lo for lo, h in zip(cert.lo, cert.hi, strict=True)))


def _region(obj: GraspObject, ring_index: int, lo: float, hi: float) -> ContactRegion:
    ring = obj.rings[ring_index]
    L = ring.length
    start = float(np.mod(lo, L))
    length = float(hi - lo)
    pts = obj.to_input(ring.path(start, length))
    edges = ring.input_edges(start, length)
    normals = np.stack([ring.point_at(lo)[1][0], ring.point_at(np.nextafter(hi, -np.inf))[1][0]])
    return ContactRegion(
        ring=ring.index, start=start, length=length, points=pts, edges=edges, normals=normals
    )


def three_finger_icr(
    geometry,
    half_angle_deg: float | None = None,
    *,
    mu: float | None = None,
    criterion: ThreeFingerCriterion = "cube",
    gap_tol: float = 0.02,
    time_limit: float | None = None,
    min_separation: float = 0.0,
    finger_radius: float | None = None,
) -> ThreeFingerICR:
    """Three-finger independent contact regions: certified, with an upper bound on the optimum.

    Three boundary intervals, one per finger, on any rings of the object, each
    allowed to run across vertices, such that every triple of contacts (one
    from each interval) is a force-closure grasp with frictional point
    contacts, as long as possible: the shortest of the three is maximised.

    Parameters
    ----------
    geometry : shapely (Multi)Polygon, str, dict, (N, 2) array_like, os.PathLike or GraspObject
        The object, in any form :func:`icropt.optimal_icr` accepts.
    half_angle_deg : float, optional
        Friction-cone half-angle in degrees, in [0, 90). Default 20.
    mu : float, optional
        Friction coefficient ``tan(half_angle)``, instead of ``half_angle_deg``.
    criterion : {"cube"}
        The shortest of the three regions (the side of a cube in the space of
        contact triples).
    gap_tol : float
        Stop once ``upper - lower <= gap_tol * upper``, in (0, 1).
    time_limit : float, optional
        Stop after about this many seconds (the result then says
        ``status="time_limit"`` and gives the bounds reached).
    min_separation : float
        Least distance along the boundary between two regions on one ring
        (a finger's width); 0: they may touch.
    finger_radius : float, optional
        Disc fingertips of this radius: contacts only where such a disc
        touches the boundary from outside (as :func:`icropt.optimal_icr`).

    Returns
    -------
    ThreeFingerICR
        ``lower`` (certified: the regions' common length), ``upper`` (no ICR
        is longer), ``gap``, ``rel_gap``, ``status``, the three regions and
        their certificate.

    Raises
    ------
    icropt.errors.InputError
        For an unreadable or invalid object.
    icropt.errors.ParameterError
        For an option out of range (the message names it).
    icropt.errors.TooLargeError
        When the object has too many rings for the search.

    Notes
    -----
    Branch and bound over the corners of cubes of regions, from the exact
    two-finger square ICR with a free third finger or, on objects of few
    edges, the best cube of one edge triple's corner LP; boxes of contact triples
    are certified by the decoupled corner-wrench test with adaptive splits,
    and the upper bound comes from contact triples that are surely not force
    closure (``docs/three-finger.md``). The value is a certified lower bound
    within the reported gap of the optimum, not the exact optimum. Time and
    memory depend on the object's shape more than on its vertex count; see
    the benchmark in ``docs/three-finger.md``.

    References
    ----------
    .. [1] T. Phoka et al., "Planning optimal independent contact regions for
       two-fingered force-closure grasp of a polygon", 2007 (the two-finger
       start and the arc-length configuration space).
    .. [2] B. Mishra, J. Schwartz, M. Sharir, "On the existence and synthesis
       of multifinger positive grips", Algorithmica 2(4), 1987 (force closure
       as the positive span of the wrenches).

    Examples
    --------
    >>> import icropt
    >>> res = icropt.three_finger_icr(icropt.shapes.rectangle(2, 1), 20, time_limit=1)
    >>> res.found, len(res.regions), res.lower > 0.5, res.upper >= res.lower
    (True, 3, True, True)
    """
    t_start = time.perf_counter()
    alpha = friction_half_angle(half_angle_deg, mu)
    gap, tl, sep, radius = check_parameters(
        gap_tol, time_limit, min_separation, finger_radius, criterion
    )
    prep = prepare(geometry, Options(alpha=alpha, finger_radius=radius))
    obj, solver_obj = prep.obj, prep.solver_obj
    deadline = None if tl is None else t_start + tl
    timings = {"geometry": prep.seconds}
    common = dict(
        criterion=criterion,
        half_angle_deg=math.degrees(alpha),
        mu=math.tan(alpha),
        gap_tol=gap,
        time_limit=tl,
        min_separation=sep,
        finger_radius=radius,
        unreachable=prep.unreachable,
        geometry=obj.geometry,
        rings=rings_info(obj),
    )
    if alpha == 0.0 or all(r.blocked.all() for r in solver_obj.rings):
        # three frictionless contacts give three wrenches, and R^3 needs four;
        # a fingertip that reaches no boundary touches nothing
        timings["total"] = time.perf_counter() - t_start
        return ThreeFingerICR(
            lower=0.0, upper=0.0, gap=0.0, rel_gap=0.0, status="no force-closure grasp",
            regions=None, timings=timings, **common,
        )  # fmt: skip
    t1 = time.perf_counter()
    inc = _incumbent(obj, alpha, sep, radius)
    timings["two_finger"] = time.perf_counter() - t1
    ctx = context(solver_obj, alpha)
    floor = coordinate_floor(obj, alpha)
    best = None  # (rings, starts, t, certificate)
    if inc is not None:
        rings, starts, t = inc
        # the two-finger regions touch G's boundary: a larger first inset
        cert = _final(ctx, rings, starts, t, floor, INCUMBENT_RTOL)
        if cert is not None:
            best = (rings, starts, t, cert)
    doms = domains(np.array([r.length for r in solver_obj.rings]), sep, _periods(solver_obj))
    t2 = time.perf_counter()
    timings["two_finger_certificate"] = t2 - t1 - timings["two_finger"]
    incumbent = 0.0 if best is None else _side(best[3])
    # the corner LP of each piece: a better start where an edge is longer than the best cube
    n_pieces = 0
    for rings, starts, t in piece_cubes(ctx, incumbent, _share(t_start, deadline)):
        k, corner, t = _in_domain(doms, rings, starts, t)
        if k is None or t <= incumbent:
            continue
        cert = _final(ctx, doms[k].rings, corner, t, floor, tries=2, max_leaves=PIECE_LEAVES)
        if cert is not None and _side(cert) > incumbent:
            best = (doms[k].rings, corner, t, cert)
            incumbent = _side(cert)
            n_pieces += 1
            break
    t3 = time.perf_counter()
    timings["pieces"] = t3 - t2
    search: Search = branch_and_bound(ctx, doms, incumbent, gap, deadline, t_start)
    t4 = time.perf_counter()
    timings["search"] = t4 - t3
    if search.best is not None:
        k, corner, t = search.best
        cert = _final(ctx, doms[k].rings, corner, t, floor)
        if cert is not None:
            best = (doms[k].rings, corner, t, cert)
    timings["certificate"] = time.perf_counter() - t4
    lower = 0.0 if best is None else _side(best[3])
    upper = max(search.upper, lower)
    status = search.status
    if lower == 0.0 and status == "gap_tol reached":
        status = "no force-closure grasp"
    regions = certificate = None
    if best is not None:
        bc: BoxCertificate = best[3]
        regions = tuple(
            _region(obj, int(r), lo, hi) for r, lo, hi in zip(bc.rings, bc.lo, bc.hi, strict=True)
        )
        certificate = ThreeFingerCertificate(
            rings=bc.rings, lo=bc.lo, hi=bc.hi, splits=bc.splits, up=bc.up, down=bc.down,
            half_angle_deg=math.degrees(alpha),
        )  # fmt: skip
    timings["total"] = time.perf_counter() - t_start
    stats = {
        "n_vertices": obj.n_vertices,
        "n_rings": len(obj.rings),
        **search.stats,
        "n_piece_starts": n_pieces,
        "n_certificate_leaves": 0 if certificate is None else certificate.n_leaves,
    }
    g = upper - lower
    return ThreeFingerICR(
        lower=float(lower),
        upper=float(upper),
        gap=float(g),
        rel_gap=float(g / upper) if upper > 0 else 0.0,
        status=status,
        regions=regions,
        certificate=certificate,
        incumbent=float(incumbent),
        timings=timings,
        stats=stats,
        history=tuple(search.history),
        **common,
    )


def check_certificate(res: ThreeFingerICR) -> bool:
    """Re-check a result's certificate from its object alone.

    Rebuilds the object from ``res.geometry`` (with the fingertip radius's
    allowed boundary), replays the certificate's subdivision and checks every
    leaf's two triples, and that the regions are the certified intervals.

    Returns
    -------
    bool
        True when every contact triple of the three regions is proved force
        closure; False for a result without regions.
    """
    if res.certificate is None or res.regions is None:
        return False
    alpha = math.radians(res.certificate.half_angle_deg)
    prep = prepare(
        grasp_object(res.geometry), Options(alpha=alpha, finger_radius=res.finger_radius)
    )
    ctx = context(prep.solver_obj, alpha)
    c = res.certificate
    for reg, r, lo, hi in zip(res.regions, c.rings, c.lo, c.hi, strict=True):
        L = prep.obj.rings[r].length
        if reg.ring != r or reg.length != hi - lo or reg.start != float(np.mod(lo, L)):
            return False
    return replay(ctx, c)
