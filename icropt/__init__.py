"""icropt: optimal independent contact regions for two-fingered grasps of polygons.

Given a polygonal object (possibly with holes, possibly in several parts) and
a friction coefficient, icropt finds the two boundary intervals where two
fingers can be placed independently and still hold the object in force
closure, as large as possible, exactly, and certifies the answer with a
convex program.

The method is that of T. Phoka, P. Vongmasa, C. Nilwatchararang,
P. Pipattanasomporn and A. Sudsang, "Planning optimal independent contact
regions for two-fingered force-closure grasp of a polygon" (2007), with exact
optimisers for both of its criteria.
"""

from __future__ import annotations

# _interrupt first: on the command line, a Ctrl-C during the imports below ends in one line
from . import _interrupt, errors, shapes  # noqa: F401 (_interrupt: imported for its effect)
from ._version import __version__
from .api import grasp_margin, graspable_set, optimal_icr, top_icrs
from .errors import ICRError, ICRWarning, InputWarning
from .force_closure import geometric_force_closure, wrench_force_closure
from .geometry import GraspObject, Ring, grasp_object
from .readers import iter_features, load_geometry, read_geometry_file
from .results import ICR, Certificate, ContactRegion

__all__ = [
    "optimal_icr",
    "top_icrs",
    "graspable_set",
    "grasp_margin",
    "solve_many",
    "read_objects",
    "BatchRecord",
    "BatchItem",
    "plot_icr",
    "plot_configuration_space",
    "plot_result",
    "plot_three_finger",
    "three_finger_icr",
    "ThreeFingerICR",
    "ICR",
    "ContactRegion",
    "Certificate",
    "ICRError",
    "ICRWarning",
    "InputWarning",
    "GraspObject",
    "Ring",
    "grasp_object",
    "load_geometry",
    "read_geometry_file",
    "iter_features",
    "geometric_force_closure",
    "wrench_force_closure",
    "errors",
    "shapes",
    "__version__",
]


def __getattr__(name: str):
    # plotting imports matplotlib, batch threads and signals, the three-finger
    # search its own modules: load them only when asked for
    if name in ("plot_icr", "plot_configuration_space", "plot_result", "plot_three_finger"):
        from . import plotting

        return getattr(plotting, name)
    if name in ("three_finger_icr", "ThreeFingerICR"):
        from . import three_finger

        return getattr(three_finger, name)
    if name in ("solve_many", "read_objects", "BatchRecord", "BatchItem"):
        from . import batch

        return getattr(batch, name)
    raise AttributeError(f"module 'icropt' has no attribute {name!r}")
