"""Tests of ``icropt solve --fingers 3`` and ``icropt batch --fingers 3``: text, JSON and
GeoJSON checked for content, every returned triple force closure by two independent
tests (the plane test and a linear program), the picture's artists, options refused in
one line, batch rows and their resume, and the docs' transcripts against the CLI."""

from __future__ import annotations

import contextlib
import io
import json
import re
import shlex
import types
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from support import RECT_FILE as RECT
from support_cli import run_cli, validate_output
from support_schema import assert_valid, errors
from support_three_finger import lp_force_closure, plane_force_closure, triples

import icropt
from icropt.cli import main
from icropt.three_finger import STATUSES, ThreeFingerICR, check_certificate

ROOT = Path(__file__).resolve().parents[1]
#: The search's options in these tests: a gap the 2 x 1 rectangle reaches in about half
#: a second at 20 degrees, and a time limit that only guards a loaded machine.
SEARCH = ["--gap-tol", "0.1", "--time-limit", "5"]
#: Keys ``solve --format json`` adds to ``ThreeFingerICR.to_dict()``.
CLI_KEYS = ("input", "simplified", "source")
#: The value printed with ten digits against the JSON's.
PRINTED_RTOL = 1e-9
#: Contact triples per result also checked by the linear program (a seeded sample).
LP_TRIPLES = 400
SNIPPETS = ROOT / "docs" / "snippets"

run = run_cli


def solve(*args: str) -> tuple[int, str, str]:
    """``icropt solve ARGS`` in this process (JSON output validated): status, stdout, stderr."""
    argv = ["solve", *args]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    if code == 0:
        validate_output(argv, out.getvalue())
    return code, out.getvalue(), err.getvalue()


@pytest.fixture(scope="module")
def outputs():
    """The rectangle with three fingers in every format (each solved once)."""
    runs = {}
    for fmt in ("text", "json", "geojson"):
        code, out, err = solve(RECT, "--fingers", "3", *SEARCH, "--format", fmt)
        assert code == 0, err
        runs[fmt] = (out, err)
    return runs


def assert_usage_error(code: int, out: str, err: str, *words: str) -> None:
    """Exit 2, nothing on stdout, one line ``icropt: error: ...`` naming ``words``."""
    assert code == 2, (code, out, err)
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("icropt: error: "), err
    assert "Traceback" not in err
    for w in words:
        assert w in lines[0], (w, lines[0])


def assert_force_closure(res: ThreeFingerICR) -> None:
    """Every sampled contact triple of the regions is force closure, by two independent
    tests: the plane test on all of them, scipy's linear program on a seeded sample."""
    pts, nrm = triples(res, n=5)
    alpha = np.deg2rad(res.half_angle_deg)
    fc = plane_force_closure(pts, nrm, alpha)
    assert fc.all(), f"{np.count_nonzero(~fc)} of {len(fc)} triples not force closure"
    rng = np.random.default_rng(23)
    pick = rng.choice(len(pts), size=min(LP_TRIPLES, len(pts)), replace=False)
    bad = [k for k in pick if not lp_force_closure(pts[k], nrm[k], alpha)]
    assert not bad, f"the LP finds {len(bad)} of {len(pick)} triples not force closure"


# ---------------------------------------------------------------- solve: text


def field(out: str, name: str) -> str:
    (line,) = [ln for ln in out.splitlines() if ln.startswith(f"{name}: ")]
    return line[len(name) + 2 :]


def test_text_gives_the_bounds_the_status_and_three_regions(outputs):
    out, err = outputs["text"]
    assert err == ""
    assert field(out, "input").startswith(f"{RECT} (4 vertices, 1 ring)")
    assert "criterion: cube, half-angle 20 deg (mu 0.36397), 3 fingers" in out
    assert "search: gap tolerance 0.1, time limit 5 s, min separation 0" in out
    lower = float(field(out, "value").split()[0])
    upper = float(field(out, "upper bound").split()[0])
    gap = float(re.search(r"gap (\S+)", field(out, "upper bound"))[1])
    assert 0 < lower <= upper and gap == pytest.approx(upper - lower, rel=1e-3)
    assert field(out, "status") in STATUSES
    fingers = [ln for ln in out.splitlines() if ln.startswith("finger ")]
    assert [ln.split(":")[0] for ln in fingers] == ["finger 1", "finger 2", "finger 3"]
    lengths = [float(ln.rsplit("length ", 1)[1]) for ln in fingers]
    assert min(lengths) == pytest.approx(lower, rel=1e-6)
    assert out.count("  path from ") == 3
    assert "every contact triple of the three regions is force closure" in out
    assert re.search(r"^time: [0-9.]+ s \(geometry [0-9.]+, .*search [0-9.]+", out, re.M)


