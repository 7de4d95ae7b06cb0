"""Seeded shape families for the benchmarks: the outlines users bring.

Every generator takes a size ``n`` (the number of vertices wanted, or an
equivalent size) and a ``seed``, and returns a valid shapely ``Polygon``;
the same arguments always give the same polygon, to the last bit.

=================  ==========================================================
family             what it is
=================  ==========================================================
``circle``         regular n-gon (``icropt.shapes.ellipse(n, 1, 1)``)
``ellipse-A``      ellipse of aspect A = 1.05 ... 3 (``shapes.ellipse(n, A, 1)``)
``superellipse-P`` ``|x/2|^P + |y|^P = 1``, P = 2.5, 4, 8 (``shapes.superellipse``)
``star``           random star polygon (``icropt.shapes.star(n, seed)``)
``blob``           smooth random blob, ``r = 1 + sum_k a_k cos(k t + phi_k)``
``pixel``          raw pixel silhouette of a blob: the mask traced along pixel
                   edges, every collinear lattice vertex kept
``comb``           a base with many thin teeth of seeded lengths
``plate``          a square plate with m x m small square holes
``lbracket``       filleted L-bracket: an L-shaped line string buffered (round
                   caps, a round outer corner, a sharp inner one)
``tbracket``       filleted T-bracket: a T of two line strings buffered
``stadium``        a slot: one segment buffered (two half-discs, two sides)
``slotted-plate``  a rounded rectangle with two stadium-shaped slots
``roundrect``      a rectangle with rounded corners (a box buffered)
``bracket-holes``  the L-bracket with two round bolt holes
``circle-jit1e-9`` regular n-gon with seeded relative radial noise of 1e-9
``circle-jit1e-6`` the same with noise of 1e-6
``circle-uneven``  circle sampled at unevenly spaced angles
``regular-moved``  regular n-gon with one vertex moved out by 0.2 / n
=================  ==========================================================

The filleted families are CAD outlines as shapely buffers make them: long
straight edges joined by circular arcs of many short edges (shapely's
``quad_segs`` chosen for about n vertices in all); they are neither seeded
nor shifted (every seed gives the same polygon). The near-symmetric circles
are regular polygons just off exact symmetry (the symmetry shortcut of the
optimiser does not apply); their seed selects the noise.

For the analytic families (circle, ellipses, superellipses) seed 0 is exactly
the :mod:`icropt.shapes` polygon; another seed shifts the vertices along the
curve by a seeded fraction of one step (the same curve, other vertices).

Run ``python benchmarks/families.py`` to print the vertex counts of every
family at the benchmark sizes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

import numpy as np
from scipy import ndimage
from shapely.geometry import LineString, MultiLineString, Point, Polygon, box

from icropt import shapes

__all__ = [
    "Family",
    "FAMILIES",
    "SIZES",
    "ELLIPSE_ASPECTS",
    "SUPERELLIPSE_EXPONENTS",
    "circle",
    "ellipse",
    "superellipse",
    "star",
    "blob",
    "blob_radius",
    "pixel",
    "pixel_mask",
    "trace_mask",
    "comb",
    "plate",
    "lbracket",
    "tbracket",
    "stadium",
    "slotted_plate",
    "roundrect",
    "bracket_holes",
    "circle_jitter",
    "circle_uneven",
    "regular_moved",
    "family",
    "make",
]

#: Vertex counts of the size sweep.
SIZES = (250, 500, 1000, 2000, 4000)
#: Aspects b / a of the ellipse families.
ELLIPSE_ASPECTS = (1.05, 1.1, 1.2, 1.4, 1.5, 1.6, 1.8, 2.0, 3.0)
#: Exponents of the superellipse families.
SUPERELLIPSE_EXPONENTS = (2.5, 4.0, 8.0)
#: Harmonics of the blobs and their largest amplitude.
BLOB_HARMONICS = (2, 3, 4, 5, 6)
BLOB_AMPLITUDE = 0.12
#: Pixel boundary edges per pixel of the mask's side (measured; only a first guess).
_PIXEL_EDGES_PER_SIDE = 2.6


# ----------------------------------------------------------------------- analytic


def _phase(n: int, seed: int) -> np.ndarray:
    """Parametric angles of n vertices, shifted by a seeded fraction of a step."""
    shift = 0.0 if seed == 0 else float(np.random.default_rng(seed).uniform(0.0, 1.0))
    return 2 * np.pi * (np.arange(n) + shift) / n


def _check_n(n: int, least: int = 3) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < least:
        raise ValueError(f"n must be an integer >= {least}; got {n!r}")
    return int(n)


def circle(n: int, seed: int = 0) -> Polygon:
    """Regular n-gon inscribed in the unit circle.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    seed : int
        0 gives ``icropt.shapes.ellipse(n, 1, 1)``; other seeds rotate the
        vertices by a seeded fraction of one step.

    Returns
    -------
    shapely.Polygon
    """
    return ellipse(n, seed, 1.0)


def ellipse(n: int, seed: int = 0, aspect: float = 2.0) -> Polygon:
    """Ellipse with semi-axes ``aspect`` and 1, n vertices at equal parametric steps.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    seed : int
        0 gives ``icropt.shapes.ellipse(n, aspect, 1)``; other seeds shift the
        vertices along the ellipse by a seeded fraction of one step.
    aspect : float
        Ratio of the semi-axes (>= 1).

    Returns
    -------
    shapely.Polygon
    """
    n = _check_n(n)
    if seed == 0:
        return shapes.ellipse(n, aspect, 1.0)
    t = _phase(n, seed)
    return Polygon(np.column_stack([aspect * np.cos(t), np.sin(t)]))


def superellipse(n: int, seed: int = 0, p: float = 4.0) -> Polygon:
    """Superellipse ``|x/2|^p + |y|^p = 1``, n vertices at equal parametric steps.

    Parameters
    ----------
    n : int
        Number of vertices (>= 4).
    seed : int
        0 gives ``icropt.shapes.superellipse(n, 2, 1, p)``; other seeds shift
        the vertices by a seeded fraction of one step.
    p : float
        Exponent (> 2 gives rounded-rectangle outlines).

    Returns
    -------
    shapely.Polygon
    """
    n = _check_n(n, 4)
    if seed == 0:
        return shapes.superellipse(n, 2.0, 1.0, p)
    t = _phase(n, seed)
    c, s = np.cos(t), np.sin(t)
    x = 2.0 * np.sign(c) * np.abs(c) ** (2 / p)
    y = np.sign(s) * np.abs(s) ** (2 / p)
    return Polygon(np.column_stack([x, y]))


def star(n: int, seed: int = 0) -> Polygon:
    """Random star polygon: ``icropt.shapes.star(n, seed)``.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    seed : int
        Seed of the angles and radii.

    Returns
    -------
    shapely.Polygon
    """
    return shapes.star(_check_n(n), seed=seed)


# ------------------------------------------------------------------------ blobs


def blob_radius(seed: int) -> Callable[[np.ndarray], np.ndarray]:
    """The radius function ``r(t) = 1 + sum_{k=2..6} a_k cos(k t + phi_k)`` of a blob.

    Parameters
    ----------
    seed : int
        Seed of the amplitudes ``a_k`` (uniform in +-0.12) and phases ``phi_k``.

    Returns
    -------
    callable
        ``r(t)`` for an array of angles; always in [0.4, 1.6], so the blob is
        star-shaped about the origin.
    """
    rng = np.random.default_rng(seed)
    k = np.asarray(BLOB_HARMONICS, dtype=float)
    a = rng.uniform(-BLOB_AMPLITUDE, BLOB_AMPLITUDE, k.size)
    phi = rng.uniform(0.0, 2 * np.pi, k.size)

    def r(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        return 1.0 + np.cos(np.multiply.outer(t, k) + phi) @ a

    return r


def blob(n: int, seed: int = 0) -> Polygon:
    """Smooth random blob with n vertices at equal angles.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    seed : int
        Seed of the radius function (:func:`blob_radius`).

    Returns
    -------
    shapely.Polygon
    """
    n = _check_n(n)
    t = 2 * np.pi * np.arange(n) / n
    r = blob_radius(seed)(t)
    return Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


# ----------------------------------------------------------------------- pixels


def pixel_mask(m: int, seed: int = 0) -> np.ndarray:
    """Binary m x m mask of a blob (:func:`blob_radius`), cleaned to one simple region.

    Parameters
    ----------
    m : int
        Side of the mask in pixels (>= 8).
    seed : int
        Seed of the blob.

    Returns
    -------
    (m, m) ndarray of bool
        ``mask[i, j]`` is pixel ``[j, j + 1] x [i, i + 1]``. The region is
        4-connected, without holes and without diagonal pinches (two pixels
        meeting only at a corner), so its boundary is one simple ring.
    """
    m = _check_n(m, 8)
    r = blob_radius(seed)
    c = (np.arange(m) + 0.5) / m * 3.4 - 1.7  # the blob fits in [-1.6, 1.6]
    x, y = np.meshgrid(c, c)
    mask = np.hypot(x, y) < r(np.arctan2(y, x))
    while True:
        lab, k = ndimage.label(mask)  # 4-connected components
        if k > 1:
            sizes = np.bincount(lab.ravel())[1:]
            mask = lab == 1 + int(np.argmax(sizes))
        mask = ndimage.binary_fill_holes(mask)
        # diagonal pinches: a 2 x 2 block holding exactly one diagonal pair
        a, b = mask[:-1, :-1], mask[:-1, 1:]
        c_, d = mask[1:, :-1], mask[1:, 1:]
        pinch = (a & d & ~b & ~c_) | (b & c_ & ~a & ~d)
        if k <= 1 and not pinch.any():
            return mask
        i, j = np.nonzero(pinch)
        mask[i, j] = mask[i, j + 1] = mask[i + 1, j] = mask[i + 1, j + 1] = True


def trace_mask(mask: np.ndarray) -> np.ndarray:
    """The boundary of a cleaned mask along pixel edges, every lattice vertex kept.

    Parameters
    ----------
    mask : (h, w) ndarray of bool
        One 4-connected region without holes or diagonal pinches
        (:func:`pixel_mask`).

    Returns
    -------
    (k, 2) ndarray of float
        The boundary's lattice points ``(x, y)`` counter-clockwise, one per unit
        pixel edge (k edges in all): collinear vertices are kept, as a naive
        tracer would leave them.

    Notes
    -----
    O(h w) to find the edges, O(k) to chain them.
    """
    mask = np.asarray(mask, dtype=bool)
    p = np.pad(mask, 1)
    inside = p[1:-1, 1:-1]
    i, j = np.nonzero(inside & ~p[:-2, 1:-1])  # bottom edges, left to right
    starts = [np.column_stack([j, i])]
    ends = [np.column_stack([j + 1, i])]
    i, j = np.nonzero(inside & ~p[1:-1, 2:])  # right edges, upwards
    starts.append(np.column_stack([j + 1, i]))
    ends.append(np.column_stack([j + 1, i + 1]))
    i, j = np.nonzero(inside & ~p[2:, 1:-1])  # top edges, right to left
    starts.append(np.column_stack([j + 1, i + 1]))
    ends.append(np.column_stack([j, i + 1]))
    i, j = np.nonzero(inside & ~p[1:-1, :-2])  # left edges, downwards
    starts.append(np.column_stack([j, i + 1]))
    ends.append(np.column_stack([j, i]))
    s, e = np.concatenate(starts), np.concatenate(ends)
    width = int(mask.shape[1]) + 2
    key_s = s[:, 1] * width + s[:, 0]
    key_e = e[:, 1] * width + e[:, 0]
    order = np.argsort(key_s)
    if np.any(np.diff(key_s[order]) == 0):
        raise ValueError("mask has a diagonal pinch: a vertex with two outgoing edges")
    nxt = order[np.searchsorted(key_s[order], key_e)]  # edge that starts where each ends
    out = np.empty(len(s), dtype=np.int64)
    k = 0
    for step in range(len(s)):
        out[step] = k
        k = nxt[k]
        if k == 0:
            break
    if step != len(s) - 1:
        raise ValueError("mask boundary is more than one ring (holes or several regions)")
    return s[out].astype(float)


def pixel(n: int, seed: int = 0) -> Polygon:
    """Raw pixel silhouette of a blob with about n vertices.

    Parameters
    ----------
    n : int
        Vertices wanted (>= 32); the mask's side is chosen so that its
        boundary has about n unit pixel edges (within a few per cent).
    seed : int
        Seed of the blob (:func:`pixel_mask`).

    Returns
    -------
    shapely.Polygon
        In pixel units (integer coordinates, the mask's lower-left corner at
        the origin), one vertex per unit pixel edge: long runs of collinear
        vertices, and only axis-parallel edges.
    """
    n = _check_n(n, 32)
    m = max(8, round(n / _PIXEL_EDGES_PER_SIDE))
    pts = trace_mask(pixel_mask(m, seed))
    m2 = max(8, round(m * n / len(pts)))  # one secant step onto n
    if m2 != m:
        pts = trace_mask(pixel_mask(m2, seed))
    return Polygon(pts)


# ------------------------------------------------------------------- comb, plate


def comb(n: int, seed: int = 0) -> Polygon:
    """A comb: a base with k = (n - 4) / 4 thin teeth of seeded lengths.

    Parameters
    ----------
    n : int
        Vertices wanted (>= 12): ``4 + 4 k`` exactly, k rounded.
    seed : int
        Seed of the teeth's lengths (uniform in 0.8 ... 1.2 of the nominal).

    Returns
    -------
    shapely.Polygon
        k teeth of width 0.3 at pitch 1, nominal length k / 4, on a base k + 1
        wide and k / 10 high (the comb keeps its proportions as k grows, its
        teeth get thinner).
    """
    n = _check_n(n, 12)
    k = max(2, round((n - 4) / 4))
    rng = np.random.default_rng(seed)
    lengths = (k / 4.0) * rng.uniform(0.8, 1.2, k)
    base, width, w = k / 10.0, k + 1.0, 0.3
    pts = [(0.0, 0.0), (width, 0.0), (width, base)]
    for t in range(k - 1, -1, -1):  # teeth from right to left along the top of the base
        x0 = 1.0 + t - w / 2
        top = base + lengths[t]
        pts += [(x0 + w, base), (x0 + w, top), (x0, top), (x0, base)]
    pts.append((0.0, base))
    return Polygon(pts)


def plate(n: int, seed: int = 0) -> Polygon:
    """A unit square plate with m x m small square holes, ``n = 4 + 4 m^2``.

    Parameters
    ----------
    n : int
        Vertices wanted (>= 8): m is ``sqrt((n - 4) / 4)`` rounded.
    seed : int
        Seed of the holes' sizes (0.35 ... 0.55 of the pitch 1/m) and of their
        offsets from the cell centres (up to 0.1 of the pitch).

    Returns
    -------
    shapely.Polygon
        The plate ``[0, 1]^2`` with ``m^2`` holes, ``1 + m^2`` rings.
    """
    n = _check_n(n, 8)
    m = max(1, round(np.sqrt((n - 4) / 4)))
    rng = np.random.default_rng(seed)
    h = 1.0 / m
    side = h * rng.uniform(0.35, 0.55, (m, m))
    off = h * rng.uniform(-0.1, 0.1, (m, m, 2))
    holes = []
    for a in range(m):
        for b in range(m):
            cx, cy = (a + 0.5) * h + off[a, b, 0], (b + 0.5) * h + off[a, b, 1]
            d = side[a, b] / 2
            holes.append([(cx - d, cy - d), (cx - d, cy + d), (cx + d, cy + d), (cx + d, cy - d)])
    return Polygon([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)], holes)


# -------------------------------------------------------------- filleted outlines


def _sized(build: Callable[[int], Polygon], n: int) -> Polygon:
    """``build(q)`` with the arc resolution ``q`` (shapely's ``quad_segs``) that
    gives about n vertices: the count is affine in q, so two trial sizes fix it."""
    k1, k2 = _vertex_count(build(8)), _vertex_count(build(16))
    q = max(2, round(8 + 8 * (n - k1) / max(k2 - k1, 1)))
    return build(q)


def _lbracket(q: int, radius: float = 0.3) -> Polygon:
    return LineString([(0, 2), (0, 0), (3, 0)]).buffer(radius, quad_segs=q)


def lbracket(n: int, seed: int = 0) -> Polygon:
    """Filleted L-bracket: the line string (0, 2)-(0, 0)-(3, 0) buffered by 0.3.

    Parameters
    ----------
    n : int
        Vertices wanted (>= 40); shapely's ``quad_segs`` is chosen for about n.
    seed : int
        Unused (the shape is fixed).

    Returns
    -------
    shapely.Polygon
        Two arms of width 0.6 with round ends, a quarter-circle outer corner
        and a sharp inner one.
    """
    return _sized(_lbracket, _check_n(n, 40))


def tbracket(n: int, seed: int = 0) -> Polygon:
    """Filleted T-bracket: the segments (-1.5, 0)-(1.5, 0) and (0, 0)-(0, -2) buffered by 0.3.

    Parameters
    ----------
    n : int
        Vertices wanted (>= 40).
    seed : int
        Unused.

    Returns
    -------
    shapely.Polygon
        Three arms with round ends and two sharp inner corners.
    """
    lines = MultiLineString([[(-1.5, 0), (1.5, 0)], [(0, 0), (0, -2)]])
    return _sized(lambda q: lines.buffer(0.3, quad_segs=q), _check_n(n, 40))


def stadium(n: int, seed: int = 0) -> Polygon:
    """A slot (stadium): the segment (0, 0)-(2, 0) buffered by 0.5.

    Parameters
    ----------
    n : int
        Vertices wanted (>= 40).
    seed : int
        Unused.

    Returns
    -------
    shapely.Polygon
        Two half-discs of radius 0.5 joined by two straight sides of length 2.
    """
    seg = LineString([(0, 0), (2, 0)])
    return _sized(lambda q: seg.buffer(0.5, quad_segs=q), _check_n(n, 40))


def slotted_plate(n: int, seed: int = 0) -> Polygon:
    """A rounded plate with two slots: ``box(0, 0, 4, 2)`` buffered by 0.25, minus
    a horizontal and a vertical stadium of radius 0.2.

    Parameters
    ----------
    n : int
        Vertices wanted in all three rings (>= 60).
    seed : int
        Unused.

    Returns
    -------
    shapely.Polygon
        Three rings: the outline and two slot-shaped holes.
    """

    def build(q: int) -> Polygon:
        plate = box(0, 0, 4, 2).buffer(0.25, quad_segs=q)
        slot1 = LineString([(0.8, 1.0), (1.6, 1.0)]).buffer(0.2, quad_segs=q)
        slot2 = LineString([(2.8, 0.6), (2.8, 1.4)]).buffer(0.2, quad_segs=q)
        return plate.difference(slot1).difference(slot2)

    return _sized(build, _check_n(n, 60))


def roundrect(n: int, seed: int = 0) -> Polygon:
    """A rounded rectangle: ``box(0, 0, 3, 1.6)`` buffered by 0.2.

    Parameters
    ----------
    n : int
        Vertices wanted (>= 40).
    seed : int
        Unused.

    Returns
    -------
    shapely.Polygon
        A 3.4 x 2 rectangle whose corners are quarter circles of radius 0.2.
    """
    rect = box(0, 0, 3, 1.6)
    return _sized(lambda q: rect.buffer(0.2, quad_segs=q), _check_n(n, 40))


def bracket_holes(n: int, seed: int = 0) -> Polygon:
    """The L-bracket buffered by 0.35 with two bolt holes of radius 0.15 at
    (2.4, 0) and (0, 1.5).

    Parameters
    ----------
    n : int
        Vertices wanted in all three rings (>= 60).
    seed : int
        Unused.

    Returns
    -------
    shapely.Polygon
        Three rings: the outline and two round holes.
    """

    def build(q: int) -> Polygon:
        out = _lbracket(q, 0.35)
        for c in ((2.4, 0.0), (0.0, 1.5)):
            out = out.difference(Point(c).buffer(0.15, quad_segs=q))
        return out

    return _sized(build, _check_n(n, 60))


# ------------------------------------------------------------ near-symmetric circles


def circle_jitter(n: int, seed: int = 0, noise: float = 1e-9) -> Polygon:
    """Regular n-gon whose radii carry seeded relative noise, uniform in +-``noise``.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    seed : int
        Seed of the noise.
    noise : float
        Largest relative change of a radius.

    Returns
    -------
    shapely.Polygon
        Far beyond the symmetry tolerance of the optimiser, far below anything
        visible.
    """
    n = _check_n(n)
    t = 2 * np.pi * np.arange(n) / n
    r = 1.0 + noise * np.random.default_rng(seed).uniform(-1.0, 1.0, n)
    return Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


def circle_uneven(n: int, seed: int = 0) -> Polygon:
    """The unit circle sampled at n unevenly spaced angles: each of the equal
    steps' angles moved by a seeded fraction of a step, uniform in +-0.3.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    seed : int
        Seed of the angles.

    Returns
    -------
    shapely.Polygon
    """
    n = _check_n(n)
    step = np.random.default_rng(seed).uniform(-0.3, 0.3, n)
    t = 2 * np.pi * (np.arange(n) + step) / n
    return Polygon(np.column_stack([np.cos(t), np.sin(t)]))


def regular_moved(n: int, seed: int = 0) -> Polygon:
    """Regular n-gon inscribed in the unit circle with its first vertex moved
    outwards by 0.2 / n.

    Parameters
    ----------
    n : int
        Number of vertices (>= 3).
    seed : int
        Unused.

    Returns
    -------
    shapely.Polygon
    """
    n = _check_n(n)
    t = 2 * np.pi * np.arange(n) / n
    r = np.ones(n)
    r[0] += 0.2 / n
    return Polygon(np.column_stack([r * np.cos(t), r * np.sin(t)]))


# ------------------------------------------------------------------------ registry


@dataclass(frozen=True)
class Family:
    """One family of benchmark shapes.

    Attributes
    ----------
    name : str
        Family name as in the reports (``ellipse-1.5``, ``pixel``, ...).
    make : callable
        ``make(n, seed) -> shapely.Polygon``.
    sizes : tuple of int
        The sizes ``n`` of the full benchmark.
    seeded : bool
        Whether different seeds give different shapes rather than the same
        curve with shifted vertices (the full benchmark runs several seeds of
        these).
    description : str
        One line for the report.
    """

    name: str
    make: Callable[[int, int], Polygon]
    sizes: tuple[int, ...] = SIZES
    seeded: bool = False
    description: str = ""


def _build_registry() -> dict[str, Family]:
    fams = [Family("circle", circle, description="regular n-gon, `shapes.ellipse(n, 1, 1)`")]
    fams += [
        Family(
            f"ellipse-{a:g}",
            partial(ellipse, aspect=a),
            description=f"`shapes.ellipse(n, {a:g}, 1)`",
        )
        for a in ELLIPSE_ASPECTS
    ]
    fams += [
        Family(
            f"superellipse-{p:g}",
            partial(superellipse, p=p),
            description=f"`shapes.superellipse(n, 2, 1, {p:g})`",
        )
        for p in SUPERELLIPSE_EXPONENTS
    ]
    fams += [
        Family("star", star, seeded=True, description="`shapes.star(n, seed)`"),
        Family("blob", blob, seeded=True, description="smooth random blob, harmonics 2..6"),
        Family(
            "pixel",
            pixel,
            seeded=True,
            description="blob mask traced along pixel edges, collinear vertices kept",
        ),
        Family(
            "comb",
            comb,
            seeded=True,
            description="base with (n - 4) / 4 thin teeth of seeded lengths",
        ),
        Family(
            "plate",
            plate,
            seeded=True,
            description="unit plate with m x m square holes (n = 4 + 4 m^2)",
        ),
        Family("lbracket", lbracket, description="filleted L-bracket (a buffered L)"),
        Family("tbracket", tbracket, description="filleted T-bracket (a buffered T)"),
        Family("stadium", stadium, description="slot: one segment buffered"),
        Family(
            "slotted-plate",
            slotted_plate,
            description="rounded plate with two stadium slots, 3 rings",
        ),
        Family("roundrect", roundrect, description="rectangle with rounded corners"),
        Family(
            "bracket-holes",
            bracket_holes,
            description="filleted L-bracket with two round bolt holes, 3 rings",
        ),
        Family(
            "circle-jit1e-9",
            partial(circle_jitter, noise=1e-9),
            description="regular n-gon, relative radial noise 1e-9",
        ),
        Family(
            "circle-jit1e-6",
            partial(circle_jitter, noise=1e-6),
            description="regular n-gon, relative radial noise 1e-6",
        ),
        Family(
            "circle-uneven",
            circle_uneven,
            description="circle at unevenly spaced angles (+-0.3 of a step)",
        ),
        Family(
            "regular-moved",
            regular_moved,
            description="regular n-gon, one vertex moved out by 0.2 / n",
        ),
    ]
    return {f.name: f for f in fams}


#: Every family by name, in report order.
FAMILIES: dict[str, Family] = _build_registry()


def family(name: str) -> Family:
    """The family called ``name`` (a key of :data:`FAMILIES`)."""
    try:
        return FAMILIES[name]
    except KeyError:
        raise ValueError(f"unknown family {name!r}; choose from {', '.join(FAMILIES)}") from None


def make(name: str, n: int, seed: int = 0) -> Polygon:
    """``family(name).make(n, seed)``, checked to be a valid polygon."""
    poly = family(name).make(n, seed)
    if not poly.is_valid:
        raise ValueError(f"{name}(n={n}, seed={seed}) is not a valid polygon")
    return poly


def _vertex_count(poly: Polygon) -> int:
    return len(poly.exterior.coords) - 1 + sum(len(r.coords) - 1 for r in poly.interiors)


if __name__ == "__main__":
    for fam in FAMILIES.values():
        counts = [_vertex_count(make(fam.name, n, 1)) for n in fam.sizes]
        print(f"{fam.name:18s} sizes {fam.sizes}: vertices {counts}")
