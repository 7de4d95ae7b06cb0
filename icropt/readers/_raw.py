"""What a reader hands to validation: raw rings, a note on what it did, and its warnings."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ._util import Parts


@dataclass
class Raw:
    """A reader's output before validation.

    Attributes
    ----------
    parts : list of list of (n, 2) ndarray
        For each polygon its shell, then its holes.
    multi : bool
        Whether to return a MultiPolygon.
    note : str or None
        One line on what the reader did (simplified, flattened, sliced), or None.
    details : dict
        The same as numbers (``n_vertices_before``, ``tolerance``, ...).
    warnings : list of str
        What the reader changed or found suspicious, one line each (``3 specks
        removed ...``); the entry point issues each as an
        :class:`~icropt.errors.InputWarning` naming the input.
    """

    parts: Parts
    multi: bool
    note: str | None = None
    details: dict[str, Any] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
