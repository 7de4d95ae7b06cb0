"""Shared shapes and file writers for the readers' tests (icropt.readers).

The 2 x 1 rectangle as WKT and its value are ``support.RECT_2x1`` and
``support.RECT_AREA_20``; ``RECT`` here is its vertex list.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Polygon

#: Values of the same object read through two formats, or against the outline
#: it was written from (relative).
FORMAT_VALUE_RTOL = 1e-9
#: A vertex read from a curve or a transformed shape against its exact position
#: (absolute; unit-sized shapes).
VERTEX_ATOL = 1e-9

RECT = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.0]]
SHELL = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]
HOLE = [[1.0, 1.0], [1.0, 2.0], [2.0, 2.0], [2.0, 1.0]]
TWO_PARTS_WKT = "MULTIPOLYGON (((0 0, 1 0, 1 1, 0 0)), ((2 0, 3 0, 3 1, 2 0)))"
GEOJSON_POLYGON = {"type": "Polygon", "coordinates": [[*RECT, RECT[0]]]}
GEOJSON_FEATURE = {
    "type": "Feature",
    "properties": {"name": "rect"},
    "geometry": GEOJSON_POLYGON,
}
GEOJSON_COLLECTION = {"type": "FeatureCollection", "features": [GEOJSON_FEATURE]}
TRIANGLE = [(0, 0), (1, 0), (1, 1)]
BELOW = [(1, 0), (2, 0), (2, -1)]  # touches TRIANGLE at (1, 0)
LAKE = Polygon(shapely.box(0, 0, 10, 10).exterior, [shapely.box(2, 2, 8, 8).exterior])


def coords(ring) -> list[list[float]]:
    """2D coordinates of a shapely ring, closing vertex included."""
    return shapely.get_coordinates(ring).tolist()


def closed(ring: list[list[float]]) -> list[list[float]]:
    """``ring`` as floats with its first vertex repeated at the end."""
    return [list(map(float, p)) for p in ring] + [list(map(float, ring[0]))]


def star(n: int, r_in: float = 0.5, r_out: float = 1.0) -> np.ndarray:
    """Return a star with ``n`` vertices alternating between two radii."""
    t = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    r = np.where(np.arange(n) % 2 == 0, r_out, r_in)
    return np.column_stack([r * np.cos(t), r * np.sin(t)])


def assert_rect(geom) -> None:
    """``geom`` is the 2 x 1 rectangle RECT, as given, in 2D."""
    assert isinstance(geom, Polygon)
    assert coords(geom.exterior) == closed(RECT)
    assert not shapely.has_z(geom)


# ---------------------------------------------------------------- files of other formats


def svg_path_data(poly: Polygon) -> str:
    """SVG path data of a polygon's rings, y negated (SVG's y points down)."""
    out = []
    for ring in [poly.exterior, *poly.interiors]:
        c = shapely.get_coordinates(ring)[:-1]
        out.append("M " + " L ".join(f"{float(x)!r} {-float(y)!r}" for x, y in c) + " Z")
    return " ".join(out)


def write_svg(path: Path, body: str, root: str = "") -> Path:
    """Write an SVG document with ``body`` inside its root element."""
    path.write_text(
        f'<svg xmlns="http://www.w3.org/2000/svg" {root}>{body}</svg>\n', encoding="utf-8"
    )
    return path


def write_dxf(path: Path, polys: list[Polygon], extra=None) -> Path:
    """Write a DXF with each ring of ``polys`` as a closed LWPOLYLINE (ezdxf)."""
    import ezdxf

    doc = ezdxf.new()
    msp = doc.modelspace()
    for poly in polys:
        for ring in [poly.exterior, *poly.interiors]:
            msp.add_lwpolyline(shapely.get_coordinates(ring)[:-1].tolist(), close=True)
    if extra is not None:
        extra(msp)
    doc.saveas(path)
    return path


def write_png(path: Path, mask: np.ndarray) -> Path:
    """Write a boolean or 8-bit mask as a PNG (Pillow)."""
    from PIL import Image

    a = np.asarray(mask)
    Image.fromarray(a.astype(np.uint8) * 255 if a.dtype == bool else a).save(path)
    return path
