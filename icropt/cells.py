"""The graspable pieces G_ij of the configuration space, all edge pairs at once.

For edge ``i`` of ring ``r`` and edge ``j`` of ring ``r2`` the configuration
cell is ``[arc_i, arc_{i+1}] x [arc2_j, arc2_{j+1}]`` (arc length of finger 1 by
arc length of finger 2). Its graspable piece G_ij is the cell cut by at most
two lines (paper, section III-A). We keep a piece in the cell's local
coordinates ``(s, s2) = (u - arc_i, u2 - arc2_j)`` as two half-planes

* ``lower``: ``A s + B s2 + C >= 0`` with ``A, B > 0`` -- seen from a rectangle
  inside the cell it constrains only the rectangle's lower-left corner;
* ``upper``: ``A s + B s2 + C >= 0`` with ``A, B < 0`` -- it constrains only
  the upper-right corner (``docs/algorithms.md``, section 1),

and the values of ``min(lower, upper)`` at its four corners.

The candidate edge pairs and their half-planes come from the force-closure
condition of :mod:`icropt.force_closure.half_planes`; this module lays them out.

On smooth, finely tessellated objects almost every non-empty cell is *full*
(the piece is the whole cell, with a margin). Those cells are kept as *runs*:
``(i, j0, j1)``, the full cells ``(i, j0) .. (i, j1)`` of one column, with no
floating-point data at all. Every other non-empty cell is an *explicit* piece
with its half-planes and corner values. So memory and most of the work grow
with G's boundary, not with its area.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import NamedTuple

import numpy as np

from .errors import ParameterError, TooLargeError
from .force_closure.half_planes import candidate_pairs, cone_windows, edge_tables, half_planes
from .geometry import GraspObject, Ring, rotation_period
from .interval_sets import ragged_ranges
from .options import MODES
from .tolerances import CORNER_RTOL, SYMMETRY_RTOL
from .width import corner_margins, piece_min_distance

__all__ = [
    "MODES",
    "FULL",
    "PARTIAL",
    "CellSet",
    "graspable_cells",
    "transposed",
    "piece_polygons",
    "piece_sums",
]

#: Candidate edge pairs processed at a time (bounds memory, keeps arrays in cache).
BLOCK_PAIRS = 1 << 14
FULL, PARTIAL = 2, 1
#: Corner order of :attr:`CellSet.corners`.
LL, LR, UL, UR = 0, 1, 2, 3


class _KindPieces(NamedTuple):
    """The pieces one half of the double cone (one grasp kind) cuts from a block's cells.

    Built by :func:`_block` for each kind in turn; a plain tuple underneath
    (a handful per block, so the names cost nothing).
    """

    pairs: np.ndarray
    """Indices into the block's candidate pairs of the kept pieces (depth > tol), ascending."""
    kind: int
    """+1 (squeezing) or -1 (stretching)."""
    lower: tuple
    """Lower half-plane ``(A, B, C)``, one array each, over every examined candidate."""
    upper: tuple
    """Upper half-plane ``(A, B, C)``, likewise over every examined candidate."""
    kept: np.ndarray
    """Bool mask over the examined candidates: which of them :attr:`pairs` keeps."""
    depth: np.ndarray
    """Max over the cell of ``min(lower, upper)`` of each kept piece."""
    corners: np.ndarray
    """``min(lower, upper)`` at the kept pieces' cell corners LL, LR, UL, UR, (k, 4)."""


class _BlockPieces(NamedTuple):
    """The explicit pieces of one block of candidate pairs, sorted by (i, j).

    Returned by :func:`_block`; :func:`graspable_cells` concatenates the
    blocks' fields into a :class:`CellSet`.
    """

    i: np.ndarray
    """Edge of ring 1 of each piece."""
    j: np.ndarray
    """Edge of ring 2 of each piece."""
    kind: np.ndarray
    """+1 squeezing, -1 stretching (int8)."""
    lower: np.ndarray
    """Lower half-planes ``(A, B, C)``, (k, 3)."""
    upper: np.ndarray
    """Upper half-planes ``(A, B, C)``, (k, 3)."""
    margins: np.ndarray | None
    """With a width limit, ``W - |p - p'|`` at each piece's corners, (k, 4); else None."""
    corners: np.ndarray
    """``min(lower, upper)`` at each piece's cell corners LL, LR, UL, UR, (k, 4)."""


