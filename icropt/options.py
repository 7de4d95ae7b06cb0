"""The options of a two-finger solve, checked once: the criteria, the grasp modes, the
frozen :class:`Options` and :func:`check_options`, shared by every entry point
(:func:`icropt.optimal_icr`, ``icropt solve``, ``icropt sweep``, :func:`icropt.solve_many`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._checks import check_choice, check_length
from .errors import ParameterError
from .force_closure import friction_half_angle

__all__ = ["CRITERIA", "MODES", "Options", "check_gripper", "check_options", "check_rings"]

CRITERIA = ("area", "square")
MODES = ("both", "squeeze", "stretch")


@dataclass(frozen=True)
class Options:
    """Checked options of one solve (:func:`check_options`)."""

    alpha: float
    criterion: str = "area"
    mode: str = "both"
    certify: bool = True
    rings: tuple[int, int] | None = None
    finger_radius: float | None = None
    max_width: float | None = None

    @property
    def half_angle_deg(self) -> float:
        """Friction-cone half-angle in degrees."""
        return float(np.rad2deg(self.alpha))

    @property
    def mu(self) -> float:
        """Friction coefficient."""
        return float(np.tan(self.alpha))


def check_gripper(finger_radius=None, max_width=None) -> tuple[float | None, float | None]:
    """The gripper's options checked: ``(finger_radius, max_width)``, a radius of 0 as None.

    Raises
    ------
    icropt.errors.ParameterError
        For a radius or width that is not a finite length >= 0 (a width of 0 too).
    """
    radius = check_length("finger_radius", finger_radius)
    width = check_length("max_width", max_width)
    if width == 0.0:
        raise ParameterError("max_width must be > 0 (None: no limit); got 0")
    return (radius if radius else None), width


def check_rings(rings) -> tuple[int, int]:
    """Check a ring pair: two ring numbers, integers >= 0 (not bools, not floats).

    Parameters
    ----------
    rings : (int, int)
        Finger 1's ring and finger 2's ring; numpy integers are accepted.

    Returns
    -------
    (int, int)

    Raises
    ------
    icropt.errors.ParameterError
        Naming ``rings``, for anything but a pair of integers >= 0. Whether the
        object has those rings is for the caller to check.
    """
    try:
        r1, r2 = rings
    except (TypeError, ValueError):
        raise ParameterError(f"rings must be a pair of ring numbers; got {rings!r}") from None
    for r in (r1, r2):
        if isinstance(r, bool) or not isinstance(r, (int, np.integer)) or r < 0:
            raise ParameterError(f"rings must hold ring numbers >= 0; got {rings!r}")
    return int(r1), int(r2)


def check_options(
    half_angle_deg=None,
    mu=None,
    *,
    criterion: str = "area",
    mode: str = "both",
    certify: bool = True,
    rings=None,
    finger_radius=None,
    max_width=None,
) -> Options:
    """Check every option of a solve at once.

    Raises
    ------
    icropt.errors.ParameterError
        Naming the first option out of range or of the wrong kind.
    """
    alpha = friction_half_angle(half_angle_deg, mu)
    check_choice("criterion", criterion, CRITERIA)
    check_choice("mode", mode, MODES)
    if not isinstance(certify, (bool, np.bool_)):
        raise ParameterError(f"certify must be True or False; got {certify!r}")
    pair = None if rings is None else check_rings(rings)
    radius, width = check_gripper(finger_radius, max_width)
    return Options(
        alpha=alpha,
        criterion=criterion,
        mode=mode,
        certify=bool(certify),
        rings=pair,
        finger_radius=radius,
        max_width=width,
    )
