"""Image masks and photographs (PNG, JPEG, TIFF, BMP) to outlines.

The object is the set of pixels brighter than ``threshold`` (a fraction of the
image's full range: 0..255 for 8-bit images, 0..65535 for 16-bit, 0..1 for
floating point and 1-bit), or darker with ``invert=True``. Colour images are
turned grey (Pillow's ``"L"``: ITU-R 601-2 luma); transparent pixels are
background. A multi-frame file is read at its first frame.

Reading goes in four steps, each bounded before the next:

1. **Noise.** Features smaller than ``min_feature_px`` pixels (default
   :data:`DEFAULT_MIN_FEATURE_PX`) are noise. A grey-level opening, then
   closing, by a disk of that diameter says which pixels such features would
   move across the threshold: whole parts it removes (specks) are removed,
   whole holes it fills (pin-holes) are filled, and pieces of the edge (dust
   on it: bumps and notches) are trimmed or filled when they reach
   :data:`EDGE_DEPTH_PX` pixels or more from the rest of their side; shallower
   changes are the edge itself (a corner the disk does not fit in, a face
   just off a pixel row) and are left to step 4. Changed pixels take the
   opening's (closing's) grey value, the others keep theirs. In the pixel
   grid the disk is the set of pixels whose centres lie within
   ``min_feature_px / 2`` of its centre: one pixel below 2 (nothing is
   dropped), a 5-pixel cross below 2.83, a 3 x 3 square below 4. What is
   dropped is counted and reported as one :class:`~icropt.errors.InputWarning`
   (``3 specks (largest 4 pixels) removed, 1 pin-hole (4 pixels) filled``).
2. **Bound.** The work of tracing is counted on the cleaned mask: its
   vertices (one per pixel edge the outline crosses) and its parts and holes.
   More than :data:`MAX_TRACED_VERTICES` or :data:`MAX_RINGS` is refused
   before anything is traced (a checkerboard, a texture, a noisy photograph
   read with ``min_feature_px=0``).
3. **Trace.** The outline is the iso-line of the grey image at the threshold
   (marching squares on the grey values, contourpy's filled contours), so a
   pixel half covered by the object moves the outline by half a pixel: the
   anti-aliasing of a photograph or a rendered drawing carries the edge's
   position to a fraction of a pixel, and a slanted straight edge is traced
   straight (to its noise), not as a staircase. A 0/1 mask, which has no
   grey levels, is traced through the midpoints between object and background
   pixel centres. Objects touching the image's border are closed along it.
4. **Simplify.** With ``simplify_px > 0`` (default
   :data:`DEFAULT_SIMPLIFY_PX`), the trace of each ring is simplified
   (Douglas-Peucker within ``simplify_px``); neighbouring edges that one
   line fits within ``simplify_px`` (and within :data:`MERGE_DEG`) are made
   one; every edge longer than a few pixels is refitted to the traced points
   along it (least squares, leaving out :data:`FIT_TRIM_PX` at each end,
   where blur rounds a corner off), and its vertices are put where the
   refitted lines of neighbouring edges meet, when that is within
   :data:`CORNER_REACH_PX` of the traced corner: a corner that blur rounded
   off comes back sharp, and a straight face has the direction of all its
   points, not of its two end points. Where that would make the outline
   cross itself, the plain simplification is kept (the note says so). The
   largest distance of a traced point from the result is measured and given
   in the note (about ``simplify_px`` or less; restoring a corner may take a
   little more), and warned about when over :data:`MOVED_WARNING_PX`.
   ``simplify_px=0`` keeps the raw trace (only runs of collinear vertices
   merged, losslessly).

Parts come largest first (polygon 0 is the largest part); more than
:data:`MANY_PARTS` parts, and parts smaller than :data:`SMALL_PART_FRACTION`
of the largest (dust larger than ``min_feature_px``?), are warned about.

The frame is right-handed: origin at the image's bottom-left corner, x to the
right, y *up* (image rows run down, so rows are flipped), lengths in units of
``pixel_size`` per pixel: pixel (row r, column c) of an image of height H
covers ``[c, c + 1] x [H - r - 1, H - r]`` times ``pixel_size``, and the
outline of an object whose pixels are fully covered runs along their edges.
"""

from __future__ import annotations

import io
import math
import re
import warnings
from typing import Any

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .._messages import excerpt
from ..errors import GeometryError, NotPolygonalError, ParameterError, ParseError, TooLargeError
from ._raw import Raw
from ._util import is_number, missing_extra, plural, positive
from .registry import Format, register
from .validate import MAX_VERTICES, from_shapely, validate

__all__ = [
    "CORNER_REACH_PX",
    "DEFAULT_MIN_FEATURE_PX",
    "DEFAULT_SIMPLIFY_PX",
    "EDGE_DEPTH_PX",
    "EXTENSIONS",
    "FIT_TRIM_PX",
    "MAX_IMAGE_PIXELS",
    "MAX_RINGS",
    "MANY_PARTS",
    "MAX_TRACED_VERTICES",
    "MERGE_DEG",
    "MOVED_WARNING_PX",
    "SMALL_PART_FRACTION",
    "outline_of_image",
    "outline_of_mask",
    "read_image",
]

#: File extensions read as images.
EXTENSIONS = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".bmp")
#: A unit name ``pixel_unit`` accepts: letters only (``mm``, ``um``, ``µm``, ``in``).
UNIT_NAME = re.compile(r"[^\W\d_]{1,12}")

MAX_IMAGE_PIXELS = 2**25
"""Largest image read, in pixels (about 33 million, e.g. 5800 x 5800); larger
images are refused before they are decoded. Reading one that large peaks at
about 630 MiB (measured; see ``docs/inputs.md``)."""

