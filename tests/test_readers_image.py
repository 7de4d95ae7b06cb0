"""Tests of icropt.readers.image: binary masks to outlines (files written by the tests)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from PIL import Image
from shapely.geometry import MultiPolygon, Polygon
from support_readers import RECT_VALUE_20, write_png

import icropt
from icropt.errors import NotPolygonalError, ParameterError, ParseError
from icropt.readers import read_geometry_file, read_outline
from icropt.readers.image import MAX_IMAGE_PIXELS, outline_of_mask

#: The traced rectangle's value against the exact one (corners are cut by half a pixel).
TRACE_RTOL = 0.01


def rect_mask(px_per_unit: int = 100, margin: int = 7) -> np.ndarray:
    h, w = px_per_unit, 2 * px_per_unit
    m = np.zeros((h + 2 * margin, w + 3 * margin), dtype=bool)
    m[margin : margin + h, 2 * margin : 2 * margin + w] = True
    return m


def test_rectangle_at_100_px_per_unit(tmp_path):
    path = write_png(tmp_path / "rect.png", rect_mask())
    geom = read_geometry_file(path, pixel_size=0.01)
    minx, miny, maxx, maxy = geom.bounds
    assert (maxx - minx, maxy - miny) == pytest.approx((2.0, 1.0), abs=1e-12)
    res = icropt.optimal_icr(geom, 20, certify=False)
    assert res.value == pytest.approx(RECT_VALUE_20, rel=TRACE_RTOL)


def test_frame_is_y_up_from_the_bottom_left_corner(tmp_path):
    m = np.zeros((10, 20), dtype=bool)
    m[0:2, 0:3] = True  # top-left corner of the picture
    geom = read_geometry_file(write_png(tmp_path / "corner.png", m), pixel_size=0.5)
    # pixel (row r, column c) covers [c, c + 1] x [H - r - 1, H - r] pixels
    assert geom.bounds == pytest.approx((0.0, 4.0, 1.5, 5.0))
    assert geom.area == pytest.approx(6 * 0.25 - 4 * 0.5 * 0.25**2)  # corners cut by half a pixel


def test_parts_and_holes(tmp_path):
    m = np.zeros((60, 100), dtype=bool)
    m[5:55, 5:45] = True
    m[10:20, 10:20] = False
    m[30:45, 15:35] = False
    m[35:40, 22:28] = True  # an island in a hole: a third part
    m[5:55, 55:95] = True
    m[20:40, 65:85] = False
    out = read_outline(write_png(tmp_path / "mask.png", m))
    geom = out.geometry
    assert isinstance(geom, MultiPolygon) and len(geom.geoms) == 3
    assert sorted(len(p.interiors) for p in geom.geoms) == [0, 1, 2]
    assert out.details["n_parts"] == 3 and out.details["n_holes"] == 3
    assert out.note.startswith("mask: 3 parts, 3 holes, ")
    assert out.note.endswith("vertices (collinear runs merged, tolerance 0 px)")
    # every pixel edge is kept: the area is that of the pixels less the cut corners
    assert geom.area == pytest.approx(m.sum(), rel=1e-2)


def test_diagonal_neighbours_stay_apart(tmp_path):
    m = np.zeros((6, 6), dtype=bool)
    m[1:3, 1:3] = True
    m[3:5, 3:5] = True  # touches the first square at one corner
    geom = read_geometry_file(write_png(tmp_path / "diag.png", m))
    assert isinstance(geom, MultiPolygon) and len(geom.geoms) == 2


def test_object_touching_the_border(tmp_path):
    geom = read_geometry_file(write_png(tmp_path / "full.png", np.ones((5, 8), bool)))
    assert geom.bounds == (0.0, 0.0, 8.0, 5.0)


def test_collinear_runs_are_merged_losslessly(tmp_path):
    out = read_outline(write_png(tmp_path / "rect.png", rect_mask(50)))
    assert out.details["n_vertices"] == 8  # 4 sides and 4 cut corners
    assert out.details["n_vertices_traced"] == 300  # a vertex per pixel step
    assert "-> 8 vertices" in out.note


def test_simplify_px(tmp_path):
    yy, xx = np.mgrid[:200, :200]
    disc = (yy - 100) ** 2 + (xx - 100) ** 2 < 80**2
    path = write_png(tmp_path / "disc.png", disc)
    exact = read_outline(path)
    rough = read_outline(path, simplify_px=1.5)
    assert rough.details["n_vertices"] < exact.details["n_vertices"] / 4
    assert "(simplified, tolerance 1.5 px)" in rough.note
    assert rough.geometry.hausdorff_distance(exact.geometry) <= 1.5 + 1e-9


@pytest.mark.parametrize("ext", [".png", ".jpg", ".tif", ".bmp"])
def test_file_formats(tmp_path, ext):
    m = rect_mask(20)
    path = tmp_path / f"rect{ext}"
    Image.fromarray(m.astype(np.uint8) * 255).save(path, quality=100) if ext == ".jpg" else (
        Image.fromarray(m.astype(np.uint8) * 255).save(path)
    )
    geom = read_geometry_file(path)
    assert geom.area == pytest.approx(40 * 20, rel=0.02)


def test_threshold_and_invert(tmp_path):
    grey = np.full((30, 40), 250, dtype=np.uint8)  # a light background
    grey[5:25, 5:20] = 20  # a dark object
    grey[5:25, 25:35] = 160  # a mid-grey object
    path = write_png(tmp_path / "drawing.png", grey)
    dark = read_geometry_file(path, invert=True)
    assert dark.area == pytest.approx(20 * 15 - 0.5, rel=1e-9)
    both = read_geometry_file(path, invert=True, threshold=0.1)  # darker than 0.9 * 255
    assert isinstance(both, MultiPolygon) and len(both.geoms) == 2
    light = read_geometry_file(path, threshold=0.7)  # the background alone
    assert isinstance(light, Polygon) and len(light.interiors) == 2


def test_label_mask_needs_threshold_zero(tmp_path):
    m = np.zeros((10, 10), dtype=np.uint8)
    m[2:8, 2:8] = 1  # a 0/1 label image
    path = write_png(tmp_path / "labels.png", m)
    with pytest.raises(NotPolygonalError, match=r"brightest is 0\.003922 .*threshold=0"):
        read_geometry_file(path)
    assert read_geometry_file(path, threshold=0).area == pytest.approx(36 - 0.5)


def test_16_bit_and_colour_and_alpha(tmp_path):
    m = rect_mask(10)
    Image.fromarray(m.astype(np.uint16) * 60000).save(tmp_path / "deep.png")
    assert read_geometry_file(tmp_path / "deep.png").area == pytest.approx(200 - 0.5)
    rgb = np.zeros((*m.shape, 3), dtype=np.uint8)
    rgb[m] = (255, 255, 255)
    Image.fromarray(rgb).save(tmp_path / "rgb.png")
    assert read_geometry_file(tmp_path / "rgb.png").area == pytest.approx(200 - 0.5)
    rgba = np.full((*m.shape, 4), 255, dtype=np.uint8)
    rgba[..., 3] = m * 255  # white everywhere, transparent outside the object
    Image.fromarray(rgba).save(tmp_path / "rgba.png")
    assert read_geometry_file(tmp_path / "rgba.png").area == pytest.approx(200 - 0.5)


def test_empty_mask(tmp_path):
    path = write_png(tmp_path / "empty.png", np.zeros((10, 10), bool))
    with pytest.raises(NotPolygonalError, match="empty.png': the image has no object pixels"):
        read_geometry_file(path)


def test_not_an_image(tmp_path):
    path = tmp_path / "fake.png"
    path.write_text("POLYGON ((0 0, 1 0, 1 1))", encoding="utf-8")
    with pytest.raises(ParseError, match="fake.png': not an image Pillow can read"):
        read_geometry_file(path)


def test_too_many_pixels(tmp_path, monkeypatch):
    from icropt.readers import image

    monkeypatch.setattr(image, "MAX_IMAGE_PIXELS", 100)
    path = write_png(tmp_path / "big.png", np.ones((20, 20), bool))
    with pytest.raises(ParseError, match=r"20 x 20 pixels, more than icropt reads"):
        read_geometry_file(path)
    assert MAX_IMAGE_PIXELS == 2**25


@pytest.mark.parametrize(
    ("options", "match"),
    [
        ({"pixel_size": 0}, "pixel_size must be > 0"),
        ({"pixel_size": float("nan")}, "pixel_size must be a finite number"),
        ({"threshold": 1.0}, r"threshold must lie in \[0, 1\)"),
        ({"threshold": "high"}, "threshold must lie in"),
        ({"simplify_px": -1}, "simplify_px must be >= 0"),
        ({"invert": "yes"}, "invert must be True or False"),
    ],
)
def test_bad_options(tmp_path, options, match):
    path = write_png(tmp_path / "m.png", rect_mask(5))
    with pytest.raises(ParameterError, match=match):
        read_geometry_file(path, **options)


def test_outline_of_an_array_mask():
    m = rect_mask(10)
    raw = outline_of_mask(m, pixel_size=0.1)
    poly = shapely.Polygon(raw.parts[0][0])
    assert poly.area == pytest.approx((200 - 0.5) * 0.01)
    with pytest.raises(ParameterError, match="2D array"):
        outline_of_mask(np.ones(5))
