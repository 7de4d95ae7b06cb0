"""Every numerical tolerance used by icropt, in one place.

All lengths are relative to the object's size ``scale`` (the diagonal of its
bounding box), so results do not change when an object is scaled, translated
or rotated. Angles are in radians. (The readers of input files keep their own,
documented in :mod:`icropt.readers`.)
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

WINDOW_ATOL = 1e-9
"""The window of candidate normals of each edge
(:func:`~icropt.force_closure.half_planes.candidate_pairs`) is widened by this
angle beyond ``2 alpha`` (at most to ``pi``), so that rounding of the normals'
angles drops no pair whose friction cones overlap; the exact cone test then
decides each candidate.
:func:`~icropt.force_closure.half_planes.count_candidate_pairs` counts the few
pairs this angle lets in too."""

PARALLEL_ATOL = 1e-12
"""Two edges whose unit tangents' cross product (the sine of the angle between
them) is at most this are parallel for the exact width-limit curve of a cell
(:func:`icropt.width.width_limit_curve`): two lines, not an ellipse."""

NEAR_TANGENCY = 1e-6
"""Where ``W - h`` is below this fraction of ``W``, :func:`icropt.width.corner_cone`
and :func:`icropt.width.segment_interval` compute it exactly from the vertices
(:func:`icropt.geometry.gap_to_line`) instead of from the float unit normal."""

ROUNDING_ULPS = 8.0
"""A margin for rounding, in spacings of float64 numbers at the largest arc
length or coordinate involved: the optimiser's bounds on arc lengths are raised
by it (a bound must never fall below what it bounds), breakpoints of the
square margin closer than it are one (:func:`icropt.grasp_margin`), and the
fingertip's search for nearby edges grows its boxes by it (:mod:`icropt.reach`)."""

ON_BOUNDARY_RTOL = 1e-9
"""A contact point given to :func:`icropt.grasp_margin` is on the object's boundary
when it lies within this (times ``scale``) of it; a farther one is refused."""

REACH_RTOL = 1e-12
"""Tolerance of the disc fingertip's reachability test (:mod:`icropt.reach`),
times ``scale``: overlaps up to this depth count as touching, and unreachable
pieces no longer than this are dropped."""

MIN_PIECE_RTOL = 1e-9
"""Reachable pieces no longer than this (times ``scale``) are dropped
(:mod:`icropt.reach`)."""

WIDTH_RTOL = 0.0
"""Relative margin inside the width limit in the width-limited programs
(:mod:`icropt.two_finger.width_programs`): none, the returned regions are
checked and shrunk by the pipeline where rounding leaves them beyond the limit
(:func:`icropt.pipeline.build_result`); the value moves by about a hundred
times this margin where the limit binds."""

WIDTH_PROGRAM_TOL = 1e-11
"""Clarabel's gap (absolute and relative) and feasibility tolerances in the
width-limited programs (:mod:`icropt.two_finger.width_programs`)."""

INSET_RTOL = 1e-10
"""Each side of a returned rectangle is moved inwards by this fraction of the
rectangle's side, so that every contact pair of the returned regions is
strictly force closure (the exact optimum touches the boundary of G)."""

INSET_SHOWN = 1e-9
"""The certificate line of the text output says "before the inset" when the value
is lower than the combinatorial optimum by more than this (relative): the inset
is :data:`INSET_RTOL` of each side, more only on sides a few ulps of their ring
long."""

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

WRAP_RTOL = 1e-12
"""A stretch of boundary drawn on the configuration-space plot that ends past its
ring's length by no more than this (times the length) is drawn as one piece,
not wrapped round to the ring's start."""

REGION_END_RTOL = 1e-9
"""A region that holds no end normals is drawn with those of the edges a
relative this of its length inside its two ends."""
