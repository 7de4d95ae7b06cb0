"""Binary image masks (PNG, JPEG, TIFF, BMP) to outlines.

The object is the set of pixels brighter than ``threshold`` (a fraction of the
image's full range: 0..255 for 8-bit images, 0..65535 for 16-bit, 0..1 for
floating point and 1-bit), or darker with ``invert=True``. Colour images are
turned grey (Pillow's ``"L"``: ITU-R 601-2 luma); transparent pixels are
background. A multi-frame file is read at its first frame.

The outline is traced by marching squares (contourpy's filled contours at
level 0.5 of the 0/1 mask): it runs through the midpoints between the centres
of object and background pixels. It follows pixel edges exactly along rows
and columns and cuts each corner pixel diagonally (by half a pixel), so
straight edges keep their length to the pixel and no outline touches another
(diagonal neighbours stay apart). Objects touching the image's border are
closed along it.

The frame is right-handed: origin at the image's bottom-left corner, x to the
right, y *up* (image rows run down, so rows are flipped), lengths in units of
``pixel_size`` per pixel: pixel (row r, column c) of an image of height H
covers ``[c, c + 1] x [H - r - 1, H - r]`` times ``pixel_size``.

Marching squares puts a vertex on every pixel step; runs of collinear ones
are merged exactly (losslessly). ``simplify_px > 0`` further simplifies with
shapely (Douglas-Peucker, topology preserved) at that tolerance in pixels.
"""

from __future__ import annotations

import io
import warnings
from typing import Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from ..errors import NotPolygonalError, ParameterError, ParseError
from ._raw import Raw
from ._util import excerpt, is_number, missing_extra, positive
from .validate import from_shapely

__all__ = ["MAX_IMAGE_PIXELS", "read_image", "outline_of_mask", "EXTENSIONS"]

#: File extensions read as images.
EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")

MAX_IMAGE_PIXELS = 2**25
"""Largest image read, in pixels (about 33 million, e.g. 5800 x 5800): tracing
it needs about 0.5 GB. Larger images are refused before they are decoded."""


def _grey(img: Any, invert: bool) -> tuple[np.ndarray, float]:
    """Return an image's grey values and its full range, transparent pixels as background."""
    mode = img.mode
    if mode == "P":
        img = img.convert("RGBA")
        mode = "RGBA"
    if mode in ("LA", "La", "PA", "RGBA", "RGBa"):
        grey = np.asarray(img.convert("L"), dtype=float)
        alpha = np.asarray(img.getchannel("A"), dtype=float) / 255.0
        background = 255.0 if invert else 0.0
        return grey * alpha + background * (1.0 - alpha), 255.0
    if mode == "1":
        return np.asarray(img, dtype=float), 1.0
    if mode == "L":
        return np.asarray(img, dtype=float), 255.0
    if mode.startswith("I;16"):
        return np.asarray(img, dtype=float), 65535.0
    if mode == "I":
        a = np.asarray(img, dtype=float)
        return a, 65535.0 if a.size == 0 or a.max() <= 65535 else float(2**31 - 1)
    if mode == "F":
        return np.asarray(img, dtype=float), 1.0
    return np.asarray(img.convert("L"), dtype=float), 255.0


def _merge_collinear(ring: np.ndarray) -> np.ndarray:
    """Drop the closing vertex and every vertex on a straight run (exact in pixel units)."""
    if len(ring) > 1 and np.array_equal(ring[0], ring[-1]):
        ring = ring[:-1]
    prev = np.roll(ring, 1, axis=0)
    nxt = np.roll(ring, -1, axis=0)
    d1, d2 = ring - prev, nxt - ring
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    dot = d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1]
    keep = (cross != 0) | (dot < 0)
    return ring[keep] if keep.sum() >= 3 else ring


