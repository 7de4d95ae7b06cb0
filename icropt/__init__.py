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

from typing import TYPE_CHECKING

# _interrupt first: on the command line, a Ctrl-C during the imports below ends in one line
from . import _interrupt, errors, shapes  # noqa: F401 (_interrupt: imported for its effect)
from ._schema import schema, schema_names
from ._typing import Criterion, Kind, Mode, OutputFormat, ReaderFormat, ThreeFingerCriterion
from ._version import __version__
from .api import grasp_margin, graspable_set, optimal_icr, top_icrs
from .errors import ICRError, ICRWarning, InputWarning
from .force_closure import geometric_force_closure, wrench_force_closure
from .geometry import GraspObject, Ring, grasp_object
from .readers import iter_features, load_geometry, read_geometry_file
from .results import ICR, Certificate, ContactRegion

if TYPE_CHECKING:  # loaded on first use (module __getattr__), typed for checkers here
    from .batch import BatchItem, BatchRecord, read_objects, solve_many
    from .plotting import plot_configuration_space, plot_icr, plot_result, plot_three_finger
    from .three_finger import ThreeFingerICR, three_finger_icr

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
    "schema",
    "schema_names",
    "Criterion",
    "Mode",
    "Kind",
    "ThreeFingerCriterion",
    "ReaderFormat",
    "OutputFormat",
    "errors",
    "shapes",
    "__version__",
]

#: The names loaded on first use, by the module that holds them: plotting imports
#: matplotlib, batch threads and signals, the three-finger search its own modules.
_LAZY = {
    "plot_icr": "plotting",
    "plot_configuration_space": "plotting",
    "plot_result": "plotting",
    "plot_three_finger": "plotting",
    "three_finger_icr": "three_finger",
    "ThreeFingerICR": "three_finger",
    "solve_many": "batch",
    "read_objects": "batch",
    "BatchRecord": "batch",
    "BatchItem": "batch",
}


def __getattr__(name: str) -> object:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'icropt' has no attribute {name!r}")
    import importlib

    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value  # found directly from now on
    return value


def __dir__() -> list[str]:
    # the lazy names too: dir(icropt) and tab completion list them before their first use
    return sorted(set(globals()) | set(_LAZY))
