"""``icropt gspace``: draw the graspable set G of a ring pair."""

from __future__ import annotations

import argparse
import sys

from ._common import (
    add_friction,
    add_input,
    add_mode,
    add_simplify,
    aspect,
    check_plot_path,
    fmt_g,
    friction,
    load_input,
    new_figure,
    ring_number,
    save_figure,
)


def add_parser(sub) -> None:
    """Register ``gspace`` on the subparsers ``sub``."""
    p = sub.add_parser(
        "gspace",
        help="draw the graspable set G of a ring pair",
        description="Draw the graspable set G of a ring pair in configuration space.",
    )
    add_input(p)
    p.add_argument(
        "--rings",
        nargs=2,
        type=ring_number,
        required=True,
        metavar=("R", "R2"),
        help="finger 1's ring (u axis) and finger 2's ring (u' axis)",
    )
    add_friction(p)
    add_mode(p)
    p.add_argument(
        "--plot", metavar="FILE", required=True, help="write the picture (.png or .svg) to FILE"
    )
    add_simplify(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..api import graspable_set
    from ..geometry import grasp_object
    from ..plotting import _polygons, plot_configuration_space

    half_angle, mu = friction(args)
    fmt = check_plot_path(args.plot)
    geom, note = load_input(args)
    obj = grasp_object(geom)
    rings = tuple(args.rings)
    G = graspable_set(obj, half_angle, mu=mu, rings=rings, mode=args.mode)
    L1, L2 = obj.rings[rings[0]].length, obj.rings[rings[1]].length
    ratio = aspect(L1, L2)
    fig, (ax,) = new_figure((ratio if 1 / 3 <= ratio <= 3 else 1.3,))
    plot_configuration_space(obj, rings, ax=ax, half_angle_deg=half_angle, mu=mu, mode=args.mode)
    save_figure(fig, args.plot, fmt)
    k = len(_polygons(G))
    if note:
        print(note)
    print(
        f"G for rings ({rings[0]}, {rings[1]}): {k} polygon{'s' if k != 1 else ''}, "
        f"area {fmt_g(G.area)}, domain {fmt_g(L1)} x {fmt_g(L2)}"
    )
    print(f"picture written to {args.plot}", file=sys.stderr)
    return 0
