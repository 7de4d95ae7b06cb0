"""Checks of plain arguments shared by the public functions: a real number, a choice,
a length, each refused with a :class:`~icropt.errors.ParameterError` that names the
parameter (the solve's own options are checked in :mod:`icropt.options`)."""

from __future__ import annotations

import numpy as np

from ._messages import short_repr
from .errors import ParameterError

__all__ = ["real_number", "check_choice", "check_length"]


def real_number(name: str, value) -> float:
    """``value`` as a float, or a :class:`ParameterError` naming ``name``.

    Accepts Python and numpy real numbers (not bools); an integer too large
    for a float gives inf (then refused by the caller's range check).
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(
        value, (int, float, np.floating, np.integer)
    ):
        raise ParameterError(f"{name} must be a number, got {short_repr(value)}")
    try:
        return float(value)
    except OverflowError:
        return float("inf") if value > 0 else float("-inf")


def check_choice(name: str, value, choices) -> None:
    """Refuse ``value`` unless it is one of the strings ``choices``, naming ``name``."""
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(f"{name} must be one of {', '.join(choices)}; got {value!r}")


def check_length(name: str, value) -> float | None:
    """``value`` as a finite length >= 0 (None stays None), or an error naming ``name``."""
    if value is None:
        return None
    v = real_number(name, value)
    if not np.isfinite(v) or v < 0:
        raise ParameterError(
            f"{name} must be a finite length >= 0 or None; got {short_repr(value)}"
        )
    return v
