"""Pieces shared by the subcommands: argument types, common options, input and output."""

from __future__ import annotations

import argparse
import contextlib
import gzip
import io
import json
import logging
import math
import os
import re
import sys
import warnings
from collections.abc import Sequence
from typing import Any, NamedTuple, NoReturn

import numpy as np

from .. import _interrupt
from .._messages import CLI_LINE_CHARS, one_line
from .._text import edge_ranges, fmt_angle, fmt_g, fmt_xy  # noqa: F401 (used by the subcommands)
from ..errors import ICRError, ICRWarning, ParameterError, TooLargeError
from ..options import MODES
from ._options import OPTION_NAMES, READER_FLAGS

PROG = "icropt"
#: The picture formats named in ``--plot``'s help; it writes every format
#: matplotlib's ``savefig`` writes (:func:`plot_formats`), chosen by extension.
PLOT_FORMATS_SHOWN = (".png", ".svg", ".pdf", ".jpg")
#: Resolution of ``--plot`` raster pictures (PNG, JPEG, TIFF, ...; SVG, PDF and
#: PostScript are vector pictures).
PLOT_DPI = 120
#: matplotlib ``savefig`` metadata per format: no creation date, so that the
#: same run writes the same bytes (reproducible pictures under version control).
#: PostScript has no such key: its date is ``SOURCE_DATE_EPOCH``, 0 unless set
#: (:func:`save_figure`), but matplotlib's PostScript keys clip paths by object
#: identity, so a picture with clipped artists may still differ in their order;
#: ``.svgz`` is gzipped SVG with a zero gzip time.
PLOT_METADATA: dict[str, dict[str, Any]] = {
    "png": {},
    "svg": {"Date": None},
    "svgz": {"Date": None},
    "pdf": {"CreationDate": None},
}
#: ``--plot`` help: the formats it writes.
PLOT_HELP = f"({', '.join(PLOT_FORMATS_SHOWN)} or any other format matplotlib writes, by extension)"
#: Salt of the ids in SVG pictures (matplotlib draws a random one otherwise).
SVG_HASHSALT = "icropt"
#: Most half-angles one sweep may hold.
MAX_SWEEP_ANGLES = 10_000
#: With ``--simplify``, inputs may have this many times more vertices than
#: :data:`icropt.readers.MAX_VERTICES` (they are simplified before solving).
SIMPLIFY_VERTEX_FACTOR = 10

#: What a length unit is called when the input does not say it (pictures say so).
UNKNOWN_UNIT = "units of the input"
#: Reader units that name no length (the drawing gives no size): shown as unknown.
_NO_UNIT = ("user unit", "drawing unit")
#: Exit status of an interrupted command (Ctrl-C), as :data:`icropt.cli.EXIT_STATUS`
#: (also that of a Ctrl-C during the imports, :mod:`icropt._interrupt`).
EXIT_INTERRUPTED = _interrupt.EXIT_INTERRUPTED
#: Exit status when a certificate disagrees with the exact optimum (a bug), as
#: :data:`icropt.cli.EXIT_STATUS`.
EXIT_CERTIFICATE = 5


class UsageError(Exception):
    """Bad usage or input found by the command line itself (exit status 2)."""


class Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors raise :class:`UsageError` (no usage dump, no exit).

    Values starting with ``-`` and a digit (``-5``, ``-5:45:5``) are taken as
    values, never as options, so that their own check says what is wrong.
    """

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-\.?\d")

    def error(self, message: str) -> NoReturn:
        raise UsageError(message)


# ---------------------------------------------------------------- argument types


def number(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return value


def half_angle(text: str) -> float:
    value = number(text, "a number of degrees")
    if not 0 <= value < 90:
        raise argparse.ArgumentTypeError(f"must lie in [0, 90) degrees, got {text}")
    return value


def mu_value(text: str) -> float:
    value = number(text, "a friction coefficient (a number)")
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def tolerance(text: str) -> float:
    value = number(text, "a tolerance (a number)")
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def pixel_length(text: str):
    """``--pixel-size``: a length > 0, optionally with its unit (``0.2``, ``0.2mm``,
    ``0.2 mm``): a float, or ``(value, unit)`` with a unit."""
    m = re.fullmatch(r"\s*(.*?\d\.?)\s*([^\W\d_]{1,12})\s*", text)
    if m is None or m[2].lower() in ("e", "inf", "nan", "infinity"):
        return tolerance(text)
    value = tolerance(m[1])
    return (value, m[2])


def non_negative(text: str) -> float:
    value = number(text, "a number")
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {text}")
    return value


def fraction(text: str) -> float:
    value = number(text, "a fraction of the full range (a number)")
    if not 0 <= value < 1:
        raise argparse.ArgumentTypeError(f"must lie in [0, 1), got {text}")
    return value


def finite(text: str) -> float:
    return number(text, "a number")


def ring_number(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a ring number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"ring numbers start at 0, got {text}")
    return value


def _spec_count(start: float, stop: float, step: float, text: str, what: str) -> int:
    """Number of values ``START, START+STEP, ..., STOP``, refused above :data:`MAX_SWEEP_ANGLES`."""
    with np.errstate(over="ignore"):
        q = (stop - start) / step
    if not math.isfinite(q) or q + 1 > MAX_SWEEP_ANGLES:
        shown = f"{int(math.floor(q + 1e-9)) + 1}" if math.isfinite(q) else "too many"
        raise argparse.ArgumentTypeError(
            f"{text!r} gives {shown} {what}s (at most {MAX_SWEEP_ANGLES}); use a larger STEP"
        )
    return int(math.floor(q + 1e-9)) + 1


#: Significant digits sweep values are kept to (so that ``0.1:0.3:0.1`` gives 0.3,
#: not 0.30000000000000004).
SPEC_DIGITS = 12


def _range_values(text: str, what: str, below: float | None = None) -> list[float]:
    """``START, START+STEP, ..., STOP`` (inclusive) from ``START:STOP:STEP``.

    Values are kept to :data:`SPEC_DIGITS` significant digits; with ``below``, a
    value under it that those digits round up to it is refused, saying so.
    """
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
    n = _spec_count(start, stop, step, text, what)
    raw = [start + k * step for k in range(n)]
    values = [float(f"{v:.{SPEC_DIGITS}g}") for v in raw]
    if below is not None and stop < below <= max(values):
        # 89.99999999999 is 90 to 12 digits: not "gives 90" without saying why
        v, r = next((v, r) for v, r in zip(values, raw, strict=True) if v >= below)
        # one unit in the last of the kept digits below it: 89.9999999999 for 90
        unit = 10.0 ** (math.floor(math.log10(below)) - SPEC_DIGITS + 1)
        largest = f"{below - unit:.{SPEC_DIGITS}g}"
        why = f"{r:.15g}, which is" if r < below else f"{v:g}: its STOP {stop:.15g} is"
        raise argparse.ArgumentTypeError(
            f"{text!r} gives {why} {below:g} to the {SPEC_DIGITS} significant digits a "
            f"range's values are kept to; the largest {what} a range accepts is {largest}"
        )
    return values


def _values(text: str, what: str, ranges_only: bool, below: float | None = None) -> list[float]:
    """Values of a SPEC: ``START:STOP:STEP``, or (unless ``ranges_only``) one value or a
    comma-separated list of values and ranges."""
    if ranges_only:
        return _range_values(text.strip(), what, below)
    values: list[float] = []
    for part in text.split(","):
        part = part.strip()
        if ":" in part:
            values += _range_values(part, what, below)
        else:
            try:
                v = float(part)
            except ValueError:
                raise argparse.ArgumentTypeError(
                    f"expected a number, START:STOP:STEP or a comma-separated list of them, "
                    f"got {text!r}"
                ) from None
            if not math.isfinite(v):
                raise argparse.ArgumentTypeError(f"expected finite numbers, got {text!r}")
            values.append(v)
        if len(values) > MAX_SWEEP_ANGLES:
            raise argparse.ArgumentTypeError(
                f"{text!r} gives more than {MAX_SWEEP_ANGLES} {what}s; use fewer values"
            )
    return list(dict.fromkeys(values))


def _angles(text: str, ranges_only: bool) -> list[float]:
    angles = _values(text, "half-angle", ranges_only, below=90.0)
    bad = [a for a in angles if not 0 <= a < 90]
    if bad:
        raise argparse.ArgumentTypeError(
            f"every half-angle must lie in [0, 90) degrees, but {text!r} gives {bad[0]:g}"
        )
    return angles


def angle_range(text: str) -> list[float]:
    """Half-angles ``START, START+STEP, ..., STOP`` (inclusive) from ``START:STOP:STEP``."""
    return _angles(text, ranges_only=True)


def angle_spec(text: str) -> list[float]:
    """Half-angles from one value, ``START:STOP:STEP`` or a comma-separated list of them."""
    return _angles(text, ranges_only=False)


def mu_spec(text: str) -> list[float]:
    """Friction coefficients from one value, ``START:STOP:STEP`` or a comma-separated list."""
    values = _values(text, "friction coefficient", ranges_only=False)
    bad = [v for v in values if v < 0]
    if bad:
        raise argparse.ArgumentTypeError(
            f"every friction coefficient must be >= 0, but {text!r} gives {bad[0]:g}"
        )
    return values


# ---------------------------------------------------------------- common options


def add_input(p: argparse.ArgumentParser) -> None:
    """Add INPUT and the reader options (each refused for formats it does not fit)."""
    p.add_argument(
        "input",
        metavar="INPUT",
        help="file with WKT, GeoJSON or icropt JSON, an image mask or photo (.png .jpg .tif "
        ".bmp), SVG, DXF or a mesh (.stl .obj .ply .off); '-' for standard input; "
        "or example:NAME (rectangle, triangle, star, ellipse, superellipse, "
        "letter-a, letter-o, two-parts)",
    )
    add_reader_options(p, feature=True)


def add_reader_options(p: argparse.ArgumentParser, *, feature: bool = False) -> None:
    """Add the reader options (docs/inputs.md), with ``--feature`` when ``feature``."""
    from ..readers.image import DEFAULT_MIN_FEATURE_PX, DEFAULT_SIMPLIFY_PX

    g = p.add_argument_group("input options (each for some formats only)")
    if feature:
        g.add_argument(
            "--feature",
            default=None,
            metavar="ID|INDEX",
            help="GeoJSON FeatureCollection: the feature to read, by its id or name or its "
            "index from 0 (icropt batch reads them all)",
        )
    g.add_argument(
        "--pixel-size",
        type=pixel_length,
        default=None,
        metavar="S",
        help="image: length of a pixel's side, with its unit if known, e.g. 0.2mm "
        "(default 1: lengths in pixels)",
    )
    g.add_argument(
        "--threshold",
        type=fraction,
        default=None,
        metavar="T",
        help="image: object pixels are brighter than T x the full range (default 0.5); "
        "the outline is the grey level T",
    )
    g.add_argument(
        "--invert",
        action="store_const",
        const=True,
        default=None,
        help="image: the object is dark on a light background",
    )
    g.add_argument(
        "--simplify-px",
        type=non_negative,
        default=None,
        metavar="P",
        help=f"image: simplify the traced outline within P pixels, straight edges refitted "
        f"and corners restored (default {DEFAULT_SIMPLIFY_PX:g}; 0 keeps the raw trace)",
    )
    g.add_argument(
        "--min-feature-px",
        type=non_negative,
        default=None,
        metavar="D",
        help=f"image: specks, pin-holes and edge notches narrower than D pixels are noise "
        f"and dropped, with a warning (default {DEFAULT_MIN_FEATURE_PX:g}; 0 keeps every pixel)",
    )
    g.add_argument(
        "--flatten-tolerance",
        type=tolerance,
        default=None,
        metavar="T",
        help="SVG, DXF: largest distance of curves from their chords, in drawing "
        "units (default 0.001 x the drawing's size)",
    )
    g.add_argument(
        "--slice-z",
        type=finite,
        default=None,
        metavar="Z",
        help="mesh: cut by the plane z = Z (default: the middle of the z extent)",
    )
    g.add_argument(
        "--plane-origin",
        type=finite,
        nargs=3,
        default=None,
        metavar=("X", "Y", "Z"),
        help="mesh: cut by a plane through this point (default: the box centre)",
    )
    g.add_argument(
        "--plane-normal",
        type=finite,
        nargs=3,
        default=None,
        metavar=("X", "Y", "Z"),
        help="mesh: cut by a plane with this normal (default 0 0 1)",
    )


def add_friction(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--half-angle",
        type=half_angle,
        default=None,
        metavar="DEG",
        help="friction-cone half-angle in degrees, in [0, 90) (default 20)",
    )
    p.add_argument(
        "--mu",
        type=mu_value,
        default=None,
        metavar="MU",
        help="friction coefficient tan(half-angle), instead of --half-angle",
    )


def add_mode(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--mode",
        choices=MODES,
        default="both",
        help="grasps that count: fingers pushing towards each other, away from "
        "each other, or either (default both)",
    )


def add_simplify(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--simplify",
        type=tolerance,
        default=None,
        metavar="TOL",
        help="simplify the outline first (shapely simplify, topology preserved) "
        "with tolerance TOL > 0",
    )


def add_quiet(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--quiet",
        action="store_true",
        help="no progress bar (it is shown only when standard error is a terminal)",
    )


# ---------------------------------------------------------------- helpers


class _NoProgress:
    """Stands in for a progress bar that is off."""

    total = 0

    def update(self, n: int = 1) -> None:
        pass

    def refresh(self) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(total: int, *, quiet: bool, desc: str, unit: str):
    """A tqdm progress bar on standard error, or a stand-in doing nothing.

    The bar is shown only when standard error is a terminal, ``quiet`` is
    false and tqdm is installed (``pip install 'icropt[batch]'``); it has
    ``update(n)``, a settable ``total``, ``refresh()`` and ``close()``.
    """
    stream = sys.stderr
    if quiet or stream is None or not getattr(stream, "isatty", lambda: False)():
        return _NoProgress()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoProgress()
    return tqdm(total=total, desc=desc, unit=unit, file=stream, dynamic_ncols=True, leave=False)


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy scalars and arrays, tuples and non-finite floats made JSON-safe."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    return obj


def json_text(document: Any) -> str:
    """Strict JSON (no NaN or infinity: they become null), indented by two spaces."""
    return json.dumps(jsonable(document), indent=2, allow_nan=False)


def _quiet_stdout() -> None:
    """Point file descriptor 1 at the null device, so that exiting flushes nothing into it."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError, io.UnsupportedOperation):
        pass


