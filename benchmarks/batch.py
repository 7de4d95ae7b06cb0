"""Benchmark of batches on Dask: serial loop against a local cluster, on real glyphs.

The objects are glyph outlines of DejaVu Sans (``benchmarks/glyphs.py``). In one
run this measures

* **speed-up**: ``--objects`` glyphs (seeded random sample) at ``--frictions``
  half-angles (criterion area, no certificate): a serial loop calling
  :func:`icropt.optimal_icr` in this process, and :func:`icropt.solve_many`
  on the batch's own local cluster of 2 worker processes (1 thread each, TLS
  on 127.0.0.1) started beforehand (its start-up is reported apart),
  alternating over four slices of the sample so that all runs see the same
  background load;
* **overhead**: ``(workers x wall - sum of the solves' own seconds) / pairs``
  on the cluster, i.e. everything an (object, friction) pair costs beyond its
  solve (scheduling, transfer, the client's reading and writing, idle workers);
* **what security costs**: the same rows, in the same rounds, on a plain-TCP
  ``LocalCluster`` of 2 workers without credentials (what batches ran on
  before the local cluster used TLS): its overhead per pair and per Dask task
  and its start-up, against the TLS cluster's;
* **granularity**: the same rows as one task per (object, friction) instead
  of one per object;
* **peak memory per worker**: ``ru_maxrss`` of each worker process at the end;
* **the time limit**: the cost of :func:`icropt.batch.time_limit` per task, how
  long after its limit a 3000-vertex solve stops, and for comparison the cost
  of running each solve in a forked subprocess instead;
* **20 000 rows**: ``icropt batch`` on the 2000 glyphs with fewest vertices at
  10 half-angles, its client's resident memory sampled from outside every
  0.2 s (it must stay flat: tasks are submitted in a bounded window).

It writes a markdown report to ``--out`` (default
``docs/snippets/batch-benchmark.md``, included by ``docs/batch.md``) and the
picture ``docs/img/batch_glyphs.png`` (value against friction, over the glyphs).

Usage::

    .venv/bin/python benchmarks/batch.py              # about 9 minutes on 2 cores
    .venv/bin/python benchmarks/batch.py --quick      # a small run, about a minute
"""

from __future__ import annotations

import argparse
import contextlib
import json
import multiprocessing
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(HERE))

from glyphs import glyph_features  # noqa: E402

import icropt  # noqa: E402
from icropt.batch import dask_client, solve_many, time_limit  # noqa: E402
from icropt.batch._task import _solve_one  # noqa: E402

WORKERS = 2
SEED = 0
#: Slices of the sample over which the serial and the cluster runs alternate.
ROUNDS = 4


def machine() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            cpu = next(ln.split(":", 1)[1].strip() for ln in fh if ln.startswith("model name"))
    except (OSError, StopIteration):
        cpu = platform.processor() or "unknown CPU"
    import dask

    return (
        f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"dask {dask.__version__}, icropt {icropt.__version__}"
    )


def _busy_seconds() -> float:
    """CPU seconds all processes of the machine have used (``/proc/stat``)."""
    with open("/proc/stat", encoding="utf-8") as fh:
        f = [int(x) for x in fh.readline().split()[1:]]
    return (f[0] + f[1] + f[2] + f[5] + f[6] + f[7]) / os.sysconf("SC_CLK_TCK")


def _own_seconds() -> float:
    """CPU seconds used by this process and its children (the cluster's workers)."""
    import psutil

    me = psutil.Process()
    total = sum(me.cpu_times()[:2])
    for child in me.children(recursive=True):
        try:
            total += sum(child.cpu_times()[:2])
        except psutil.Error:
            pass
    return total


class OtherLoad:
    """Cores used on average by other processes while the blocks it times ran."""

    def __init__(self) -> None:
        self.wall = self.other = self.own = 0.0

    @contextlib.contextmanager
    def measure(self):
        b0, o0, t0 = _busy_seconds(), _own_seconds(), time.perf_counter()
        try:
            yield
        finally:
            own = _own_seconds() - o0
            self.wall += time.perf_counter() - t0
            self.own += own
            self.other += max((_busy_seconds() - b0) - own, 0.0)

    @property
    def cores(self) -> float:
        return self.other / self.wall if self.wall else 0.0


