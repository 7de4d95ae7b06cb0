"""Shared helpers for the core tests: outline builders and independent references.

* :func:`pixel_disc` and :func:`subdivided` build outlines with many exactly
  collinear vertices (pixel contours, subdivided edges), with the solver ring
  they should merge to;
* :func:`reference_pieces` computes every graspable piece of a ring pair
  densely (all edge pairs), from the friction cones' angles and shapely
  clipping -- no code shared with :mod:`icropt.cells`;
* :func:`laid_cells` lays cells on the extended grid by its definition, cell
  by cell.
"""

from __future__ import annotations

import numpy as np
import shapely

#: Area of a symmetric difference of two graspable sets, times the domain's area.
G_AREA_RTOL = 1e-12
#: Unit normals of the same line computed two ways (other ring order, other
#: size), and extremes of pieces (times size).
LINE_ATOL = 1e-9
#: Reference piece areas above this (times the object's size times the cell's
#: diagonal) are pieces icropt must find: a piece no deeper than
#: ``CORNER_RTOL * scale`` is a sliver of about that width.
PIECE_AREA_RTOL = 1e-9
#: Half-plane coefficients ``(A, B)`` (unit-free) and ``C`` (times the object's
#: size): icropt's and the reference's agree to rounding.
HALF_PLANE_RTOL = 1e-12


# ---------------------------------------------------------------- outlines


def pixel_disc(radius: int) -> tuple[np.ndarray, np.ndarray]:
    """The contour of the pixels whose centres lie in a disc, one vertex per pixel side.

    Parameters
    ----------
    radius : int
        Disc radius in pixels (at least 2).

    Returns
    -------
    points : (m, 2) ndarray of int
        Every lattice point of the contour, counter-clockwise, starting at the
        lowest point of the leftmost column's bottom side.
    corners : (m,) ndarray of bool
        Whether the contour turns at each point (the solver ring's vertices,
        the first point aside).
    """
    xs = np.arange(-radius, radius)
    half = np.floor(np.sqrt(radius**2 - (xs + 0.5) ** 2)).astype(int)
    keep = half > 0
    xs, half = xs[keep], half[keep]
    # corners of the union of the columns [x, x + 1] x [-h, h], counter-clockwise
    bottom = [(x + dx, -h) for x, h in zip(xs, half, strict=True) for dx in (0, 1)]
    top = [(x + dx, h) for x, h in zip(xs[::-1], half[::-1], strict=True) for dx in (1, 0)]
    corner_path = np.array(bottom + top)
    pts = []
    for a, b in zip(corner_path, np.roll(corner_path, -1, axis=0), strict=True):
        steps = int(np.abs(b - a).sum())
        if steps == 0:
            continue
        d = (b - a) // steps
        pts += [a + k * d for k in range(steps)]
    pts = np.array(pts)
    e_in = pts - np.roll(pts, 1, axis=0)
    e_out = np.roll(pts, -1, axis=0) - pts
    corners = (e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]) != 0
    return pts, corners


