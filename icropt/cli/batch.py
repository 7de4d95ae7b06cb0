"""``icropt batch``: many objects at many frictions on Dask, to a JSON-lines file."""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import signal
import sys
import threading
import time

from ..optimize import CRITERIA
from ._common import (
    EXIT_CERTIFICATE,
    EXIT_INTERRUPTED,
    OPTION_NAMES,
    PROG,
    UsageError,
    add_mode,
    add_quiet,
    add_reader_options,
    angle_spec,
    jsonable,
    mu_spec,
    number,
    one_line,
    progress_bar,
    reader_options,
)
from ._gripper import add_gripper, gripper_keywords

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


def _seconds(text: str) -> float:
    value = number(text, "a number of seconds")
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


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
        choices=CRITERIA,
        default=["area"],
        help="criteria to optimise, one row each (default area)",
    )
    add_mode(p)
    p.add_argument(
        "--no-certify",
        action="store_true",
        help="skip the convex cross-check of every optimum (faster, same answer)",
    )
    add_gripper(p)
    p.add_argument(
        "--output",
        "-o",
        required=True,
        metavar="FILE.jsonl",
        help="JSON-lines file of the rows; rows already in it are skipped (resume)",
    )
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        metavar="N",
        help="worker processes of the local Dask cluster (default: one per core)",
    )
    where.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run on an existing Dask cluster: its scheduler's address "
        "(e.g. tcp://10.0.0.5:8786) or scheduler file",
    )
    p.add_argument(
        "--task-timeout",
        type=_seconds,
        default=None,
        metavar="SECONDS",
        help="time limit of one object at one friction (all criteria); past it those "
        "rows are errors (default: none)",
    )
    add_quiet(p)
    p.set_defaults(func=run)


def _check_output(path: str) -> None:
    if os.path.isdir(path):
        raise UsageError(f"--output {path!r} is a directory")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"--output {path!r}: directory {folder!r} does not exist")
    if not os.access(folder, os.W_OK) or (os.path.exists(path) and not os.access(path, os.W_OK)):
        raise UsageError(f"--output {path!r} is not writable")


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
    from ..batch import read_objects, scan_output, solve_many

    t_start = time.perf_counter()
    if args.half_angle is None and args.mu is None:
        args.half_angle = [20.0]
    _check_output(args.output)
    scan = scan_output(args.output)
    # checks that every INPUT exists; each reader option applies to the formats it fits
    objects = read_objects(args.input, option_names=OPTION_NAMES, **reader_options(args))
    counts = {"planned": 0, "done": 0, "failed": 0, "skipped": 0, "skipped_failed": 0}
    disagreements = 0  # rows whose certificate disagreed with the optimum: a bug
    errors: list[str] = []
    bar = progress_bar(0, quiet=args.quiet, desc="batch", unit="row")

    def on_plan(n_rows: int, skipped: list) -> None:
        counts["planned"] += n_rows
        counts["skipped"] += len(skipped)
        counts["skipped_failed"] += sum(1 for k in skipped if not scan.keys.get(k, True))
        bar.total = counts["planned"] - counts["skipped"]
        bar.refresh()

    rows = solve_many(
        objects,
        args.half_angle,
        mu=args.mu,
        criterion=args.criterion,
        mode=args.mode,
        certify=not args.no_certify,
        **gripper_keywords(args),
        client=args.scheduler,
        workers=args.workers,
        task_timeout=args.task_timeout,
        skip=scan.keys,
        on_plan=on_plan,
    )
    interrupted = False
    with open(args.output, "ab") as fh, _Interrupts() as interrupts:
        if scan.dropped:
            fh.truncate(scan.valid_bytes)  # an incomplete last line, from a crash
        try:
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
        finally:
            rows.close()
            bar.close()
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
            print(f"{PROG}: batch: {summary}; rows in {args.output}", file=sys.stderr)
            for e in errors:
                print(f"{PROG}: failed row: {one_line(e)}", file=sys.stderr)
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
