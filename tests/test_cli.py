"""Tests of the command line (icropt.cli): output, plots and, above all, errors."""

from __future__ import annotations

import io
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import pytest
import shapely
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry
from support import CERT_RTOL, RECT_AREA_20, RECT_SQUARE_20, RECT_WRAPPED, RECT_2x1
from support import RECT_FILE as RECT
from support_cli import VALUE_ATOL, run_cli
from support_schema import assert_valid

import icropt
from icropt import cli
from icropt.cli import main

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
LETTER_A = str(EXAMPLES / "letter-a.wkt")


PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
#: How each picture format starts.
MAGIC = {".png": PNG_MAGIC, ".pdf": b"%PDF-"}


run = run_cli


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
    assert float(value[0].split()[1]) == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)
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
    assert float(value.split()[1]) == pytest.approx(RECT_SQUARE_20, abs=VALUE_ATOL)
    (cert,) = [ln for ln in out.splitlines() if ln.startswith("certificate: ")]
    assert "lp " in cert and "optimal" in cert and "solver " in cert


@pytest.mark.parametrize(
    "criterion, value",
    [("area", RECT_AREA_20), ("square", RECT_SQUARE_20)],
)
def test_solve_json_rectangle(capsys, criterion, value):
    code, out, err = run(capsys, "solve", RECT, "--criterion", criterion, "--format", "json")
    assert code == 0, err
    assert err == ""
    d = json.loads(out)
    assert_valid(d, "solve")
    assert list(d)[:4] == ["schema_version", "icropt_version", "input", "simplified"]
    assert d["schema_version"] == icropt.results.SCHEMA_VERSION
    assert d["icropt_version"] == icropt.__version__
    assert d["criterion"] == criterion
    assert d["half_angle_deg"] == 20.0
    assert d["mode"] == "both"
    assert d["value"] == pytest.approx(value, abs=VALUE_ATOL)
    assert d["input"] == RECT
    assert d["simplified"] is None
    assert len(d["regions"]) == 2
    for reg in d["regions"]:
        assert reg["ring"] == 0
        assert reg["length"] == pytest.approx(RECT_SQUARE_20, abs=VALUE_ATOL)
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
    assert_valid(d, "solve")
    res = icropt.optimal_icr(Path(LETTER_A).read_text(), 20, certify=False)
    assert icropt.ICR.from_dict(d) == res  # the CLI's extra keys do not disturb from_dict
    assert d["value"] == pytest.approx(res.value, rel=1e-12)
    assert d["certificate"] is None
    assert [r["kind"] for r in d["rings"]] == ["exterior", "hole"]


def test_solve_mu_and_mode(capsys):
    code, out, err = run(capsys, "solve", RECT, "--mu", "0.36397023426620234", "--format", "json")
    assert code == 0, err
    d = json.loads(out)
    assert d["half_angle_deg"] == pytest.approx(20.0)
    assert d["value"] == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)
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
        assert_valid(d, "solve")
        assert d["value"] == 0.0 and d["regions"] is None and d["certificate"] is None
        assert d["input"] == "example:triangle"


def test_solve_stdin(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(RECT_2x1 + "\n"))
    code, out, err = run(capsys, "solve", "-", "--format", "json", "--no-certify")
    assert code == 0, err
    d = json.loads(out)
    assert d["value"] == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)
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
    assert_valid(d, "solve")
    assert d["simplified"] == 0.05
    assert d["stats"]["n_vertices"] < 62
    assert d["value"] > 0


def test_solve_simplify_tiny_is_identity(capsys):
    code, out, _ = run(capsys, "solve", RECT, "--simplify", "1e-9", "--format", "json")
    assert code == 0
    assert json.loads(out)["value"] == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)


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