def subdivided(rng, corners, max_pieces: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """Each edge of a polygon cut into 1 to ``max_pieces`` collinear pieces at random.

    Returns the points, counter-clockwise when ``corners`` are, and a mask of
    the original corners among them. The inserted points lie on their edges
    up to rounding (far below :data:`icropt.tolerances.COLLINEAR_RTOL`).
    """
    corners = np.asarray(corners, dtype=float)
    pts, is_corner = [], []
    for a, b in zip(corners, np.roll(corners, -1, axis=0), strict=True):
        k = int(rng.integers(1, max_pieces + 1))
        t = np.sort(rng.uniform(0.05, 0.95, k - 1))
        pts += [a] + [a + s * (b - a) for s in t]
        is_corner += [True] + [False] * (k - 1)
    return np.array(pts), np.array(is_corner)


def rotate_start(points: np.ndarray, shift: int) -> np.ndarray:
    """The same closed ring starting at vertex ``shift``."""
    return np.roll(np.asarray(points), -shift, axis=0)


def reverse_ring(points: np.ndarray) -> np.ndarray:
    """The same closed ring the other way round, from the same first vertex."""
    p = np.asarray(points)
    return np.concatenate([p[:1], p[:0:-1]])


def turning(points: np.ndarray) -> np.ndarray:
    """Whether a closed ring changes direction at each vertex (exact for integers)."""
    p = np.asarray(points)
    e_in = p - np.roll(p, 1, axis=0)
    e_out = np.roll(p, -1, axis=0) - p
    return (e_in[:, 0] * e_out[:, 1] - e_in[:, 1] * e_out[:, 0]) != 0


# ---------------------------------------------------------------- reference pieces


def reference_half_planes(ring1, i, ring2, j, alpha: float):
    """The double cone's two lines for edge pairs ``(i, j)``, from the cones' angles.

    Finger 1 on edge ``i`` at local arc length ``s``, finger 2 on edge ``j``
    at ``s2``; ``d = p2 - p1``. The squeezing grasps are those with ``d`` in
    ``K = C_i cap -C'_j``, the cone of directions within ``alpha`` of both the
    inward normal ``n_i`` and the outward normal ``-n'_j`` (Nguyen's
    condition); K is bounded by the rays at angles ``max(th_i, th_m) - alpha``
    and ``min(th_i, th_m) + alpha``. ``d`` lies in K iff ``cross(b1, d) >= 0``
    and ``cross(d, b2) >= 0``; both are affine in ``(s, s2)``.

    Returns
    -------
    g1, g2 : (k, 3) ndarray
        Coefficients ``(A, B, C)`` of ``cross(b1, d)`` and ``cross(d, b2)``.
    overlap : (k,) ndarray of bool
        Whether the cones overlap at all (``|th_m - th_i| < 2 alpha``).
    """
    i, j = np.asarray(i), np.asarray(j)
    n1 = ring1.normals[i]
    m = -ring2.normals[j]
    th1 = np.arctan2(n1[:, 1], n1[:, 0])
    delta = np.angle(np.exp(1j * (np.arctan2(m[:, 1], m[:, 0]) - th1)))
    overlap = np.abs(delta) < 2 * alpha
    a1 = th1 + np.maximum(delta, 0.0) - alpha
    a2 = th1 + np.minimum(delta, 0.0) + alpha
    b1 = np.column_stack([np.cos(a1), np.sin(a1)])
    b2 = np.column_stack([np.cos(a2), np.sin(a2)])
    t1, t2 = ring1.tangents[i], ring2.tangents[j]
    dv = ring2.vertices[j] - ring1.vertices[i]

    def cross(a, b):
        return a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]

    # d(s, s2) = dv + s2 t2 - s t1
    g1 = np.column_stack([cross(b1, -t1), cross(b1, t2), cross(b1, dv)])
    g2 = np.column_stack([cross(-t1, b2), cross(t2, b2), cross(dv, b2)])
    return g1, g2, overlap


def _half_plane_polygons(h: np.ndarray, l1: np.ndarray, l2: np.ndarray) -> np.ndarray:
    """Squares on the side ``A s + B s2 + C >= 0``, each covering its cell's part there."""
    norm = np.hypot(h[:, 0], h[:, 1])
    nx, ny = h[:, 0] / norm, h[:, 1] / norm
    cx, cy = 0.5 * l1, 0.5 * l2
    dist = (h[:, 0] * cx + h[:, 1] * cy + h[:, 2]) / norm
    px, py = cx - dist * nx, cy - dist * ny  # the foot of the cell centre on the line
    big = 4.0 * (np.abs(dist) + l1 + l2)
    tx, ty = -ny, nx
    quad = np.stack(
        [
            np.column_stack([px - big * tx, py - big * ty]),
            np.column_stack([px + big * tx, py + big * ty]),
            np.column_stack([px + big * (tx + nx), py + big * (ty + ny)]),
            np.column_stack([px + big * (nx - tx), py + big * (ny - ty)]),
        ],
        axis=1,
    )
    return shapely.polygons(quad)


