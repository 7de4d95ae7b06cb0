"""Helpers shared by the readers: ring labels, raw rings, checks of option values.

Every reader produces *raw rings*: for each polygon (part) a list of rings, the
shell first, each an ``(n, 2)`` float array of the coordinates exactly as given
(closing vertex repeated or not). Raw rings can hold what a shapely geometry
cannot (two-vertex rings, NaN), so that :mod:`icropt.readers.validate` can name
the ring that is wrong.
"""

from __future__ import annotations

import numbers
from typing import Any

import numpy as np

from .._messages import excerpt
from ..errors import NonFiniteError, ParameterError, ParseError

#: Raw rings: for each polygon its shell, then its holes, each an (n, 2) array.
Parts = list[list[np.ndarray]]


def type_name(value: Any) -> str:
    """Name the JSON-ish type of ``value`` for a message (``a string``, ``a list``, ...)."""
    if isinstance(value, str):
        return "a string"
    if isinstance(value, (bool, np.bool_)):
        return "a boolean"
    if value is None:
        return "null"
    if isinstance(value, (list, tuple)):
        return "a list"
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, numbers.Number):
        return "a number"
    return f"a {type(value).__name__}"


def plural(n: int, word: str) -> str:
    """``1 hole``, ``2 holes``."""
    return f"{n} {word}{'' if n == 1 else 's'}"


def xy(x: float, y: float) -> str:
    """Format a point for a message: ``(1.5, 0.2)``."""
    return f"({x:.6g}, {y:.6g})"


def place(p: int, h: int | None) -> str:
    """``polygon p exterior`` or ``polygon p hole h``."""
    return f"polygon {p} exterior" if h is None else f"polygon {p} hole {h}"


def label(k: int, p: int, h: int | None) -> str:
    """``ring k (polygon p exterior)`` or ``ring k (polygon p hole h)``."""
    return f"ring {k} ({place(p, h)})"


class RingCounter:
    """Ring numbers in shapely order, handed out while parsing."""

    def __init__(self) -> None:
        self.k = 0

    def next(self, p: int, h: int | None) -> str:
        """Return the label of the next ring, of polygon ``p`` (hole ``h`` or exterior)."""
        where = label(self.k, p, h)
        self.k += 1
        return where


class HugeInteger:
    """A JSON integer too long to convert (stands in for it until it is reported)."""

    def __init__(self, digits: int) -> None:
        self.digits = digits

    def __repr__(self) -> str:
        return f"<a {self.digits}-digit integer>"


def is_number(c: Any) -> bool:
    """Tell whether ``c`` is a real number and not a boolean."""
    return isinstance(c, numbers.Real) and not isinstance(c, (bool, np.bool_))


def ring_from_ndarray(a: np.ndarray, where: str) -> np.ndarray:
    """Return the (n, 2) float coordinates of an array of positions."""
    if a.dtype == object:
        return ring_from_sequence(a.tolist(), where)
    if a.dtype.kind not in "iuf":
        raise ParseError(f"{where}: expected an array of numbers, got an array of dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] not in (2, 3):
        raise ParseError(
            f"{where}: expected an (N, 2) array of vertices, got an array of shape {a.shape}"
        )
    return np.array(a[:, :2], dtype=float)


def ring_from_sequence(seq: list | tuple, where: str) -> np.ndarray:
    """Return the (n, 2) float coordinates of a list of ``[x, y]`` (or ``[x, y, z]``)."""
    out = np.empty((len(seq), 2), dtype=float)
    dim = None
    for i, item in enumerate(seq):
        pos = item.tolist() if isinstance(item, np.ndarray) and item.ndim == 1 else item
        if not isinstance(pos, (list, tuple)) or len(pos) not in (2, 3):
            raise ParseError(
                f"{where} vertex {i}: expected a pair of numbers [x, y], got {excerpt(pos)}"
            )
        for c in pos:
            if isinstance(c, HugeInteger):
                raise NonFiniteError(
                    f"{where} vertex {i} has a coordinate too large for a float "
                    f"(a {c.digits}-digit integer)"
                )
            if not is_number(c):
                what = "a string" if isinstance(c, str) else type(c).__name__
                raise ParseError(f"{where} vertex {i}: expected a number, got {what} {excerpt(c)}")
        if dim is None:
            dim = len(pos)
        elif len(pos) != dim:
            raise ParseError(
                f"{where} vertex {i} has {len(pos)} coordinates but vertex 0 has {dim}"
            )
        try:
            out[i, 0] = float(pos[0])
            out[i, 1] = float(pos[1])
        except OverflowError:
            raise NonFiniteError(
                f"{where} vertex {i} has a coordinate too large for a float"
            ) from None
    return out


def ring(value: Any, where: str) -> np.ndarray:
    """Return one ring's (n, 2) coordinates from a sequence or array of positions."""
    if isinstance(value, np.ndarray):
        return ring_from_ndarray(value, where)
    if isinstance(value, (list, tuple)):
        return ring_from_sequence(value, where)
    raise ParseError(
        f"{where}: expected a list of [x, y] vertices, got {type(value).__name__} {excerpt(value)}"
    )


def positive(name: str, value: Any, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a finite float > 0 (or >= 0), else raise naming ``name``."""
    if not is_number(value) or not np.isfinite(float(value)):
        raise ParameterError(f"{name} must be a finite number, got {excerpt(value)}")
    v = float(value)
    if v < 0 or (v == 0 and not allow_zero):
        raise ParameterError(f"{name} must be {'>= 0' if allow_zero else '> 0'}, got {v:g}")
    return v


def max_depth(text: str, opening: bytes, closing: bytes) -> int:
    """Return the deepest nesting of brackets in ``text`` (``opening``/``closing`` characters).

    Notes
    -----
    O(n) for n characters, in C and numpy: the text is reduced to its brackets
    first (``bytes.translate``), then their running count is taken.
    """
    data = text.encode("utf-8", "surrogatepass")
    keep = opening + closing
    brackets = data.translate(None, bytes(set(range(256)) - set(keep)))
    if not brackets:
        return 0
    b = np.frombuffer(brackets, dtype=np.uint8)
    step = np.isin(b, np.frombuffer(opening, dtype=np.uint8)).astype(np.int32) * 2 - 1
    return int(np.cumsum(step, dtype=np.int64).max())


def missing_extra(what: str, package: str) -> ParseError:
    """The one-line error for a reader whose optional package is not installed."""
    return ParseError(
        f"reading {what} needs the optional extra: pip install 'icropt[io]' (package {package!r})"
    )