@dataclass(frozen=True, eq=False)
class CellSet:
    """Non-empty graspable pieces of one ring pair: explicit pieces and runs of full cells.

    Attributes
    ----------
    ring1, ring2 : Ring
        The rings of finger 1 (u axis) and finger 2 (u2 axis).
    i, j : (k,) ndarray of int
        Edge indices of each explicit piece, sorted by (i, j).
    lower, upper : (k, 3) ndarray
        Half-planes ``(A, B, C)`` in local cell coordinates (module docstring).
    kind : (k,) ndarray of int8
        +1 for squeezing pieces, -1 for stretching ones.
    label : (k,) ndarray of int8
        :data:`FULL` when the piece holds its whole cell (within ``tol``),
        else :data:`PARTIAL`.
    corners : (k, 4) ndarray
        ``min(lower, upper)`` at the cell's corners, in the order lower-left,
        lower-right, upper-left, upper-right: a corner lies in the piece when
        its value is >= ``-tol``, strictly inside when > ``tol``.
    run_i, run_j0, run_j1 : (r,) ndarray of int
        Runs of *strictly* full cells (every corner value > ``tol``): cells
        ``(run_i, run_j0) .. (run_i, run_j1)``, sorted by (i, j0); adjacent
        runs of one column may follow each other.
    run_kind : (r,) ndarray of int8
        Squeeze (+1) or stretch (-1), the same along a run.
    tol : float
        Length tolerance used for the labels (relative to the object's size).
    alpha : float
        Friction half-angle in radians.
    mode : str
        Grasps kept: "both", "squeeze" or "stretch".
    max_width : float or None
        The width limit the pieces are cut to (:mod:`icropt.width`), if any.
    wcut : (k,) ndarray of bool or None
        With a width limit: whether the limit may cut each explicit piece (a
        corner is not strictly within it).
    twin : (k,) ndarray of int or None
        On one ring, when the pieces ``(i, j)`` with ``i < j`` were computed and
        the others taken as their mirror images: the index of each explicit
        piece's mirror image ``(j, i)``. None otherwise.
    period : int or None
        On one ring, its rotation period ``p``
        (:func:`icropt.geometry.rotation_period`): the pieces of cell
        ``(i + p, j + p)`` are those of ``(i, j)`` on a ring within
        :data:`~icropt.tolerances.SYMMETRY_RTOL` of an exactly symmetric one
        (``p == n`` when there is no such symmetry). None on two rings.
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
    run_i: np.ndarray = field(repr=False)
    run_j0: np.ndarray = field(repr=False)
    run_j1: np.ndarray = field(repr=False)
    run_kind: np.ndarray = field(repr=False)
    tol: float = 0.0
    alpha: float = 0.0
    mode: str = "both"
    max_width: float | None = None
    wcut: np.ndarray | None = field(default=None, repr=False)
    twin: np.ndarray | None = field(default=None, repr=False)
    period: int | None = None

    @property
    def same_ring(self) -> bool:
        """Whether both fingers are on the same ring."""
        return self.ring1 is self.ring2

    @property
    def n_explicit(self) -> int:
        """Number of explicit pieces."""
        return int(self.i.shape[0])

    @property
    def n_full_runs(self) -> int:
        """Number of full runs."""
        return int(self.run_i.shape[0])

    def __len__(self) -> int:
        """Number of non-empty pieces (explicit ones plus the full cells of the runs)."""
        return self.n_explicit + int(np.sum(self.run_j1 - self.run_j0 + 1))

    @property
    def sizes(self) -> tuple[np.ndarray, np.ndarray]:
        """Edge lengths ``(l1, l2)`` of each explicit piece's cell."""
        return self.ring1.edge_lengths[self.i], self.ring2.edge_lengths[self.j]

    def expanded(self) -> CellSet:
        """The same pieces with every full cell made explicit (no runs).

        Meant for small inputs (tests, references, pictures): it takes memory
        and time in proportion to the number of pieces, not to G's boundary.
        """
        if self.n_full_runs == 0:
            return self
        counts = self.run_j1 - self.run_j0 + 1
        fi = np.repeat(self.run_i, counts)
        fj = ragged_ranges(self.run_j0, counts)
        fk = np.repeat(self.run_kind, counts)
        tables = edge_tables(self.ring1, self.ring2, self.alpha)
        g1, g2 = half_planes(*tables, fi, fj)
        sq = fk > 0
        lo = np.where(sq[:, None], np.column_stack(g1), -np.column_stack(g2))
        up = np.where(sq[:, None], np.column_stack(g2), -np.column_stack(g1))
        corners = _corner_values(self.ring1, self.ring2, fi, fj, lo, up)
        i = np.concatenate([self.i, fi])
        j = np.concatenate([self.j, fj])
        order = np.argsort(i.astype(np.int64) * self.ring2.n + j, kind="stable")
        empty = np.zeros(0, dtype=np.int64)
        return replace(
            self,
            i=i[order],
            j=j[order],
            lower=np.vstack([self.lower, lo])[order],
            upper=np.vstack([self.upper, up])[order],
            kind=np.concatenate([self.kind, fk])[order],
            label=np.concatenate([self.label, np.full(fi.shape, FULL, dtype=np.int8)])[order],
            corners=np.vstack([self.corners, corners])[order],
            wcut=None
            if self.wcut is None
            else np.concatenate([self.wcut, np.zeros(fi.shape, dtype=bool)])[order],
            twin=None,
            run_i=empty,
            run_j0=empty,
            run_j1=empty,
            run_kind=np.zeros(0, dtype=np.int8),
        )


