"""Tests of ``icropt sweep``: values, formats, streaming, Ctrl-C, progress and plots."""

from __future__ import annotations

import csv
import io
import json
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pytest
from support import RECT_AREA_20, RECT_SQUARE_20
from support import RECT_FILE as RECT
from support_cli import VALUE_ATOL, run_cli, run_in_terminal
from support_schema import assert_valid

import icropt
from icropt import api
from icropt.cli import main
from icropt.results import SCHEMA_VERSION

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
RECT_WKT = Path(RECT).read_text()
COMB = str(EXAMPLES / "comb.wkt")


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


run = run_cli


def test_sweep_text(capsys):
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "10:30:10")
    assert code == 0, err
    rows = [ln.split() for ln in out.splitlines()[2:]]
    assert [float(r[0]) for r in rows] == [10.0, 20.0, 30.0]
    assert float(rows[1][2]) == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)
    assert float(rows[1][3]) == pytest.approx(RECT_SQUARE_20, abs=VALUE_ATOL)
    # at 30 degrees the short edges saturate (2 tan 30 > 1): both values are 1
    assert float(rows[2][2]) == pytest.approx(1.0, abs=VALUE_ATOL)
    assert float(rows[2][3]) == pytest.approx(1.0, abs=VALUE_ATOL)


def test_sweep_csv(capsys):
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "5:45:5", "--format", "csv")
    assert code == 0, err
    rows = list(csv.reader(io.StringIO(out)))
    assert rows[0] == ["half_angle_deg", "mu", "area", "square"]
    body = [[float(x) for x in r] for r in rows[1:]]
    assert [r[0] for r in body] == [5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0]
    assert body[3][1] == pytest.approx(0.36397023426620234)
    assert body[3][2] == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)
    assert body[3][3] == pytest.approx(RECT_SQUARE_20, abs=VALUE_ATOL)
    areas = [r[2] for r in body]
    assert areas == sorted(areas)  # more friction never hurts


def test_sweep_json_certified(capsys):
    code, out, err = run(
        capsys, "sweep", RECT, "--half-angle", "20:20:1", "--format", "json", "--certify"
    )
    assert code == 0, err
    doc = json.loads(out)
    assert_valid(doc, "sweep")
    (row,) = doc
    assert set(row) == {
        "schema_version",
        "icropt_version",
        "half_angle_deg",
        "mu",
        "area",
        "square",
    }
    assert row["schema_version"] == SCHEMA_VERSION and row["icropt_version"] == icropt.__version__
    assert row["half_angle_deg"] == 20.0
    assert row["area"] == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)


def test_sweep_fractional_step(capsys):
    code, out, _ = run(capsys, "sweep", RECT, "--half-angle", "0:0.3:0.1", "--format", "json")
    assert code == 0
    assert [r["half_angle_deg"] for r in json.loads(out)] == [0.0, 0.1, 0.2, 0.3]


@pytest.mark.parametrize("ext", [".png", ".svg"])
def test_sweep_plot(capsys, tmp_path, ext):
    path = tmp_path / f"sweep{ext}"
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "5:45:10", "--plot", str(path))
    assert code == 0, err
    assert err.strip() == f"picture written to {path}"
    data = path.read_bytes()
    assert data.startswith(PNG_MAGIC) if ext == ".png" else b"<svg" in data[:2000]


# ---------------------------------------------------------------- streaming and Ctrl-C


@pytest.mark.parametrize("fmt, head", [("text", 2), ("csv", 1), ("jsonl", 0)])
def test_rows_are_printed_as_they_are_computed(capsys, monkeypatch, fmt, head):
    real = api.solve_criteria
    seen = []  # (call number, rows printed before it)
    printed = []

    def spy(*args, **kwargs):
        printed.append(capsys.readouterr().out)
        seen.append("".join(printed).count("\n"))
        return real(*args, **kwargs)

    monkeypatch.setattr(api, "solve_criteria", spy)
    code = main(["sweep", RECT, "--half-angle", "10:40:10", "--format", fmt])
    assert code == 0
    out = "".join(printed) + capsys.readouterr().out
    # one call (both criteria) per angle; angle k starts after k rows were printed
    assert seen == [head + k for k in range(4)]
    lines = out.splitlines()[head:]
    assert len(lines) == 4
    if fmt == "jsonl":
        rows = [json.loads(line) for line in lines]
        assert [r["half_angle_deg"] for r in rows] == [10.0, 20.0, 30.0, 40.0]
        assert rows[1]["area"] == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)


