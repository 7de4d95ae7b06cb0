"""What a reader hands to validation: raw rings plus a note on what it did."""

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
    """

    parts: Parts
    multi: bool
    note: str | None = None
    details: dict[str, Any] = field(default_factory=dict)
