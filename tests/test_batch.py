"""Tests of icropt.batch: solve_many on a real Dask LocalCluster, inputs, output scans,
task time limits and lost workers (the watchdog itself: test_watchdog.py)."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import ssl
import sys
import time

import numpy as np
import pytest
from support_batch import (
    BATCH_RTOL,
    BOWTIE,
    STOP_SLACK,
    answers_http,
    check_row,
    ellipse,
    expected_value,
    fake_server,
    listening_sockets,
    small_set,
    write_feature_collection,
)
from support_schema import assert_valid

import icropt
from icropt.batch import (
    JOBS_PER_TASK,
    BatchItem,
    BatchRecord,
    ParameterError,
    TaskTimeout,
    dask_client,
    read_objects,
    record_key,
    scan_output,
    solve_many,
)
from icropt.batch._cluster import _HTTP_PROBE_SECONDS, dashboard_address
from icropt.batch._task import _solve_one
from icropt.errors import InputWarning, ParseError

distributed = pytest.importorskip("distributed")

#: Seconds a failed connection may take beyond its timeout and the HTTP probe's.
CONNECT_SLACK = 5.0


@pytest.fixture(scope="module")
def client():
    """The batch's own local cluster: two worker processes of one thread, over TLS."""
    with dask_client(None, 2) as c:
        yield c


# ---------------------------------------------------------------- results


def test_values_equal_optimal_icr(client):
    objs = small_set()
    rows = list(
        solve_many(objs, [10, 25], criterion=["area", "square"], certify=False, client=client)
    )
    assert len(rows) == len(objs) * 2 * 2
    assert len({r.key for r in rows}) == len(rows)
    for r in rows:
        assert r.ok and isinstance(r.result, icropt.ICR)
        want = icropt.optimal_icr(
            objs[r.id], r.half_angle_deg, criterion=r.criterion, certify=False
        )
        assert r.value == pytest.approx(want.value, rel=BATCH_RTOL, abs=0)
        assert r.result.regions == want.regions
        assert r.feature == list(objs).index(r.id) and r.source is None


def test_mu_instead_of_half_angles(client):
    mus = [0.2, 0.5]
    rows = list(solve_many([icropt.shapes.rectangle()], mu=mus, certify=True, client=client))
    assert sorted(r.mu for r in rows) == mus
    for r in rows:
        assert r.half_angle_deg == pytest.approx(math.degrees(math.atan(r.mu)), rel=1e-15)
        want = icropt.optimal_icr(icropt.shapes.rectangle(), mu=r.mu).value
        assert r.value == pytest.approx(want, rel=BATCH_RTOL)
        assert r.result.certificate is not None and r.certify


def test_bad_objects_give_error_records_and_the_batch_goes_on(client):
    objs = {"rect": icropt.shapes.rectangle(), "bow": BOWTIE, "junk": "not a polygon"}
    rows = list(solve_many(objs, 20, criterion=["area", "square"], client=client))
    by = {(r.id, r.criterion): r for r in rows}
    assert len(by) == 6
    assert by["rect", "area"].ok and by["rect", "square"].ok
    for crit in ("area", "square"):
        assert by["bow", crit].error_type == "SelfIntersectionError"
        assert "object 1: ring 0 self-intersects" in by["bow", crit].error
        assert by["junk", crit].error_type == "ParseError"
        assert by["junk", crit].result is None and by["junk", crit].value is None


def test_record_to_dict_is_the_json_line(client):
    (row,) = solve_many({"r": icropt.shapes.rectangle()}, 20, certify=False, client=client)
    d = row.to_dict()
    assert json.loads(json.dumps(d, allow_nan=False)) == d
    assert_valid(d, "batch-line")
    assert d["value"] == row.value and d["kind"] == "squeeze"
    assert d["regions"] == [reg.to_dict() for reg in row.result.regions]
    assert record_key(d) == row.key == (None, 0, "area", 20.0, d["mu"], "both", False, None, None)
    with pytest.raises(KeyError):
        record_key({k: v for k, v in d.items() if k != "mode"})


def test_skip_and_on_plan(client):
    objs = {"rect": icropt.shapes.rectangle(), "a": icropt.shapes.letter_a()}
    first = list(solve_many(objs, [10, 20], certify=False, client=client))
    skip = {r.key for r in first if r.id == "rect"}
    planned = []
    rest = list(
        solve_many(
            objs,
            [10, 20],
            certify=False,
            client=client,
            skip=skip,
            on_plan=lambda n, s: planned.append((n, len(s))),
        )
    )
    assert sorted(r.id for r in rest) == ["a", "a"]
    assert planned == [(2, 2), (2, 0)]


