"""The corner LP: the exact best cube of one convex piece, as a start for the search.

For three distinct edges (one per finger, each region inside its edge) and a
sign pattern ``sigma`` in ``{+1, -1}^3``, the *piece* is the set of contact
triples ``s`` with a point ``X`` such that ``sigma_m (X - c_m(s_m))`` lies in
finger m's friction cone for every m: three forces in the cones whose lines
of action meet at ``X`` (``sigma_m = -1``: ``X`` behind contact m). The
constraints are linear in ``(s, X)``, so the piece is the projection of a
polyhedron and convex; a box of contacts lies in it exactly when its eight
corners do, each with a point ``X_q`` of its own. Maximising the side ``t``
of the cube ``[a, a + t]^3`` under those 8 x 3 x 2 half-planes is one linear
program in ``(a, t, X_1..X_8)`` (20 variables, 51 rows): the exact best cube
of the piece.

When every choice of one force per cone positively spans the plane (every
circular gap between the three normals below ``pi - 2 alpha``; only such edge
triples are tried), a point of the piece is force closure: the forces meet
at ``X``, so their equilibrium weights give no torque, an internal force
strictly inside the cones. This module uses the LP only as an *optimiser*:
every cube it proposes is certified from scratch by the corner-wrench test
(:mod:`icropt.three_finger._certify`) before it counts.
It pays where an edge is longer than the best cube, on objects of few edges
(the triangle's best grasp has each finger inside one edge).
"""

from __future__ import annotations

import time
from itertools import combinations, product

import numpy as np

from ._certify import Context

__all__ = ["PIECE_MAX_EDGES", "PIECE_MAX_LPS", "piece_lp", "piece_cubes", "simplex_max"]

#: Objects with more edges than this get no piece LPs (their edges are short).
PIECE_MAX_EDGES = 64
#: Most linear programs one solve spends on pieces (the edge triples with the
#: longest shortest edge first, eight sign patterns each).
PIECE_MAX_LPS = 64
#: The cones of the LP are narrowed by this angle (radians), so that its cube
#: keeps a margin inside the force-closure set for the certifier.
PIECE_SHRINK = 1e-5

#: Edge triples are tried only when every choice of forces positively spans the
#: plane with this much room (radians): at the limit (the triangle at 30
#: degrees) the piece holds grasps that are not force closure.
SPAN_MARGIN = 1e-3

#: The eight corners of a unit cube.
_CORNERS = np.array(list(product((0.0, 1.0), repeat=3)))


def piece_lp(points0, tangents, lengths, normals, alpha: float, sigma):
    """The best cube of one piece: ``(a, t)`` (starts along each edge, side) or None.

    Parameters
    ----------
    points0, tangents, normals : (3, 2) array_like
        Each finger's edge: start vertex, unit direction, unit inward normal.
    lengths : (3,) array_like
        The edges' lengths.
    alpha : float
        Friction-cone half-angle (radians).
    sigma : (3,) array_like of +-1
        The sign pattern.

    Returns
    -------
    ((3,) ndarray, float) or None
        Starts ``a_m`` in ``[0, lengths_m - t]`` and the side ``t`` (None when
        the piece holds no cube or the solver fails).

    Notes
    -----
    One solve of 20 variables and 51 rows by :func:`simplex_max`, a few milliseconds.
    """
    v0 = np.asarray(points0, dtype=float)
    d = np.asarray(tangents, dtype=float)
    n = np.asarray(normals, dtype=float)
    L = np.asarray(lengths, dtype=float)
    sig = np.asarray(sigma, dtype=float)
    c, s = np.cos(alpha), np.sin(alpha)
    g_plus = np.stack([c * n[:, 0] - s * n[:, 1], s * n[:, 0] + c * n[:, 1]], axis=1)
    g_minus = np.stack([c * n[:, 0] + s * n[:, 1], -s * n[:, 0] + c * n[:, 1]], axis=1)
    # f in the cone: cross(g-, f) >= 0 and cross(-g+, f) >= 0; with
    # f = sigma (X - v0 - s_m d), s_m = a_m + q_m t, each is
    #   sigma (u x X) - sigma (u x d) (a_m + q_m t) >= sigma (u x v0)
    rows, rhs = [], []
    for q, corner in enumerate(_CORNERS):
        for m in range(3):
            for u in (g_minus[m], -g_plus[m]):
                row = np.zeros(20)
                ux_d = u[0] * d[m, 1] - u[1] * d[m, 0]
                row[4 + 2 * q] = -sig[m] * u[1]  # coefficient of X_x in sigma (u x X)
                row[5 + 2 * q] = sig[m] * u[0]
                row[m] = -sig[m] * ux_d
                row[3] = -sig[m] * ux_d * corner[m]
                # as <=: -row . z <= -sigma (u x v0)
                rows.append(-row)
                rhs.append(-sig[m] * (u[0] * v0[m, 1] - u[1] * v0[m, 0]))
    for m in range(3):
        row = np.zeros(20)
        row[m] = 1.0
        row[3] = 1.0
        rows.append(row)
        rhs.append(L[m])
    gain = np.zeros(20)
    gain[3] = 1.0
    free = np.arange(20) >= 4
    x = simplex_max(gain, np.array(rows), np.array(rhs), free)
    if x is None or not x[3] > 0:
        return None
    return np.array(x[:3]), float(x[3])