def test_solve_text_edges_as_ranges(capsys, tmp_path):
    wrapped = tmp_path / "wrapped.wkt"
    wrapped.write_text(RECT_WRAPPED)
    code, out, err = run(capsys, "solve", str(wrapped), "--criterion", "square", "--no-certify")
    assert code == 0, err
    paths = [ln for ln in out.splitlines() if ln.startswith("  path from ")]
    # one finger on the right edge, the other on the left edge, which the
    # input's numbering splits into edges 4 and 0
    shown = sorted(re.search(r"edges? [0-9, -]+$", p).group(0) for p in paths)
    assert shown == ["edge 2", "edges 4, 0"]
    # many edges: one range in the input's numbering
    code, out, _ = run(capsys, "solve", "example:ellipse", "--no-certify", "--format", "json")
    regions = json.loads(out)["regions"]
    code, out, _ = run(capsys, "solve", "example:ellipse", "--no-certify")
    shown = [ln.rsplit(", edges ", 1)[1] for ln in out.splitlines() if "path from" in ln]
    assert shown == [cli._common.edge_ranges(r["edges"]) for r in regions]
    assert all("-" in x for x in shown) and all(len(r["edges"]) > 2 for r in regions)


@pytest.mark.parametrize(
    "edges, text",
    [
        ([5], "5"),
        ([12, 13, 14], "12-14"),
        ([3, 7, 8, 9], "3, 7-9"),
        ([98, 99, 0, 1, 2, 3], "98-99, 0-3"),
        ([4, 0], "4, 0"),
        ([8, 9], "8-9"),
        ([], ""),
    ],
)
def test_edge_ranges(edges, text):
    assert cli._common.edge_ranges(edges) == text


@pytest.mark.parametrize("spec", [RECT, LETTER_A, "example:two-parts", "example:triangle"])
def test_solve_geojson(capsys, spec):
    code, out, err = run(capsys, "solve", spec, "--format", "geojson", "--no-certify")
    assert code == 0, err
    assert err == ""
    gj = json.loads(out)
    assert_valid(gj, "solve-geojson")
    props = gj["features"][0]["properties"]
    assert props["schema_version"] == icropt.results.SCHEMA_VERSION
    assert props["icropt_version"] == icropt.__version__
    assert props["input"] == spec and props["simplified"] is None
    # shapely reads it back: the object, then the regions lying on its boundary
    parts = list(shapely.get_parts(shapely.from_geojson(out)))
    geom, _ = cli._common.load_input(cli.build_parser().parse_args(["solve", spec]))
    assert parts[0].normalize().equals_exact(geom.normalize(), tolerance=0)
    res = icropt.optimal_icr(geom, 20, certify=False)
    assert len(parts) == (3 if res.found else 1)
    for line, reg in zip(parts[1:], res.regions or (), strict=True):
        assert line.geom_type == "LineString"
        assert line.hausdorff_distance(reg.linestring) == 0.0
        assert line.distance(parts[0].boundary) < 1e-12


def test_solve_geojson_simplified(capsys):
    code, out, _ = run(capsys, "solve", "example:star", "--simplify", "0.05", "--format", "geojson")
    assert code == 0
    gj = json.loads(out)
    assert_valid(gj, "solve-geojson")
    assert gj["features"][0]["properties"]["simplified"] == 0.05


# ---------------------------------------------------------------- solve: plots


@pytest.mark.parametrize("ext", [".png", ".svg", ".pdf", ".PNG", ".PDF"])
def test_solve_plot(capsys, tmp_path, ext):
    path = tmp_path / f"pic{ext}"
    code, out, err = run(capsys, "solve", RECT, "--plot", str(path), "--no-certify")
    assert code == 0, err
    assert err.strip() == f"picture written to {path}"
    data = path.read_bytes()
    assert len(data) > 1000
    magic = MAGIC.get(ext.lower())
    if magic is not None:
        assert data.startswith(magic)
    else:
        assert b"<svg" in data[:2000]