def _eval(h, s, s2):
    return h[0] * s + h[1] * s2 + h[2]


def _depth(lo, up, l1: np.ndarray, l2: np.ndarray, tol: float):
    """Max over the cell of ``min(lo, up)`` (positive iff the piece has interior),
    exact where it is at most ``tol``, and the values at the cell's corners.

    ``lo`` and ``up`` are coefficient triples. The maximum of the minimum of
    two affine functions over a box is attained at a box corner or where the
    crease ``lo == up`` meets a box edge; the crease is only looked at where
    no corner is beyond ``tol``. Returns ``(depth, corners)``, corners (k, 4)
    in the order LL, LR, UL, UR.
    """
    zero = np.zeros_like(l1)
    corners = np.empty((l1.shape[0], 4))
    for col, (s, s2) in enumerate(((zero, zero), (l1, zero), (zero, l2), (l1, l2))):
        corners[:, col] = np.minimum(_eval(lo, s, s2), _eval(up, s, s2))
    best = corners.max(axis=1)
    k = np.flatnonzero(best <= tol)
    if k.shape[0] == 0:
        return best, corners
    lo = tuple(x[k] for x in lo)
    up = tuple(x[k] for x in up)
    l1, l2 = l1[k], l2[k]
    zero = zero[k]
    sub = best[k]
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
            sub = np.where(inside & np.isfinite(v), np.maximum(sub, v), sub)
    best[k] = sub
    return best, corners


def _corner_values(ring1: Ring, ring2: Ring, i, j, lower, upper) -> np.ndarray:
    return _local_corner_values(ring1.edge_lengths[i], ring2.edge_lengths[j], lower, upper)


def _local_corner_values(l1, l2, lower, upper) -> np.ndarray:
    """``min(lower, upper)`` at the cells' corners LL, LR, UL, UR, (k, 4)."""
    out = np.empty((l1.shape[0], 4))
    for h, first in ((lower, True), (upper, False)):
        A, B, C = h[:, 0], h[:, 1], h[:, 2]
        for col, v in enumerate((C, A * l1 + C, B * l2 + C, A * l1 + B * l2 + C)):
            out[:, col] = v if first else np.minimum(out[:, col], v)
    return out