def interrupt_after(monkeypatch, angles: int) -> None:
    """Ctrl-C during the solves of half-angle number ``angles + 1``."""
    real = api.solve_criteria
    count = [0]

    def solve(*args, **kwargs):
        count[0] += 1
        if count[0] > angles:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(api, "solve_criteria", solve)


@pytest.mark.parametrize("fmt", ["text", "csv", "json", "jsonl"])
def test_ctrl_c_prints_the_rows_done_and_exits_130(capsys, monkeypatch, fmt):
    interrupt_after(monkeypatch, 2)  # during the third angle
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "5:45:5", "--format", fmt)
    assert code == 130
    assert "interrupted: 2 of 9 half-angles done" in err and "Traceback" not in err
    if fmt == "json":
        rows = json.loads(out)  # still one valid document
    elif fmt == "jsonl":
        rows = [json.loads(line) for line in out.splitlines()]
    elif fmt == "csv":
        rows = list(csv.DictReader(io.StringIO(out)))
    else:
        rows = out.splitlines()[2:]
    assert len(rows) == 2
    if fmt != "text":
        assert [float(r["half_angle_deg"]) for r in rows] == [5.0, 10.0]


def test_ctrl_c_skips_the_plot(capsys, monkeypatch, tmp_path):
    interrupt_after(monkeypatch, 1)
    pic = tmp_path / "s.png"
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "5:45:5", "--plot", pic)
    assert code == 130 and not pic.exists()
    assert len(out.splitlines()) == 3


# ---------------------------------------------------------------- fixed bugs


@pytest.mark.parametrize("stem", ["part $x^2$ \\alpha $", "x$\\foo{$y"])
def test_dollar_signs_in_the_file_name_are_not_math_text(capsys, tmp_path, stem):
    # the second name is what math text cannot parse (an unknown command in $..$)
    name = tmp_path / f"{stem}.wkt"
    shutil.copy(RECT, name)
    pic = tmp_path / "s.png"
    code, out, err = run(capsys, "sweep", name, "--half-angle", "10:20:10", "--plot", pic)
    assert code == 0, err
    assert pic.read_bytes().startswith(PNG_MAGIC)


def test_sweep_plot_as_pdf(capsys, tmp_path):
    pic = tmp_path / "s.pdf"
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "10:20:10", "--plot", pic)
    assert code == 0, err
    assert pic.read_bytes().startswith(b"%PDF")


@pytest.mark.parametrize(
    "spec, words",
    [
        ("-5:45:5", ["every half-angle must lie in [0, 90)", "-5"]),
        ("-0.5:1:0.5", ["[0, 90)", "-0.5"]),
        ("0:1e308:1e-308", ["at most 10000", "larger STEP"]),
        ("0:1e308:1", ["at most 10000"]),
        ("-1e308:1e308:1e-300", ["at most 10000"]),
    ],
)
def test_negative_and_huge_ranges_give_the_real_message(capsys, spec, words):
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", spec)
    assert code == 2 and out == ""
    assert err.startswith("icropt: error: ") and err.count("\n") == 1, err
    for w in words:
        assert w in err


# ---------------------------------------------------------------- progress bar


def test_progress_bar_on_a_terminal_only():
    argv = ["sweep", RECT, "--half-angle", "5:45:5", "--format", "csv"]
    code, out, err = run_in_terminal(argv)
    assert code == 0, err
    assert "sweep:" in err and "/9 [" in err and "angle" in err
    assert len(out.splitlines()) == 10  # the bar never goes to standard output
    code, out, err = run_in_terminal([*argv, "--quiet"])
    assert code == 0 and err == ""
    proc = subprocess.run(
        [sys.executable, "-m", "icropt", *argv], capture_output=True, text=True, timeout=120
    )
    assert proc.returncode == 0 and proc.stderr == ""  # not a terminal: no bar


# ---------------------------------------------------------------- gripper options