def write_stdout(text: str) -> None:
    """Write ``text`` and a newline to standard output, flushed, or fail cleanly.

    Parameters
    ----------
    text : str
        What to print; a final newline is added when missing.

    Raises
    ------
    UsageError
        ``cannot write to standard output: <reason>`` when the write or the
        flush fails (e.g. ``> /dev/full``: "No space left on device"), or
        when there is no standard output (``>&-``: "it is closed"); the
        unwritten rest is dropped so that exiting does not fail again.
    BrokenPipeError
        When the reader went away (``| head``); :func:`icropt.cli.main` stops quietly.
    """
    stream = sys.stdout
    if stream is None:  # the shell closed it (>&-): Python has no sys.stdout at all
        raise UsageError("cannot write to standard output: it is closed")
    try:
        stream.write(text if text.endswith("\n") else text + "\n")
        stream.flush()
    except BrokenPipeError:
        raise
    except (OSError, ValueError) as e:  # ValueError: "I/O operation on closed file"
        _quiet_stdout()
        reason = e.strerror if isinstance(e, OSError) and e.strerror else e
        raise UsageError(
            f"cannot write to standard output: {one_line(reason, CLI_LINE_CHARS)}"
        ) from None


def write_stderr(text: str) -> None:
    """Write ``text`` and a newline to standard error, flushed; nothing when it is closed.

    ``print(..., file=sys.stderr)`` with standard error closed (``2>&-``,
    ``sys.stderr`` None) would print onto standard output instead.
    """
    stream = sys.stderr
    if stream is None:
        return
    try:
        stream.write(text if text.endswith("\n") else text + "\n")
        stream.flush()
    except (OSError, ValueError):
        pass


