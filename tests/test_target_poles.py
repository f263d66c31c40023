"""A trajectory target with a pole between the samples is refused before the run (interval
bounds of targets/expression_bounds.py); smooth paths never are; constant folding keeps its
digits (docs/hardening.md, second round, class 5)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest
from hostile_cli import (
    cli,
    refused,
    scenario_file,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

# ------------------------------------------------------------ class 5: poles and folding
POLES = {
    "tan": ("tan(t)", 1.5708),
    "reciprocal": ("1/(t - 0.505)", 0.505),
    "inverse-square": ("1/(t**2 - 2)", 1.41421),
    "log-inside": ("log(abs(t - 2.345))", 2.345),
    "sec-of-fast": ("1/cos(3*t)", 0.523599),
    "rate-pole": ("sqrt(abs(t - 1.005))", 1.005),
}


@pytest.mark.parametrize("text,where", POLES.values(), ids=POLES.keys())
def test_a_pole_between_the_samples_is_refused_before_the_run(tmp_path, capsys, text, where):
    scen = scenario_file(
        tmp_path, duration=3, target={"type": "trajectory", "x": text, "y": "0", "theta": "0"}
    )
    line = refused(
        capsys,
        "simulate",
        scen,
        "--out",
        tmp_path / "o",
        match=r"target x\* = .* is unbounded or undefined near t = ",
    )
    at = float(re.search(r"near t = ([0-9.e+-]+) s", line).group(1))
    assert abs(at - where) < 1e-3, line
    assert not (tmp_path / "o").exists()


SMOOTH = st.sampled_from(
    [
        "sin(t**2)",
        "t",
        "cos(3*t) + t",
        "exp(-t)*sin(5*t)",
        "atan(t - 1)",
        "tanh(2*t)",
        "t**3/10",
        "sqrt(t**2 + 1)",
        "2*cos(2*pi*t)",
        "max(t, 1)",
        "abs(t - 0.5)",
        "log(t + 1)",
        "1/(t**2 + 0.5)",
    ]
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(SMOOTH, SMOOTH, st.floats(0.5, 20.0))
def test_smooth_paths_are_never_refused_by_the_bound_check(x, y, duration):
    from omnikin.targets import TrajectoryTarget
    from omnikin.targets.expressions import check_target_between_samples, parse_expression

    target = TrajectoryTarget(parse_expression(x), parse_expression(y))
    check_target_between_samples(target, 0.0, duration)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.05, 6.0), st.floats(1.0, 4.0))
def test_a_shifted_pole_is_always_found(at, scale):
    from omnikin.targets.expressions import parse_expression, unbounded_between

    e = parse_expression(f"{scale!r}/(t - {at!r})")
    found = unbounded_between(e.value, 0.0, 6.5)
    assert found is not None and abs(found - at) < 1e-6


def test_x_t_y_sin_t_squared_runs(tmp_path, capsys):
    scen = scenario_file(
        tmp_path, duration=4, target={"type": "trajectory", "x": "t", "y": "sin(t**2)"}
    )
    status, out, err = cli(capsys, "simulate", scen, "--out", tmp_path / "o")
    assert status == 0, err


@pytest.mark.parametrize(
    "text,expected",
    [
        ("asin(sin(10**15))", math.asin(math.sin(1e15))),
        ("asin(sin(10**15))*t", math.asin(math.sin(1e15))),
        ("t - 1 + sin(10**15)", math.sin(1e15)),
        ("sin(10**15)*t", math.sin(1e15)),
    ],
)
def test_constant_folding_keeps_its_digits(text, expected):
    from omnikin.targets.expressions import parse_expression

    value = parse_expression(text)(np.array([1.0]))[0]
    assert value == pytest.approx(expected, rel=1e-12, abs=1e-12)
