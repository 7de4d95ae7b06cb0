"""A batch's JSON-lines output read back for resuming: :func:`scan_output` and
:class:`OutputScan`.
"""

from __future__ import annotations

import itertools
import json
import os
from dataclasses import dataclass

from .._messages import one_line
from ..errors import ParseError
from ..results import SCHEMA_VERSION
from ._rows import record_key

#: Longest line :func:`scan_output` reads as a row, in bytes (rows are far
#: shorter; a longer line is not one).
MAX_ROW_BYTES = 2**26


@dataclass(frozen=True)
class OutputScan:
    """What an existing JSON-lines batch output holds (see :func:`scan_output`).

    Attributes
    ----------
    keys : dict of tuple to bool
        Each complete row's :func:`record_key`, and whether it succeeded.
    valid_bytes : int
        Length of the file's complete rows: a rerun truncates the file to it
        and appends.
    dropped : int
        Bytes of an incomplete last line (from a crash) that will be rewritten.
    """

    keys: dict[tuple, bool]
    valid_bytes: int
    dropped: int


def scan_output(path: str | os.PathLike) -> OutputScan:
    """Read an output file of ``icropt batch`` for resuming.

    Parameters
    ----------
    path : str or os.PathLike
        A JSON-lines file written from :meth:`BatchRecord.to_dict`; a missing
        or empty file holds nothing.

    Returns
    -------
    OutputScan
        The keys already there and where the complete rows end. A last line
        without its newline (a write cut short) is not counted.

    Raises
    ------
    icropt.errors.ParseError
        When a complete line is not a batch row (another file, or a row of
        another major schema version): the message names the line.

    Notes
    -----
    One pass over the file, O(size).
    """
    name = os.fspath(path)
    if not os.path.exists(name):
        return OutputScan({}, 0, 0)
    if not os.path.isfile(name):
        raise ParseError(f"cannot use {name!r} as the output: it is not a regular file")
    try:
        fh = open(name, "rb")
    except OSError as e:
        raise ParseError(f"cannot read {name!r}: {one_line(e.strerror or e)}") from None
    with fh:
        return scan_lines(fh, name)


def scan_lines(fh, name: str) -> OutputScan:
    """:func:`scan_output` of ``fh``, a file open for reading in binary (e.g. the output
    ``icropt batch`` holds locked), from where it stands; ``name`` is for messages."""
    keys: dict[tuple, bool] = {}
    pos = 0
    major = SCHEMA_VERSION.split(".")[0]
    for n in itertools.count(1):
        raw = fh.readline(MAX_ROW_BYTES + 1)
        if not raw:
            break
        if not raw.endswith(b"\n"):
            if len(raw) > MAX_ROW_BYTES:
                raise ParseError(
                    f"{name!r} line {n} is not a row of icropt batch (longer than "
                    f"{MAX_ROW_BYTES // 2**20} MiB); use another --output or remove the file"
                )
            return OutputScan(keys, pos, len(raw))
        try:
            row = json.loads(raw)
            if not isinstance(row, dict):
                raise TypeError("not a JSON object")
            version = str(row.get("schema_version", ""))
            if version.split(".")[0] != major:
                raise ValueError(f"schema_version {version!r}, expected {major}.x")
            key = record_key(row)
        except (ValueError, TypeError, KeyError) as e:
            what = f"no {e}" if isinstance(e, KeyError) else one_line(e)
            raise ParseError(
                f"{name!r} line {n} is not a row of icropt batch ({what}); "
                "use another --output or remove the file"
            ) from None
        keys[key] = row.get("error") is None
        pos += len(raw)
    return OutputScan(keys, pos, 0)