def test_window_bounds_what_the_client_reads(client):
    consumed = []

    def objects(n):
        for k in range(n):
            consumed.append(k)
            yield icropt.shapes.rectangle()

    # one friction: a task takes JOBS_PER_TASK small objects
    n_objects = 6 * JOBS_PER_TASK
    it = solve_many(objects(n_objects), 20, certify=False, client=client, window=2)
    lag = [len(consumed) - n for n, _ in enumerate(it, start=1)]
    assert len(lag) == n_objects
    assert max(lag) <= 3 * JOBS_PER_TASK
    # many frictions: a task per object
    consumed.clear()
    it = solve_many(objects(12), list(range(5, 45, 5)), certify=False, client=client, window=2)
    lag = [len(consumed) - n // 8 for n, _ in enumerate(it)]
    assert len(lag) == 12 * 8 and max(lag) <= 3


def test_closing_early_cancels_the_rest(client):
    it = solve_many([ellipse(400)] * 6, [10, 20], certify=False, client=client, window=4)
    next(it)
    it.close()
    deadline = time.monotonic() + 10
    while client.processing() and any(client.processing().values()):
        assert time.monotonic() < deadline, client.processing()
        time.sleep(0.05)


# ---------------------------------------------------------------- faults


def test_task_timeout_gives_error_rows_and_stops_the_solve(client):
    limit = 0.3
    objs = {"slow": ellipse(3000), "rect": icropt.shapes.rectangle()}
    rows = list(
        solve_many(
            objs, 20, criterion=["area", "square"], certify=False, client=client, task_timeout=limit
        )
    )
    by = {(r.id, r.criterion): r for r in rows}
    assert by["rect", "area"].ok and by["rect", "square"].ok
    for crit in ("area", "square"):
        r = by["slow", crit]
        assert r.error_type == "TaskTimeout" and "0.3 s" in r.error
        # the solve stopped (its thread left it) right after the limit
        assert limit <= r.timings["worker"] < limit + STOP_SLACK


def test_killed_worker_loses_nothing():
    objs = {f"e{k}": ellipse(300 + 20 * k) for k in range(6)}
    with dask_client(None, 2) as c:
        pids = list(c.run(os.getpid).values())
        rows = []
        for r in solve_many(objs, [10, 20, 30], certify=False, client=c, window=4):
            rows.append(r)
            if len(rows) == 2:
                os.kill(pids[0], signal.SIGKILL)
    assert len(rows) == 18 and len({r.key for r in rows}) == 18
    assert all(r.ok for r in rows), [r.error for r in rows if not r.ok]
    for r in rows[::5]:
        want = icropt.optimal_icr(objs[r.id], r.half_angle_deg, certify=False).value
        assert r.value == pytest.approx(want, rel=BATCH_RTOL)


def test_a_row_over_its_limit_is_a_timeout_even_when_the_raise_is_swallowed(monkeypatch):
    """The watchdog's raise can land where Python swallows it (a garbage-collector callback,
    a ``__del__``): the elapsed time decides, not whether the raise arrived."""
    import icropt.api

    limit, slow = 0.5, 0.8
    real = icropt.api.optimal_icr

    def swallowing(obj, *args, criterion="area", **kwargs):
        t0 = time.perf_counter()
        while criterion == "square" and time.perf_counter() - t0 < slow:
            try:
                while time.perf_counter() - t0 < slow:
                    pass
            except TaskTimeout:
                pass  # as a gc callback does
        while True:
            try:
                return real(obj, *args, criterion=criterion, **kwargs)
            except TaskTimeout:
                pass

    monkeypatch.setattr(icropt.api, "optimal_icr", swallowing)
    rect = icropt.shapes.rectangle()
    entries, seconds = _solve_one(rect, 20.0, None, ("area", "square"), "both", False, limit)
    by = {c: (res, etype) for c, res, etype, _ in entries}
    assert by["area"][0] is not None and by["area"][1] is None  # done within the limit
    assert by["square"] == (None, "TaskTimeout") and seconds >= slow


def test_a_tiny_task_timeout_makes_every_row_a_timeout(client):
    objs = {**small_set(), "rect": icropt.shapes.rectangle()}
    rows = list(
        solve_many(
            objs, [10, 20, 30], criterion=["area", "square"], certify=False, client=client,
            task_timeout=1e-9,
        )
    )  # fmt: skip
    assert len(rows) == len(objs) * 3 * 2
    assert {r.error_type for r in rows} == {"TaskTimeout"}
    assert all(r.result is None and "1e-09 s" in r.error for r in rows)


# ---------------------------------------------------------------- parameters


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"half_angles": 10, "mu": 0.2}, ["half_angles or mu"]),
        ({"half_angles": []}, ["empty"]),
        ({"half_angles": [10, 95]}, ["half_angles", "[0, 90)"]),
        ({"mu": -1}, ["mu", ">= 0"]),
        ({"criterion": "volume"}, ["criterion", "volume"]),
        ({"criterion": []}, ["criterion"]),
        ({"mode": "pinch"}, ["mode"]),
        ({"certify": "yes"}, ["certify"]),
        ({"task_timeout": 0}, ["task_timeout"]),
        ({"task_timeout": float("inf")}, ["task_timeout"]),
        ({"task_timeout": 1e308}, ["task_timeout", "at most"]),
        ({"workers": 10**6}, ["workers", "at most", "memory"]),
        ({"window": 0}, ["window"]),
        ({"retries": -1}, ["retries"]),
        ({"workers": 1.5}, ["workers"]),
    ],
)
def test_bad_parameters_are_refused_before_anything_runs(kwargs, words):
    with pytest.raises(ParameterError) as e:
        solve_many([icropt.shapes.rectangle()], **kwargs)
    for w in words:
        assert w in str(e.value)


