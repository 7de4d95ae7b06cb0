"""The graspable pieces G_ij of the configuration space, all edge pairs at once.

For edge ``i`` of ring ``r`` and edge ``j`` of ring ``r2`` the configuration
cell is ``[arc_i, arc_{i+1}] x [arc2_j, arc2_{j+1}]`` (arc length of finger 1 by
arc length of finger 2). Its graspable piece G_ij is the cell cut by at most
two lines (paper, section III-A). We keep each piece in the cell's local
coordinates ``(s, s2) = (u - arc_i, u2 - arc2_j)`` as two half-planes

* ``lower``: ``A s + B s2 + C >= 0`` with ``A, B > 0`` -- seen from a rectangle
  inside the cell it constrains only the rectangle's lower-left corner;
* ``upper``: ``A s + B s2 + C >= 0`` with ``A, B < 0`` -- it constrains only
  the upper-right corner (DESIGN facts 2-3),

and a label: the piece is ``FULL`` when the whole cell is graspable (fact 4)
and ``PARTIAL`` otherwise. Cells whose piece is empty are not stored.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import ParameterError
from .geometry import GraspObject, Ring
from .tolerances import CONE_OVERLAP_ATOL, CORNER_RTOL

__all__ = [
    "MODES",
    "FULL",
    "PARTIAL",
    "CellSet",
    "graspable_cells",
    "candidate_pairs",
    "count_candidate_pairs",
    "piece_polygons",
]

MODES = ("both", "squeeze", "stretch")
#: Candidate edge pairs processed at a time (bounds memory, keeps arrays in cache).
BLOCK_PAIRS = 1 << 17
FULL, PARTIAL = 2, 1


@dataclass(frozen=True, eq=False)
class CellSet:
    """Non-empty graspable pieces of one ring pair, as parallel arrays.

    Attributes
    ----------
    ring1, ring2 : Ring
        The rings of finger 1 (u axis) and finger 2 (u2 axis).
    i, j : (k,) ndarray of int
        Edge indices of each non-empty piece.
    lower, upper : (k, 3) ndarray
        Half-planes ``(A, B, C)`` in local cell coordinates (module docstring).
    kind : (k,) ndarray of int8
        +1 for squeezing pieces, -1 for stretching ones.
    label : (k,) ndarray of int8
        :data:`FULL` or :data:`PARTIAL`.
    corners : (k, 4) ndarray
        ``min(lower, upper)`` at the cell's corners, in the order lower-left,
        lower-right, upper-left, upper-right: a corner lies in the piece when
        its value is >= ``-tol``.
    tol : float
        Length tolerance used for the labels (relative to the object's size).
    alpha : float
        Friction half-angle in radians.
    mode : str
        Grasps kept: "both", "squeeze" or "stretch".
    """

    ring1: Ring
    ring2: Ring
    i: np.ndarray
    j: np.ndarray
    lower: np.ndarray = field(repr=False)
    upper: np.ndarray = field(repr=False)
    kind: np.ndarray = field(repr=False)
    label: np.ndarray = field(repr=False)
    corners: np.ndarray = field(repr=False)
    tol: float = 0.0
    alpha: float = 0.0
    mode: str = "both"

    @property
    def same_ring(self) -> bool:
        """Whether both fingers are on the same ring."""
        return self.ring1 is self.ring2

    def __len__(self) -> int:
        return int(self.i.shape[0])

    @property
    def sizes(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge lengths ``(l1, l2)`` of each piece's cell."""
        return self.ring1.edge_lengths[self.i], self.ring2.edge_lengths[self.j]


def _angles(v: np.ndarray) -> np.ndarray:
    return np.arctan2(v[:, 1], v[:, 0])


def _windows(ring1: Ring, ring2: Ring, alpha: float):
    """Sorted outward normals of ring2 and, per edge of ring1, its window in them."""
    th1 = _angles(ring1.normals)
    th2 = _angles(-ring2.normals)
    order = np.argsort(th2, kind="stable")
    s = th2[order]
    n2 = s.shape[0]
    # three periods so that every window is one contiguous slice
    ext = np.concatenate([s - 2 * np.pi, s, s + 2 * np.pi])
    idx = np.concatenate([order, order, order])
    width = min(2 * alpha + 1e-9, np.pi)
    lo = np.searchsorted(ext, th1 - width, side="left")
    hi = np.searchsorted(ext, th1 + width, side="right")
    hi = np.minimum(hi, lo + n2)
    return idx, lo, hi


def count_candidate_pairs(ring1: Ring, ring2: Ring, alpha: float) -> int:
    """Upper bound on the number of pairs :func:`candidate_pairs` returns.

    Counts the angular windows without forming the pairs: O(n log n') time.
    It exceeds the exact count only by pairs within rounding of the cones'
    edges (and by same-edge pairs when alpha is within 1e-9 of 90 degrees).
    """
    if alpha <= 0:
        return 0
    _, lo, hi = _windows(ring1, ring2, alpha)
    return int(np.sum(hi - lo))


def candidate_pairs(
    ring1: Ring, ring2: Ring, alpha: float, edges: slice | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Edge pairs whose friction cones can oppose each other.

    G_ij is empty unless the inward normal of edge i and the outward normal
    of edge j are less than ``2 alpha`` apart (paper, section III-A). Sorting
    the normals by angle gives, for every i, a circular window of such j.

    Parameters
    ----------
    ring1, ring2 : Ring
    alpha : float
        Friction half-angle in radians.
    edges : slice, optional
        Only the edges ``i`` of ring1 in this range.

    Returns
    -------
    i, j : (k,) ndarray of int
        Candidate pairs, sorted by i then by angle of j.

    Notes
    -----
    O(n log n' + k) time for k candidate pairs.
    """
    idx, lo, hi = _windows(ring1, ring2, alpha)
    first = 0
    if edges is not None:
        first = edges.indices(lo.shape[0])[0]
        lo, hi = lo[edges], hi[edges]
    counts = hi - lo
    ii = np.repeat(np.arange(first, first + lo.shape[0]), counts)
    starts = np.repeat(lo - np.concatenate([[0], np.cumsum(counts)[:-1]]), counts)
    jj = idx[np.arange(ii.shape[0]) + starts]
    # exact test: the cones overlap, i.e. angle(n_i, -n'_j) < 2 alpha - atol
    # chord test |n_i - m_j| < 2 sin(gap / 2), accurate even for tiny angles
    # (a cosine test would round cos(2 alpha) to 1 below alpha ~ 1e-8)
    gap = min(2 * alpha - CONE_OVERLAP_ATOL, np.pi)
    chord = np.hypot(*(ring1.normals[ii] + ring2.normals[jj]).T)
    keep = chord < 2 * np.sin(gap / 2) if gap > 0 else np.zeros(ii.shape, dtype=bool)
    if ring1 is ring2:
        keep &= ii != jj
    return ii[keep], jj[keep]


def _cross(ax, ay, bx, by):
    return ax * by - ay * bx


def _clip(poly: np.ndarray, count: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Clip convex polygons by half-planes ``h[:, 0] x + h[:, 1] y + h[:, 2] >= 0``.

    Sutherland-Hodgman, vectorised over the polygons; ``poly`` is (k, m, 2)
    with ``count`` valid vertices per row. Returns (k, m + 1, 2) and counts.
    """
    k, m, _ = poly.shape
    rows = np.arange(k)
    out = np.empty((k, 2 * m, 2))
    ok = np.zeros((k, 2 * m), dtype=bool)
    g = h[:, 0:1] * poly[..., 0] + h[:, 1:2] * poly[..., 1] + h[:, 2:3]
    for a in range(m):
        live = a < count
        b = np.where(a + 1 < count, a + 1, 0)
        va, vb = poly[:, a], poly[rows, b]
        ga, gb = g[:, a], g[rows, b]
        ina, inb = ga >= 0, gb >= 0
        out[:, 2 * a] = va
        ok[:, 2 * a] = live & ina
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.nan_to_num(ga / (ga - gb), nan=0.0, posinf=0.0, neginf=0.0)
        out[:, 2 * a + 1] = va + t[:, None] * (vb - va)
        ok[:, 2 * a + 1] = live & (ina != inb)
    order = np.argsort(~ok, axis=1, kind="stable")[:, : m + 1]
    res = np.take_along_axis(out, order[..., None], axis=1)
    cnt = ok.sum(axis=1)
    pad = np.arange(m + 1)[None, :] >= cnt[:, None]
    res = np.where(pad[..., None], res[:, :1], res)
    return res, np.minimum(cnt, m + 1)


def _edge_table(ring: Ring, alpha: float, outward: bool) -> np.ndarray:
    """Per-edge columns used by :func:`_half_planes`, one contiguous row each.

    Rows: normal (x, y), normal turned by -alpha (x, y), turned by +alpha
    (x, y), tangent (x, y), start vertex (x, y). The normal is the inward one,
    or the outward one when ``outward``.
    """
    n = -ring.normals if outward else ring.normals
    c, s = np.cos(alpha), np.sin(alpha)
    nx, ny = n[:, 0], n[:, 1]
    return np.ascontiguousarray(
        np.stack(
            [
                nx,
                ny,
                c * nx + s * ny,
                -s * nx + c * ny,
                c * nx - s * ny,
                s * nx + c * ny,
                ring.tangents[:, 0],
                ring.tangents[:, 1],
                ring.vertices[:, 0],
                ring.vertices[:, 1],
            ]
        )
    )


def _half_planes(table1: np.ndarray, table2: np.ndarray, i: np.ndarray, j: np.ndarray):
    """The two lines bounding the double cone of ``C_i cap -C'_j``, in (s, s2).

    With ``m = -n'_j`` at angle ``delta`` from ``n_i`` (|delta| < 2 alpha), the
    cone ``C_i cap -C'_j`` spans from ray ``b1`` (the later of ``n_i`` and ``m``
    turned by ``-alpha``) to ray ``b2`` (the earlier of both turned by
    ``+alpha``). Returns ``g1 = cross(b1, d)`` and ``g2 = cross(d, b2)`` as
    coefficient triples ``(A, B, C)`` of ``A s + B s2 + C`` for
    ``d(s, s2) = D + s2 t2 - s t1``; squeezing grasps have both positive.
    ``table1`` and ``table2`` are the rings' :func:`_edge_table` (inward for
    the first ring, outward for the second).
    """
    e1 = table1[:, i]
    e2 = table2[:, j]
    n1x, n1y, mi1x, mi1y, pl1x, pl1y, t1x, t1y, v1x, v1y = e1
    mx, my, mi2x, mi2y, pl2x, pl2y, t2x, t2y, v2x, v2y = e2
    ccw = (n1x * my - n1y * mx) > 0  # delta > 0
    b1x = np.where(ccw, mi2x, mi1x)
    b1y = np.where(ccw, mi2y, mi1y)
    b2x = np.where(ccw, pl1x, pl2x)
    b2y = np.where(ccw, pl1y, pl2y)
    dx = v2x - v1x
    dy = v2y - v1y
    g1 = (b1y * t1x - b1x * t1y, b1x * t2y - b1y * t2x, b1x * dy - b1y * dx)
    g2 = (b2x * t1y - b2y * t1x, b2y * t2x - b2x * t2y, b2y * dx - b2x * dy)
    return g1, g2


def _eval(h, s, s2):
    return h[0] * s + h[1] * s2 + h[2]


def _depth(lo, up, l1: np.ndarray, l2: np.ndarray) -> np.ndarray:
    """Max over the cell of ``min(lo, up)``: positive iff the piece has interior.

    ``lo`` and ``up`` are coefficient triples. The maximum of the minimum of
    two affine functions over a box is attained at a box corner or where the
    crease ``lo == up`` meets a box edge.
    """
    zero = np.zeros_like(l1)
    best = np.full(l1.shape, -np.inf)
    for s, s2 in ((zero, zero), (l1, zero), (zero, l2), (l1, l2)):
        best = np.maximum(best, np.minimum(_eval(lo, s, s2), _eval(up, s, s2)))
    d = (lo[0] - up[0], lo[1] - up[1], lo[2] - up[2])
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for fixed_s, val in ((True, zero), (True, l1), (False, zero), (False, l2)):
            if fixed_s:
                s, s2 = val, -(d[0] * val + d[2]) / d[1]
                inside = (s2 >= 0) & (s2 <= l2)
            else:
                s2, s = val, -(d[1] * val + d[2]) / d[0]
                inside = (s >= 0) & (s <= l1)
            v = np.minimum(_eval(lo, s, s2), _eval(up, s, s2))
            best = np.where(inside & np.isfinite(v), np.maximum(best, v), best)
    return best


def _pieces(ring1: Ring, ring2: Ring, tables, i, j, kinds, tol: float):
    """Non-empty pieces among candidate pairs: ``(ij, kind, lower, upper)``."""
    g1, g2 = _half_planes(*tables, i, j)
    l1, l2 = ring1.edge_lengths[i], ring2.edge_lengths[j]
    # squeezing half-planes: g1 is the lower one (its A = b1 . n_i and
    # B = b1 . (-n'_j) are >= cos(alpha) > 0 because b1 lies in both cones)
    # and g2 the upper one; the stretching ones are their negatives with the
    # roles swapped: lower = -upper_squeeze, upper = -lower_squeeze
    lo, up = g1, g2
    lo_ur = lo[0] * l1 + lo[1] * l2 + lo[2]  # lower line at the upper-right corner
    up_ur = up[0] * l1 + up[1] * l2 + up[2]
    found = []
    for kind in kinds:
        # cheap necessary test: the lower line admits the cell's upper-right
        # corner and the upper line its lower-left corner
        if kind == 1:
            sel = np.flatnonzero((lo_ur > tol) & (up[2] > tol))
            los = tuple(x[sel] for x in lo)
            ups = tuple(x[sel] for x in up)
        else:
            sel = np.flatnonzero((-up_ur > tol) & (-lo[2] > tol))
            los = tuple(-x[sel] for x in up)
            ups = tuple(-x[sel] for x in lo)
        depth = _depth(los, ups, l1[sel], l2[sel])
        keep = depth > tol
        found.append((sel[keep], kind, los, ups, keep, depth[keep]))
    parts = [np.concatenate(x) for x in zip(*[
        (
            sel,
            np.full(sel.shape, kind, dtype=np.int8),
            np.column_stack([x[keep] for x in los]),
            np.column_stack([x[keep] for x in ups]),
            depth,
        )
        for sel, kind, los, ups, keep, depth in found
    ], strict=True)]  # fmt: skip
    pick, kind, lower, upper, depth = parts
    if len(found) > 1:
        # a valid object's cell meets only one half of the double cone (its
        # edges do not cross); should rounding give both, keep the deeper piece
        order = np.lexsort((-depth, pick))
        pick, kind, lower, upper = pick[order], kind[order], lower[order], upper[order]
        first = np.ones(pick.shape, dtype=bool)
        first[1:] = pick[1:] != pick[:-1]
        pick, kind, lower, upper = pick[first], kind[first], lower[first], upper[first]
    return np.column_stack([i[pick], j[pick]]), kind, lower, upper


def graspable_cells(
    obj: GraspObject, rings: tuple[int, int], alpha: float, mode: str = "both"
) -> CellSet:
    """Every non-empty graspable piece G_ij of a ring pair.

    Parameters
    ----------
    obj : GraspObject
        The validated object.
    rings : (int, int)
        Ring of finger 1 and ring of finger 2.
    alpha : float
        Friction half-angle in radians, in [0, pi/2).
    mode : {"both", "squeeze", "stretch"}
        Which grasps count.

    Returns
    -------
    CellSet

    Notes
    -----
    O(n log n' + k) for k candidate pairs (at most n n'), every step
    vectorised over the pairs. Each piece is exact: the cell cut by the two
    lines of the double cone ``C_i cap -C'_j`` (Nguyen's condition), never
    sampled. A cell meets both the squeezing and the stretching half of the
    double cone only where its two edges cross, which a valid object rules
    out, so each piece is one convex polygon of at most six vertices.

    References
    ----------
    .. [1] T. Phoka et al., "Planning optimal independent contact regions for
       two-fingered force-closure grasp of a polygon", 2007, section III-A.
    """
    if mode not in MODES:
        raise ParameterError(f"mode must be one of {', '.join(MODES)}; got {mode!r}")
    r1, r2 = rings
    ring1, ring2 = obj.rings[r1], obj.rings[r2]
    tol = CORNER_RTOL * obj.scale
    kinds = [k for k in (1, -1) if mode == "both" or (k == 1) == (mode == "squeeze")]
    blocks: tuple[list, list, list, list] = ([], [], [], [])
    if alpha > 0:
        _, lo, hi = _windows(ring1, ring2, alpha)
        # per-edge data, made once for all blocks
        tables = (
            _edge_table(ring1, alpha, outward=False),
            _edge_table(ring2, alpha, outward=True),
        )
        cum = np.concatenate([[0], np.cumsum(hi - lo)])
        # blocks of edges with about BLOCK_PAIRS candidate pairs each
        cuts = np.unique(np.searchsorted(cum, np.arange(0, cum[-1], BLOCK_PAIRS), side="right") - 1)
        cuts = np.concatenate([cuts, [ring1.n]])
        for e0, e1 in zip(cuts[:-1], cuts[1:], strict=True):
            i, j = candidate_pairs(ring1, ring2, alpha, slice(int(e0), int(e1)))
            ij, kind, lower, upper = _pieces(ring1, ring2, tables, i, j, kinds, tol)
            for store, part in zip(blocks, (ij, kind, lower, upper), strict=True):
                store.append(part)
    if len(blocks[1]) == 0:
        empty = np.zeros((0, 3))
        ij, kind, lower, upper = np.zeros((0, 2), dtype=np.intp), np.zeros(0, np.int8), empty, empty
    else:
        ij = np.concatenate(blocks[0])
        kind, lower, upper = (np.concatenate(x) for x in blocks[1:])
    # sorted by (i, j): i runs in order already, so the stable sort is cheap
    order = np.argsort(ij[:, 0].astype(np.int64) * ring2.n + ij[:, 1], kind="stable")
    ij, kind, lower, upper = ij[order], kind[order], lower[order], upper[order]
    i, j = ij[:, 0], ij[:, 1]
    l1, l2 = ring1.edge_lengths[i], ring2.edge_lengths[j]
    zero = np.zeros_like(l1)
    lo_t, up_t = lower.T, upper.T
    corners = np.column_stack(
        [
            np.minimum(_eval(lo_t, s_, s2_), _eval(up_t, s_, s2_))
            for s_, s2_ in ((zero, zero), (l1, zero), (zero, l2), (l1, l2))
        ]
    )
    label = np.where(np.all(corners >= -tol, axis=1), FULL, PARTIAL).astype(np.int8)
    return CellSet(
        ring1=ring1,
        ring2=ring2,
        i=i,
        j=j,
        lower=lower,
        upper=upper,
        kind=kind,
        label=label,
        corners=corners,
        tol=tol,
        alpha=alpha,
        mode=mode,
    )


def piece_polygons(cells: CellSet) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of every piece, in global ``(u, u2)`` coordinates.

    Parameters
    ----------
    cells : CellSet
        The pieces of one ring pair.

    Returns
    -------
    polygons : (k, 6, 2) ndarray
        Counter-clockwise vertices; rows past ``counts`` repeat the first one.
    counts : (k,) ndarray of int

    Notes
    -----
    O(k): the cell box clipped by the two half-planes (Sutherland-Hodgman,
    vectorised over the pieces).
    """
    l1, l2 = cells.sizes
    k = len(cells)
    box = np.zeros((k, 4, 2))
    box[:, 1, 0] = l1
    box[:, 2, 0] = l1
    box[:, 2, 1] = l2
    box[:, 3, 1] = l2
    poly, cnt = _clip(box, np.full(k, 4), cells.lower)
    poly, cnt = _clip(poly, cnt, cells.upper)
    poly = poly[:, :6].copy()
    poly[..., 0] += cells.ring1.arc[cells.i][:, None]
    poly[..., 1] += cells.ring2.arc[cells.j][:, None]
    return poly, np.minimum(cnt, 6)
