"""Shared helpers of the command-line tests: running icropt, on a terminal too.

:func:`run_cli` validates every JSON document a successful command prints
against its published schema (``icropt/schemas/``), so that each CLI test that
asks for JSON also checks the schema.
"""

from __future__ import annotations

import fcntl
import json
import os
import pty
import struct
import subprocess
import sys
import termios

from support_schema import assert_valid

from icropt.cli import main

#: Values the command line prints or writes against known ones (absolute: the
#: 2 x 1 rectangle's support.RECT_AREA_20 and RECT_SQUARE_20 and other unit-sized
#: answers).
VALUE_ATOL = 1e-6


def _option(argv: list[str], name: str) -> str | None:
    """The value of the last ``name`` option in ``argv`` (argparse keeps the last)."""
    value = None
    for i, a in enumerate(argv):
        if a == name and i + 1 < len(argv):
            value = argv[i + 1]
        elif a.startswith(name + "="):
            value = a.split("=", 1)[1]
    return value


def schema_of(argv: list[str]) -> str | None:
    """The schema of what ``icropt ARGV`` prints on standard output, if JSON."""
    if not argv or {"-h", "--help", "--version", "--output"} & set(argv):
        return None
    command, fmt = argv[0], _option(argv, "--format")
    top = _option(argv, "--top") is not None
    three = _option(argv, "--fingers") == "3"
    if command == "solve" and fmt in ("json", "geojson"):
        base = "solve-top" if top else "solve-three-finger" if three else "solve"
        return base if fmt == "json" else f"{base}-geojson"
    if command == "gspace" and fmt == "json":
        return "gspace"
    if command == "sweep" and fmt in ("json", "jsonl"):
        return "sweep" if fmt == "json" else "sweep-row"
    return None


def validate_output(argv: list[str], out: str) -> None:
    """Check ``out`` against the schema of ``argv``'s format (nothing for text)."""
    name = schema_of(argv)
    if name is None or not out.strip():
        return
    if name == "sweep-row":
        for line in out.splitlines():
            if line.strip():
                assert_valid(json.loads(line), name)
    else:
        assert_valid(json.loads(out), name)


def run_cli(capsys, *argv):
    """``main(argv)``: its exit status, stdout and stderr; JSON output validated."""
    args = [str(a) for a in argv]
    code = main(args)
    out, err = capsys.readouterr()
    if code == 0:
        validate_output(args, out)
    return code, out, err


def run_in_terminal(argv):
    """Run the command with standard error on a pseudo-terminal; its stdout and stderr."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    try:
        proc = subprocess.run(
            [sys.executable, "-m", "icropt", *argv],
            stdout=subprocess.PIPE,
            stderr=slave,
            timeout=120,
        )
        os.close(slave)
        slave = None
        chunks = []
        while True:
            try:
                data = os.read(master, 65536)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
    finally:
        if slave is not None:
            os.close(slave)
        os.close(master)
    return proc.returncode, proc.stdout.decode(), b"".join(chunks).decode(errors="replace")
