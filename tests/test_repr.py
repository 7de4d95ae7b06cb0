"""Results in a notebook and in print: str is the CLI's summary, repr short and exact, and
the rich reprs (SVG, HTML) draw and list the regions where they are."""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon
from support import RECT_2x1

import icropt
from icropt import _repr, shapes
from icropt.cli import main
from icropt.tolerances import INSET_RTOL, PRINT_ZERO_RTOL

ROOT = Path(__file__).resolve().parents[1]
SVG = "{http://www.w3.org/2000/svg}"
#: The picture's coordinates are written to two decimals: half a unit of the last one.
PIXEL_ATOL = 0.5 * 10.0**-_repr.PIXEL_DECIMALS


@pytest.fixture(scope="module")
def letter_a():
    return icropt.optimal_icr((ROOT / "examples" / "letter-a.wkt").read_text(), 20)


@pytest.fixture(scope="module")
def comb():
    return icropt.optimal_icr((ROOT / "examples" / "comb.wkt").read_text(), 20, certify=False)


@pytest.fixture(scope="module")
def three():
    return icropt.three_finger_icr(shapes.regular_polygon(4), 20, time_limit=1.0)


def cli_text(capsys, *argv: str) -> str:
    assert main(list(argv)) == 0
    return capsys.readouterr().out


def without_times(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if not ln.startswith("time: ")]


# ---------------------------------------------------------------- str and repr


def test_str_is_the_summary_the_command_line_prints(letter_a, capsys, monkeypatch):
    monkeypatch.chdir(ROOT)
    out = cli_text(capsys, "solve", "examples/letter-a.wkt", "--half-angle", "20")
    cli, own = without_times(out), without_times(str(letter_a))
    assert cli[0] == "input: examples/letter-a.wkt (11 vertices, 2 rings)"
    assert own[0] == "object: 11 vertices, 2 rings"
    assert own[1:] == cli[1:]
    assert "finger 2: ring 0 (exterior of polygon 0)" in str(letter_a)
    assert str(letter_a).splitlines()[-1].startswith("time: ")
    # print() shows the summary, not the dataclass
    print(letter_a)
    assert capsys.readouterr().out == str(letter_a) + "\n"


def test_str_of_no_grasp(capsys):
    res = icropt.optimal_icr(shapes.example("triangle"), 20, certify=False)
    assert "no force-closure grasp exists (value 0)" in str(res)
    assert "value: 0" in str(res).splitlines()


def test_repr_is_short_and_exact(letter_a):
    text = repr(letter_a)
    assert text.startswith("ICR(criterion='area', half_angle_deg=20.0, mode='both', value=")
    assert len(text) < 400 and "\n" not in text and "points" not in text
    # every float is written exactly: the numbers read back are the result's
    assert float(re.search(r"value=([^,]+),", text)[1]) == letter_a.value
    starts = [float(s) for s in re.findall(r"start=([^,]+),", text)]
    lengths = [float(s) for s in re.findall(r"length=([^,]+),", text)]
    assert starts == [r.start for r in letter_a.regions]
    assert lengths == [r.length for r in letter_a.regions]
    assert eval(repr(letter_a.regions[0].edges)) == letter_a.regions[0].edges


def test_coordinates_zero_up_to_the_inset_print_as_zero(comb, capsys, monkeypatch):
    """The comb's regions end a relative 1e-10 above y = 0 (the inset): that is 0."""
    ends = [r.points[0][1] for r in comb.regions] + [r.points[-1][1] for r in comb.regions]
    tiny = [y for y in ends if 0 < abs(y) < 1e-6]
    assert tiny and all(abs(y) <= INSET_RTOL * 240 for y in tiny)  # there is something to hide
    text = str(comb)
    assert "path from (50, 0) to (50, 18.1985), edge 1" in text
    assert "path from (0, 18.1985) to (0, 0), edge 11" in text
    assert not re.search(r"\de-0\d,|\de-\d\d\)", text), text
    monkeypatch.chdir(ROOT)
    out = cli_text(capsys, "solve", "examples/comb.wkt", "--no-certify")
    assert "path from (50, 0) to (50, 18.1985), edge 1" in out
    assert "e-09" not in out


