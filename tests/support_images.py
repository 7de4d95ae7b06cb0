"""Photo-like image masks of known polygons, for the image reader's tests and benchmark.

A camera does not give a 0/1 mask: each pixel averages the light over its
area (anti-aliasing), the lens blurs it a little more, the lighting is
uneven, the sensor adds noise, dust shows up as specks, and the values are
rounded to 8 bits. :func:`photo` renders a polygon given in millimetres that
way, in the image reader's frame (origin at the image's bottom-left corner,
y up, ``pixel_size`` mm per pixel), so that the traced outline can be compared
with the polygon itself.

Everything is seeded: the same arguments give the same image, to the last bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
from scipy import ndimage
from shapely import affinity
from shapely.geometry import Point, Polygon

#: Sub-samples per pixel side where the outline crosses a pixel (coverage to 1/256).
SUPERSAMPLE = 16
#: Grey levels of background and object, before lighting and noise.
BACKGROUND, FOREGROUND = 0.12, 0.88


@dataclass(frozen=True)
class Speck:
    """A square of dust, ``size`` mm wide, centred at ``(x, y)`` mm, of grey ``value``."""

    x: float
    y: float
    size: float
    value: float


def plate(
    width: float,
    height: float,
    angle_deg: float = 0.0,
    bore: float = 0.0,
    centre: tuple[float, float] = (0.0, 0.0),
    bore_vertices: int = 96,
) -> Polygon:
    """A ``width`` x ``height`` rectangle rotated by ``angle_deg``, with a central round bore.

    The bore (diameter ``bore``, 0 for none) is a regular ``bore_vertices``-gon.
    """
    shell = shapely.box(-width / 2, -height / 2, width / 2, height / 2)
    if bore > 0:
        hole = Point(0, 0).buffer(bore / 2, quad_segs=bore_vertices // 4).exterior
        shell = Polygon(shell.exterior, [hole])
    poly = affinity.rotate(shell, angle_deg, origin=(0, 0))
    return affinity.translate(poly, *centre)


def canvas(poly: Polygon, pixel_size: float, margin: float = 4.0) -> tuple[int, int]:
    """Image (height, width) in pixels holding ``poly`` (mm, y up from (0, 0)) and a margin.

    The polygon is expected to lie in the positive quadrant; see :func:`placed`.
    """
    minx, miny, maxx, maxy = poly.bounds
    return (
        int(np.ceil((maxy + margin) / pixel_size)),
        int(np.ceil((maxx + margin) / pixel_size)),
    )


def placed(poly: Polygon, margin: float = 4.0) -> Polygon:
    """``poly`` moved so that its bounding box starts at ``(margin, margin)`` mm."""
    minx, miny, _, _ = poly.bounds
    return affinity.translate(poly, margin - minx, margin - miny)


def coverage(poly: Polygon, shape: tuple[int, int], pixel_size: float) -> np.ndarray:
    """The fraction of each pixel covered by ``poly``: (H, W) floats in [0, 1].

    Pixel (row r, column c) of an image H high covers ``[c, c + 1] x [H - r - 1,
    H - r]`` times ``pixel_size`` (the reader's frame). Pixels the outline
    crosses are sub-sampled :data:`SUPERSAMPLE` times per side, the rest
    decided by their centre.
    """
    h, w = shape
    rows, cols = np.mgrid[:h, :w]
    x = (cols + 0.5) * pixel_size
    y = (h - rows - 0.5) * pixel_size
    inside = shapely.contains_xy(poly, x, y)
    band = ndimage.binary_dilation(inside, np.ones((3, 3))) & ~ndimage.binary_erosion(
        inside, np.ones((3, 3))
    )
    cov = inside.astype(float)
    r, c = np.nonzero(band)
    k = SUPERSAMPLE
    sub = (np.arange(k) + 0.5) / k
    sx = (c[:, None, None] + sub[None, None, :]) * pixel_size
    sy = (h - r[:, None, None] - 1 + sub[None, :, None]) * pixel_size
    sx, sy = np.broadcast_arrays(sx, sy)
    cov[r, c] = shapely.contains_xy(poly, sx, sy).mean(axis=(1, 2))
    return cov


def photo(
    poly: Polygon,
    pixel_size: float,
    *,
    shape: tuple[int, int] | None = None,
    blur_px: float = 0.5,
    noise: float = 0.02,
    lighting: float = 0.1,
    specks: tuple[Speck, ...] = (),
    seed: int = 0,
) -> np.ndarray:
    """An 8-bit photo-like picture of ``poly`` (bright) on a dark background.

    Parameters
    ----------
    poly : shapely.Polygon
        The object in mm, in the reader's frame (see :func:`coverage`).
    pixel_size : float
        Millimetres per pixel.
    shape : (int, int), optional
        (H, W) pixels; default :func:`canvas`.
    blur_px : float, optional
        Standard deviation of the lens's Gaussian blur, in pixels.
    noise : float, optional
        Standard deviation of the sensor's Gaussian noise, as a fraction of the range.
    lighting : float, optional
        How much brighter the right edge of the picture is than its left one
        (both object and background), as a fraction of the range.
    specks : tuple of Speck
        Dust drawn over the picture before the blur.
    seed : int, optional
        Seed of the noise.

    Returns
    -------
    (H, W) uint8 ndarray
        Row 0 is the top of the picture.
    """
    shape = canvas(poly, pixel_size) if shape is None else shape
    cov = coverage(poly, shape, pixel_size)
    grey = BACKGROUND + (FOREGROUND - BACKGROUND) * cov
    for s in specks:
        half = s.size / 2
        dust = coverage(
            shapely.box(s.x - half, s.y - half, s.x + half, s.y + half), shape, pixel_size
        )
        grey = grey * (1 - dust) + s.value * dust
    if blur_px > 0:
        grey = ndimage.gaussian_filter(grey, blur_px, mode="nearest")
    h, w = shape
    grey = grey + lighting * (np.arange(w)[None, :] / max(w - 1, 1) - 0.5)
    rng = np.random.default_rng(seed)
    grey = grey + rng.normal(0.0, noise, size=shape)
    return np.clip(np.round(grey * 255), 0, 255).astype(np.uint8)


def write_photo(path: Path, image: np.ndarray) -> Path:
    """Write an 8-bit picture as a PNG."""
    from PIL import Image

    Image.fromarray(image).save(path)
    return path


def rotated_plate(angle_deg: float = 12.0) -> Polygon:
    """The issue's plate: 80 x 40 mm with a 10 mm bore, rotated, placed for :func:`photo`."""
    return placed(plate(80.0, 40.0, angle_deg, bore=10.0))


def speck_plate() -> tuple[Polygon, Speck]:
    """A 50 x 30 mm plate, and a dark speck 2 x 2 px at 0.2 mm/px (0.4 mm) on the middle of
    its right short edge, where both fingers' optimal regions lie."""
    poly = placed(plate(50.0, 30.0))
    _, miny, maxx, maxy = poly.bounds
    return poly, Speck(maxx, (miny + maxy) / 2, 0.4, BACKGROUND)


def dusty_bracket(seed: int = 0, n_specks: int = 30) -> tuple[Polygon, tuple[Speck, ...]]:
    """An L-shaped 60 x 40 mm bracket with two 6 mm holes, and ``n_specks`` specks of dust
    2 x 2 px at 0.2 mm/px (0.4 mm), half bright on the background, half dark on the part."""
    outline = shapely.union(shapely.box(0, 0, 60, 12), shapely.box(0, 0, 14, 40))
    holes = [Point(45, 6).buffer(3, quad_segs=24), Point(7, 30).buffer(3, quad_segs=24)]
    poly = placed(affinity.rotate(outline.difference(shapely.union_all(holes)), 7))
    rng = np.random.default_rng(seed)
    minx, miny, maxx, maxy = poly.bounds
    specks: list[Speck] = []
    while len(specks) < n_specks:
        x, y = rng.uniform(minx - 3, maxx + 3), rng.uniform(miny - 3, maxy + 3)
        inside = poly.contains(Point(x, y).buffer(0.6))
        outside = not poly.intersects(Point(x, y).buffer(0.6))
        dark = len(specks) % 2 == 1
        if (dark and inside) or (not dark and outside):
            specks.append(Speck(float(x), float(y), 0.4, BACKGROUND if dark else FOREGROUND))
    return poly, tuple(specks)


def checkerboard(size: int, square: int) -> np.ndarray:
    """A ``size`` x ``size`` 8-bit checkerboard of ``square``-pixel squares."""
    k = np.arange(size) // square
    return (((k[:, None] + k[None, :]) % 2) * 255).astype(np.uint8)


def faces(result, poly: Polygon) -> frozenset[tuple[int, int]]:
    """The faces of ``poly`` nearest to the middle of each of ``result``'s regions.

    Returns ``(ring, edge)`` pairs, rings numbered as icropt does (the exterior
    0, then the holes); so two answers hold the object on the same faces when
    these sets are equal, whichever finger is which.
    """
    rings = [poly.exterior, *poly.interiors]
    out = set()
    for region in result.regions:
        line = shapely.LineString(region.points)
        mid = line.interpolate(0.5, normalized=True)
        best = None
        for k, ring in enumerate(rings):
            c = shapely.get_coordinates(ring)
            edges = shapely.linestrings(np.stack([c[:-1], c[1:]], axis=1))
            d = shapely.distance(edges, mid)
            e = int(np.argmin(d))
            if best is None or d[e] < best[0]:
                best = (float(d[e]), k, e)
        out.add(best[1:])
    return frozenset(out)
