"""The ``icropt`` command line.

Subcommands, one module each::

    icropt solve INPUT ...    optimal ICR of one object          (icropt.cli.solve)
    icropt gspace INPUT ...   picture of the graspable set G     (icropt.cli.gspace)
    icropt sweep INPUT ...    values over a range of frictions   (icropt.cli.sweep)
    icropt batch INPUT... -o FILE.jsonl   many objects and frictions on Dask  (icropt.cli.batch)

INPUT is a file holding WKT, GeoJSON or icropt's JSON form, ``-`` for standard
input, or ``example:NAME`` for a bundled example (see
:data:`icropt.shapes.EXAMPLES`).

Exit status (also :data:`EXIT_STATUS`):

* 0 -- success, including "no force-closure grasp exists";
* 1 -- internal error (a bug), one line ``icropt: internal error: ...``;
* 2 -- bad input or usage, one line ``icropt: error: <message>`` naming the problem;
* 3 -- solver trouble: a convex solver failed (not the input's fault): the
  certificate's (``--no-certify`` skips it) or, under ``--max-width``, a
  width-limited range's;
* 4 -- ``batch`` only: the output file is complete but some of its rows are
  errors (their ``error`` field says why);
* 5 -- the certificate disagrees with the exact optimum (a bug; nothing is
  printed as if certified); for ``batch``, when a row's error is such a
  disagreement (the output is complete, as for 4);
* 130 -- interrupted (Ctrl-C).
"""

from __future__ import annotations

import io
import os
import sys
import warnings
from collections.abc import Sequence
from typing import Any

from .._messages import CLI_LINE_CHARS, one_line
from .._version import __version__
from ..errors import CertificateError, ICRError, ICRWarning, ParameterError, SolverError
from . import batch, gspace, solve, sweep
from ._common import EXIT_CERTIFICATE, PROG, Parser, UsageError, write_stderr
from ._options import with_option_names

__all__ = ["main", "build_parser", "UsageError", "EXIT_STATUS"]

EXIT_OK, EXIT_INTERNAL, EXIT_USAGE, EXIT_SOLVER, EXIT_INTERRUPTED = 0, 1, 2, 3, 130
EXIT_ROW_ERRORS = batch.EXIT_ROW_ERRORS
#: Exit statuses of :func:`main` and what they mean.
EXIT_STATUS = {
    EXIT_OK: "success (including: no force-closure grasp exists)",
    EXIT_INTERNAL: "internal error (a bug; please report it)",
    EXIT_USAGE: "bad input or usage",
    EXIT_SOLVER: "a convex solver failed (the certificate's: rerun with --no-certify)",
    EXIT_ROW_ERRORS: "batch: the output is complete but some rows are errors",
    EXIT_CERTIFICATE: "the certificate disagrees with the exact optimum (a bug; please report it)",
    EXIT_INTERRUPTED: "interrupted",
}

#: Subcommand modules, each with ``add_parser(subparsers)``, in the order of ``--help``.
COMMANDS = (solve, gspace, sweep, batch)


def build_parser() -> Parser:
    """The command line's argument parser (its errors raise :class:`UsageError`).

    Returns
    -------
    argparse.ArgumentParser
        The ``icropt`` parser with one subcommand per module of :data:`COMMANDS`;
        each parsed namespace carries the subcommand's handler as ``func``.
        :func:`main` runs it and turns errors into exit statuses.
    """
    parser = Parser(
        prog=PROG,
        description="Exact optimal independent contact regions (ICRs) for two-finger "
        "force-closure grasps of polygons.",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for command in COMMANDS:
        command.add_parser(sub)
    return parser


def _error(message: Any, kind: str = "error") -> None:
    write_stderr(f"{PROG}: {kind}: {one_line(message, CLI_LINE_CHARS)}")


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    # icropt's own warnings (e.g. an input changed on reading) speak for themselves
    shown = message if issubclass(category, ICRWarning) else f"{category.__name__}: {message}"
    _error(shown, kind="warning")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments, without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status, one of :data:`EXIT_STATUS`: 0 on success, 2 for bad input
        or usage (one line ``icropt: error: ...`` on standard error), 3 when the
        certificate's solver fails, 5 when the certificate disagrees with the
        exact optimum, 1 for an internal error, 130 when interrupted.
    """
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            warnings.simplefilter("always", ICRWarning)  # each one line, whatever the filters
            parser = build_parser()
            args = parser.parse_args(None if argv is None else list(argv))
            if args.command is None:
                names = ", ".join(c.__name__.rsplit(".", 1)[-1] for c in COMMANDS)
                raise UsageError(f"no command given; use one of: {names} (see icropt --help)")
            return int(args.func(args))
    except UsageError as e:
        _error(e)
        return EXIT_USAGE
    except CertificateError as e:
        _error(with_option_names(str(e)), kind="certificate error")
        return EXIT_CERTIFICATE
    except SolverError as e:
        # the library names its keywords; here the options are what a user can change
        _error(with_option_names(str(e)), kind="solver error")
        return EXIT_SOLVER
    except ParameterError as e:
        # the library names its keywords; here the options are what a user can change
        _error(with_option_names(str(e)))
        return EXIT_USAGE
    except ICRError as e:
        _error(e)
        return EXIT_USAGE
    except SystemExit as e:  # --help, --version
        code = e.code
        if code is None:
            return EXIT_OK
        return code if isinstance(code, int) else EXIT_USAGE
    except KeyboardInterrupt:
        _error("interrupted", kind="error")
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # the reader went away (e.g. `icropt sweep ... | head`): stop quietly
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError, AttributeError, io.UnsupportedOperation):
            pass
        return EXIT_INTERNAL
    except Exception as e:  # a bug: report it on one line
        _error(f"{type(e).__name__}: {e}", kind="internal error")
        return EXIT_INTERNAL


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
