"""Reading object outlines (kept for compatibility: see :mod:`icropt.readers`).

:func:`load_geometry`, :func:`read_geometry_file` and :func:`geometry_to_json`
are those of :mod:`icropt.readers`, which also reads images, SVG, DXF and mesh
cross-sections, and each feature of a FeatureCollection
(:func:`~icropt.readers.iter_features`).
"""

from __future__ import annotations

from .readers import geometry_to_json, iter_features, load_geometry, read_geometry_file

__all__ = ["geometry_to_json", "iter_features", "load_geometry", "read_geometry_file"]
