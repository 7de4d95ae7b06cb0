"""``icropt gspace``: the graspable set G of a ring pair, as a picture or as JSON."""

from __future__ import annotations

import argparse
import math
from typing import Any

from .._version import __version__
from ._common import (
    PLOT_HELP,
    UsageError,
    add_friction,
    add_input,
    add_mode,
    add_simplify,
    check_plot_path,
    fmt_g,
    friction,
    json_text,
    load_source,
    new_figure,
    ring_number,
    save_figure,
    unit_line,
    write_stderr,
    write_stdout,
)
from ._gripper import add_gripper

#: Output formats of ``gspace --format``.
FORMATS = ("text", "json")


def add_parser(sub) -> None:
    """Register ``gspace`` on the subparsers ``sub``."""
    p = sub.add_parser(
        "gspace",
        help="the graspable set G of a ring pair (picture or JSON)",
        description="Compute the graspable set G of a ring pair in configuration space; "
        "draw it (--plot) and print a summary or the set itself as JSON. The gripper "
        "options add the opening limit's curve and the unreachable boundary's bands.",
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
        "--format",
        choices=FORMATS,
        default="text",
        help="a one-line summary, or G as JSON with its GeoJSON geometry (default text)",
    )
    p.add_argument(
        "--plot",
        metavar="FILE",
        default=None,
        help=f"write the picture to FILE {PLOT_HELP}",
    )
    add_simplify(p)
    add_gripper(p, what="drawn over G; G itself is unchanged")
    p.set_defaults(func=run)


def json_document(
    G,
    spec: str,
    simplified: float | None,
    rings,
    half_angle_deg: float,
    mode: str,
    domain,
    *,
    max_width: float | None = None,
    finger_radius: float | None = None,
    unreachable=(),
    width_limit=None,
) -> dict[str, Any]:
    """``gspace --format json``: G and what it was computed for.

    Parameters
    ----------
    G : shapely geometry
        The graspable set, from :func:`icropt.graspable_set`.
    spec : str
        INPUT as given on the command line.
    simplified : float or None
        The ``--simplify`` tolerance.
    rings : (int, int)
        The ring pair.
    half_angle_deg : float
        Friction-cone half-angle in degrees.
    mode : str
        Which grasps count.
    domain : (float, float)
        The ring lengths ``L`` and ``L'``.
    max_width, finger_radius : float or None
        The gripper options (``--max-width``, ``--finger-radius``).
    unreachable : sequence of BoundaryInterval
        The boundary of either ring a fingertip of ``finger_radius`` cannot reach.
    width_limit : shapely MultiLineString or None
        The curve ``|p(u) - p'(u')| = max_width`` (:func:`icropt.width.width_limit_curve`).

    Returns
    -------
    dict
        A document of ``icropt/schemas/gspace.schema.json``.
    """
    from shapely.geometry import mapping

    from ..geometry import polygon_parts
    from ..results import SCHEMA_VERSION

    return {
        "schema_version": SCHEMA_VERSION,
        "icropt_version": __version__,
        "input": spec,
        "simplified": simplified,
        "rings": [int(r) for r in rings],
        "half_angle_deg": float(half_angle_deg),
        "mu": math.tan(math.radians(half_angle_deg)),
        "mode": mode,
        "domain": [float(x) for x in domain],
        "n_polygons": len(polygon_parts(G)),
        "area": float(G.area),
        "graspable_set": mapping(G),
        "max_width": max_width,
        "finger_radius": finger_radius,
        "unreachable": [u.to_dict() for u in unreachable if u.ring in tuple(rings)],
        "width_limit": None if width_limit is None else mapping(width_limit),
    }


def _unreachable(obj, radius: float | None):
    """The boundary a fingertip of ``radius`` cannot reach, as BoundaryIntervals."""
    if not radius:
        return ()
    from ..allowed import as_boundary_intervals
    from ..reach import unreachable_intervals

    return as_boundary_intervals(obj, unreachable_intervals(obj, radius))


def run(args: argparse.Namespace) -> int:
    from ..api import graspable_set
    from ..force_closure import friction_half_angle
    from ..geometry import grasp_object
    from ..width import width_limit_curve

    half_angle, mu = friction(args)
    fmt = check_plot_path(args.plot)
    geom, note, source = load_source(args)
    unit = source.get("unit")
    obj = grasp_object(geom)
    rings = tuple(args.rings)
    n = len(obj.rings)
    if any(r >= n for r in rings):
        raise UsageError(
            f"--rings {rings[0]} {rings[1]}: the object has rings 0..{n - 1} "
            f"(each polygon's exterior, then its holes)"
        )
    L1, L2 = obj.rings[rings[0]].length, obj.rings[rings[1]].length
    radius = args.finger_radius or None
    unreachable = _unreachable(obj, radius)
    curve = None if args.max_width is None else width_limit_curve(obj, rings, args.max_width)
    if args.plot is not None:
        from ..plotting import plot_configuration_space
        from ..plotting.style import domain_width

        fig, (ax,) = new_figure((domain_width(L1, L2),))
        drawn = plot_configuration_space(
            obj,
            rings,
            ax=ax,
            half_angle_deg=half_angle,
            mu=mu,
            mode=args.mode,
            max_width=args.max_width,
            finger_radius=radius,
            unit=unit,
        )
        G = drawn.graspable_set
        save_figure(fig, args.plot, fmt)
    else:
        G = graspable_set(obj, half_angle, mu=mu, rings=rings, mode=args.mode)
    if args.format == "json":
        degrees = math.degrees(friction_half_angle(half_angle, mu))
        doc = json_document(
            G,
            args.input,
            args.simplify,
            rings,
            degrees,
            args.mode,
            (L1, L2),
            max_width=args.max_width,
            finger_radius=radius,
            unreachable=unreachable,
            width_limit=curve,
        )
        write_stdout(json_text(doc))
    else:
        from ..geometry import polygon_parts

        k = len(polygon_parts(G))
        lines = [note] if note else []
        if unit_line(unit):
            lines.append(unit_line(unit))
        lines.append(
            f"G for rings ({rings[0]}, {rings[1]}): {k} polygon{'s' if k != 1 else ''}, "
            f"area {fmt_g(G.area)}, domain {fmt_g(L1)} x {fmt_g(L2)}"
        )
        if curve is not None:
            lines.append(
                f"max width {fmt_g(args.max_width)}: "
                + (
                    "every contact pair is within it"
                    if curve.is_empty and _all_within(obj, rings, args.max_width)
                    else "no contact pair is within it"
                    if curve.is_empty
                    else f"the limit crosses the domain in {len(curve.geoms)} pieces"
                )
            )
        if radius:
            mine = [u for u in unreachable if u.ring in rings]
            shares = []
            for r in dict.fromkeys(rings):
                total = sum(u.length for u in mine if u.ring == r)
                shares.append(f"{100 * total / obj.rings[r].length:.3g} % of ring {r}")
            lines.append(f"fingertip radius {fmt_g(radius)}: unreachable " + ", ".join(shares))
        write_stdout("\n".join(lines))
        if args.plot is not None:
            write_stderr(f"picture written to {args.plot}")
    return 0


def _all_within(obj, rings, width: float) -> bool:
    """Whether every contact pair of the two rings is at most ``width`` apart."""
    import numpy as np

    a = obj.rings[rings[0]].vertices
    b = obj.rings[rings[1]].vertices
    d = a[:, None, :] - b[None, :, :]
    return bool(np.hypot(d[..., 0], d[..., 1]).max() <= width)