#: First bytes of every picture format matplotlib writes (raw and rgba: white pixels).
PICTURE_MAGIC = {
    "png": PNG_MAGIC,
    "pdf": b"%PDF-",
    "svg": b"<?xml",
    "svgz": b"\x1f\x8b",
    "eps": b"%!PS-Adobe-3.0 EPSF",
    "ps": b"%!PS-Adobe-3.0",
    "jpg": b"\xff\xd8\xff",
    "jpeg": b"\xff\xd8\xff",
    "tif": b"II*\x00",
    "tiff": b"II*\x00",
    "gif": b"GIF8",
    "webp": b"RIFF",
    "avif": b"\x00\x00\x00",
    "raw": b"\xff\xff\xff\xff",
    "rgba": b"\xff\xff\xff\xff",
    "pgf": b"%%",
}


def matplotlib_formats() -> list[str]:
    from matplotlib.backend_bases import FigureCanvasBase

    return sorted(FigureCanvasBase.get_supported_filetypes())


def test_plot_formats_are_matplotlib_s():
    from icropt.cli._common import plot_formats

    assert sorted(plot_formats().values()) == matplotlib_formats()
    assert {".jpg", ".tif", ".eps", ".svgz", ".webp"} <= set(plot_formats())
    assert set(matplotlib_formats()) <= set(PICTURE_MAGIC), "a format new to this test"


@pytest.mark.parametrize("fmt", matplotlib_formats())
def test_solve_plot_writes_every_matplotlib_format(capsys, tmp_path, fmt):
    # --plot x.jpg and every other format matplotlib writes, the same bytes every run
    import shutil

    import matplotlib

    (tmp_path / "1").mkdir(), (tmp_path / "2").mkdir()
    first, second = tmp_path / "1" / f"pic.{fmt}", tmp_path / "2" / f"pic.{fmt}"
    tex = matplotlib.rcParams["pgf.texsystem"]
    if fmt == "pgf" and shutil.which(tex) is None:  # matplotlib measures text with TeX
        code, _, err = run(capsys, "solve", RECT, "--plot", str(first), "--no-certify")
        assert code == 2 and f"matplotlib writes .pgf with {tex}, which is not inst" in err
        assert not first.exists()
        return
    for path in (first, second):
        code, _, err = run(capsys, "solve", RECT, "--plot", str(path), "--no-certify")
        assert code == 0, err
        said = err.strip().splitlines()
        if fmt in ("eps", "ps"):  # the regions are translucent: said once, in icropt's words
            assert said[0] == (
                f"icropt: warning: {str(path)!r}: PostScript has no transparency; the "
                "translucent fills are drawn opaque (.pdf or .svg keep them)"
            )
            said = said[1:]
        assert said == [f"picture written to {path}"]
    data = first.read_bytes()
    assert data.startswith(PICTURE_MAGIC[fmt]) and len(data) > 1000
    if fmt == "webp":
        assert data[8:12] == b"WEBP"
    if fmt == "avif":
        assert data[4:12] == b"ftypavif"
    if fmt == "svgz":
        import gzip

        assert b"<svg" in gzip.decompress(data)[:2000]
    if fmt not in ("ps", "eps"):
        assert data == second.read_bytes()
    else:  # dated SOURCE_DATE_EPOCH, but matplotlib keys clip paths by id(): a clipped
        # artist (the --top cones on branch i24b) may be written in another order
        assert b"%%CreationDate: Thu Jan 01 00:00:00 1970" in data[:2000]


@pytest.mark.parametrize("ext", [".png", ".svg", ".pdf"])
def test_solve_plot_is_reproducible(capsys, tmp_path, ext):
    # no dates, no random ids: the same run writes the same bytes
    first, second = tmp_path / f"a{ext}", tmp_path / f"b{ext}"
    for path in (first, second):
        code, _, err = run(capsys, "solve", LETTER_A, "--plot", str(path), "--no-certify")
        assert code == 0, err
    assert first.read_bytes() == second.read_bytes()


