"""Tests of the command line's gripper options: solve --max-width/--finger-radius/--top, gspace."""

from __future__ import annotations

import json
import re

import matplotlib

matplotlib.use("Agg")

import pytest
import shapely
from support import RECT_2x1
from support_cli import run_cli
from support_gripper import COMB, assert_gripper_sound
from support_schema import assert_valid

import icropt
from icropt.cli._gripper import MAX_TOP


@pytest.fixture
def comb(tmp_path):
    path = tmp_path / "comb.wkt"
    path.write_text(COMB, encoding="utf-8")
    return str(path)


@pytest.fixture
def rect(tmp_path):
    path = tmp_path / "rect.wkt"
    path.write_text(RECT_2x1, encoding="utf-8")
    return str(path)


run = run_cli


def values(out: str) -> list[float]:
    """The numbers after ``value:`` / ``alternative k: value`` in text output."""
    return [float(m) for m in re.findall(r"value:? ([0-9.e+-]+) \(", out)]


# ---------------------------------------------------------------- text


def test_solve_text_gripper_lines(capsys, comb):
    code, out, err = run(capsys, "solve", comb, "--finger-radius", "0.6", "--max-width", "4")
    assert code == 0, err
    lines = out.splitlines()
    assert "gripper: max width 4, fingertip radius 0.6" in lines
    # the slots: 10 of 24 length units, two stretches
    assert "unreachable: 41.7 % of ring 0 (2 stretches)" in lines
    res = icropt.optimal_icr(COMB, 20, max_width=4.0, finger_radius=0.6)
    assert values(out) == [pytest.approx(res.value, rel=1e-9)]
    assert sum(ln.startswith("finger ") for ln in lines) == 2


def test_solve_text_point_fingers_show_no_gripper_line(capsys, rect):
    code, out, _ = run(capsys, "solve", rect, "--no-certify", "--finger-radius", "0")
    assert code == 0
    assert "gripper:" not in out and "unreachable" not in out


def test_solve_text_whole_boundary_reachable(capsys, rect):
    code, out, _ = run(capsys, "solve", rect, "--no-certify", "--finger-radius", "0.3")
    assert code == 0
    assert "unreachable: none" in out


def test_solve_text_top_numbers_the_alternatives(capsys, comb):
    code, out, err = run(
        capsys, "solve", comb, "--finger-radius", "0.6", "--top", "3", "--no-certify"
    )
    assert code == 0, err
    lines = out.splitlines()
    assert "alternatives: 3 found" in lines
    heads = [ln for ln in lines if ln.startswith("alternative ")]
    assert [h.split(":")[0] for h in heads] == ["alternative 1", "alternative 2", "alternative 3"]
    sites = icropt.top_icrs(COMB, 3, 20, finger_radius=0.6, certify=False)
    assert values(out) == [pytest.approx(s.value, rel=1e-9) for s in sites]
    # each alternative's two fingers, indented under it
    assert sum(ln.startswith("  finger ") for ln in lines) == 6
    assert sum(ln.startswith("  certificate: not computed") for ln in lines) == 3
    assert lines[-1].startswith("time: ")


def test_solve_text_top_fewer_than_asked(capsys):
    # the equilateral triangle holds nothing at 20 degrees
    code, out, err = run(capsys, "solve", "example:triangle", "--top", "3")
    assert code == 0, err
    assert "alternatives: none found (asked for 3)" in out
    assert "value: 0" in out


def test_solve_text_top_says_when_fewer_were_found():
    # the text of two alternatives found where three were asked for
    from icropt.cli.solve import _top_text

    sites = icropt.top_icrs(RECT_2x1, 2, 20, certify=False)
    text = _top_text(sites, 3, None, "rect.wkt", None)
    assert "alternatives: 2 found (asked for 3; no further force-closure grasp" in text
    assert text.count("\nalternative ") == 2


# ---------------------------------------------------------------- JSON and GeoJSON


