"""Drawn outlines under affine maps, flattened within a tolerance (the SVG and DXF readers).

A drawing's element is an :class:`Element`: subpaths in the element's own
(local) coordinates, and the affine map from them to the reader's output
frame. A subpath is a list of end points and :class:`Curve` pieces (their
interior). Curves are exact under the map: a Bézier curve maps to the Bézier
curve of the mapped control points, and an ellipse arc ``c + u cos t + w sin t``
to ``Mc + Mu cos t + Mw sin t`` (whatever the map does to its axes: skew,
mirror, scale). So the local curve is sampled at parameters chosen for the
*mapped* curve, and the samples are mapped: every vertex lies on the mapped
curve, and every chord within the tolerance of it.

The chord count of each curve is known before any point is made
(:func:`set_chords`), so flattening is refused from the count, not after
running out of memory.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import GeometryError, NonFiniteError, NotPolygonalError, ParameterError, TooLargeError
from ..tolerances import MAX_EXTENT

__all__ = ["Curve", "Element", "arc", "bounds", "flatten", "tolerance"]

MIN_FLATTEN_RTOL = 1e-12
"""Smallest flattening tolerance, as a fraction of the drawing's diagonal:
below it chords differ from the curve by less than double precision resolves."""

#: Largest parametric step of an arc chord (a quarter turn), whatever the tolerance.
_MAX_ARC_STEP = math.pi / 2


@dataclass
class Curve:
    """A curve piece in local coordinates; ``n`` chords (``n - 1`` interior samples).

    ``kind`` is ``"bezier"`` (``data = (control_points,)``, a ``(k, d)`` array
    from start to end) or ``"arc"`` (``data = (centre, u, w, t0, sweep)``: the
    points ``centre + u cos t + w sin t`` for t from ``t0`` to ``t0 + sweep``).
    """

    kind: str
    data: tuple
    n: int = 1


@dataclass
class Element:
    """One drawn element: its subpaths in local coordinates and its map to the output frame.

    ``matrix`` is ``(2, d + 1)``: output ``(x, y) = matrix[:, :d] @ p + matrix[:, d]``
    for a local point ``p`` of ``d`` coordinates.
    """

    name: str
    tag: str
    matrix: np.ndarray
    subpaths: list[list] = field(default_factory=list)


def arc(centre: np.ndarray, u: np.ndarray, w: np.ndarray, start: np.ndarray, sweep: float) -> Curve:
    """The arc of ``centre + u cos t + w sin t`` (``u``, ``w`` orthogonal) from ``start``."""
    rel = start - centre
    t0 = math.atan2(float(rel @ w) / float(w @ w), float(rel @ u) / float(u @ u))
    return Curve("arc", (centre, u, w, t0, sweep))


def _ceil(x: float) -> int:
    """``ceil(x)``, at least 1, saturating instead of overflowing on a huge count."""
    if not x < 2**62:
        return 2**62
    return max(1, math.ceil(x))


def set_chords(element: Element, tol: float) -> int:
    """Give every curve of ``element`` its chord count for ``tol``; return its vertex count.

    Notes
    -----
    A Bézier curve of degree k with mapped control points ``P_i`` gets
    ``ceil(sqrt(M / (8 tol)))`` chords, ``M = k (k - 1) max |P_i - 2 P_i+1 + P_i+2|``
    bounding its second derivative; an arc of a mapped ellipse with largest
    radius r gets chords of parametric angle at most ``sqrt(8 tol / r)``. Both
    follow from a chord's distance to a curve being at most ``h^2 / 8`` times
    the curve's largest second derivative over a step h.
    """
    d = element.matrix.shape[1] - 1
    lin = element.matrix[:, :d]
    total = 0
    for sub in element.subpaths:
        for item in sub:
            if not isinstance(item, Curve):
                total += 1
                continue
            if item.kind == "bezier":
                (c,) = item.data
                mapped = c @ lin.T
                second = mapped[2:] - 2 * mapped[1:-1] + mapped[:-2]
                k = len(c) - 1
                bound = k * (k - 1) * float(np.max(np.hypot(*second.T))) if k > 1 else 0.0
                item.n = _ceil(math.sqrt(bound / (8 * tol)))
            else:
                _, u, w, _, sweep = item.data
                radius = float(np.linalg.svd(lin @ np.column_stack([u, w]), compute_uv=False)[0])
                step = min(math.sqrt(8 * tol / radius), _MAX_ARC_STEP) if radius > 0 else math.inf
                item.n = _ceil(abs(sweep) / step)
            total += item.n - 1
        total += 1  # the closing vertex
    return total


def sample(sub: list) -> np.ndarray:
    """The local points of one subpath: its end points and each curve's interior samples."""
    out: list[np.ndarray] = []
    ends: list = []
    for item in sub:
        if not isinstance(item, Curve):
            ends.append(item)
            continue
        if ends:
            out.append(np.array(ends, dtype=float))
            ends = []
        if item.n <= 1:
            continue
        t = np.arange(1, item.n) / item.n
        if item.kind == "bezier":
            (c,) = item.data
            k = len(c) - 1
            basis = np.stack(
                [math.comb(k, i) * t**i * (1 - t) ** (k - i) for i in range(k + 1)], axis=1
            )
            out.append(basis @ c)
        else:
            centre, u, w, t0, sweep = item.data
            a = t0 + sweep * t
            out.append(centre + np.outer(np.cos(a), u) + np.outer(np.sin(a), w))
    if ends:
        out.append(np.array(ends, dtype=float))
    return np.concatenate(out) if out else np.empty((0, 0))


