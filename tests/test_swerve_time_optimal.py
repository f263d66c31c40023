"""Time-optimal swerve trajectories: against closed forms and an independent optimum (the
integral of ds / top speed), and no module above its limits on a 1 ms grid."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("toppra")

from omnikin.kinematics.swerve import SwerveModule, SwerveRobot
from omnikin.planning.path import pose_path
from omnikin.planning.swerve_time_optimal import (
    module_profile,
    module_rates,
    swerve_time_optimal_trajectory,
)

R, H, L = 0.05, 0.3, 60.0
SQUARE = SwerveRobot.square(H, R, steering_rate_limit=12.0)
CURVE = [[0, 0, 0], [1.0, 0.6, 0.8], [2.0, 0.0, 1.6], [3.0, -0.5, 0.4]]


def _one_ms(traj):
    return np.arange(0.0, traj.duration, 1e-3)


def test_straight_line_speed_only_is_distance_over_top_speed():
    traj = swerve_time_optimal_trajectory(SQUARE, [[0, 0, 0], [3, 0, 0]], wheel_speed_limit=L)
    assert traj.duration == pytest.approx(3.0 / (R * L), rel=1e-3)


@pytest.mark.parametrize(
    "poses, top, acc",
    [
        ([[0, 0, 0], [3, 0, 0]], R * L, R * 120),  # forward
        ([[0, 0, 0], [0, -2, 0]], R * L, R * 120),  # strafe
        ([[0, 0, 0], [0, 0, 3.0]], R * L / math.hypot(H, H), R * 120 / math.hypot(H, H)),  # spin
    ],
    ids=["forward", "strafe", "spin"],
)
def test_bang_coast_bang_closed_forms(poses, top, acc):
    traj = swerve_time_optimal_trajectory(
        SQUARE, poses, wheel_speed_limit=L, wheel_acceleration_limit=120
    )
    dist = float(np.linalg.norm(np.subtract(poses[1], poses[0])))
    expected = dist / top + top / acc if dist >= top * top / acc else 2 * math.sqrt(dist / acc)
    assert traj.duration == pytest.approx(expected, rel=1e-3)


def test_a_curved_path_is_within_one_percent_of_the_independent_optimum():
    """Speed limit only: the optimum is ∫ ds / √B(s), B the exact squared top path speed (module
    speed and steering rate), integrated on 200 001 points — no toppra, no grid bound."""
    traj = swerve_time_optimal_trajectory(SQUARE, CURVE, wheel_speed_limit=L)
    path = pose_path(CURVE, length_scale=SQUARE.characteristic_length)
    s = np.linspace(0.0, path.length, 200_001)
    a, _, kappa = module_profile(SQUARE, path, s)
    top = np.minimum(
        np.min(L / a, axis=1), np.min(12.0 / np.maximum(np.abs(kappa), 1e-300), axis=1)
    )
    optimum = float(np.sum(np.diff(s) * 0.5 * (1 / top[1:] + 1 / top[:-1])))
    assert optimum <= traj.duration <= 1.01 * optimum


@pytest.mark.parametrize("acc", [None, 150.0], ids=["speed", "speed-and-acceleration"])
def test_no_module_above_its_limits_on_a_1_ms_grid(acc):
    traj = swerve_time_optimal_trajectory(
        SQUARE, CURVE, wheel_speed_limit=L, wheel_acceleration_limit=acc
    )
    spin, steer = module_rates(traj, _one_ms(traj))
    assert spin.max() <= L * (1 + 1e-3)
    assert np.abs(steer).max() <= 12.0 * (1 + 1e-3)
    assert spin.max() >= 0.95 * L  # and it does use the modules


def test_steering_rate_limits_a_tight_turn():
    robot = SwerveRobot(
        [SwerveModule(x, y, R, 3.0) for x, y in ((H, H), (H, -H), (-H, H), (-H, -H))]
    )
    poses = [[0, 0], [0.5, 0.3], [0.6, 0.8], [0.2, 1.1]]  # heading: tangent
    free = swerve_time_optimal_trajectory(robot, poses, wheel_speed_limit=L, steering=False)
    bound = swerve_time_optimal_trajectory(robot, poses, wheel_speed_limit=L)
    _, steer_free = module_rates(free, _one_ms(free))
    _, steer = module_rates(bound, _one_ms(bound))
    assert np.abs(steer_free).max() > 3.0 * 1.05
    assert np.abs(steer).max() <= 3.0 * (1 + 1e-3)
    assert bound.duration > free.duration
