"""``--fingers 3`` of ``solve`` and ``batch``: the three-finger search's options and the
two-finger options it refuses."""

from __future__ import annotations

import argparse
from typing import Any

from ._common import UsageError, number
from ._options import THREE_FINGER_FLAGS

#: Finger counts ``--fingers`` takes.
FINGERS = (2, 3)
#: The criterion of three-finger regions (:data:`icropt.three_finger._api.CRITERIA`).
THREE_FINGER_CRITERIA = ("cube",)


def finger_count(text: str) -> int:
    """``--fingers``: 2 or 3."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 2 or 3, got {text!r}") from None
    if value not in FINGERS:
        raise argparse.ArgumentTypeError(f"must be 2 or 3, got {text}")
    return value


def gap_tolerance(text: str) -> float:
    """``--gap-tol``: a relative gap in (0, 1)."""
    value = number(text, "a relative gap (a number)")
    if not 0 < value < 1:
        raise argparse.ArgumentTypeError(f"must lie in (0, 1), got {text}")
    return value


def seconds(text: str) -> float:
    """``--time-limit``: a number of seconds > 0."""
    value = number(text, "a number of seconds")
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def separation(text: str) -> float:
    """``--min-separation``: a length >= 0."""
    value = number(text, "a length (a number)")
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (0: regions may touch), got {text}")
    return value


def add_fingers(p: argparse.ArgumentParser, *, rows: str = "") -> None:
    """Add ``--fingers`` and the three-finger options, in a group of their own."""
    g = p.add_argument_group(
        "three fingers (--fingers 3)",
    )
    g.add_argument(
        "--fingers",
        type=finger_count,
        default=2,
        metavar="N",
        help="2 (default: the exact optimal ICR) or 3: three regions, certified, with an "
        "upper bound on the optimum and the gap between them" + rows,
    )
    g.add_argument(
        "--gap-tol",
        type=gap_tolerance,
        default=None,
        metavar="G",
        help="stop once upper - lower <= G x upper, G in (0, 1) (default 0.02)",
    )
    g.add_argument(
        "--time-limit",
        type=seconds,
        default=None,
        metavar="SECONDS",
        help="stop the search after about this long, with the bounds reached (default: none)",
    )
    g.add_argument(
        "--min-separation",
        type=separation,
        default=None,
        metavar="D",
        help="least distance along the boundary between two regions on one ring, "
        "e.g. a finger's width (default 0: they may touch)",
    )


def check_fingers(args: argparse.Namespace, *, top: bool = False) -> None:
    """Refuse options that do not fit ``--fingers`` (one line, exit status 2).

    With two fingers: ``--criterion cube`` and the three-finger options. With
    three: the two-finger criteria, ``--mode squeeze`` / ``stretch``,
    ``--no-certify`` (three-finger regions are always certified), ``--max-width``,
    ``--separation`` and (``top``) ``--top``, which :func:`icropt.three_finger_icr`
    does not take.
    """
    criteria = args.criterion if isinstance(args.criterion, list) else [args.criterion]
    criteria = [c for c in criteria if c is not None]
    if args.fingers == 2:
        for c in criteria:
            if c in THREE_FINGER_CRITERIA:
                raise UsageError(
                    f"--criterion {c} is for --fingers 3; two fingers maximise area or square"
                )
        for flag, key in THREE_FINGER_FLAGS.items():
            if getattr(args, key) is not None:
                raise UsageError(
                    f"{flag} is for --fingers 3 (the search with bounds); the two-finger "
                    "optimum is exact"
                )
        return
    for c in criteria:
        if c not in THREE_FINGER_CRITERIA:
            raise UsageError(
                f"--criterion {c} is for two fingers; --fingers 3 maximises the shortest "
                "of the three regions (--criterion cube)"
            )
    if top and args.top is not None:
        raise UsageError("--top is for two fingers: --fingers 3 finds one set of three regions")
    if getattr(args, "separation", None) is not None:
        raise UsageError(
            "--separation is for --top (sites of two fingers apart); with --fingers 3, "
            "--min-separation keeps the three regions apart"
        )
    if args.max_width is not None:
        raise UsageError("--max-width is for two fingers: --fingers 3 has no opening limit")
    if args.mode not in (None, "both"):
        raise UsageError(
            f"--mode {args.mode} is for two fingers: with --fingers 3 every force-closure "
            "grasp counts"
        )
    if args.no_certify:
        raise UsageError(
            "--no-certify is for two fingers: three-finger regions are always certified "
            "(the certificate is the lower bound)"
        )


def three_finger_keywords(args: argparse.Namespace) -> dict[str, Any]:
    """The keywords of :func:`icropt.three_finger_icr` that the options give."""
    out: dict[str, Any] = {"finger_radius": args.finger_radius or None}
    for key in THREE_FINGER_FLAGS.values():
        if getattr(args, key) is not None:
            out[key] = getattr(args, key)
    return out
