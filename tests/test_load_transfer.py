"""Load transfer: a centre of mass at height h moves weight off the leading wheels under
acceleration, N(a) = N_static − m·h·K·a, and the traction limit μN_i per wheel follows
(Drivetrain.com_height, dynamics.acceleration_limit)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import presets
from omnikin.errors import ConfigError
from omnikin.formats.drivetrain_file import drivetrain_from_mapping
from omnikin.motors import DCMotor, Drivetrain
from omnikin.motors.drivetrain import GRAVITY
from omnikin.motors.dynamics import acceleration_limit

L1, L2, R = 0.3, 0.25, 0.0762
COS45 = math.cos(math.pi / 4)


def _mecanum(h, limit=None, mu=1.0):
    return Drivetrain(
        presets.four_mecanum(l1=L1, l2=L2, radius=R),
        DCMotor.from_name("kraken-x60"),
        mass=50.0,
        gearing=6.75,
        current_limit=limit,
        mu=mu,
        wheel_inertia=0.0,
        com_height=h,
    )


def test_the_normal_forces_balance_weight_and_the_inertial_moment():
    dt = _mecanum(0.35)
    a = np.array([3.0, -1.5])
    n = dt.normal_forces_at(a)
    pos = dt.robot.positions
    m, h = dt.mass, dt.com_height
    assert n.sum() == pytest.approx(m * GRAVITY, rel=1e-12)
    assert n @ pos[:, 0] == pytest.approx(-m * h * a[0], abs=1e-9)
    assert n @ pos[:, 1] == pytest.approx(-m * h * a[1], abs=1e-9)
    # the two-axle closed form: N_front = mg/4 − m h a_x / (4 l1) per wheel (a_y = 0 here)
    nx = dt.normal_forces_at([3.0, 0.0])
    front = pos[:, 0] > 0
    assert np.allclose(nx[front], m * GRAVITY / 4 - m * h * 3.0 / (4 * L1), rtol=1e-12)
    assert np.allclose(nx[~front], m * GRAVITY / 4 + m * h * 3.0 / (4 * L1), rtol=1e-12)


def test_no_height_no_transfer():
    dt = _mecanum(0.0)
    assert np.array_equal(dt.normal_forces_at([5.0, 2.0]), dt.normal_forces)


def test_all_wheel_traction_alone_is_unchanged_by_the_transfer():
    """With every wheel traction-limited the front/rear split is free, and the total normal
    force is m·g whatever h: forward a = μ g cos 45° for a mecanum robot."""
    for h in (0.0, 0.3):
        lim = acceleration_limit(_mecanum(h, mu=0.5), [0.0], 0.0, sag=False)
        assert lim.acceleration[0] == pytest.approx(0.5 * GRAVITY * COS45, rel=1e-9)


def test_front_traction_and_rear_motor_limits_bind_together_in_closed_form():
    """A current limit below the static traction: the rear wheels (loaded) are motor-limited
    at T_m, the front wheels (unloaded) traction-limited at μ r cos45·(mg/4 − m h a/(4 l1)):
    m r a / 2 = μ r c (mg/4 − m h a/(4 l1)) + T_m, solved for a."""
    h, mu = 0.4, 0.6
    dt = _mecanum(h, limit=25.0, mu=mu)
    t_m = float(dt.torque_bounds(np.zeros(4), dt.battery.voltage).high[0])
    t_trac = mu * R * COS45 * dt.mass * GRAVITY / 4
    assert t_m < t_trac  # the motors bind before static traction does
    m = dt.mass
    a = (mu * R * COS45 * m * GRAVITY / 4 + t_m) / (m * R / 2 + mu * R * COS45 * m * h / (4 * L1))
    lim = acceleration_limit(dt, [0.0], 0.0, sag=False)
    assert lim.acceleration[0] == pytest.approx(a, rel=1e-9)
    assert lim.traction_bound[0] and lim.motor_bound[0]
    # without the height the motors alone bind: a = 4 T_m / (m r)
    flat = acceleration_limit(_mecanum(0.0, limit=25.0, mu=mu), [0.0], 0.0, sag=False)
    assert flat.acceleration[0] == pytest.approx(4 * t_m / (m * R), rel=1e-9)
    assert a < flat.acceleration[0]


@settings(max_examples=25, deadline=None)
@given(st.floats(0.0, 2 * math.pi), st.floats(0.0, 0.6), st.floats(0.2, 1.5))
def test_no_contact_force_exceeds_mu_times_the_transferred_normal_force(ang, h, mu):
    dt = _mecanum(h, limit=40.0, mu=mu)
    lim = acceleration_limit(dt, [ang], 0.0, sag=False)
    a = lim.acceleration[0] * np.array([math.cos(ang), math.sin(ang)])
    n = dt.normal_forces_at(a)
    w = lim.wheel_torques[0]  # no wheel inertia, no rolling resistance
    force = np.abs(w) / (R * COS45)
    assert np.all(force <= mu * n * (1 + 1e-9) + 1e-9)
    assert np.all(n >= -1e-9)


def test_the_robot_file_key_and_its_bad_values():
    robot = presets.four_mecanum(l1=L1, l2=L2, radius=R)
    dt = drivetrain_from_mapping(robot, {"motor": "neo", "mass": 30, "com_height": 0.2}, "r.yaml")
    assert dt.com_height == 0.2
    with pytest.raises(ConfigError, match=r"r\.yaml: drivetrain\.com_height = -0\.1"):
        drivetrain_from_mapping(robot, {"motor": "neo", "mass": 30, "com_height": -0.1}, "r.yaml")


def test_time_optimal_paths_keep_every_wheel_within_the_transferred_traction():
    pytest.importorskip("toppra")
    from omnikin.motors.path_time_optimal import path_move

    poses = [[0, 0, 0], [2.0, 1.0, 0.5], [4.0, 0.0, 1.0], [5.0, -1.5, 0.0]]
    high = path_move(_mecanum(0.5, limit=60.0, mu=1.1), poses)
    flat = path_move(_mecanum(0.0, limit=60.0, mu=1.1), poses)
    assert high.traction.shape == high.contact_forces.shape
    assert np.all(high.contact_forces <= high.traction * (1 + 1e-9))
    assert np.max(np.abs(high.traction - high.traction[0])) > 50.0  # the share moves, in N
    assert np.allclose(flat.traction, flat.traction[0])
    assert high.duration > flat.duration  # traction binds on the unloaded wheels