def _hull_points(sub: list) -> list[np.ndarray]:
    """Local points whose hull holds the subpath (end and control points, ellipse boxes)."""
    pts: list[np.ndarray] = []
    for item in sub:
        if not isinstance(item, Curve):
            pts.append(np.array([item], dtype=float))
        elif item.kind == "bezier":
            pts.append(item.data[0])
        else:
            centre, u, w = item.data[:3]
            pts.append(centre + np.array([u + w, u - w, -u + w, -u - w]))
    return pts


def bounds(elements: list[Element]) -> float:
    """The diagonal of the elements' bounding box in the output frame.

    Raises
    ------
    icropt.errors.NonFiniteError
        A coordinate overflows once mapped (naming the element).
    icropt.errors.GeometryError
        A coordinate lies beyond :data:`~icropt.tolerances.MAX_EXTENT`.
    icropt.errors.NotPolygonalError
        No element has a point.
    """
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for e in elements:
        pts = [p for sub in e.subpaths for p in _hull_points(sub)]
        if not pts:
            continue
        d = e.matrix.shape[1] - 1
        local = np.concatenate(pts)
        with np.errstate(all="ignore"):
            out = local @ e.matrix[:, :d].T + e.matrix[:, d]
        if not np.all(np.isfinite(out)):
            raise NonFiniteError(f"{e.name} has a coordinate that overflows once transformed")
        far = np.abs(out).max(axis=1)
        if far.max() > MAX_EXTENT:
            i = int(np.argmax(far))
            raise GeometryError(
                f"{e.name} reaches ({out[i, 0]:.3g}, {out[i, 1]:.3g}) once transformed, beyond "
                f"the largest coordinate icropt supports ({MAX_EXTENT:g})"
            )
        lo, hi = np.minimum(lo, out.min(axis=0)), np.maximum(hi, out.max(axis=0))
    if not np.all(hi >= lo):
        raise NotPolygonalError("no closed outline with an area was found")
    return float(np.hypot(*(hi - lo)))


def tolerance(given: float | None, diagonal: float, default_rtol: float, units: str) -> float:
    """The flattening tolerance: ``given``, or ``default_rtol`` times the diagonal.

    Raises
    ------
    icropt.errors.ParameterError
        ``given`` below :data:`MIN_FLATTEN_RTOL` times the diagonal.
    icropt.errors.NotPolygonalError
        No tolerance given and the drawing has no extent.
    """
    if given is None:
        if not diagonal > 0:
            raise NotPolygonalError("the drawing has no extent (every outline is a point)")
        return default_rtol * diagonal
    if given < MIN_FLATTEN_RTOL * diagonal:
        raise ParameterError(
            f"flatten_tolerance {given:g} is below what double precision resolves in this "
            f"drawing ({MIN_FLATTEN_RTOL:g} times its diagonal {diagonal:.6g}, that is "
            f"{MIN_FLATTEN_RTOL * diagonal:.3g} {units}); give a larger one"
        )
    return given


def flatten(
    elements: list[Element],
    tol: float,
    *,
    max_vertices: int | None,
    given: bool,
    what: str,
    units: str,
) -> tuple[list[np.ndarray], list[str], list[str]]:
    """Flatten every element within ``tol``: ``(rings, ring names, tags of elements without area)``.

    Each subpath of three points or more is one ring, in the output frame.
    The vertices are counted before they are made: past ``max_vertices`` a
    :class:`~icropt.errors.ParameterError` naming ``flatten_tolerance`` when
    it was ``given``, else a :class:`~icropt.errors.TooLargeError` (``what``
    names the drawing in the message, ``units`` the tolerance's unit).
    """
    rings, names, empty = [], [], []
    total = 0
    for e in elements:
        total += set_chords(e, tol)
        if max_vertices is not None and total > max_vertices:
            many = (
                f"about {total:.3g} vertices once its curves are flattened to within "
                f"{tol:.3g} {units}, more than icropt reads ({max_vertices})"
            )
            if given:
                raise ParameterError(f"flatten_tolerance {tol:g}: the {what} would have {many}")
            raise TooLargeError(f"the {what} has {many}; simplify the drawing first")
        d = e.matrix.shape[1] - 1
        before = len(rings)
        for k, sub in enumerate(e.subpaths):
            local = sample(sub)
            if len(local) < 3:
                continue
            rings.append(local @ e.matrix[:, :d].T + e.matrix[:, d])
            names.append(f"{e.name} subpath {k}" if len(e.subpaths) > 1 else e.name)
        if len(rings) == before:
            empty.append(e.tag)
    return rings, names, empty