#: Default ``simplify_px``: the trace is simplified within this many pixels.
DEFAULT_SIMPLIFY_PX = 0.7
#: Default ``min_feature_px``: features narrower than this many pixels are noise.
DEFAULT_MIN_FEATURE_PX = 3.0
#: Most outline vertices a cleaned mask may trace to (counted before tracing):
#: ten times :data:`~icropt.readers.validate.MAX_VERTICES`, as simplification
#: usually removes most of them.
MAX_TRACED_VERTICES = 10 * MAX_VERTICES
#: Most parts plus holes a cleaned mask may have (counted before tracing).
MAX_RINGS = 10_000
#: Pixels left out at each end of a simplified edge when it is refitted.
FIT_TRIM_PX = 1.5
#: Farthest (pixels) a vertex may move from the trace to where refitted edges meet.
CORNER_REACH_PX = 2.0
#: Neighbouring simplified edges within this angle (degrees) may be refitted as one.
MERGE_DEG = 5.0
#: Simplification that moves the outline farther than this (pixels) is warned about.
MOVED_WARNING_PX = 1.0
#: Parts smaller than this fraction of the largest part's area are warned about.
SMALL_PART_FRACTION = 0.01
#: More parts than this are warned about.
MANY_PARTS = 10

#: Edge bumps and notches are dropped when they reach this many pixels (steps) from the
#: rest of their side; shallower ones are the edge itself, or left to simplification.
EDGE_DEPTH_PX = 2

#: Shortest simplified edge (pixels, between the trims) that is refitted.
_MIN_FIT_PX = 2.0
#: Grey values exactly at the threshold are moved this far below it (fractions of
#: the full range), so that no outline passes through a pixel centre.
_NUDGE = 1e-6
#: Background value outside the image (grey values minus the threshold lie in [-1, 1]).
_OUTSIDE = -2.0


# ---------------------------------------------------------------------------
# decoding


def _values(img: Any, invert: bool) -> tuple[np.ndarray, int | None]:
    """An image's grey values as fractions of its full range (float32, inverted if asked),
    and the full range when the values are whole numbers of it (else None)."""
    mode = img.mode
    if mode == "P":
        img = img.convert("RGBA")
        mode = "RGBA"
    if mode in ("LA", "La", "PA", "RGBA", "RGBa"):
        grey = np.asarray(img.convert("L"), dtype=np.float32)
        alpha = np.asarray(img.getchannel("A"), dtype=np.float32) / 255.0
        background = 255.0 if invert else 0.0
        grey = (grey * alpha + background * (1.0 - alpha)) / 255.0
        full = 255 if bool(np.all((alpha == 0) | (alpha == 1))) else None
    elif mode == "1":
        grey, full = np.asarray(img, dtype=np.float32), 1
    elif mode == "L":
        grey, full = np.array(img, dtype=np.float32), 255
        grey /= 255.0
    elif mode.startswith("I;16"):
        grey, full = np.array(img, dtype=np.float32), 65535
        grey /= 65535.0
    elif mode == "I":
        a = np.asarray(img)
        full = 65535 if a.size == 0 or a.max() <= 65535 else 2**31 - 1
        grey = (a / full).astype(np.float32)
    elif mode == "F":
        grey, full = np.asarray(img, dtype=np.float32), None
    else:
        grey, full = np.array(img.convert("L"), dtype=np.float32), 255
        grey /= 255.0
    if invert:
        np.subtract(1.0, grey, out=grey)
    return grey, full


def level_of(threshold: float, full: int | None) -> float:
    """The grey level traced for ``threshold``, as a fraction of the full range.

    For whole-number grey values (``full`` levels) a threshold that falls on a
    value is moved half a level up, between the values it separates, so that a
    0/1 mask read with ``threshold=0`` is traced through the midpoints; else
    the threshold itself.
    """
    if full is None:
        return float(threshold)
    k = float(threshold) * full
    return (math.floor(k) + 0.5) / full if k == math.floor(k) else k / full


# ---------------------------------------------------------------------------
# step 1: noise


def footprint(min_feature_px: float) -> np.ndarray:
    """The pixel disk of diameter ``min_feature_px``: offsets within half of it (bool, square)."""
    r = float(min_feature_px) / 2
    k = int(math.floor(r + 1e-9))
    yy, xx = np.mgrid[-k : k + 1, -k : k + 1]
    return xx**2 + yy**2 <= r * r + 1e-9


def _shifted(n: int, d: int) -> tuple[slice, slice]:
    """Slices ``(target, source)`` of an axis of length n for the offset d: target[i] sees
    source[i + d]."""
    return slice(max(-d, 0), n - max(d, 0)), slice(max(d, 0), n + min(d, 0))


def _filter(a: np.ndarray, fp: np.ndarray, op: Any, outside: float | None) -> np.ndarray:
    """``op`` (np.minimum or np.maximum) of ``a`` over the footprint ``fp``, a new array.

    Values past the array's edge count as ``outside``, or are left out when
    None. Runs in place on one copy of ``a`` (plus one for a square footprint,
    done as rows then columns), so it needs no padded copies.
    """
    k = fp.shape[0] // 2
    if fp.all() and fp.shape[0] == fp.shape[1] and k > 0:
        line = np.ones(2 * k + 1, dtype=bool)
        rows = _filter(a, line[None, :], op, outside)
        out = _filter(rows, line[:, None], op, outside)
        return out
    out = a.copy()
    h, w = a.shape
    for dy, dx in np.argwhere(fp) - np.array(fp.shape) // 2:
        if dy == 0 and dx == 0:
            continue
        (ty, sy), (tx, sx) = _shifted(h, int(dy)), _shifted(w, int(dx))
        op(out[ty, tx], a[sy, sx], out=out[ty, tx])
        if outside is not None:  # the band whose neighbour at this offset is outside
            if dy:
                band = slice(h - dy, h) if dy > 0 else slice(0, -dy)
                op(out[band], outside, out=out[band])
            if dx:
                band = slice(w - dx, w) if dx > 0 else slice(0, -dx)
                op(out[:, band], outside, out=out[:, band])
    return out