def test_text_and_json_agree(outputs):
    text, _ = outputs["text"]
    doc = json.loads(outputs["json"][0])
    if field(text, "status") == doc["status"] == "gap_tol reached":  # the same search
        assert float(field(text, "value").split()[0]) == pytest.approx(
            doc["lower"], rel=PRINTED_RTOL
        )
        assert float(field(text, "upper bound").split()[0]) == pytest.approx(
            doc["upper"], rel=PRINTED_RTOL
        )


def test_text_with_fingertips_and_separation():
    code, out, err = solve(
        RECT, "--fingers", "3", "--finger-radius", "0.05", "--min-separation", "0.2",
        "--time-limit", "0.5",
    )  # fmt: skip
    assert code == 0, err
    assert "gripper: fingertip radius 0.05" in out
    assert "unreachable: " in out
    assert "min separation 0.2" in out
    assert len([ln for ln in out.splitlines() if ln.startswith("finger ")]) == 3


def test_text_without_a_grasp():
    code, out, err = solve(RECT, "--fingers", "3", "--half-angle", "0")
    assert code == 0, err
    assert field(out, "value") == "0"
    assert field(out, "status") == "no force-closure grasp"
    assert "no three-finger force-closure regions exist (value 0)" in out
    assert "finger 1" not in out


# ---------------------------------------------------------------- solve: JSON, GeoJSON


def test_json_is_the_result_with_the_inputs_keys(outputs):
    out, err = outputs["json"]
    assert err == ""
    doc = json.loads(out)  # valid solve-three-finger (validate_output)
    assert doc["input"] == RECT and doc["simplified"] is None
    assert doc["source"]["format"] == "text"
    assert doc["fingers"] == 3 and doc["criterion"] == "cube"
    assert 0 < doc["lower"] <= doc["upper"] and doc["status"] in STATUSES
    assert doc["gap_tol"] == 0.1 and doc["time_limit"] == 5.0
    core = {k: v for k, v in doc.items() if k not in CLI_KEYS}
    assert_valid(core, "three-finger")  # the library's own document
    res = ThreeFingerICR.from_dict(core)
    assert len(res.regions) == 3 and res.lower == doc["lower"]
    assert check_certificate(res)
    assert_force_closure(res)


def test_the_independent_checks_refuse_triples_on_one_edge(outputs):
    """The checks above can fail: all three fingers in the first region (its forces lie
    in a cone narrower than a half-plane, whatever edges of the rectangle it holds)."""
    doc = json.loads(outputs["json"][0])
    res = ThreeFingerICR.from_dict({k: v for k, v in doc.items() if k not in CLI_KEYS})
    assert len(res.regions[0].edges) <= 2
    one_edge = types.SimpleNamespace(
        regions=[res.regions[0]] * 3, geometry=res.geometry, half_angle_deg=res.half_angle_deg
    )
    pts, nrm = triples(one_edge, n=2)
    alpha = np.deg2rad(res.half_angle_deg)
    assert not plane_force_closure(pts, nrm, alpha).any()
    assert not any(lp_force_closure(p, n, alpha) for p, n in zip(pts[:20], nrm[:20], strict=True))
    with pytest.raises(AssertionError, match="not force closure"):
        assert_force_closure(one_edge)


def test_three_finger_schema_still_refuses_unknown_keys(outputs):
    doc = json.loads(outputs["json"][0])
    (problem,) = errors(doc, "three-finger")  # input, simplified, source are the CLI's
    assert "'input', 'simplified', 'source' were unexpected" in problem


