"""Swerve limits: the exact feasible twist set under a module speed limit, and limiting a command
after discretisation without drift (allwpilib #7332; WPILib's drift measured beside ours)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin.errors import GeometryError, SimulationError
from omnikin.geometry import se2_exp
from omnikin.kinematics.discretize import discretize
from omnikin.kinematics.swerve import SwerveModule, SwerveRobot
from omnikin.kinematics.swerve_limits import (
    limit_discrete_twist,
    limit_twist,
    peak_ratio,
    swerve_feasible_region,
)

SQUARE = SwerveRobot.square(0.29, 0.0508)
THREE = SwerveRobot(
    [SwerveModule(0.3 * math.cos(a), 0.3 * math.sin(a), 0.05) for a in np.radians([0, 120, 240])]
)
LONG = SwerveRobot([SwerveModule(x, y, 0.08) for y in (0.3, -0.3) for x in (0.6, 0.0, -0.6)])
ROBOTS = {"square": SQUARE, "three": THREE, "six-long": LONG}


# ------------------------------------------------------------------ the feasible set, exactly
@pytest.mark.parametrize("name", list(ROBOTS))
def test_top_speeds_put_one_module_exactly_at_its_limit(name):
    robot = ROBOTS[name]
    region = swerve_feasible_region(robot, 80.0)
    c = 80.0 * robot.radii
    assert region.top_speed(0.3) == pytest.approx(np.min(c), rel=1e-15)  # every way the same
    top_w = region.max_rotation_rate
    assert top_w == pytest.approx(np.min(c / np.hypot(*robot.positions.T)), rel=1e-15)
    for omega in (0.0, 0.3 * top_w, -0.7 * top_w, 0.999 * top_w):
        for ang in np.linspace(-math.pi, math.pi, 13):
            s = region.top_speed(ang, omega)
            twist = [s * math.cos(ang), s * math.sin(ang), omega]
            assert peak_ratio(robot, twist, 80.0) == pytest.approx(1.0, abs=1e-12)
            assert region.contains(np.array([0.999 * twist[0], 0.999 * twist[1], omega]))
            assert not region.contains(np.array([1.001 * twist[0], 1.001 * twist[1], omega]))


def test_the_square_at_half_its_top_rotation_rate_by_hand():
    """Forward at ω > 0: module (x, y) needs |(s − ω·y, ω·x)| ≤ c, so s ≤ ω·y + √(c² − ω²x²);
    the right-hand modules (y = −h) limit it: s = −ω·h + √(c² − ω²h²)."""
    h, c = 0.29, 80.0 * 0.0508
    region = swerve_feasible_region(SQUARE, 80.0)
    w = 0.5 * region.max_rotation_rate
    expected = -w * h + math.sqrt(c * c - (w * h) ** 2)
    assert region.top_speed(0.0, w) == pytest.approx(expected, rel=1e-14)


@settings(max_examples=200, deadline=None)
@given(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))
def test_max_speed_along_any_twist_direction_is_the_boundary(dx, dy, dw):
    if abs(dx) + abs(dy) + abs(dw) < 1e-6:
        return
    region = swerve_feasible_region(LONG, 60.0)
    s = region.max_speed([dx, dy, dw])
    assert peak_ratio(LONG, s * np.array([dx, dy, dw]), 60.0) == pytest.approx(1.0, abs=1e-12)


def test_translation_boundary_is_convex_and_shrinks_with_rotation():
    region = swerve_feasible_region(SQUARE, 80.0)
    r0 = np.hypot(*region.translation_boundary(0.0, 72).T)
    r1 = np.hypot(*region.translation_boundary(0.5 * region.max_rotation_rate, 72).T)
    assert np.allclose(r0, r0[0], rtol=1e-15) and np.all(r1 < r0)


def test_omega_beyond_the_top_rotation_rate_is_refused():
    region = swerve_feasible_region(SQUARE, 80.0)
    with pytest.raises(GeometryError, match=r"omega = .*: beyond the top rotation rate"):
        region.top_speed(0.0, 1.01 * region.max_rotation_rate)
    with pytest.raises(SimulationError, match=r"wheel_speed_limit"):
        swerve_feasible_region(SQUARE, 0.0)


def test_limit_twist_scales_to_the_boundary_keeping_the_direction():
    twist = np.array([4.0, 2.0, 6.0])
    out, s = limit_twist(SQUARE, twist, 60.0)
    assert 0 < s < 1 and np.allclose(out, s * twist, rtol=1e-15)
    assert float(peak_ratio(SQUARE, out, 60.0)) == pytest.approx(1.0, abs=1e-12)


# ------------------------------------------------------------------ allwpilib #7332
def _drift(twist_held, command, dt):
    """The sideways distance [m] of the pose reached after dt from the command's direction."""
    p = se2_exp(twist_held, dt)
    d = np.asarray(command[:2]) / np.linalg.norm(command[:2])
    return abs(p[0] * d[1] - p[1] * d[0])


def test_issue_7332_limiting_after_discretize_does_not_drift():
    pytest.importorskip("wpimath")
    from wpimath.geometry import Translation2d
    from wpimath.kinematics import ChassisSpeeds, SwerveDrive4Kinematics

    kin = SwerveDrive4Kinematics(*(Translation2d(*p) for p in SQUARE.positions))
    rng = np.random.default_rng(7332)
    drift_wpi = drift_ours = 0.0
    for _ in range(1000):
        dt = 0.02
        twist = rng.uniform([-5, -5, -10], [5, 5, 10])
        top = rng.uniform(1.0, 4.0)  # m/s at the contact
        disc = ChassisSpeeds.discretize(ChassisSpeeds(*twist), dt)
        states = SwerveDrive4Kinematics.desaturateWheelSpeeds(kin.toSwerveModuleStates(disc), top)
        held = kin.toChassisSpeeds(states)
        drift_wpi = max(drift_wpi, _drift([held.vx, held.vy, held.omega], twist, dt))
        ours, s = limit_discrete_twist(SQUARE, twist, dt, top / 0.0508)
        assert float(peak_ratio(SQUARE, ours, top / 0.0508)) <= 1.0 + 1e-12
        assert np.allclose(se2_exp(ours, dt), s * twist * dt, atol=1e-15, rtol=1e-12)
        drift_ours = max(drift_ours, _drift(ours, twist, dt))
    assert drift_ours <= 1e-12
    assert drift_wpi > 1e-4  # measured: docs/swerve.md (about 1.8 mm per 20 ms step)


def test_limit_discrete_twist_is_the_largest_feasible_scale():
    twist, dt, lim = np.array([3.0, -1.0, 8.0]), 0.05, 60.0
    out, s = limit_discrete_twist(SQUARE, twist, dt, lim)
    assert out == pytest.approx(discretize(s * twist, dt), abs=1e-15)
    assert float(peak_ratio(SQUARE, out, lim)) <= 1.0
    assert float(peak_ratio(SQUARE, discretize((s + 1e-12) * twist, dt), lim)) > 1.0 - 1e-12
    # within the limits it is discretize itself
    small, one = limit_discrete_twist(SQUARE, 0.01 * twist, dt, lim)
    assert one == 1.0 and np.array_equal(small, discretize(0.01 * twist, dt))
