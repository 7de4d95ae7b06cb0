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
* :func:`path_label` -- a file name, printable, its start cut;
* :func:`rename_keywords` -- a library message that names a keyword
  (``max_width``) with another name for it (the command line's
  ``--max-width``, from the table :data:`icropt.cli._options.OPTION_NAMES`).
"""

from __future__ import annotations

import re
from collections.abc import Mapping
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


def rename_keywords(message: str, names: Mapping[str, str] | None) -> str:
    """``message`` with each keyword of ``names`` that it names replaced by its name there.

    A message names a keyword in one of three ways, and only those are replaced:

    * ``option KEY`` (how a reader names its options when no names are given);
    * ``KEY`` where it cannot be a word of a sentence: it holds ``_`` or ``=``
      (``pixel_size``, ``certify=False``), not part of a longer name;
    * a plain word ``KEY`` followed by ``must``, ``is``, a quoted value or ``)``
      (``workers must be ...``, ``dashboard 'x' is not HOST:PORT``); elsewhere
      it stays a word (``the local cluster's workers``).

    Parameters
    ----------
    message : str
    names : mapping or None
        Keyword -> its name in ``message``'s place; None changes nothing.

    Examples
    --------
    >>> names = {"k": "--top", "pixel_size": "--pixel-size", "certify=False": "--no-certify"}
    >>> rename_keywords("k must be >= 1; got 0 (k is the number of sites)", names)
    '--top must be >= 1; got 0 (--top is the number of sites)'
    >>> rename_keywords("option pixel_size: retry with certify=False", names)
    '--pixel-size: retry with --no-certify'
    >>> rename_keywords("the k sites", names)
    'the k sites'
    """
    for key, name in (names or {}).items():
        k = re.escape(key)
        after = "" if re.search(r"[_=]", key) else r"(?=\)| must| is | ')"
        pattern = rf"\boption {k}\b|(?<![\w-]){k}(?![\w-]){after}"
        message = re.sub(pattern, lambda _, name=name: name, message)
    return message