def _block(ring1: Ring, ring2: Ring, tables, i, j, kinds, tol: float, width=None):
    """Pieces among one block of candidate pairs (sorted by i).

    Returns the explicit pieces (a :class:`_BlockPieces`) and the strictly
    full cells ``(i, j, kind)``, both sorted by (i, j). With a width limit,
    ``margins`` holds ``W - |p - p'|`` at each explicit piece's corners, and a
    full cell is one whose corners are also strictly within the limit.
    """
    g1, g2 = half_planes(*tables, i, j)
    l1, l2 = ring1.edge_lengths[i], ring2.edge_lengths[j]
    # squeezing: lower = g1 (increasing in s and s2), upper = g2 (decreasing);
    # stretching: lower = -g2, upper = -g1. Their values at the cell's corners:
    lo_ll = g1[2]
    lo_ur = g1[0] * l1 + g1[1] * l2 + g1[2]
    up_ll = g2[2]
    up_ur = g2[0] * l1 + g2[1] * l2 + g2[2]
    full = np.zeros(i.shape, dtype=bool)
    fkind = np.zeros(i.shape, dtype=np.int8)
    maybes = []
    for kind in kinds:
        if kind == 1:
            strict = (lo_ll > tol) & (up_ur > tol)
            maybe = (lo_ur > tol) & (up_ll > tol)
        else:
            strict = (-up_ll > tol) & (-lo_ur > tol)
            maybe = (-up_ur > tol) & (-lo_ll > tol)
        strict &= ~full
        fkind = np.where(strict, np.int8(kind), fkind)
        full |= strict
        maybes.append(maybe)
    found: list[_KindPieces] = []
    for kind, maybe in zip(kinds, maybes, strict=True):
        # only where this half of the double cone may reach into the cell
        sel = np.flatnonzero(maybe & ~full)
        if kind == 1:
            los = tuple(x[sel] for x in g1)
            ups = tuple(x[sel] for x in g2)
        else:
            los = tuple(-x[sel] for x in g2)
            ups = tuple(-x[sel] for x in g1)
        depth, corners = _depth(los, ups, l1[sel], l2[sel], tol)
        keep = depth > tol
        found.append(_KindPieces(sel[keep], kind, los, ups, keep, depth[keep], corners[keep]))
    if len(found) > 1:
        # a valid object's cell meets only one half of the double cone (its
        # edges do not cross); should rounding give both, keep the deeper piece
        # (the first kind's on a tie)
        first, second = found
        p1, d1, p2, d2 = first.pairs, first.depth, second.pairs, second.depth
        where1 = np.full(i.shape, -1, dtype=np.int64)
        where1[p1] = np.arange(p1.shape[0])
        k2 = np.flatnonzero(where1[p2] >= 0)
        if k2.shape[0]:
            k1 = where1[p2[k2]]
            second_wins = d2[k2] > d1[k1]
            drops = []
            for f, k in zip(found, (k1[second_wins], k2[~second_wins]), strict=True):
                keep = np.ones(f.pairs.shape[0], dtype=bool)
                keep[k] = False
                whole = np.flatnonzero(f.kept)
                mask = f.kept.copy()
                mask[whole[~keep]] = False
                drops.append(
                    f._replace(
                        pairs=f.pairs[keep],
                        kept=mask,
                        depth=f.depth[keep],
                        corners=f.corners[keep],
                    )
                )
            found = drops
    pick = np.concatenate([f.pairs for f in found])
    kind = np.concatenate([np.full(f.pairs.shape, f.kind, dtype=np.int8) for f in found])
    lower = np.vstack([np.column_stack([x[f.kept] for x in f.lower]) for f in found])
    upper = np.vstack([np.column_stack([x[f.kept] for x in f.upper]) for f in found])
    corners = np.vstack([f.corners for f in found])
    margins = None
    if width is not None:
        # a full cell with a corner beyond the width limit becomes explicit
        fsel = np.flatnonzero(full)
        wm_full = corner_margins(ring1, ring2, i[fsel], j[fsel], width)
        out = ~np.all(wm_full > tol, axis=1)
        moved = fsel[out]
        full[moved] = False
        sq = fkind[moved] > 0
        g1m = np.column_stack([x[moved] for x in g1])
        g2m = np.column_stack([x[moved] for x in g2])
        pick = np.concatenate([pick, moved])
        kind = np.concatenate([kind, fkind[moved]])
        lo_m, up_m = np.where(sq[:, None], g1m, -g2m), np.where(sq[:, None], g2m, -g1m)
        lower = np.vstack([lower, lo_m])
        upper = np.vstack([upper, up_m])
        corners = np.vstack([corners, _local_corner_values(l1[moved], l2[moved], lo_m, up_m)])
        # an explicit piece stays only if some of it is within the limit
        margins = corner_margins(ring1, ring2, i[pick], j[pick], width)
        check = np.flatnonzero(~np.all(margins >= -tol, axis=1))
        if check.shape[0]:
            ii, jj = i[pick[check]], j[pick[check]]
            poly, cnt = local_polygons(
                ring1.edge_lengths[ii], ring2.edge_lengths[jj], lower[check], upper[check]
            )
            near = piece_min_distance(ring1, ring2, ii, jj, poly, cnt) <= width + tol
            keep = np.ones(pick.shape, dtype=bool)
            keep[check[~near]] = False
            pick, kind, lower, upper = pick[keep], kind[keep], lower[keep], upper[keep]
            margins, corners = margins[keep], corners[keep]
    n2 = ring2.n
    # sort both by (i, j); the candidates run by i already, in angle order of
    # j, which is index order on convex stretches: a stable sort is cheap
    key = i[pick].astype(np.int64) * n2 + j[pick]
    order = np.argsort(key, kind="stable")
    lower, upper = lower[order], upper[order]
    explicit = _BlockPieces(
        i=i[pick][order],
        j=j[pick][order],
        kind=kind[order],
        lower=lower,
        upper=upper,
        margins=None if margins is None else margins[order],
        corners=corners[order],
    )
    fsel = np.flatnonzero(full)
    fkey = i[fsel].astype(np.int64) * n2 + j[fsel]
    forder = np.argsort(fkey, kind="stable")
    fsel = fsel[forder]
    return explicit, (i[fsel], j[fsel], fkind[fsel])


