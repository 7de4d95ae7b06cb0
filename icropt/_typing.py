"""The string options of the public API as ``Literal`` types, for type checkers.

Exported from :mod:`icropt` (``icropt.Criterion``, ``icropt.Mode``, ...): a
misspelt option (``criterion="areaa"``) then fails the type check, not only
the call. Each alias lists exactly the values the function accepts at run
time (``tests/test_typing.py`` checks that they agree).
"""

from __future__ import annotations

from typing import Literal

__all__ = ["Criterion", "Mode", "Kind", "ThreeFingerCriterion", "ReaderFormat", "OutputFormat"]

#: ``criterion`` of :func:`icropt.optimal_icr`, :func:`icropt.top_icrs` and
#: :func:`icropt.solve_many`: maximise ``a * b`` or ``min(a, b)``.
Criterion = Literal["area", "square"]
#: ``mode``: which grasps count (fingers pushing towards each other, away, or either).
Mode = Literal["both", "squeeze", "stretch"]
#: ``ICR.kind``: whether the region's grasps squeeze or stretch the object.
Kind = Literal["squeeze", "stretch"]
#: ``criterion`` of :func:`icropt.three_finger_icr`: the shortest of the three regions.
ThreeFingerCriterion = Literal["cube"]
#: ``format`` of :func:`icropt.readers.read_outline`: the reader to use.
ReaderFormat = Literal["text", "image", "svg", "dxf", "mesh"]
#: ``icropt solve --format``: a summary, the result as JSON, or GeoJSON.
OutputFormat = Literal["text", "json", "geojson"]
