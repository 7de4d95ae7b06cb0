"""The text helpers of messages: one line, cut to a length, values quoted briefly.

Every error, warning and note of the package goes through these, so that a
message's length limits and the way it quotes a value are written once:
:func:`clip` (a message on one line, at most :data:`MESSAGE_CHARS` long),
:func:`excerpt` (a short, printable description of any value, however large or
binary), :func:`short` (a one-line ``repr``) and :func:`path_label` (a file name,
its start cut).
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: Longest excerpt of the input that a message quotes.
EXCERPT_CHARS = 32
#: Longest message a reader raises (a path or excerpt never makes it longer).
MESSAGE_CHARS = 300


def excerpt(value: Any, limit: int = EXCERPT_CHARS) -> str:
    """Return a short, printable, one-line description of ``value`` for a message.

    Never recurses deeper than two levels, never converts a huge integer to
    text (Python refuses beyond 4300 digits) and escapes control characters,
    so that it is safe on any input, however large, deep or binary.
    """
    text = _describe(value, 2)
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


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


def clip(message: str, limit: int = MESSAGE_CHARS) -> str:
    """Return ``message`` on one line, at most ``limit`` characters long."""
    text = " ".join(str(message).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def path_label(name: str, limit: int = 120) -> str:
    """Return ``repr(name)`` with control characters escaped, its start cut past ``limit``."""
    text = "".join(c if c.isprintable() else repr(c)[1:-1] for c in name)
    if len(text) > limit - 2:
        text = "..." + text[-(limit - 5) :]
    return repr(text)


def short(value, limit: int = 40) -> str:
    """A one-line ``repr`` of ``value``, cut to ``limit`` characters."""
    text = " ".join(repr(value).split())
    return text if len(text) <= limit else text[: limit - 3] + "..."
