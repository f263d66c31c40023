"""The feasible region is computed scale-free and refuses wheel speed limits outside a sane range
(issue 25, item 7): a tiny or huge limit used to crash qhull (a segfault at 1e-200)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import SimulationError, presets
from omnikin.formats.robot_file import load_robot
from omnikin.kinematics.feasibility import MAX_LIMIT_RATIO, SPEED_LIMIT_RANGE, feasible_region

ROOT = Path(__file__).resolve().parents[1]
IRREGULAR = ROOT / "examples" / "robots" / "five_omni_irregular.yaml"
ROBOTS = {
    "three_omni": presets.three_omni(),
    "four_mecanum": presets.four_mecanum(),
    "five_omni_irregular": load_robot(IRREGULAR),
}


def _sorted(v: np.ndarray) -> np.ndarray:
    return v[np.lexsort(np.round(v.T / np.max(np.abs(v), axis=0)[:, None], 9))]


@pytest.mark.parametrize(
    "limit", [1e-300, 1e-200, 1e-100, 1e-4, 2e5, 1e200, 1e300], ids=lambda v: f"{v:g}"
)
def test_limits_outside_the_range_are_refused(limit):
    with pytest.raises(
        SimulationError,
        match=r"wheel_speed_limit = .*: must be between 0\.001 "
        r"and 100000 rad/s",
    ):
        feasible_region(presets.three_omni(), limit)


def test_one_absurd_wheel_limit_is_named():
    with pytest.raises(SimulationError, match=r"wheel_speed_limit\[3\] = 1e-300: must be between"):
        feasible_region(presets.four_mecanum(), [60, 60, 60, 1e-300])


def test_per_wheel_limits_with_an_absurd_ratio_are_refused():
    with pytest.raises(SimulationError, match="more than 1e\\+06 times the lowest"):
        feasible_region(presets.four_mecanum(), [1e-3, 1e-3, 1e-3, 1e4])


@pytest.mark.parametrize("name", sorted(ROBOTS))
@pytest.mark.parametrize("limit", list(SPEED_LIMIT_RANGE), ids=["lowest", "highest"])
def test_the_ends_of_the_range_give_the_scaled_region(name, limit):
    robot = ROBOTS[name]
    ref = feasible_region(robot, 60.0)
    region = feasible_region(robot, limit)
    np.testing.assert_allclose(
        region.vertices / limit,
        ref.vertices / 60.0,
        rtol=1e-12,
        atol=1e-12 * np.max(np.abs(ref.vertices / 60.0)),
    )
    assert region.max_rotation_rate / limit == pytest.approx(
        ref.max_rotation_rate / 60.0, rel=1e-12
    )


@settings(max_examples=40, deadline=None)
@given(
    st.floats(np.log10(SPEED_LIMIT_RANGE[0]), np.log10(SPEED_LIMIT_RANGE[1]) - np.log10(2)),
    st.lists(st.floats(0.0, np.log10(MAX_LIMIT_RATIO) / 3), min_size=5, max_size=5),
)
def test_per_wheel_limits_scale_exactly(log_k, log_ratios):
    """Scaling every limit by k scales the polytope by k, whatever the mix of limits."""
    robot = ROBOTS["five_omni_irregular"]
    base = 10.0 ** np.asarray(log_ratios) * 1e-3
    k = 10.0**log_k / base.max()
    if base.min() * k < SPEED_LIMIT_RANGE[0]:
        k = SPEED_LIMIT_RANGE[0] / base.min()
    ref = feasible_region(robot, base * 1e3 / base.max())
    region = feasible_region(robot, base * k)
    assert region.vertices.shape == ref.vertices.shape
    s = k * base.max() / 1e3
    np.testing.assert_allclose(
        _sorted(region.vertices / s),
        _sorted(ref.vertices),
        rtol=1e-9,
        atol=1e-9 * np.max(np.abs(ref.vertices)),
    )
    assert np.all(region.contains(region.vertices, tol=1e-9))


@pytest.mark.parametrize("text", ["1e-200", "1e-300", "1e200", "60,60,60,60,1e-300"])
def test_the_limits_command_refuses_in_one_line(text):
    """In a subprocess: before the fix qhull segfaulted, which would kill the test runner."""
    proc = subprocess.run(
        [sys.executable, "-m", "omnikin", "limits", str(IRREGULAR), "--wheel-speed-limit", text],
        capture_output=True,
        text=True,
        timeout=60,
        env={"PYTHONPATH": str(ROOT / "src"), "PATH": "/usr/bin"},
    )
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.splitlines()
    assert len(lines) == 1 and "must be between 0.001 and 100000 rad/s" in lines[0], proc.stderr
    assert proc.stdout == ""
