"""Every glyph outline of the fonts that ship with matplotlib, as polygons.

A real data set for ``icropt batch``: thousands of outlines with holes and
several parts (``i``, ``%``, accented letters), made from the TrueType fonts in
matplotlib's ``mpl-data/fonts/ttf`` (DejaVu Sans, DejaVu Serif, ...), so it
needs nothing but matplotlib and is the same on every machine with the same
matplotlib.

Each glyph's Bezier outline is flattened (``Path.to_polygons``), its contours
are combined by the non-zero winding rule (largest first: a contour of the
outermost orientation is added, one of the other orientation cut out), the
result is made valid, collinear points are dropped (``simplify`` with a
tolerance of ``1e-9`` of the glyph's size) and it is validated with
:func:`icropt.load_geometry`; empty glyphs (space) and glyphs icropt refuses
(e.g. parts that touch at a point) are skipped and counted.

Usage::

    python benchmarks/glyphs.py OUT.geojson [--fonts DejaVuSans DejaVuSerif] [--limit N]
    python benchmarks/glyphs.py OUT_DIR --directory     # one .geojson file per glyph

The FeatureCollection's features have ``id`` ``"DejaVuSans:U+0041"`` and
properties ``name`` (the same), ``font``, ``char`` and ``codepoint``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, mapping

#: Fonts used by default (file stems in matplotlib's ttf folder).
DEFAULT_FONTS = ("DejaVuSans",)
#: Glyph height scale: coordinates are in units of the font size.
SIZE = 1.0
#: Coordinates are rounded to this many decimals (the outlines are flattened anyway).
DECIMALS = 6


def font_dir() -> Path:
    """matplotlib's folder of TrueType fonts."""
    import matplotlib

    return Path(matplotlib.get_data_path()) / "fonts" / "ttf"


def _signed_area(xy: np.ndarray) -> float:
    x, y = xy[:, 0], xy[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


def outline_polygon(contours: Sequence[np.ndarray]):
    """The region filled by glyph contours (non-zero winding, nested contours).

    Parameters
    ----------
    contours : sequence of (k, 2) ndarray
        Closed, flattened contours of one glyph.

    Returns
    -------
    shapely Polygon or MultiPolygon, or None
        The filled region, valid, collinear points removed; None when empty.
    """
    rings = []
    for c in contours:
        c = np.asarray(c, dtype=float)
        if len(c) < 4:
            continue
        area = _signed_area(c)
        if area == 0:
            continue
        poly = shapely.make_valid(Polygon(c))
        rings.append((abs(area), np.sign(area), poly))
    if not rings:
        return None
    rings.sort(key=lambda r: -r[0])
    outer = rings[0][1]  # the largest contour is an outer one: its orientation adds
    shape = Polygon()
    for _, sign, poly in rings:
        shape = shape.union(poly) if sign == outer else shape.difference(poly)
    shape = shapely.make_valid(shape)
    polys = [g for g in getattr(shape, "geoms", [shape]) if isinstance(g, Polygon)]
    polys = [p for p in polys if not p.is_empty and p.area > 0]
    if not polys:
        return None
    shape = polys[0] if len(polys) == 1 else MultiPolygon(polys)
    minx, miny, maxx, maxy = shape.bounds
    size = max(maxx - minx, maxy - miny)
    shape = shape.simplify(1e-9 * size, preserve_topology=True)
    shape = shapely.set_precision(shape, 10.0**-DECIMALS)
    if shape.is_empty or shape.area <= 0:
        return None
    if isinstance(shape, MultiPolygon) and len(shape.geoms) == 1:
        shape = shape.geoms[0]
    return shape


def font_glyphs(font: str) -> Iterator[tuple[int, object]]:
    """``(codepoint, polygon or None)`` for every character of a bundled font.

    Parameters
    ----------
    font : str
        File stem in matplotlib's ttf folder, e.g. ``"DejaVuSans"``.
    """
    from matplotlib.font_manager import FontProperties
    from matplotlib.ft2font import FT2Font
    from matplotlib.textpath import TextPath

    path = font_dir() / f"{font}.ttf"
    if not path.is_file():
        raise SystemExit(f"glyphs.py: no font {font!r} in {font_dir()}")
    prop = FontProperties(fname=str(path))
    for code in sorted(FT2Font(str(path)).get_charmap()):
        ch = chr(code)
        if not ch.isprintable() or ch.isspace():
            continue
        try:
            tp = TextPath((0, 0), ch, size=SIZE, prop=prop)
        except (ValueError, RuntimeError, KeyError, AttributeError):  # glyphs with no outline
            yield code, None
            continue
        yield code, outline_polygon(tp.to_polygons(closed_only=True))


def glyph_features(fonts: Sequence[str], limit: int | None = None) -> Iterator[dict]:
    """GeoJSON features of the glyphs icropt accepts; counts go to stderr."""
    from icropt import ICRError, load_geometry

    n = 0
    for font in fonts:
        empty = refused = kept = 0
        for code, shape in font_glyphs(font):
            if limit is not None and n >= limit:
                break
            if shape is None:
                empty += 1
                continue
            try:
                shape = load_geometry(shape)
            except ICRError:
                refused += 1
                continue
            name = f"{font}:U+{code:04X}"
            kept += 1
            n += 1
            yield {
                "type": "Feature",
                "id": name,
                "properties": {"name": name, "font": font, "char": chr(code), "codepoint": code},
                "geometry": mapping(shape),
            }
        print(
            f"glyphs.py: {font}: {kept} glyphs kept, {empty} empty, {refused} refused by icropt",
            file=sys.stderr,
        )


def main(argv: Sequence[str] | None = None) -> int:
    """Write the glyph data set; see the module docstring."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out", help="output .geojson file, or folder with --directory")
    p.add_argument("--fonts", nargs="+", default=list(DEFAULT_FONTS), metavar="FONT")
    p.add_argument("--limit", type=int, default=None, help="at most this many glyphs")
    p.add_argument("--directory", action="store_true", help="one .geojson file per glyph")
    args = p.parse_args(argv)
    features = glyph_features(args.fonts, args.limit)
    if args.directory:
        os.makedirs(args.out, exist_ok=True)
        for f in features:
            name = f["id"].replace(":", "_") + ".geojson"
            with open(os.path.join(args.out, name), "w", encoding="utf-8") as fh:
                json.dump(f, fh)
    else:
        fc = {"type": "FeatureCollection", "features": list(features)}
        with open(args.out, "w", encoding="utf-8") as fh:
            json.dump(fc, fh)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
