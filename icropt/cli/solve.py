"""``icropt solve``: the optimal ICR of one object, or its best alternative grasp sites."""

from __future__ import annotations

import argparse
from typing import Any

from .._text import (
    header,
    region_lines,
    solve_text,
    three_finger_text,
    time_line,
    top_text,
    value_text,
)
from ..options import CRITERIA
from ._common import (
    PLOT_HELP,
    add_friction,
    add_input,
    add_mode,
    add_simplify,
    check_plot_path,
    friction,
    json_text,
    load_source,
    offscreen_figure,
    save_figure,
    unit_line,
    write_stderr,
    write_stdout,
)
from ._fingers import THREE_FINGER_CRITERIA, add_fingers, check_fingers, three_finger_keywords
from ._gripper import add_gripper, gripper_keywords, top_keywords

#: Output formats of ``solve --format``.
FORMATS = ("text", "json", "geojson")


def add_parser(sub) -> None:
    """Register ``solve`` on the subparsers ``sub``."""
    p = sub.add_parser(
        "solve",
        help="compute the optimal ICR of an object",
        description="Compute the optimal independent contact regions of an object.",
    )
    add_input(p)
    add_friction(p)
    p.add_argument(
        "--criterion",
        choices=CRITERIA + THREE_FINGER_CRITERIA,
        default=None,
        help="maximise a*b (area) or min(a, b) (square) of the regions' lengths (default "
        "area); with --fingers 3, min(a, b, c) (cube, the default and only one)",
    )
    add_mode(p)
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="text",
        help="output format: a summary, the result as JSON, or the object and both "
        "regions as a GeoJSON FeatureCollection (default text); with --top, every "
        "alternative",
    )
    p.add_argument(
        "--plot",
        metavar="FILE",
        default=None,
        help=f"write a picture to FILE {PLOT_HELP}",
    )
    p.add_argument(
        "--no-certify",
        action="store_true",
        help="skip the convex cross-check of the optimum (faster, same answer)",
    )
    add_simplify(p)
    add_gripper(p, top=True)
    add_fingers(p)
    p.set_defaults(func=run)


_header = header
_value_text = value_text
_region_lines = region_lines
_time_line = time_line


def _solve_text(res, spec: str, note: str | None, unit: str | None = None) -> str:
    """``solve``'s text (:func:`icropt._text.solve_text`, as ``str(res)``), with the
    line on the input's unit when the reader knows it."""
    return solve_text(res, spec, note, units=unit_line(unit, res.criterion))


def _top_text(
    results,
    top: int,
    empty,
    spec: str,
    note: str | None,
    separation: float | None = None,
    unit: str | None = None,
) -> str:
    """``solve --top K`` as text (:func:`icropt._text.top_text`)."""
    first = results[0] if results else empty
    return top_text(results, top, empty, spec, note, separation, unit_line(unit, first.criterion))


def _three_finger_text(res, spec: str, note: str | None, unit: str | None = None) -> str:
    """``solve --fingers 3``'s text (:func:`icropt._text.three_finger_text`, as
    ``str(res)``), with the line on the input's unit when the reader knows it."""
    return three_finger_text(res, spec, note, units=unit_line(unit, res.criterion))


def json_document(
    res, spec: str, simplified: float | None, source: dict | None = None
) -> dict[str, Any]:
    """``solve --format json``: ``res.to_dict()`` with the CLI's ``input``, ``simplified``
    and ``source``.

    Parameters
    ----------
    res : ICR or ThreeFingerICR
        The result printed.
    spec : str
        INPUT as given on the command line.
    simplified : float or None
        The ``--simplify`` tolerance.
    source : dict, optional
        How INPUT was read (:class:`icropt.cli._common.Loaded` ``source``:
        the reader's format, note and details); left out when None.

    Returns
    -------
    dict
        A document of ``icropt/schemas/solve.schema.json`` (for three fingers,
        ``solve-three-finger.schema.json``).
    """
    d = res.to_dict()
    head = {k: d.pop(k) for k in ("schema_version", "icropt_version")}
    read = {} if source is None else {"source": source}
    return {**head, "input": spec, "simplified": simplified, **read, **d}


def geojson_document(res, spec: str, simplified: float | None) -> dict[str, Any]:
    """``solve --format geojson``: ``res.__geo_interface__`` with the CLI's keys.

    Parameters
    ----------
    res : ICR or ThreeFingerICR
        The result printed.
    spec : str
        INPUT as given on the command line.
    simplified : float or None
        The ``--simplify`` tolerance.

    Returns
    -------
    dict
        A GeoJSON FeatureCollection (``icropt/schemas/solve-geojson.schema.json``,
        for three fingers ``solve-three-finger-geojson.schema.json``): the
        object (its properties the result's summary plus ``input`` and
        ``simplified``), then each finger's region as a LineString.
    """
    gj = res.__geo_interface__
    obj = gj["features"][0]
    obj["properties"] = {**obj["properties"], "input": spec, "simplified": simplified}
    return gj


def top_json_document(
    results,
    top: int,
    empty,
    spec: str,
    simplified: float | None,
    source: dict | None = None,
    separation: float | None = None,
) -> dict[str, Any]:
    """``solve --top K --format json``: every alternative's ``ICR.to_dict()`` in a list.

    Parameters
    ----------
    results : tuple of ICR
        The alternatives (:func:`icropt.top_icrs`), possibly none.
    top : int
        K as asked.
    empty : ICR or None
        The value-0 result, used for the problem's keys when there is no alternative.
    spec : str
        INPUT as given on the command line.
    simplified : float or None
        The ``--simplify`` tolerance.
    source : dict, optional
        As for :func:`json_document`.
    separation : float, optional
        ``--separation``; left out when None.

    Returns
    -------
    dict
        A document of ``icropt/schemas/solve-top.schema.json``.
    """
    from .._version import __version__
    from ..results import SCHEMA_VERSION

    first = results[0] if results else empty
    return {
        "schema_version": SCHEMA_VERSION,
        "icropt_version": __version__,
        "input": spec,
        "simplified": simplified,
        **({} if source is None else {"source": source}),
        "top": int(top),
        "criterion": first.criterion,
        "half_angle_deg": float(first.half_angle_deg),
        "mu": float(first.mu),
        "mode": first.mode,
        "max_width": first.max_width,
        "finger_radius": first.finger_radius,
        **({} if separation is None else {"separation": float(separation)}),
        "n_results": len(results),
        "results": [r.to_dict() for r in results],
    }


