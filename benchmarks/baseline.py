"""The practitioner's baseline: sample both fingers on an N x N grid and search it.

This is what one would write without icropt (DESIGN.md, "Performance
protocol"), done as well as numpy allows:

1. for a ring pair, sample N arc-length positions per finger at the centres of
   a uniform grid of cells, ``s_k = (k + 1/2) L / N``;
2. test force closure for all N x N sample pairs at once with the cone test
   (``d = p2 - p1``: squeezing when the angle between ``d`` and ``n1`` and the
   one between ``-d`` and ``n2`` are both below alpha, stretching when the
   angles between ``-d`` and ``n1`` and between ``d`` and ``n2`` are), in
   chunks of rows to bound memory;
3. search the periodic boolean grid for the best all-True rectangle of at most
   N - 1 cells per side: the grid is tiled 2 x 2 so that every rectangle on the
   torus has a copy, and the classic row-by-row "maximal rectangle" dynamic
   programme (height, left and right extents; vectorised across columns, one
   Python step per row) visits every maximal all-True rectangle. Both criteria
   grow when a rectangle grows, so the best maximal rectangle is the best
   rectangle, and the search is exact for the grid;
4. convert to physical values: ``w`` x ``h`` cells are ``a = w L / N`` by
   ``b = h L' / N``; the value is ``a * b`` (``"area"``) or ``min(a, b)``
   (``"square"``, which also handles ``L != L'`` where a square of cells is not
   a square in arc length).

The answer is the best over all ring pairs (for one ring the full N x N grid).

Run ``python benchmarks/baseline.py`` for a self-check: the search against brute
force on small random tori, and the 2 x 1 rectangle at N = 500 against the exact
values.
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
    "search_grid",
]

#: Sample pairs tested per chunk (bounds the work arrays to a few tens of MiB).
CHUNK_PAIRS = 1 << 21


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
    seconds_test : float
        Time spent sampling and testing force closure.
    seconds_search : float
        Time spent searching the grids.
    """

    value: float
    rings: tuple[int, int] | None
    cells: tuple[int, int]
    seconds_test: float
    seconds_search: float

    @property
    def seconds(self) -> float:
        """Total time."""
        return self.seconds_test + self.seconds_search


def _samples(ring, N: int):
    s = (np.arange(N) + 0.5) * (ring.length / N)
    return ring.point_at(s)


def force_closure_grid(ring1, ring2, alpha: float, N: int) -> np.ndarray:
    """Force closure of all N x N sample pairs of a ring pair.

    Parameters
    ----------
    ring1, ring2 : icropt.Ring
        Finger 1's ring (grid rows) and finger 2's ring (grid columns).
    alpha : float
        Friction half-angle in radians.
    N : int
        Samples per finger.

    Returns
    -------
    (N, N) ndarray of bool
        ``F[i, j]`` is True when finger 1 at sample i and finger 2 at sample j
        grasp in force closure (squeezing or stretching).
    """
    p1, n1 = _samples(ring1, N)
    p2, n2 = _samples(ring2, N)
    c = np.cos(alpha)
    out = np.empty((N, N), dtype=bool)
    step = max(1, CHUNK_PAIRS // N)
    for r0 in range(0, N, step):
        r1 = min(N, r0 + step)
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


def search_grid(F: np.ndarray, dy: float, dx: float, criterion: str) -> tuple[float, int, int]:
    """Best all-True rectangle on the periodic grid ``F``.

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

    Notes
    -----
    O(N M) work in 2N numpy steps of length 2M. Exact for the grid as long as
    no row and no column of ``F`` is all True; that would mean a finger
    position that closes with every position of the other finger, which two
    fingers cannot do, and is refused.
    """
    if criterion not in ("area", "square"):
        raise ValueError(f"criterion must be 'area' or 'square'; got {criterion!r}")
    nr, nc = F.shape
    if not F.any():
        return 0.0, 0, 0
    if F.all(axis=1).any() or F.all(axis=0).any():
        raise ValueError("a whole row or column of the grid is force closure; not a grasp grid")
    T = np.tile(F, (2, 2))
    R, C = T.shape
    idx = np.arange(C, dtype=np.int32)
    height = np.zeros(C, dtype=np.int32)
    left = np.zeros(C, dtype=np.int32)
    right = np.full(C, C, dtype=np.int32)
    best, best_h, best_w = 0.0, 0, 0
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
        width = right - left
        if criterion == "area":
            val = (height * dy) * (width * dx)
        else:
            val = np.minimum(height * dy, width * dx)
        k = int(np.argmax(val))
        if val[k] > best:
            best, best_h, best_w = float(val[k]), int(height[k]), int(width[k])
    return best, best_h, best_w


def baseline(geometry, half_angle_deg: float, criterion: str, N: int) -> BaselineResult:
    """The grid baseline over all ring pairs of an object (module docstring)."""
    t0 = time.perf_counter()
    obj = icropt.grasp_object(geometry)
    alpha = float(np.deg2rad(half_angle_deg))
    grids = []
    for r1, r2 in obj.ring_pairs():
        ring1, ring2 = obj.rings[r1], obj.rings[r2]
        grids.append(((r1, r2), force_closure_grid(ring1, ring2, alpha, N)))
    t1 = time.perf_counter()
    best, best_pair, best_cells = 0.0, None, (0, 0)
    for (r1, r2), F in grids:
        dy, dx = obj.rings[r1].length / N, obj.rings[r2].length / N
        val, h, w = search_grid(F, dy, dx, criterion)
        if val > best:
            best, best_pair, best_cells = val, (r1, r2), (h, w)
    t2 = time.perf_counter()
    return BaselineResult(best, best_pair, best_cells, t1 - t0, t2 - t1)


def baseline_value(geometry, half_angle_deg: float, criterion: str, N: int) -> float:
    """Value of the best N x N grid rectangle (``a * b`` or ``min(a, b)``)."""
    return baseline(geometry, half_angle_deg, criterion, N).value


def _brute_force(F: np.ndarray, dy: float, dx: float, criterion: str) -> float:
    """Every rectangle of the torus with sides below the grid's (for the self-check)."""
    nr, nc = F.shape
    T = np.tile(F, (2, 2)).astype(np.int64)
    P = np.zeros((2 * nr + 1, 2 * nc + 1), dtype=np.int64)
    P[1:, 1:] = T.cumsum(0).cumsum(1)
    best = 0.0
    for h in range(1, nr):
        for w in range(1, nc):
            r0, c0 = np.meshgrid(np.arange(nr), np.arange(nc), indexing="ij")
            s = P[r0 + h, c0 + w] - P[r0, c0 + w] - P[r0 + h, c0] + P[r0, c0]
            if np.any(s == h * w):
                val = h * dy * w * dx if criterion == "area" else min(h * dy, w * dx)
                best = max(best, val)
    return best


def _self_check() -> None:
    rng = np.random.default_rng(0)
    for trial in range(200):
        nr, nc = rng.integers(2, 9, size=2)
        F = rng.random((nr, nc)) < rng.uniform(0.3, 0.9)
        F[rng.integers(nr), :] = False  # no full row ...
        F[:, rng.integers(nc)] = False  # ... nor column
        dy, dx = rng.uniform(0.5, 2.0, size=2)
        for crit in ("area", "square"):
            got = search_grid(F, dy, dx, crit)[0]
            want = _brute_force(F, dy, dx, crit)
            assert abs(got - want) <= 1e-12 * max(1.0, want), (trial, crit, got, want, F)
    print("grid search agrees with brute force on 200 random tori")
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