def outline_of_mask(
    mask: Any, *, pixel_size: float = 1.0, simplify_px: float = 0.0, what: str = "mask"
) -> Raw:
    """Trace the outline of a 2D mask (non-zero pixels are the object).

    Parameters
    ----------
    mask : (H, W) array_like
        The mask; row 0 is the top of the picture.
    pixel_size : float, optional
        Length of one pixel's side (default 1).
    simplify_px : float, optional
        Simplification tolerance in pixels (default 0: only collinear runs merged).
    what : str, optional
        Name for the note and messages.

    Returns
    -------
    Raw
        The rings (module frame: y up, origin at the bottom-left corner) and a
        note such as ``mask: 2 parts, 3 holes, 5288 -> 2644 vertices
        (collinear runs merged, tolerance 0 px)``.

    Raises
    ------
    icropt.errors.ParameterError
        ``mask`` is not 2D, or an option is out of range.
    icropt.errors.NotPolygonalError
        No pixel is set.

    Notes
    -----
    O(H W) time and memory (contourpy's marching squares), plus O(n log n)
    for simplification of n outline vertices.
    """
    import contourpy  # a matplotlib dependency

    pixel_size = positive("pixel_size", pixel_size)
    simplify_px = positive("simplify_px", simplify_px, allow_zero=True)
    m = np.asarray(mask)
    if m.ndim != 2 or 0 in m.shape:
        raise ParameterError(f"the mask must be a non-empty 2D array, got shape {m.shape}")
    m = m != 0
    if not m.any():
        raise NotPolygonalError(f"the {what} has no object pixels")
    h = m.shape[0]
    z = np.zeros((m.shape[0] + 2, m.shape[1] + 2))
    z[1:-1, 1:-1] = m
    gen = contourpy.contour_generator(z=z, fill_type=contourpy.FillType.OuterOffset)
    points, offsets = gen.filled(0.5, 1.5)
    polys = []
    n_before = 0
    for pts, offs in zip(points, offsets, strict=True):
        rings = [pts[offs[i] : offs[i + 1]] for i in range(len(offs) - 1)]
        n_before += sum(len(r) - 1 for r in rings)
        rings = [_merge_collinear(r) for r in rings]
        polys.append(Polygon(rings[0], rings[1:]))
    geom = polys[0] if len(polys) == 1 else MultiPolygon(polys)
    if simplify_px > 0:
        geom = shapely.simplify(geom, simplify_px, preserve_topology=True)
    # index frame (x = padded column, y = padded row) to the module's frame
    s = pixel_size
    geom = shapely.transform(
        geom, lambda xy: np.column_stack([(xy[:, 0] - 0.5) * s, (h + 0.5 - xy[:, 1]) * s])
    )
    parts, multi = from_shapely(geom)
    n_after = sum(len(r) - 1 for rings in parts for r in rings)
    n_holes = sum(len(rings) - 1 for rings in parts)
    how = "collinear runs merged" if simplify_px == 0 else "simplified"
    note = (
        f"{what}: {len(parts)} part{'s' if len(parts) != 1 else ''}, "
        f"{n_holes} hole{'s' if n_holes != 1 else ''}, {n_before} -> {n_after} vertices "
        f"({how}, tolerance {simplify_px:g} px)"
    )
    details = {
        "n_parts": len(parts),
        "n_holes": n_holes,
        "n_vertices_traced": n_before,
        "n_vertices": n_after,
        "simplify_px": simplify_px,
        "pixel_size": pixel_size,
        "shape": tuple(int(v) for v in m.shape),
    }
    return Raw(parts, multi, note, details)


def read_image(
    data: bytes,
    *,
    threshold: float = 0.5,
    invert: bool = False,
    pixel_size: float = 1.0,
    simplify_px: float = 0.0,
) -> Raw:
    """Read an image file's bytes as a mask and trace its outline.

    Parameters
    ----------
    data : bytes
        A PNG, JPEG, TIFF or BMP file (any format Pillow reads).
    threshold : float, optional
        Object pixels are brighter than this fraction of the full range
        (default 0.5); 0 takes every non-black pixel.
    invert : bool, optional
        Take dark pixels instead (``1 - value > threshold``), for dark-on-light drawings.
    pixel_size : float, optional
        Length of one pixel's side (default 1).
    simplify_px : float, optional
        Simplification tolerance in pixels (default 0: lossless).

    Returns
    -------
    Raw
        As :func:`outline_of_mask`.

    Raises
    ------
    icropt.errors.ParseError
        Not an image Pillow can read, or larger than :data:`MAX_IMAGE_PIXELS`.
    icropt.errors.ParameterError
        An option out of range.
    icropt.errors.NotPolygonalError
        No pixel passes the threshold (the message gives the brightest value).
    """
    if not is_number(threshold) or not 0 <= float(threshold) < 1:
        raise ParameterError(f"threshold must lie in [0, 1), got {excerpt(threshold)}")
    if not isinstance(invert, (bool, np.bool_)):
        raise ParameterError(f"invert must be True or False, got {excerpt(invert)}")
    positive("pixel_size", pixel_size)
    positive("simplify_px", simplify_px, allow_zero=True)
    try:
        from PIL import Image, UnidentifiedImageError
    except ImportError:  # pragma: no cover - Pillow comes with matplotlib
        raise missing_extra("images", "Pillow") from None
    try:
        with warnings.catch_warnings():
            # the size is checked below, against a smaller limit than Pillow's
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            img = Image.open(io.BytesIO(data))
        w, h = img.size
        if w * h > MAX_IMAGE_PIXELS:
            raise ParseError(
                f"the image has {w} x {h} pixels, more than icropt reads "
                f"(MAX_IMAGE_PIXELS = {MAX_IMAGE_PIXELS}); scale it down"
            )
        img.load()
        grey, full = _grey(img, bool(invert))
    except ParseError:
        raise
    except UnidentifiedImageError:
        raise ParseError("not an image Pillow can read (unknown or damaged file)") from None
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as e:
        raise ParseError(f"not an image Pillow can read ({excerpt(str(e), 60)})") from None
    value = grey / full
    mask = (1.0 - value if invert else value) > float(threshold)
    if not mask.any():
        side = "darkest" if invert else "brightest"
        best = float(value.min() if invert else value.max())
        hint = " (for a 0/1 label mask give threshold=0)" if not invert and best > 0 else ""
        raise NotPolygonalError(
            f"the image has no object pixels: none is {'darker' if invert else 'brighter'} "
            f"than the threshold {float(threshold):g} of the full range; the {side} "
            f"is {best:.4g}{hint}"
        )
    raw = outline_of_mask(mask, pixel_size=pixel_size, simplify_px=simplify_px)
    raw.details.update(threshold=float(threshold), invert=bool(invert))
    return raw