def test_gripper_options_reach_every_row(capsys):
    # across the 1-wide side only (opening 1.5 < 2): area tan^2, square tan
    code, out, err = run(
        capsys, "sweep", RECT, "--half-angle", "10:20:10", "--max-width", "1.5", "--format", "csv"
    )
    assert code == 0, err
    rows = list(csv.DictReader(io.StringIO(out)))
    assert [float(r["max_width"]) for r in rows] == [1.5, 1.5]
    code, out, err = run(
        capsys, "sweep", RECT, "--half-angle", "10:20:10", "--max-width", "1.5",
        "--finger-radius", "0.1", "--format", "jsonl",
    )  # fmt: skip
    for line in out.splitlines():
        assert_valid(json.loads(line), "sweep-row")
    for r in rows:
        geom = Path(RECT).read_text(encoding="utf-8")
        want = api.optimal_icr(geom, float(r["half_angle_deg"]), max_width=1.5, certify=False)
        assert float(r["area"]) == pytest.approx(want.value, rel=1e-12)
        assert float(r["area"]) == pytest.approx(float(r["mu"]) ** 2, rel=1e-7)
        assert float(r["square"]) == pytest.approx(float(r["mu"]), rel=1e-7)


def test_gripper_line_in_the_text_header(capsys):
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "20:20:1", "--finger-radius", "0.1")
    assert code == 0, err
    assert "gripper: finger radius 0.1" in out.splitlines()[1]
    # a convex outline: a fingertip reaches all of it, the value is the plain one
    assert float(out.splitlines()[-1].split()[2]) == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--max-width", "0"], ["--max-width", "> 0"]),
        (["--max-width", "nan"], ["--max-width"]),
        (["--finger-radius", "-1"], ["--finger-radius", ">= 0"]),
        (["--top", "0"], ["--top", "1..100"]),
        (["--top", "two"], ["--top", "whole number"]),
    ],
)
def test_bad_gripper_options_are_one_line_errors(capsys, argv, words):
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "10:20:10", *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("icropt: error:")
    for w in words:
        assert w in err


# ---------------------------------------------------------------- --top K

LETTER_A = str(EXAMPLES / "letter-a.wkt")


def test_top_sites_in_every_format_equal_top_icrs(capsys):
    geom = Path(LETTER_A).read_text(encoding="utf-8")
    code, out, err = run(capsys, "sweep", LETTER_A, "--half-angle", "10:30:10", "--top", "3",
                         "--format", "jsonl")  # fmt: skip
    assert code == 0, err
    rows = [json.loads(line) for line in out.splitlines()]
    assert [r["half_angle_deg"] for r in rows] == [10.0, 20.0, 30.0]
    for r in rows:
        assert r["top"] == 3
        for c in ("area", "square"):
            want = [x.value for x in icropt.top_icrs(geom, 3, r["half_angle_deg"], criterion=c,
                                                      certify=False)]  # fmt: skip
            assert r[f"{c}_sites"] == pytest.approx(want, rel=1e-12)
            assert r[c] == r[f"{c}_sites"][0]
            sites = r[f"{c}_sites"]
            assert all(b <= a * (1 + 1e-9) for a, b in zip(sites, sites[1:], strict=False))
    code, out, err = run(capsys, "sweep", LETTER_A, "--half-angle", "10:30:10", "--top", "3",
                         "--format", "csv")  # fmt: skip
    table = list(csv.DictReader(io.StringIO(out)))
    assert list(table[0])[-4:] == ["area_2", "area_3", "square_2", "square_3"]
    for t, r in zip(table, rows, strict=True):
        for c in ("area", "square"):
            for k in (2, 3):
                got = t[f"{c}_{k}"]
                want = r[f"{c}_sites"][k - 1] if k <= len(r[f"{c}_sites"]) else None
                assert (got == "" and want is None) or float(got) == want
    code, out, err = run(capsys, "sweep", LETTER_A, "--half-angle", "10:30:10", "--top", "3")
    lines = out.splitlines()
    assert "top 3 sites" in lines[1]
    assert lines[2].split()[-8:] == ["area", "#2", "area", "#3", "square", "#2", "square", "#3"]
    assert len(lines[-1].split()) == 4 + 4


def test_top_one_is_the_plain_sweep(capsys):
    plain = run(capsys, "sweep", RECT, "--half-angle", "10:30:10", "--format", "jsonl")[1]
    top = run(capsys, "sweep", RECT, "--half-angle", "10:30:10", "--top", "1", "--format", "jsonl")
    for a, b in zip(plain.splitlines(), top[1].splitlines(), strict=True):
        a, b = json.loads(a), json.loads(b)
        assert b["area"] == a["area"] and b["square"] == a["square"]
        assert b["area_sites"] == [a["area"]] and b["square_sites"] == [a["square"]]


