"""``icropt sweep``: optimal values over a range of friction half-angles."""

from __future__ import annotations

import argparse
import csv
import io
import json
import sys

import numpy as np

from ._common import (
    add_input,
    add_mode,
    add_simplify,
    angle_range,
    check_plot_path,
    jsonable,
    load_input,
    new_figure,
    save_figure,
)


def add_parser(sub) -> None:
    """Register ``sweep`` on the subparsers ``sub``."""
    p = sub.add_parser(
        "sweep",
        help="optimal values over a range of friction half-angles",
        description="Optimal area and square values over a range of friction half-angles.",
    )
    add_input(p)
    p.add_argument(
        "--half-angle",
        type=angle_range,
        required=True,
        metavar="START:STOP:STEP",
        help="half-angles in degrees from START to STOP inclusive, e.g. 5:45:5",
    )
    add_mode(p)
    p.add_argument(
        "--format", choices=("text", "csv", "json"), default="text", help="output format"
    )
    p.add_argument(
        "--plot", metavar="FILE", default=None, help="draw value against angle (.png or .svg)"
    )
    p.add_argument(
        "--certify",
        action=argparse.BooleanOptionalAction,
        default=False,
        help="cross-check every optimum with its convex program (default off)",
    )
    add_simplify(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..api import optimal_icr
    from ..geometry import grasp_object

    angles = args.half_angle
    fmt = check_plot_path(args.plot)
    geom, note = load_input(args)
    obj = grasp_object(geom)
    rows = []
    for a in angles:
        values = {
            c: optimal_icr(obj, a, criterion=c, mode=args.mode, certify=args.certify).value
            for c in ("area", "square")
        }
        rows.append(
            {
                "half_angle_deg": float(a),
                "mu": float(np.tan(np.deg2rad(a))),
                "area": float(values["area"]),
                "square": float(values["square"]),
            }
        )
    if args.plot is not None:
        fig, (ax,) = new_figure((1.3,))
        x = [r["half_angle_deg"] for r in rows]
        ax.plot(x, [r["area"] for r in rows], marker="o", label="area: a * b")
        ax.plot(x, [r["square"] for r in rows], marker="s", label="square: min(a, b)")
        ax.set_xlabel("friction half-angle (deg)")
        ax.set_ylabel("optimal value")
        extra = "" if args.mode == "both" else f", mode {args.mode}"
        ax.set_title(f"optimal ICR value of {args.input}{extra}")
        ax.grid(True, alpha=0.3)
        ax.legend()
        save_figure(fig, args.plot, fmt)
    if args.format == "json":
        print(json.dumps(jsonable(rows), indent=2, allow_nan=False))
    elif args.format == "csv":
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["half_angle_deg", "mu", "area", "square"])
        for r in rows:
            w.writerow([repr(r[k]) for k in ("half_angle_deg", "mu", "area", "square")])
        sys.stdout.write(buf.getvalue())
    else:
        if note:
            print(note)
        print(f"input: {args.input}, mode {args.mode}")
        print(f"{'half-angle':>10}  {'mu':>10}  {'area':>14}  {'square':>14}")
        for r in rows:
            print(
                f"{r['half_angle_deg']:>10g}  {r['mu']:>10.6f}  "
                f"{r['area']:>14.8g}  {r['square']:>14.8g}"
            )
        if args.plot is not None:
            print(f"picture written to {args.plot}", file=sys.stderr)
    return 0
