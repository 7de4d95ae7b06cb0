"""The ``icropt`` command line.

Three subcommands::

    icropt solve INPUT [--half-angle DEG | --mu MU] [--criterion area|square]
                       [--mode both|squeeze|stretch] [--format text|json]
                       [--plot FILE] [--no-certify] [--simplify TOL]
    icropt gspace INPUT --rings R R2 [--half-angle DEG | --mu MU] [--mode ...]
                        --plot FILE [--simplify TOL]
    icropt sweep INPUT --half-angle START:STOP:STEP [--mode ...]
                       [--format text|csv|json] [--plot FILE] [--certify]
                       [--simplify TOL]

INPUT is a file holding WKT, GeoJSON or icropt's JSON form, ``-`` for standard
input, or ``example:NAME`` for a bundled example (see
:data:`icropt.shapes.EXAMPLES`).

Exit status: 0 on success (including "no force-closure grasp exists"), 2 for
bad input or usage with one line ``icropt: error: <message>`` on standard
error, 1 for an internal error (a bug), 130 when interrupted.
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import os
import sys
import warnings
from collections.abc import Sequence
from typing import Any, NoReturn

import numpy as np

from . import __version__
from .cells import MODES
from .errors import ICRError
from .optimize import CRITERIA

__all__ = ["main", "build_parser", "UsageError"]

PROG = "icropt"
#: Picture formats ``--plot`` can write, by file extension.
PLOT_FORMATS = {".png": "png", ".svg": "svg"}
#: Most half-angles one sweep may hold.
MAX_SWEEP_ANGLES = 10_000
#: Prefix of bundled example inputs.
EXAMPLE_PREFIX = "example:"


class UsageError(Exception):
    """Bad usage or input found by the command line itself (exit status 2)."""


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors raise :class:`UsageError` (no usage dump, no exit)."""

    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


# ---------------------------------------------------------------- argument types


def _number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def _half_angle(text: str) -> float:
    value = _number(text, "a number of degrees")
    if not 0 <= value < 90:
        raise argparse.ArgumentTypeError(f"must lie in [0, 90) degrees, got {text}")
    return value


def _mu(text: str) -> float:
    value = _number(text, "a friction coefficient (a number)")
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def _tolerance(text: str) -> float:
    value = _number(text, "a tolerance (a number)")
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def _ring_number(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a ring number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"ring numbers start at 0, got {text}")
    return value


def _angle_range(text: str) -> list[float]:
    """Half-angles ``START, START+STEP, ..., STOP`` (inclusive) from ``START:STOP:STEP``."""
    parts = text.split(":")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected START:STOP:STEP (e.g. 5:45:5), got {text!r}")
    try:
        start, stop, step = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"START, STOP and STEP must be numbers, got {text!r}"
        ) from None
    if not all(math.isfinite(v) for v in (start, stop, step)):
        raise argparse.ArgumentTypeError(f"START, STOP and STEP must be finite, got {text!r}")
    if step <= 0:
        raise argparse.ArgumentTypeError(f"STEP must be > 0, got {parts[2]} in {text!r}")
    if stop < start:
        raise argparse.ArgumentTypeError(f"STOP must not be less than START, got {text!r}")
    n = int(math.floor((stop - start) / step + 1e-9)) + 1
    if n > MAX_SWEEP_ANGLES:
        raise argparse.ArgumentTypeError(
            f"{text!r} gives {n} half-angles (at most {MAX_SWEEP_ANGLES}); use a larger STEP"
        )
    angles = [float(f"{start + k * step:.12g}") for k in range(n)]
    bad = [a for a in angles if not 0 <= a < 90]
    if bad:
        raise argparse.ArgumentTypeError(
            f"every half-angle must lie in [0, 90) degrees, but {text!r} gives {bad[0]:g}"
        )
    return angles


# ---------------------------------------------------------------- parser


def _add_input(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "input",
        metavar="INPUT",
        help="file with WKT, GeoJSON or icropt JSON; '-' for standard input; "
        "or example:NAME (rectangle, triangle, star, ellipse, superellipse, "
        "letter-a, letter-o, two-parts)",
    )