#: Pivot tolerance of :func:`simplex_max`.
_PIVOT_TOL = 1e-9
#: Most pivots of one solve (each phase).
_MAX_PIVOTS = 2000


def _pivot_loop(T: np.ndarray, basis: np.ndarray, ncols: int) -> bool:
    """Minimise the tableau's last row over its first ``ncols`` columns by Bland's
    rule (no cycling); False when unbounded or out of pivots."""
    for _ in range(_MAX_PIVOTS):
        red = T[-1, :ncols]
        enter = np.flatnonzero(red < -_PIVOT_TOL)
        if enter.size == 0:
            return True
        j = int(enter[0])
        col = T[:-1, j]
        pos = col > _PIVOT_TOL
        if not pos.any():
            return False
        ratio = np.full(col.shape, np.inf)
        ratio[pos] = T[:-1, -1][pos] / col[pos]
        best = ratio.min()
        tie = np.flatnonzero(ratio <= best + 1e-12 * max(1.0, abs(best)))
        i = int(tie[np.argmin(basis[tie])])
        T[i] /= T[i, j]
        f = T[:, j].copy()
        f[i] = 0.0
        T -= np.outer(f, T[i])
        basis[i] = j
    return False


def simplex_max(gain, A, b, free):
    """Maximise ``gain . x`` subject to ``A x <= b``, ``x_j >= 0`` where not ``free``.

    A dense two-phase tableau simplex with Bland's rule, for the piece LPs
    (20 variables, 51 rows): scipy's solver costs a second of imports, more
    than the search has. Returns the optimum ``x``, or None when the program
    is infeasible, unbounded or degenerate beyond its pivot budget (the piece
    is then skipped: its cubes are only candidates, certified elsewhere).
    """
    A = np.asarray(A, dtype=float)
    b = np.asarray(b, dtype=float)
    m, n = A.shape
    # free variables as differences of two non-negative ones
    cols = np.concatenate([A, -A[:, free]], axis=1)
    g = np.concatenate([np.asarray(gain, dtype=float), -np.asarray(gain, dtype=float)[free]])
    k = cols.shape[1]
    flip = b < 0
    sgn = np.where(flip, -1.0, 1.0)
    n_art = int(flip.sum())
    T = np.zeros((m + 1, k + m + n_art + 1))
    T[:m, :k] = cols * sgn[:, None]
    T[:m, k : k + m] = np.diag(sgn)  # slacks (-1 on the flipped rows)
    art = np.flatnonzero(flip)
    T[art, k + m + np.arange(n_art)] = 1.0
    T[:m, -1] = b * sgn
    basis = np.where(flip, 0, k + np.arange(m))
    basis[art] = k + m + np.arange(n_art)
    if n_art:
        # phase 1: minimise the artificials' sum (the last row, in reduced form)
        T[-1, :-1] = -T[art, :-1].sum(axis=0)
        T[-1, k + m :] = 0.0
        T[-1, -1] = -T[art, -1].sum()
        if not _pivot_loop(T, basis, k + m + n_art) or T[-1, -1] < -1e-9 * max(1.0, b.max()):
            return None
        if np.any(basis >= k + m):
            return None  # a degenerate artificial left in the basis: skip the piece
    # phase 2: maximise gain over the structural and slack columns
    T = np.delete(T, np.s_[k + m : k + m + n_art], axis=1)
    T[-1] = 0.0
    T[-1, :k] = -g
    for i, j in enumerate(basis):
        if T[-1, j] != 0.0:
            T[-1] -= T[-1, j] * T[i]
    if not _pivot_loop(T, basis, k + m):
        return None
    y = np.zeros(k + m)
    y[basis] = T[:m, -1]
    x = y[:n].copy()
    x[free] -= y[n:k]
    return x