def top_geojson_document(
    results, top: int, empty, spec: str, simplified: float | None, separation: float | None = None
) -> dict[str, Any]:
    """``solve --top K --format geojson``: the object, then each alternative's two regions.

    Parameters
    ----------
    results, top, empty, spec, simplified, separation
        As for :func:`top_json_document`.

    Returns
    -------
    dict
        A GeoJSON FeatureCollection (``icropt/schemas/solve-top-geojson.schema.json``):
        the object, its properties the problem, ``input``, ``simplified``,
        ``top``, ``n_results`` and ``values``; then for alternative k = 1, 2,
        ... finger 1's and finger 2's regions as LineStrings whose properties
        carry ``alternative`` (k), ``value`` and ``kind``.
    """
    first = results[0] if results else empty
    gj = first.__geo_interface__
    obj = gj["features"][0]
    props = {k: v for k, v in obj["properties"].items() if k not in ("value", "kind")}
    obj["properties"] = {
        **props,
        "input": spec,
        "simplified": simplified,
        "top": int(top),
        **({} if separation is None else {"separation": float(separation)}),
        "n_results": len(results),
        "values": [float(r.value) for r in results],
    }
    features = [obj]
    for k, res in enumerate(results):
        for f in res.__geo_interface__["features"][1:]:
            f["properties"] = {
                "role": f["properties"]["role"],
                "alternative": k + 1,
                "value": float(res.value),
                **{key: v for key, v in f["properties"].items() if key != "role"},
            }
            features.append(f)
    return {"type": "FeatureCollection", "features": features}


def _solve(geom, args, half_angle, mu, top_kw):
    """The result(s): ``(results, empty)``; ``results`` None without --top."""
    from ..api import optimal_icr, top_icrs

    options = dict(
        half_angle_deg=half_angle,
        mu=mu,
        criterion=args.criterion,
        mode=args.mode,
        certify=not args.no_certify,
        **gripper_keywords(args),
    )
    if args.top is None:
        return None, optimal_icr(geom, **options)
    results = top_icrs(geom, args.top, **options, **top_kw)
    # nothing at all: the value-0 result still says what was solved (rings, reach)
    return results, None if results else optimal_icr(geom, **options)


def _run_three_finger(args: argparse.Namespace, half_angle, mu, fmt) -> int:
    """``solve --fingers 3``: :func:`icropt.three_finger_icr`, printed and drawn."""
    from ..three_finger import three_finger_icr

    loaded = load_source(args)
    geom, note, source = loaded
    res = three_finger_icr(geom, half_angle, mu=mu, **three_finger_keywords(args))
    if args.plot is not None:
        from ..plotting import plot_three_finger
        from ..plotting.style import figure_size, panel_width

        fig = offscreen_figure()
        minx, miny, maxx, maxy = res.geometry.bounds
        fig.set_size_inches(*figure_size([panel_width(maxx - minx, maxy - miny)]))
        plot_three_finger(res, fig.subplots(), unit=loaded.unit)
        save_figure(fig, args.plot, fmt)
    if args.format == "json":
        write_stdout(json_text(json_document(res, args.input, args.simplify, source)))
    elif args.format == "geojson":
        write_stdout(json_text(geojson_document(res, args.input, args.simplify)))
    else:
        write_stdout(_three_finger_text(res, args.input, note, loaded.unit))
    if args.plot is not None and args.format == "text":
        write_stderr(f"picture written to {args.plot}")
    return 0


def run(args: argparse.Namespace) -> int:
    half_angle, mu = friction(args)
    check_fingers(args, top=True)
    fmt = check_plot_path(args.plot)
    if args.fingers == 3:
        return _run_three_finger(args, half_angle, mu, fmt)
    if args.criterion is None:
        args.criterion = "area"
    top_kw = top_keywords(args)
    loaded = load_source(args)
    geom, note, source = loaded
    results, res = _solve(geom, args, half_angle, mu, top_kw)
    if args.plot is not None:
        from ..plotting import plot_result

        fig = offscreen_figure()
        plot_result(list(results) if results else res, fig, unit=loaded.unit)
        save_figure(fig, args.plot, fmt)
    if results is not None:
        if args.format == "json":
            doc = top_json_document(
                results, args.top, res, args.input, args.simplify, source, args.separation
            )
            write_stdout(json_text(doc))
        elif args.format == "geojson":
            doc = top_geojson_document(
                results, args.top, res, args.input, args.simplify, args.separation
            )
            write_stdout(json_text(doc))
        else:
            write_stdout(
                _top_text(results, args.top, res, args.input, note, args.separation, loaded.unit)
            )
    elif args.format == "json":
        write_stdout(json_text(json_document(res, args.input, args.simplify, source)))
    elif args.format == "geojson":
        write_stdout(json_text(geojson_document(res, args.input, args.simplify)))
    else:
        write_stdout(_solve_text(res, args.input, note, loaded.unit))
    if args.plot is not None and args.format == "text":
        write_stderr(f"picture written to {args.plot}")
    return 0