def _add_friction(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--half-angle",
        type=_half_angle,
        default=None,
        metavar="DEG",
        help="friction-cone half-angle in degrees, in [0, 90) (default 20)",
    )
    p.add_argument(
        "--mu",
        type=_mu,
        default=None,
        metavar="MU",
        help="friction coefficient tan(half-angle), instead of --half-angle",
    )


def _add_mode(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--mode",
        choices=MODES,
        default="both",
        help="grasps that count: fingers pushing towards each other, away from "
        "each other, or either (default both)",
    )


def _add_simplify(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--simplify",
        type=_tolerance,
        default=None,
        metavar="TOL",
        help="simplify the outline first (shapely simplify, topology preserved) "
        "with tolerance TOL > 0",
    )


def build_parser() -> argparse.ArgumentParser:
    """The command line's argument parser (its errors raise :class:`UsageError`).

    Returns
    -------
    argparse.ArgumentParser
        The ``icropt`` parser with the subcommands ``solve``, ``gspace`` and
        ``sweep``; each parsed namespace carries the subcommand's handler as
        ``func``. :func:`main` runs it and turns errors into exit statuses.
    """
    parser = _Parser(
        prog=PROG,
        description="Exact optimal independent contact regions (ICRs) for two-finger "
        "force-closure grasps of polygons.",
    )
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser(
        "solve",
        help="compute the optimal ICR of an object",
        description="Compute the optimal independent contact regions of an object.",
    )
    _add_input(p)
    _add_friction(p)
    p.add_argument(
        "--criterion",
        choices=CRITERIA,
        default="area",
        help="maximise a*b (area) or min(a, b) (square) of the regions' lengths (default area)",
    )
    _add_mode(p)
    p.add_argument("--format", choices=("text", "json"), default="text", help="output format")
    p.add_argument(
        "--plot", metavar="FILE", default=None, help="write a picture (.png or .svg) to FILE"
    )
    p.add_argument(
        "--no-certify",
        action="store_true",
        help="skip the convex cross-check of the optimum (faster, same answer)",
    )
    _add_simplify(p)
    p.set_defaults(func=_cmd_solve)

    p = sub.add_parser(
        "gspace",
        help="draw the graspable set G of a ring pair",
        description="Draw the graspable set G of a ring pair in configuration space.",
    )
    _add_input(p)
    p.add_argument(
        "--rings",
        nargs=2,
        type=_ring_number,
        required=True,
        metavar=("R", "R2"),
        help="finger 1's ring (u axis) and finger 2's ring (u' axis)",
    )
    _add_friction(p)
    _add_mode(p)
    p.add_argument(
        "--plot", metavar="FILE", required=True, help="write the picture (.png or .svg) to FILE"
    )
    _add_simplify(p)
    p.set_defaults(func=_cmd_gspace)

    p = sub.add_parser(
        "sweep",
        help="optimal values over a range of friction half-angles",
        description="Optimal area and square values over a range of friction half-angles.",
    )
    _add_input(p)
    p.add_argument(
        "--half-angle",
        type=_angle_range,
        required=True,
        metavar="START:STOP:STEP",
        help="half-angles in degrees from START to STOP inclusive, e.g. 5:45:5",
    )
    _add_mode(p)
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
    _add_simplify(p)
    p.set_defaults(func=_cmd_sweep)
    return parser


# ---------------------------------------------------------------- helpers


def _one_line(text: Any) -> str:
    return " ".join(str(text).split())


def _g(x: float, digits: int = 6) -> str:
    return f"{float(x):.{digits}g}"


def _xy(p: np.ndarray) -> str:
    return f"({_g(p[0])}, {_g(p[1])})"


def _jsonable(obj: Any) -> Any:
    """``obj`` with numpy scalars and arrays, tuples and non-finite floats made JSON-safe."""
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def _friction(args: argparse.Namespace) -> tuple[float | None, float | None]:
    """``(half_angle_deg, mu)`` from the options, refusing both at once."""
    if args.half_angle is not None and args.mu is not None:
        raise UsageError("--half-angle and --mu cannot be used together; give one of them")
    if args.half_angle is None and args.mu is None:
        return 20.0, None
    return args.half_angle, args.mu