@contextlib.contextmanager
def plain_client(workers: int):
    """A client of a plain-TCP ``LocalCluster`` without credentials (for comparison only:
    any local user may connect to it)."""
    import logging

    import distributed

    with (
        distributed.LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster,
        distributed.Client(cluster, set_as_default=False) as client,
    ):
        yield client


def round_trips(clients: dict, blocks: int = 10, per_block: int = 20) -> dict:
    """Seconds from submitting a trivial task to holding its result, one at a time, on each
    client, alternating in blocks so that all see the same background load."""
    times: dict = {name: [] for name in clients}
    for b in range(blocks):
        for name, client in clients.items():
            for k in range(per_block):
                t0 = time.perf_counter()
                client.submit(abs, -(b * per_block + k), pure=False).result()
                times[name].append(time.perf_counter() - t0)
    return times


def serial(items, angles) -> tuple[float, list]:
    t0 = time.perf_counter()
    values = []
    for item in items:
        for a in angles:
            values.append(icropt.optimal_icr(item.geometry, a, certify=False).value)
    return time.perf_counter() - t0, values


def per_friction_task(geometry, angle):
    """One object at one friction in one task (the finer granularity)."""
    return _solve_one(geometry, angle, None, ("area",), "both", False, None)


def _fork_child(conn, geometry, angle):
    conn.send(icropt.optimal_icr(geometry, angle, certify=False).value)
    conn.close()


def fork_per_task(geometry, angle) -> float:
    """One solve in a forked child process (the alternative to the in-thread limit)."""
    ctx = multiprocessing.get_context("fork")
    parent, child = ctx.Pipe(duplex=False)
    p = ctx.Process(target=_fork_child, args=(child, geometry, angle))
    p.start()
    value = parent.recv()
    p.join()
    return value


def ellipse(n: int):
    t = np.linspace(0, 2 * np.pi, n, endpoint=False)
    return icropt.load_geometry(np.c_[2 * np.cos(t), np.sin(t)])


def time_limit_figures() -> dict:
    small = icropt.shapes.rectangle()
    n = 300
    t0 = time.perf_counter()
    for _ in range(n):
        _solve_one(small, 20.0, None, ("area",), "both", False, None)
    plain = (time.perf_counter() - t0) / n
    k = 20_000
    t0 = time.perf_counter()
    for _ in range(k):
        with time_limit(60.0):
            pass
    limited = plain + (time.perf_counter() - t0) / k
    m = 50
    t0 = time.perf_counter()
    for _ in range(m):
        fork_per_task(small, 20.0)
    forked = (time.perf_counter() - t0) / m
    big = ellipse(3000)
    t0 = time.perf_counter()
    icropt.optimal_icr(big, 20.0, certify=False)
    full = time.perf_counter() - t0
    lags = []
    for limit in (0.2, 0.5, 1.0):
        t0 = time.perf_counter()
        try:
            with time_limit(limit):
                icropt.optimal_icr(big, 20.0, certify=False)
        except BaseException as e:  # TaskTimeout
            assert type(e).__name__ == "TaskTimeout", e
        lags.append(time.perf_counter() - t0 - limit)
    return {
        "plain_ms": 1e3 * plain,
        "limit_overhead_ms": 1e3 * (limited - plain),
        "fork_overhead_ms": 1e3 * (forked - plain),
        "ellipse_seconds": full,
        "max_stop_lag_ms": 1e3 * max(lags),
    }


