"""Closed outlines to polygons by nesting: an outline inside another is a hole.

Drawings (SVG, DXF) and mesh cross-sections give loose closed outlines with no
shell/hole structure. :func:`nest` builds it: an outline inside an even number
of others (0, 2, ...) is a shell, one inside an odd number is a hole of the
outline directly around it. For outlines that do not cross this is the
even-odd fill rule (and the non-zero rule too, unless nested outlines run the
same way). Outlines that cross each other are refused, naming both.
"""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from ..errors import NotPolygonalError, SelfIntersectionError
from ._util import xy

__all__ = ["nest"]


def nest(rings: list[np.ndarray], names: list[str]) -> Polygon | MultiPolygon:
    """Return the region of closed outlines nested even-odd.

    Parameters
    ----------
    rings : list of (n, 2) ndarray
        Closed outlines (closing vertex repeated or not), each with at least
        three vertices.
    names : list of str
        What each outline is, for messages (``"<path id='a'> subpath 1"``).

    Returns
    -------
    shapely.Polygon or shapely.MultiPolygon
        One Polygon when there is a single shell, else a MultiPolygon; shells
        and holes in the order of ``rings``; an outline given twice counts
        once. Not yet validated.

    Raises
    ------
    icropt.errors.SelfIntersectionError
        An outline crosses itself or another one.
    icropt.errors.NotPolygonalError
        No outline has any area.

    Notes
    -----
    O(k log k + n) for k outlines of n vertices in all (STR-tree queries).
    """
    # outlines whose points span an area (a bow tie does; a back-and-forth line does not)
    keep = [
        i
        for i, r in enumerate(rings)
        if len(np.unique(r, axis=0)) >= 3 and shapely.convex_hull(shapely.multipoints(r)).area > 0
    ]
    polys = np.array([Polygon(rings[i]) for i in keep], dtype=object)
    if not keep:
        raise NotPolygonalError("no closed outline with an area was found")
    labels = [names[i] for i in keep]
    for k, poly in enumerate(polys):
        if not shapely.is_valid(poly):
            reason = shapely.is_valid_reason(poly)
            where = ""
            if "[" in reason:
                try:
                    x, y = reason.split("[", 1)[1].rstrip("]").split()[:2]
                    where = f" near {xy(float(x), float(y))}"
                except ValueError:
                    where = ""
            raise SelfIntersectionError(f"{labels[k]} crosses itself{where}")
    # the same outline twice (a shape drawn filled and again stroked) counts once
    tree = shapely.STRtree(polys)
    a, b = tree.query(polys, predicate="intersects")
    twin = {
        int(j)
        for i, j in zip(a.tolist(), b.tolist(), strict=True)
        if i < j and shapely.equals(polys[i], polys[j])
    }
    if twin:
        kept = [k for k in range(len(polys)) if k not in twin]
        polys = polys[kept]
        labels = [labels[k] for k in kept]
        tree = shapely.STRtree(polys)
        a, b = tree.query(polys, predicate="intersects")
    n = len(polys)
    depth = np.zeros(n, dtype=int)
    parent = np.full(n, -1)
    area = shapely.area(polys)
    for i, j in zip(a.tolist(), b.tolist(), strict=True):
        if i == j:
            continue
        # j intersects i: one must contain the other
        if shapely.contains(polys[j], polys[i]):
            depth[i] += 1
            if parent[i] < 0 or area[j] < area[parent[i]]:
                parent[i] = j
        elif not shapely.contains(polys[i], polys[j]):
            if i < j:
                point = shapely.get_coordinates(
                    shapely.intersection(polys[i].exterior, polys[j].exterior)
                )
                near = f" near {xy(*point[0])}" if len(point) else ""
                verb = "touch" if shapely.touches(polys[i], polys[j]) else "cross"
                raise SelfIntersectionError(f"{labels[i]} and {labels[j]} {verb}{near}")
    shells = [k for k in range(n) if depth[k] % 2 == 0]
    holes: dict[int, list[int]] = {k: [] for k in shells}
    for k in range(n):
        if depth[k] % 2 == 1:
            holes[int(parent[k])].append(k)
    out = [
        Polygon(polys[s].exterior.coords, [polys[h].exterior.coords for h in holes[s]])
        for s in shells
    ]
    return out[0] if len(out) == 1 else MultiPolygon(out)