def reference_pieces(ring1, ring2, alpha: float, mode: str, scale: float) -> dict:
    """Every piece of a ring pair with its area, over all edge pairs, independently.

    Returns
    -------
    dict
        ``i, j`` (k,) edge pairs whose cones overlap (same edge excluded on one
        ring); ``kind`` (k, 2): +1, -1 (the kinds tried, in that order);
        ``lower, upper`` (k, 2, 3) half-planes per kind; ``area`` (k, 2) each
        piece's area (0 for a kind the mode excludes); ``corners`` (k, 2, 4)
        ``min(lower, upper)`` at LL, LR, UL, UR; ``l1, l2`` the cell sizes;
        ``must`` (k, 2): pieces large enough that icropt must report them.
    """
    ii, jj = np.meshgrid(np.arange(ring1.n), np.arange(ring2.n), indexing="ij")
    ii, jj = ii.ravel(), jj.ravel()
    if ring1 is ring2:
        keep = ii != jj
        ii, jj = ii[keep], jj[keep]
    g1, g2, overlap = reference_half_planes(ring1, ii, ring2, jj, alpha)
    ii, jj, g1, g2 = ii[overlap], jj[overlap], g1[overlap], g2[overlap]
    l1, l2 = ring1.edge_lengths[ii], ring2.edge_lengths[jj]
    k = ii.shape[0]
    lower = np.stack([g1, -g2], axis=1)
    upper = np.stack([g2, -g1], axis=1)
    area = np.zeros((k, 2))
    corners = np.zeros((k, 2, 4))
    zero = np.zeros(k)
    box = shapely.box(zero, zero, l1, l2)
    for q, kind in enumerate((1, -1)):
        lo, up = lower[:, q], upper[:, q]
        for c, (s, s2) in enumerate(((zero, zero), (l1, zero), (zero, l2), (l1, l2))):
            corners[:, q, c] = np.minimum(
                lo[:, 0] * s + lo[:, 1] * s2 + lo[:, 2], up[:, 0] * s + up[:, 1] * s2 + up[:, 2]
            )
        if k == 0 or (mode != "both" and (kind == 1) != (mode == "squeeze")):
            continue
        piece = shapely.intersection(box, _half_plane_polygons(lo, l1, l2))
        piece = shapely.intersection(piece, _half_plane_polygons(up, l1, l2))
        area[:, q] = shapely.area(piece)
    diag = np.hypot(l1, l2)
    must = area > PIECE_AREA_RTOL * scale * diag[:, None]
    return {
        "i": ii,
        "j": jj,
        "kind": np.array([1, -1]),
        "lower": lower,
        "upper": upper,
        "area": area,
        "corners": corners,
        "l1": l1,
        "l2": l2,
        "must": must,
    }


# ---------------------------------------------------------------- the extended grid


def laid_cells(cells, ncols: int, nrows: int) -> dict:
    """Where each non-empty cell of ``cells.expanded()`` goes on the extended grid.

    Cell ``(i, j)`` is copied to ``(i + k n, j + m n')`` for every shift that
    stays inside the grid; on one ring only the copies in the band
    ``c < r < c + n`` are kept.

    Returns
    -------
    dict
        ``(col, row) -> index`` in ``cells.expanded()``.
    """
    full = cells.expanded()
    n1, n2 = cells.ring1.n, cells.ring2.n
    out = {}
    for m, (i, j) in enumerate(zip(full.i.tolist(), full.j.tolist(), strict=True)):
        for c in range(i, ncols, n1):
            for r in range(j, nrows, n2):
                if not cells.same_ring or c < r < c + n1:
                    out[(c, r)] = m
    return out
