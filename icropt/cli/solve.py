"""``icropt solve``: the optimal ICR of one object."""

from __future__ import annotations

import argparse
import sys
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
    fmt_g,
    fmt_xy,
    friction,
    json_text,
    load_input,
    offscreen_figure,
    save_figure,
    write_stdout,
)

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
        choices=CRITERIA,
        default="area",
        help="maximise a*b (area) or min(a, b) (square) of the regions' lengths (default area)",
    )
    add_mode(p)
    p.add_argument(
        "--format",
        choices=FORMATS,
        default="text",
        help="output format: a summary, the result as JSON, or the object and both "
        "regions as a GeoJSON FeatureCollection (default text)",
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
    p.set_defaults(func=run)


def _ring_label(info: dict) -> str:
    if info.get("kind") == "hole":
        return f"ring {info['ring']} (a hole of polygon {info['polygon']})"
    return f"ring {info['ring']} (exterior of polygon {info['polygon']})"


def _solve_text(res, spec: str, note: str | None) -> str:
    lines = []
    n_rings = res.stats.get("n_rings", len(res.rings))
    shown = "standard input" if spec == "-" else spec
    lines.append(
        f"input: {shown} ({res.stats.get('n_vertices', '?')} vertices, "
        f"{n_rings} ring{'s' if n_rings != 1 else ''})"
    )
    if note:
        lines.append(note)
    lines.append(
        f"criterion: {res.criterion}, half-angle {fmt_g(res.half_angle_deg)} deg "
        f"(mu {fmt_g(res.mu)}), mode {res.mode}"
    )
    if res.regions is None:
        lines.append("value: 0")
        lines.append("no force-closure grasp exists (value 0)")
    else:
        what = "a * b" if res.criterion == "area" else "min(a, b)"
        kind = f", {res.kind} grasps" if res.kind else ""
        lines.append(f"value: {res.value:.10g} ({what}{kind})")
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
                f"finger {k + 1}: {_ring_label(info)}, start {fmt_g(reg.start)}, "
                f"end {fmt_g(end)}{wrap}, length {reg.length:.7g}"
            )
            lines.append(
                f"  path from {fmt_xy(pts[0])} to {fmt_xy(pts[-1])}, "
                f"edge{'s' if len(reg.edges) != 1 else ''} {edge_ranges(reg.edges)}"
            )
        cert = res.certificate
        if cert is None:
            lines.append("certificate: not computed (--no-certify)")
        else:
            progs = []
            for name, value in cert.values.items():
                if name == "combinatorial":
                    continue
                gap = cert.gaps.get(name, float("nan"))
                status = cert.status.get(name, "?")
                progs.append(f"{name} {float(value):.10g} (gap {float(gap):.2g}, {status})")
            comb = cert.values.get("combinatorial", res.value)
            lines.append(
                f"certificate: combinatorial {float(comb):.10g}; {'; '.join(progs)}; "
                f"solver {cert.solver}"
            )
    t = res.timings
    parts = ", ".join(
        f"{k} {t[k]:.3f}" for k in ("geometry", "cells", "optimise", "certificate") if k in t
    )
    lines.append(f"time: {t.get('total', 0.0):.3f} s ({parts})")
    return "\n".join(lines)


def json_document(res, spec: str, simplified: float | None) -> dict[str, Any]:
    """``solve --format json``: ``res.to_dict()`` with the CLI's ``input`` and ``simplified``.

    Parameters
    ----------
    res : ICR
        The result printed.
    spec : str
        INPUT as given on the command line.
    simplified : float or None
        The ``--simplify`` tolerance.

    Returns
    -------
    dict
        A document of ``docs/schemas/solve.schema.json``.
    """
    d = res.to_dict()
    head = {k: d.pop(k) for k in ("schema_version", "icropt_version")}
    return {**head, "input": spec, "simplified": simplified, **d}


def geojson_document(res, spec: str, simplified: float | None) -> dict[str, Any]:
    """``solve --format geojson``: ``res.__geo_interface__`` with the CLI's keys.

    Parameters
    ----------
    res : ICR
        The result printed.
    spec : str
        INPUT as given on the command line.
    simplified : float or None
        The ``--simplify`` tolerance.

    Returns
    -------
    dict
        A GeoJSON FeatureCollection (``docs/schemas/solve-geojson.schema.json``):
        the object (its properties the result's summary plus ``input`` and
        ``simplified``), then finger 1's and finger 2's regions as LineStrings.
    """
    gj = res.__geo_interface__
    obj = gj["features"][0]
    obj["properties"] = {**obj["properties"], "input": spec, "simplified": simplified}
    return gj


def run(args: argparse.Namespace) -> int:
    from ..api import optimal_icr

    half_angle, mu = friction(args)
    fmt = check_plot_path(args.plot)
    geom, note = load_input(args)
    res = optimal_icr(
        geom,
        half_angle_deg=half_angle,
        mu=mu,
        criterion=args.criterion,
        mode=args.mode,
        certify=not args.no_certify,
    )
    if args.plot is not None:
        from ..plotting import plot_result

        fig = offscreen_figure()
        plot_result(res, fig)
        save_figure(fig, args.plot, fmt)
    if args.format == "json":
        write_stdout(json_text(json_document(res, args.input, args.simplify)))
    elif args.format == "geojson":
        write_stdout(json_text(geojson_document(res, args.input, args.simplify)))
    else:
        write_stdout(_solve_text(res, args.input, note))
        if args.plot is not None:
            print(f"picture written to {args.plot}", file=sys.stderr)
    return 0
