"""From the optimum's rectangle to the two contact regions on the boundary.

A rectangle ``[x0, x1] x [y0, y1]`` of the configuration space is a pair of
boundary intervals: finger 1 anywhere in ``[x0, x1]`` of its ring's arc
length, finger 2 anywhere in ``[y0, y1]`` of its own. The exact optimum
touches the boundary of G, so each side is moved inwards a little
(:func:`inset`, at least what survives rounding the points,
:func:`coordinate_floor`) before the regions are made (:func:`contact_region`);
with a gripper's width limit the regions are shrunk, by bisection, until
every contact pair is within the opening (:func:`within_width`); the
alternatives of :func:`icropt.top_icrs` are capped at an earlier value
(:func:`capped`). ``docs/algorithms.md``, "From the rectangle to the
regions".
"""

from __future__ import annotations

import numpy as np

from .errors import SolverError
from .geometry import GraspObject
from .results import ContactRegion
from .tolerances import INSET_RTOL, WIDTH_ULPS

__all__ = [
    "inset",
    "coordinate_floor",
    "contact_region",
    "regions_value",
    "widest",
    "regions_beyond",
    "points_beyond",
    "within_width",
    "trimmed",
    "capped",
    "MAX_WIDTH_SHRINK",
    "WIDTH_SHRINK_STEPS",
]


def inset(side: float, arc: float, floor: float = 0.0) -> float:
    """How far each end of a side moves inwards.

    A relative :data:`~icropt.tolerances.INSET_RTOL` of the side, at least
    four ulps of the arc lengths ``arc`` where it ends (so that its ends,
    rounded to arc lengths, still lie strictly inside the exact optimum) and
    at least ``floor`` (:func:`coordinate_floor`); at most an eighth of the
    side.
    """
    ulps = 4.0 * float(np.spacing(max(abs(arc), 1e-300)))
    return float(min(max(INSET_RTOL * side, ulps, floor), side / 8.0))


def coordinate_floor(obj: GraspObject, alpha: float) -> float:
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


def contact_region(obj: GraspObject, ring_index: int, col: int, s0: float, col_end: int, s1: float,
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


def widest(reg1: ContactRegion, reg2: ContactRegion) -> float:
    """Largest distance between a contact of one region and one of the other."""
    d = reg1.points[:, None, :] - reg2.points[None, :, :]
    return float(np.hypot(d[..., 0], d[..., 1]).max())


def regions_beyond(
    obj: GraspObject, reg1: ContactRegion, reg2: ContactRegion, width: float
) -> bool:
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
    return points_beyond(p, q, width)


def points_beyond(p: np.ndarray, q: np.ndarray, width: float) -> bool:
    """Whether some point of ``p`` (k, 2) is more than ``width`` (and
    :data:`WIDTH_ULPS` ulps of the coordinates) from some point of ``q`` (m, 2)."""
    from .width import beyond_width

    big = max(float(np.abs(p).max()), float(np.abs(q).max()))
    slack = WIDTH_ULPS * float(np.spacing(big))
    return bool(beyond_width(p[:, None, :], q[None, :, :], width + slack).any())


#: Most a side may shrink (a fraction at each end) to bring the regions within the
#: width limit when the width programs' rounding leaves them just beyond it.
MAX_WIDTH_SHRINK = 0.25
#: Bisection steps of that shrink (its excess over the least one is below 2^-60).
WIDTH_SHRINK_STEPS = 60


def within_width(max_width: float, regions_at, beyond=None):
    """The regions ``regions_at(e)`` for the least shrink ``e`` that keeps every
    contact pair within ``max_width``, by bisection (the regions are nested, so
    their widest pair shrinks with ``e``). ``beyond(reg1, reg2)`` says whether
    a pair is beyond the limit; by default on the regions' own points
    (:func:`points_beyond`).

    Raises
    ------
    icropt.errors.SolverError
        When even :data:`MAX_WIDTH_SHRINK` does not suffice: the width
        programs' answer is far from feasible.
    """
    if beyond is None:

        def beyond(reg1, reg2):
            return points_beyond(reg1.points, reg2.points, max_width)

    lo, hi = 0.0, MAX_WIDTH_SHRINK
    best = regions_at(hi)
    if beyond(*best):
        raise SolverError(
            "the width programs (Clarabel) left the regions of the width-limited optimum "
            f"{widest(*best) - max_width:.3g} beyond max_width={max_width:g} even when "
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


def trimmed(obj: GraspObject, reg: ContactRegion, delta: float) -> ContactRegion:
    """``reg`` shortened by ``delta`` at each end (``delta`` at least an ulp of its end)."""
    ring = obj.rings[reg.ring]
    start = reg.start + delta
    length = reg.length - 2.0 * delta
    pts = obj.to_input(ring.path(start, length))
    return ContactRegion(
        ring=reg.ring, start=float(start), length=float(length), points=pts,
        edges=ring.input_edges(start, length), normals=reg.normals,
    )  # fmt: skip


def regions_value(criterion: str, reg1: ContactRegion, reg2: ContactRegion) -> float:
    """The criterion's value of two regions: the product of their lengths (area) or the
    shorter length (square)."""
    la, lb = reg1.length, reg2.length
    return la * lb if criterion == "area" else min(la, lb)


def capped(obj: GraspObject, criterion: str, reg1, reg2, cap: float):
    """The regions shortened, both by the same least amount, until their value is at
    most ``cap`` (:func:`icropt.top_icrs`: an alternative whose exact value equals an
    earlier one's may come out a few ulps above it)."""
    value = regions_value(criterion, reg1, reg2)
    excess = value - cap
    total = reg1.length + reg2.length if criterion == "area" else 1.0
    delta = max(
        excess / (2.0 * total),
        float(np.spacing(max(abs(reg1.start) + reg1.length, abs(reg2.start) + reg2.length))),
    )
    while True:
        r1, r2 = trimmed(obj, reg1, delta), trimmed(obj, reg2, delta)
        if regions_value(criterion, r1, r2) <= cap:
            return r1, r2
        delta *= 2.0
