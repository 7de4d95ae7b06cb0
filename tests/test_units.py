"""Tests of lengths' units: readers that know them pass them on (the ``source`` block),
and the pictures and the text say them; ``sweep --plot`` gives each criterion its axis."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from support import RECT_FILE as RECT
from support_cli import run_cli

import icropt
from icropt.cli import gspace, solve, sweep
from icropt.errors import ParameterError
from icropt.plotting import plot_alternatives, plot_configuration_space, plot_icr, plot_result

ROOT = Path(__file__).resolve().parents[1]
WRENCH = str(ROOT / "examples" / "wrench.wkt")
#: A 60 x 20 mm plate: the SVG's width in mm over its viewBox makes user units mm.
SVG_MM = (
    '<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="50mm" '
    'viewBox="0 0 100 50"><rect x="10" y="10" width="60" height="20"/></svg>'
)
#: The same stretched, x and y scaled differently: user units of no one length.
SVG_BARE = (
    '<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="100mm" '
    'viewBox="0 0 100 50" preserveAspectRatio="none">'
    '<rect x="10" y="10" width="60" height="20"/></svg>'
)
UNKNOWN = "units of the input"


@pytest.fixture
def svg_mm(tmp_path):
    pytest.importorskip("svgelements")
    path = tmp_path / "plate.svg"
    path.write_text(SVG_MM, encoding="utf-8")
    return str(path)


@pytest.fixture
def svg_bare(tmp_path):
    pytest.importorskip("svgelements")
    path = tmp_path / "bare.svg"
    path.write_text(SVG_BARE, encoding="utf-8")
    return str(path)


@pytest.fixture
def png(tmp_path):
    from PIL import Image

    mask = np.zeros((114, 221), dtype=np.uint8)
    mask[7:107, 14:214] = 255
    path = tmp_path / "rect.png"
    Image.fromarray(mask).save(path)
    return str(path)


@pytest.fixture
def figures(monkeypatch):
    """The figures the commands save, by module."""
    saved = []
    for module in (solve, sweep, gspace):
        monkeypatch.setattr(module, "save_figure", lambda fig, path, fmt: saved.append(fig))
    return saved


def source_unit(capsys, *argv):
    code, out, err = run_cli(capsys, "solve", *argv, "--no-certify", "--format", "json")
    assert code == 0, err
    return json.loads(out)["source"]["unit"]


# ---------------------------------------------------------------- the source block


def test_readers_pass_their_unit_on(capsys, svg_mm, svg_bare, png):
    assert source_unit(capsys, svg_mm) == "mm"
    assert source_unit(capsys, svg_bare) is None  # stretched: no one length
    assert source_unit(capsys, RECT) is None  # text has no unit
    assert source_unit(capsys, png) == "px"  # pixels of side 1
    assert source_unit(capsys, png, "--pixel-size", "0.2mm") == "mm"
    assert source_unit(capsys, png, "--pixel-size", "0.2 um") == "um"
    assert source_unit(capsys, png, "--pixel-size", "0.2") is None  # a length, unit unsaid


def test_pixel_size_with_a_unit_scales_as_without(capsys, png):
    code, out, err = run_cli(
        capsys, "solve", png, "--pixel-size", "0.2mm", "--no-certify", "--format", "json"
    )
    assert code == 0, err
    with_unit = json.loads(out)
    code, out, err = run_cli(
        capsys, "solve", png, "--pixel-size", "0.2", "--no-certify", "--format", "json"
    )
    assert with_unit["value"] == json.loads(out)["value"]
    assert with_unit["source"]["details"]["pixel_size"] == 0.2


@pytest.mark.parametrize("bad", ["0mm", "-1mm", "mm", "0.2m3", "nanmm"])
def test_bad_pixel_size_is_one_line(capsys, png, bad):
    code, out, err = run_cli(capsys, "solve", png, "--pixel-size", bad)
    assert code == 2 and out == "" and err.count("\n") == 1 and "--pixel-size" in err


@pytest.mark.parametrize("bad", ["", "2mm", "m m", 3, "a" * 13])
def test_read_image_refuses_a_bad_pixel_unit(bad):
    from icropt.readers.image import read_image

    with pytest.raises(ParameterError, match="pixel_unit"):
        read_image(b"", pixel_unit=bad)


# ---------------------------------------------------------------- text


def test_text_says_a_known_unit_and_nothing_new_otherwise(capsys, svg_mm):
    code, out, _ = run_cli(capsys, "solve", svg_mm, "--no-certify")
    assert code == 0 and "lengths in mm (a * b in mm^2)" in out.splitlines()
    code, out, _ = run_cli(capsys, "solve", svg_mm, "--no-certify", "--criterion", "square")
    assert "lengths in mm" in out.splitlines()
    code, out, _ = run_cli(capsys, "solve", svg_mm, "--no-certify", "--top", "2")
    assert "lengths in mm (a * b in mm^2)" in out.splitlines()
    code, out, _ = run_cli(capsys, "sweep", svg_mm, "--half-angle", "20:20:1")
    assert "lengths in mm (area in mm^2)" in out.splitlines()
    code, out, _ = run_cli(capsys, "gspace", svg_mm, "--rings", "0", "0")
    assert "lengths in mm (area in mm^2)" in out.splitlines()
    code, out, _ = run_cli(capsys, "solve", RECT, "--no-certify")
    assert "lengths in" not in out


# ---------------------------------------------------------------- pictures


def labels(fig) -> list[str]:
    return [t for ax in fig.axes for t in (ax.get_xlabel(), ax.get_ylabel())]


@pytest.mark.parametrize("top", [[], ["--top", "2"]])
def test_solve_pictures_label_lengths_with_their_unit(capsys, figures, svg_mm, top):
    code, _, err = run_cli(capsys, "solve", svg_mm, "--no-certify", "--plot", "x.png", *top)
    assert code == 0, err
    (fig,) = figures
    assert labels(fig) == [
        "x (mm)",
        "y (mm)",
        "u, finger 1 on ring 0 (mm)",
        "u', finger 2 on ring 0 (mm)",
    ]
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    if top:
        assert texts[0] == "1: value 400 mm²"
    else:
        assert texts[0] == "finger 1: ring 0, length 20 mm"
        assert fig.axes[0].get_title().startswith("area criterion, half-angle 20°, value 400 mm²")


def test_solve_pictures_say_when_the_unit_is_unknown(capsys, figures):
    code, _, err = run_cli(capsys, "solve", RECT, "--no-certify", "--plot", "x.png")
    assert code == 0, err
    (fig,) = figures
    assert all(label.endswith(f"({UNKNOWN})") for label in labels(fig)), labels(fig)
    texts = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert texts[0] == "finger 1: ring 0, length 0.7279"  # as before: no unit to add


def test_gspace_picture_labels(capsys, figures, svg_mm):
    code, _, err = run_cli(capsys, "gspace", svg_mm, "--rings", "0", "0", "--plot", "g.png")
    assert code == 0, err
    assert labels(figures[0]) == ["u, finger 1 on ring 0 (mm)", "u', finger 2 on ring 0 (mm)"]


def test_sweep_plot_has_an_axis_per_criterion_with_units(capsys, figures):
    """Area (a length squared) and square (a length) shared one "optimal value" axis."""
    code, _, err = run_cli(capsys, "sweep", RECT, "--half-angle", "10:30:10", "--plot", "s.png")
    assert code == 0, err
    (fig,) = figures
    area, square = fig.axes
    assert area.get_ylabel() == f"area: a * b ({UNKNOWN}, squared)"
    assert square.get_ylabel() == f"square: min(a, b) ({UNKNOWN})"
    assert area.get_xlabel() == square.get_xlabel() == "friction half-angle (deg)"
    # each panel draws its own criterion's values
    rows = [icropt.optimal_icr(RECT_WKT, a, certify=False) for a in (10, 20, 30)]
    squares = [
        icropt.optimal_icr(RECT_WKT, a, criterion="square", certify=False) for a in (10, 20, 30)
    ]
    (a_line,) = area.get_lines()
    (s_line,) = square.get_lines()
    assert np.allclose(a_line.get_ydata(), [r.value for r in rows], rtol=1e-9)
    assert np.allclose(s_line.get_ydata(), [r.value for r in squares], rtol=1e-9)


def test_sweep_plot_in_mm_and_with_sites(capsys, figures, svg_mm):
    code, _, err = run_cli(
        capsys, "sweep", svg_mm, "--half-angle", "10:30:10", "--top", "2", "--plot", "s.png"
    )
    assert code == 0, err
    area, square = figures[0].axes
    assert area.get_ylabel() == "area: a * b (mm²)"
    assert square.get_ylabel() == "square: min(a, b) (mm)"
    assert len(area.get_lines()) == len(square.get_lines()) == 2  # site 1 and site 2


RECT_WKT = Path(RECT).read_text()


# ---------------------------------------------------------------- the library


def test_plot_functions_take_a_unit():
    from matplotlib.figure import Figure

    res = icropt.optimal_icr(RECT_WKT, 20, certify=False)
    sites = icropt.top_icrs(RECT_WKT, 2, 20, certify=False)
    drawn = plot_icr(res, Figure().subplots(), unit="in")
    assert drawn.ax.get_xlabel() == "x (in)"
    drawn = plot_alternatives(sites, Figure().subplots(), unit="in")
    assert drawn.ax.get_ylabel() == "y (in)"
    drawn = plot_configuration_space(result=res, ax=Figure().subplots(), unit="in")
    assert drawn.ax.get_xlabel() == "u, finger 1 on ring 0 (in)"
    drawn = plot_result(res, Figure(), unit="in")
    assert drawn.icr.ax.get_xlabel() == "x (in)"
    assert drawn.configuration_space.ax.get_ylabel() == "u', finger 2 on ring 0 (in)"


@pytest.mark.parametrize("bad", ["", 3, "a\nb", "x" * 41])
def test_a_bad_unit_is_a_parameter_error(bad):
    from matplotlib.figure import Figure

    res = icropt.optimal_icr(RECT_WKT, 20, certify=False)
    with pytest.raises(ParameterError, match="unit"):
        plot_icr(res, Figure().subplots(), unit=bad)
    with pytest.raises(ParameterError, match="unit"):
        plot_result(res, Figure(), unit=bad)


# ---------------------------------------------------------------- legends clear the labels


def drawn_boxes(fig):
    """Each axes' x label and legend boxes, in display pixels as the Agg renderer draws."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    for ax in fig.axes:
        legend = ax.get_legend()
        if legend is not None and ax.get_xlabel():
            yield ax.xaxis.label.get_window_extent(renderer), legend.get_window_extent(renderer)


@pytest.mark.parametrize(
    "argv",
    [
        ["solve", WRENCH, "--max-width", "100", "--top", "3", "--no-certify"],
        ["solve", WRENCH, "--max-width", "100", "--no-certify"],
        ["solve", RECT, "--no-certify"],
    ],
)
def test_legends_below_clear_the_x_labels(capsys, figures, argv):
    """The legends under each panel were placed for a bare "x" label; the longer
    "x (units of the input)" ran into them (its parentheses under the legend's top)."""
    code, _, err = run_cli(capsys, *argv, "--plot", "x.png")
    assert code == 0, err
    boxes = list(drawn_boxes(figures[0]))
    assert boxes
    for label, legend in boxes:
        assert legend.y1 < label.y0, (label, legend)