def friction(args: argparse.Namespace) -> tuple[float | None, float | None]:
    """``(half_angle_deg, mu)`` from the options, refusing both at once."""
    if args.half_angle is not None and args.mu is not None:
        raise UsageError("--half-angle and --mu cannot be used together; give one of them")
    if args.half_angle is None and args.mu is None:
        return 20.0, None
    return args.half_angle, args.mu


def plot_formats() -> dict[str, str]:
    """The picture formats ``--plot`` writes, by extension: every format matplotlib's
    ``savefig`` writes (``{".png": "png", ".jpg": "jpg", ".eps": "eps", ...}``)."""
    from matplotlib.backend_bases import FigureCanvasBase

    return {f".{k.lower()}": k.lower() for k in FigureCanvasBase.get_supported_filetypes()}


def check_plot_path(path: str | None) -> str | None:
    """The picture format of ``path``, after checking that it can be written."""
    if path is None:
        return None
    ext = os.path.splitext(path)[1]
    formats = plot_formats()
    fmt = formats.get(ext.lower())
    if fmt is None:
        shown = repr(ext) if ext else "none"
        raise UsageError(
            f"--plot {path!r}: unsupported picture extension {shown}; matplotlib writes "
            + ", ".join(sorted(formats))
        )
    if fmt == "pgf":  # matplotlib measures the text with TeX
        import shutil

        import matplotlib

        tex = matplotlib.rcParams["pgf.texsystem"]
        if shutil.which(tex) is None:
            raise UsageError(
                f"--plot {path!r}: matplotlib writes .pgf with {tex}, which is not installed; "
                "use .pdf or .svg"
            )
    if os.path.isdir(path):
        raise UsageError(f"cannot write picture {path!r}: it is a directory")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise UsageError(f"cannot write picture {path!r}: directory {folder!r} does not exist")
    if not os.access(folder, os.W_OK):
        raise UsageError(f"cannot write picture {path!r}: directory {folder!r} is not writable")
    return fmt