def test_objects_must_be_an_iterable():
    with pytest.raises(ParameterError, match="iterable"):
        solve_many("POLYGON ((0 0, 1 0, 1 1, 0 0))")


# ---------------------------------------------------------------- reading inputs


def test_read_objects_walks_directories_globs_and_feature_collections(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "r.wkt").write_text(icropt.shapes.rectangle().wkt)
    (tmp_path / "bow.wkt").write_text(BOWTIE)
    (tmp_path / "notes.txt").write_text("not an input")
    (tmp_path / ".hidden.wkt").write_text(BOWTIE)
    named = {
        "type": "Feature",
        "properties": {"name": "tri"},
        "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [1, 0], [0, 1], [0, 0]]]},
    }
    line = {
        "type": "Feature",
        "properties": {},
        "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]},
    }
    write_feature_collection(
        tmp_path / "fc.geojson", {"rect": icropt.shapes.rectangle()}, [named, line]
    )
    with pytest.warns(
        InputWarning,
        match=r"skipped 1 file of another format \('.*notes.txt'\) "
        r"and 1 hidden file or folder; from a directory batch reads \.wkt",
    ):
        items = list(read_objects([tmp_path]))
    got = [(os.path.relpath(i.source, tmp_path), i.feature, i.id, i.error_type) for i in items]
    assert got == [
        ("bow.wkt", None, None, "SelfIntersectionError"),
        ("fc.geojson", 0, "rect", None),
        ("fc.geojson", 1, "tri", None),
        ("fc.geojson", 2, None, "NotPolygonalError"),
        ("sub/r.wkt", None, None, None),
    ]
    assert "feature 2" in items[3].error and "fc.geojson" in items[3].error
    assert all(isinstance(i, BatchItem) for i in items)
    globbed = list(read_objects([str(tmp_path / "**" / "*.wkt")]))
    assert [os.path.basename(i.source) for i in globbed] == ["bow.wkt", "r.wkt"]


@pytest.mark.parametrize(
    "name, words",
    [
        ("missing.wkt", ["no such file"]),
        ("*.nothing", ["no file matches"]),
        ("empty", ["no input"]),
    ],
)
def test_read_objects_refuses_missing_inputs_at_once(tmp_path, name, words):
    (tmp_path / "empty").mkdir()
    with pytest.raises(ParseError) as e:
        read_objects([str(tmp_path / name)])  # at once, not when iterated
    for w in words:
        assert w in str(e.value)


def test_empty_feature_collection_is_an_error_item(tmp_path):
    p = write_feature_collection(tmp_path / "none.geojson", {})
    (item,) = read_objects([p])
    assert item.geometry is None and "no features" in item.error


