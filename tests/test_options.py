"""Unit tests of icropt.options: the checked options of a two-finger solve."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from support import EXACT_RTOL

from icropt.errors import ParameterError
from icropt.options import CRITERIA, MODES, Options, check_gripper, check_options


def test_half_angle_and_mu_give_the_same_alpha():
    by_angle = check_options(20.0)
    by_mu = check_options(mu=np.tan(np.deg2rad(20.0)))
    assert by_angle.alpha == pytest.approx(np.deg2rad(20.0), rel=EXACT_RTOL)
    assert by_mu.alpha == pytest.approx(by_angle.alpha, rel=EXACT_RTOL)
    assert by_angle.half_angle_deg == pytest.approx(20.0, rel=EXACT_RTOL)
    assert by_angle.mu == pytest.approx(np.tan(np.deg2rad(20.0)), rel=EXACT_RTOL)


def test_defaults_and_every_choice_are_kept():
    opts = check_options(30.0)
    assert (opts.criterion, opts.mode, opts.certify) == ("area", "both", True)
    assert (opts.rings, opts.finger_radius, opts.max_width) == (None, None, None)
    for criterion in CRITERIA:
        for mode in MODES:
            got = check_options(30.0, criterion=criterion, mode=mode, certify=False)
            assert (got.criterion, got.mode, got.certify) == (criterion, mode, False)


def test_options_are_frozen():
    opts = check_options(20.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        opts.alpha = 0.0  # type: ignore[misc]
    assert isinstance(opts, Options)


def test_rings_numpy_integers_become_a_tuple_of_ints():
    opts = check_options(20.0, rings=np.array([1, 0]))
    assert opts.rings == (1, 0)
    assert all(type(r) is int for r in opts.rings)


def test_check_gripper_maps_a_zero_radius_to_none_and_keeps_lengths():
    assert check_gripper() == (None, None)
    assert check_gripper(0.0, 2.5) == (None, 2.5)
    radius, width = check_gripper(np.float32(0.25), 3)
    assert (radius, width) == (0.25, 3.0)
    assert isinstance(width, float)


@pytest.mark.parametrize(
    "kw, word",
    [
        ({"criterion": "volume"}, "criterion"),
        ({"criterion": 1}, "criterion"),
        ({"mode": "pinch"}, "mode"),
        ({"certify": 1}, "certify"),
        ({"certify": "yes"}, "certify"),
        ({"rings": 0}, "rings"),
        ({"rings": (0, 1, 2)}, "rings"),
        ({"rings": (0, -1)}, "rings"),
        ({"rings": (True, 0)}, "rings"),
        ({"rings": (0, 1.0)}, "rings"),
        ({"max_width": 0}, "max_width"),
        ({"max_width": -1.0}, "max_width"),
        ({"max_width": float("inf")}, "max_width"),
        ({"finger_radius": float("nan")}, "finger_radius"),
        ({"finger_radius": -0.5}, "finger_radius"),
    ],
)
def test_bad_options_are_parameter_errors_naming_the_option(kw, word):
    with pytest.raises(ParameterError, match=word):
        check_options(20.0, **kw)


def test_friction_must_be_given_once():
    with pytest.raises(ParameterError, match="half_angle_deg or mu"):
        check_options(20.0, mu=0.3)