def test_solve_plot_magnifies_a_small_rectangle(capsys, tmp_path, monkeypatch):
    from icropt.cli import solve

    figures = []
    monkeypatch.setattr(solve, "save_figure", lambda fig, path, fmt: figures.append(fig))
    for spec, insets in (("example:letter-o", 0), ("example:star", 1)):
        code, _, err = run(capsys, "solve", spec, "--plot", str(tmp_path / "p.png"))
        assert code == 0, err
        left, right = figures[-1].axes[:2]
        assert len(right.child_axes) == insets, spec
        assert left.child_axes == []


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


def test_gspace_json(capsys):
    code, out, err = run(capsys, "gspace", LETTER_A, "--rings", "0", "1", "--format", "json")
    assert code == 0, err
    assert err == ""  # no picture asked for
    d = json.loads(out)
    assert_valid(d, "gspace")
    assert d["schema_version"] == icropt.results.SCHEMA_VERSION
    assert d["icropt_version"] == icropt.__version__
    assert (d["input"], d["simplified"], d["rings"]) == (LETTER_A, None, [0, 1])
    assert d["half_angle_deg"] == 20.0 and d["mode"] == "both"
    g = icropt.graspable_set(Path(LETTER_A).read_text(), 20, rings=(0, 1))
    back = shapely.geometry.shape(d["graspable_set"])
    assert back.equals(g) and d["area"] == pytest.approx(g.area, rel=1e-12)
    assert d["n_polygons"] == len(g.geoms)
    assert d["domain"] == pytest.approx([17.1035076, 2.8331050])


def test_gspace_json_mu_and_empty(capsys, tmp_path):
    path = tmp_path / "g.pdf"
    code, out, err = run(
        capsys,
        "gspace",
        "example:triangle",
        "--rings",
        "0",
        "0",
        "--mu",
        "0.2",
        "--format",
        "json",
        "--plot",
        str(path),
    )
    assert code == 0, err
    d = json.loads(out)
    assert_valid(d, "gspace")
    assert d["mu"] == pytest.approx(0.2) and d["half_angle_deg"] == pytest.approx(11.30993247)
    assert d["n_polygons"] == 0 and d["area"] == 0.0
    assert d["graspable_set"] == {"type": "GeometryCollection", "geometries": []}
    assert path.read_bytes().startswith(b"%PDF-")


def test_gspace_text_without_picture(capsys):
    code, out, err = run(capsys, "gspace", RECT, "--rings", "0", "0")
    assert code == 0, err
    assert out.startswith("G for rings (0, 0): 4 polygons, area ") and err == ""


# ---------------------------------------------------------------- standard output


def _devnull_full() -> bool:
    return os.path.exists("/dev/full")


@pytest.mark.skipif(not _devnull_full(), reason="no /dev/full on this system")
@pytest.mark.parametrize(
    "argv",
    [
        ["solve", "examples/rectangle.wkt", "--no-certify"],
        ["solve", "examples/rectangle.wkt", "--no-certify", "--format", "json"],
        ["solve", "examples/letter-a.wkt", "--no-certify", "--format", "geojson"],
        ["gspace", "examples/rectangle.wkt", "--rings", "0", "0", "--format", "json"],
        # sweep streams its rows: it used to end in an internal error (OSError)
        ["sweep", "examples/rectangle.wkt", "--half-angle", "10:30:10", "--format", "text"],
        ["sweep", "examples/rectangle.wkt", "--half-angle", "10:30:10", "--format", "csv"],
        ["sweep", "examples/rectangle.wkt", "--half-angle", "10:30:10", "--format", "jsonl"],
        ["sweep", "examples/rectangle.wkt", "--half-angle", "10:30:10", "--format", "json"],
    ],
    ids=lambda a: " ".join(a[:1] + a[-1:]),
)
def test_full_disk_is_a_clean_error(argv):
    with open("/dev/full", "w") as full:
        proc = subprocess.run(
            [sys.executable, "-m", "icropt", *argv],
            stdout=full,
            stderr=subprocess.PIPE,
            text=True,
            cwd=ROOT,
            env=dict(os.environ, MPLBACKEND="Agg"),
            timeout=120,
        )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines() == [
        "icropt: error: cannot write to standard output: No space left on device"
    ]