def test_solve_json_gripper_keys(capsys, comb):
    code, out, err = run(
        capsys, "solve", comb, "--finger-radius", "0.6", "--max-width", "4", "--format", "json"
    )
    assert code == 0, err
    d = json.loads(out)
    assert_valid(d, "solve")
    assert d["max_width"] == 4.0 and d["finger_radius"] == 0.6
    assert [(u["start"], u["start"] + u["length"]) for u in d["unreachable"]] == [
        pytest.approx((9.0, 14.0)),
        pytest.approx((15.0, 20.0)),
    ]
    res = icropt.ICR.from_dict(d)
    assert res.unreachable and res.max_width == 4.0
    assert_gripper_sound(res)


def test_solve_top_json_document(capsys, comb):
    code, out, err = run(
        capsys, "solve", comb, "--top", "3", "--finger-radius", "0.6", "--format", "json"
    )
    assert code == 0, err
    d = json.loads(out)
    assert_valid(d, "solve-top")
    assert list(d)[:4] == ["schema_version", "icropt_version", "input", "simplified"]
    assert d["top"] == 3 and d["n_results"] == len(d["results"]) == 3
    assert d["finger_radius"] == 0.6 and d["max_width"] is None
    results = [icropt.ICR.from_dict(r) for r in d["results"]]
    assert [r.value for r in results] == sorted((r.value for r in results), reverse=True)
    for k, r in enumerate(results):
        assert len(r.excluded) == 2 * k
        assert r.certificate is not None
        assert_gripper_sound(r)
        assert_valid(d["results"][k], "icr")


def test_solve_top_json_without_results(capsys):
    code, out, err = run(capsys, "solve", "example:triangle", "--top", "2", "--format", "json")
    assert code == 0, err
    d = json.loads(out)
    assert_valid(d, "solve-top")
    assert d["n_results"] == 0 and d["results"] == []
    assert d["criterion"] == "area" and d["half_angle_deg"] == 20.0


def test_solve_top_one_is_still_a_list(capsys, rect):
    code, out, _ = run(capsys, "solve", rect, "--top", "1", "--format", "json", "--no-certify")
    assert code == 0
    d = json.loads(out)
    assert_valid(d, "solve-top")
    (only,) = d["results"]
    code, out, _ = run(capsys, "solve", rect, "--format", "json", "--no-certify")
    single = json.loads(out)
    assert only["value"] == single["value"] and only["regions"] == single["regions"]


def test_solve_geojson_gripper(capsys, comb):
    code, out, err = run(
        capsys, "solve", comb, "--finger-radius", "0.6", "--format", "geojson", "--no-certify"
    )
    assert code == 0, err
    d = json.loads(out)
    assert_valid(d, "solve-geojson")
    assert d["features"][0]["properties"]["finger_radius"] == 0.6


