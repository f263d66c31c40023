"""A tangent heading θ* = atan2(y*', x*') (Eq.48) is refused only where the trajectory really
stops or the heading has no continuous branch (issue 25, item 18; docs/hardening.md, "Tangent
headings that turn fast").

``x = t, y = sin(t**2)`` has x*' = 1 everywhere, so its heading is atan(y*') on the whole line,
yet over 200 s it was refused ("undefined at t = 8-11 s"): the bisection that places extra grid
nodes where the heading turns fast had one cap on its pending intervals for the whole span of a
pass, and a trajectory that turns fast at thousands of places exceeded it.  The bisection now
runs chunk by chunk under a total budget (:data:`MAX_HEADING_BISECTION_NODES`)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import SimulationError
from omnikin.cli import main
from omnikin.targets import TrajectoryTarget
from omnikin.targets.heading import MAX_HEADING_BISECTION_NODES


def test_the_issue_example_is_accepted_over_200_s_and_is_exact():
    """x*' = 1 > 0: the continuous heading never leaves (−π/2, π/2), θ* = atan(2t·cos t²)."""
    target = TrajectoryTarget.from_expressions("t", "sin(t**2)")
    t = np.arange(0.0, 200.0, 0.01)
    pose, velocity = target.evaluate(t)
    dy = 2 * t * np.cos(t**2)
    ddy = 2 * np.cos(t**2) - 4 * t**2 * np.sin(t**2)
    np.testing.assert_allclose(pose[:, 2], np.arctan(dy), rtol=0, atol=1e-12)
    np.testing.assert_allclose(velocity[:, 2], ddy / (1 + dy**2), rtol=1e-12, atol=1e-9)


def test_the_issue_example_runs_through_simulate(tmp_path, capsys):
    scenario = tmp_path / "wiggle.yaml"
    scenario.write_text(
        "robot: {preset: three_omni}\ncontroller: {type: exponential, gain: 0.8}\n"
        "target: {type: trajectory, x: 't', y: 'sin(t**2)'}\n"
        "initial_pose: {x: 0, y: 0}\nduration: 200\ndt: 0.01\n"
    )
    status = main(["simulate", str(scenario), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 0, err
    assert (tmp_path / "out" / "wiggle.csv").stat().st_size > 0


def test_negative_times_are_resolved_the_same_way():
    target = TrajectoryTarget.from_expressions("t", "sin(t**2)")
    t = -np.arange(0.0, 120.0, 0.01)
    pose, _ = target.evaluate(t)
    np.testing.assert_allclose(pose[:, 2], np.arctan(2 * t * np.cos(t**2)), rtol=0, atol=1e-12)


@settings(max_examples=15, deadline=None)
@given(st.floats(0.1, 3.0), st.floats(0.2, 2.0), st.floats(20.0, 120.0), st.booleans())
def test_fast_turning_headings_that_never_stop_are_accepted(amplitude, rate, duration, swap):
    """x*' = 1 (or y*' = 1): the speed never drops below 1, so the heading must be accepted
    whatever its turn rate, and equals atan of the other rate (or π/2 minus it)."""
    wiggle = f"{amplitude!r}*sin({rate!r}*t**2)"
    x, y = (wiggle, "t") if swap else ("t", wiggle)
    target = TrajectoryTarget.from_expressions(x, y)
    t = np.linspace(0.0, duration, 4001)
    pose, _ = target.evaluate(t)
    d = amplitude * 2 * rate * t * np.cos(rate * t**2)
    expected = np.arctan2(1.0, d) if swap else np.arctan(d)
    np.testing.assert_allclose(pose[:, 2], expected, rtol=0, atol=1e-9)


@pytest.mark.parametrize(
    "x, y, at",
    [
        ("t*(t - 1)", "0", "0.5"),  # stops and turns back at t = 1/2
        ("t**2", "0", "0"),  # starts at rest
        ("0*t", "0", "0"),  # a circle of radius zero: never moves
        ("(t - 3)**3", "(t - 3)**2", "3"),  # a cusp: the heading jumps by π at t = 3
        ("t - t**2/2", "0", "1"),  # stops at t = 1
        ("sin(t)", "0", "1.5708"),  # stops at π/2 (x*' = cos t)
        ("(t - 150)**2", "0.5*sin(t**2)*(t - 150)**2", "150"),  # stops at 150 after fast turns
    ],
    ids=[
        "turn-back",
        "start-at-rest",
        "zero-circle",
        "cusp",
        "stop-at-1",
        "cosine-stop",
        "stop-after-wiggles",
    ],
)
def test_real_stops_are_still_refused_at_the_right_time(x, y, at):
    target = TrajectoryTarget.from_expressions(x, y)
    t = np.arange(0.0, 200.0, 0.01)
    with pytest.raises(SimulationError, match=rf"undefined at t = {at}\d* s"):
        target.evaluate(t)


def test_a_stop_after_the_run_does_not_matter():
    target = TrajectoryTarget.from_expressions("(t - 150)**2", "0.5*sin(t**2)*(t - 150)**2")
    target.evaluate(np.arange(0.0, 140.0, 0.01))


def test_a_heading_that_turns_too_fast_is_refused_within_its_budget():
    """sin(t**4) over 200 s turns at up to 16·t⁶ ≈ 1e15 rad/s: refused where the finest grid
    or the budget gives out, with a message that says so (not that the trajectory stops)."""
    target = TrajectoryTarget.from_expressions("t", "sin(t**4)")
    with pytest.raises(
        SimulationError,
        match=r"turns too fast to be resolved past t = [\d.]+ s "
        r"\((more than|it turns by more than 1 rad)"
        r".*\), although the trajectory does not stop",
    ):
        target.evaluate(np.arange(0.0, 200.0, 0.01))
    assert target._heading._bisection_nodes <= MAX_HEADING_BISECTION_NODES + 2**25