def test_geojson_holds_the_object_and_three_regions(outputs):
    out, err = outputs["geojson"]
    assert err == ""
    fc = json.loads(out)
    roles = [f["properties"]["role"] for f in fc["features"]]
    assert roles == ["object", "finger 1", "finger 2", "finger 3"]
    props = fc["features"][0]["properties"]
    assert props["input"] == RECT and props["simplified"] is None
    assert 0 < props["lower"] <= props["upper"] and props["status"] in STATUSES
    for f in fc["features"][1:]:
        assert f["geometry"]["type"] == "LineString"
        assert set(f["properties"]["cone"]) == {"apex", "normal", "rays"}
    assert min(f["properties"]["length"] for f in fc["features"][1:]) == pytest.approx(
        props["lower"], rel=1e-12
    )


def test_json_and_geojson_without_a_grasp():
    code, out, _ = solve(RECT, "--fingers", "3", "--mu", "0", "--format", "json")
    assert code == 0
    doc = json.loads(out)
    assert doc["regions"] is None and doc["lower"] == doc["upper"] == 0
    code, out, _ = solve(RECT, "--fingers", "3", "--mu", "0", "--format", "geojson")
    assert code == 0
    assert len(json.loads(out)["features"]) == 1


def test_a_hole_and_mu(capsys):
    code, out, err = run(
        capsys, "solve", "example:letter-a", "--fingers", "3", "--mu", "0.4",
        "--time-limit", "0.5", "--format", "json",
    )  # fmt: skip
    assert code == 0, err
    doc = json.loads(out)
    assert doc["mu"] == 0.4 and doc["input"] == "example:letter-a"
    res = ThreeFingerICR.from_dict({k: v for k, v in doc.items() if k not in CLI_KEYS})
    assert res.found and res.lower <= res.upper
    assert_force_closure(res)


# ---------------------------------------------------------------- solve: the picture


def test_plot_draws_three_regions_with_cones(tmp_path, monkeypatch):
    import icropt.plotting

    drawn = []
    original = icropt.plotting.plot_three_finger

    def spy(*args, **kwargs):
        drawn.append(original(*args, **kwargs))
        return drawn[-1]

    monkeypatch.setattr(icropt.plotting, "plot_three_finger", spy)
    picture = tmp_path / "three.png"
    code, out, err = solve(RECT, "--fingers", "3", *SEARCH, "--plot", str(picture))
    assert code == 0, err
    assert err == f"picture written to {picture}\n"
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (plot,) = drawn
    assert len(plot.regions) == 3 and len(plot.cones) == 6
    colours = {line.get_color() for line in plot.regions}
    assert colours == set(icropt.plotting.THREE_FINGER_COLOURS)
    lower = float(field(out, "value").split()[0])
    title = plot.ax.get_title()
    assert f"{lower:.6g}" in title and "upper bound" in title and "stopped: " in title
    assert [t.get_text().split(":")[0] for t in plot.legend.get_texts()] == [
        "finger 1",
        "finger 2",
        "finger 3",
    ]


def test_plot_svg_with_json(tmp_path):
    picture = tmp_path / "three.svg"
    code, out, err = solve(
        RECT, "--fingers", "3", "--mu", "0", "--format", "json", "--plot", str(picture)
    )
    assert code == 0, err
    assert err == ""  # the JSON is the only output
    assert b"<svg" in picture.read_bytes()[:1000]


# ---------------------------------------------------------------- solve: refused options


