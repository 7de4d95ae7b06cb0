"""Ctrl-C while the command line is still importing: one line and exit status 130.

:func:`icropt.cli.main` turns a ``KeyboardInterrupt`` into ``icropt: error:
interrupted`` and exit status 130, but the ``icropt`` script imports the
package (numpy, shapely, ...: most of a second) before ``main`` runs, and a
Ctrl-C then would end in a traceback. ``icropt/__init__.py`` imports this
module first, which calls :func:`install`: when the running program is the command line
(the ``icropt`` script, or ``python -m icropt``) it sets a
:data:`sys.excepthook` that handles exactly that case and leaves every other
exception, and every other program importing icropt, alone.
"""

from __future__ import annotations

import os
import sys

__all__ = ["install", "is_command_line"]

#: Exit status of an interrupted command, as :data:`icropt.cli.EXIT_STATUS`.
EXIT_INTERRUPTED = 130
#: Names of the command line's script (``sys.argv[0]``'s file name).
SCRIPT_NAMES = ("icropt", "icropt.exe", "icropt-script.py")


def is_command_line() -> bool:
    """Whether this process is the ``icropt`` command line."""
    if os.path.basename(sys.argv[0] if sys.argv else "") in SCRIPT_NAMES:
        return True
    orig = list(getattr(sys, "orig_argv", ()))
    for k, arg in enumerate(orig[:-1]):
        if arg == "-m":
            return orig[k + 1] in ("icropt", "icropt.cli")
    return False


def _interrupted() -> None:
    """One line on standard error, and exit with status 130 at once."""
    try:
        sys.stderr.write("icropt: error: interrupted\n")
        sys.stderr.flush()
    except (AttributeError, OSError, ValueError):  # no standard error
        pass
    os._exit(EXIT_INTERRUPTED)


def _excepthook(previous):
    def hook(exc_type, exc, tb):
        if exc_type is not None and issubclass(exc_type, KeyboardInterrupt):
            _interrupted()
        previous(exc_type, exc, tb)

    return hook


def _unraisablehook(previous):
    # a Ctrl-C inside an import lock's callback is "unraisable": it would be
    # printed with a traceback, and the import would go on
    def hook(unraisable):
        if isinstance(unraisable.exc_value, KeyboardInterrupt):
            _interrupted()
        previous(unraisable)

    return hook


def install() -> None:
    """Handle a Ctrl-C that reaches the top level of the command line (see the module)."""
    if is_command_line():
        sys.excepthook = _excepthook(sys.excepthook)
        sys.unraisablehook = _unraisablehook(sys.unraisablehook)


install()