def test_zero_is_relative_to_the_object(comb):
    """A comb 1e-12 times the size: its coordinates are small, not zero; its inset's are."""
    small = shapely.affinity.scale(comb.geometry, 1e-12, 1e-12, origin=(0, 0))
    res = icropt.optimal_icr(small, 20, certify=False)
    assert "path from (5e-11, 0) to (5e-11, 1.81985e-11), edge 1" in str(res)
    assert _repr.zero_of(res) == pytest.approx(PRINT_ZERO_RTOL * 240e-12)


def test_three_finger_str_and_repr(three):
    text = str(three)
    assert text.startswith("object: 4 vertices, 1 ring\ncriterion: cube, half-angle 20 deg")
    assert f"value: {three.lower:.10g} (min(a, b, c), certified" in text
    assert f"upper bound: {three.upper:.10g}" in text and f"status: {three.status}" in text
    assert all(f"finger {k}: ring 0" in text for k in (1, 2, 3))
    assert "certificate: the corner-wrench test on" in text
    r = repr(three)
    assert r.startswith("ThreeFingerICR(criterion='cube', half_angle_deg=20.0, lower=")
    assert float(re.search(r"lower=([^,]+),", r)[1]) == three.lower
    assert len(r) < 500 and "points" not in r


# ---------------------------------------------------------------- the SVG


def parse_points(text: str) -> np.ndarray:
    return np.array([[float(v) for v in p.split(",")] for p in text.split()])


def object_rings(svg_root) -> list[np.ndarray]:
    path = svg_root.find(f".//{SVG}path[@class='object']")
    assert path is not None
    return [parse_points(part) for part in re.findall(r"M ([^MZ]+) Z", path.get("d"))]


def pixel_map(res, rings_px):
    """The picture's map object coordinates -> pixels, read off the object's bounding box."""
    px = np.concatenate(rings_px)
    x0, y0, x1, y1 = res.geometry.bounds
    sx = (px[:, 0].max() - px[:, 0].min()) / (x1 - x0)
    sy = (px[:, 1].max() - px[:, 1].min()) / (y1 - y0)
    assert sx == pytest.approx(sy, rel=1e-3)  # equal aspect

    def to_px(p):
        p = np.asarray(p, dtype=float)
        return np.column_stack(
            [px[:, 0].min() + (p[:, 0] - x0) * sx, px[:, 1].max() - (p[:, 1] - y0) * sx]
        )

    return to_px


@pytest.mark.parametrize("name", ["letter_a", "comb", "three"])
def test_svg_draws_the_object_and_each_region_where_it_is(name, request):
    res = request.getfixturevalue(name)
    root = ET.fromstring(res._repr_svg_())
    assert root.tag == f"{SVG}svg"
    rings = object_rings(root)
    assert len(rings) == len(res.rings)
    to_px = pixel_map(res, rings)
    # the object's vertices where they are (each ring as given, closing vertex included)
    for drawn, ring in zip(rings, _repr._rings_of(res.geometry), strict=True):
        np.testing.assert_allclose(drawn, to_px(ring), atol=2 * PIXEL_ATOL)
    lines = root.findall(f".//{SVG}polyline")
    assert len(lines) == len(res.regions)
    for k, (line, reg) in enumerate(zip(lines, res.regions, strict=True)):
        assert line.get("class") == f"region finger-{k + 1}"
        np.testing.assert_allclose(parse_points(line.get("points")), to_px(reg.points), atol=0.01)
        title = line.find(f"{SVG}title").text
        assert title.startswith(f"finger {k + 1}: ring {reg.ring}, start ")
        assert f"length {reg.length:.7g}" in title
    value = root.find(f".//{SVG}text[@class='value']").text
    assert f"{res.value:.6g}" in value


def test_svg_of_no_grasp_says_so():
    res = icropt.optimal_icr(shapes.example("triangle"), 20, certify=False)
    root = ET.fromstring(res._repr_svg_())
    assert root.findall(f".//{SVG}polyline") == []
    assert len(object_rings(root)) == 1
    assert "no force-closure grasp" in root.find(f".//{SVG}text[@class='value']").text


