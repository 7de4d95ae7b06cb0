"""The practitioner's baseline: sample both fingers on an N x N grid and search it.

This is what one would write without icropt, done as well as numpy allows:

1. sample the boundary at N positions in all, at the centres of a uniform
   grid of cells: ring r of length L_r gets ``N_r = round(N L_r / L)`` of
   them (at least :data:`MIN_RING_SAMPLES`), ``s_k = (k + 1/2) L_r / N_r``; an
   object with one ring gets exactly N;
2. test force closure for all sample pairs at once with the cone test
   (``d = p2 - p1``: squeezing when the angle between ``d`` and ``n1`` and the
   one between ``-d`` and ``n2`` are both below alpha, stretching when the
   angles between ``-d`` and ``n1`` and between ``d`` and ``n2`` are), in
   chunks of rows to bound memory;
3. search each ring pair's periodic boolean grid for the best all-True
   rectangle of at most ``N_r - 1`` cells per side: the grid is tiled 2 x 2 so
   that every rectangle on the torus has a copy, and the classic row-by-row
   "maximal rectangle" dynamic programme (height, left and right extents;
   vectorised across columns, one Python step per row) visits every maximal
   all-True rectangle. Both criteria grow when a rectangle grows, so the best
   maximal rectangle (its sides capped at ``N_r - 1``) is the best rectangle,
   and the search is exact for the grid. For finger 1 on ring r, the grids of
   every ring r2 >= r sit side by side, separated by a False column, so one
   pass over r's rows searches all of them: the work is O(N^2) however many
   rings there are;
4. convert to physical values: ``w`` x ``h`` cells are ``a = w L_r2 / N_r2``
   by ``b = h L_r / N_r``; the value is ``a * b`` (``"area"``) or
   ``min(a, b)`` (``"square"``, which also handles unequal cell sizes, where
   a square of cells is not a square in arc length).

Run ``python benchmarks/baseline.py`` for a self-check: the search against brute
force on small random tori (one and several rings), and the 2 x 1 rectangle at
N = 500 against the exact values.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

import icropt

__all__ = [
    "BaselineResult",
    "baseline",
    "baseline_value",
    "force_closure_grid",
    "ring_samples",
    "search_grid",
    "search_blocks",
]

#: Sample pairs tested per chunk (bounds the work arrays to a few tens of MiB).
CHUNK_PAIRS = 1 << 21
#: Fewest samples of a ring (small holes of objects with many rings).
MIN_RING_SAMPLES = 4


@dataclass(frozen=True)
class BaselineResult:
    """Best grid rectangle over all ring pairs.

    Attributes
    ----------
    value : float
        ``a * b`` or ``min(a, b)`` in arc length; 0 when no sample pair closes.
    rings : (int, int) or None
        Ring pair of the best rectangle.
    cells : (int, int)
        Its size in grid cells along finger 1 and finger 2.
    samples : int
        Boundary samples in all (N, or more when small rings get their minimum).
    seconds_test : float
        Time spent sampling and testing force closure.
    seconds_search : float
        Time spent searching the grids.
    """

    value: float
    rings: tuple[int, int] | None
    cells: tuple[int, int]
    samples: int
    seconds_test: float
    seconds_search: float

    @property
    def seconds(self) -> float:
        """Total time."""
        return self.seconds_test + self.seconds_search


def ring_samples(lengths, N: int) -> np.ndarray:
    """Samples per ring: ``round(N L_r / L)``, at least :data:`MIN_RING_SAMPLES`.

    Parameters
    ----------
    lengths : (k,) array_like
        Ring lengths.
    N : int
        Samples in all (exactly N for one ring).

    Returns
    -------
    (k,) ndarray of int
    """
    lengths = np.asarray(lengths, dtype=float)
    if lengths.size == 1:
        return np.array([N])
    share = np.rint(N * lengths / lengths.sum()).astype(np.int64)
    return np.maximum(share, MIN_RING_SAMPLES)


def _samples(ring, n: int):
    s = (np.arange(n) + 0.5) * (ring.length / n)
    return ring.point_at(s)


def force_closure_grid(p1, n1, p2, n2, alpha: float) -> np.ndarray:
    """Force closure of every pair of two sample sets.

    Parameters
    ----------
    p1, n1 : (k1, 2) ndarray
        Finger 1's contact points and inward unit normals (grid rows).
    p2, n2 : (k2, 2) ndarray
        Finger 2's (grid columns).
    alpha : float
        Friction half-angle in radians.

    Returns
    -------
    (k1, k2) ndarray of bool
        ``F[i, j]`` is True when finger 1 at sample i and finger 2 at sample j
        grasp in force closure (squeezing or stretching).
    """
    c = np.cos(alpha)
    k1, k2 = len(p1), len(p2)
    out = np.empty((k1, k2), dtype=bool)
    step = max(1, CHUNK_PAIRS // max(k2, 1))
    for r0 in range(0, k1, step):
        r1 = min(k1, r0 + step)
        dx = p2[None, :, 0] - p1[r0:r1, None, 0]
        dy = p2[None, :, 1] - p1[r0:r1, None, 1]
        dn = np.hypot(dx, dy) * c
        # d . n1 and -d . n2, compared with |d| cos(alpha): no division needed
        a1 = dx * n1[r0:r1, None, 0] + dy * n1[r0:r1, None, 1]
        a2 = -(dx * n2[None, :, 0] + dy * n2[None, :, 1])
        squeeze = (a1 > dn) & (a2 > dn)
        stretch = (a1 < -dn) & (a2 < -dn)
        out[r0:r1] = (squeeze | stretch) & (dn > 0)
    return out


def _search(T, nr: int, dy: float, dx_col, cap_col, blk_col, criterion: str):
    """The row-by-row maximal-rectangle pass over a tiled grid ``T`` (:func:`search_blocks`)."""
    R, C = T.shape
    idx = np.arange(C, dtype=np.int32)
    height = np.zeros(C, dtype=np.int32)
    left = np.zeros(C, dtype=np.int32)
    right = np.full(C, C, dtype=np.int32)
    best, best_j, best_h, best_w = 0.0, -1, 0, 0
    for r in range(R):
        row = T[r]
        height = np.where(row, height + 1, 0)
        # start of the run of Trues through each column, and its (exclusive) end
        run_start = np.maximum.accumulate(np.where(row, 0, idx + 1))
        run_end = np.minimum.accumulate(np.where(row, C, idx)[::-1])[::-1]
        left = np.where(row, np.maximum(left, run_start), 0)
        right = np.where(row, np.minimum(right, run_end), C)
        if r < nr - 1:
            continue  # rows above nr - 1 hold every rectangle's lower copy
        h = np.minimum(height, nr - 1)
        w = np.minimum(right - left, cap_col)
        if criterion == "area":
            val = (h * dy) * (w * dx_col)
        else:
            val = np.minimum(h * dy, w * dx_col)
        k = int(np.argmax(val))
        if val[k] > best:
            best, best_j, best_h, best_w = float(val[k]), int(blk_col[k]), int(h[k]), int(w[k])
    return best, best_j, best_h, best_w


def search_blocks(blocks, dy: float, dxs, criterion: str) -> tuple[float, int, int, int]:
    """Best all-True rectangle over several periodic grids sharing their rows.

    Parameters
    ----------
    blocks : sequence of (n, m_j) ndarray of bool
        Grids on the torus, all with the same rows (finger 1's samples on one
        ring), columns of finger 2 on ring j.
    dy : float
        Physical size of a cell along the rows (finger 1).
    dxs : sequence of float
        Physical size of a cell along the columns of each grid.
    criterion : {"area", "square"}

    Returns
    -------
    value : float
    j : int
        Grid of the best rectangle (-1 when nothing closes).
    h, w : int
        Its size in cells (rows, columns): at most ``n - 1`` and ``m_j - 1``.

    Notes
    -----
    O(n M) work for ``M = sum(m_j)``, in 2n numpy steps of length about 2M.
    """
    if criterion not in ("area", "square"):
        raise ValueError(f"criterion must be 'area' or 'square'; got {criterion!r}")
    blocks = [np.asarray(b, dtype=bool) for b in blocks]
    if len(blocks) != len(dxs) or not blocks:
        raise ValueError("blocks and dxs must have the same, non-zero length")
    nr = blocks[0].shape[0]
    if any(b.shape[0] != nr for b in blocks):
        raise ValueError("every block must have the same number of rows")
    if not any(b.any() for b in blocks):
        return 0.0, -1, 0, 0
    pieces, dx_col, cap_col, blk_col = [], [], [], []
    for j, (b, dx) in enumerate(zip(blocks, dxs, strict=True)):
        m = b.shape[1]
        pieces += [np.tile(b, (2, 2)), np.zeros((2 * nr, 1), dtype=bool)]
        dx_col.append(np.full(2 * m + 1, float(dx)))
        cap_col.append(np.full(2 * m + 1, m - 1))
        blk_col.append(np.full(2 * m + 1, j))
    T = np.concatenate(pieces, axis=1)
    cols = [np.concatenate(c) for c in (dx_col, cap_col, blk_col)]
    return _search(T, nr, dy, *cols, criterion)


def search_grid(F: np.ndarray, dy: float, dx: float, criterion: str) -> tuple[float, int, int]:
    """Best all-True rectangle on one periodic grid ``F`` (:func:`search_blocks`).

    Parameters
    ----------
    F : (N, M) ndarray of bool
        The grid on the torus (rows: finger 1, columns: finger 2).
    dy, dx : float
        Physical size of a cell along the rows (finger 1) and the columns.
    criterion : {"area", "square"}

    Returns
    -------
    value : float
    h, w : int
        Size of the best rectangle in cells (rows, columns); at most N - 1 and
        M - 1.
    """
    val, _, h, w = search_blocks([F], dy, [dx], criterion)
    return val, h, w


def baseline(geometry, half_angle_deg: float, criterion: str, N: int) -> BaselineResult:
    """The grid baseline over all ring pairs of an object (module docstring).

    Parameters
    ----------
    geometry : anything :func:`icropt.grasp_object` accepts
    half_angle_deg : float
        Friction half-angle in degrees.
    criterion : {"area", "square"}
    N : int
        Boundary samples in all (see :func:`ring_samples`).

    Returns
    -------
    BaselineResult
    """
    t0 = time.perf_counter()
    obj = icropt.grasp_object(geometry)
    alpha = float(np.deg2rad(half_angle_deg))
    rings = obj.rings
    counts = ring_samples([r.length for r in rings], N)
    pts, nrm = zip(*(_samples(r, int(k)) for r, k in zip(rings, counts, strict=True)), strict=True)
    P, Nn = np.concatenate(pts), np.concatenate(nrm)
    F = force_closure_grid(P, Nn, P, Nn, alpha)
    starts = np.concatenate([[0], np.cumsum(counts)])
    t1 = time.perf_counter()
    # each ring's columns tiled twice plus one False separator (column M of Fp)
    M = int(counts.sum())
    Fp = np.concatenate([F, np.zeros((M, 1), dtype=bool)], axis=1)
    seg = [np.concatenate([starts[b] + np.arange(2 * k) % k, [M]]) for b, k in enumerate(counts)]
    cell = [r.length / int(k) for r, k in zip(rings, counts, strict=True)]
    partners: dict[int, list[int]] = {}
    for a, b in obj.ring_pairs():
        partners.setdefault(a, []).append(b)
    best, best_pair, best_cells = 0.0, None, (0, 0)
    for a, bs in partners.items():
        rows = Fp[starts[a] : starts[a + 1]]
        if not rows[:, :M].any():
            continue
        colmap = np.concatenate([seg[b] for b in bs])
        widths = np.array([2 * counts[b] + 1 for b in bs])
        T = np.tile(rows[:, colmap], (2, 1))
        dx_col = np.repeat([cell[b] for b in bs], widths)
        cap_col = np.repeat([counts[b] - 1 for b in bs], widths)
        blk_col = np.repeat(bs, widths)
        val, b, h, w = _search(T, len(rows), cell[a], dx_col, cap_col, blk_col, criterion)
        if val > best:
            best, best_pair, best_cells = val, (a, b), (h, w)
    t2 = time.perf_counter()
    return BaselineResult(best, best_pair, best_cells, int(counts.sum()), t1 - t0, t2 - t1)


def baseline_value(geometry, half_angle_deg: float, criterion: str, N: int) -> float:
    """Value of the best N x N grid rectangle (``a * b`` or ``min(a, b)``)."""
    return baseline(geometry, half_angle_deg, criterion, N).value


def _brute_force(F: np.ndarray, dy: float, dx: float, criterion: str) -> float:
    """Every rectangle of the torus with sides below the grid's (for the self-check)."""
    nr, nc = F.shape
    T = np.tile(F, (2, 2)).astype(np.int64)
    P = np.zeros((2 * nr + 1, 2 * nc + 1), dtype=np.int64)
    P[1:, 1:] = T.cumsum(0).cumsum(1)
    r0, c0 = np.meshgrid(np.arange(nr), np.arange(nc), indexing="ij")
    best = 0.0
    for h in range(1, nr):
        for w in range(1, nc):
            s = P[r0 + h, c0 + w] - P[r0, c0 + w] - P[r0 + h, c0] + P[r0, c0]
            if np.any(s == h * w):
                val = h * dy * w * dx if criterion == "area" else min(h * dy, w * dx)
                best = max(best, val)
    return best