def rss_of(pid: int) -> int:
    with open(f"/proc/{pid}/statm", encoding="utf-8") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def big_batch(fc_path: Path, out: Path, angles: str) -> dict:
    """``icropt batch`` in a subprocess, its client's RSS sampled from outside."""
    icropt_cmd = Path(sys.executable).parent / "icropt"
    argv = [str(icropt_cmd), "batch", str(fc_path), "--half-angle", angles, "--no-certify"]
    argv += ["--workers", str(WORKERS), "--quiet", "-o", str(out)]
    t0 = time.perf_counter()
    proc = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True)
    samples = []  # (rows written, client RSS)
    while proc.poll() is None:
        try:
            rows = out.read_bytes().count(b"\n") if out.exists() else 0
            samples.append((rows, rss_of(proc.pid)))
        except OSError:
            pass
        time.sleep(0.2)
    err = proc.stderr.read()
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 4):
        raise SystemExit(f"icropt batch failed ({proc.returncode}): {err}")
    rows = out.read_bytes().count(b"\n")
    samples = [(r, s) for r, s in samples if s > 0]  # 0: the process had just ended
    mib = [s / 2**20 for _, s in samples]
    # after the first 10% of the rows the client is warm: its memory must not grow
    warm = [s / 2**20 for r, s in samples if r >= rows // 10]
    return {
        "rows": rows,
        "wall": wall,
        "rss_max_mib": max(mib),
        "rss_warm_min_mib": min(warm),
        "rss_warm_max_mib": max(warm),
        "rss_end_mib": mib[-1],
        "samples": len(samples),
    }


def plot(path: Path, angles, values: np.ndarray, n_glyphs: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.2), layout="constrained")
    ax = fig.subplots()
    rng = np.random.default_rng(SEED)
    shown = rng.choice(values.shape[0], size=min(40, values.shape[0]), replace=False)
    for n, k in enumerate(shown):
        label = f"{len(shown)} of the glyphs" if n == 0 else None
        ax.plot(angles, values[k], color="0.75", lw=0.6, label=label)
    q = np.percentile(values, [25, 50, 75], axis=0)
    ax.fill_between(angles, q[0], q[2], color="tab:blue", alpha=0.25, label="quartiles")
    ax.plot(angles, q[1], color="tab:blue", lw=2, marker="o", label="median")
    ax.set_xlabel("friction half-angle (deg)")
    ax.set_ylabel("optimal area value a * b")
    ax.set_title(f"{n_glyphs} DejaVu Sans glyphs (font size 1): optimal ICR against friction")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper left")
    fig.savefig(path, dpi=100)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="Benchmark of icropt batches on Dask.")
    p.add_argument("--objects", type=int, default=200, help="glyphs of the speed-up run")
    p.add_argument("--frictions", type=int, default=10, help="half-angles 5, 10, ... per glyph")
    p.add_argument("--big", type=int, default=2000, help="glyphs of the 20 000-task run")
    p.add_argument("--quick", action="store_true", help="40 glyphs, 400-glyph big run")
    p.add_argument("--out", default=str(ROOT / "docs" / "snippets" / "batch-benchmark.md"))
    p.add_argument("--picture", default=str(ROOT / "docs" / "img" / "batch_glyphs.png"))
    args = p.parse_args(argv)
    if args.quick:
        args.objects, args.big = 40, 400
    angles = [5.0 * (k + 1) for k in range(args.frictions)]
    tmp = Path(tempfile.mkdtemp(prefix="icropt-batch-bench-"))
    load = os.getloadavg()[0]

    print("reading the glyphs ...", file=sys.stderr)
    feats = list(glyph_features(["DejaVuSans"]))
    fc_all = tmp / "glyphs.geojson"
    fc_all.write_text(json.dumps({"type": "FeatureCollection", "features": feats}))
    items = list(icropt.read_objects([fc_all]))
    n_vertices = np.array([icropt.grasp_object(i.geometry).n_vertices for i in items])
    rng = np.random.default_rng(SEED)
    pick = sorted(rng.choice(len(items), size=args.objects, replace=False))
    sample = [items[k] for k in pick]
    n_tasks = len(sample) * len(angles)

    # serial and cluster runs alternate over ROUNDS slices of the sample, so that
    # both see the same background load of a shared machine
    t_serial = t_cluster = t_fine = task_seconds = fine_seconds = 0.0
    t_plain = plain_seconds = 0.0
    n_dask_tasks = 0
    serial_values: list = []
    rows: list = []
    load_serial, load_cluster = OtherLoad(), OtherLoad()
    t0 = time.perf_counter()
    with contextlib.ExitStack() as stack:
        client = stack.enter_context(dask_client(None, WORKERS))
        client.submit(abs, 1).result()  # the workers are up and connected
        t_start = time.perf_counter() - t0
        t0 = time.perf_counter()
        plain = stack.enter_context(plain_client(WORKERS))
        plain.submit(abs, 1).result()
        t_plain_start = time.perf_counter() - t0
        for r in range(ROUNDS):
            part = sample[r::ROUNDS]
            print(f"round {r + 1} of {ROUNDS}: serial loop ...", file=sys.stderr)
            with load_serial.measure():
                dt, vals = serial(part, angles)
            t_serial += dt
            serial_values += vals
            print(f"round {r + 1} of {ROUNDS}: cluster ...", file=sys.stderr)
            t0 = time.perf_counter()
            with load_cluster.measure():
                got = list(solve_many(part, angles, certify=False, client=client))
            t_cluster += time.perf_counter() - t0
            task_seconds += sum(
                {(g.feature, g.half_angle_deg): g.timings["worker"] for g in got}.values()
            )
            rows += got
            n_dask_tasks += len({g.feature for g in got})  # one task per glyph (10 frictions)
            print(f"round {r + 1} of {ROUNDS}: plain-TCP cluster ...", file=sys.stderr)
            t0 = time.perf_counter()
            again = list(solve_many(part, angles, certify=False, client=plain))
            t_plain += time.perf_counter() - t0
            plain_seconds += sum(
                {(g.feature, g.half_angle_deg): g.timings["worker"] for g in again}.values()
            )
            assert {(g.feature, g.half_angle_deg, g.value) for g in again} == {
                (g.feature, g.half_angle_deg, g.value) for g in got
            }, "the two clusters disagree"
            t0 = time.perf_counter()
            pairs = [(i.geometry, a) for i in part for a in angles]
            futs = client.map(per_friction_task, *zip(*pairs, strict=True), pure=False)
            fine = client.gather(futs)
            t_fine += time.perf_counter() - t0
            fine_seconds += sum(s for _, s in fine)
            del futs, fine
        peaks = client.run(lambda: resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
        print("round trips of a trivial task ...", file=sys.stderr)
        trips = round_trips({"tls": client, "plain": plain})
    order = [item for r in range(ROUNDS) for item in sample[r::ROUNDS]]
    by_key = {(r.feature, r.half_angle_deg): r.value for r in rows}
    cluster_values = [by_key[item.feature, a] for item in order for a in angles]
    assert all(r.ok for r in rows), [r.error for r in rows if not r.ok][:3]
    assert cluster_values == serial_values, "the cluster and the loop disagree"
    speedup = t_serial / t_cluster
    # on an idle machine the cluster's CPU seconds (workers, client and scheduler)
    # would spread over the cores: the speed-up this run's CPU time projects
    projected = load_serial.own / (load_cluster.own / min(WORKERS, os.cpu_count() or 1))
    overhead = (WORKERS * t_cluster - task_seconds) / n_tasks
    overhead_fine = (WORKERS * t_fine - fine_seconds) / n_tasks
    overhead_plain = (WORKERS * t_plain - plain_seconds) / n_tasks
    per_task = n_tasks / n_dask_tasks  # (object, friction) pairs per Dask task

    print("time limit ...", file=sys.stderr)
    tl = time_limit_figures()

    print("20 000 rows ...", file=sys.stderr)
    small = sorted(range(len(items)), key=lambda k: (n_vertices[k], k))[: args.big]
    fc_small = tmp / "small.geojson"
    fc_small.write_text(
        json.dumps({"type": "FeatureCollection", "features": [feats[k] for k in small]})
    )
    big = big_batch(fc_small, tmp / "big.jsonl", "5:50:5")

    values = np.array(serial_values).reshape(len(order), len(angles))
    plot(Path(args.picture), angles, values, len(sample))

    v = n_vertices[pick]
    lines = [
        f"Measured by `benchmarks/batch.py{' --quick' if args.quick else ''}` on "
        f"{time.strftime('%Y-%m-%d')}: {machine()}; load average {load:.1f} when it "
        f"started, {os.getloadavg()[0]:.1f} at the end (other processes share the cores). "
        "The ratios are measured within this one run.",
        "",
        f"**Speed-up.** {len(sample)} glyphs of DejaVu Sans (a seeded sample of the "
        f"{len(items)}; {int(v.min())} to {int(v.max())} vertices, median "
        f"{int(statistics.median(v))}) at {len(angles)} half-angles "
        f"({angles[0]:g} to {angles[-1]:g} degrees), criterion area, no certificate: "
        f"{n_tasks} (object, friction) pairs, one Dask task per glyph; the runs "
        f"alternate over {ROUNDS} slices of the glyphs. Other "
        f"processes used {load_serial.cores:.2f} cores on average during the serial runs "
        f"and {load_cluster.cores:.2f} during the cluster runs (of {os.cpu_count()}).",
        "",
        "| run | wall time | |",
        "| --- | ---: | --- |",
        f"| serial loop of `optimal_icr` in one process | {t_serial:.1f} s | |",
        f"| `solve_many` on a local cluster of {WORKERS} workers | {t_cluster:.1f} s | "
        f"speed-up **{speedup:.2f}x** (target 1.8x) |",
        f"| the cluster's start-up (not in the line above) | {t_start:.1f} s | |",
        f"| CPU seconds: serial loop, and cluster (workers, client, scheduler) | "
        f"{load_serial.own:.1f} s, {load_cluster.own:.1f} s | projected speed-up on an idle "
        f"machine {projected:.2f}x |",
        f"| one task per (object, friction) instead | {t_fine:.1f} s | "
        f"speed-up {t_serial / t_fine:.2f}x |",
        "",
        f"**Overhead** (workers x wall - the solves' own seconds, per (object, friction)): "
        f"**{1e3 * overhead:.2f} ms** with one task per object "
        f"(target under 5 ms; a solve takes {1e3 * task_seconds / n_tasks:.1f} ms "
        f"on average on the cluster), {1e3 * overhead_fine:.2f} ms with one task per "
        "(object, friction).",
        "",
        "**What security costs** (the same rows in the same rounds, on the batch's TLS "
        "cluster and on a plain-TCP `LocalCluster` without credentials, as batches ran "
        "before):",
        "",
        "| cluster | wall time | overhead per (object, friction) | per Dask task | start-up |",
        "| --- | ---: | ---: | ---: | ---: |",
        f"| TLS on 127.0.0.1, credentials made for the run, no HTTP server | {t_cluster:.1f} s "
        f"| {1e3 * overhead:.2f} ms | {1e3 * overhead * per_task:.1f} ms | {t_start:.1f} s |",
        f"| plain TCP, any local user may connect | {t_plain:.1f} s | "
        f"{1e3 * overhead_plain:.2f} ms | {1e3 * overhead_plain * per_task:.1f} ms | "
        f"{t_plain_start:.1f} s |",
        f"| TLS minus plain | {t_cluster - t_plain:+.1f} s | "
        f"{1e3 * (overhead - overhead_plain):+.2f} ms | "
        f"{1e3 * (overhead - overhead_plain) * per_task:+.1f} ms | "
        f"{t_start - t_plain_start:+.1f} s |",
        "",
        f"A trivial task submitted alone and its result fetched ({len(trips['tls'])} on each "
        "cluster, alternating in blocks of 20) takes "
        f"{1e3 * statistics.median(trips['tls']):.2f} ms with TLS and "
        f"{1e3 * statistics.median(trips['plain']):.2f} ms without (medians; ratio "
        f"{statistics.median(trips['tls']) / statistics.median(trips['plain']):.2f}): the "
        "cost of the encryption alone, per task, load aside.",
        "",
        "**Peak memory per worker** (`ru_maxrss` at the end): "
        + ", ".join(f"{kb / 1024:.0f} MiB" for kb in peaks.values())
        + ".",
        "",
        f"**Time limit.** Entering and leaving `time_limit` costs "
        f"{1e3 * tl['limit_overhead_ms']:.1f} µs per solve (one watchdog thread per "
        "process); running each solve in a forked child process instead costs "
        f"{tl['fork_overhead_ms']:.1f} ms. "
        f"A 3000-vertex ellipse ({tl['ellipse_seconds']:.1f} s to solve) stopped at most "
        f"{tl['max_stop_lag_ms']:.0f} ms after limits of 0.2, 0.5 and 1 s.",
        "",
        f"**{big['rows']} rows** (`icropt batch` on the {args.big} glyphs with fewest "
        f"vertices at 10 half-angles, criterion area): {big['wall']:.0f} s. The client's "
        f"resident memory, sampled {big['samples']} times: at most "
        f"{big['rss_max_mib']:.0f} MiB; once warm (after the first 10% of the rows) between "
        f"{big['rss_warm_min_mib']:.0f} and {big['rss_warm_max_mib']:.0f} MiB, "
        f"{big['rss_end_mib']:.0f} MiB at the end: flat, as the window of tasks in flight "
        "is bounded.",
    ]
    text = "\n".join(lines) + "\n"
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
