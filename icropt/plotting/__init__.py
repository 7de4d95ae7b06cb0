"""Pictures of ICRs: the object with its contact regions, and the configuration space.

:func:`plot_icr` draws the object, the two fingers' contact regions and their
friction cones; :func:`plot_configuration_space` draws the graspable set G of
a ring pair over its fundamental domain, the grid of edge pairs (while it is
legible) and, when a result is given, its rectangle, optionally magnified in an
inset; :func:`plot_result` puts both side by side in one figure, the picture
``icropt solve --plot`` writes. :func:`plot_alternatives` draws the alternative
grasp sites of :func:`icropt.top_icrs`, numbered, and :func:`plot_three_finger`
the three regions of :func:`icropt.three_finger_icr` with their bounds (the
picture of ``icropt solve --fingers 3 --plot``).

The gripper options show in every picture: the boundary a fingertip of the
result's ``finger_radius`` cannot reach is drawn grey over the outline, and in
configuration space as grey bands (``u`` or ``u'`` unreachable); the opening
limit ``max_width`` is the curve ``|p(u) - p'(u')| = W``
(:func:`width_limit_curve`, exact per cell, in :mod:`icropt.width`).

Each function draws into a given matplotlib ``Axes`` or ``Figure`` (or a new
pyplot one), takes style keywords (``object_kw``, ``region_kw``, ``g_kw``, ...:
dictionaries of matplotlib properties laid over the defaults) and returns a
frozen record of what it drew (:class:`ICRPlot`, :class:`AlternativesPlot`,
:class:`ConfigurationSpacePlot`, :class:`ResultPlot`); none calls ``pyplot.show()``.

matplotlib is imported only when a function is called, so ``import icropt``
stays light.

The modules inside are private, each importing only those before it:
``_style`` (colours, sizes, default properties, the two-panel figure's widths),
``_labels`` (units in labels, number labels moved apart), ``_draw`` (drawing
shared by the plots), ``_three_finger`` (:func:`plot_three_finger`),
``_outline`` (:func:`plot_icr`, :func:`plot_alternatives`), ``_cspace``
(:func:`plot_configuration_space`) and ``_result`` (:func:`plot_result`).
"""

# every name the module had before it was split stays importable from here (those
# outside __all__ too, hence no F401)
# ruff: noqa: F401
from .._typing import Mode
from ..errors import ParameterError
from ..width import WIDTH_CURVE_BLOCK, WIDTH_CURVE_POINTS, width_limit_curve
from ._cspace import ConfigurationSpacePlot, plot_configuration_space
from ._draw import ICRPlot
from ._labels import LABEL_GAP_PX, LABEL_RINGS, UNKNOWN_UNIT, check_unit, length_label
from ._outline import AlternativesPlot, plot_alternatives, plot_icr
from ._result import ResultPlot, plot_result
from ._three_finger import plot_three_finger
from .style import (
    ALTERNATIVE_COLOURS,
    CONE_SIZE,
    FINGER_COLOURS,
    G_EDGE,
    G_FACE,
    GRID_COLOUR,
    GRID_MIN_CELL_POINTS,
    INSET_CONTEXT,
    INSET_SIZE,
    INSET_THRESHOLD,
    LABEL_OFFSET,
    OBJECT_EDGE,
    OBJECT_FACE,
    RECT_EDGE,
    THREE_FINGER_COLOURS,
    UNREACHABLE_COLOUR,
    WIDTH_COLOUR,
)

__all__ = [
    "plot_icr",
    "plot_alternatives",
    "plot_three_finger",
    "plot_configuration_space",
    "plot_result",
    "width_limit_curve",
    "ICRPlot",
    "AlternativesPlot",
    "ConfigurationSpacePlot",
    "ResultPlot",
    "FINGER_COLOURS",
    "THREE_FINGER_COLOURS",
    "ALTERNATIVE_COLOURS",
    "UNREACHABLE_COLOUR",
    "WIDTH_COLOUR",
    "GRID_MIN_CELL_POINTS",
    "INSET_THRESHOLD",
    "INSET_CONTEXT",
]

# the classes keep the name they had before the split (in reprs and pickles)
for _cls in (ICRPlot, AlternativesPlot, ConfigurationSpacePlot, ResultPlot):
    _cls.__module__ = __name__
del _cls
