"""Tests of the command line (icropt.cli): output, plots and, above all, errors."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pytest
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from support import CERT_RTOL, RECT_2x1

import icropt
from icropt import cli
from icropt.cli import main

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
RECT = str(EXAMPLES / "rectangle.wkt")
LETTER_A = str(EXAMPLES / "letter-a.wkt")

#: DESIGN.md's rectangle W=2, H=1 at 20 degrees, to 7 digits, and the test tolerance.
AREA_20, SQUARE_20, SIDE_20 = 0.5298973, 0.7279405, 0.7279405
VALUE_ATOL = 1e-6

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run(capsys, *argv):
    """``main(argv)`` with its exit status, stdout and stderr."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_usage_error(code: int, out: str, err: str, *words: str) -> str:
    """Exit 2, nothing on stdout, exactly one line ``icropt: error: ...`` naming ``words``."""
    assert code == 2, (code, out, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("icropt: error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])
    return lines[0]


# ---------------------------------------------------------------- solve: output


def test_solve_text_rectangle(capsys):
    code, out, err = run(capsys, "solve", RECT, "--no-certify")
    assert code == 0, err
    assert err == ""
    value = [ln for ln in out.splitlines() if ln.startswith("value: ")]
    assert len(value) == 1
    assert float(value[0].split()[1]) == pytest.approx(AREA_20, abs=VALUE_ATOL)
    assert "criterion: area, half-angle 20 deg" in out
    assert "mode both" in out
    fingers = [ln for ln in out.splitlines() if ln.startswith("finger ")]
    assert len(fingers) == 2
    for ln in fingers:
        assert "ring 0 (exterior of polygon 0)" in ln
        assert "length 0.72794" in ln
    assert out.count("path from ") == 2
    assert "certificate: not computed" in out
    assert "time: " in out


def test_solve_text_certificate(capsys):
    code, out, err = run(capsys, "solve", RECT, "--criterion", "square")
    assert code == 0, err
    (value,) = [ln for ln in out.splitlines() if ln.startswith("value: ")]
    assert float(value.split()[1]) == pytest.approx(SQUARE_20, abs=VALUE_ATOL)
    (cert,) = [ln for ln in out.splitlines() if ln.startswith("certificate: ")]
    assert "lp " in cert and "optimal" in cert and "solver " in cert


@pytest.mark.parametrize(
    "criterion, value",
    [("area", AREA_20), ("square", SQUARE_20)],
)
def test_solve_json_rectangle(capsys, criterion, value):
    code, out, err = run(capsys, "solve", RECT, "--criterion", criterion, "--format", "json")
    assert code == 0, err
    assert err == ""
    d = json.loads(out)
    assert d["criterion"] == criterion
    assert d["half_angle_deg"] == 20.0
    assert d["mode"] == "both"
    assert d["value"] == pytest.approx(value, abs=VALUE_ATOL)
    assert d["input"] == RECT
    assert d["simplified"] is None
    assert len(d["regions"]) == 2
    for reg in d["regions"]:
        assert reg["ring"] == 0
        assert reg["length"] == pytest.approx(SIDE_20, abs=VALUE_ATOL)
        assert len(reg["points"]) >= 2 and all(len(p) == 2 for p in reg["points"])
        assert 0 <= reg["start"] < 6.0
    assert d["rings"] == [{"ring": 0, "polygon": 0, "kind": "exterior", "length": 6.0}]
    cert = d["certificate"]
    assert cert is not None and cert["max_gap"] <= CERT_RTOL
    assert all(isinstance(v, float) for v in cert["values"].values())
    assert "total" in d["timings"] and "n_vertices" in d["stats"]


def test_solve_json_matches_api(capsys):
    code, out, _ = run(capsys, "solve", LETTER_A, "--format", "json", "--no-certify")
    assert code == 0
    d = json.loads(out)
    res = icropt.optimal_icr(Path(LETTER_A).read_text(), 20, certify=False)
    assert d["value"] == pytest.approx(res.value, rel=1e-12)
    assert d["certificate"] is None
    assert [r["kind"] for r in d["rings"]] == ["exterior", "hole"]


def test_solve_mu_and_mode(capsys):
    code, out, err = run(capsys, "solve", RECT, "--mu", "0.36397023426620234", "--format", "json")
    assert code == 0, err
    d = json.loads(out)
    assert d["half_angle_deg"] == pytest.approx(20.0)
    assert d["value"] == pytest.approx(AREA_20, abs=VALUE_ATOL)
    # a convex object has no stretching grasp
    code, out, _ = run(capsys, "solve", RECT, "--mode", "stretch", "--format", "json")
    assert code == 0
    d = json.loads(out)
    assert d["mode"] == "stretch" and d["value"] == 0.0 and d["regions"] is None


@pytest.mark.parametrize("fmt", ["text", "json"])
def test_solve_no_grasp_triangle(capsys, fmt):
    code, out, err = run(capsys, "solve", "example:triangle", "--format", fmt)
    assert code == 0, err
    assert err == ""
    if fmt == "text":
        assert "no force-closure grasp exists (value 0)" in out
    else:
        d = json.loads(out)
        assert d["value"] == 0.0 and d["regions"] is None and d["certificate"] is None
        assert d["input"] == "example:triangle"


def test_solve_stdin(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(RECT_2x1 + "\n"))
    code, out, err = run(capsys, "solve", "-", "--format", "json", "--no-certify")
    assert code == 0, err
    d = json.loads(out)
    assert d["value"] == pytest.approx(AREA_20, abs=VALUE_ATOL)
    assert d["input"] == "-"


def test_solve_stdin_geojson(capsys, monkeypatch):
    gj = {"type": "Polygon", "coordinates": [[[0, 0], [2, 0], [2, 1], [0, 1], [0, 0]]]}
    monkeypatch.setattr(sys, "stdin", io.StringIO(json.dumps(gj)))
    code, out, _ = run(capsys, "solve", "-", "--criterion", "square", "--no-certify")
    assert code == 0
    assert "value: 0.72794" in out


def test_solve_icropt_json_file(capsys):
    code, out, err = run(capsys, "solve", str(EXAMPLES / "letter-o.json"), "--no-certify")
    assert code == 0, err
    assert "(a hole of polygon 0)" in out or "exterior of polygon 0" in out


def test_solve_simplify(capsys):
    code, out, err = run(capsys, "solve", "example:star", "--simplify", "0.05", "--no-certify")
    assert code == 0, err
    assert "simplified with tolerance 0.05: 62 -> " in out
    code, out, _ = run(
        capsys, "solve", "example:star", "--simplify", "0.05", "--format", "json", "--no-certify"
    )
    d = json.loads(out)
    assert d["simplified"] == 0.05
    assert d["stats"]["n_vertices"] < 62
    assert d["value"] > 0


def test_solve_simplify_tiny_is_identity(capsys):
    code, out, _ = run(capsys, "solve", RECT, "--simplify", "1e-9", "--format", "json")
    assert code == 0
    assert json.loads(out)["value"] == pytest.approx(AREA_20, abs=VALUE_ATOL)


def test_solve_simplify_destroying_polygon(capsys, monkeypatch):
    # shapely's topology-preserving simplification keeps rectangles; force a collapse
    monkeypatch.setattr(
        BaseGeometry, "simplify", lambda self, tol, preserve_topology=True: Polygon()
    )
    code, out, err = run(capsys, "solve", RECT, "--simplify", "10")
    assert_usage_error(code, out, err, "--simplify 10", "destroys")


def test_solve_simplify_invalid_result(capsys, monkeypatch):
    bow = Polygon([(0, 0), (3, 3), (3, 0), (0, 1)])  # crosses itself, area > 0
    monkeypatch.setattr(BaseGeometry, "simplify", lambda self, tol, preserve_topology=True: bow)
    code, out, err = run(capsys, "solve", RECT, "--simplify", "0.5")
    assert_usage_error(code, out, err, "--simplify 0.5", "self-intersects")


# ---------------------------------------------------------------- solve: plots


@pytest.mark.parametrize("ext", [".png", ".svg", ".PNG"])
def test_solve_plot(capsys, tmp_path, ext):
    path = tmp_path / f"pic{ext}"
    code, out, err = run(capsys, "solve", RECT, "--plot", str(path), "--no-certify")
    assert code == 0, err
    assert err.strip() == f"picture written to {path}"
    data = path.read_bytes()
    assert len(data) > 1000
    if ext.lower() == ".png":
        assert data.startswith(PNG_MAGIC)
    else:
        assert b"<svg" in data[:2000]


def test_solve_plot_json_keeps_stderr_clean(capsys, tmp_path):
    path = tmp_path / "pic.png"
    code, out, err = run(capsys, "solve", LETTER_A, "--plot", str(path), "--format", "json")
    assert code == 0
    assert err == ""
    json.loads(out)
    assert path.read_bytes().startswith(PNG_MAGIC)


def test_solve_plot_no_grasp(capsys, tmp_path):
    path = tmp_path / "none.svg"
    code, out, err = run(capsys, "solve", "example:triangle", "--plot", str(path))
    assert code == 0, err
    assert path.stat().st_size > 0


# ---------------------------------------------------------------- gspace


def test_gspace(capsys, tmp_path):
    path = tmp_path / "g.png"
    code, out, err = run(capsys, "gspace", LETTER_A, "--rings", "0", "1", "--plot", str(path))
    assert code == 0, err
    g = icropt.graspable_set(Path(LETTER_A).read_text(), 20, rings=(0, 1))
    (line,) = out.splitlines()
    assert line.startswith("G for rings (0, 1): ")
    assert f"{len(g.geoms)} polygons" in line
    assert f"area {g.area:.6g}" in line
    assert "domain 17.1035 x 2.83311" in line
    assert path.read_bytes().startswith(PNG_MAGIC)


def test_gspace_svg_mu_mode(capsys, tmp_path):
    path = tmp_path / "g.svg"
    code, out, err = run(
        capsys,
        "gspace",
        "example:two-parts",
        "--rings",
        "2",
        "1",
        "--mu",
        "0.5",
        "--mode",
        "squeeze",
        "--plot",
        str(path),
    )
    assert code == 0, err
    assert out.startswith("G for rings (2, 1): ")
    assert b"<svg" in path.read_bytes()[:2000]


def test_gspace_empty(capsys, tmp_path):
    path = tmp_path / "g.png"
    code, out, err = run(
        capsys, "gspace", "example:triangle", "--rings", "0", "0", "--plot", str(path)
    )
    assert code == 0, err
    assert "0 polygons, area 0" in out
    assert path.stat().st_size > 0


# ---------------------------------------------------------------- errors


@pytest.fixture
def files(tmp_path):
    empty = tmp_path / "empty.wkt"
    empty.write_text("")
    blank = tmp_path / "blank.wkt"
    blank.write_text("  \n\n")
    garbage = tmp_path / "garbage.txt"
    garbage.write_text("hello world\n")
    badjson = tmp_path / "bad.json"
    badjson.write_text('{"exterior": [[0, 0], [1, 0]')
    bow = tmp_path / "bow.wkt"
    bow.write_text("POLYGON ((0 0, 1 1, 1 0, 0 1, 0 0))")
    line = tmp_path / "line.wkt"
    line.write_text("LINESTRING (0 0, 1 1)")
    binary = tmp_path / "bin.wkt"
    binary.write_bytes(b"\xff\xfe\x00\x01")
    hole_out = tmp_path / "hole.wkt"
    hole_out.write_text("POLYGON ((0 0, 1 0, 1 1, 0 1, 0 0), (2 2, 3 2, 3 3, 2 2))")
    return {
        "empty": str(empty),
        "blank": str(blank),
        "garbage": str(garbage),
        "badjson": str(badjson),
        "bow": str(bow),
        "line": str(line),
        "binary": str(binary),
        "hole": str(hole_out),
        "dir": str(tmp_path),
        "missing": str(tmp_path / "missing.wkt"),
        "tmp": tmp_path,
    }


ERROR_CASES = [
    # (argv, words the message must contain); "{name}" is replaced from the files fixture
    ([], ["no command"]),
    (["frobnicate"], ["invalid choice", "frobnicate"]),
    (["solve"], ["required", "INPUT"]),
    (["solve", RECT, "--half-angle", "20", "--mu", "0.3"], ["--half-angle", "--mu"]),
    (["solve", RECT, "--mu", "0.3", "--half-angle", "20"], ["--half-angle", "--mu"]),
    (["solve", RECT, "--half-angle", "90"], ["--half-angle", "[0, 90)"]),
    (["solve", RECT, "--half-angle", "-5"], ["--half-angle", "[0, 90)"]),
    (["solve", RECT, "--half-angle", "nan"], ["--half-angle", "finite"]),
    (["solve", RECT, "--half-angle", "inf"], ["--half-angle", "finite"]),
    (["solve", RECT, "--half-angle", "abc"], ["--half-angle", "'abc'"]),
    (["solve", RECT, "--half-angle"], ["--half-angle"]),
    (["solve", RECT, "--mu", "-0.1"], ["--mu", ">= 0"]),
    (["solve", RECT, "--mu", "nan"], ["--mu", "finite"]),
    (["solve", RECT, "--mu", "inf"], ["--mu", "finite"]),
    (["solve", RECT, "--mu", "lots"], ["--mu", "'lots'"]),
    (["solve", RECT, "--criterion", "volume"], ["--criterion", "volume"]),
    (["solve", RECT, "--mode", "pinch"], ["--mode", "pinch"]),
    (["solve", RECT, "--format", "xml"], ["--format", "xml"]),
    (["solve", RECT, "--frobnicate"], ["unrecognized", "--frobnicate"]),
    (["solve", RECT, "extra.wkt"], ["unrecognized", "extra.wkt"]),
    (["solve", "{missing}"], ["missing.wkt", "no such file"]),
    (["solve", "{dir}"], ["directory"]),
    (["solve", "{empty}"], ["empty.wkt", "empty"]),
    (["solve", "{blank}"], ["blank.wkt", "empty"]),
    (["solve", "{garbage}"], ["garbage.txt", "WKT"]),
    (["solve", "{badjson}"], ["bad.json", "JSON"]),
    (["solve", "{binary}"], ["bin.wkt", "UTF-8"]),
    (["solve", "{bow}"], ["bow.wkt", "ring 0", "self-intersects"]),
    (["solve", "{line}"], ["line.wkt", "LineString"]),
    (["solve", "{hole}"], ["hole.wkt", "ring 1", "outside"]),
    (["solve", "example:nonesuch"], ["nonesuch", "rectangle"]),
    (["solve", RECT, "--simplify", "0"], ["--simplify", "> 0"]),
    (["solve", RECT, "--simplify", "-1"], ["--simplify", "> 0"]),
    (["solve", RECT, "--simplify", "x"], ["--simplify", "'x'"]),
    (["solve", RECT, "--plot", "{tmp}/pic.pdf"], ["--plot", "'.pdf'"]),
    (["solve", RECT, "--plot", "{tmp}/pic"], ["--plot", "extension"]),
    (["solve", RECT, "--plot", "{tmp}/no/such/dir/pic.png"], ["cannot write", "does not exist"]),
    (["solve", RECT, "--plot", "{tmp}"], ["--plot", "extension"]),
    (["gspace", RECT, "--plot", "{tmp}/g.png"], ["required", "--rings"]),
    (["gspace", RECT, "--rings", "0", "--plot", "{tmp}/g.png"], ["--rings", "2"]),
    (["gspace", RECT, "--rings", "0", "one", "--plot", "{tmp}/g.png"], ["--rings", "'one'"]),
    (["gspace", RECT, "--rings", "0", "-1", "--plot", "{tmp}/g.png"], ["--rings"]),
    (["gspace", RECT, "--rings", "0", "3", "--plot", "{tmp}/g.png"], ["rings", "0..0"]),
    (["gspace", RECT, "--rings", "0", "0"], ["required", "--plot"]),
    (["gspace", RECT, "--rings", "0", "0", "--plot", "{tmp}/g.jpg"], ["'.jpg'"]),
    (
        [
            "gspace",
            RECT,
            "--rings",
            "0",
            "0",
            "--mu",
            "1",
            "--half-angle",
            "3",
            "--plot",
            "{tmp}/g.png",
        ],
        ["--half-angle", "--mu"],
    ),
    (["sweep", RECT], ["required", "--half-angle"]),
    (["sweep", RECT, "--half-angle", "20"], ["START:STOP:STEP"]),
    (["sweep", RECT, "--half-angle", "5:45"], ["START:STOP:STEP"]),
    (["sweep", RECT, "--half-angle", "5:45:0"], ["STEP", "> 0"]),
    (["sweep", RECT, "--half-angle=5:45:-5"], ["STEP", "> 0"]),
    (["sweep", RECT, "--half-angle", "5:x:5"], ["numbers"]),
    (["sweep", RECT, "--half-angle", "5:nan:5"], ["finite"]),
    (["sweep", RECT, "--half-angle", "45:5:5"], ["STOP", "START"]),
    (["sweep", RECT, "--half-angle", "80:100:10"], ["[0, 90)", "90"]),
    (["sweep", RECT, "--half-angle=-5:10:5"], ["[0, 90)", "-5"]),
    (["sweep", RECT, "--half-angle", "0:80:0.0001"], ["STEP"]),
    (["sweep", RECT, "--half-angle", "5:45:5", "--format", "xls"], ["--format", "xls"]),
    (["sweep", RECT, "--half-angle", "5:45:5", "--plot", "{tmp}/s.gif"], ["'.gif'"]),
    (["sweep", "{bow}", "--half-angle", "5:45:5"], ["self-intersects"]),
]


@pytest.mark.parametrize("argv, words", ERROR_CASES, ids=lambda v: " ".join(v) or "none")
def test_usage_and_input_errors(capsys, files, argv, words):
    argv = [a.format(**files) for a in argv]
    code, out, err = run(capsys, *argv)
    assert_usage_error(code, out, err, *words)


def test_stdin_errors(capsys, monkeypatch):
    for text, words in [
        ("", ["standard input", "empty"]),
        ("POINT (1 2)", ["standard input", "Point"]),
        ('{"a": 1}', ["standard input", "'exterior'"]),
        ("POLYGON ((0 0, 1 0, 1", ["standard input", "WKT"]),
    ]:
        monkeypatch.setattr(sys, "stdin", io.StringIO(text))
        code, out, err = run(capsys, "solve", "-")
        assert_usage_error(code, out, err, *words)


def test_unwritable_plot_reported(capsys, tmp_path, monkeypatch):
    # the directory exists but writing fails (e.g. disk full): still one line, exit 2
    from matplotlib.figure import Figure

    def boom(self, *args, **kwargs):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(Figure, "savefig", boom)
    code, out, err = run(capsys, "solve", RECT, "--plot", str(tmp_path / "p.png"))
    assert_usage_error(code, out, err, "cannot write picture", "p.png", "Permission denied")


def test_solver_error_is_reported(capsys, monkeypatch):
    from icropt import api
    from icropt.errors import SolverError

    def fail(*args, **kwargs):
        raise SolverError("Clarabel failed\non the LP; try --no-certify")

    monkeypatch.setattr(api, "optimal_icr", fail)
    code, out, err = run(capsys, "solve", RECT)
    # solver trouble is not the input's fault: its own exit status, never 2
    assert code == cli.EXIT_SOLVER == 3, (code, err)
    assert out == ""
    assert err.splitlines() == ["icropt: solver error: Clarabel failed on the LP; try --no-certify"]


def test_internal_error(capsys, monkeypatch):
    from icropt import api

    def bug(*args, **kwargs):
        raise ZeroDivisionError("oops\nsecond line")

    monkeypatch.setattr(api, "optimal_icr", bug)
    code, out, err = run(capsys, "solve", RECT)
    assert code == 1
    assert out == ""
    assert err.splitlines() == ["icropt: internal error: ZeroDivisionError: oops second line"]


def test_keyboard_interrupt(capsys, monkeypatch):
    from icropt import api

    def interrupt(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(api, "optimal_icr", interrupt)
    code, _, err = run(capsys, "sweep", RECT, "--half-angle", "5:45:5")
    assert code == 130
    assert "Traceback" not in err


def test_version_and_help(capsys):
    code, out, err = run(capsys, "--version")
    assert code == 0
    assert out.strip() == f"icropt {icropt.__version__}"
    code, out, _ = run(capsys, "--help")
    assert code == 0
    assert "solve" in out and "gspace" in out and "sweep" in out
    code, out, _ = run(capsys, "solve", "--help")
    assert code == 0
    assert "--half-angle" in out and "--simplify" in out and "--no-certify" in out


def test_main_returns_int_and_reads_sys_argv(capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", ["icropt", "solve", "example:rectangle", "--no-certify"])
    code = main()
    assert code == 0 and isinstance(code, int)
    assert "value: 0.5298973" in capsys.readouterr().out


def test_parser_is_reusable():
    p = cli.build_parser()
    args = p.parse_args(["solve", "x.wkt", "--criterion", "square"])
    assert args.criterion == "square" and args.half_angle is None and args.mu is None
    with pytest.raises(cli.UsageError):
        p.parse_args(["solve", "x.wkt", "--criterion", "nope"])


# ---------------------------------------------------------------- real processes


def _python_m(*argv, stdin=None):
    env = dict(os.environ, MPLBACKEND="Agg")
    return subprocess.run(
        [sys.executable, "-m", "icropt", *argv],
        input=stdin,
        capture_output=True,
        text=True,
        cwd=ROOT,
        env=env,
        timeout=120,
    )


def test_subprocess_solve_and_error(tmp_path):
    ok = _python_m("solve", "examples/rectangle.wkt", "--format", "json", "--no-certify")
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["value"] == pytest.approx(AREA_20, abs=VALUE_ATOL)
    assert ok.stderr == ""
    bad = tmp_path / "bow.wkt"
    bad.write_text("POLYGON ((0 0, 1 1, 1 0, 0 1, 0 0))")
    err = _python_m("solve", str(bad), "--half-angle", "95", "--criterion", "volume")
    assert err.returncode == 2
    assert err.stdout == ""
    lines = err.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("icropt: error: ")
    assert "Traceback" not in err.stderr
    err = _python_m("solve", str(bad))
    assert err.returncode == 2
    (line,) = err.stderr.splitlines()
    assert line.startswith(f"icropt: error: '{bad}': ring 0 self-intersects near (")
