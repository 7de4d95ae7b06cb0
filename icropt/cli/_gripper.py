"""The gripper options of the subcommands: opening limit, fingertip radius, alternatives."""

from __future__ import annotations

import argparse
from typing import Any

from ._common import number

#: Most alternatives ``solve --top`` computes (each is one more solve).
MAX_TOP = 100


def opening(text: str) -> float:
    """``--max-width``: a finite length > 0."""
    value = number(text, "a length (a number)")
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0 (the gripper's largest opening), got {text}")
    return value


def radius(text: str) -> float:
    """``--finger-radius``: a finite length >= 0 (0: point fingers)."""
    value = number(text, "a length (a number)")
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (0: point fingers), got {text}")
    return value


def separation(text: str) -> float:
    """``--separation``: a finite length >= 0 (0: sites may touch)."""
    value = number(text, "a length (a number)")
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0 (0: sites may touch), got {text}")
    return value


def alternatives(text: str) -> int:
    """``--top``: a whole number in ``1..MAX_TOP``."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a whole number of alternatives, got {text!r}"
        ) from None
    if not 1 <= value <= MAX_TOP:
        raise argparse.ArgumentTypeError(f"must lie in 1..{MAX_TOP}, got {text}")
    return value


def add_gripper(p: argparse.ArgumentParser, *, top: bool = False, what: str = "") -> None:
    """Add ``--max-width`` and ``--finger-radius`` (and ``--top``, ``--separation``) in a
    "gripper" group."""
    g = p.add_argument_group("gripper options" + (f" ({what})" if what else ""))
    g.add_argument(
        "--max-width",
        type=opening,
        default=None,
        metavar="W",
        help="the gripper's largest opening: every contact pair of the regions at most "
        "W apart (default: no limit)",
    )
    g.add_argument(
        "--finger-radius",
        type=radius,
        default=None,
        metavar="R",
        help="fingertips are discs of radius R: contacts only where such a disc touches "
        "the boundary from outside the material (default 0: point fingers)",
    )
    if top:
        g.add_argument(
            "--top",
            type=alternatives,
            default=None,
            metavar="K",
            help="up to K alternative grasp sites: the best ICR, then the best whose "
            f"regions overlap none already chosen, and so on (K in 1..{MAX_TOP})",
        )
        g.add_argument(
            "--separation",
            type=separation,
            default=None,
            metavar="D",
            help="with --top: every contact of a later site at least D along the boundary "
            "from every contact of the earlier ones (default 0: sites may touch)",
        )


def gripper_keywords(args: argparse.Namespace) -> dict[str, Any]:
    """``max_width`` and ``finger_radius`` for :func:`icropt.optimal_icr`."""
    return {"max_width": args.max_width, "finger_radius": args.finger_radius or None}


def top_keywords(args: argparse.Namespace) -> dict[str, Any]:
    """``separation`` for :func:`icropt.top_icrs` (empty without ``--separation``).

    Raises
    ------
    icropt.cli.UsageError
        ``--separation`` without ``--top``.
    """
    if getattr(args, "separation", None) is None:
        return {}
    if args.top is None:
        from ._common import UsageError

        raise UsageError("--separation applies to --top only (the distance between sites)")
    return {"separation": args.separation}
