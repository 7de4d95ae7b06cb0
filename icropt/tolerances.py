"""Every numerical tolerance used by icropt, in one place.

All lengths are relative to the object's size ``scale`` (the diagonal of its
bounding box), so results do not change when an object is scaled, translated
or rotated. Angles are in radians.
"""

from __future__ import annotations

DUPLICATE_VERTEX_RTOL = 1e-12
"""Two consecutive vertices closer than this (times ``scale``) are one vertex."""

COLLINEAR_RTOL = 1e-12
"""Consecutive edges whose shared vertex lies within this (times ``scale``) of
the line through its neighbours, between them, are merged into one solver edge."""

SYMMETRY_RTOL = 1e-13
"""A ring is taken as mapped onto itself by a rotation that moves its vertex ``k``
to vertex ``k + p`` when every vertex lies within this (times ``scale``) of the
image of its first-period copy turned as often as needed, and every edge's
length within the same; its directions must agree within
:data:`CONE_OVERLAP_ATOL` (the friction cones' own resolution). A tenth of
:data:`CORNER_RTOL`, a hundred times the rounding of a regular polygon's
coordinates."""

CENTRE_RATIO = 8.0
"""An object whose bounding-box centre is farther than this many times its size
from the origin (per coordinate) is solved in coordinates centred on itself:
its vertices minus a point near its centre aligned to a power of two below
its size, a subtraction without rounding (:func:`icropt.grasp_object`)."""

MIN_RESOLUTION = 8.0
"""Least size of an object (its bounding-box diagonal) in units of the spacing
of float64 numbers at its largest coordinate: a smaller object lies so far
from the origin that its coordinates cannot hold its shape (the 2 x 1
rectangle beyond about 2.2e15), and is refused."""

CORNER_RTOL = 1e-12
"""A half-plane of a piece counts as satisfied at a cell corner when it is
violated by no more than this (times ``scale``); a thinner piece is empty."""

CONE_OVERLAP_ATOL = 1e-12
"""Two normals whose friction cones overlap by less than this angle give no grasp."""

INSET_RTOL = 1e-10
"""Each side of a returned rectangle is moved inwards by this fraction of the
rectangle's side, so that every contact pair of the returned regions is
strictly force closure (the exact optimum touches the boundary of G)."""

PRINT_ZERO_RTOL = 2 * INSET_RTOL
"""Text output (``icropt solve``, ``str(result)``) prints a coordinate or arc length
whose magnitude is at most this fraction of the object's longest ring as 0: it
is 0 up to the inset (a region's end lies inside the exact optimum by at most
:data:`INSET_RTOL` of its side, a side at most a ring long, plus a few ulps)."""

CERTIFICATE_RTOL = 1e-6
"""Relative gap allowed between the combinatorial optimum and its convex
certificate; a larger gap is a bug."""

MIN_SIZE = 1e-100
"""Smallest supported object size (bounding-box diagonal): below it, products
of lengths underflow into subnormal numbers."""

MAX_EXTENT = 1e100
"""Largest supported coordinate magnitude: beyond it, areas of configuration
space overflow."""

ISOLATED_MARGIN_RTOL = 1e-9
"""Relative margin (of a cell's size) on the extents of a piece in the bounds of
isolated cells (:func:`icropt.two_finger.bounds.isolated_bound` and
:func:`~icropt.two_finger.bounds.candidate_bound`), added to eight times the
pieces' length tolerance: the optimiser accepts points that close to a piece's lines."""

WIDTH_ULPS = 4.0
"""The returned regions' contact pairs may exceed a gripper's opening by this
many ulps of their coordinates: the rounding of the points themselves, which lie
on the object's edges only to an ulp (:func:`icropt.regions.regions_beyond`;
``docs/algorithms.md``, "From the rectangle to the regions")."""

MIN_SITE_RTOL = 1e-9
""":func:`icropt.top_icrs` stops before a site whose regions are shorter than this
fraction of the object's size: slivers, not places for a fingertip."""