def offscreen_figure():
    """An empty off-screen matplotlib Figure (no pyplot, no GUI), constrained layout."""
    import matplotlib

    if "matplotlib.pyplot" not in sys.modules:
        matplotlib.use("Agg")
    from matplotlib.figure import Figure

    return Figure(layout="constrained")


def new_figure(widths: Sequence[float] = (1.0,)):
    """An off-screen matplotlib Figure (no pyplot, no GUI) with panels of relative ``widths``
    (each clamped, sized as :func:`icropt.plot_result`'s, ``icropt/plotting/style.py``)."""
    from ..plotting.style import clamped_width, figure_size

    widths = [clamped_width(float(w)) for w in widths]
    fig = offscreen_figure()
    fig.set_size_inches(*figure_size(widths))
    axes = fig.subplots(1, len(widths), squeeze=False, width_ratios=widths)[0]
    return fig, list(axes)


class _Opaque(logging.Filter):
    """Holds back matplotlib's PostScript "does not support transparency" log line
    (said instead once as an icropt warning, see :func:`save_figure`)."""

    seen = False

    def filter(self, record: logging.LogRecord) -> bool:
        if "transparency" in record.getMessage():
            self.seen = True
            return False
        return True


@contextlib.contextmanager
def _source_date():
    """``SOURCE_DATE_EPOCH`` 0 unless set (the date matplotlib writes in PostScript)."""
    if "SOURCE_DATE_EPOCH" in os.environ:
        yield
        return
    os.environ["SOURCE_DATE_EPOCH"] = "0"
    try:
        yield
    finally:
        os.environ.pop("SOURCE_DATE_EPOCH", None)


def save_figure(fig, path: str, fmt: str) -> None:
    """Write ``fig`` to ``path`` as ``fmt`` (see :func:`plot_formats`), the same bytes every
    run: no dates, no random ids."""
    import matplotlib

    kw = {"dpi": PLOT_DPI, "bbox_inches": "tight"}
    if fmt in PLOT_METADATA:
        kw["metadata"] = PLOT_METADATA[fmt]
    opaque = _Opaque()
    ps_log = logging.getLogger("matplotlib.backends.backend_ps")
    ps_log.addFilter(opaque)
    try:
        with matplotlib.rc_context({"svg.hashsalt": SVG_HASHSALT}), _source_date():
            if fmt == "svgz":  # matplotlib's gzip stream carries the time: gzip here
                buf = io.BytesIO()
                fig.savefig(buf, format="svg", **kw)
                with open(path, "wb") as fh:
                    fh.write(gzip.compress(buf.getvalue(), mtime=0))
            else:
                fig.savefig(path, format=fmt, **kw)
    except OSError as e:
        raise UsageError(
            f"cannot write picture {path!r}: {one_line(e.strerror or e, CLI_LINE_CHARS)}"
        ) from None
    except (RuntimeError, ValueError, ImportError) as e:
        if fmt in ("png", "svg", "pdf"):
            raise
        # a backend of matplotlib's that needs what is not installed (TeX, a Pillow plugin)
        raise UsageError(
            f"cannot write picture {path!r} as {fmt}: {one_line(e, CLI_LINE_CHARS)}"
        ) from None
    finally:
        ps_log.removeFilter(opaque)
    if opaque.seen:
        warnings.warn(
            f"{path!r}: PostScript has no transparency; the translucent fills are drawn opaque "
            "(.pdf or .svg keep them)",
            ICRWarning,
            stacklevel=2,
        )


