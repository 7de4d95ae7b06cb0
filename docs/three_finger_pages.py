"""Draw the pictures of ``docs/three-finger.md``.

Runs on its own from anywhere (``make docs`` does not need it)::

    .venv/bin/python docs/three_finger_pages.py

Every picture is drawn with matplotlib from real results of
:func:`icropt.three_finger_icr`, without icropt's plotting module: the object,
the three regions and the friction cone at each region's middle (from the
result's ``__geo_interface__``), and the bounds over time of one search. Every
result shown is first checked independently: its contact triples, sampled
densely, positively span wrench space (linear program, scipy's HiGHS).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import linprog  # noqa: E402

import icropt  # noqa: E402
from icropt import shapes  # noqa: E402

IMG = Path(__file__).resolve().parent / "img"
COLOURS = ("tab:red", "tab:blue", "tab:green")
#: Seconds each search may take.
LIMIT = 20.0


def convex(n: int, seed: int):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(0, 2 * np.pi, n))
    return np.column_stack([np.cos(t), 0.7 * np.sin(t)])


CASES = [
    ("square", shapes.regular_polygon(4)),
    ("triangle", shapes.regular_polygon(3)),
    ("star 12-gon", shapes.star(12, seed=7)),
    ("convex 20-gon", convex(20, 20)),
]


def _lp_fc(points, normals, alpha) -> bool:
    c = points.mean(axis=0)
    q = (points - c) / max(float(np.max(np.hypot(*(points - c).T))), 1e-300)
    w = []
    for p, n in zip(q, normals, strict=True):
        for s in (alpha, -alpha):
            f = np.array([np.cos(s) * n[0] - np.sin(s) * n[1], np.sin(s) * n[0] + np.cos(s) * n[1]])
            w.append([f[0], f[1], p[0] * f[1] - p[1] * f[0]])
    w = np.array(w)
    if np.linalg.matrix_rank(w) < 3:
        return False
    res = linprog(np.zeros(6), A_eq=w.T, b_eq=np.zeros(3), bounds=[(1, None)] * 6)
    return res.status == 0


def check(res) -> None:
    """Every sampled contact triple of the regions is force closure (independent LP)."""
    alpha = np.deg2rad(res.half_angle_deg)
    per = []
    for reg in res.regions:
        pts = np.asarray(reg.points)
        t = (np.arange(4) + 0.5) / 4
        samples, normals = [], []
        for a, b in zip(pts[:-1], pts[1:], strict=True):
            d = b - a
            n = np.array([-d[1], d[0]]) / np.hypot(*d)  # material on the left
            for x in np.concatenate([[0.0], t, [1.0]]):
                samples.append(a + x * d)
                normals.append(n)
        per.append((np.array(samples), np.array(normals)))
    for i in range(len(per[0][0])):
        for j in range(len(per[1][0])):
            for k in range(len(per[2][0])):
                p = np.array([per[0][0][i], per[1][0][j], per[2][0][k]])
                n = np.array([per[0][1][i], per[1][1][j], per[2][1][k]])
                if not _lp_fc(p, n, alpha):
                    raise SystemExit(f"three_finger_pages: a triple is not force closure: {p}")


def draw_regions(ax, res, title: str) -> None:
    fc = res.__geo_interface__
    obj = fc["features"][0]["geometry"]
    for ring in obj["coordinates"]:
        xy = np.asarray(ring)
        ax.fill(xy[:, 0], xy[:, 1], color="0.9", zorder=0)
        ax.plot(xy[:, 0], xy[:, 1], color="0.3", lw=1, zorder=1)
    size = 0.25
    for f, col in zip(fc["features"][1:], COLOURS, strict=True):
        xy = np.asarray(f["geometry"]["coordinates"])
        ax.plot(xy[:, 0], xy[:, 1], color=col, lw=4, solid_capstyle="butt", zorder=3)
        cone = f["properties"]["cone"]
        apex = np.asarray(cone["apex"])
        rays = np.asarray(cone["rays"])
        tri = np.array([apex, apex + size * rays[0], apex + size * rays[1]])
        ax.fill(tri[:, 0], tri[:, 1], color=col, alpha=0.25, zorder=2)
    ax.set_title(f"{title}\n{res.lower:.4f} certified, optimum <= {res.upper:.4f}", fontsize=9)
    ax.set_aspect("equal")
    ax.axis("off")


def main() -> int:
    IMG.mkdir(exist_ok=True)
    results = []
    for name, geom in CASES:
        res = icropt.three_finger_icr(geom, 20, time_limit=LIMIT)
        check(res)
        results.append((name, res))
        print(f"{name}: lower {res.lower:.4f} upper {res.upper:.4f} ({res.status})")
    fig, axes = plt.subplots(1, 4, figsize=(12, 3.4))
    for ax, (name, res) in zip(axes, results, strict=True):
        draw_regions(ax, res, name)
    fig.tight_layout()
    fig.savefig(IMG / "three_finger_regions.png", dpi=80)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 3.2))
    for (name, res), col in zip(results, ("k", "tab:red", "tab:blue", "tab:green"), strict=True):
        h = np.asarray(res.history)
        ax.step(h[:, 0], h[:, 1], where="post", color=col, label=f"{name} lower")
        ax.step(h[:, 0], h[:, 2], where="post", color=col, ls="--", label=f"{name} upper")
    ax.set_xscale("log")
    ax.set_xlabel("seconds")
    ax.set_ylabel("cube side")
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Certified lower and upper bounds as the search goes (20 degrees)", fontsize=9)
    fig.tight_layout()
    fig.savefig(IMG / "three_finger_gap.png", dpi=80)
    plt.close(fig)
    return 0


if __name__ == "__main__":
    sys.exit(main())