def test_top_at_a_tiny_friction_is_the_plain_sweep(capsys):
    # the optimum is shorter than top_icrs's sliver limit: still reported, not 0
    argv = ("sweep", RECT, "--half-angle", "1e-8:1e-8:1", "--format", "jsonl")
    plain = json.loads(run(capsys, *argv)[1])
    top = json.loads(run(capsys, *argv, "--top", "2")[1])
    assert plain["area"] > 0 and top["area"] == plain["area"]
    assert top["square"] == plain["square"] and top["area_sites"][0] == plain["area"]


def test_top_sites_are_plotted(capsys, tmp_path):
    path = tmp_path / "sites.png"
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "10:30:10", "--top", "2",
                         "--plot", path)  # fmt: skip
    assert code == 0, err
    assert path.read_bytes().startswith(PNG_MAGIC)


# ---------------------------------------------------------------- half-angles next to 90


@pytest.mark.parametrize(
    "spec, shown",
    [("89.99999999999:89.99999999999:1", "gives 89.99999999999, which is 90"),
     ("80:89.99999999999:5", "its STOP 89.99999999999 is 90")],
)  # fmt: skip
def test_a_range_that_rounds_to_90_says_so_and_names_the_largest(capsys, spec, shown):
    """Sweep values are kept to 12 digits: 89.99999999999 becomes 90. That used to be
    refused as "gives 90" without saying why."""
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", spec)
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert shown in err and "12 significant digits" in err
    assert "the largest half-angle a range accepts is 89.9999999999" in err
    code, out, err = run(capsys, "sweep", RECT, "--half-angle", "89.9999999999:90:1")
    assert code == 0, err
    assert out.splitlines()[2].split()[0] == "89.9999999999"  # not shown as 90


def test_solve_shows_a_half_angle_next_to_90_as_given(capsys):
    code, out, err = run(capsys, "solve", RECT, "--half-angle", "89.99999999999", "--no-certify")
    assert code == 0, err
    assert "half-angle 89.99999999999 deg" in out


# ---------------------------------------------------------------- what a sweep reuses


def count_calls(monkeypatch, module, name: str) -> list:
    calls = []
    real = getattr(module, name)

    def spy(*args, **kwargs):
        calls.append(1)
        return real(*args, **kwargs)

    monkeypatch.setattr(module, name, spy)
    return calls


def test_a_sweep_builds_g_once_per_friction_and_the_reach_once(capsys, monkeypatch):
    """Both criteria share the pieces of G at each friction, and the fingertip's
    reach is computed once for the whole sweep (it was 2 and 2 per friction)."""
    from icropt import pipeline, reach

    cells = count_calls(monkeypatch, pipeline, "graspable_cells")
    reached = count_calls(monkeypatch, reach, "reachable_intervals")
    code, out, err = run(
        capsys, "sweep", COMB, "--half-angle", "10:30:10", "--finger-radius", "0.6",
        "--format", "csv",
    )  # fmt: skip
    assert code == 0, err
    assert len(cells) == 3 and len(reached) == 1
    rows = list(csv.DictReader(io.StringIO(out)))
    for r in rows:  # the values optimal_icr gives
        for c in ("area", "square"):
            want = icropt.optimal_icr(
                Path(COMB).read_text(), float(r["half_angle_deg"]), criterion=c,
                finger_radius=0.6, certify=False,
            ).value  # fmt: skip
            assert float(r[c]) == want


def test_sweep_with_top_shares_the_first_site_and_equals_top_icrs(capsys, monkeypatch):
    from icropt import pipeline

    cells = count_calls(monkeypatch, pipeline, "graspable_cells")
    code, out, err = run(
        capsys, "sweep", RECT, "--half-angle", "20:20:1", "--top", "3", "--format", "json"
    )
    assert code == 0, err
    (row,) = json.loads(out)
    # one G for both criteria's first site, then one per further site and criterion
    assert len(cells) == 1 + 2 * 2
    for c in ("area", "square"):
        want = [s.value for s in icropt.top_icrs(RECT_WKT, 3, 20.0, criterion=c, certify=False)]
        assert row[f"{c}_sites"] == want
