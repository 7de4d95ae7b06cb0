"""The exact two-finger optimiser: the best rectangle or square inside G.

Given the configuration space of one ring pair (:mod:`icropt.cspace`), the
modules of this package find the largest axis-parallel rectangle (criterion
``"area"``) or square (``"square"``) inside G, exactly:

* :mod:`~icropt.two_finger.optimum` -- :func:`optimise`, the best-first search
  over cell ranges, returning an :class:`Optimum`;
* :mod:`~icropt.two_finger.closed_form` -- the best rectangle of one fixed
  cell range in closed form, and the upper bounds that prune the search;
* :mod:`~icropt.two_finger.range_max` -- range-maximum queries (a vectorised
  segment tree) over the corner thresholds;
* :mod:`~icropt.two_finger.maximal_rectangles` -- the interior grid vertices
  of G and the maximal rectangles they form;
* :mod:`~icropt.two_finger.trims` -- the candidate ranges inside each maximal
  rectangle;
* :mod:`~icropt.two_finger.width_programs` -- the best rectangle of a cell
  range within a gripper's width limit (a second-order cone program);
* :mod:`~icropt.two_finger.margin` -- the largest square centred at a grasp
  (:func:`icropt.grasp_margin`).

The three-finger optimiser is its own package, :mod:`icropt.three_finger`.
"""

from .margin import centred_square
from .optimum import Optimum, optimise

__all__ = ["Optimum", "optimise", "centred_square"]
