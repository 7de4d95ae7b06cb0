"""Test oracles: brute forces that share no code with the optimiser, for the tests.

:mod:`icropt.testing.reference` enumerates every cell range of a small
configuration space in closed form (``exhaustive_optimum``, and
``exhaustive_width_optimum`` under a width limit);
:mod:`icropt.testing.range_programs` solves a convex program per range
(``exhaustive_convex_optimum``). Neither is used by a solve; both ship with the
package so that a user can check a result the way the tests do.
"""
