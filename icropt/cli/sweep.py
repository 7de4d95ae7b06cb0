"""``icropt sweep``: optimal values over a range of friction half-angles."""

from __future__ import annotations

import argparse
import csv
import io
import json

import numpy as np

from ._common import (
    EXIT_INTERRUPTED,
    PLOT_HELP,
    PROG,
    add_input,
    add_mode,
    add_quiet,
    add_simplify,
    angle_range,
    check_plot_path,
    fmt_g,
    jsonable,
    load_source,
    new_figure,
    progress_bar,
    save_figure,
    unit_line,
    write_stderr,
    write_stdout,
)
from ._gripper import add_gripper, gripper_keywords, top_keywords

#: Both criteria, in the order of the columns.
CRITERIA = ("area", "square")
#: With more sites than this, ``--plot`` gives all of a criterion's further
#: sites one legend entry.
MAX_LEGEND_SITES = 4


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
        "--format",
        choices=("text", "csv", "json", "jsonl"),
        default="text",
        help="output format: a table, CSV or JSON lines streamed row by row, or one JSON "
        "document at the end (default text)",
    )
    p.add_argument(
        "--plot", metavar="FILE", default=None, help=f"draw value against angle to FILE {PLOT_HELP}"
    )
    p.add_argument(
        "--certify",
        action=argparse.BooleanOptionalAction,
        default=False,
        help="cross-check every optimum with its convex program (default off)",
    )
    add_simplify(p)
    add_quiet(p)
    add_gripper(p, top=True)
    p.set_defaults(func=run)


def _row(a: float, values: dict, gripper: dict, sites: dict | None = None, separation=None) -> dict:
    from .._version import __version__
    from ..results import SCHEMA_VERSION

    row = {
        "schema_version": SCHEMA_VERSION,
        "icropt_version": __version__,
        "half_angle_deg": float(a),
        "mu": float(np.tan(np.deg2rad(a))),
        "area": float(values["area"]),
        "square": float(values["square"]),
    }
    # the gripper's options, when given, in every row (CSV and JSON say what was solved)
    row.update({k: float(v) for k, v in gripper.items() if v is not None})
    if sites is not None:
        # --top K: the alternatives' values in top_icrs's order (fewer when no more exist)
        row["top"] = int(sites["k"])
        if separation is not None:
            row["separation"] = float(separation)
        row["area_sites"] = [float(v) for v in sites["area"]]
        row["square_sites"] = [float(v) for v in sites["square"]]
    return row


def _site(row: dict, criterion: str, k: int) -> float | None:
    """Site ``k``'s (1-based) value of ``criterion`` in a ``--top`` row, None past the last."""
    values = row[f"{criterion}_sites"]
    return values[k - 1] if k <= len(values) else None


class _Writer:
    """Streams rows to standard output as they are computed (JSON: one document at the end).

    Every line goes through :func:`~icropt.cli._common.write_stdout`: a closed or
    full standard output stops the sweep with one line and exit status 2.
    """

    FIELDS = ("half_angle_deg", "mu", "area", "square")

    def __init__(
        self, fmt: str, header: list[str], extra: tuple[str, ...] = (), top: int | None = None
    ) -> None:
        self.fmt = fmt
        self.rows: list[dict] = []
        self.FIELDS = self.FIELDS + extra
        # --top K: site k >= 2 of each criterion in its own column (CSV, text)
        self.sites = [(c, k) for c in ("area", "square") for k in range(2, (top or 1) + 1)]
        if fmt == "csv":
            self._csv(self.FIELDS + tuple(f"{c}_{k}" for c, k in self.sites))
        elif fmt == "text":
            line = f"{'half-angle':>10}  {'mu':>10}  {'area':>14}  {'square':>14}"
            line += "".join(f"  {f'{c} #{k}':>14}" for c, k in self.sites)
            write_stdout("\n".join([*header, line]))

    def _csv(self, cells) -> None:
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(cells)
        write_stdout(buf.getvalue())

    def add(self, r: dict) -> None:
        self.rows.append(r)
        sites = [_site(r, c, k) for c, k in self.sites]
        if self.fmt == "csv":
            self._csv(
                [repr(r[k]) for k in self.FIELDS] + ["" if v is None else repr(v) for v in sites]
            )
        elif self.fmt == "jsonl":
            write_stdout(json.dumps(jsonable(r), allow_nan=False))
        elif self.fmt == "text":
            # the half-angle as solved (sweep values are kept to 12 digits):
            # 89.9999999999 is not shown as 90
            line = (
                f"{format(r['half_angle_deg'], '.12g'):>10}  {r['mu']:>10.6f}  "
                f"{r['area']:>14.8g}  {r['square']:>14.8g}"
            )
            line += "".join(f"  {'-' if v is None else format(v, '.8g'):>14}" for v in sites)
            write_stdout(line)

    def close(self) -> None:
        if self.fmt == "json":
            write_stdout(json.dumps(jsonable(self.rows), indent=2, allow_nan=False))


