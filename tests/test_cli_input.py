"""Tests of the command line's INPUT handling (icropt.cli._common): formats, options, safety."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest
from support import RECT_AREA_20, RECT_2x1
from support import RECT_FILE as RECT
from support_cli import run_cli
from support_images import checkerboard
from support_readers import svg_path_data, write_png, write_svg

import icropt

#: Longest error line the command line prints.
MAX_LINE = 500


run = run_cli


def one_error(code, out, err) -> str:
    assert code == 2, (code, out, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("icropt: error: "), err
    assert len(lines[0]) <= MAX_LINE
    return lines[0]


def rect_png(tmp_path) -> Path:
    m = np.zeros((114, 221), dtype=bool)
    m[7:107, 14:214] = True
    return write_png(tmp_path / "rect.png", m)


# ---------------------------------------------------------------- example:NAME


def test_example_never_reads_a_file(capsys, tmp_path, monkeypatch):
    # a file called example:star, or a link to a secret, used to win over the example
    secret = tmp_path / "secret.txt"
    secret.write_text("root:$y$j9T$SECRET-HASH:19000:0:99999:7:::\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    os.symlink(secret, tmp_path / "example:rectangle")
    (tmp_path / "example:star").write_text("POINT (1 2)", encoding="utf-8")
    code, out, err = run(capsys, "solve", "example:rectangle", "--format", "json", "--no-certify")
    assert code == 0, err
    assert json.loads(out)["value"] == pytest.approx(RECT_AREA_20)
    assert "SECRET" not in out + err
    code, out, err = run(capsys, "solve", "example:star", "--no-certify")
    assert code == 0 and "input: example:star (62 vertices" in out


def test_unknown_example_echoes_no_file(capsys, tmp_path, monkeypatch):
    secret = tmp_path / "secret.txt"
    secret.write_text("SECRET-LINE\n", encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    os.symlink(secret, tmp_path / "example:nonesuch")
    line = one_error(*run(capsys, "solve", "example:nonesuch"))
    assert "unknown example 'nonesuch'" in line and "SECRET" not in line


# ---------------------------------------------------------------- echoes and line lengths


@pytest.mark.parametrize(
    "content",
    [
        "SECRET" * 1000,
        "POLYGON ((0 0, 1 0, " + "SECRET " * 1000 + "))",
        '{"type": "' + "SECRET" * 1000 + '"}',
        '{"' + "SECRET" * 1000 + '": 1}',
        '{"exterior": [[0, 0], [1, 0], ["' + "SECRET" * 1000 + '", 1]]}',
    ],
)
def test_errors_echo_only_a_short_excerpt(capsys, tmp_path, content):
    path = tmp_path / "bad.wkt"
    path.write_text(content, encoding="utf-8")
    line = one_error(*run(capsys, "solve", str(path)))
    assert line.count("SECRET") <= 6, line  # a few dozen characters at most


def test_long_path_keeps_the_line_short(capsys, tmp_path):
    line = one_error(*run(capsys, "solve", str(tmp_path / ("d" * 3000) / "x.wkt")))
    assert "x.wkt': file name too long" in line


# ---------------------------------------------------------------- formats and their options


def test_image_input_prints_the_readers_note(capsys, tmp_path):
    code, out, err = run(capsys, "solve", str(rect_png(tmp_path)), "--pixel-size", "0.01")
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].startswith("input: ") and "(4 vertices, 1 ring)" in lines[0]
    assert lines[1] == (
        "image: 1 part, 0 holes, 600 -> 4 vertices (simplified within 0.7 px, traced points "
        "moved <= 0 px; features under 3 px dropped)"
    )
    value = float(next(ln for ln in lines if ln.startswith("value: ")).split()[1])
    assert value == pytest.approx(RECT_AREA_20, rel=1e-9)
    code, out, err = run(capsys, "solve", str(rect_png(tmp_path)), "--format", "json")
    source = json.loads(out)["source"]
    assert source["format"] == "image" and source["note"].startswith("image: 1 part")
    assert source["details"]["simplify_px"] == 0.7 and source["details"]["min_feature_px"] == 3


def test_reader_and_simplify_notes_together(capsys, tmp_path):
    yy, xx = np.mgrid[:120, :120]
    path = write_png(tmp_path / "disc.png", (yy - 60) ** 2 + (xx - 60) ** 2 < 50**2)
    code, out, err = run(
        capsys, "solve", str(path), "--simplify-px", "0.5", "--simplify", "2", "--no-certify"
    )
    assert code == 0, err
    lines = out.splitlines()
    assert lines[1].startswith("image: 1 part, 0 holes, ") and "within 0.5 px" in lines[1]
    assert lines[2].startswith("simplified with tolerance 2: ")


def test_what_the_reader_drops_is_one_warning_line(capsys, tmp_path):
    m = np.zeros((114, 221), dtype=bool)
    m[7:107, 14:214] = True
    m[30:32, 50:52] = False  # a pin-hole
    m[2:4, 2:4] = True  # a speck
    code, out, err = run(capsys, "solve", str(write_png(tmp_path / "dust.png", m)), "--no-certify")
    assert code == 0 and out.startswith("input: ")
    assert err.splitlines() == [
        f"icropt: warning: '{tmp_path / 'dust.png'}': noise under --min-feature-px = 3 px "
        "dropped: 1 speck (4 pixels) removed, 1 pin-hole (4 pixels) filled"
    ]
    code, out, err = run(
        capsys, "solve", str(tmp_path / "dust.png"), "--min-feature-px", "0", "--no-certify"
    )
    assert code == 0 and "2 parts, 1 hole" in out
    assert "1 part smaller than 1% of the largest" in err and len(err.splitlines()) == 1


def test_a_checkerboard_is_refused_with_one_line(capsys, tmp_path):
    path = str(write_png(tmp_path / "board.png", checkerboard(1000, 1)))
    line = one_error(*run(capsys, "solve", path, "--min-feature-px", "0"))
    assert "500000 separate parts, more than icropt traces" in line
    assert "raise --min-feature-px" in line
    line = one_error(*run(capsys, "solve", path))
    assert "no object left once features under --min-feature-px = 3 px are dropped" in line


def test_feature_of_a_collection(capsys, tmp_path):
    path = tmp_path / "set.geojson"
    square = {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [1, 1], [0, 1]]]}
    rect = {"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 1], [0, 1]]]}
    path.write_text(
        json.dumps(
            {
                "type": "FeatureCollection",
                "features": [
                    {"type": "Feature", "id": "sq", "properties": {}, "geometry": square},
                    {"type": "Feature", "properties": {"name": "rect"}, "geometry": rect},
                ],
            }
        )
    )
    line = one_error(*run(capsys, "solve", str(path)))
    assert "holds 2 features: choose one with --feature" in line and "icropt batch" in line
    for pick in ("rect", "1"):
        code, out, err = run(capsys, "solve", str(path), "--feature", pick, "--no-certify")
        assert code == 0, err
        assert out.splitlines()[1] == "GeoJSON: feature 1 ('rect') of 2"
        value = float(next(ln for ln in out.splitlines() if ln.startswith("value: ")).split()[1])
        assert value == pytest.approx(RECT_AREA_20, rel=1e-9)
    code, out, err = run(capsys, "sweep", str(path), "--feature", "sq", "--half-angle", "20:20:5")
    assert code == 0 and "feature 0 ('sq') of 2" in out
    line = one_error(*run(capsys, "gspace", str(path), "--feature", "7", "--rings", "0", "0"))
    assert "feature 7: the collection holds 2 features (indices 0 to 1)" in line
    line = one_error(*run(capsys, "solve", str(path), "--feature", "round"))
    assert "no feature of the collection has that id or name" in line and "'sq', 'rect'" in line
    line = one_error(*run(capsys, "solve", RECT, "--feature", "0"))
    assert "holds one object, not a GeoJSON FeatureCollection; leave --feature out" in line
    line = one_error(*run(capsys, "solve", str(rect_png(tmp_path)), "--feature", "0"))
    assert "--feature does not apply" in line and "text (WKT, GeoJSON, JSON) only" in line


def test_svg_input_in_every_subcommand(capsys, tmp_path):
    a = icropt.shapes.letter_a()
    path = str(write_svg(tmp_path / "a.svg", f'<path d="{svg_path_data(a)}"/>'))
    code, out, err = run(capsys, "sweep", path, "--half-angle", "20:20:5", "--format", "json")
    assert code == 0, err
    want = icropt.optimal_icr(a, 20, certify=False).value
    assert json.loads(out)[0]["area"] == pytest.approx(want, rel=1e-9)
    code, out, err = run(
        capsys, "gspace", path, "--rings", "0", "1", "--plot", str(tmp_path / "g.png")
    )
    assert code == 0, err
    assert out.splitlines()[0].startswith("svg: 2 outlines from 1 path")


@pytest.mark.parametrize(
    ("argv", "words"),
    [
        ([RECT, "--pixel-size", "2"], ["--pixel-size does not apply to", "rectangle.wkt", "image"]),
        ([RECT, "--invert"], ["--invert does not apply"]),
        ([RECT, "--slice-z", "1"], ["--slice-z does not apply", "a mesh only"]),
        (["{png}", "--flatten-tolerance", "1"], ["--flatten-tolerance", "SVG and DXF"]),
        (["example:star", "--simplify-px", "1"], ["--simplify-px does not apply to example:star"]),
        (["{png}", "--threshold", "1"], ["--threshold", "[0, 1)"]),
        (["{png}", "--pixel-size", "0"], ["--pixel-size", "> 0"]),
        (["{png}", "--pixel-size", "nan"], ["--pixel-size", "finite"]),
        (["{png}", "--simplify-px", "-1"], ["--simplify-px", ">= 0"]),
        (["{png}", "--plane-normal", "0", "0"], ["--plane-normal"]),
    ],
)
def test_options_that_do_not_fit_are_refused(capsys, tmp_path, argv, words):
    png = str(rect_png(tmp_path))
    argv = [a.replace("{png}", png) for a in argv]
    line = one_error(*run(capsys, "solve", *argv))
    for w in words:
        assert w in line, (w, line)


def test_mesh_option_errors_name_the_flags(capsys, tmp_path):
    trimesh = pytest.importorskip("trimesh")
    trimesh.creation.box(extents=(2, 1, 1)).export(tmp_path / "box.stl")
    path = str(tmp_path / "box.stl")
    line = one_error(*run(capsys, "solve", path, "--plane-normal", "0", "0", "0"))
    assert "--plane-normal must not be zero" in line
    line = one_error(*run(capsys, "solve", path, "--slice-z", "0", "--plane-normal", "0", "0", "1"))
    assert "either --slice-z or --plane-origin/--plane-normal" in line
    code, out, err = run(capsys, "solve", path, "--slice-z", "0.25", "--no-certify")
    assert code == 0 and "mesh: 12 triangles cut by z = 0.25" in out


# ---------------------------------------------------------------- read once, caps


def test_the_input_is_validated_once(capsys, monkeypatch):
    from icropt import readers

    calls = []
    real = readers._validate

    def counting(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(readers, "_validate", counting)
    code, _, err = run(capsys, "solve", RECT, "--no-certify")
    assert code == 0, err
    assert len(calls) == 1
    calls.clear()
    code, _, err = run(capsys, "solve", "example:star", "--simplify", "0.01", "--no-certify")
    assert code == 0, err
    assert len(calls) == 2  # the input, and the simplified outline


def test_simplify_reads_more_vertices_than_the_cap(capsys, tmp_path):
    n = 250_000  # more than MAX_VERTICES
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = 1 + 0.1 * np.sin(5 * t)
    pts = np.column_stack([r * np.cos(t), r * np.sin(t)])
    path = tmp_path / "big.wkt"
    path.write_text("POLYGON ((" + ", ".join(f"{x:.9f} {y:.9f}" for x, y in pts) + "))")
    line = one_error(*run(capsys, "solve", str(path)))
    assert "250000 vertices, more than icropt reads (200000)" in line and "--simplify" in line
    code, out, err = run(capsys, "solve", str(path), "--simplify", "0.001", "--no-certify")
    assert code == 0, err
    assert "simplified with tolerance 0.001: 250000 -> " in out


def test_binary_stdin_is_refused(capsys, monkeypatch):
    import io

    class Stdin:
        buffer = io.BufferedReader(io.BytesIO(b"\0" * 100_000))

    monkeypatch.setattr(sys, "stdin", Stdin())
    line = one_error(*run(capsys, "solve", "-"))
    assert "cannot read standard input: not a text file (NUL byte at offset 0)" in line


# ---------------------------------------------------------------- hostile text files

GEOJSON = '{"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 1], [0, 1], [0, 0]]]}'


@pytest.mark.parametrize(
    "name, content, words",
    [
        ("nested.wkt", "GEOMETRYCOLLECTION (" * 30_000 + RECT_2x1 + ")" * 30_000, ["nest"]),
        ("nested.json", "[" * 30_000 + "]" * 30_000, ["nest"]),
        ("nul.wkt", RECT_2x1 + "\0junk", ["NUL"]),
        ("dup.json", GEOJSON[:-1] + ', "type": "Point"}', ["duplicate", "type"]),
        ("typelist.json", GEOJSON.replace('"Polygon"', '["Polygon"]'), ["type"]),
        ("digits.wkt", RECT_2x1.replace("2 0", "2" + "0" * 5000 + " 0"), ["digits"]),
    ],
)
def test_hostile_files_give_one_line_in_every_command(capsys, tmp_path, name, content, words):
    """Each file once crashed, or was half read; the CLI now refuses it with exit status 2."""
    path = tmp_path / name
    path.write_text(content, encoding="utf-8")
    for argv in (
        ("solve", str(path), "--no-certify"),
        ("gspace", str(path), "--rings", "0", "0"),
        ("sweep", str(path), "--half-angle", "10:20:10", "--no-certify"),
    ):
        line = one_error(*run(capsys, *argv))
        assert all(w.lower() in line.lower() for w in words), (argv, line)