@pytest.mark.parametrize(
    "options, words",
    [
        (["--fingers", "3", "--top", "2"], ["--top", "two fingers"]),
        (["--fingers", "3", "--max-width", "1"], ["--max-width", "two fingers"]),
        (["--fingers", "3", "--mode", "squeeze"], ["--mode squeeze", "two fingers"]),
        (["--fingers", "3", "--no-certify"], ["--no-certify", "always certified"]),
        (["--fingers", "3", "--criterion", "area"], ["--criterion area", "cube"]),
        (["--fingers", "3", "--criterion", "square"], ["--criterion square"]),
        (["--criterion", "cube"], ["--criterion cube", "--fingers 3"]),
        (["--gap-tol", "0.1"], ["--gap-tol", "--fingers 3"]),
        (["--fingers", "2", "--time-limit", "1"], ["--time-limit", "--fingers 3"]),
        (["--min-separation", "0.1"], ["--min-separation", "--fingers 3"]),
        (["--fingers", "4"], ["--fingers", "2 or 3"]),
        (["--fingers", "three"], ["--fingers", "expected 2 or 3"]),
        (["--fingers", "3", "--gap-tol", "0"], ["--gap-tol", "(0, 1)"]),
        (["--fingers", "3", "--gap-tol", "nan"], ["--gap-tol", "finite"]),
        (["--fingers", "3", "--time-limit", "-1"], ["--time-limit", "> 0"]),
        (["--fingers", "3", "--min-separation", "-0.5"], ["--min-separation", ">= 0"]),
        (["--fingers", "3", "--plot", "x.doc"], ["--plot", ".doc"]),
    ],
)
def test_bad_option_combinations_are_one_line(capsys, options, words):
    code, out, err = run(capsys, "solve", RECT, *options)
    assert_usage_error(code, out, err, *words)


def test_explicit_two_fingers_change_nothing(capsys):
    outs = []
    for extra in ([], ["--fingers", "2"]):
        code, out, err = run(capsys, "solve", RECT, "--no-certify", *extra)
        assert code == 0, err
        outs.append([ln for ln in out.splitlines() if not ln.startswith("time: ")])
    assert outs[0] == outs[1]
    assert "criterion: area, half-angle 20 deg" in "\n".join(outs[0])


# ---------------------------------------------------------------- the docs' transcripts


def snippet_run(name: str) -> tuple[list[str], str, str]:
    """A transcript of docs/gallery.py: its command (without --plot), output, and status."""
    text = (SNIPPETS / name).read_text(encoding="utf-8")
    first, rest = text.split("\n", 1)
    args = shlex.split(first.removeprefix("$ icropt "))
    if "--plot" in args:
        i = args.index("--plot")
        del args[i : i + 2]
        rest = "".join(ln for ln in rest.splitlines(True) if not ln.startswith("picture "))
    status = "0"
    if "$ echo $?\n" in rest:
        rest, status = rest.split("$ echo $?\n")
    return args, rest, status.strip()


def steady(out: str) -> str:
    """Output with the time line's numbers elided as docs/gallery.py elides them."""
    return "".join(
        re.sub(r"-?[0-9][0-9.e+-]*", "…", ln) if ln.startswith("time: ") else ln
        for ln in out.splitlines(True)
    )


@pytest.mark.parametrize("name", ["solve-three-finger.txt", "error-three-finger-top.txt"])
def test_docs_transcripts_are_what_the_cli_prints(name, monkeypatch):
    """docs/cli.md's three-finger transcripts (rerun docs/gallery.py when this fails)."""
    args, expected, status = snippet_run(name)
    assert args[:2] == ["solve", "examples/rectangle.wkt"] and "--fingers" in args
    assert "--time-limit" not in args  # the same search every run
    monkeypatch.chdir(ROOT)
    code, out, err = solve(*args[1:])
    assert str(code) == status
    assert steady(out) + err == expected


# ---------------------------------------------------------------- batch


@pytest.fixture
def distributed():
    return pytest.importorskip("distributed")


def rows_of(path: Path) -> list[dict]:
    return [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines()]