#: The two panels of ``sweep --plot``: criterion, marker, what is drawn, power of length.
PANELS = (("area", "o", "area: a * b", 2), ("square", "s", "square: min(a, b)", 1))


def _plot(args: argparse.Namespace, rows: list[dict], fmt: str, unit: str | None = None):
    """Value against angle, one panel per criterion: a * b is a length squared and
    min(a, b) a length, each on its own axis with its unit (``unit``, or "units of
    the input"). Returns the figure's two axes."""
    from ..plotting import length_label

    fig, axes = new_figure((1.0, 1.0))
    x = [r["half_angle_deg"] for r in rows]
    colours = ("C0", "C1")
    for ax, colour, (c, marker, label, power) in zip(axes, colours, PANELS, strict=True):
        (line,) = ax.plot(x, [r[c] for r in rows], marker=marker, color=colour, label=label)
        # --top K: site k drawn dashed in the criterion's colour (gaps where none
        # exists); past a few sites one legend entry stands for them all
        top = args.top or 1
        for k in range(2, top + 1):
            y = [np.nan if (v := _site(r, c, k)) is None else v for r in rows]
            name = f"{c}, site {k}" if top <= MAX_LEGEND_SITES else f"{c}, sites 2-{top}"
            ax.plot(
                x,
                y,
                ls=(0, (4, 1 + k)),
                marker=marker,
                ms=3,
                color=line.get_color(),
                alpha=max(0.35, 1 - 0.15 * k),
                label=name if top <= MAX_LEGEND_SITES or k == 2 else "_nolegend_",
            )
        ax.set_xlabel("friction half-angle (deg)")
        ax.set_ylabel(length_label(label, unit, power))
        ax.set_title(f"{c} criterion", parse_math=False)
        ax.grid(True, alpha=0.3)
        ax.legend()
    extra = "" if args.mode == "both" else f", mode {args.mode}"
    # the file name is shown as is: '$' or '\\' in it are not math text
    fig.suptitle(f"optimal ICR values of {args.input}{extra}", parse_math=False)
    save_figure(fig, args.plot, fmt)
    return axes


def _values(prep, reach, a: float, args: argparse.Namespace, gripper: dict, top_kw: dict):
    """Both criteria's optimal values at half-angle ``a`` (with ``--top``, every site's).

    One G per friction for both criteria, on the object prepared once for the
    whole sweep (:func:`icropt.api.solve_criteria`).
    """
    from ..api import solve_criteria
    from ..options import check_options

    options = [
        check_options(a, criterion=c, mode=args.mode, certify=args.certify, **gripper)
        for c in CRITERIA
    ]
    results = solve_criteria(prep, options, top=args.top, reach=reach, **top_kw)
    if args.top is None:
        return {c: r[0].value for c, r in zip(CRITERIA, results, strict=True)}, None
    sites: dict = {"k": args.top}
    for c, r in zip(CRITERIA, results, strict=True):
        sites[c] = [x.value for x in r]
    return {c: (sites[c][0] if sites[c] else 0.0) for c in CRITERIA}, sites


def run(args: argparse.Namespace) -> int:
    from ..geometry import grasp_object
    from ..options import check_options
    from ..pipeline import fingertip_reach, prepare

    angles = args.half_angle
    top_kw = top_keywords(args)
    fmt = check_plot_path(args.plot)
    geom, note, source = load_source(args)
    unit = source.get("unit")
    obj = grasp_object(geom)
    gripper = gripper_keywords(args)
    # what depends on neither the friction nor the criterion, once: the object,
    # the fingertip's reach, the allowed boundary
    first = check_options(angles[0], mode=args.mode, certify=args.certify, **gripper)
    radius = first.finger_radius
    reach = fingertip_reach(obj, radius) if radius else None
    prep = prepare(obj, first, reach=reach)
    header = ([note] if note else []) + [f"input: {args.input}, mode {args.mode}"]
    if unit_line(unit):
        header.append(unit_line(unit))
    shown = [f"{k.replace('_', ' ')} {fmt_g(v)}" for k, v in gripper.items() if v is not None]
    if args.top is not None:
        shown.append(f"top {args.top} sites")
    if top_kw:
        shown.append(f"at least {fmt_g(args.separation)} apart along the boundary")
    if shown:
        header.append("gripper: " + ", ".join(shown))
    extra = tuple(k for k, v in gripper.items() if v is not None)
    out = _Writer(args.format, header, extra, args.top)
    bar = progress_bar(len(angles), quiet=args.quiet, desc="sweep", unit="angle")
    interrupted = False
    try:
        for a in angles:
            values, sites = _values(prep, reach, a, args, gripper, top_kw)
            bar.update(1)
            out.add(_row(a, values, gripper, sites, top_kw.get("separation")))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
    out.close()
    if interrupted:
        write_stderr(
            f"{PROG}: interrupted: {len(out.rows)} of {len(angles)} half-angles done "
            "(printed above)"
        )
        return EXIT_INTERRUPTED
    if args.plot is not None:
        _plot(args, out.rows, fmt, unit)
        write_stderr(f"picture written to {args.plot}")
    return 0
