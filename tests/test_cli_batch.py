"""Tests of ``icropt batch``: JSON lines, exit statuses, resume, Ctrl-C and a real
``dask scheduler`` / ``dask worker`` pair."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from support import RECT_AREA_20
from support_batch import (
    BATCH_RTOL,
    BOWTIE,
    check_row,
    ellipse,
    expected_value,
    small_set,
    write_feature_collection,
)
from support_cli import run_cli, run_in_terminal

import icropt
from icropt.cli import EXIT_STATUS
from icropt.cli.batch import EXIT_ROW_ERRORS

pytest.importorskip("distributed")

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
#: Seconds a subprocess of these tests may take before it counts as hung.
PROCESS_TIMEOUT = 120


run = run_cli


def rows_of(path: Path) -> list[dict]:
    text = path.read_text(encoding="utf-8")
    assert text.endswith("\n")
    return [json.loads(line) for line in text.splitlines()]


def keys_of(rows):
    return [icropt.batch.record_key(r) for r in rows]


@pytest.fixture
def inputs(tmp_path):
    """A folder with a WKT file, a bad WKT file and a FeatureCollection with a bad feature."""
    folder = tmp_path / "in"
    folder.mkdir()
    shutil.copy(EXAMPLES / "rectangle.wkt", folder / "rectangle.wkt")
    (folder / "bow.wkt").write_text(BOWTIE)
    bad = {"type": "Feature", "id": "line", "geometry": {"type": "LineString",
           "coordinates": [[0, 0], [1, 1]]}}  # fmt: skip
    write_feature_collection(folder / "set.geojson", small_set(), [bad])
    return folder


def geometry_of(row: dict):
    if row["feature"] is None:
        return icropt.read_geometry_file(row["source"])
    fc = json.loads(Path(row["source"]).read_text())
    return icropt.load_geometry(fc["features"][row["feature"]])


# ---------------------------------------------------------------- output


def test_batch_rows_match_optimal_icr_and_errors_give_status_4(capsys, inputs, tmp_path):
    out = tmp_path / "out.jsonl"
    args = ["batch", inputs, "--half-angle", "10,20", "--criterion", "area", "square"]
    code, stdout, err = run(capsys, *args, "--no-certify", "--workers", 2, "-o", out)
    assert code == EXIT_ROW_ERRORS == 4, err
    assert stdout == ""
    rows = rows_of(out)
    n_objects = 2 + len(small_set()) + 1
    assert len(rows) == n_objects * 2 * 2 and len(set(keys_of(rows))) == len(rows)
    for row in rows:
        check_row(row)
        assert row["certify"] is False and row["mode"] == "both"
        if row["error"] is None:
            want = expected_value(geometry_of(row), row)
            assert row["value"] == pytest.approx(want, rel=BATCH_RTOL, abs=0)
    failed = [r for r in rows if r["error"] is not None]
    assert {(Path(r["source"]).name, r["feature"], r["id"]) for r in failed} == {
        ("bow.wkt", None, None),
        ("set.geojson", 4, "line"),
    }
    ids = {r["id"] for r in rows if r["source"].endswith("set.geojson")}
    assert ids == set(small_set()) | {"line"}
    assert "12 done" not in err and f"{len(rows) - 8} done, 8 failed" in err
    assert "self-intersects" in err and "failed row" in err

    # a rerun skips every row, writes nothing and still reports the errors
    before = out.read_bytes()
    code, _, err = run(capsys, *args, "--no-certify", "--workers", 1, "-o", out)
    assert code == 4 and out.read_bytes() == before
    assert f"0 done, 0 failed, {len(rows)} skipped" in err


def test_all_rows_ok_give_status_0_and_certificates(capsys, tmp_path):
    out = tmp_path / "out.jsonl"
    code, _, err = run(
        capsys, "batch", EXAMPLES / "letter-a.wkt", "example:rectangle", "--mu", "0.2:0.4:0.2",
        "--workers", 1, "-o", out,
    )  # fmt: skip
    assert code == 0, err
    rows = rows_of(out)
    assert {r["source"] for r in rows} == {str(EXAMPLES / "letter-a.wkt"), "example:rectangle"}
    assert sorted(r["mu"] for r in rows) == [0.2, 0.2, 0.4, 0.4]
    for row in rows:
        check_row(row)
        assert row["certify"] is True and row["error"] is None
        assert "certificate" in row["timings"]


def test_reader_options_and_warnings_reach_batch(capsys, tmp_path):
    from support_images import photo, rotated_plate, write_photo

    folder = tmp_path / "in"
    folder.mkdir()
    poly = rotated_plate(12)
    image = photo(poly, 0.2, seed=1)
    image[2:4, 2:4] = 255  # a speck
    write_photo(folder / "plate.png", image)
    shutil.copy(EXAMPLES / "rectangle.wkt", folder / "rectangle.wkt")
    (folder / "README.md").write_text("photos of the plate")
    out = tmp_path / "out.jsonl"
    args = ["batch", folder, "--pixel-size", "0.2", "--min-feature-px", "3", "--no-certify"]
    code, _, err = run(capsys, *args, "--workers", 1, "-o", out)
    assert code == 0, err
    rows = {Path(r["source"]).name: r for r in rows_of(out)}
    want = icropt.optimal_icr(poly, 20, certify=False).value
    assert rows["plate.png"]["value"] == pytest.approx(want, rel=0.01)  # mm^2, not px^2
    assert rows["rectangle.wkt"]["value"] == pytest.approx(RECT_AREA_20, rel=1e-6)
    warned = [line for line in err.splitlines() if line.startswith("icropt: warning: ")]
    assert len(warned) == 2
    assert "skipped 1 file of another format" in warned[0] and "README.md" in warned[0]
    assert "plate.png': noise under --min-feature-px = 3 px dropped: 1 speck" in warned[1]


def test_truncated_last_line_is_rewritten(capsys, tmp_path):
    out = tmp_path / "out.jsonl"
    args = ["batch", "example:rectangle", "example:letter-a", "--half-angle", "10:30:10"]
    args += ["--no-certify", "--workers", 1, "-o", out]
    assert run(capsys, *args)[0] == 0
    full = rows_of(out)
    text = out.read_text()
    cut = text.rstrip("\n").rsplit("\n", 1)[0] + "\n" + text.rstrip("\n").rsplit("\n", 1)[1][:30]
    out.write_text(cut)  # the last row cut short, as by a crash
    code, _, err = run(capsys, *args)
    assert code == 0, err
    again = rows_of(out)
    assert len(again) == len(full) and sorted(keys_of(again)) == sorted(keys_of(full))
    assert "1 done" in err and f"{len(full) - 1} skipped" in err


# ---------------------------------------------------------------- usage errors


@pytest.mark.parametrize(
    "argv, words",
    [
        (["{missing}"], ["no such file"]),
        (["{rect}", "--half-angle", "-5"], ["[0, 90)", "-5"]),
        (["{rect}", "--half-angle", "0:1e308:1e-308"], ["at most 10000", "STEP"]),
        (["{rect}", "--half-angle", "10", "--mu", "0.2"], ["--mu", "--half-angle"]),
        (["{rect}", "--mu", "-1:1:1"], [">= 0", "-1"]),
        (["{rect}", "--workers", "0"], ["--workers", ">= 1"]),
        (["{rect}", "--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], ["--scheduler"]),
        (["{rect}", "--task-timeout", "0"], ["--task-timeout", "> 0"]),
        (["{rect}", "--criterion", "volume"], ["--criterion", "volume"]),
    ],
)
def test_usage_errors(capsys, tmp_path, argv, words):
    subs = {"{missing}": str(tmp_path / "missing.wkt"), "{rect}": str(EXAMPLES / "rectangle.wkt")}
    argv = [subs.get(a, a) for a in argv]
    code, out, err = run(capsys, "batch", *argv, "-o", tmp_path / "o.jsonl")
    assert code == 2 and out == ""
    assert err.startswith("icropt: error: ") and err.count("\n") == 1, err
    for w in words:
        assert w in err
    assert not (tmp_path / "o.jsonl").exists()


@pytest.mark.parametrize("what", ["directory", "missing-dir", "other-file"])
def test_bad_output_files_are_refused(capsys, tmp_path, what):
    out = {"directory": tmp_path, "missing-dir": tmp_path / "no" / "o.jsonl"}.get(what)
    if what == "other-file":
        out = tmp_path / "notes.jsonl"
        out.write_text("my notes\n")
    code, _, err = run(capsys, "batch", EXAMPLES / "rectangle.wkt", "-o", out)
    assert code == 2 and err.startswith("icropt: error: "), err
    assert str(out) in err or repr(str(out)) in err
    if what == "other-file":
        assert out.read_text() == "my notes\n" and "line 1" in err


def test_exit_status_4_is_documented():
    assert "some rows are errors" in EXIT_STATUS[4]
    assert "4" in icropt.cli.__doc__


# ---------------------------------------------------------------- processes


def _subprocess_env():
    return {**os.environ, "PYTHONUNBUFFERED": "1"}


def test_ctrl_c_keeps_finished_rows_and_a_rerun_completes(tmp_path):
    objs = {f"e{k}": icropt.load_geometry(ellipse(250 + 10 * k)) for k in range(3)}
    fc = write_feature_collection(tmp_path / "ellipses.geojson", objs)
    out = tmp_path / "out.jsonl"
    argv = [sys.executable, "-m", "icropt", "batch", str(fc), "--half-angle", "5:40:5"]
    argv += ["--no-certify", "--workers", "2", "-o", str(out)]
    total = len(objs) * 8
    proc = subprocess.Popen(
        argv, stderr=subprocess.PIPE, text=True, start_new_session=True, env=_subprocess_env()
    )
    try:
        deadline = time.monotonic() + PROCESS_TIMEOUT
        while not (out.exists() and out.read_text().count("\n") >= 3):
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGINT)  # as Ctrl-C in a terminal: the whole group
        _, err = proc.communicate(timeout=PROCESS_TIMEOUT)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and "interrupted" in err
    first = rows_of(out)
    assert 3 <= len(first) < total
    assert len(set(keys_of(first))) == len(first)
    proc = subprocess.run(
        argv, capture_output=True, text=True, timeout=PROCESS_TIMEOUT, env=_subprocess_env()
    )
    assert proc.returncode == 0, proc.stderr
    rows = rows_of(out)
    assert len(rows) == total and len(set(keys_of(rows))) == total
    assert rows[: len(first)] == first
    assert f"{len(first)} skipped" in proc.stderr
    for row in rows[::7]:
        check_row(row)
        want = expected_value(objs[row["id"]], row)
        assert row["value"] == pytest.approx(want, rel=BATCH_RTOL)


def test_external_dask_scheduler_and_worker(capsys, tmp_path):
    dask = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which("dask")
    assert dask, "the dask command comes with pip install 'icropt[batch]'"
    sched_file = tmp_path / "scheduler.json"
    common = ["--no-dashboard"]
    procs = [
        subprocess.Popen(
            [dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
             "--scheduler-file", str(sched_file), *common],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        )
    ]  # fmt: skip
    try:
        deadline = time.monotonic() + PROCESS_TIMEOUT
        while not (sched_file.exists() and sched_file.read_text().strip()):
            assert time.monotonic() < deadline
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        assert address.startswith("tcp://127.0.0.1:")
        procs.append(
            subprocess.Popen(
                [dask, "worker", address, "--nthreads", "1", "--host", "127.0.0.1", *common],
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            )
        )  # fmt: skip
        out = tmp_path / "out.jsonl"
        fc = write_feature_collection(tmp_path / "set.geojson", small_set())
        code, _, err = run(
            capsys, "batch", fc, "--half-angle", "15", "--no-certify", "--scheduler", address,
            "-o", out,
        )  # fmt: skip
        assert code == 0, err
        rows = rows_of(out)
        assert sorted(r["id"] for r in rows) == sorted(small_set())
        for row in rows:
            check_row(row)
            want = expected_value(small_set()[row["id"]], row)
            assert row["value"] == pytest.approx(want, rel=BATCH_RTOL, abs=0)
        # the scheduler file works as the address too
        out2 = tmp_path / "out2.jsonl"
        code, _, err = run(
            capsys, "batch", EXAMPLES / "rectangle.wkt", "--scheduler", sched_file, "-o", out2
        )
        assert code == 0, err
        assert rows_of(out2)[0]["value"] == pytest.approx(RECT_AREA_20, abs=1e-6)
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                p.kill()


def test_progress_bar_on_a_terminal(tmp_path):
    out = tmp_path / "out.jsonl"
    argv = ["batch", "example:rectangle", "--half-angle", "10,20", "--no-certify"]
    argv += ["--workers", "1", "-o", str(out)]
    code, stdout, err = run_in_terminal(argv)
    assert code == 0, err
    assert "batch:" in err and "row" in err and "/2 [" in err and stdout == ""
    assert len(rows_of(out)) == 2


def test_gripper_options_reach_the_rows(capsys, tmp_path):
    out = tmp_path / "out.jsonl"
    code, _, err = run(
        capsys, "batch", "example:rectangle", "--half-angle", "20", "--criterion", "square",
        "--max-width", "1.5", "--finger-radius", "0.01", "--no-certify", "--workers", 1, "-o", out,
    )  # fmt: skip
    assert code == 0, err
    (row,) = rows_of(out)
    check_row(row)
    assert (row["max_width"], row["finger_radius"]) == (1.5, 0.01)
    # only grasps across the 1-wide side fit an opening of 1.5: square tan(20 deg)
    assert row["value"] == pytest.approx(math.tan(math.radians(20)), rel=1e-7)
    code, _, err = run(capsys, "batch", "example:rectangle", "--max-width", "-2", "-o", out)
    assert code == 2 and "--max-width" in err and err.count("\n") == 1


def test_a_disagreeing_certificate_row_gives_status_5(capsys, tmp_path, monkeypatch):
    """A certificate that disagrees is a bug: its row is kept, and the status says so."""
    from icropt import batch
    from icropt.cli import EXIT_CERTIFICATE

    def rows(objects, half_angles=None, *, on_plan=None, **kwargs):
        common = {"source": "rectangle.wkt", "feature": None, "id": "rectangle",
                  "half_angle_deg": 20.0, "mu": math.tan(math.radians(20.0)),
                  "mode": "both", "certify": True}  # fmt: skip
        if on_plan is not None:
            on_plan(2, [])
        yield batch.BatchRecord(**common, criterion="area", error="Clarabel failed",
                                error_type="SolverError")  # fmt: skip
        yield batch.BatchRecord(**common, criterion="square", error="relative gap 0.5",
                                error_type="CertificateError")  # fmt: skip

    monkeypatch.setattr(batch, "solve_many", rows)
    out = tmp_path / "rows.jsonl"
    code, _, err = run(capsys, "batch", EXAMPLES / "rectangle.wkt", "--output", out, "--quiet")
    assert code == EXIT_CERTIFICATE == 5 != EXIT_ROW_ERRORS, err
    assert [r["error_type"] for r in rows_of(out)] == ["SolverError", "CertificateError"]
    assert "batch" in EXIT_STATUS[EXIT_CERTIFICATE] or "disagree" in EXIT_STATUS[EXIT_CERTIFICATE]
