"""``icropt solve``: the optimal ICR of one object, or its best alternative grasp sites."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..optimize import CRITERIA
from ._common import (
    add_friction,
    add_input,
    add_mode,
    add_simplify,
    check_plot_path,
    edge_ranges,
    fmt_angle,
    fmt_g,
    fmt_xy,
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
from ._gripper import add_gripper, gripper_keywords, top_keywords, unreachable_summary

#: Output formats of ``solve --format``.
FORMATS = ("text", "json", "geojson")
#: The certificate line says "before the inset" when the value is lower than the
#: combinatorial optimum by more than this (relative): the inset is 1e-10 of each
#: side, more only on sides a few ulps of their ring long.
INSET_SHOWN = 1e-9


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
        help="write a picture (.png, .svg or .pdf) to FILE",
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


def _ring_label(info: dict) -> str:
    if info.get("kind") == "hole":
        return f"ring {info['ring']} (a hole of polygon {info['polygon']})"
    return f"ring {info['ring']} (exterior of polygon {info['polygon']})"


def _input_line(res, spec: str) -> str:
    n_rings = res.stats.get("n_rings", len(res.rings))
    shown = "standard input" if spec == "-" else spec
    return (
        f"input: {shown} ({res.stats.get('n_vertices', '?')} vertices, "
        f"{n_rings} ring{'s' if n_rings != 1 else ''})"
    )


def _header(
    res, spec: str, note: str | None, separation: float | None = None, unit: str | None = None
) -> list[str]:
    """The lines before the regions: input, reader note, units (when the input gives
    them), problem, gripper (and the ``--separation`` of ``--top``)."""
    lines = [_input_line(res, spec)]
    if note:
        lines.append(note)
    units = unit_line(unit, res.criterion)
    if units:
        lines.append(units)
    lines.append(
        f"criterion: {res.criterion}, half-angle {fmt_angle(res.half_angle_deg)} deg "
        f"(mu {fmt_g(res.mu)}), mode {res.mode}"
    )
    gripper = []
    if res.max_width is not None:
        gripper.append(f"max width {fmt_g(res.max_width)}")
    if res.finger_radius:
        gripper.append(f"fingertip radius {fmt_g(res.finger_radius)}")
    if separation is not None:
        gripper.append(f"sites at least {fmt_g(separation)} apart along the boundary")
    if gripper:
        lines.append("gripper: " + ", ".join(gripper))
    summary = unreachable_summary(res)
    if summary:
        lines.append(summary)
    return lines


def _value_text(res) -> str:
    what = "a * b" if res.criterion == "area" else "min(a, b)"
    kind = f", {res.kind} grasps" if res.kind else ""
    return f"{res.value:.10g} ({what}{kind})"


def _region_lines(res, indent: str = "") -> list[str]:
    """Both fingers' regions and the certificate of a found result."""
    lines = _finger_lines(res, indent)
    cert = res.certificate
    if cert is None:
        lines.append(f"{indent}certificate: not computed (--no-certify)")
    else:
        progs = []
        for name, value in cert.values.items():
            if name == "combinatorial":
                continue
            gap = cert.gaps.get(name, float("nan"))
            status = cert.status.get(name, "?")
            progs.append(f"{name} {float(value):.10g} (gap {float(gap):.2g}, {status})")
        comb = float(cert.values.get("combinatorial", res.value))
        # the regions lie inside the optimum by the inset, a relative 1e-10 per
        # side: say so where that shows (sides of a few ulps of their ring)
        inset = "" if res.value >= comb * (1 - INSET_SHOWN) else " before the inset"
        lines.append(
            f"{indent}certificate: combinatorial {comb:.10g}{inset}; {'; '.join(progs)}; "
            f"solver {cert.solver}"
        )
    return lines


def _finger_lines(res, indent: str = "") -> list[str]:
    """Two lines per region of a found result (two or three fingers): ring, start, end
    and length; the path and its input edges."""
    lines = []
    infos = {int(r["ring"]): r for r in res.rings}
    for k, reg in enumerate(res.regions):
        info = infos.get(reg.ring, {"ring": reg.ring, "polygon": "?", "kind": "?"})
        L = float(info.get("length", np.inf))
        end = reg.start + reg.length
        wrap = ""
        if end > L:
            end -= L
            wrap = " (runs past the ring's start)"
        pts = np.asarray(reg.points)
        lines.append(
            f"{indent}finger {k + 1}: {_ring_label(info)}, start {fmt_g(reg.start)}, "
            f"end {fmt_g(end)}{wrap}, length {reg.length:.7g}"
        )
        lines.append(
            f"{indent}  path from {fmt_xy(pts[0])} to {fmt_xy(pts[-1])}, "
            f"edge{'s' if len(reg.edges) != 1 else ''} {edge_ranges(reg.edges)}"
        )
    return lines


