"""Shared helpers of the batch tests: inputs written to disk, a row checker, servers that
are not Dask schedulers and the sockets of a process tree."""

from __future__ import annotations

import contextlib
import http.server
import json
import math
import socket
import threading
from pathlib import Path

import numpy as np
from shapely.geometry import mapping
from support_schema import assert_valid

import icropt
from icropt import shapes
from icropt.results import SCHEMA_VERSION

#: Seconds a stopped task (or a block stopped by the watchdog) may overrun its
#: time limit.
STOP_SLACK = 0.5
#: Values from a batch versus icropt.optimal_icr on the same object.
BATCH_RTOL = 1e-12

#: Every field of a JSON line, in order.
#: Keys of the gripper's options, in a row only when given.
GRIPPER_FIELDS = ("max_width", "finger_radius")

ROW_FIELDS = (
    "schema_version",
    "icropt_version",
    "source",
    "feature",
    "id",
    "criterion",
    "half_angle_deg",
    "mu",
    "mode",
    "certify",
    "value",
    "kind",
    "regions",
    "timings",
    "error",
    "error_type",
)

BOWTIE = "POLYGON ((0 0, 2 2, 2 0, 0 2, 0 0))"


def small_set() -> dict:
    """Named tiny objects that solve in milliseconds."""
    return {
        "rect": shapes.rectangle(),
        "a": shapes.letter_a(),
        "two": shapes.two_parts(),
        "star": shapes.star(7, seed=1, r_min=0.4),
    }


def ellipse(n: int) -> np.ndarray:
    """An n-vertex ellipse (slow to solve for large n: about 1.5 s at n = 3000)."""
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return np.c_[2 * np.cos(t), np.sin(t)]


def write_feature_collection(path: Path, objects: dict, extra: list | None = None) -> Path:
    """A GeoJSON FeatureCollection of ``objects`` (named by ``id``), plus raw features."""
    feats = [
        {"type": "Feature", "id": name, "properties": {}, "geometry": mapping(g)}
        for name, g in objects.items()
    ]
    fc = {"type": "FeatureCollection", "features": feats + list(extra or [])}
    path.write_text(json.dumps(fc), encoding="utf-8")
    return path


def check_row(row: dict) -> None:
    """Assert that one JSON line of icropt batch has every field, of the right kind."""
    assert_valid(row, "batch-line")
    # the gripper's options follow certify when given
    gripper = tuple(k for k in GRIPPER_FIELDS if k in row)
    at = ROW_FIELDS.index("certify") + 1
    assert tuple(row) == ROW_FIELDS[:at] + gripper + ROW_FIELDS[at:], list(row)
    for k in gripper:
        assert isinstance(row[k], float) and row[k] >= 0
    assert row["schema_version"] == SCHEMA_VERSION
    assert row["icropt_version"] == icropt.__version__
    assert row["source"] is None or isinstance(row["source"], str)
    assert row["feature"] is None or (isinstance(row["feature"], int) and row["feature"] >= 0)
    assert row["id"] is None or isinstance(row["id"], str)
    assert row["criterion"] in ("area", "square")
    assert 0 <= row["half_angle_deg"] < 90
    assert math.isclose(row["mu"], math.tan(math.radians(row["half_angle_deg"])), rel_tol=1e-12)
    assert row["mode"] in ("both", "squeeze", "stretch")
    assert isinstance(row["certify"], bool)
    assert isinstance(row["timings"], dict)
    assert all(isinstance(v, float) and v >= 0 for v in row["timings"].values())
    if row["error"] is None:
        assert row["error_type"] is None
        assert isinstance(row["value"], float) and row["value"] >= 0
        if row["value"] > 0:
            assert row["kind"] in ("squeeze", "stretch")
            assert len(row["regions"]) == 2
            for reg in row["regions"]:
                assert set(reg) == {"ring", "start", "length", "points", "edges", "normals"}
            a, b = (reg["length"] for reg in row["regions"])
            want = a * b if row["criterion"] == "area" else min(a, b)
            assert math.isclose(row["value"], want, rel_tol=1e-12)
            assert "total" in row["timings"] and "worker" in row["timings"]
        else:
            assert row["kind"] is None and row["regions"] is None
    else:
        assert isinstance(row["error"], str) and "\n" not in row["error"] and row["error"]
        assert isinstance(row["error_type"], str)
        assert row["value"] is None and row["kind"] is None and row["regions"] is None


def expected_value(geometry, row: dict) -> float:
    """``optimal_icr``'s value for the object and parameters of a row."""
    return icropt.optimal_icr(
        geometry,
        row["half_angle_deg"],
        criterion=row["criterion"],
        mode=row["mode"],
        certify=False,
        max_width=row.get("max_width"),
        finger_radius=row.get("finger_radius"),
    ).value


def local_cluster(n_workers: int = 2):
    """A real distributed.LocalCluster: worker processes of one thread, no dashboard."""
    import distributed

    return distributed.LocalCluster(
        n_workers=n_workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        scheduler_kwargs={"dashboard_address": ":0"},
    )


# ---------------------------------------------------------------- servers that are not Dask's


@contextlib.contextmanager
def fake_server(kind: str):
    """A server on 127.0.0.1 that is not a Dask scheduler; yields its port.

    ``kind`` is ``"ssh"`` (greets first, as an SSH server does), ``"http"`` (a
    web server), ``"silent"`` (accepts and says nothing) or ``"closing"``
    (accepts and closes at once).
    """
    if kind == "http":

        class Quiet(http.server.BaseHTTPRequestHandler):
            def do_GET(self):
                self.send_response(404)
                self.end_headers()

            def log_message(self, *args):
                pass

        server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Quiet)
        thread = threading.Thread(target=server.serve_forever, daemon=True)
        thread.start()
        try:
            yield server.server_address[1]
        finally:
            server.shutdown()
            server.server_close()
        return
    listener = socket.create_server(("127.0.0.1", 0))
    held: list[socket.socket] = []

    def serve() -> None:
        while True:
            try:
                conn, _ = listener.accept()
            except OSError:  # closed: the test is over
                return
            if kind == "ssh":
                conn.sendall(b"SSH-2.0-OpenSSH_9.2p1 Debian-2\r\n")
            if kind == "closing":
                conn.close()
            else:
                held.append(conn)

    threading.Thread(target=serve, daemon=True).start()
    try:
        yield listener.getsockname()[1]
    finally:
        listener.close()
        for conn in held:
            conn.close()


def listening_sockets(pid: int) -> list:
    """``(pid, ip, port)`` of every listening TCP socket of process ``pid`` and its
    descendants (psutil comes with distributed)."""
    import psutil

    root = psutil.Process(pid)
    found = []
    for proc in [root, *root.children(recursive=True)]:
        try:
            conns = proc.net_connections("inet")
        except psutil.Error:  # ended meanwhile
            continue
        found += [(proc.pid, c.laddr.ip, c.laddr.port) for c in conns if c.status == "LISTEN"]
    return found


def answers_http(port: int, timeout: float = 2.0) -> bytes:
    """What 127.0.0.1:port replies to an HTTP request within ``timeout`` (b"" for nothing)."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        s.sendall(b"GET /info/main/workers.html HTTP/1.0\r\nHost: localhost\r\n\r\n")
        try:
            return s.recv(64)
        except OSError:  # a timeout or a reset: no HTTP
            return b""


def free_port() -> int:
    """A port of 127.0.0.1 that nothing listens on (free when this returns)."""
    with socket.create_server(("127.0.0.1", 0)) as s:
        return s.getsockname()[1]