def _self_check() -> None:
    rng = np.random.default_rng(0)
    for trial in range(200):
        nr = int(rng.integers(2, 9))
        k = int(rng.integers(1, 4))
        widths = rng.integers(2, 9, size=k)
        density = rng.uniform(0.3, 1.0)
        blocks = [rng.random((nr, int(m))) < density for m in widths]
        dy = float(rng.uniform(0.5, 2.0))
        dxs = rng.uniform(0.5, 2.0, size=k)
        for crit in ("area", "square"):
            got = search_blocks(blocks, dy, dxs, crit)[0]
            want = max(_brute_force(b, dy, dx, crit) for b, dx in zip(blocks, dxs, strict=True))
            assert abs(got - want) <= 1e-12 * max(1.0, want), (trial, crit, got, want)
    print("grid search agrees with brute force on 200 random sets of tori")
    rect = icropt.shapes.rectangle(2.0, 1.0)
    exact = {"area": 0.529899, "square": 0.727940}
    for crit in ("area", "square"):
        res = baseline(rect, 20.0, crit, 500)
        err = res.value / exact[crit] - 1
        print(
            f"2x1 rectangle, 20 deg, {crit:6s}: baseline N=500 {res.value:.6f}  "
            f"exact {exact[crit]:.6f}  relative error {err:+.2e}  "
            f"({res.cells[0]}x{res.cells[1]} cells, {res.seconds:.3f} s)"
        )


if __name__ == "__main__":
    _self_check()
