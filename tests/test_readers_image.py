"""Tests of icropt.readers.image: masks and photo-like pictures to outlines (files written
by the tests; the photographs by tests/support_images.py)."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from PIL import Image
from shapely.geometry import MultiPolygon, Polygon
from support import RECT_AREA_20
from support_images import (
    BACKGROUND,
    Speck,
    checkerboard,
    dusty_bracket,
    faces,
    photo,
    placed,
    plate,
    rotated_plate,
    speck_plate,
    write_photo,
)
from support_readers import write_png

import icropt
from icropt.errors import InputWarning, NotPolygonalError, ParameterError, ParseError, TooLargeError
from icropt.readers import read_geometry_file, read_outline
from icropt.readers.image import (
    DEFAULT_MIN_FEATURE_PX,
    DEFAULT_SIMPLIFY_PX,
    MAX_IMAGE_PIXELS,
    MAX_RINGS,
    level_of,
    outline_of_image,
    outline_of_mask,
)

#: A photographed plate's value against its true polygon's, where its contact
#: faces span 100 pixels or more (the issue's target).
PHOTO_RTOL = 0.01
#: Below that, each region may lose (or gain) about this many pixels at its ends,
#: where blur rounds the corner off.
CORNER_PX = 1.0
#: Sub-pixel positions from grey levels: the values are float32 fractions of the range.
GREY_ATOL = 1e-4
#: The raw options: no noise dropped, no simplification (the old reader's trace).
RAW = {"min_feature_px": 0, "simplify_px": 0}


def rect_mask(px_per_unit: int = 100, margin: int = 7) -> np.ndarray:
    h, w = px_per_unit, 2 * px_per_unit
    m = np.zeros((h + 2 * margin, w + 3 * margin), dtype=bool)
    m[margin : margin + h, 2 * margin : 2 * margin + w] = True
    return m


def traced_area(w: int, h: int, t: float) -> float:
    """Area of the raw trace of a w x h pixel rectangle whose outline crosses the level at
    ``t`` of the way from its edge pixels' centres to the background's."""
    d = 0.5 - t  # each side moves in by this
    return (w - 2 * d) * (h - 2 * d) - 2 * t * t  # less four corners cut, legs t


def solve(geom) -> icropt.ICR:
    return icropt.optimal_icr(geom, 20, certify=False)


def read_photo(tmp_path, image: np.ndarray, pixel_size: float, **options):
    return read_outline(
        write_photo(tmp_path / "photo.png", image), pixel_size=pixel_size, **options
    )


# ---------------------------------------------------------------- binary masks


def test_rectangle_at_100_px_per_unit_comes_out_exact(tmp_path):
    # marching squares cuts every corner by half a pixel; refitting the sides and
    # meeting them again gives the rectangle back, to rounding
    path = write_png(tmp_path / "rect.png", rect_mask())
    out = read_outline(path, pixel_size=0.01)
    assert out.details["n_vertices"] == 4 and out.details["corners_restored"]
    assert out.geometry.bounds == pytest.approx((0.14, 0.07, 2.14, 1.07), abs=1e-12)
    assert solve(out.geometry).value == pytest.approx(RECT_AREA_20, rel=1e-9)
    raw = read_geometry_file(path, pixel_size=0.01, **RAW)
    assert solve(raw).value == pytest.approx(RECT_AREA_20, rel=1e-9)  # the cut corners are far


def test_frame_is_y_up_from_the_bottom_left_corner(tmp_path):
    m = np.zeros((10, 20), dtype=bool)
    m[0:2, 0:3] = True  # top-left corner of the picture
    geom = read_geometry_file(write_png(tmp_path / "corner.png", m), pixel_size=0.5, **RAW)
    # pixel (row r, column c) covers [c, c + 1] x [H - r - 1, H - r] pixels
    assert geom.bounds == pytest.approx((0.0, 4.0, 1.5, 5.0))
    assert geom.area == pytest.approx(6 * 0.25 - 4 * 0.5 * 0.25**2)  # corners cut by half a pixel


def test_parts_and_holes_come_largest_first(tmp_path):
    m = np.zeros((60, 100), dtype=bool)
    m[5:55, 5:45] = True
    m[10:20, 10:20] = False
    m[30:45, 15:35] = False
    m[35:40, 22:28] = True  # an island in a hole: a third part
    m[5:55, 55:95] = True
    m[20:40, 65:85] = False
    out = read_outline(write_png(tmp_path / "mask.png", m), **RAW)
    geom = out.geometry
    assert isinstance(geom, MultiPolygon) and len(geom.geoms) == 3
    areas = [p.area for p in geom.geoms]
    assert areas == sorted(areas, reverse=True)
    assert [len(p.interiors) for p in geom.geoms] == [2, 1, 0]
    assert out.details["n_parts"] == 3 and out.details["n_holes"] == 3
    assert out.note.startswith("image: 3 parts, 3 holes, ")
    assert out.note.endswith("vertices (collinear runs merged)")
    # every pixel edge is kept: the area is that of the pixels less the cut corners
    assert geom.area == pytest.approx(m.sum(), rel=1e-2)


def test_diagonal_neighbours_stay_apart(tmp_path):
    m = np.zeros((6, 6), dtype=bool)
    m[1:3, 1:3] = True
    m[3:5, 3:5] = True  # touches the first square at one corner
    geom = read_geometry_file(write_png(tmp_path / "diag.png", m), **RAW)
    assert isinstance(geom, MultiPolygon) and len(geom.geoms) == 2


def test_corners_that_would_touch_are_left_cut(tmp_path):
    # restoring both squares' corners would make them meet at one point: the
    # plain simplification is kept, and the note says so
    m = np.zeros((40, 40), dtype=bool)
    m[5:20, 5:20] = True
    m[20:35, 20:35] = True
    out = read_outline(write_png(tmp_path / "diag.png", m))
    assert isinstance(out.geometry, MultiPolygon) and len(out.geometry.geoms) == 2
    assert not out.details["corners_restored"] and "corners not restored" in out.note


def test_object_touching_the_border(tmp_path):
    geom = read_geometry_file(write_png(tmp_path / "full.png", np.ones((5, 8), bool)))
    assert geom.bounds == (0.0, 0.0, 8.0, 5.0)


def test_collinear_runs_are_merged_losslessly(tmp_path):
    out = read_outline(write_png(tmp_path / "rect.png", rect_mask(50)), **RAW)
    assert out.details["n_vertices"] == 8  # 4 sides and 4 cut corners
    assert out.details["n_vertices_traced"] == 300  # a vertex per pixel step
    assert "-> 8 vertices" in out.note


def test_simplify_px_bounds_how_far_the_outline_moves(tmp_path):
    yy, xx = np.mgrid[:200, :200]
    disc = (yy - 100) ** 2 + (xx - 100) ** 2 < 80**2
    path = write_png(tmp_path / "disc.png", disc)
    exact = read_outline(path, simplify_px=0)
    rough = read_outline(path, simplify_px=1.0)
    assert rough.details["n_vertices"] < exact.details["n_vertices"] / 4
    assert "simplified within 1 px" in rough.note
    moved = rough.details["moved_px"]
    assert 0 < moved <= 1.0 + 1e-9 and f"moved <= {moved:.2g} px" in rough.note
    # the bound is the traced points' distance to the result
    pts = shapely.points(shapely.get_coordinates(exact.geometry.exterior))
    assert shapely.distance(pts, rough.geometry.exterior).max() <= moved + 1e-9


def test_simplification_that_moves_the_outline_far_warns(tmp_path):
    yy, xx = np.mgrid[:200, :200]
    path = write_png(tmp_path / "disc.png", (yy - 100) ** 2 + (xx - 100) ** 2 < 80**2)
    with pytest.warns(InputWarning, match=r"disc.png': simplify_px = 3 moved the outline by up"):
        read_outline(path, simplify_px=3)


@pytest.mark.parametrize("ext", [".png", ".jpg", ".tif", ".bmp"])
def test_file_formats(tmp_path, ext):
    m = rect_mask(20)
    path = tmp_path / f"rect{ext}"
    Image.fromarray(m.astype(np.uint8) * 255).save(
        path, **({"quality": 100} if ext == ".jpg" else {})
    )
    geom = read_geometry_file(path)
    assert geom.area == pytest.approx(40 * 20, rel=0.02)


def test_threshold_and_invert(tmp_path):
    grey = np.full((30, 40), 250, dtype=np.uint8)  # a light background
    grey[5:25, 5:20] = 20  # a dark object
    grey[5:25, 25:35] = 160  # a mid-grey object
    path = write_png(tmp_path / "drawing.png", grey)
    dark = read_geometry_file(path, invert=True, **RAW)
    # the grey level 0.5 lies 0.467 of the way from the object's 235 (inverted) to 5
    assert dark.area == pytest.approx(traced_area(20, 15, (235 - 127.5) / 230), rel=1e-6)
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
    # threshold 0 lies on a value: the level moves between 0 and 1, the midpoints
    assert level_of(0.0, 255) == pytest.approx(0.5 / 255)
    assert read_geometry_file(path, threshold=0, **RAW).area == pytest.approx(36 - 0.5)
    assert read_geometry_file(path, threshold=0).area == pytest.approx(36)  # corners restored


def test_16_bit_and_colour_and_alpha(tmp_path):
    m = rect_mask(10)
    Image.fromarray(m.astype(np.uint16) * 60000).save(tmp_path / "deep.png")
    area = traced_area(20, 10, (60000 - 32767.5) / 60000)
    assert read_geometry_file(tmp_path / "deep.png", **RAW).area == pytest.approx(area, rel=1e-6)
    rgb = np.zeros((*m.shape, 3), dtype=np.uint8)
    rgb[m] = (255, 255, 255)
    Image.fromarray(rgb).save(tmp_path / "rgb.png")
    assert read_geometry_file(tmp_path / "rgb.png", **RAW).area == pytest.approx(200 - 0.5)
    rgba = np.full((*m.shape, 4), 255, dtype=np.uint8)
    rgba[..., 3] = m * 255  # white everywhere, transparent outside the object
    Image.fromarray(rgba).save(tmp_path / "rgba.png")
    assert read_geometry_file(tmp_path / "rgba.png", **RAW).area == pytest.approx(200 - 0.5)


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
        ({"min_feature_px": -1}, "min_feature_px must be >= 0"),
        ({"min_feature_px": float("inf")}, "min_feature_px must be a finite number"),
        ({"invert": "yes"}, "invert must be True or False"),
    ],
)
def test_bad_options(tmp_path, options, match):
    path = write_png(tmp_path / "m.png", rect_mask(5))
    with pytest.raises(ParameterError, match=match):
        read_geometry_file(path, **options)


def test_outline_of_an_array_mask():
    m = rect_mask(10)
    raw = outline_of_mask(m, pixel_size=0.1, **RAW)
    poly = shapely.Polygon(raw.parts[0][0])
    assert poly.area == pytest.approx((200 - 0.5) * 0.01)
    assert shapely.Polygon(outline_of_mask(m, pixel_size=0.1).parts[0][0]).area == pytest.approx(2)
    with pytest.raises(ParameterError, match="2D array"):
        outline_of_mask(np.ones(5))
    with pytest.raises(ParameterError, match="must hold numbers"):
        outline_of_image(np.array([["a", "b"]]))


def test_defaults_are_those_documented():
    assert (DEFAULT_SIMPLIFY_PX, DEFAULT_MIN_FEATURE_PX) == (0.7, 3.0)


# ---------------------------------------------------------------- grey levels


def test_grey_levels_place_the_edge_within_a_pixel(tmp_path):
    # a column half covered by the object moves its edge by half a pixel
    grey = np.zeros((20, 30), dtype=np.uint8)
    grey[2:18, 5:20] = 255
    grey[2:18, 20] = 128  # 128 / 255 is just over one half
    out = read_outline(write_png(tmp_path / "aa.png", grey), min_feature_px=0)
    minx, _, maxx, _ = out.geometry.bounds
    assert (minx, maxx) == pytest.approx((5.0, 20.5 + 0.5 / 127.5), abs=GREY_ATOL)


@pytest.mark.parametrize("angle", [0, 5, 12, 30, 45, 60, 85])
def test_rotated_photographed_plate_within_one_percent(tmp_path, angle):
    # the plate, 80 x 40 mm with a 10 mm bore, at 0.2 mm per pixel: its
    # contact faces span 200 pixels. A 0/1 mask's staircase gave 3.84 for 847.8
    poly = rotated_plate(angle)
    true = solve(poly)
    out = read_photo(tmp_path, photo(poly, 0.2, seed=angle), 0.2)
    res = solve(out.geometry)
    assert res.value == pytest.approx(true.value, rel=PHOTO_RTOL)
    assert faces(res, poly) == faces(true, poly)
    assert out.details["n_parts"] == 1 and out.details["n_holes"] == 1


@pytest.mark.parametrize(("angle", "pixel_size"), [(12, 0.1), (60, 0.1), (30, 0.3), (85, 0.3)])
def test_other_resolutions_within_one_percent(tmp_path, angle, pixel_size):
    poly = rotated_plate(angle)
    true = solve(poly)
    res = solve(read_photo(tmp_path, photo(poly, pixel_size, seed=1), pixel_size).geometry)
    assert res.value == pytest.approx(true.value, rel=PHOTO_RTOL)
    assert faces(res, poly) == faces(true, poly)


@pytest.mark.parametrize("angle", [12, 45, 85])
def test_coarse_pictures_lose_about_a_pixel_at_each_end(tmp_path, angle):
    # at 0.5 mm per pixel the 40 mm faces span 80 pixels: below the 1 % target,
    # each region may lose (or gain) about a pixel where blur rounds a corner off
    poly = rotated_plate(angle)
    true = solve(poly)
    res = solve(read_photo(tmp_path, photo(poly, 0.5, seed=2), 0.5).geometry)
    length = np.sqrt(true.value)  # both regions are as long
    assert res.value == pytest.approx(true.value, rel=2 * CORNER_PX * 0.5 / length)
    assert faces(res, poly) == faces(true, poly)


def test_blur_noise_and_lighting(tmp_path):
    poly = rotated_plate(30)
    true = solve(poly)
    image = photo(poly, 0.2, blur_px=1.0, noise=0.04, lighting=0.1, seed=3)
    res = solve(read_photo(tmp_path, image, 0.2).geometry)
    assert res.value == pytest.approx(true.value, rel=PHOTO_RTOL)


def test_a_90_x_30_plate_at_0_4_mm_per_pixel(tmp_path):
    # the case of short faces: 75 pixels, where a plain simplification at
    # half a pixel lost 4.9 %
    poly = placed(plate(90, 30, 7))
    true = solve(poly)
    res = solve(read_photo(tmp_path, photo(poly, 0.4, seed=1), 0.4).geometry)
    assert res.value == pytest.approx(true.value, rel=2 * CORNER_PX * 0.4 / np.sqrt(true.value))


# ---------------------------------------------------------------- noise


def test_a_speck_on_the_edge_costs_nothing(tmp_path):
    # the 50 x 30 mm plate: one 2 x 2 px dark speck on the edge where the
    # regions lie cut the value by 19 % (331.19 to 269.34). Blurred, it is less
    # than two pixels deep: simplification smooths it out
    poly, speck = speck_plate()
    clean = solve(read_photo(tmp_path, photo(poly, 0.2, seed=1), 0.2).geometry)
    assert clean.value == pytest.approx(solve(poly).value, rel=PHOTO_RTOL)
    dirty = solve(read_photo(tmp_path, photo(poly, 0.2, seed=1, specks=(speck,)), 0.2).geometry)
    assert dirty.value == pytest.approx(clean.value, rel=PHOTO_RTOL)


def test_a_sharp_notch_is_filled(tmp_path):
    # without blur a 2 x 2 px notch in the middle of a short face is two pixels deep:
    # kept, it splits the face where both regions lie
    m = rect_mask(90)
    m[7 + 44 : 7 + 46, 14 + 178 : 14 + 180] = False
    path = write_png(tmp_path / "notch.png", m)
    with pytest.warns(InputWarning, match=r"1 edge notch \(4 pixels\) filled"):
        out = read_outline(path, pixel_size=1 / 90)
    assert solve(out.geometry).value == pytest.approx(RECT_AREA_20, rel=1e-9)
    kept = solve(read_geometry_file(path, pixel_size=1 / 90, min_feature_px=0))
    assert kept.value < 0.9 * RECT_AREA_20


def test_dusty_bracket_reads_as_one_part(tmp_path):
    # 30 specks of 2 x 2 px used to read as 5 parts and 14 holes
    poly, specks = dusty_bracket()
    image = photo(poly, 0.2, specks=specks, seed=4)
    with pytest.warns(
        InputWarning, match=r"15 specks \(largest \d pixels\) removed, 1\d pin-holes"
    ):
        out = read_photo(tmp_path, image, 0.2)
    assert out.details["n_parts"] == 1 and out.details["n_holes"] == 2
    dropped = out.details["dropped"]
    assert dropped["specks"] == 15 and dropped["largest_specks"] <= 9
    true = solve(poly)
    res = solve(out.geometry)
    assert res.value == pytest.approx(true.value, rel=PHOTO_RTOL)
    assert faces(res, poly) == faces(true, poly)
    with pytest.warns(InputWarning) as caught:
        raw = read_photo(tmp_path, image, 0.2, min_feature_px=0)
    said = [str(w.message).split("': ", 1)[1] for w in caught]
    assert said[0].startswith("16 parts, grasped together as one object")
    assert said[1].startswith("15 parts smaller than 1% of the largest")
    assert raw.details["n_parts"] == 16  # the bracket first
    assert raw.geometry.geoms[0].area == pytest.approx(out.geometry.area, rel=0.01)


def test_min_feature_px_keeps_features_the_disk_fits_in(tmp_path):
    m = np.zeros((40, 40), dtype=bool)
    m[20:30, 20:30] = True
    m[5:8, 5:8] = True  # 3 x 3: a 3-pixel disk (a 3 x 3 square) fits
    m[5:7, 20:22] = True  # 2 x 2: it does not
    path = write_png(tmp_path / "m.png", m)
    with pytest.warns(InputWarning, match=r"min_feature_px = 3 px dropped: 1 speck \(4 pixels\)"):
        out = read_outline(path, min_feature_px=3, simplify_px=0)
    assert out.details["n_parts"] == 2
    with pytest.warns(InputWarning, match=r"2 specks \(largest 9 pixels\) removed"):
        big = read_outline(path, min_feature_px=4)  # a 13-pixel disk: 3 x 3 is noise too
    assert big.details["n_parts"] == 1 and big.geometry.area == pytest.approx(100)
    assert read_outline(path, min_feature_px=1.9).details["n_parts"] == 3  # one pixel: all kept


def test_edges_along_a_pixel_row_are_not_trimmed(tmp_path):
    # a face just off a pixel row leaves slivers that barely cross the threshold;
    # they are the edge, not bumps
    poly = rotated_plate(85)
    out = read_photo(tmp_path, photo(poly, 0.3, seed=1), 0.3)
    assert out.details["dropped"]["bumps"] == 0


def test_nothing_left_after_the_noise(tmp_path):
    path = write_photo(tmp_path / "board.png", checkerboard(1000, 1))
    with pytest.raises(
        NotPolygonalError, match=r"no object left .*500000 specks \(largest 1 pixel\)"
    ):
        read_outline(path)


# ---------------------------------------------------------------- bounds


def test_a_checkerboard_is_refused_before_tracing(tmp_path):
    # a 2 KB checkerboard of 1000 x 1000 pixels ran past 180 s
    path = write_photo(tmp_path / "board.png", checkerboard(1000, 1))
    assert path.stat().st_size < 4000
    with pytest.raises(TooLargeError, match=r"500000 separate parts, more than icropt traces"):
        read_outline(path, min_feature_px=0)
    path = write_photo(tmp_path / "board4.png", checkerboard(1000, 4))
    with pytest.raises(TooLargeError, match=rf"31250 separate parts.*MAX_RINGS = {MAX_RINGS}"):
        read_outline(path)


def test_too_many_vertices_are_refused_before_tracing(tmp_path, monkeypatch):
    from icropt.readers import image

    monkeypatch.setattr(image, "MAX_TRACED_VERTICES", 100)
    path = write_png(tmp_path / "rect.png", rect_mask(50))
    with pytest.raises(TooLargeError, match=r"about 300 vertices before simplification"):
        read_outline(path)


def test_dark_speck_in_a_photo_is_a_pin_hole(tmp_path):
    poly = placed(plate(30, 20))
    speck = Speck(15.0, 12.0, 0.4, BACKGROUND)
    with pytest.warns(InputWarning, match="1 pin-hole"):
        out = read_photo(tmp_path, photo(poly, 0.2, specks=(speck,), seed=2), 0.2)
    assert out.details["n_holes"] == 0