def _components(mask: np.ndarray, diagonal: bool = False) -> tuple[np.ndarray, int]:
    """Connected components: through edges, or with ``diagonal`` through corners too."""
    from scipy import ndimage

    return ndimage.label(mask, structure=ndimage.generate_binary_structure(2, 1 + diagonal))


def _near(mask: np.ndarray, diagonal: bool) -> np.ndarray:
    """Pixels with a neighbour in ``mask``: through an edge, or with ``diagonal`` a corner."""
    out = np.zeros_like(mask)
    h, w = mask.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if (dy or dx) and (diagonal or not (dy and dx)):
                (ty, sy), (tx, sx) = _shifted(h, dy), _shifted(w, dx)
                out[ty, tx] |= mask[sy, sx]
    return out


def clean(z: np.ndarray, min_feature_px: float) -> dict[str, Any]:
    """Drop features smaller than ``min_feature_px`` from grey values ``z`` (in place).

    Parameters
    ----------
    z : (H, W) float32 ndarray
        Grey values minus the traced level (object where > 0, none exactly 0).
    min_feature_px : float
        Diameter of the disk (pixels) that a feature must hold.

    Returns
    -------
    dict
        Counts of what was dropped: ``specks``, ``holes`` (pin-holes filled),
        ``bumps`` and ``notches`` (edge features of at least two pixels), each
        with its ``largest_<key>`` area in pixels, and ``pixels_changed``.

    Notes
    -----
    A grey-level opening then closing by the disk (minima and maxima of
    shifted copies) says which pixels a feature too small for the disk would
    move across the level: whole parts (specks) and whole holes (pin-holes)
    are dropped; a piece of a larger part or of the background (an edge bump
    or notch) only when one of its pixels lies at least halfway from the level
    to the mean of its side (object or background), since pixels that just
    cross the level are the edge itself (a face along a pixel row, a corner).
    Changed pixels take the opening's (closing's) value, nudged off the
    level; all others keep theirs. O(H W k) for a disk of k pixels.
    """
    report: dict[str, Any] = {k: 0 for key, _, _ in _DROPPED for k in (key, "largest_" + key)}
    report["pixels_changed"] = 0
    fp = footprint(min_feature_px)
    if fp.sum() <= 1:
        return report
    # opening, outside the image background; then closing, outside left out (an
    # object along the border is not eaten away)
    g = _filter(z, fp, np.minimum, _OUTSIDE)
    g = _filter(g, fp, np.maximum, None)
    g = _filter(g, fp, np.maximum, None)
    g = _filter(g, fp, np.minimum, None)
    before = z > 0
    after = g > 0
    removed = before & ~after
    filled = after & ~before
    del after
    changed = 0
    if removed.any():
        apply, sizes, is_whole = _features(removed, before & ~removed, background=False)
        z[apply] = np.minimum(g[apply], -_NUDGE)
        changed += int(apply.sum())
        _count(report, "specks", sizes[is_whole])
        _count(report, "bumps", sizes[~is_whole])
    if filled.any():
        apply, sizes, is_whole = _features(filled, ~before & ~filled, background=True)
        z[apply] = np.maximum(g[apply], _NUDGE)
        changed += int(apply.sum())
        _count(report, "holes", sizes[is_whole])
        _count(report, "notches", sizes[~is_whole])
    report["pixels_changed"] = changed
    return report