def test_every_format_is_read_as_solve_reads_it(tmp_path):
    # masks, SVG and the rest used to be skipped without a word, and a mask's value
    # came out in px^2: batch had none of the reader options
    from support_images import photo, rotated_plate, write_photo

    poly = rotated_plate(12)
    write_photo(tmp_path / "plate.png", photo(poly, 0.2, seed=1))
    (tmp_path / "a.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg"><rect width="2" height="1"/></svg>'
    )
    (tmp_path / "r.wkt").write_text(icropt.shapes.rectangle().wkt)
    items = {os.path.basename(i.source): i for i in read_objects([tmp_path], pixel_size=0.2)}
    assert sorted(items) == ["a.svg", "plate.png", "r.wkt"]
    assert all(i.error is None for i in items.values()), items
    plate = items["plate.png"].geometry
    assert plate.area == pytest.approx(poly.area, rel=0.01)  # mm^2: --pixel-size reached it
    assert items["a.svg"].geometry.area == pytest.approx(2.0)
    with pytest.raises(ParameterError, match="unknown reader option 'pixel'"):
        read_objects([tmp_path], pixel=0.2)


def test_inputs_are_as_strict_as_solve_s(tmp_path, monkeypatch):
    (tmp_path / "dup.json").write_text('{"exterior": [[0, 0], [1, 0], [1, 1]], "exterior": []}')
    (tmp_path / "huge.json").write_text("[[0, 0], [1, 0], [" + "1" * 4300 + ", 1]]")
    os.symlink("/dev/zero", tmp_path / "zero.json")
    items = {os.path.basename(i.source): i for i in read_objects([tmp_path])}
    assert "duplicate key 'exterior'" in items["dup.json"].error
    assert items["huge.json"].error_type == "NonFiniteError"
    assert "a 4300-digit integer" in items["huge.json"].error
    assert "zero.json': not a text file (NUL byte at offset 0)" in items["zero.json"].error
    with open("/dev/zero", "rb") as zero:
        monkeypatch.setattr(sys, "stdin", type("Stdin", (), {"buffer": zero})())
        (item,) = read_objects(["-"])
    assert "cannot read standard input: not a text file" in item.error


def test_examples_are_never_files(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "example:star").write_text(BOWTIE)
    (item,) = read_objects(["example:star"])
    assert item.error is None and item.geometry.equals(icropt.shapes.example("star"))


# ---------------------------------------------------------------- output scans


def _row(**kw):
    rec = BatchRecord(
        source="s.wkt",
        feature=None,
        id=None,
        criterion="area",
        half_angle_deg=20.0,
        mu=float(np.tan(np.deg2rad(20.0))),
        mode="both",
        certify=False,
        error="x",
        error_type="ParseError",
    )
    d = rec.to_dict()
    d.update(kw)
    return json.dumps(d) + "\n"


def test_scan_output_drops_a_truncated_last_line(tmp_path):
    p = tmp_path / "out.jsonl"
    assert scan_output(p).keys == {}
    good = _row() + _row(criterion="square", error=None, error_type=None)
    p.write_text(good + _row(half_angle_deg=10.0)[:40])
    scan = scan_output(p)
    assert len(scan.keys) == 2 and scan.valid_bytes == len(good.encode()) and scan.dropped == 40
    assert sorted(scan.keys.values()) == [False, True]


@pytest.mark.parametrize(
    "text, words",
    [
        ("hello\n", ["line 1", "not a row"]),
        ("[1, 2]\n", ["line 1"]),
        (_row() + json.dumps({"schema_version": "1.0"}) + "\n", ["line 2", "source"]),
        (_row(schema_version="2.0"), ["schema_version"]),
    ],
)
def test_scan_output_refuses_other_files(tmp_path, text, words):
    p = tmp_path / "out.jsonl"
    p.write_text(text)
    with pytest.raises(ParseError) as e:
        scan_output(p)
    for w in words:
        assert w in str(e.value)


