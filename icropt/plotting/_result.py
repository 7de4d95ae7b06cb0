""":func:`plot_result`: the object and configuration space side by side in one figure
(the picture of ``icropt solve --plot``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ParameterError
from ._cspace import ConfigurationSpacePlot, plot_configuration_space
from ._draw import ICRPlot, check_results
from ._labels import check_unit, separate_labels
from ._outline import AlternativesPlot, plot_alternatives, plot_icr
from .style import domain_width, figure_size, panel_width

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from ..results import ICR


@dataclass(frozen=True, eq=False)
class ResultPlot:
    """What :func:`plot_result` drew: one figure, two panels.

    Attributes
    ----------
    figure : matplotlib.figure.Figure
    icr : ICRPlot or None
        The left panel, the object with its regions; None when alternatives
        were drawn instead.
    configuration_space : ConfigurationSpacePlot
        The right panel, G with the rectangle (and the alternatives' rectangles).
    alternatives : AlternativesPlot or None
        The left panel when ``plot_result`` was given the results of
        :func:`icropt.top_icrs`, else None.
    """

    figure: Figure
    icr: ICRPlot | None
    configuration_space: ConfigurationSpacePlot
    alternatives: AlternativesPlot | None = None


def plot_result(
    result: ICR | Sequence[ICR],
    fig: Figure | None = None,
    *,
    inset: bool | str = "auto",
    figsize: tuple[float, float] | None = None,
    icr_kw: Mapping[str, Any] | None = None,
    configuration_space_kw: Mapping[str, Any] | None = None,
    unit: str | None = None,
) -> ResultPlot:
    """Draw the picture ``icropt solve --plot`` writes: the object beside G.

    Parameters
    ----------
    result : ICR or sequence of ICR
        A result of :func:`icropt.optimal_icr`, with its geometry; or the
        results of :func:`icropt.top_icrs` (at least one), drawn numbered
        (:func:`plot_alternatives`) beside G of the first one's ring pair with
        every alternative's rectangle on it.
    fig : matplotlib.figure.Figure, optional
        An empty figure to draw into, e.g. ``matplotlib.figure.Figure()`` to
        stay off pyplot; by default a new pyplot figure with
        ``layout="constrained"``. Its size is set to ``figsize``.
    inset : bool or "auto"
        The configuration-space panel's inset (see
        :func:`plot_configuration_space`); "auto" magnifies small rectangles
        (and draws none for a sequence, where it would hide the others).
    figsize : (float, float), optional
        Width and height in inches; default 6 inches high and as wide as the
        object's and the configuration space's proportions ask (at most 16).
    icr_kw, configuration_space_kw : dict, optional
        Further keywords of :func:`plot_icr` (of :func:`plot_alternatives` for
        a sequence) and :func:`plot_configuration_space` (e.g.
        ``{"show_cones": False}``, ``{"g_kw": {"facecolor": "gold"}}``).
    unit : str, optional
        The object's length unit (``"mm"``), in both panels (see
        :func:`plot_icr`); None: "units of the input".

    Returns
    -------
    ResultPlot
        The figure and both panels' :class:`ICRPlot` (or :class:`AlternativesPlot`)
        and :class:`ConfigurationSpacePlot`.

    Raises
    ------
    icropt.errors.ParameterError
        If ``result`` carries no geometry (or is an empty sequence), ``fig``
        already holds axes, or for a bad ``figsize`` or keyword.

    Notes
    -----
    The right panel shows the ring pair of the result's regions ((0, 0) when
    no grasp exists); computing its G dominates the running time (see
    :func:`icropt.graspable_set`). Panel widths follow the object's bounding
    box and the domain ``L x L'``, each clipped to a ratio in [0.6, 2].

    References
    ----------
    .. [1] T. Phoka et al., 2007, Fig. 5 and 6 (the same two views).

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> import icropt
    >>> res = icropt.optimal_icr(icropt.shapes.letter_a(), 20, certify=False)
    >>> drawn = icropt.plot_result(res, Figure())
    >>> len(drawn.figure.axes), drawn.configuration_space.inset is None
    (2, True)

    The alternatives of :func:`icropt.top_icrs`, numbered:

    >>> sites = icropt.top_icrs("POLYGON ((0 0, 2 0, 2 1, 0 1, 0 0))", 3, certify=False)
    >>> drawn = icropt.plot_result(sites, Figure())
    >>> drawn.icr is None, len(drawn.alternatives.regions), len(drawn.configuration_space.labels)
    (True, 3, 3)
    """
    from ..results import ICR
    from ..three_finger import ThreeFingerICR

    if isinstance(result, ThreeFingerICR):
        raise ParameterError(
            "plot_result draws a two-finger result beside its configuration space; "
            "draw a three-finger result with plot_three_finger"
        )
    alternatives = None
    if not isinstance(result, ICR) and isinstance(result, (list, tuple)):
        alternatives = check_results(result, "result")
        result = alternatives[0]
    if getattr(result, "geometry", None) is None:
        raise ParameterError("plot_result needs a result with its geometry (from optimal_icr)")
    if figsize is not None:
        try:
            w, h = (float(v) for v in figsize)
        except (TypeError, ValueError):
            raise ParameterError(
                f"figsize must be (width, height) in inches; got {figsize!r}"
            ) from None
        if not (np.isfinite([w, h]).all() and w > 0 and h > 0):
            raise ParameterError(f"figsize must be two positive numbers; got {figsize!r}")
    for name, kw in (("icr_kw", icr_kw), ("configuration_space_kw", configuration_space_kw)):
        if kw is not None and not isinstance(kw, Mapping):
            raise ParameterError(f"{name} must be a dict of keywords; got {kw!r}")
    if fig is not None and fig.axes:
        raise ParameterError("plot_result needs an empty figure; this one already has axes")
    unit = check_unit(unit)
    icr_kw = {"unit": unit, **(icr_kw or {})}
    cspace_kw = {"inset": inset, "unit": unit, **(configuration_space_kw or {})}

    minx, miny, maxx, maxy = result.geometry.bounds
    widths = [panel_width(maxx - minx, maxy - miny), 1.0]
    if result.regions is not None:
        lengths = {int(r["ring"]): float(r["length"]) for r in result.rings}
        L1 = lengths.get(result.regions[0].ring, 1.0)
        L2 = lengths.get(result.regions[1].ring, 1.0)
        widths[1] = domain_width(L1, L2)
    if figsize is None:
        figsize = figure_size(widths)
    if fig is None:
        import matplotlib.pyplot as plt

        fig = plt.figure(layout="constrained")
    fig.set_size_inches(*figsize)
    left, right = fig.subplots(1, 2, width_ratios=widths)
    if alternatives is not None:
        alt = plot_alternatives(alternatives, ax=left, **icr_kw)
        if inset == "auto" and "inset" not in (configuration_space_kw or {}):
            cspace_kw["inset"] = False  # it would hide the other alternatives' rectangles
        cspace = plot_configuration_space(
            result=result, ax=right, alternatives=alternatives, **cspace_kw
        )
        # the labels apart for the final layout (constrained layout moves the panels)
        fig.draw_without_rendering()
        separate_labels(left, [t for pair in alt.labels for t in pair])
        separate_labels(right, cspace.labels)
        return ResultPlot(figure=fig, icr=None, configuration_space=cspace, alternatives=alt)
    icr = plot_icr(result, ax=left, **icr_kw)
    cspace = plot_configuration_space(result=result, ax=right, **cspace_kw)
    return ResultPlot(figure=fig, icr=icr, configuration_space=cspace)
