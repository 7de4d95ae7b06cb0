"""Tests of ``icropt batch``: JSON lines, exit statuses, resume, Ctrl-C, real ``dask
scheduler`` / ``dask worker`` pairs (plain and TLS), the output's lock, and a second client
in another process that tries to get into a running batch."""

from __future__ import annotations

import contextlib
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
    answers_http,
    check_row,
    ellipse,
    expected_value,
    fake_server,
    free_port,
    listening_sockets,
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
        (["{rect}", "--task-timeout", "1e308"], ["--task-timeout", "at most 1e+06"]),
        (["{rect}", "--workers", "100000"], ["--workers must be at most", "memory"]),
        (["{rect}", "--connect-timeout", "5"], ["--connect-timeout", "--scheduler"]),
        (["{rect}", "--tls-cert", "{rect}"], ["--tls-cert", "--scheduler"]),
        (["{rect}", "--scheduler", "s:1", "--dashboard"], ["--dashboard", "its own"]),
        (["{rect}", "--scheduler", "s:1", "--tls-cert", "{rect}"], ["--tls-ca-file", "together"]),
        (
            ["{rect}", "--scheduler", "s:1", "--tls-ca-file", "{missing}", "--tls-cert", "{rect}"],
            ["--tls-ca-file", "no such readable file"],
        ),
        (["{rect}", "--dashboard", "{rect}"], ["--dashboard", "HOST:PORT", "after the inputs"]),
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


@pytest.mark.parametrize(
    "what", ["directory", "missing-dir", "other-file", "device", "pipe", "binary-file"]
)
def test_bad_output_files_are_refused_at_once(capsys, tmp_path, monkeypatch, what):
    from icropt import batch

    out = {"directory": tmp_path, "missing-dir": tmp_path / "no" / "o.jsonl"}.get(what)
    if what == "device":
        out = Path("/dev/full")
    if what == "other-file":
        out = tmp_path / "notes.jsonl"
        out.write_text("my notes\n")
    if what == "pipe":
        out = tmp_path / "fifo.jsonl"
        os.mkfifo(out)
    if what == "binary-file":
        out = tmp_path / "huge.jsonl"
        out.write_bytes(b"\xff" * (batch.MAX_ROW_BYTES + 10))
    # refused before any cluster starts (a hang or a runaway read would fail the test)
    monkeypatch.setattr(batch, "dask_client", lambda *a, **k: pytest.fail("a cluster started"))
    code, _, err = run(capsys, "batch", EXAMPLES / "rectangle.wkt", "-o", out)
    assert code == 2 and err.startswith("icropt: error: ") and err.count("\n") == 1, err
    assert str(out) in err or repr(str(out)) in err
    kind = {"device": "a character device", "pipe": "a named pipe", "directory": "a directory"}
    if what in kind:
        assert f"is {kind[what]}, not a regular file" in err and "- for standard output" in err
    if what == "other-file":
        assert out.read_text() == "my notes\n" and "line 1" in err
    if what == "binary-file":
        assert "longer than" in err


def test_rows_to_standard_output_and_a_dashboard_on_request(capsys):
    argv = ["batch", "example:rectangle", "--half-angle", "10,20", "--no-certify"]
    code, stdout, err = run(capsys, *argv, "--workers", 1, "--dashboard", "127.0.0.1:0", "-o", "-")
    assert code == 0, err
    rows = [json.loads(line) for line in stdout.splitlines()]
    assert sorted(r["half_angle_deg"] for r in rows) == [10.0, 20.0]
    for row in rows:
        check_row(row)
    assert "rows in standard output" in err
    (line,) = [ln for ln in err.splitlines() if "dashboard" in ln]
    assert line.startswith("icropt: dashboard at http://127.0.0.1:") and line.endswith("/status")


def test_a_failed_start_leaves_no_output_file(capsys, tmp_path):
    out = tmp_path / "o.jsonl"
    code, _, err = run(capsys, "batch", "example:rectangle", "--scheduler",
                       f"127.0.0.1:{free_port()}", "-o", out)  # fmt: skip
    assert code == 2 and "connection refused" in err and err.count("\n") == 1, err
    assert not out.exists()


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


def _pem_pair(folder: Path, name: str) -> tuple[Path, Path]:
    """A self-signed certificate and its key (as ``distributed.Security.temporary()``)."""
    import distributed

    sec = distributed.Security.temporary()
    cert, key = folder / f"{name}.pem", folder / f"{name}.key"
    cert.write_text(sec.tls_ca_file)
    key.write_text(sec.tls_client_key)
    return cert, key


def _wait_for_file(path: Path) -> dict:
    deadline = time.monotonic() + PROCESS_TIMEOUT
    while not (path.exists() and path.read_text().strip()):
        assert time.monotonic() < deadline, f"no {path.name}"
        time.sleep(0.1)
    return json.loads(path.read_text())