def _features(
    changed: np.ndarray, rest: np.ndarray, background: bool
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which changed pixels to change: whole specks or holes, and edge features that are deep.

    ``rest`` is what stays on the changed pixels' side (object or background).
    A feature is whole (a speck, a pin-hole) when it touches none of it (a
    part through an edge, the background through a corner too, and a piece
    of background on the image's border is no hole). An edge feature (a piece
    of a larger part or of the background) counts when some pixel of it lies
    :data:`EDGE_DEPTH_PX` or more pixel steps (diagonals too) from ``rest``: a
    corner the disk does not fit in, or a face just off a pixel row, only
    shaves off pixels next to it. Returns the pixels to change and, for each
    feature changed, its size and whether it is whole. O(H W) with small
    constants: shifted copies of the masks and one labelling of ``changed``.
    """
    labels, n = _components(changed, diagonal=background)
    lab = labels[changed]  # the few changed pixels' labels: all counting works on these
    del labels
    touching = _near(rest, diagonal=background)
    if background:
        for side in (touching[0], touching[-1], touching[:, 0], touching[:, -1]):
            side |= True
    is_whole = np.bincount(lab, weights=touching[changed], minlength=n + 1)[1:] == 0
    shallow = rest | _near(rest, diagonal=True)
    for _ in range(EDGE_DEPTH_PX - 2):
        shallow |= _near(shallow, diagonal=True)
    is_deep = np.bincount(lab, weights=~shallow[changed], minlength=n + 1)[1:] > 0
    keep = is_whole | is_deep
    sizes = np.bincount(lab, minlength=n + 1)[1:]
    apply = np.zeros_like(changed)
    apply[changed] = np.r_[False, keep][lab]
    return apply, sizes[keep], is_whole[keep]


def _count(report: dict[str, Any], key: str, sizes: np.ndarray) -> None:
    report[key] = int(len(sizes))
    report["largest_" + key] = int(sizes.max(initial=0))


#: What :func:`clean` counts, as the warning says it: key, noun, verb.
_DROPPED = (
    ("specks", ("speck", "specks"), "removed"),
    ("holes", ("pin-hole", "pin-holes"), "filled"),
    ("bumps", ("edge bump", "edge bumps"), "trimmed"),
    ("notches", ("edge notch", "edge notches"), "filled"),
)


def _dropped_text(report: dict[str, Any]) -> str:
    """``3 specks (largest 4 pixels) removed, 1 pin-hole (4 pixels) filled``, or ``""``."""
    items = []
    for key, (one, many), verb in _DROPPED:
        n, big = report[key], report["largest_" + key]
        if n:
            size = f"largest {plural(big, 'pixel')}" if n > 1 else plural(big, "pixel")
            items.append(f"{n} {one if n == 1 else many} ({size}) {verb}")
    return ", ".join(items)


# ---------------------------------------------------------------------------
# step 2: bound


def _bound(mask: np.ndarray, what: str, min_feature_px: float) -> None:
    """Refuse a mask whose trace would be too large, before tracing it."""
    n = int(np.count_nonzero(mask[:, 1:] != mask[:, :-1]))
    n += int(np.count_nonzero(mask[1:] != mask[:-1]))
    n += int(mask[0].sum() + mask[-1].sum() + mask[:, 0].sum() + mask[:, -1].sum())
    hint = (
        f"raise min_feature_px (now {min_feature_px:g} px) to drop more noise as specks, "
        "or scale the image down"
    )
    if n > MAX_TRACED_VERTICES:
        raise TooLargeError(
            f"the {what}'s outline would have about {n} vertices before simplification, more "
            f"than icropt traces (MAX_TRACED_VERTICES = {MAX_TRACED_VERTICES}); {hint}"
        )
    from scipy import ndimage

    cross = ndimage.generate_binary_structure(2, 1)
    parts = ndimage.label(mask, structure=cross)[1]
    if parts > MAX_RINGS:
        raise TooLargeError(
            f"the {what} has {parts} separate parts, more than icropt traces "
            f"(MAX_RINGS = {MAX_RINGS} parts and holes); {hint}"
        )
    background = np.pad(~mask, 1, constant_values=True)
    rings = parts + ndimage.label(background, structure=cross)[1] - 1
    if rings > MAX_RINGS:
        raise TooLargeError(
            f"the {what} has {parts} parts and {rings - parts} holes, more than icropt traces "
            f"(MAX_RINGS = {MAX_RINGS} parts and holes); {hint}"
        )


# ---------------------------------------------------------------------------
# step 4: simplify and refit


def _merge_collinear(ring: np.ndarray) -> np.ndarray:
    """Drop every vertex on a straight run (exactly), of an open ring."""
    prev = np.roll(ring, 1, axis=0)
    nxt = np.roll(ring, -1, axis=0)
    d1, d2 = ring - prev, nxt - ring
    cross = d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]
    dot = d1[:, 0] * d2[:, 0] + d1[:, 1] * d2[:, 1]
    keep = (cross != 0) | (dot < 0)
    return ring[keep] if keep.sum() >= 3 else ring


def _kept(ring: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray | None]:
    """The vertices Douglas-Peucker keeps of an open ring (starting at ``ring[0]``), and
    their indices in the ring (sorted), or None when a trace point repeats."""
    closed = np.vstack([ring, ring[:1]])
    simple = shapely.get_coordinates(
        shapely.simplify(shapely.linestrings(closed), tol, preserve_topology=False)
    )[:-1]
    key = ring[:, 0] + 1j * ring[:, 1]
    order = np.argsort(key, kind="stable")
    want = simple[:, 0] + 1j * simple[:, 1]
    pos = np.minimum(np.searchsorted(key[order], want), len(ring) - 1)
    idx = order[pos]
    if len(simple) < 3 or not np.array_equal(key[idx], want) or np.any(np.diff(idx) <= 0):
        return simple, None
    return simple, idx


def _lines(ring: np.ndarray, kept: np.ndarray, s: np.ndarray):
    """Least-squares lines of the traced points along each simplified edge, ends trimmed.

    Returns ``(fitted, centre, direction)``: for each edge j (from vertex
    ``kept[j]`` to ``kept[j + 1]``, cyclically) whether it is refitted, a
    point of its line and its unit direction (along the edge).
    """
    n = len(ring)
    origin = ring.mean(axis=0)  # sums of squares about the ring's centre: no cancellation
    both = np.vstack([ring, ring, ring[:1]]) - origin
    sums = np.zeros((len(both) + 1, 5))
    x, y = both[:, 0], both[:, 1]
    np.cumsum(np.column_stack([x, y, x * x, x * y, y * y]), axis=0, out=sums[1:])
    a = kept
    b = np.r_[kept[1:], n]
    lo = np.searchsorted(s, s[a] + FIT_TRIM_PX, side="left")
    hi = np.searchsorted(s, s[b] - FIT_TRIM_PX, side="right")  # exclusive
    count = hi - lo
    fitted = (s[b] - s[a] >= 2 * FIT_TRIM_PX + _MIN_FIT_PX) & (count >= 3)
    lo, hi = np.where(fitted, lo, a), np.where(fitted, hi, a + 1)
    count = np.maximum(hi - lo, 1)
    m = (sums[hi] - sums[lo]) / count[:, None]
    cx, cy = m[:, 0], m[:, 1]
    sxx, sxy, syy = m[:, 2] - cx * cx, m[:, 3] - cx * cy, m[:, 4] - cy * cy
    theta = 0.5 * np.arctan2(2 * sxy, sxx - syy)
    u = np.column_stack([np.cos(theta), np.sin(theta)])
    chord = both[b] - both[a]
    u *= np.where(np.einsum("ij,ij->i", u, chord) < 0, -1.0, 1.0)[:, None]
    return fitted, np.column_stack([cx, cy]) + origin, u


def _meet(c1, u1, c2, u2):
    """Where the lines (c1, u1) and (c2, u2) cross (rows); NaN where they are parallel."""
    d = u1[..., 0] * u2[..., 1] - u1[..., 1] * u2[..., 0]
    w = c2 - c1
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (w[..., 0] * u2[..., 1] - w[..., 1] * u2[..., 0]) / d
    return c1 + np.where(np.abs(d) > 1e-9, t, np.nan)[..., None] * u1


def _project(p, c, u):
    return c + np.einsum("...i,...i->...", p - c, u)[..., None] * u


def _arc(ring: np.ndarray) -> np.ndarray:
    """Arc length at each vertex of the ring taken twice (``2 n + 1`` values)."""
    steps = np.hypot(*np.diff(np.vstack([ring, ring[:1]]), axis=0).T)
    s1 = np.r_[0.0, np.cumsum(steps)]
    return np.r_[s1, s1[-1] + s1[1:]]


def merge_in_line(ring: np.ndarray, kept: np.ndarray, tol: float) -> np.ndarray:
    """Drop simplified vertices between two refitted edges that one line fits within ``tol``.

    Douglas-Peucker splits a straight face where its chord, drawn between
    points of the rounded corners, strays from the traced points; the two
    pieces are then refitted as one when they run within :data:`MERGE_DEG` of
    each other and one least-squares line (ends trimmed) stays within
    ``tol`` of every traced point between them. A short piece left at a
    face's end would otherwise take a direction from a few noisy points.

    Returns the vertices kept (sorted; ``kept[0]`` stays).
    """
    n = len(ring)
    if len(kept) <= 3:
        return kept
    s = _arc(ring)
    both = np.vstack([ring, ring])
    fitted, _, u = _lines(ring, kept, s)
    cos_merge = math.cos(math.radians(MERGE_DEG))
    out = [int(kept[0])]
    dirs = [u[0] if fitted[0] else None]
    m = len(kept)
    for v in range(1, m):
        a, b = out[-1], int(kept[v + 1]) if v + 1 < m else n
        d_prev, d_next = dirs[-1], u[v] if fitted[v] else None
        if d_prev is not None and d_next is not None and abs(d_prev @ d_next) >= cos_merge:
            lo = np.searchsorted(s, s[a] + FIT_TRIM_PX, side="left")
            hi = np.searchsorted(s, s[b] - FIT_TRIM_PX, side="right")
            pts = both[lo:hi]
            c = pts.mean(axis=0)
            _, vec = np.linalg.eigh((pts - c).T @ (pts - c))
            if np.abs((pts - c) @ vec[:, 0]).max() <= tol:
                d = vec[:, 1] if vec[:, 1] @ d_prev >= 0 else -vec[:, 1]
                dirs[-1] = d
                continue
        out.append(int(kept[v]))
        dirs.append(d_next)
    return np.array(out) if len(out) >= 3 else kept


def refit(ring: np.ndarray, kept: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The simplified ring with edges refitted and corners restored (see the module's step 4).

    Parameters
    ----------
    ring : (n, 2) ndarray
        The traced ring, open (no repeated closing vertex), in pixels.
    kept : (m,) ndarray of int
        The vertices simplification keeps, sorted, ``kept[0] == 0``.

    Returns
    -------
    vertices : (k, 2) ndarray
        The new open ring.
    where : (m,) ndarray of int
        For each simplified vertex, the new vertex it became (several become
        one where a rounded corner is made sharp).
    """
    m = len(kept)
    fitted, c, u = _lines(ring, kept, _arc(ring))
    if not fitted.any():
        return ring[kept], np.arange(m)
    out: list[np.ndarray] = []
    where = np.zeros(m, dtype=int)
    refitted = np.flatnonzero(fitted)
    for i, j in enumerate(refitted):
        # vertex v ends edge v - 1 and starts edge v: between refitted edges j and jn
        # lie vertices j + 1 ... jn
        jn = refitted[(i + 1) % len(refitted)]
        chain = (j + 1 + np.arange((jn - j) % m or m)) % m
        pts = ring[kept[chain]]
        x = _meet(c[j], u[j], c[jn], u[jn])
        if np.all(np.isfinite(x)) and np.all(np.hypot(*(pts - x).T) <= CORNER_REACH_PX):
            where[chain] = len(out)
            out.append(x)
        elif len(chain) == 1:  # two edges nearly in line: the vertex on both lines
            where[chain] = len(out)
            out.append(0.5 * (_project(pts[0], c[j], u[j]) + _project(pts[0], c[jn], u[jn])))
        else:  # a short run between them: its ends on their lines, the rest as traced
            pts = pts.copy()
            pts[0] = _project(pts[0], c[j], u[j])
            pts[-1] = _project(pts[-1], c[jn], u[jn])
            where[chain] = len(out) + np.arange(len(chain))
            out.extend(pts)
    return np.array(out), where


def _moved(ring: np.ndarray, kept: np.ndarray, new: np.ndarray, where: np.ndarray) -> float:
    """An upper bound of the farthest traced point from the new ring (pixels).

    A traced point on simplified edge e is measured against the new edges
    next to the new vertices that e's two ends became.
    """
    n, k = len(ring), len(new)
    edge = np.searchsorted(kept, np.arange(n), side="right") - 1
    ends = (where[edge], where[(edge + 1) % len(kept)])
    best = np.full(n, np.inf)
    for e in (ends[0] - 1, ends[0], ends[1] - 1, ends[1]):
        a, b = new[e % k], new[(e + 1) % k]
        ab = b - a
        t = np.einsum("ij,ij->i", ring - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300)
        q = a + np.clip(t, 0.0, 1.0)[:, None] * ab
        best = np.minimum(best, np.hypot(*(ring - q).T))
    return float(best.max())


def _simplify_ring(ring: np.ndarray, tol: float) -> tuple[np.ndarray, float]:
    """The open ring simplified within ``tol`` and refitted, and how far it moved (pixels)."""
    if tol == 0 or len(ring) < 4:
        return _merge_collinear(ring), 0.0
    # start at an extreme vertex (a corner, on a polygon), so that the start is no
    # spurious vertex of the simplification
    start = int(np.argmax(ring @ np.array([1.0, 0.618034])))
    ring = np.roll(ring, -start, axis=0)
    simple, kept = _kept(ring, tol)
    if kept is None:  # too small a ring, or a repeated trace point: no refitting
        return (simple, tol) if len(simple) >= 3 else (_merge_collinear(ring), 0.0)
    kept = merge_in_line(ring, kept, tol)
    new, where = refit(ring, kept)
    if len(new) < 3:
        new, where = ring[kept], np.arange(len(kept))
    return new, _moved(ring, kept, new, where)


# ---------------------------------------------------------------------------
# the whole path


def _crop(z: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The grey values to trace: the object's bounding box and one pixel around it
    (background pixels next to the object carry the edge's position too), as
    float64, padded by one pixel of mirrored background so that an object
    touching the image's border is closed along its edge; and the shift from
    their indices to the image's (x = column, y = row)."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    r0, r1 = max(rows[0] - 1, 0), min(rows[-1] + 2, z.shape[0])
    c0, c1 = max(cols[0] - 1, 0), min(cols[-1] + 2, z.shape[1])
    zz = np.empty((r1 - r0 + 2, c1 - c0 + 2))
    zz[1:-1, 1:-1] = z[r0:r1, c0:c1]
    zz[0], zz[-1], zz[:, 0], zz[:, -1] = zz[1], zz[-2], zz[:, 1], zz[:, -2]
    for side in (zz[0], zz[-1], zz[:, 0], zz[:, -1]):
        np.negative(np.abs(side), out=side)
    return zz, np.array([c0 - 1.0, r0 - 1.0])


def _trace(zz: np.ndarray, shift: np.ndarray) -> list[list[np.ndarray]]:
    """Rings of the iso-line ``zz = 0`` (object ``zz > 0``) in the image's pixel-index
    coordinates; for each part its exterior, then its holes, open."""
    import contourpy  # a matplotlib dependency

    gen = contourpy.contour_generator(z=zz, fill_type=contourpy.FillType.OuterOffset)
    points, offsets = gen.filled(0.0, 2.0)
    return [
        [pts[offs[i] : offs[i + 1] - 1] + shift for i in range(len(offs) - 1)]
        for pts, offs in zip(points, offsets, strict=True)
    ]


def _to_frame(r: np.ndarray, h: int, s: float) -> np.ndarray:
    """Pixel-index coordinates (x = column, y = row of centres) to the module's frame."""
    return np.column_stack([(r[:, 0] + 0.5) * s, (h - 0.5 - r[:, 1]) * s])


def _geometry(parts: list[list[np.ndarray]], h: int, s: float) -> Polygon | MultiPolygon:
    polys = [Polygon(_to_frame(p[0], h, s), [_to_frame(r, h, s) for r in p[1:]]) for p in parts]
    return polys[0] if len(polys) == 1 else MultiPolygon(polys)


def _valid(geom: Polygon | MultiPolygon) -> bool:
    if not shapely.is_valid(geom):
        return False
    parts, multi = from_shapely(geom)
    try:
        validate(parts, multi, max_vertices=None)
    except GeometryError:
        return False
    return True


def outline_of_image(
    values: Any,
    *,
    threshold: float = 0.5,
    pixel_size: float = 1.0,
    simplify_px: float = DEFAULT_SIMPLIFY_PX,
    min_feature_px: float = DEFAULT_MIN_FEATURE_PX,
    what: str = "image",
    level: float | None = None,
) -> Raw:
    """Trace the outline of a grey image: the object is where ``values > threshold``.

    Parameters
    ----------
    values : (H, W) array_like
        Grey values as fractions of the full range (a boolean mask counts as
        0/1); row 0 is the top of the picture.
    threshold : float, optional
        The object is brighter than this (default 0.5).
    pixel_size : float, optional
        Length of one pixel's side (default 1).
    simplify_px : float, optional
        Simplification tolerance in pixels (default :data:`DEFAULT_SIMPLIFY_PX`;
        0: only collinear runs merged).
    min_feature_px : float, optional
        Features narrower than this many pixels are noise (default
        :data:`DEFAULT_MIN_FEATURE_PX`; 0 keeps every pixel).
    what : str, optional
        Name for the note and messages.
    level : float, optional
        The grey level traced, if not ``threshold`` (see :func:`level_of`);
        it must separate the same pixels.

    Returns
    -------
    Raw
        The rings (module frame: y up, origin at the bottom-left corner),
        parts largest first; a note such as ``image: 1 part, 1 hole, 1626 ->
        22 vertices (simplified within 0.7 px, traced points moved <= 0.41 px;
        features under 3 px dropped: 2 specks (largest 4 pixels) removed)``;
        its numbers in ``details``; warnings (see the module's description).

    Raises
    ------
    icropt.errors.ParameterError
        ``values`` is not 2D, or an option is out of range.
    icropt.errors.NotPolygonalError
        No pixel is over the threshold, or none is left once noise is dropped.
    icropt.errors.TooLargeError
        The trace would be too large (see the module's step 2).

    Notes
    -----
    O(H W k) time for a noise disk of k pixels, and O(H W) memory (a few
    float32 and boolean copies of the image, a float64 one while tracing),
    plus O(n log n) for simplification of n traced vertices.
    """
    pixel_size = positive("pixel_size", pixel_size)
    simplify_px = positive("simplify_px", simplify_px, allow_zero=True)
    min_feature_px = positive("min_feature_px", min_feature_px, allow_zero=True)
    if not is_number(threshold) or not 0 <= float(threshold) < 1:
        raise ParameterError(f"threshold must lie in [0, 1), got {excerpt(threshold)}")
    v = np.asarray(values)
    if v.ndim != 2 or 0 in v.shape:
        raise ParameterError(f"the {what} must be a non-empty 2D array, got shape {v.shape}")
    if v.dtype.kind not in "biuf":
        raise ParameterError(f"the {what} must hold numbers, got an array of dtype {v.dtype}")
    lev = float(threshold) if level is None else float(level)
    z = v.astype(np.float32)  # a copy: the caller's array is left alone
    z -= np.float32(lev)
    return _outline(z, threshold, lev, pixel_size, simplify_px, min_feature_px, what)


def _outline(
    z: np.ndarray,
    threshold: float,
    lev: float,
    pixel_size: float,
    simplify_px: float,
    min_feature_px: float,
    what: str,
) -> Raw:
    """:func:`outline_of_image` of ``z``, the grey values less the level (float32, owned:
    changed in place and dropped once traced)."""
    z[np.isnan(z)] = -1.0
    z[z == 0] = -_NUDGE
    shape = z.shape
    h = z.shape[0]
    if not (z > 0).any():
        raise NotPolygonalError(f"the {what} has no object pixels")
    report = clean(z, min_feature_px)
    dropped = _dropped_text(report)
    mask = z > 0
    if not mask.any():
        raise NotPolygonalError(
            f"the {what} has no object left once features under min_feature_px = "
            f"{min_feature_px:g} px are dropped as noise ({dropped}); lower min_feature_px "
            "(0 keeps every pixel)"
        )
    _bound(mask, what, min_feature_px)
    zz, shift = _crop(z, mask)
    del mask, z
    traced = _trace(zz, shift)
    del zz
    n_traced = sum(len(r) for p in traced for r in p)
    simple, moved = [], 0.0
    for p in traced:
        rings = []
        for r in p:
            new, d = _simplify_ring(r, simplify_px)
            rings.append(new)
            moved = max(moved, d)
        simple.append(rings)
    geom = _geometry(simple, h, pixel_size)
    refitted = True
    if simplify_px > 0 and not _valid(geom):
        refitted = False
        geom = shapely.simplify(_geometry(traced, h, pixel_size), simplify_px * pixel_size)
        moved = simplify_px
        if not _valid(geom):
            geom = _geometry([[_merge_collinear(r) for r in p] for p in traced], h, pixel_size)
            moved = 0.0
    moved = 0.0 if moved < 1e-9 else moved  # rounding
    polys = [geom] if isinstance(geom, Polygon) else list(geom.geoms)
    area = np.array([p.area for p in polys])
    order = np.argsort(-area, kind="stable")
    polys = [polys[i] for i in order]
    geom = polys[0] if len(polys) == 1 else MultiPolygon(polys)
    parts, multi = from_shapely(geom)
    n_after = sum(len(r) - 1 for rings in parts for r in rings)
    n_holes = sum(len(rings) - 1 for rings in parts)
    if simplify_px == 0:
        how = "collinear runs merged"
    else:
        how = f"simplified within {simplify_px:g} px, traced points moved <= {moved:.2g} px"
        if not refitted:
            how += "; corners not restored (the refitted outline would cross itself)"
    note = (
        f"{what}: {plural(len(parts), 'part')}, {plural(n_holes, 'hole')}, "
        f"{n_traced} -> {n_after} vertices ({how}"
    )
    if min_feature_px > 0:
        note += f"; features under {min_feature_px:g} px dropped"
        note += f": {dropped})" if dropped else ")"
    else:
        note += ")"
    found = []
    if dropped:
        found.append(f"noise under min_feature_px = {min_feature_px:g} px dropped: {dropped}")
    if moved > MOVED_WARNING_PX:
        found.append(
            f"simplify_px = {simplify_px:g} moved the outline by up to {moved:.3g} px "
            f"(more than {MOVED_WARNING_PX:g} px) from the traced edge"
        )
    if len(polys) > MANY_PARTS:
        found.append(
            f"{len(polys)} parts, grasped together as one object: is the picture of one "
            "part? (a threshold or invert that fits it better, or a crop, gives one)"
        )
    small = area[order][1:] < SMALL_PART_FRACTION * area[order][0]
    if small.any():
        px = area[order][1:][small] / pixel_size**2
        found.append(
            f"{plural(int(small.sum()), 'part')} smaller than {SMALL_PART_FRACTION:.0%} of the "
            f"largest (the largest of them {px.max():.3g} pixels): dust? raise min_feature_px "
            "to drop them"
        )
    details = {
        "n_parts": len(parts),
        "n_holes": n_holes,
        "n_vertices_traced": n_traced,
        "n_vertices": n_after,
        "simplify_px": simplify_px,
        "moved_px": moved,
        "corners_restored": bool(simplify_px > 0 and refitted),
        "min_feature_px": min_feature_px,
        "dropped": report,
        "pixel_size": pixel_size,
        # lengths are in pixels when a pixel is 1 long; read_image names a given unit
        "unit": "px" if pixel_size == 1.0 else None,
        "threshold": float(threshold),
        "level": lev,
        "shape": tuple(int(c) for c in shape),
    }
    return Raw(parts, multi, note, details, found)


def outline_of_mask(mask: Any, **options: Any) -> Raw:
    """Trace the outline of a 2D mask: its non-zero pixels are the object.

    Parameters
    ----------
    mask : (H, W) array_like
        The mask; row 0 is the top of the picture.
    **options
        ``pixel_size``, ``simplify_px``, ``min_feature_px`` and ``what``, as
        for :func:`outline_of_image`.

    Returns
    -------
    Raw
        As :func:`outline_of_image` on the 0/1 mask: the trace runs through
        the midpoints between object and background pixel centres.
    """
    m = np.asarray(mask)
    if m.ndim != 2 or 0 in m.shape:
        raise ParameterError(f"the mask must be a non-empty 2D array, got shape {m.shape}")
    options.setdefault("what", "mask")
    return outline_of_image(m != 0, threshold=0.5, **options)


def read_image(
    data: bytes,
    *,
    threshold: float = 0.5,
    invert: bool = False,
    pixel_size: float = 1.0,
    simplify_px: float = DEFAULT_SIMPLIFY_PX,
    min_feature_px: float = DEFAULT_MIN_FEATURE_PX,
    pixel_unit: str | None = None,
) -> Raw:
    """Read an image file's bytes and trace its outline (see the module's description).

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
        Simplification tolerance in pixels (default :data:`DEFAULT_SIMPLIFY_PX`;
        0: the raw trace, collinear runs merged).
    min_feature_px : float, optional
        Features narrower than this many pixels are noise (default
        :data:`DEFAULT_MIN_FEATURE_PX`; 0 keeps every pixel).
    pixel_unit : str, optional
        The unit of ``pixel_size`` (``"mm"``; on the command line
        ``--pixel-size 0.2mm``), passed on as ``details["unit"]`` for the
        pictures and the text. Default: ``"px"`` when ``pixel_size`` is 1,
        else unknown (None).

    Returns
    -------
    Raw
        As :func:`outline_of_image`.

    Raises
    ------
    icropt.errors.ParseError
        Not an image Pillow can read, or larger than :data:`MAX_IMAGE_PIXELS`.
    icropt.errors.ParameterError
        An option out of range.
    icropt.errors.NotPolygonalError
        No pixel passes the threshold (the message gives the brightest value).
    icropt.errors.TooLargeError
        The trace would be too large.
    """
    if not is_number(threshold) or not 0 <= float(threshold) < 1:
        raise ParameterError(f"threshold must lie in [0, 1), got {excerpt(threshold)}")
    if not isinstance(invert, (bool, np.bool_)):
        raise ParameterError(f"invert must be True or False, got {excerpt(invert)}")
    positive("pixel_size", pixel_size)
    positive("simplify_px", simplify_px, allow_zero=True)
    positive("min_feature_px", min_feature_px, allow_zero=True)
    if pixel_unit is not None and not (
        isinstance(pixel_unit, str) and UNIT_NAME.fullmatch(pixel_unit)
    ):
        raise ParameterError(
            f"pixel_unit must be a unit name of letters such as 'mm', got {excerpt(pixel_unit)}"
        )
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
        values, full = _values(img, bool(invert))
        del img
    except ParseError:
        raise
    except UnidentifiedImageError:
        raise ParseError("not an image Pillow can read (unknown or damaged file)") from None
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as e:
        raise ParseError(f"not an image Pillow can read ({excerpt(str(e), 60)})") from None
    lev = level_of(float(threshold), full)
    if not (values > lev).any():
        side = "darkest" if invert else "brightest"
        best = float(values.max())
        best = 1.0 - best if invert else best
        hint = " (for a 0/1 label mask give threshold=0)" if not invert and best > 0 else ""
        raise NotPolygonalError(
            f"the image has no object pixels: none is {'darker' if invert else 'brighter'} "
            f"than the threshold {float(threshold):g} of the full range; the {side} "
            f"is {best:.4g}{hint}"
        )
    values -= np.float32(lev)  # the grey values less the level, in place
    raw = _outline(
        values, float(threshold), lev, float(pixel_size), float(simplify_px),
        float(min_feature_px), "image",
    )  # fmt: skip
    raw.details.update(invert=bool(invert))
    if pixel_unit is not None:
        raw.details.update(unit=pixel_unit)
    return raw


def _sniff(head: bytes) -> bool:
    return head.startswith((b"\x89PNG\r\n\x1a\n", b"\xff\xd8\xff", b"II*\x00", b"MM\x00*", b"BM"))


FORMAT = register(
    Format(
        name="image",
        title="an image",
        extensions=EXTENSIONS,
        options=(
            "threshold",
            "invert",
            "pixel_size",
            "simplify_px",
            "min_feature_px",
            "pixel_unit",
        ),
        read=lambda data, ext, *, max_vertices=None, **options: read_image(data, **options),
        sniff=_sniff,
        needs="Pillow and contourpy (they come with matplotlib)",
    )
)