def _runs(fi: np.ndarray, fj: np.ndarray, fk: np.ndarray):
    """Runs of consecutive rows among full cells sorted by (i, j)."""
    if fi.shape[0] == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, z, np.zeros(0, dtype=np.int8)
    brk = np.ones(fi.shape[0], dtype=bool)
    brk[1:] = (fi[1:] != fi[:-1]) | (fj[1:] != fj[:-1] + 1) | (fk[1:] != fk[:-1])
    starts = np.flatnonzero(brk)
    ends = np.append(starts[1:], fi.shape[0]) - 1
    return (
        fi[starts].astype(np.int64),
        fj[starts].astype(np.int64),
        fj[ends].astype(np.int64),
        fk[starts],
    )


def graspable_cells(
    obj: GraspObject,
    rings: tuple[int, int],
    alpha: float,
    mode: str = "both",
    *,
    max_explicit: int | None = None,
    max_width: float | None = None,
    mirror: bool = True,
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
    max_explicit : int, optional
        Refuse to hold more than this many explicit pieces, counting a run of
        full cells as a third of one (they are the memory).
    max_width : float, optional
        The gripper's maximum opening: a piece is cut to the contact pairs at
        most this far apart (:mod:`icropt.width`). Its corner values then also
        hold the width margin, and a cell is full only if its corners are
        strictly within the limit too.
    mirror : bool, optional
        On one ring, compute the pieces ``(i, j)`` with ``i < j`` only and take
        every other one as the mirror image of its twin ``(j, i)``: force
        closure does not depend on which finger is which, so G is symmetric
        about ``u = u'`` (exactly so, then, in floating point too). False
        computes every pair.

    Returns
    -------
    CellSet

    Raises
    ------
    icropt.errors.TooLargeError
        As soon as the explicit pieces exceed ``max_explicit``.

    Notes
    -----
    O(n log n' + k) for k candidate pairs (at most n n'), every step
    vectorised over blocks of :data:`BLOCK_PAIRS` pairs; memory in
    proportion to the explicit pieces and runs kept, not to k. Each piece is
    exact: the cell cut by the two lines of the double cone
    ``C_i cap -C'_j`` (Nguyen's condition), never sampled. A cell meets both
    the squeezing and the stretching half of the double cone only where its
    two edges cross, which a valid object rules out, so each piece is one
    convex polygon of at most six vertices. On one ring, mirroring halves the
    work (:func:`transposed`, in O(k log k) on nearly sorted keys).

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
    mirror = mirror and ring1 is ring2
    # with mirroring, every piece computed is held twice
    weight = 2 if mirror else 1
    ex: list[_BlockPieces] = []
    fu: list[tuple] = []
    held = 0
    if alpha > 0:
        windows = cone_windows(ring1, ring2, alpha)
        _, lo, hi = windows
        tables = edge_tables(ring1, ring2, alpha)
        cum = np.concatenate([[0], np.cumsum(hi - lo)])
        # blocks of whole edges with about BLOCK_PAIRS candidate pairs each
        cuts = np.unique(np.searchsorted(cum, np.arange(0, cum[-1], BLOCK_PAIRS), side="right") - 1)
        cuts = np.concatenate([cuts, [ring1.n]])
        for e0, e1 in zip(cuts[:-1], cuts[1:], strict=True):
            i, j = candidate_pairs(
                ring1, ring2, alpha, slice(int(e0), int(e1)), windows, above=mirror
            )
            if i.shape[0] == 0:
                continue
            explicit, full = _block(ring1, ring2, tables, i, j, kinds, tol, max_width)
            ex.append(explicit)
            fu.append(_runs(*full))
            # a run costs about a third of an explicit piece (no half-planes)
            held += weight * (explicit.i.shape[0] + fu[-1][0].shape[0] // 3)
            if max_explicit is not None and held > max_explicit:
                raise TooLargeError(
                    f"the object's graspable set has more than {max_explicit:,} partial "
                    f"pieces (rings {r1} and {r2}, after {int(e1)} of {ring1.n} edges), more "
                    "than fit in memory; simplify the outline first, e.g. with shapely's "
                    "simplify(tolerance) or the CLI's --simplify TOL"
                )
    margins = None
    if ex:
        i = np.concatenate([e.i for e in ex])
        j = np.concatenate([e.j for e in ex])
        kind = np.concatenate([e.kind for e in ex])
        lower = np.concatenate([e.lower for e in ex])
        upper = np.concatenate([e.upper for e in ex])
        if max_width is not None:
            margins = np.vstack([e.margins for e in ex])
        run_i, run_j0, run_j1, run_kind = (np.concatenate(x) for x in zip(*fu, strict=True))
    else:
        z = np.zeros(0, dtype=np.int64)
        i, j, kind = z, z, np.zeros(0, dtype=np.int8)
        lower = upper = np.zeros((0, 3))
        run_i, run_j0, run_j1, run_kind = z, z, z, np.zeros(0, dtype=np.int8)
        if max_width is not None:
            margins = np.zeros((0, 4))
    i, j = i.astype(np.int64), j.astype(np.int64)
    corners = np.vstack([e.corners for e in ex]) if ex else np.zeros((0, 4))
    wcut = None
    if margins is not None:
        # the width margin joins the corner values: a corner is in the piece only
        # if it is within the limit too
        corners = np.minimum(corners, margins)
        wcut = ~np.all(margins > tol, axis=1)
    label = np.where(np.all(corners >= -tol, axis=1), FULL, PARTIAL).astype(np.int8)
    cells = CellSet(
        ring1=ring1,
        ring2=ring2,
        i=i,
        j=j,
        lower=lower,
        upper=upper,
        kind=kind,
        label=label,
        corners=corners,
        run_i=run_i,
        run_j0=run_j0,
        run_j1=run_j1,
        run_kind=run_kind,
        tol=tol,
        alpha=alpha,
        mode=mode,
        max_width=max_width,
        wcut=wcut,
        period=rotation_period(ring1, SYMMETRY_RTOL * obj.scale) if ring1 is ring2 else None,
    )
    return _with_mirror(cells) if mirror else cells


def _by_second(i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Permutation sorting pairs given sorted by (i, j) by (j, i) instead.

    A stable sort by ``j`` alone; on the nearly sorted keys of a cell set
    (runs of increasing ``j`` per column) the merge sort is close to linear.
    """
    return np.argsort(j, kind="stable")


#: Full cells expanded at a time by :func:`_transposed_runs` (bounds its memory).
TRANSPOSE_CELLS = 1 << 18


def _transposed_runs(cells: CellSet):
    """Runs of the full cells ``(j, i)`` for the full cells ``(i, j)`` of ``cells``.

    The runs are expanded to cells a band of new columns ``j`` at a time,
    about :data:`TRANSPOSE_CELLS` cells each, so that memory stays bounded on
    smooth objects (millions of full cells in a few thousand runs).
    """
    i0, j0, j1, kind = cells.run_i, cells.run_j0, cells.run_j1, cells.run_kind
    if i0.shape[0] == 0:
        return _runs(i0, j0, kind)
    # cells per new column, to cut the columns into bands of about equal size
    top = int(j1.max()) + 2
    per = np.cumsum(np.bincount(j0, minlength=top) - np.bincount(j1 + 1, minlength=top))
    cum = np.cumsum(per)
    cuts = np.unique(np.searchsorted(cum, np.arange(0, cum[-1], TRANSPOSE_CELLS), side="right"))
    cuts = np.concatenate([[0], cuts[cuts > 0], [top]])
    parts = []
    for c0, c1 in zip(cuts[:-1], cuts[1:], strict=True):
        lo, hi = np.maximum(j0, c0), np.minimum(j1, c1 - 1)
        sel = np.flatnonzero(lo <= hi)
        n = hi[sel] - lo[sel] + 1
        fi = np.repeat(i0[sel], n)
        fj = ragged_ranges(lo[sel], n)
        fk = np.repeat(kind[sel], n)
        order = _by_second(fi, fj)
        parts.append(_runs(fj[order], fi[order], fk[order]))
    return tuple(np.concatenate(x) for x in zip(*parts, strict=True))


#: How each per-piece field of a piece's mirror image ``(j, i)`` comes from
#: the piece ``(i, j)``: the field it is read from, and the columns swapped
#: (half-plane coefficients ``(A, B, C)`` with the axes swapped; corners LR and
#: UL trading places).
_IMAGE = {
    "i": ("j", None),
    "j": ("i", None),
    "lower": ("lower", [1, 0, 2]),
    "upper": ("upper", [1, 0, 2]),
    "kind": ("kind", None),
    "label": ("label", None),
    "corners": ("corners", [LL, UL, LR, UR]),
    "wcut": ("wcut", None),
}


def _image(cells: CellSet, field: str, order: np.ndarray) -> np.ndarray | None:
    """Field ``field`` of the mirror images of the pieces ``order`` of ``cells``."""
    src, swap = _IMAGE[field]
    a = getattr(cells, src)
    if a is None:
        return None
    a = a.take(order, axis=0)
    return a if swap is None else a[:, swap]


def transposed(cells: CellSet) -> CellSet:
    """The pieces of the swapped ring pair (finger 2 along the columns).

    Piece ``(i, j)`` becomes piece ``(j, i)`` with its axes swapped: the
    same contact pairs with the fingers' roles exchanged.

    Parameters
    ----------
    cells : CellSet

    Returns
    -------
    CellSet
        Sorted by (i, j) like every cell set.

    Notes
    -----
    O(k log k + f log f) for k explicit pieces and f full cells (the runs are
    expanded to be transposed).
    """
    eorder = _by_second(cells.i, cells.j)
    run_i, run_j0, run_j1, run_kind = _transposed_runs(cells)
    return replace(
        cells,
        ring1=cells.ring2,
        ring2=cells.ring1,
        **{f: _image(cells, f, eorder) for f in _IMAGE},
        twin=None,
        run_i=run_i,
        run_j0=run_j0,
        run_j1=run_j1,
        run_kind=run_kind,
    )


def _with_mirror(half: CellSet) -> CellSet:
    """One ring's pieces ``(i, j)``, ``i < j``, joined by their mirror images ``(j, i)``."""
    k = half.n_explicit
    eorder = _by_second(half.i, half.j)
    # the mirror images first: in each column their rows (below the diagonal)
    # come before the computed pieces' rows (above it), so a stable sort by
    # column alone sorts the union by (i, j)
    order = np.argsort(np.concatenate([half.j[eorder], half.i]), kind="stable")
    # where each item went: the mirror images (in eorder) and the computed pieces
    where = np.empty(2 * k, dtype=np.int64)
    where[order] = np.arange(2 * k)
    at_mirror, at_own = where[:k], where[k:]
    twin = np.empty(2 * k, dtype=np.int64)
    twin[at_mirror] = at_own[eorder]
    twin[at_own[eorder]] = at_mirror

    def joined(field: str) -> np.ndarray | None:
        # written in place, one field at a time: no temporary of twice the
        # size (fresh memory is what costs on large sets)
        a = getattr(half, field)
        if a is None:
            return None
        out = np.empty((2 * k, *a.shape[1:]), dtype=a.dtype)
        out[at_own] = a
        out[at_mirror] = _image(half, field, eorder)
        return out

    run_i, run_j0, run_j1, run_kind = _transposed_runs(half)
    rorder = np.argsort(np.concatenate([run_i, half.run_i]), kind="stable")
    return replace(
        half,
        **{f: joined(f) for f in _IMAGE},
        twin=twin,
        run_i=np.concatenate([run_i, half.run_i])[rorder],
        run_j0=np.concatenate([run_j0, half.run_j0])[rorder],
        run_j1=np.concatenate([run_j1, half.run_j1])[rorder],
        run_kind=np.concatenate([run_kind, half.run_kind])[rorder],
    )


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


def local_polygons(
    l1: np.ndarray, l2: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of pieces in their cells' local coordinates.

    Parameters
    ----------
    l1, l2 : (k,) ndarray
        Cell sizes.
    lower, upper : (k, 3) ndarray
        The pieces' half-planes.

    Returns
    -------
    polygons : (k, 6, 2) ndarray
        Counter-clockwise vertices; rows past ``counts`` repeat the first one.
    counts : (k,) ndarray of int
    """
    k = l1.shape[0]
    box = np.zeros((k, 4, 2))
    box[:, 1, 0] = l1
    box[:, 2, 0] = l1
    box[:, 2, 1] = l2
    box[:, 3, 1] = l2
    poly, cnt = _clip(box, np.full(k, 4), lower)
    poly, cnt = _clip(poly, cnt, upper)
    return poly[:, :6].copy(), np.minimum(cnt, 6)


def piece_sums(
    l1: np.ndarray, l2: np.ndarray, lower: np.ndarray, upper: np.ndarray, tol: float
) -> np.ndarray:
    """Extremes of ``s + s2`` over pieces, in their cells' local coordinates.

    Parameters
    ----------
    l1, l2 : (k,) ndarray
        Cell sizes.
    lower, upper : (k, 3) ndarray
        The pieces' half-planes.
    tol : float
        Points within ``tol`` of a half-plane count as inside it.

    Returns
    -------
    (k, 2) ndarray
        max ``s + s2`` and min ``s + s2``.

    Notes
    -----
    O(k): a linear function is extreme at a vertex of the piece, and every
    vertex is a box corner, a line's crossing of a box edge, or the two lines'
    crossing: 13 candidates per piece, the feasible ones compared. A crossing
    lies on its line and on its box edge by construction, so only its other
    coordinate and the other line are tested. Rounding can only add
    candidates just outside, so the extremes never shrink.
    """
    k = l1.shape[0]
    hi = np.full(k, -np.inf)
    lo = np.full(k, np.inf)
    (A1, B1, C1), (A2, B2, C2) = np.ascontiguousarray(lower.T), np.ascontiguousarray(upper.T)

    def consider(t, ok):
        np.maximum(hi, np.where(ok, t, -np.inf), out=hi)
        np.minimum(lo, np.where(ok, t, np.inf), out=lo)

    def within(v, top):
        # False for nan and infinities too
        return (v >= -tol) & (v <= top + tol)

    zero = np.zeros(k)
    # the box's corners (x, y): inside when both lines hold there
    for x, y in ((zero, zero), (l1, zero), (zero, l2), (l1, l2)):
        ok = (A1 * x + B1 * y + C1 >= -tol) & (A2 * x + B2 * y + C2 >= -tol)
        consider(x + y, ok)
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        for (A, B, C), (Ao, Bo, Co) in (((A1, B1, C1), (A2, B2, C2)), ((A2, B2, C2), (A1, B1, C1))):
            # a line's crossings of the bottom (y = 0) and top (y = l2) edges ...
            for y in (zero, l2):
                x = -(B * y + C) / A
                consider(x + y, within(x, l1) & (Ao * x + Bo * y + Co >= -tol))
            # ... and of the left (x = 0) and right (x = l1) ones
            for x in (zero, l1):
                y = -(A * x + C) / B
                consider(x + y, within(y, l2) & (Ao * x + Bo * y + Co >= -tol))
        det = A1 * B2 - A2 * B1
        x = (B1 * C2 - B2 * C1) / det
        y = (A2 * C1 - A1 * C2) / det
        consider(x + y, within(x, l1) & within(y, l2))
    out = np.column_stack([hi, lo])
    # a piece too thin for any candidate to pass: fall back on its cell's box
    bad = ~np.isfinite(out)
    if bad.any():
        box = np.column_stack([l1 + l2, np.zeros(k)])
        out[bad] = box[bad]
    return out


def piece_polygons(cells: CellSet) -> tuple[np.ndarray, np.ndarray]:
    """Vertices of every explicit piece, in global ``(u, u2)`` arc-length coordinates.

    Parameters
    ----------
    cells : CellSet
        The pieces of one ring pair (use :meth:`CellSet.expanded` to include
        the full cells of its runs).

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
    poly, cnt = local_polygons(l1, l2, cells.lower, cells.upper)
    poly[..., 0] += cells.ring1.arc[cells.i][:, None]
    poly[..., 1] += cells.ring2.arc[cells.j][:, None]
    return poly, cnt