def test_gripper_options_reach_every_row_and_its_key(client):
    objs = {"rect": icropt.shapes.rectangle(), "a": icropt.shapes.letter_a()}
    rows = list(
        solve_many(
            objs, [10, 20], criterion=["area", "square"], certify=False, client=client,
            max_width=1.5, finger_radius=0.05,
        )
    )  # fmt: skip
    assert len(rows) == 8 and all(r.ok for r in rows)
    for r in rows:
        d = r.to_dict()
        check_row(json.loads(json.dumps(d)))
        assert (d["max_width"], d["finger_radius"]) == (1.5, 0.05)
        geometry = objs[r.id]
        assert r.value == pytest.approx(expected_value(geometry, d), rel=BATCH_RTOL)
    # the rectangle: only grasps across its 1-wide side fit an opening of 1.5
    rect = {(r.criterion, r.half_angle_deg): r.value for r in rows if r.id == "rect"}
    assert rect["square", 20.0] == pytest.approx(np.tan(np.deg2rad(20)), rel=1e-7)
    # a row without the options is another row: resuming does not skip it
    plain = list(solve_many({"rect": objs["rect"]}, [10], certify=False, client=client))
    assert plain[0].key not in {r.key for r in rows}
    assert "max_width" not in plain[0].to_dict()


def test_bad_gripper_options_are_refused_before_anything_runs():
    for kw, word in (({"max_width": 0}, "max_width"), ({"finger_radius": -1}, "finger_radius")):
        with pytest.raises(ParameterError, match=word):
            solve_many([icropt.shapes.rectangle()], 20, **kw)


# ---------------------------------------------------------------- three fingers


def test_three_finger_rows(client):
    from support_three_finger import lp_force_closure, plane_force_closure, triples

    objs = {"rect": icropt.shapes.rectangle(), "hole": icropt.shapes.letter_a(), "bow": BOWTIE}
    rows = list(solve_many(objs, [20, 30], fingers=3, time_limit=0.3, client=client))
    assert len(rows) == 6 and len({r.key for r in rows}) == 6
    for r in rows:
        d = r.to_dict()
        assert_valid(json.loads(json.dumps(d, allow_nan=False)), "batch-line")
        assert d["fingers"] == 3 and d["criterion"] == "cube" and d["mode"] is None
        assert (d["gap_tol"], d["time_limit"], d["min_separation"]) == (0.02, 0.3, 0.0)
        assert r.key == record_key(d) and r.key[-4:] == (3, 0.02, 0.3, 0.0)
        if r.id == "bow":
            assert r.error_type == "SelfIntersectionError" and d["lower"] is None
            continue
        res = r.result
        assert r.ok and isinstance(res, icropt.ThreeFingerICR)
        assert d["value"] == d["lower"] == res.lower and 0 < res.lower <= res.upper
        assert d["status"] == res.status and d["regions"] == [g.to_dict() for g in res.regions]
        assert icropt.three_finger.check_certificate(res)
        pts, nrm = triples(res, n=3)
        alpha = np.deg2rad(r.half_angle_deg)
        assert plane_force_closure(pts, nrm, alpha).all()
        pick = np.random.default_rng(23).choice(len(pts), min(100, len(pts)), replace=False)
        assert all(lp_force_closure(pts[k], nrm[k], alpha) for k in pick)  # scipy's HiGHS
    # two fingers on the same objects are other rows
    two = list(solve_many({"rect": objs["rect"]}, [20], criterion="square", certify=False,
                          client=client))  # fmt: skip
    assert two[0].key not in {r.key for r in rows} and "fingers" not in two[0].to_dict()


def test_three_finger_skip_and_options(client):
    rect = {"rect": icropt.shapes.rectangle()}
    kw = dict(fingers=3, time_limit=0.2, min_separation=0.1, finger_radius=0.02, client=client)
    (first,) = solve_many(rect, 20, **kw)
    assert first.ok and first.finger_radius == 0.02 and first.result.min_separation == 0.1
    assert list(solve_many(rect, 20, skip={first.key}, **kw)) == []
    (other,) = solve_many(rect, 20, skip={first.key}, **{**kw, "time_limit": 0.25})
    assert other.key != first.key


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"fingers": 4}, ["fingers", "2 or 3"]),
        ({"fingers": True}, ["fingers"]),
        ({"fingers": 3, "criterion": "area"}, ["criterion", "cube", "fingers=3"]),
        ({"criterion": "cube"}, ["criterion", "area"]),
        ({"fingers": 3, "mode": "squeeze"}, ["mode", "two fingers"]),
        ({"fingers": 3, "certify": False}, ["certify", "two fingers"]),
        ({"fingers": 3, "max_width": 1.0}, ["max_width", "two fingers"]),
        ({"fingers": 3, "gap_tol": 1.5}, ["gap_tol", "(0, 1)"]),
        ({"fingers": 3, "time_limit": 0}, ["time_limit"]),
        ({"fingers": 3, "min_separation": -1}, ["min_separation"]),
        ({"gap_tol": 0.1}, ["gap_tol", "fingers=3"]),
        ({"time_limit": 1.0}, ["time_limit", "fingers=3"]),
    ],
)
def test_bad_three_finger_parameters_are_refused_before_anything_runs(kwargs, words):
    with pytest.raises(ParameterError) as e:
        solve_many([icropt.shapes.rectangle()], **kwargs)
    for w in words:
        assert w in str(e.value)