def test_external_dask_schedulers_and_workers_plain_and_tls(capsys, tmp_path):
    dask = shutil.which("dask", path=os.path.dirname(sys.executable)) or shutil.which("dask")
    assert dask, "the dask command comes with pip install 'icropt[batch]'"
    cert, key = _pem_pair(tmp_path, "cluster")
    other_cert, other_key = _pem_pair(tmp_path, "other")
    tls = ["--tls-ca-file", cert, "--tls-cert", cert, "--tls-key", key]
    files = {"plain": tmp_path / "plain.json", "tls": tmp_path / "tls.json"}
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    start = [dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard"]
    procs = [
        subprocess.Popen([*start, "--scheduler-file", files["plain"]], **quiet),
        subprocess.Popen(
            [*start, "--scheduler-file", files["tls"], "--protocol", "tls", *tls], **quiet
        ),
    ]
    try:
        plain = _wait_for_file(files["plain"])["address"]
        secure = _wait_for_file(files["tls"])["address"]
        assert plain.startswith("tcp://127.0.0.1:") and secure.startswith("tls://127.0.0.1:")
        work = [dask, "worker", "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard"]
        procs.append(subprocess.Popen([*work, plain], **quiet))
        procs.append(subprocess.Popen([*work, secure, *tls], **quiet))
        fc = write_feature_collection(tmp_path / "set.geojson", small_set())
        for n, where in enumerate(
            [["--scheduler", plain], ["--scheduler", files["plain"]], ["--scheduler", secure, *tls]]
        ):
            out = tmp_path / f"out{n}.jsonl"
            code, _, err = run(
                capsys, "batch", fc, "--half-angle", "15", "--no-certify", *where, "-o", out
            )
            assert code == 0, err
            rows = rows_of(out)
            assert sorted(r["id"] for r in rows) == sorted(small_set())
            for row in rows:
                check_row(row)
                want = expected_value(small_set()[row["id"]], row)
                assert row["value"] == pytest.approx(want, rel=BATCH_RTOL, abs=0)
        # dask's own configuration gives the TLS settings to a scheduler file
        import dask

        settings = {"ca-file": str(cert), "client.cert": str(cert), "client.key": str(key)}
        out = tmp_path / "conf.jsonl"
        with dask.config.set({f"distributed.comm.tls.{k}": v for k, v in settings.items()}):
            code, _, err = run(capsys, "batch", EXAMPLES / "rectangle.wkt", "--scheduler",
                               files["tls"], "-o", out)  # fmt: skip
        assert code == 0, err
        assert rows_of(out)[0]["value"] == pytest.approx(RECT_AREA_20, abs=1e-6)
        # what goes wrong is said in one line
        others = ["--tls-ca-file", other_cert, "--tls-cert", other_cert, "--tls-key", other_key]
        wrong_client = ["--tls-ca-file", cert, "--tls-cert", other_cert, "--tls-key", other_key]
        for where, words in [
            ([secure], "needs the cluster's TLS settings"),
            ([secure, *others], "its TLS certificate is not signed by the CA given"),
            ([secure, *wrong_client], "it refused this client's TLS certificate"),
            ([secure.replace("tls://", "tcp://")], "no Dask greeting within 1 s"),
            ([plain.replace("tcp://", "tls://"), *tls], "a Dask scheduler without TLS answered"),
        ]:
            code, _, err = run(capsys, "batch", EXAMPLES / "rectangle.wkt", "--scheduler", *where,
                               "--connect-timeout", 1, "-o", tmp_path / "bad.jsonl")  # fmt: skip
            assert code == 2 and err.count("\n") == 1 and words in err, err
            assert not (tmp_path / "bad.jsonl").exists()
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
    monkeypatch.setattr(batch, "dask_client", lambda *a, **k: contextlib.nullcontext())
    out = tmp_path / "rows.jsonl"
    code, _, err = run(capsys, "batch", EXAMPLES / "rectangle.wkt", "--output", out, "--quiet")
    assert code == EXIT_CERTIFICATE == 5 != EXIT_ROW_ERRORS, err
    assert [r["error_type"] for r in rows_of(out)] == ["SolverError", "CertificateError"]
    assert "batch" in EXIT_STATUS[EXIT_CERTIFICATE] or "disagree" in EXIT_STATUS[EXIT_CERTIFICATE]


# ---------------------------------------------------------------- security and clear failures

#: A second client in another process: tries every port given, plain and with TLS
#: credentials of its own, to run a function in the batch's scheduler process.
INTRUDER = r"""
import asyncio, json, os, sys
import distributed

def intrude(path):
    with open(path, "w") as fh:
        fh.write(f"ran as uid {os.getuid()}\n")
    return "ran"

async def attempt(address, security):
    try:
        async with distributed.Client(
            address, security=security, asynchronous=True, timeout=2
        ) as c:
            return await c.run_on_scheduler(intrude, sys.argv[1])
    except Exception as e:
        return f"refused ({type(e).__name__})"

async def main():
    own = distributed.Security.temporary()
    ports = sys.argv[2:]
    tries = [attempt(f"tcp://127.0.0.1:{p}", None) for p in ports]
    tries += [attempt(f"tls://127.0.0.1:{p}", own) for p in ports]
    print(json.dumps(await asyncio.gather(*tries)), flush=True)

asyncio.run(main())
os._exit(0)  # no finalizers of refused clients
"""


def test_a_running_batch_refuses_other_clients_and_other_batches(capsys, tmp_path, monkeypatch):
    from icropt import batch

    # small tasks (rows arrive soon), enough of them to run while it is probed
    objs = {f"e{k}": icropt.load_geometry(ellipse(300 + k)) for k in range(300)}
    fc = write_feature_collection(tmp_path / "ellipses.geojson", objs)
    out = tmp_path / "out.jsonl"
    argv = ["batch", str(fc), "--half-angle", "10,20", "--no-certify", "--workers", "2"]
    proc = subprocess.Popen(
        [sys.executable, "-m", "icropt", *argv, "-o", str(out)],
        stderr=subprocess.PIPE, text=True, start_new_session=True, env=_subprocess_env(),
    )  # fmt: skip
    try:
        deadline = time.monotonic() + PROCESS_TIMEOUT
        while not (out.exists() and out.read_text().count("\n") >= 1):  # the cluster is up
            assert proc.poll() is None and time.monotonic() < deadline
            time.sleep(0.05)
        sockets = listening_sockets(proc.pid)
        ports = sorted({port for _, _, port in sockets})
        assert len({pid for pid, _, _ in sockets}) == 3  # the client and two workers

        # a real second client, in another process, cannot connect or run anything
        marker = tmp_path / "intruded"
        attack = subprocess.run(
            [sys.executable, "-c", INTRUDER, str(marker), *map(str, ports)],
            capture_output=True, text=True, timeout=PROCESS_TIMEOUT,
        )  # fmt: skip
        results = json.loads(attack.stdout)
        assert not marker.exists(), marker.read_text()
        assert len(results) == 2 * len(ports) and all(r.startswith("refused") for r in results)

        # every socket is on loopback, and none is an HTTP server
        assert all(ip in ("127.0.0.1", "::1") for _, ip, _ in sockets), sockets
        for port in ports:
            assert not answers_http(port).startswith(b"HTTP/"), port

        # a second batch on the same output refuses at once, naming the first
        monkeypatch.setattr(batch, "dask_client", lambda *a, **k: pytest.fail("it started"))
        code, _, err = run(capsys, *argv, "-o", out)
        assert code == 2 and err.count("\n") == 1, err
        assert f"being written by another process (PID {proc.pid}: icropt batch " in err
        assert proc.poll() is None  # all the while the batch ran
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.communicate(timeout=PROCESS_TIMEOUT)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
    rows = rows_of(out)
    assert len(set(keys_of(rows))) == len(rows)


def test_bad_schedulers_fail_in_one_line_each_without_waiting(tmp_path):
    not_json = tmp_path / "scheduler.json"
    not_json.write_text("not JSON\n")
    no_address = tmp_path / "other.json"
    no_address.write_text('{"type": "Scheduler"}\n')
    out = tmp_path / "o.jsonl"
    with fake_server("ssh") as ssh, fake_server("http") as web, fake_server("silent") as silent:
        cases = {
            f"tcp://127.0.0.1:{ssh}": "greeted with 'SSH-2.0-OpenSSH_9.2p1 Debian-2'",
            f"tcp://127.0.0.1:{web}": "an HTTP server answered ('HTTP/1.0 404",
            f"127.0.0.1:{silent}": "no Dask greeting within 1 s (--connect-timeout)",
            f"127.0.0.1:{free_port()}": "(connection refused)",
            "tcp://127.0.0.1:notaport": "the port 'notaport' is not a number",
            "tcp://[::1": "needs its closing ']'",
            "ucx://127.0.0.1:1": "not ucx://",
            str(not_json): "it is not JSON",
            str(no_address): "no 'address' in it",
            str(tmp_path / "missing.json"): "no such file",
        }
        code = (
            "import sys\nfrom icropt.cli import main\n"
            "for address in sys.argv[3:]:\n"
            "    main(['batch', sys.argv[1], '--scheduler', address, '--connect-timeout', '1',"
            " '-o', sys.argv[2]])\n"
        )
        t0 = time.monotonic()
        proc = subprocess.run(
            [sys.executable, "-c", code, str(EXAMPLES / "rectangle.wkt"), str(out), *cases],
            capture_output=True, text=True, timeout=PROCESS_TIMEOUT,
        )  # fmt: skip
        seconds = time.monotonic() - t0
    lines = proc.stderr.splitlines()
    assert len(lines) == len(cases), proc.stderr
    for line, (address, words) in zip(lines, cases.items(), strict=True):
        assert line.startswith("icropt: error: ") and words in line, line
        assert address in line
    assert "Traceback" not in proc.stderr and "Exception ignored" not in proc.stderr
    assert not out.exists()
    # one silent server of 1 s plus its HTTP probe: nothing like distributed's own waits
    assert seconds < PROCESS_TIMEOUT / 2