def _time_line(results) -> str:
    """Total seconds and seconds per stage, summed over ``results``."""
    keys = ("geometry", "cells", "optimise", "certificate")
    total = sum(r.timings.get("total", 0.0) for r in results)
    sums = {k: sum(r.timings.get(k, 0.0) for r in results) for k in keys}
    parts = ", ".join(f"{k} {sums[k]:.3f}" for k in keys if any(k in r.timings for r in results))
    return f"time: {total:.3f} s ({parts})"


def _solve_text(res, spec: str, note: str | None, unit: str | None = None) -> str:
    lines = _header(res, spec, note, unit=unit)
    if res.regions is None:
        lines.append("value: 0")
        lines.append("no force-closure grasp exists (value 0)")
    else:
        lines.append(f"value: {_value_text(res)}")
        lines.extend(_region_lines(res))
    lines.append(_time_line([res]))
    return "\n".join(lines)


#: Stages of a three-finger solve shown on its ``time:`` line, in order.
THREE_FINGER_STAGES = (
    "geometry",
    "two_finger",
    "two_finger_certificate",
    "pieces",
    "search",
    "certificate",
)


def _three_finger_text(res, spec: str, note: str | None, unit: str | None = None) -> str:
    """``solve --fingers 3`` as text: the problem, the bounds, the three regions."""
    lines = [_input_line(res, spec)]
    if note:
        lines.append(note)
    units = unit_line(unit, res.criterion)
    if units:
        lines.append(units)
    lines.append(
        f"criterion: {res.criterion}, half-angle {fmt_angle(res.half_angle_deg)} deg "
        f"(mu {fmt_g(res.mu)}), 3 fingers"
    )
    if res.finger_radius:
        lines.append(f"gripper: fingertip radius {fmt_g(res.finger_radius)}")
    summary = unreachable_summary(res)
    if summary:
        lines.append(summary)
    limit = "none" if res.time_limit is None else f"{fmt_g(res.time_limit)} s"
    lines.append(
        f"search: gap tolerance {fmt_g(res.gap_tol)}, time limit {limit}, "
        f"min separation {fmt_g(res.min_separation)}"
    )
    lines.append(
        f"value: {res.lower:.10g}"
        + (" (min(a, b, c), certified: the lower bound)" if res.found else "")
    )
    lines.append(
        f"upper bound: {res.upper:.10g} (no three regions are all longer); gap "
        f"{res.gap:.4g} ({100 * res.rel_gap:.3g} % of the upper bound)"
    )
    lines.append(f"status: {res.status}")
    if res.found:
        lines.extend(_finger_lines(res))
        n = res.certificate.n_leaves
        lines.append(
            f"certificate: the corner-wrench test on {n} box{'es' if n != 1 else ''}: every "
            "contact triple of the three regions is force closure"
        )
        if res.incumbent > 0:
            lines.append(
                f"start: {res.incumbent:.10g} (the two-finger square ICR with a free third finger)"
            )
    elif res.upper == 0:
        lines.append("no three-finger force-closure regions exist (value 0)")
    else:
        lines.append(
            f"no regions certified before the search stopped ({res.status}); none is "
            "longer than the upper bound"
        )
    total = res.timings.get("total", 0.0)
    parts = ", ".join(f"{k} {res.timings[k]:.3f}" for k in THREE_FINGER_STAGES if k in res.timings)
    lines.append(f"time: {total:.3f} s ({parts})")
    return "\n".join(lines)


def _top_text(
    results,
    top: int,
    empty,
    spec: str,
    note: str | None,
    separation: float | None = None,
    unit: str | None = None,
) -> str:
    """``solve --top K`` as text: the alternatives numbered 1..n."""
    lines = _header(results[0] if results else empty, spec, note, separation, unit)
    n = len(results)
    if n == 0:
        lines.append(f"alternatives: none found (asked for {top})")
        lines.append("value: 0")
        lines.append("no force-closure grasp exists (value 0)")
        lines.append(_time_line([empty]))
        return "\n".join(lines)
    if n < top:
        keep = (
            "avoids the regions already chosen"
            if separation is None
            else f"keeps at least {fmt_g(separation)} from the regions already chosen"
        )
        lines.append(
            f"alternatives: {n} found (asked for {top}; no further force-closure grasp {keep})"
        )
    else:
        lines.append(f"alternatives: {n} found")
    for k, res in enumerate(results):
        lines.append(f"alternative {k + 1}: value {_value_text(res)}")
        lines.extend(_region_lines(res, indent="  "))
    lines.append(_time_line(results))
    return "\n".join(lines)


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
        A document of ``docs/schemas/solve.schema.json`` (for three fingers,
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
        A GeoJSON FeatureCollection (``docs/schemas/solve-geojson.schema.json``,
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
        A document of ``docs/schemas/solve-top.schema.json``.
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
        A GeoJSON FeatureCollection (``docs/schemas/solve-top-geojson.schema.json``):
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

        fig = offscreen_figure()
        minx, miny, maxx, maxy = res.geometry.bounds
        ratio = (maxx - minx) / (maxy - miny) if maxy > miny else 1.0
        fig.set_size_inches(1.5 + 5.0 * min(max(ratio, 0.6), 2.0), 6.0)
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
