"""Force closure of two contacts with Coulomb friction, in the two forms icropt uses.

* :mod:`~icropt.force_closure.checks` -- the point checkers
  :func:`geometric_force_closure` and :func:`wrench_force_closure` (public; what
  the tests sample every returned region with) and :func:`friction_half_angle`;
* :mod:`~icropt.force_closure.half_planes` -- the condition the solver builds
  the configuration space from: per edge pair, the friction cones' angular
  window and the two half-planes of the graspable piece.

A change of the condition goes into both, and the tests compare them
(``tests/test_force_closure.py``, ``tests/test_cells.py``). Three fingers have
their own test, :mod:`icropt.three_finger._closure`.
"""

from .checks import (
    NONE,
    SQUEEZE,
    STRETCH,
    friction_half_angle,
    geometric_force_closure,
    wrench_force_closure,
)

__all__ = [
    "SQUEEZE",
    "STRETCH",
    "NONE",
    "friction_half_angle",
    "geometric_force_closure",
    "wrench_force_closure",
]