def test_batch_rows_with_three_fingers_and_resume(capsys, tmp_path, distributed):
    out = tmp_path / "rows.jsonl"
    code, _, err = run(
        capsys, "batch", RECT, "example:triangle", "--fingers", "3", "--half-angle", "20,30",
        "--time-limit", "0.5", "--workers", "1", "--quiet", "-o", out,
    )  # fmt: skip
    assert code == 0, err
    rows = rows_of(out)
    assert len(rows) == 4
    for row in rows:
        assert_valid(row, "batch-line")
        assert row["fingers"] == 3 and row["criterion"] == "cube" and row["error"] is None
        assert 0 < row["lower"] == row["value"] <= row["upper"]
        assert row["status"] in STATUSES and row["time_limit"] == 0.5
        assert len(row["regions"]) == 3
        regions = [icropt.ContactRegion.from_dict(r) for r in row["regions"]]
        assert min(r.length for r in regions) == pytest.approx(row["lower"], rel=1e-12)
        got = types.SimpleNamespace(
            regions=regions,
            geometry=icropt.read_geometry_file(row["source"]),
            half_angle_deg=row["half_angle_deg"],
        )
        assert_force_closure(got)
    # a rerun skips every three-finger row; a two-finger run of the same file does not
    code, _, err = run(
        capsys, "batch", RECT, "example:triangle", "--fingers", "3", "--half-angle", "20,30",
        "--time-limit", "0.5", "--workers", "1", "-o", out,
    )  # fmt: skip
    assert code == 0, err
    assert "0 done, 0 failed, 4 skipped" in err
    assert len(rows_of(out)) == 4
    code, _, err = run(capsys, "batch", RECT, "--half-angle", "20", "--no-certify",
                       "--criterion", "square", "--workers", "1", "-o", out)  # fmt: skip
    assert code == 0, err
    assert "1 done, 0 failed in" in err
    rows = rows_of(out)
    assert len(rows) == 5 and "fingers" not in rows[-1] and rows[-1]["criterion"] == "square"
    assert len({icropt.batch.record_key(r) for r in rows}) == 5
    # another time limit is another row
    code, _, err = run(capsys, "batch", RECT, "--fingers", "3", "--half-angle", "20",
                       "--time-limit", "0.4", "--workers", "1", "-o", out)  # fmt: skip
    assert code == 0, err
    assert "1 done" in err and len(rows_of(out)) == 6


@pytest.mark.parametrize(
    "options, words",
    [
        (["--fingers", "3", "--criterion", "area"], ["--criterion area", "cube"]),
        (["--fingers", "3", "--max-width", "1"], ["--max-width"]),
        (["--fingers", "3", "--no-certify"], ["--no-certify"]),
        (["--fingers", "3", "--mode", "stretch"], ["--mode stretch"]),
        (["--gap-tol", "0.1"], ["--gap-tol", "--fingers 3"]),
        (["--criterion", "area", "cube"], ["--criterion cube", "--fingers 3"]),
    ],
)
def test_batch_refuses_options_of_the_other_finger_count(capsys, tmp_path, options, words):
    out = tmp_path / "rows.jsonl"
    code, stdout, err = run(capsys, "batch", RECT, *options, "-o", out)
    assert_usage_error(code, stdout, err, *words)
    assert not out.exists()


def test_docs_batch_transcript_and_rows_are_what_the_cli_writes(
    capsys, tmp_path, distributed, monkeypatch
):
    """docs/cli.md's batch transcript (three commands into one file) and its rows' table."""
    text = (SNIPPETS / "batch-three-finger.txt").read_text(encoding="utf-8").splitlines()
    commands = [ln.removeprefix("$ icropt ") for ln in text if ln.startswith("$ ")]
    assert len(commands) == 3 and all("--time-limit" not in c for c in commands)
    monkeypatch.chdir(tmp_path)
    printed = []
    for command in commands:
        code, out, err = run(capsys, *shlex.split(command))
        assert code == 0 and out == "", err
        printed += [re.sub(r" in [0-9.]+ s; ", " in … s; ", ln) for ln in err.splitlines()]
    assert printed == [ln for ln in text if not ln.startswith("$ ")]
    table = (SNIPPETS / "batch-three-finger-rows.md").read_text(encoding="utf-8").splitlines()
    cells = [[c.strip() for c in ln.strip("|").split("|")] for ln in table[2:]]
    shown = {(c[0], c[3], c[4], c[6]) for c in cells if c[1] == "3"}
    rows = [r for r in rows_of(tmp_path / "rows.jsonl") if r.get("fingers") == 3]
    assert len(shown) == len(rows) == 2
    assert shown == {
        (r["source"], f"{r['value']:.4g}", f"{r['upper']:.4g}", r["status"]) for r in rows
    }
