"""The text helpers of messages: one line, cut to a length, values quoted briefly.

Every error, warning and note of the package is made one line and cut by
these, so that the length limits and the way a message quotes a value are
written once:

* :func:`one_line` -- a message on one line (every run of whitespace one
  space), cut to a limit when given: :data:`MESSAGE_CHARS` for a reader's
  message, :data:`CLI_LINE_CHARS` for a line the command line prints;
* :func:`cut` -- a text cut to a limit, ``...`` at its end;
* :func:`excerpt` -- a short, printable description of any value, however
  large, deep or binary (what the readers quote of their input);
* :func:`short_repr` -- a one-line ``repr`` of an option's value;
* :func:`path_label` -- a file name, printable, its start cut.
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: Longest excerpt of the input that a message quotes.
EXCERPT_CHARS = 32
#: Longest message a reader raises (a path or excerpt never makes it longer).
MESSAGE_CHARS = 300
#: Longest error or warning line the command line prints (longer messages are cut).
CLI_LINE_CHARS = 500


def cut(text: str, limit: int) -> str:
    """``text`` if it is at most ``limit`` characters long, else its start and ``...``,
    ``limit`` characters in all.

    Examples
    --------
    >>> cut("abcdefgh", 8), cut("abcdefgh", 7)
    ('abcdefgh', 'abcd...')
    """
    return text if len(text) <= limit else text[: limit - 3] + "..."


def one_line(text: Any, limit: int | None = None) -> str:
    """``str(text)`` on one line: every run of whitespace (newlines too) one space; cut
    to ``limit`` characters (:func:`cut`) when given.

    Examples
    --------
    >>> one_line("Clarabel failed\\n  on the LP"), one_line("a  b c d e f", 8)
    ('Clarabel failed on the LP', 'a b c...')
    """
    line = " ".join(str(text).split())
    return line if limit is None else cut(line, limit)


def _printable(text: str) -> str:
    """``text`` with each control character escaped (``\\n``, ``\\x00``)."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def excerpt(value: Any, limit: int = EXCERPT_CHARS) -> str:
    """Return a short, printable, one-line description of ``value`` for a message.

    Never recurses deeper than two levels, never converts a huge integer to
    text (Python refuses beyond 4300 digits) and escapes control characters,
    so that it is safe on any input, however large, deep or binary.
    """
    return one_line(_printable(_describe(value, 2)), limit)


def _describe(value: Any, depth: int) -> str:
    if isinstance(value, (bool, np.bool_)) or value is None:
        return repr(value)
    if isinstance(value, (int, np.integer)):
        v = int(value)
        if v.bit_length() > 100:
            return f"<an integer of about {int(v.bit_length() * 0.30103) + 1} digits>"
        return str(v)
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, str):
        return repr(value[: EXCERPT_CHARS + 1])
    if isinstance(value, (bytes, bytearray)):
        return repr(bytes(value[: EXCERPT_CHARS + 1]))
    if isinstance(value, (list, tuple)):
        if depth == 0:
            return "[...]" if value else "[]"
        items = ", ".join(_describe(v, depth - 1) for v in value[:4])
        more = ", ..." if len(value) > 4 else ""
        return f"[{items}{more}]"
    if isinstance(value, dict):
        if depth == 0:
            return "{...}" if value else "{}"
        keys = list(value)[:3]
        items = ", ".join(f"{_describe(k, 0)}: {_describe(value[k], depth - 1)}" for k in keys)
        more = ", ..." if len(value) > 3 else ""
        return "{" + items + more + "}"
    if isinstance(value, np.ndarray):
        return f"<array of shape {value.shape}>"
    return f"<{type(value).__name__}>"


def short_repr(value: Any, limit: int = 40) -> str:
    """A one-line ``repr`` of ``value``, cut to ``limit`` characters."""
    return one_line(repr(value), limit)


def path_label(name: str, limit: int = 120) -> str:
    """Return ``repr(name)`` with control characters escaped, its start cut past ``limit``."""
    text = _printable(name)
    if len(text) > limit - 2:
        text = "..." + text[-(limit - 5) :]
    return repr(text)
