"""``icropt batch``: many objects at many frictions on Dask, to a JSON-lines file."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import re
import signal
import stat
import sys
import threading
import time

from .._messages import CLI_LINE_CHARS, cut, one_line
from ..batch import (
    CONNECT_TIMEOUT,
    DASHBOARD_ADDRESS,
    MAX_CONNECT_TIMEOUT,
    MAX_TASK_TIMEOUT,
)
from ..errors import ParameterError
from ..options import CRITERIA
from ._common import (
    EXIT_CERTIFICATE,
    EXIT_INTERRUPTED,
    PROG,
    UsageError,
    add_mode,
    add_quiet,
    add_reader_options,
    angle_spec,
    jsonable,
    mu_spec,
    number,
    progress_bar,
    reader_options,
)
from ._fingers import THREE_FINGER_CRITERIA, add_fingers, check_fingers
from ._gripper import add_gripper, gripper_keywords
from ._options import OPTION_NAMES, THREE_FINGER_FLAGS, with_option_names

#: Exit status when the output is complete but some of its rows are errors.
EXIT_ROW_ERRORS = 4
#: Error rows quoted in the summary.
SHOWN_ERRORS = 3


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text}")
    return value


def _seconds_up_to(upper: float):
    """An argparse type: a number of seconds in (0, upper]."""

    def seconds(text: str) -> float:
        value = number(text, "a number of seconds")
        if not 0 < value <= upper:
            raise argparse.ArgumentTypeError(f"must be > 0 and at most {upper:g}, got {text}")
        return value

    return seconds


def add_parser(sub) -> None:
    """Register ``batch`` on the subparsers ``sub``."""
    p = sub.add_parser(
        "batch",
        help="optimal ICRs of many objects at many frictions, in parallel (Dask)",
        description="Optimal ICRs of many objects at many frictions, in parallel on a Dask "
        "cluster, written as JSON lines as they finish. A rerun with the same --output "
        "skips the rows already there.",
    )
    p.add_argument(
        "input",
        metavar="INPUT",
        nargs="+",
        help="files of any input format, read as solve reads them (a FeatureCollection gives "
        "one object per feature), directories (searched recursively for every input "
        "format; what is skipped is listed), globs, '-' or example:NAME",
    )
    add_reader_options(p)
    friction = p.add_mutually_exclusive_group()
    friction.add_argument(
        "--half-angle",
        type=angle_spec,
        default=None,
        metavar="SPEC",
        help="friction half-angles in degrees: one value, START:STOP:STEP (inclusive) or a "
        "comma-separated list of them, each in [0, 90) (default 20)",
    )
    friction.add_argument(
        "--mu",
        type=mu_spec,
        default=None,
        metavar="SPEC",
        help="friction coefficients instead, in the same forms, each >= 0",
    )
    p.add_argument(
        "--criterion",
        nargs="+",
        choices=CRITERIA + THREE_FINGER_CRITERIA,
        default=None,
        help="criteria to optimise, one row each (default area; with --fingers 3, cube)",
    )
    add_mode(p)
    p.add_argument(
        "--no-certify",
        action="store_true",
        help="skip the convex cross-check of every optimum (faster, same answer)",
    )
    add_gripper(p)
    add_fingers(p, rows="; every row says which, and a rerun skips only its own rows")
    p.add_argument(
        "--output",
        "-o",
        required=True,
        metavar="FILE.jsonl",
        help="JSON-lines file of the rows (a regular file, locked while the batch runs); rows "
        "already in it are skipped (resume); '-' writes them to standard output (no resume)",
    )
    cluster = p.add_argument_group("cluster options")
    where = cluster.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        metavar="N",
        help="worker processes of the local Dask cluster (default: one per core; at most "
        "what the machine's memory and open-file limit allow)",
    )
    where.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on an existing Dask cluster: its scheduler's address "
        "(e.g. tcp://10.0.0.5:8786, tls://10.0.0.5:8786) or scheduler file",
    )
    cluster.add_argument(
        "--dashboard",
        nargs="?",
        const=True,
        default=None,
        metavar="ADDRESS",
        help="serve the local cluster's dashboard on HOST:PORT (default "
        f"{DASHBOARD_ADDRESS}); without it no HTTP server runs",
    )
    cluster.add_argument(
        "--connect-timeout",
        type=_seconds_up_to(MAX_CONNECT_TIMEOUT),
        default=None,
        metavar="SECONDS",
        help=f"seconds --scheduler has to answer (default {CONNECT_TIMEOUT:g})",
    )
    cluster.add_argument(
        "--tls-ca-file",
        default=None,
        metavar="FILE",
        help="the --scheduler cluster's CA certificate (PEM), for tls:// (default: dask's "
        "configuration, distributed.comm.tls.*)",
    )
    cluster.add_argument(
        "--tls-cert",
        default=None,
        metavar="FILE",
        help="this client's certificate (PEM) for that cluster; may hold the key too",
    )
    cluster.add_argument(
        "--tls-key", default=None, metavar="FILE", help="this client's private key (PEM)"
    )
    p.add_argument(
        "--task-timeout",
        type=_seconds_up_to(MAX_TASK_TIMEOUT),
        default=None,
        metavar="SECONDS",
        help="time limit of one object at one friction (all criteria); past it those "
        "rows are errors (default: none)",
    )
    add_quiet(p)
    p.set_defaults(func=run)


#: What ``stat`` calls the kinds of file that are not regular files.
_FILE_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a named pipe"),
    (stat.S_ISSOCK, "a socket"),
)


def _not_regular(path: str, mode: int) -> UsageError:
    kind = next((name for test, name in _FILE_KINDS if test(mode)), "not a regular file")
    return UsageError(
        f"--output {path!r} is {kind}, not a regular file; give a file, or - for standard output"
    )


def _check_output(path: str) -> None:
    """``--output`` names a regular file or none yet, in a writable directory (checked first)."""
    if path == "-":
        return
    try:
        st = os.stat(path)
    except FileNotFoundError:
        st = None
    except OSError as e:
        raise UsageError(f"--output {path!r}: {e.strerror}") from None
    if st is not None and not stat.S_ISREG(st.st_mode):
        raise _not_regular(path, st.st_mode)
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"--output {path!r}: directory {folder!r} does not exist")
    if not os.access(folder, os.W_OK) or (st is not None and not os.access(path, os.W_OK)):
        raise UsageError(f"--output {path!r} is not writable")


def _lock_holder(st: os.stat_result) -> str:
    """Who holds the lock on the file of ``st``: ``"PID 123: icropt batch ..."``, from
    ``/proc/locks`` (Linux), or a sentence saying it is not known."""
    try:
        with open("/proc/locks", encoding="ascii", errors="replace") as fh:
            lines = fh.read().splitlines()
    except OSError:
        return "its PID is not known on this system"
    want = (os.major(st.st_dev), os.minor(st.st_dev), st.st_ino)
    for line in lines:
        fields = line.split()
        if "->" in fields:  # a process waiting for the lock, not holding it
            continue
        for k, field in enumerate(fields[1:], start=1):
            m = re.fullmatch(r"([0-9a-f]+):([0-9a-f]+):(\d+)", field)
            if m and (int(m[1], 16), int(m[2], 16), int(m[3])) == want:
                pid = fields[k - 1]
                if pid.isdigit() and int(pid) > 0:
                    return f"PID {pid}{_command_of(int(pid))}"
    return "its PID is not known here"


def _command_of(pid: int) -> str:
    """``": icropt batch a.geojson -o out.jsonl"`` for process ``pid``, or ``""``."""
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            args = fh.read().decode("utf-8", "replace").split("\0")
    except OSError:
        return ""
    args = [a for a in args if a]
    if len(args) > 1 and os.path.basename(args[0]).startswith("python"):
        args = args[2:] if args[1] == "-m" else args[1:]  # python [-m] icropt batch ...
    if args:
        args[0] = os.path.basename(args[0])
    text = " ".join(args)
    return f": {cut(text, 80)}" if text else ""


def _open_output(stack: contextlib.ExitStack, path: str):
    """The output file opened for appending, locked for the whole run, and its scan.

    Returns ``(file, scan)``. A second ``icropt batch`` on the same file (or
    any process holding a ``flock`` on it) makes this refuse at once, naming
    that process. A file made here and left empty by an error is removed.
    """
    from ..batch import OutputScan, scan_lines

    if path == "-":
        return sys.stdout.buffer, OutputScan({}, 0, 0)
    flags = os.O_RDWR | os.O_APPEND | os.O_NONBLOCK  # a pipe put there now cannot block
    flags |= getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOCTTY", 0)
    try:
        try:
            fd = os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o666)
            created = True
        except FileExistsError:
            fd = os.open(path, flags)
            created = False
    except OSError as e:
        raise UsageError(f"--output {path!r}: cannot open it ({e.strerror})") from None
    fh = stack.enter_context(os.fdopen(fd, "ab"))
    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode):  # replaced since _check_output
        raise _not_regular(path, st.st_mode)
    os.set_blocking(fd, True)
    try:
        import fcntl
    except ImportError:  # Windows: no advisory locks
        fcntl = None
    if fcntl is not None:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise UsageError(
                f"--output {path!r} is being written by another process ({_lock_holder(st)}); "
                "wait for it to end, or choose another --output"
            ) from None
        except OSError as e:  # a file system without locks
            print(
                f"{PROG}: warning: cannot lock --output {path!r} ({e.strerror}); make sure "
                "no other batch writes to it",
                file=sys.stderr,
            )
    if created:

        def remove_if_empty(*exc) -> None:
            with contextlib.suppress(OSError):
                if exc[0] is not None and os.fstat(fd).st_size == 0:
                    if os.stat(path).st_ino == st.st_ino:
                        os.unlink(path)

        stack.push(remove_if_empty)
    with os.fdopen(os.dup(fd), "rb") as reader:  # shares the offset; writes append anyway
        reader.seek(0)
        scan = scan_lines(reader, path)
    if scan.dropped:
        os.ftruncate(fd, scan.valid_bytes)  # an incomplete last line, from a crash
    return fh, scan


def _check_cluster_options(args: argparse.Namespace) -> None:
    """Options of a remote cluster need ``--scheduler``, the dashboard the local one."""
    tls = {"--tls-ca-file": args.tls_ca_file, "--tls-cert": args.tls_cert}
    tls["--tls-key"] = args.tls_key
    remote_only = {**tls, "--connect-timeout": args.connect_timeout}
    if args.dashboard not in (None, True):
        from ..batch import dashboard_address

        try:
            dashboard_address(args.dashboard)
        except ParameterError as e:
            raise UsageError(
                f"{with_option_names(str(e))} (--dashboard takes the argument after it as its "
                "ADDRESS: put it after the inputs, or write --dashboard=HOST:PORT)"
            ) from None
    if args.scheduler is None:
        for flag, value in remote_only.items():
            if value is not None:
                raise UsageError(
                    f"{flag} is for --scheduler (the local cluster makes its own credentials "
                    "and needs no time to connect)"
                )
        return
    if args.dashboard is not None:
        raise UsageError(
            "--dashboard is for the local cluster; the cluster at --scheduler serves its own"
        )
    if (args.tls_ca_file is None) != (args.tls_cert is None) or (
        args.tls_key is not None and args.tls_cert is None
    ):
        raise UsageError(
            "--tls-ca-file and --tls-cert go together (with --tls-key, unless the key is in "
            "the --tls-cert file)"
        )
    for flag, value in tls.items():
        if value is not None and not (os.path.isfile(value) and os.access(value, os.R_OK)):
            raise UsageError(f"{flag} {value!r}: no such readable file")


def _security(args: argparse.Namespace):
    """The TLS settings of ``--tls-*`` as a ``distributed.Security``, or None for dask's own."""
    if args.tls_ca_file is None:
        return None
    from ..batch import import_distributed

    distributed = import_distributed()
    return distributed.Security(
        require_encryption=True,
        tls_ca_file=args.tls_ca_file,
        tls_client_cert=args.tls_cert,
        tls_client_key=args.tls_key,
    )