def test_svg_draws_at_most_the_bound_and_says_so():
    n = 450_001
    t = np.linspace(0, 2 * math.pi, n, endpoint=False)
    disc = Polygon(np.column_stack([np.cos(t), np.sin(t)]))
    res = icropt.ICR(
        criterion="area", half_angle_deg=20.0, mu=math.tan(math.radians(20)), mode="both",
        value=0.0, regions=None, rectangle=None, geometry=disc,
        rings=({"ring": 0, "polygon": 0, "kind": "exterior", "length": 2 * math.pi},),
    )  # fmt: skip
    root = ET.fromstring(res._repr_svg_())
    drawn = sum(len(r) for r in object_rings(root))
    assert drawn <= _repr.MAX_REPR_VERTICES
    assert drawn > _repr.MAX_REPR_VERTICES / 2  # thinned no more than needed
    notes = [t.text for t in root.findall(f".//{SVG}text[@class='note']")]
    assert notes == ["simplified: 1 vertex in 3 drawn (450,002 vertices)"]
    # within the picture's precision it is still the disc
    rings = object_rings(root)
    to_px = pixel_map(res, rings)
    centre = to_px([[0.0, 0.0]])[0]
    radius = np.hypot(*(rings[0] - centre).T)
    np.testing.assert_allclose(radius, radius.mean(), atol=2 * PIXEL_ATOL)


# ---------------------------------------------------------------- the HTML


def table_rows(html_text: str) -> dict[str, str]:
    rows = re.findall(r"<tr><th[^>]*>(.*?)</th><td[^>]*>(.*?)</td></tr>", html_text)
    return dict(rows)


def test_html_is_the_picture_beside_a_table(letter_a):
    text = letter_a._repr_html_()
    assert "<svg" in text and text.count("<polyline") == 2
    rows = table_rows(text)
    assert list(rows)[:3] == ["value", "kind", "problem"]
    assert rows["value"] == f"{letter_a.value:.10g} (a * b)"
    assert rows["kind"] == "squeeze"
    for k, reg in enumerate(letter_a.regions):
        row = rows[f"finger {k + 1}"]
        assert row.startswith(f"ring {reg.ring} (exterior of polygon 0), start ")
        assert "from (1.45, 1.2) to (2.55, 1.2)" in rows["finger 1"]
        assert f"length {reg.length:.7g}" in row
    assert rows["certificate"].startswith("combinatorial 1.1; geo_mean ")
    assert rows["certificate"].endswith("solver CLARABEL")


def test_html_of_a_three_finger_result(three):
    rows = table_rows(three._repr_html_())
    assert rows["value"].startswith(f"{three.lower:.10g} (certified lower bound); upper bound")
    assert {"finger 1", "finger 2", "finger 3", "certificate"} <= set(rows)
    assert rows["certificate"].startswith("box of ")


def test_html_escapes_what_it_shows(letter_a):
    # the table is built of escaped text: no stray markup from the values
    text = letter_a._repr_html_()
    assert "a * b" in text and "<b>ICR</b>" in text
    assert ET.fromstring(f"<root>{text}</root>") is not None  # well-formed


def test_the_formatter_takes_units_and_separation():
    # what solve's text gains on branch i24b (--separation, a known unit): one formatter
    from icropt._text import solve_text, top_text

    res = icropt.optimal_icr(RECT_2x1, 20, max_width=3.0, certify=False)
    lines = solve_text(res, "r.svg", "note", units="lengths in mm, values in mm^2").splitlines()
    assert lines[1:4] == ["note", "lengths in mm, values in mm^2", lines[3]]
    assert lines[3].startswith("criterion: area")
    top = top_text([res], 2, res, "r.svg", None, separation=0.5).splitlines()
    assert "gripper: max width 3, sites at least 0.5 apart along the boundary" in top
    assert top[3] == (
        "alternatives: 1 found (asked for 2; no further force-closure grasp keeps at least "
        "0.5 from the regions already chosen)"
    )