@pytest.mark.parametrize(
    "argv",
    [
        ["solve", "examples/rectangle.wkt", "--no-certify"],
        ["solve", "examples/rectangle.wkt", "--no-certify", "--format", "json"],
        ["gspace", "examples/rectangle.wkt", "--rings", "0", "0"],
        ["sweep", "examples/rectangle.wkt", "--half-angle", "10:30:10"],
        ["sweep", "examples/rectangle.wkt", "--half-angle", "10:30:10", "--format", "json"],
    ],
    ids=lambda a: " ".join(a[:1] + a[-1:]),
)
def test_closed_standard_output_is_a_clean_error(argv):
    """``icropt solve rect.wkt >&-``: Python has no sys.stdout at all; that used to
    be an internal error (AttributeError) for solve and gspace, and for sweep a
    silent exit 0 with the rows lost."""
    proc = subprocess.run(
        [sys.executable, "-m", "icropt", *argv],
        stdin=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env=dict(os.environ, MPLBACKEND="Agg"),
        timeout=120,
        preexec_fn=lambda: os.close(1),  # as the shell's >&-
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines() == [
        "icropt: error: cannot write to standard output: it is closed"
    ]


def test_closed_standard_error_writes_nothing_to_standard_output(tmp_path):
    """With ``2>&-`` the notes meant for standard error are dropped, not printed
    among the results (``print(file=None)`` writes to standard output)."""
    pic = tmp_path / "r.png"
    proc = subprocess.run(
        [sys.executable, "-m", "icropt", "solve", "examples/rectangle.wkt", "--no-certify",
         "--plot", str(pic)],
        stdout=subprocess.PIPE, text=True, cwd=ROOT, env=dict(os.environ, MPLBACKEND="Agg"),
        timeout=120, preexec_fn=lambda: os.close(2),
    )  # fmt: skip
    assert proc.returncode == 0
    assert proc.stdout.startswith("input: ") and "picture written" not in proc.stdout
    assert pic.exists()


def test_failed_write_in_process(capsys, monkeypatch):
    import errno

    class Full(io.StringIO):
        def write(self, text):
            raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(sys, "stdout", Full())
    code = main(["solve", RECT, "--no-certify", "--format", "json"])
    err = capsys.readouterr().err
    assert code == 2
    assert err == "icropt: error: cannot write to standard output: No space left on device\n"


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
    (["solve", "{binary}"], ["bin.wkt", "not a text file"]),
    (["solve", "{bow}"], ["bow.wkt", "ring 0", "self-intersects"]),
    (["solve", "{line}"], ["line.wkt", "LineString"]),
    (["solve", "{hole}"], ["hole.wkt", "ring 1", "outside"]),
    (["solve", "example:nonesuch"], ["nonesuch", "rectangle"]),
    (["solve", RECT, "--simplify", "0"], ["--simplify", "> 0"]),
    (["solve", RECT, "--simplify", "-1"], ["--simplify", "> 0"]),
    (["solve", RECT, "--simplify", "x"], ["--simplify", "'x'"]),
    (["solve", RECT, "--plot", "{tmp}/pic.doc"], ["--plot", "'.doc'", "matplotlib writes", ".jpg"]),
    (["solve", RECT, "--format", "kml"], ["--format", "kml"]),
    (["solve", RECT, "--plot", "{tmp}/pic"], ["--plot", "extension"]),
    (["solve", RECT, "--plot", "{tmp}/no/such/dir/pic.png"], ["cannot write", "does not exist"]),
    (["solve", RECT, "--plot", "{tmp}"], ["--plot", "extension"]),
    (["gspace", RECT, "--plot", "{tmp}/g.png"], ["required", "--rings"]),
    (["gspace", RECT, "--rings", "0", "--plot", "{tmp}/g.png"], ["--rings", "2"]),
    (["gspace", RECT, "--rings", "0", "one", "--plot", "{tmp}/g.png"], ["--rings", "'one'"]),
    (["gspace", RECT, "--rings", "0", "-1", "--plot", "{tmp}/g.png"], ["--rings"]),
    (["gspace", RECT, "--rings", "0", "3", "--plot", "{tmp}/g.png"], ["rings", "0..0"]),
    (["gspace", RECT, "--rings", "0", "0", "--format", "geojson"], ["--format", "geojson"]),
    (["gspace", RECT, "--rings", "0", "0", "--plot", "{tmp}/g.xlsx"], ["'.xlsx'"]),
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
    (["sweep", RECT, "--half-angle", "5:45:5", "--plot", "{tmp}/s.gi"], ["'.gi'"]),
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


@pytest.mark.parametrize("error", ["SolverError", "CertificateError"])
def test_library_solver_messages_name_the_cli_option(capsys, monkeypatch, error):
    """The certificate's own messages say ``certify=False``; the CLI says ``--no-certify``."""
    from icropt import certificates, errors

    def fail(*args, **kwargs):
        raise getattr(errors, error)(
            "CLARABEL returned status 'numerical_error' on the lp certificate of cell range "
            "(0, 0, 2, 2); retry with certify=False (the exact optimum does not need it) "
            "and report the input"
        )

    monkeypatch.setattr(certificates, "certify", fail)
    code, out, err = run(capsys, "solve", RECT)
    # a disagreeing certificate (a bug) and a failed solver are told apart
    expected = cli.EXIT_CERTIFICATE if error == "CertificateError" else cli.EXIT_SOLVER
    assert code == expected and cli.EXIT_CERTIFICATE != cli.EXIT_SOLVER, (code, err)
    kind = "certificate error" if error == "CertificateError" else "solver error"
    assert err.startswith(f"icropt: {kind}: "), err
    assert out == "" and err.count("\n") == 1
    assert "--no-certify" in err and "certify=False" not in err
    # without the certificate the same solve succeeds
    assert run(capsys, "solve", RECT, "--no-certify")[0] == 0


@pytest.mark.parametrize("command", [("solve", RECT), ("sweep", RECT, "--half-angle", "10:20:10")])
def test_library_parameter_messages_name_the_cli_options(capsys, monkeypatch, command):
    """The library says ``max_width``; every command says ``--max-width``."""
    from icropt import api
    from icropt.errors import ParameterError

    def refuse(*args, **kwargs):
        raise ParameterError("max_width must be > 0 and finger_radius must be >= 0, got -1")

    monkeypatch.setattr(api, "optimal_icr", refuse)
    monkeypatch.setattr(api, "solve_criteria", refuse)  # what sweep calls
    code, out, err = run(capsys, *command)
    assert code == 2 and "value" not in out, err  # sweep has printed its header only
    assert err.strip() == (
        "icropt: error: --max-width must be > 0 and --finger-radius must be >= 0, got -1"
    )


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
    monkeypatch.setattr(api, "solve_criteria", interrupt)  # what sweep calls
    for command in (("sweep", RECT, "--half-angle", "5:45:5"), ("solve", RECT)):
        code, _, err = run(capsys, *command)
        assert code == 130
        assert "Traceback" not in err and err.count("\n") == 1, err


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


#: A Ctrl-C while ``icropt`` imports numpy (most of its start-up): the import
#: raises KeyboardInterrupt, as the signal would.
CTRL_C_DURING_IMPORTS = """
import builtins, sys
sys.argv[0] = "icropt"  # what the console script is called
real = builtins.__import__

def interrupted(name, *args, **kwargs):
    if name.split(".")[0] == "numpy":
        raise KeyboardInterrupt
    return real(name, *args, **kwargs)

builtins.__import__ = interrupted
from icropt.cli import main
sys.exit(main(["solve", "examples/rectangle.wkt"]))
"""


def test_ctrl_c_during_the_imports_is_one_line_and_130():
    """It used to be a KeyboardInterrupt traceback (main's handler is not yet there)."""
    proc = subprocess.run(
        [sys.executable, "-c", CTRL_C_DURING_IMPORTS],
        capture_output=True, text=True, cwd=ROOT, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr == "icropt: error: interrupted\n"
    assert proc.stdout == ""


@pytest.mark.parametrize("delay", [0.3, 0.6, 1.5])
def test_real_ctrl_c_at_any_time_is_one_line(delay):
    """SIGINT to the real ``icropt`` script during its imports (0.3 s: numpy) or
    its solve: one line, exit status 130, never a traceback."""
    import signal
    import time

    script = Path(sys.executable).parent / "icropt"
    if not script.exists():
        pytest.skip("no icropt script next to the interpreter")
    proc = subprocess.Popen(
        [str(script), "solve", "examples/star-62.wkt"], cwd=ROOT,
        stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    time.sleep(delay)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert "Traceback" not in err and "Exception" not in err, err
    if proc.returncode == -signal.SIGINT:
        # the signal landed while Python itself was starting or shutting down
        # (the solve done, its handlers restored to the default): killed by SIGINT
        # with nothing written, which a shell reports as exit status 130 too
        assert err == "", err
    elif proc.returncode != 0:  # not done before the signal
        assert proc.returncode == 130, err
        assert err == "icropt: error: interrupted\n"


def test_only_the_command_line_handles_ctrl_c_during_imports(monkeypatch):
    from icropt import _interrupt

    for argv0, orig, want in (
        ("/venv/bin/icropt", ["python", "/venv/bin/icropt", "solve"], True),
        ("-m", ["python", "-m", "icropt", "solve"], True),
        ("-m", ["python", "-m", "pytest"], False),
        ("script.py", ["python", "script.py"], False),
        ("-c", ["python", "-c", "import icropt"], False),
    ):
        monkeypatch.setattr(sys, "argv", [argv0])
        monkeypatch.setattr(sys, "orig_argv", orig, raising=False)
        assert _interrupt.is_command_line() is want, (argv0, orig)


def test_subprocess_solve_and_error(tmp_path):
    ok = _python_m("solve", "examples/rectangle.wkt", "--format", "json", "--no-certify")
    assert ok.returncode == 0, ok.stderr
    assert json.loads(ok.stdout)["value"] == pytest.approx(RECT_AREA_20, abs=VALUE_ATOL)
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


# ---------------------------------------------------------------- value and certificate line


def _value_and_certificate(out: str) -> tuple[float, float, str]:
    value = float(re.search(r"^value: (\S+)", out, re.M).group(1))
    line = re.search(r"^certificate: .*$", out, re.M).group(0)
    return value, float(re.search(r"combinatorial (\S+?);?\s", line + " ").group(1)), line


@pytest.mark.parametrize("offset", [0.0, 1e8, 1e14, 1e15])
def test_the_value_and_the_certificate_line_agree_far_from_the_origin(capsys, tmp_path, offset):
    """At 1e14 the certificate line used to print the optimum 0.5298973257 beside
    ``value: 0.3539`` with exit status 0."""
    far = tmp_path / "far.wkt"
    far.write_text(shapely.affinity.translate(shapely.from_wkt(RECT_2x1), offset, offset).wkt)
    code, out, err = run(capsys, "solve", str(far))
    assert code == 0, err
    value, comb, line = _value_and_certificate(out)
    assert value <= comb <= value * (1 + 1e-9), line
    assert "before the inset" not in line


def test_a_certificate_line_above_the_value_says_it_is_before_the_inset(capsys):
    """Sides of a few ulps of their ring lose more than 1e-9 to the inset's floor."""
    code, out, err = run(capsys, "solve", RECT, "--half-angle", "1e-8")
    assert code == 0, err
    value, comb, line = _value_and_certificate(out)
    assert value < comb * (1 - 1e-9)
    assert f"combinatorial {comb:.10g} before the inset;" in line