def test_solve_top_geojson_numbers_the_regions(capsys, comb):
    code, out, err = run(
        capsys, "solve", comb, "--top", "3", "--finger-radius", "0.6", "--max-width", "4",
        "--format", "geojson", "--no-certify",
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(out)
    assert_valid(d, "solve-top-geojson")
    obj, *regions = d["features"]
    props = obj["properties"]
    assert props["top"] == 3 and props["n_results"] == 3 and len(props["values"]) == 3
    assert [f["properties"]["alternative"] for f in regions] == [1, 1, 2, 2, 3, 3]
    assert [f["properties"]["role"] for f in regions] == ["finger 1", "finger 2"] * 3
    for f in regions:
        k = f["properties"]["alternative"]
        assert f["properties"]["value"] == props["values"][k - 1]
    # shapely reads it: the object, then six LineStrings on its boundary
    parts = shapely.get_parts(shapely.from_geojson(out))
    assert len(parts) == 7
    for line in parts[1:]:
        assert line.geom_type == "LineString"
        assert parts[0].boundary.distance(line) < 1e-9


# ---------------------------------------------------------------- pictures


def test_solve_plot_with_gripper_and_top(capsys, comb, tmp_path, monkeypatch):
    from icropt.cli import solve

    figures = []
    monkeypatch.setattr(solve, "save_figure", lambda fig, path, fmt: figures.append(fig))
    code, _, err = run(
        capsys, "solve", comb, "--top", "3", "--finger-radius", "0.6", "--max-width", "4",
        "--no-certify", "--plot", str(tmp_path / "p.png"),
    )  # fmt: skip
    assert code == 0, err
    assert "picture written to" in err
    left, right = figures[-1].axes[:2]
    numbers = sorted(t.get_text() for t in left.texts)
    assert numbers == ["1", "1", "2", "2", "3", "3"]
    labels = [t.get_text() for t in left.get_legend().get_texts()]
    assert any("unreachable" in t for t in labels)
    assert any("max width" in t for t in (x.get_text() for x in right.get_legend().get_texts()))


def test_solve_plot_file_with_gripper(capsys, comb, tmp_path):
    path = tmp_path / "g.png"
    code, _, err = run(
        capsys, "solve", comb, "--finger-radius", "0.6", "--no-certify", "--plot", str(path)
    )
    assert code == 0, err
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# ---------------------------------------------------------------- gspace


def test_gspace_gripper_text_and_json(capsys, comb, tmp_path):
    path = tmp_path / "g.png"
    code, out, err = run(
        capsys, "gspace", comb, "--rings", "0", "0", "--max-width", "4", "--finger-radius",
        "0.6", "--plot", str(path),
    )  # fmt: skip
    assert code == 0, err
    assert "max width 4: the limit crosses the domain" in out
    assert "fingertip radius 0.6: unreachable 41.7 % of ring 0" in out
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    code, out, err = run(
        capsys, "gspace", comb, "--rings", "0", "0", "--max-width", "4", "--finger-radius",
        "0.6", "--format", "json",
    )  # fmt: skip
    assert code == 0, err
    d = json.loads(out)
    assert_valid(d, "gspace")
    assert d["max_width"] == 4.0 and d["finger_radius"] == 0.6
    assert len(d["unreachable"]) == 2
    curve = shapely.geometry.shape(d["width_limit"])
    assert curve.geom_type == "MultiLineString" and not curve.is_empty


def test_gspace_without_gripper_has_null_keys(capsys, rect):
    code, out, _ = run(capsys, "gspace", rect, "--rings", "0", "0", "--format", "json")
    assert code == 0
    d = json.loads(out)
    assert_valid(d, "gspace")
    assert d["max_width"] is None and d["width_limit"] is None and d["unreachable"] == []


@pytest.mark.parametrize(
    "width, words",
    [("100", "every contact pair is within it"), ("0.5", "no contact pair is within it")],
)
def test_gspace_width_outside_the_object(capsys, width, words):
    # the two parts' exteriors: every pair at least 1 apart, at most 7.2
    spec = "example:two-parts"
    code, out, _ = run(capsys, "gspace", spec, "--rings", "0", "1", "--max-width", width)
    assert code == 0
    assert words in out


# ---------------------------------------------------------------- errors


BAD_OPTIONS = [
    (["--max-width", "0"], "--max-width"),
    (["--max-width", "-1"], "--max-width"),
    (["--max-width", "nan"], "--max-width"),
    (["--max-width", "inf"], "--max-width"),
    (["--max-width", "wide"], "--max-width"),
    (["--max-width", ""], "--max-width"),
    (["--finger-radius", "-0.5"], "--finger-radius"),
    (["--finger-radius", "nan"], "--finger-radius"),
    (["--finger-radius", "1e400"], "--finger-radius"),
    (["--finger-radius", "round"], "--finger-radius"),
    (["--finger-radius", "1e101"], "--finger-radius"),
]
BAD_TOP = [
    (["--top", "0"], "--top"),
    (["--top", "-2"], "--top"),
    (["--top", "1.5"], "--top"),
    (["--top", "three"], "--top"),
    (["--top", str(MAX_TOP + 1)], "--top"),
]


def assert_one_line_error(code: int, out: str, err: str, option: str) -> None:
    assert code == 2, (code, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("icropt: error: "), err
    assert option in lines[0]
    assert "Traceback" not in err


@pytest.mark.parametrize("args, option", BAD_OPTIONS + BAD_TOP)
def test_solve_bad_gripper_option_is_one_line_naming_it(capsys, rect, args, option):
    assert_one_line_error(*run(capsys, "solve", rect, *args), option)


@pytest.mark.parametrize("args, option", BAD_OPTIONS)
def test_gspace_bad_gripper_option_is_one_line_naming_it(capsys, rect, args, option):
    assert_one_line_error(*run(capsys, "gspace", rect, "--rings", "0", "0", *args), option)


# ---------------------------------------------------------------- --separation


def test_solve_top_separation_text_json_geojson(capsys, rect):
    code, out, err = run(capsys, "solve", rect, "--top", "3", "--separation", "0.5", "--no-certify")
    assert code == 0, err
    assert "gripper: sites at least 0.5 apart along the boundary" in out.splitlines()
    sites = icropt.top_icrs(RECT_2x1, 3, 20.0, certify=False, separation=0.5)
    assert values(out) == [pytest.approx(s.value, rel=1e-9) for s in sites]
    plain = icropt.top_icrs(RECT_2x1, 3, 20.0, certify=False)
    assert sites[2].value < plain[2].value  # the separation is what changed the third
    code, out, err = run(
        capsys, "solve", rect, "--top", "3", "--separation", "0.5", "--format", "json"
    )
    assert code == 0, err
    d = json.loads(out)  # validated against solve-top.schema.json by run()
    assert d["separation"] == 0.5
    assert [r["value"] for r in d["results"]] == [pytest.approx(s.value) for s in sites]
    code, out, err = run(
        capsys, "solve", rect, "--top", "2", "--separation", "0.5", "--format", "geojson"
    )
    assert code == 0, err
    assert json.loads(out)["features"][0]["properties"]["separation"] == 0.5


def test_solve_top_without_separation_prints_as_before(capsys, rect):
    code, out, _ = run(capsys, "solve", rect, "--top", "2", "--format", "json", "--no-certify")
    assert code == 0 and "separation" not in json.loads(out)
    code, out, _ = run(capsys, "solve", rect, "--top", "2", "--no-certify")
    assert "apart along the boundary" not in out


def test_solve_top_separation_says_why_fewer_were_found(capsys, rect):
    code, out, err = run(capsys, "solve", rect, "--top", "5", "--separation", "1.2")
    assert code == 0, err
    assert (
        "alternatives: 1 found (asked for 5; no further force-closure grasp keeps at least "
        "1.2 from the regions already chosen)"
    ) in out.splitlines()


def test_sweep_top_separation_rows(capsys, rect):
    code, out, err = run(
        capsys, "sweep", rect, "--half-angle", "20:20:1", "--top", "3", "--separation", "0.5",
        "--format", "jsonl",
    )  # fmt: skip
    assert code == 0, err
    row = json.loads(out)
    assert row["separation"] == 0.5
    sites = icropt.top_icrs(RECT_2x1, 3, 20.0, certify=False, separation=0.5)
    assert row["area_sites"] == [pytest.approx(s.value, rel=1e-9) for s in sites]


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--separation", "0.5"], "--separation applies to --top only"),
        (["--top", "2", "--separation", "-1"], "argument --separation: must be >= 0"),
        (["--top", "2", "--separation", "nan"], "argument --separation: expected a finite"),
        (["--top", "2", "--separation", "x"], "argument --separation: expected a length"),
    ],
)
@pytest.mark.parametrize("command", ["solve", "sweep"])
def test_bad_separation_is_one_line_and_status_2(capsys, rect, argv, message, command):
    extra = ["--half-angle", "20:20:1"] if command == "sweep" else []
    code, out, err = run(capsys, command, rect, *extra, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and message in err and "Traceback" not in err