def _check_plot_path(path: str | None) -> str | None:
    """The picture format of ``path``, after checking that it can be written."""
    if path is None:
        return None
    ext = os.path.splitext(path)[1]
    fmt = PLOT_FORMATS.get(ext.lower())
    if fmt is None:
        shown = repr(ext) if ext else "none"
        raise UsageError(
            f"--plot {path!r}: unsupported picture extension {shown}; use .png or .svg"
        )
    if os.path.isdir(path):
        raise UsageError(f"cannot write picture {path!r}: it is a directory")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"cannot write picture {path!r}: directory {folder!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise UsageError(f"cannot write picture {path!r}: directory {folder!r} is not writable")
    return fmt


def _new_figure(widths: Sequence[float] = (1.0,)):
    """An off-screen matplotlib Figure (no pyplot, no GUI) with panels of relative ``widths``."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    from matplotlib.figure import Figure

    widths = [min(max(float(w), 0.6), 2.0) for w in widths]
    width = min(1.5 + 5.0 * sum(widths), 16.0)
    fig = Figure(figsize=(width, 6.0), layout="constrained")
    axes = fig.subplots(1, len(widths), squeeze=False, width_ratios=widths)[0]
    return fig, list(axes)


def _aspect(width: float, height: float) -> float:
    return width / height if width > 0 and height > 0 else 1.0


def _save(fig, path: str, fmt: str) -> None:
    try:
        fig.savefig(path, format=fmt, dpi=120, bbox_inches="tight")
    except OSError as e:
        raise UsageError(f"cannot write picture {path!r}: {_one_line(e.strerror or e)}") from None


def _load(spec: str):
    """The validated object named by INPUT."""
    from .io import load_geometry, read_geometry_file

    if spec.startswith(EXAMPLE_PREFIX) and not os.path.exists(spec):
        from .shapes import example

        return load_geometry(example(spec[len(EXAMPLE_PREFIX) :]))
    return read_geometry_file(spec)


def _n_vertices(geom) -> int:
    from .geometry import grasp_object

    return grasp_object(geom).n_vertices


def _simplify(geom, tol: float | None):
    """``geom`` simplified with tolerance ``tol`` (validated), and a note for the output."""
    if tol is None:
        return geom, None
    from shapely.geometry import MultiPolygon, Polygon

    from .io import load_geometry

    n0 = _n_vertices(geom)
    out = geom.simplify(tol, preserve_topology=True)
    if out.is_empty or not isinstance(out, (Polygon, MultiPolygon)) or out.area <= 0:
        raise UsageError(
            f"--simplify {tol:g} destroys the polygon (nothing is left); use a smaller tolerance"
        )
    try:
        out = load_geometry(out)
        n1 = _n_vertices(out)
    except ICRError as e:
        raise UsageError(
            f"--simplify {tol:g} makes the polygon invalid ({_one_line(e)}); "
            "use a smaller tolerance"
        ) from None
    return out, f"simplified with tolerance {tol:g}: {n0} -> {n1} vertices"


# ---------------------------------------------------------------- solve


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
        f"criterion: {res.criterion}, half-angle {_g(res.half_angle_deg)} deg "
        f"(mu {_g(res.mu)}), mode {res.mode}"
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
                f"finger {k + 1}: {_ring_label(info)}, start {_g(reg.start)}, "
                f"end {_g(end)}{wrap}, length {reg.length:.7g}"
            )
            edges = ", ".join(str(e) for e in reg.edges)
            lines.append(
                f"  path from {_xy(pts[0])} to {_xy(pts[-1])}, "
                f"edge{'s' if len(reg.edges) != 1 else ''} {edges}"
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


def _cmd_solve(args: argparse.Namespace) -> int:
    from .api import optimal_icr

    half_angle, mu = _friction(args)
    fmt = _check_plot_path(args.plot)
    geom, note = _simplify(_load(args.input), args.simplify)
    res = optimal_icr(
        geom,
        half_angle_deg=half_angle,
        mu=mu,
        criterion=args.criterion,
        mode=args.mode,
        certify=not args.no_certify,
    )
    if args.plot is not None:
        from .plotting import plot_configuration_space, plot_icr

        minx, miny, maxx, maxy = res.geometry.bounds
        if res.regions is None:
            domain = 1.0
        else:
            lengths = {r["ring"]: r["length"] for r in res.rings}
            domain = _aspect(lengths[res.regions[0].ring], lengths[res.regions[1].ring])
            domain = domain if 1 / 3 <= domain <= 3 else 1.3
        fig, (left, right) = _new_figure((_aspect(maxx - minx, maxy - miny), domain))
        plot_icr(res, ax=left)
        plot_configuration_space(geom, result=res, ax=right)
        _save(fig, args.plot, fmt)
    if args.format == "json":
        d = res.to_dict()
        d["input"] = args.input
        d["simplified"] = args.simplify
        print(json.dumps(_jsonable(d), indent=2, allow_nan=False))
    else:
        print(_solve_text(res, args.input, note))
        if args.plot is not None:
            print(f"picture written to {args.plot}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------- gspace


def _cmd_gspace(args: argparse.Namespace) -> int:
    from .api import graspable_set
    from .geometry import grasp_object
    from .plotting import _polygons, plot_configuration_space

    half_angle, mu = _friction(args)
    fmt = _check_plot_path(args.plot)
    geom, note = _simplify(_load(args.input), args.simplify)
    obj = grasp_object(geom)
    rings = tuple(args.rings)
    G = graspable_set(obj, half_angle, mu=mu, rings=rings, mode=args.mode)
    L1, L2 = obj.rings[rings[0]].length, obj.rings[rings[1]].length
    ratio = _aspect(L1, L2)
    fig, (ax,) = _new_figure((ratio if 1 / 3 <= ratio <= 3 else 1.3,))
    plot_configuration_space(obj, rings, ax=ax, half_angle_deg=half_angle, mu=mu, mode=args.mode)
    _save(fig, args.plot, fmt)
    k = len(_polygons(G))
    if note:
        print(note)
    print(
        f"G for rings ({rings[0]}, {rings[1]}): {k} polygon{'s' if k != 1 else ''}, "
        f"area {_g(G.area)}, domain {_g(L1)} x {_g(L2)}"
    )
    print(f"picture written to {args.plot}", file=sys.stderr)
    return 0


# ---------------------------------------------------------------- sweep


def _cmd_sweep(args: argparse.Namespace) -> int:
    from .api import optimal_icr
    from .geometry import grasp_object

    angles = args.half_angle
    fmt = _check_plot_path(args.plot)
    geom, note = _simplify(_load(args.input), args.simplify)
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
        fig, (ax,) = _new_figure((1.3,))
        x = [r["half_angle_deg"] for r in rows]
        ax.plot(x, [r["area"] for r in rows], marker="o", label="area: a * b")
        ax.plot(x, [r["square"] for r in rows], marker="s", label="square: min(a, b)")
        ax.set_xlabel("friction half-angle (deg)")
        ax.set_ylabel("optimal value")
        extra = "" if args.mode == "both" else f", mode {args.mode}"
        ax.set_title(f"optimal ICR value of {args.input}{extra}")
        ax.grid(True, alpha=0.3)
        ax.legend()
        _save(fig, args.plot, fmt)
    if args.format == "json":
        print(json.dumps(_jsonable(rows), indent=2, allow_nan=False))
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


# ---------------------------------------------------------------- entry point


def _error(message: Any, kind: str = "error") -> None:
    print(f"{PROG}: {kind}: {_one_line(message)}", file=sys.stderr)


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    _error(f"{category.__name__}: {message}", kind="warning")


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line.

    Parameters
    ----------
    argv : sequence of str, optional
        The arguments, without the program name; default ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 on success, 2 for bad input or usage (one line
        ``icropt: error: ...`` on standard error), 1 for an internal error,
        130 when interrupted.
    """
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _show_warning
            parser = build_parser()
            args = parser.parse_args(None if argv is None else list(argv))
            if args.command is None:
                raise UsageError(
                    "no command given; use one of: solve, gspace, sweep (see icropt --help)"
                )
            return int(args.func(args))
    except UsageError as e:
        _error(e)
        return 2
    except ICRError as e:
        _error(e)
        return 2
    except SystemExit as e:  # --help, --version
        code = e.code
        if code is None:
            return 0
        return code if isinstance(code, int) else 2
    except KeyboardInterrupt:
        _error("interrupted", kind="error")
        return 130
    except BrokenPipeError:
        # the reader went away (e.g. `icropt sweep ... | head`): stop quietly
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError, AttributeError, io.UnsupportedOperation):
            pass
        return 1
    except Exception as e:  # a bug: report it on one line
        _error(f"{type(e).__name__}: {e}", kind="internal error")
        return 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