def _always_spans(normals: np.ndarray, alpha: float) -> bool:
    """Whether every choice of one force per cone positively spans the plane
    (every circular gap between the normals below ``pi - 2 alpha``): then every
    point of a piece is force closure, and its best cube worth certifying."""
    ang = np.sort(np.mod(np.arctan2(normals[:, 1], normals[:, 0]), 2 * np.pi))
    gaps = np.diff(np.concatenate([ang, ang[:1] + 2 * np.pi]))
    return bool(np.max(gaps) < np.pi - 2 * alpha)


def piece_cubes(ctx: Context, lower: float, deadline: float | None = None):
    """Candidate cubes from the corner LP of every promising piece, best first.

    Parameters
    ----------
    ctx : Context
    lower : float
        Only pieces whose shortest edge exceeds this are tried.
    deadline : float, optional
        ``time.perf_counter()`` value after which no further LP starts.

    Returns
    -------
    list of ((3,) int ndarray, (3,) ndarray, float)
        ``(rings, starts, t)``: each finger's ring, its region's start (arc
        length along its ring, first copy) and the side, sorted by side
        (largest first). Not certified: the caller certifies each.

    Notes
    -----
    At most :data:`PIECE_MAX_LPS` programs, none on objects of more than
    :data:`PIECE_MAX_EDGES` edges.
    """
    edges = []  # (ring, edge) of every edge a finger may touch
    for r, b in enumerate(ctx.bounds):
        ring = b.ring
        if ring.n > PIECE_MAX_EDGES:
            return []
        edges.extend((r, e) for e in range(ring.n) if not ring.blocked[e])
    if len(edges) > PIECE_MAX_EDGES:
        return []
    length = np.array([ctx.bounds[r].ring.edge_lengths[e] for r, e in edges])
    triples = [t for t in combinations(range(len(edges)), 3) if min(length[list(t)]) > lower]
    triples.sort(key=lambda t: -min(length[list(t)]))
    out = []
    lps = 0
    signs = list(product((1.0, -1.0), repeat=3))
    for tri in triples:
        if lps + len(signs) > PIECE_MAX_LPS:
            break
        if deadline is not None and time.perf_counter() > deadline:
            break
        ring_e = [edges[i] for i in tri]
        rings = [ctx.bounds[r].ring for r, _ in ring_e]
        v0 = np.array([rg.vertices[e] for rg, (_, e) in zip(rings, ring_e, strict=True)])
        d = np.array([rg.tangents[e] for rg, (_, e) in zip(rings, ring_e, strict=True)])
        nr = np.array([rg.normals[e] for rg, (_, e) in zip(rings, ring_e, strict=True)])
        L = length[list(tri)]
        if not _always_spans(nr, ctx.alpha + SPAN_MARGIN):
            continue
        best = None
        for sigma in signs:
            lps += 1
            sol = piece_lp(v0, d, L, nr, ctx.alpha - PIECE_SHRINK, sigma)
            if sol is not None and sol[1] > lower and (best is None or sol[1] > best[1]):
                best = sol
        if best is None:
            continue
        a, t = best
        starts = np.array(
            [rg.arc[e] + a[m] for m, (rg, (_, e)) in enumerate(zip(rings, ring_e, strict=True))]
        )
        out.append((np.array([r for r, _ in ring_e]), starts, t))
    out.sort(key=lambda c: -c[2])
    return out