# ---------------------------------------------------------------- the cluster and connections


def test_the_local_cluster_listens_on_loopback_over_tls_without_http(client):
    assert client.scheduler.address.startswith("tls://127.0.0.1:")
    assert all(a.startswith("tls://127.0.0.1:") for a in client.nthreads())
    assert client.dashboard_link == ""
    sockets = listening_sockets(os.getpid())
    assert sockets and all(ip == "127.0.0.1" for _, ip, _ in sockets), sockets
    port = int(client.scheduler.address.rsplit(":", 1)[1])
    assert answers_http(port) == b""
    # a client with credentials of its own, trusting any server, is refused by the scheduler
    ctx = distributed.Security.temporary().get_connection_args("client")["ssl_context"]
    ctx.verify_mode = ssl.CERT_NONE
    with socket.create_connection(("127.0.0.1", port), timeout=5) as raw:
        with pytest.raises(ssl.SSLError, match="(?i)alert"):
            with ctx.wrap_socket(raw) as tls:
                tls.recv(8)


def test_a_dashboard_only_on_request_and_on_loopback():
    with dask_client(None, 1, dashboard="127.0.0.1:0") as c:
        url = c.dashboard_link
        assert url.startswith("http://127.0.0.1:") and url.endswith("/status")
        port = int(url.split(":")[2].split("/")[0])
        assert answers_http(port).startswith(b"HTTP/1.1 200")
        assert all(ip == "127.0.0.1" for _, ip, _ in listening_sockets(os.getpid()))


@pytest.mark.parametrize(
    "given, address",
    [
        (True, "127.0.0.1:8787"),
        ("9000", "127.0.0.1:9000"),
        (":9000", "127.0.0.1:9000"),
        ("0.0.0.0:9000", "0.0.0.0:9000"),
        ("[::1]:9000", "[::1]:9000"),
        ("localhost:0", "localhost:0"),
    ],
)
def test_dashboard_addresses(given, address):
    assert dashboard_address(given) == address


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"connect_timeout": 0}, ["connect_timeout", "> 0"]),
        ({"connect_timeout": float("inf")}, ["connect_timeout"]),
        ({"security": "tls"}, ["security", "distributed.Security"]),
        ({"security": "temporary"}, ["security", "local cluster"]),
        ({"client": "tcp://127.0.0.1:1", "dashboard": True}, ["dashboard", "local cluster"]),
        ({"dashboard": "parts/"}, ["dashboard", "HOST:PORT"]),
        ({"dashboard": "127.0.0.1:99999"}, ["dashboard", "0..65535"]),
        ({"workers": 10**6}, ["workers", "at most", "memory"]),
    ],
)
def test_bad_cluster_options_are_refused_before_anything_starts(kwargs, words):
    if kwargs.get("security") == "temporary":
        kwargs = {**kwargs, "security": distributed.Security()}
    with pytest.raises(ParameterError) as e:
        with dask_client(**kwargs):
            pass
    for w in words:
        assert w in str(e.value)


@pytest.mark.parametrize(
    "kind, words",
    [
        ("ssh", ["greeted with 'SSH-2.0-OpenSSH_9.2p1 Debian-2'"]),
        ("http", ["an HTTP server answered", "404"]),
        ("silent", ["no Dask greeting within 0.5 s", "tls://"]),
        ("closing", ["closed the connection"]),
    ],
)
def test_a_server_that_is_not_a_dask_scheduler_is_named_in_bounded_time(kind, words):
    timeout = 0.5
    with fake_server(kind) as port:
        t0 = time.monotonic()
        with pytest.raises(ParameterError) as e:
            with dask_client(f"tcp://127.0.0.1:{port}", connect_timeout=timeout):
                pass
        assert time.monotonic() - t0 < timeout + _HTTP_PROBE_SECONDS + CONNECT_SLACK
    message = str(e.value)
    assert message.startswith(f"cannot connect to the Dask scheduler at 'tcp://127.0.0.1:{port}'")
    assert "\n" not in message
    for w in words:
        assert w in message