#: The library's keywords in its messages, and the options that set them here.
class _Interrupts:
    """Ctrl-C raises KeyboardInterrupt, except while a row is being written: then
    it is held until the row is whole."""

    def __init__(self) -> None:
        self.held = False
        self.pending = False
        self.previous = None

    def _handler(self, signum, frame) -> None:
        if self.held:
            self.pending = True
        else:
            raise KeyboardInterrupt

    def __enter__(self) -> _Interrupts:
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGINT, self._handler)
        return self

    def __exit__(self, *exc) -> None:
        if self.previous is not None:
            signal.signal(signal.SIGINT, self.previous)

    @contextlib.contextmanager
    def hold(self):
        self.held = True
        try:
            yield
        finally:
            self.held = False
            if self.pending:
                self.pending = False
                raise KeyboardInterrupt


def _where(row: dict) -> str:
    place = row["source"] if row["source"] is not None else "object"
    if row["feature"] is not None:
        place += f" feature {row['feature']}"
    if row["id"] is not None:
        place += f" ({row['id']})"
    return place


def run(args: argparse.Namespace) -> int:
    from .. import batch

    t_start = time.perf_counter()
    if args.half_angle is None and args.mu is None:
        args.half_angle = [20.0]
    check_fingers(args)
    _check_output(args.output)  # first: nothing is read or started for a bad output
    _check_cluster_options(args)
    # checks that every INPUT exists; each reader option applies to the formats it fits
    objects = batch.read_objects(args.input, option_names=OPTION_NAMES, **reader_options(args))
    security = _security(args)
    where = "standard output" if args.output == "-" else args.output
    counts = {"planned": 0, "done": 0, "failed": 0, "skipped": 0, "skipped_failed": 0}
    disagreements = 0  # rows whose certificate disagreed with the optimum: a bug
    errors: list[str] = []
    interrupted = False
    with contextlib.ExitStack() as stack:
        fh, scan = _open_output(stack, args.output)
        bar = progress_bar(0, quiet=args.quiet, desc="batch", unit="row")
        stack.callback(bar.close)

        def on_plan(n_rows: int, skipped: list) -> None:
            counts["planned"] += n_rows
            counts["skipped"] += len(skipped)
            counts["skipped_failed"] += sum(1 for k in skipped if not scan.keys.get(k, True))
            bar.total = counts["planned"] - counts["skipped"]
            bar.refresh()

        interrupts = stack.enter_context(_Interrupts())
        try:
            try:
                client = stack.enter_context(
                    batch.dask_client(
                        args.scheduler,
                        args.workers,
                        security=security,
                        connect_timeout=args.connect_timeout or batch.CONNECT_TIMEOUT,
                        dashboard=args.dashboard,
                    )
                )
            except ParameterError as e:
                raise UsageError(with_option_names(str(e))) from None
            if args.dashboard is not None:
                print(f"{PROG}: dashboard at {client.dashboard_link}", file=sys.stderr)
            rows = batch.solve_many(
                objects,
                args.half_angle,
                mu=args.mu,
                criterion=args.criterion,
                mode=args.mode,
                certify=not args.no_certify,
                **gripper_keywords(args),
                fingers=args.fingers,
                **{key: getattr(args, key) for key in THREE_FINGER_FLAGS.values()},
                client=client,
                task_timeout=args.task_timeout,
                skip=scan.keys,
                on_plan=on_plan,
            )
            stack.callback(rows.close)  # cancels what is in flight, before the client closes
            for rec in rows:
                row = jsonable(rec.to_dict())
                line = json.dumps(row, allow_nan=False).encode("utf-8") + b"\n"
                with interrupts.hold():
                    fh.write(line)
                    fh.flush()
                if rec.ok:
                    counts["done"] += 1
                else:
                    counts["failed"] += 1
                    disagreements += rec.error_type == "CertificateError"
                    if len(errors) < SHOWN_ERRORS:
                        errors.append(
                            f"{_where(row)}, {rec.criterion} at "
                            f"{rec.half_angle_deg:g} deg: {rec.error}"
                        )
                bar.update(1)
        except KeyboardInterrupt:
            interrupted = True
    seconds = time.perf_counter() - t_start
    failed = counts["failed"] + counts["skipped_failed"]
    if not args.quiet or interrupted:
        skipped = f", {counts['skipped']} skipped (already in {args.output})"
        summary = (
            f"{counts['done']} done, {counts['failed']} failed"
            f"{skipped if counts['skipped'] else ''} in {seconds:.1f} s"
        )
        if interrupted:
            print(
                f"{PROG}: interrupted: {summary}; rows written are kept, the same command resumes",
                file=sys.stderr,
            )
        else:
            print(f"{PROG}: batch: {summary}; rows in {where}", file=sys.stderr)
            for e in errors:
                print(f"{PROG}: failed row: {one_line(e, CLI_LINE_CHARS)}", file=sys.stderr)
            if failed > len(errors):
                print(
                    f"{PROG}: {failed} failed rows in all (their 'error' is not null)",
                    file=sys.stderr,
                )
    if interrupted:
        return EXIT_INTERRUPTED
    if disagreements:
        return EXIT_CERTIFICATE
    return EXIT_ROW_ERRORS if failed else 0