def reader_options(args: argparse.Namespace) -> dict[str, Any]:
    """The reader options given on the command line, by keyword."""
    out = {}
    for key in READER_FLAGS.values():
        value = getattr(args, key, None)
        if value is not None:
            out[key] = value
    if isinstance(out.get("pixel_size"), tuple):  # --pixel-size 0.2mm
        out["pixel_size"], out["pixel_unit"] = out["pixel_size"]
    return out


class Loaded(NamedTuple):
    """An INPUT read for a subcommand."""

    #: The validated object (simplified when ``--simplify`` was given).
    geometry: Any
    #: Lines on what the reader and ``--simplify`` did, or None.
    note: str | None
    #: The ``source`` block of JSON output: ``format``, the reader's ``note``,
    #: its ``details`` (tolerances, counts) and the length ``unit`` (None: unknown).
    source: dict[str, Any]

    @property
    def unit(self) -> str | None:
        """The object's length unit (``"mm"``), None when the input does not say it."""
        return self.source.get("unit")


def load_source(args: argparse.Namespace) -> Loaded:
    """The validated object named by INPUT, read once through :func:`icropt.readers.read_outline`.

    Applies the reader options and ``--simplify``; the reader's warnings go to
    standard error as ``icropt: warning: ...`` lines (see :func:`icropt.cli.main`).
    """
    from ..readers import MAX_VERTICES, read_outline

    options = reader_options(args)
    tol = getattr(args, "simplify", None)
    cap = MAX_VERTICES * (SIMPLIFY_VERTEX_FACTOR if tol is not None else 1)
    notes = []
    try:
        outline = read_outline(args.input, max_vertices=cap, option_names=OPTION_NAMES, **options)
    except ParameterError as e:  # an option's fault: named by its flag already
        raise UsageError(str(e)) from None
    except TooLargeError as e:
        if tol is None:
            raise
        raise UsageError(
            f"{one_line(e, 200).split(';')[0]}, even with --simplify (which reads up to "
            f"{cap} vertices); simplify the outline with another tool first"
        ) from None
    if outline.note:
        notes.append(outline.note)
    geom, note = simplify_input(outline.geometry, tol)
    if note:
        notes.append(note)
    source = {
        "format": outline.format,
        "note": outline.note,
        "details": dict(outline.details),
        "unit": source_unit(outline.details),
    }
    return Loaded(geom, "\n".join(notes) or None, jsonable(source))


def source_unit(details) -> str | None:
    """The length unit a reader found (``details["unit"]``: SVG, DXF, image), or None
    when it knows none (text, meshes, an SVG or DXF without a size)."""
    unit = details.get("unit")
    if not isinstance(unit, str) or unit in _NO_UNIT:
        return None
    return unit


def unit_line(unit: str | None, criterion: str | None = None) -> str | None:
    """The text output's line on units, when the input gives one: ``lengths in mm
    (a * b in mm^2)``; None otherwise (the output is as for a unitless input)."""
    if unit is None:
        return None
    if criterion == "area":
        return f"lengths in {unit} (a * b in {unit}^2)"
    if criterion is None:
        return f"lengths in {unit} (area in {unit}^2)"
    return f"lengths in {unit}"


def load_input(args: argparse.Namespace):
    """``(geometry, note)`` of :func:`load_source`."""
    loaded = load_source(args)
    return loaded.geometry, loaded.note


def n_vertices(geom) -> int:
    from ..readers import n_vertices as count

    return count(geom)


def simplify_input(geom, tol: float | None):
    """``geom`` simplified with tolerance ``tol`` (validated), and a note for the output."""
    if tol is None:
        return geom, None
    from shapely.geometry import MultiPolygon, Polygon

    from ..readers import load_geometry

    n0 = n_vertices(geom)
    out = geom.simplify(tol, preserve_topology=True)
    if out.is_empty or not isinstance(out, (Polygon, MultiPolygon)) or out.area <= 0:
        raise UsageError(
            f"--simplify {tol:g} destroys the polygon (nothing is left); use a smaller tolerance"
        )
    try:
        out = load_geometry(out)
        n1 = n_vertices(out)
    except ICRError as e:
        raise UsageError(
            f"--simplify {tol:g} makes the polygon invalid ({one_line(e, 200)}); "
            "use a smaller tolerance"
        ) from None
    return out, f"simplified with tolerance {tol:g}: {n0} -> {n1} vertices"
