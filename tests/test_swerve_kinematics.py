"""Swerve kinematics by physical scenario: module states, centre of rotation, least-squares
forward kinematics and its residual (slip), second-order rates (against finite differences),
SE(2) discretisation, the ideal swerve plant and the paper's exponential law on it."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from omnikin import ExponentialController, StaticTarget
from omnikin.errors import GeometryError
from omnikin.formats.robot_file import load_robot
from omnikin.geometry import se2_exp
from omnikin.kinematics.discretize import discretize, se2_log
from omnikin.kinematics.swerve import ModuleStates, SwerveModule, SwerveRobot
from omnikin.kinematics.swerve_command import SwerveCommandModel
from omnikin.simulation.swerve_plant import SwervePlant, simulate_swerve

H, R = 0.29, 0.0508
SQUARE = SwerveRobot.square(H, R, steering_rate_limit=12.0)
EXAMPLES = {
    name: load_robot(f"examples/robots/{name}.yaml", swerve=True)
    for name in ("swerve_square", "swerve_three", "swerve_six_long")
}


# ------------------------------------------------------------------ module states
@pytest.mark.parametrize(
    "twist, speed, angle_deg",
    [
        ((1.0, 0.0, 0.0), [1 / R] * 4, [0, 0, 0, 0]),
        ((-1.0, 0.0, 0.0), [1 / R] * 4, [180, 180, 180, 180]),
        ((0.0, -2.0, 0.0), [2 / R] * 4, [-90, -90, -90, -90]),
        ((0.0, 0.0, 1.0), [math.hypot(H, H) / R] * 4, [135, 45, -135, -45]),
        ((0.0, 0.0, 0.0), [0] * 4, [0, 0, 0, 0]),
    ],
    ids=["forward", "backward", "strafe-right", "spin", "rest"],
)
def test_module_states_by_scenario(twist, speed, angle_deg):
    s = SQUARE.module_states(twist)
    assert np.allclose(s.speeds, speed, rtol=1e-15, atol=0)
    assert np.allclose(s.angles_deg, angle_deg, atol=1e-12)
    assert np.all((s.angles > -math.pi) & (s.angles <= math.pi))


def test_world_velocity_is_rotated_into_the_body():
    """Driving world +x while facing +90°: the modules point to the body's right (−90°)."""
    s = SQUARE.module_states([1.0, 0.0, 0.0], theta=math.pi / 2)
    assert np.allclose(s.angles_deg, -90.0, atol=1e-12)
    assert np.allclose(SQUARE.world_velocity(s, math.pi / 2), [1, 0, 0], atol=1e-15)


def test_centre_of_rotation_is_the_robot_shifted():
    c = (0.4, -0.1)
    twist = [0.3, -0.2, 1.5]
    a = SQUARE.module_states(twist, center=c)
    b = SQUARE.shifted(c).module_states(twist)
    assert np.array_equal(a.speeds, b.speeds) and np.array_equal(a.angles, b.angles)


# ------------------------------------------------------------------ forward kinematics
@settings(max_examples=300, deadline=None)
@given(st.sampled_from(list(EXAMPLES)), st.floats(-4, 4), st.floats(-4, 4), st.floats(-8, 8))
def test_forward_kinematics_inverts_module_states(name, vx, vy, w):
    robot = EXAMPLES[name]
    # below 1e-6 m/s at the contact a module is at rest and keeps its angle (WPILib's rule)
    assume(np.hypot(*robot.module_velocities([vx, vy, w]).T).min() > 1e-5)
    s = robot.module_states([vx, vy, w])
    assert np.allclose(robot.body_twist(s), [vx, vy, w], atol=1e-12)
    assert np.abs(robot.residual(s)).max() <= 1e-12
    # a flipped module (speed negated, angle + π) is the same contact velocity
    flipped = ModuleStates(-s.speeds, s.angles + math.pi)
    assert np.allclose(robot.body_twist(flipped), [vx, vy, w], atol=1e-12)


def test_a_module_pointing_the_wrong_way_shows_in_the_residual():
    s = SQUARE.module_states([1.0, 0.0, 0.0])
    bad = ModuleStates(s.speeds, s.angles + np.array([0, 0, math.radians(30), 0]))
    res = SQUARE.residual(bad)
    worst = int(np.argmax(np.hypot(*res.T)))
    assert worst == 2 and np.hypot(*res[2]) > 0.3 * 2 * R * s.speeds[2] * math.sin(math.radians(15))


def test_two_modules_still_see_slip():
    robot = SwerveRobot([SwerveModule(0.3, 0.0, 0.05), SwerveModule(-0.3, 0.0, 0.05)])
    s = robot.module_states([0.5, 0.2, 1.0])
    assert np.abs(robot.residual(s)).max() < 1e-14
    slip = ModuleStates(s.speeds * [1.0, 1.2], s.angles)
    assert np.abs(robot.residual(slip)).max() > 1e-3


# ------------------------------------------------------------------ second order
@pytest.mark.parametrize("name", list(EXAMPLES))
def test_module_rates_equal_finite_differences(name):
    robot = EXAMPLES[name]
    rng = np.random.default_rng(8185)
    for _ in range(50):
        xi, dxi = rng.uniform(-2, 2, 3), rng.uniform(-3, 3, 3)
        h = 1e-6
        plus = robot.module_states(xi + h * dxi)
        minus = robot.module_states(xi - h * dxi)
        rates = robot.module_rates(xi, dxi)
        fd_speed = (plus.speeds - minus.speeds) / (2 * h)
        fd_angle = np.angle(np.exp(1j * (plus.angles - minus.angles))) / (2 * h)
        assert np.allclose(rates.drive_accelerations, fd_speed, rtol=1e-6, atol=1e-5)
        assert np.allclose(rates.steering_rates, fd_angle, rtol=1e-6, atol=1e-5)


def test_contact_acceleration_is_the_world_acceleration_in_body_axes():
    """Differentiate the world velocity R(θ)·w of each contact numerically along the motion."""
    xi, dxi = np.array([1.0, -0.5, 2.0]), np.array([0.3, 0.8, -1.0])
    theta, h = 0.7, 1e-6

    def world(t):
        th = theta + xi[2] * t + 0.5 * dxi[2] * t * t
        w = SQUARE.module_velocities(xi + t * dxi)
        c, s = math.cos(th), math.sin(th)
        return np.stack([c * w[:, 0] - s * w[:, 1], s * w[:, 0] + c * w[:, 1]], axis=1)

    acc_world = (world(h) - world(-h)) / (2 * h)
    c, s = math.cos(theta), math.sin(theta)
    acc_body = np.stack(
        [c * acc_world[:, 0] + s * acc_world[:, 1], -s * acc_world[:, 0] + c * acc_world[:, 1]],
        axis=1,
    )
    assert np.allclose(SQUARE.module_rates(xi, dxi).accelerations, acc_body, atol=1e-7)


# ------------------------------------------------------------------ discretisation
@settings(max_examples=300, deadline=None)
@given(st.floats(-5, 5), st.floats(-5, 5), st.floats(-6.2, 6.2), st.floats(0.001, 1.0))
def test_discretized_twist_reaches_the_straight_line_pose(vx, vy, phi, dt):
    twist = np.array([vx, vy, phi / dt])
    assert np.allclose(se2_exp(discretize(twist, dt), dt), twist * dt, atol=1e-12)
    assert np.allclose(se2_log(se2_exp(twist, dt)), twist * dt, atol=1e-12)


def test_discretize_refuses_a_full_turn_per_step():
    with pytest.raises(GeometryError, match=r"\|φ\| must be < 2π"):
        discretize([1.0, 0.0, 7.0], 1.0)
    with pytest.raises(GeometryError, match=r"dt = 0.0: must be > 0"):
        discretize([1.0, 0.0, 1.0], 0.0)


# ------------------------------------------------------------------ the plant and the loop
def test_an_unlimited_plant_is_the_kinematic_model():
    robot = SwerveRobot.square(H, R)  # no steering limit: steered in one step
    model = SwerveCommandModel(robot)
    plant = SwervePlant(robot, (0.0, 0.0, 0.0), dt=0.1)
    plant.apply(model.body_wheel_speeds([1.0, 0.5, 2.0]))
    assert np.allclose(plant.pose(), se2_exp([1.0, 0.5, 2.0], 0.1), atol=1e-15)


def test_a_module_at_90_degrees_to_its_command_pushes_nothing():
    robot = SwerveRobot.square(H, R, steering_rate_limit=1e-3)  # hardly steers
    plant = SwervePlant(robot, (0.0, 0.0, 0.0), dt=0.01, module_angles=[math.pi / 2] * 4)
    plant.apply(SwerveCommandModel(robot).body_wheel_speeds([1.0, 0.0, 0.0]))
    assert np.abs(plant.body_twist()).max() < 1e-4


def test_steering_rate_limit_bounds_every_turn():
    run = simulate_swerve(
        SQUARE,
        ExponentialController(gain=0.8),
        StaticTarget((0, 0, 0)),
        (-1.0, 1.0, 0.5),
        3.0,
        0.02,
    )
    d = np.angle(np.exp(1j * np.diff(run.module_angles, axis=0)))
    assert np.abs(d).max() <= 12.0 * 0.02 + 1e-12


@pytest.mark.parametrize("name", list(EXAMPLES))
def test_the_exponential_law_converges_on_a_swerve_robot(name):
    """Once the modules are aligned the error decays as in the paper's sampled loop:
    e_{k+1} = (1 − λ·dt)·e_k per axis (Eq.32 held over each step), to 1e-3 relative."""
    robot, lam, dt = EXAMPLES[name], 0.8, 0.02
    run = simulate_swerve(
        robot, ExponentialController(gain=lam), StaticTarget((0, 0, 0)), (1.0, -0.5, 0.6), 8.0, dt
    )
    e = np.linalg.norm(run.error, axis=1)
    assert e[-1] < 2e-3 * e[0]
    aligned = slice(int(1.0 / dt), None)
    ratio = e[aligned][1:] / e[aligned][:-1]
    assert np.allclose(ratio, 1 - lam * dt, rtol=1e-3)


def test_wheel_speed_limit_applies_to_each_module():
    lim = 40.0
    run = simulate_swerve(
        SQUARE,
        ExponentialController(gain=2.0),
        StaticTarget((0, 0, 0)),
        (3.0, -2.0, 1.0),
        2.0,
        0.02,
        wheel_speed_limit=lim,
    )
    pairs = run.command.reshape(len(run.t), -1, 2)
    assert np.hypot(pairs[..., 0], pairs[..., 1]).max() <= lim * (1 + 1e-12)
    assert np.hypot(pairs[..., 0], pairs[..., 1]).max() >= lim * (1 - 1e-9)


# ------------------------------------------------------------------ bad values from Python
def test_bad_modules_and_robots_are_refused():
    with pytest.raises(GeometryError, match=r"radius = 0.0: must be > 0"):
        SwerveModule(0.0, 0.0, 0.0)
    with pytest.raises(GeometryError, match=r"steering_rate_limit = -1: must be > 0"):
        SwerveModule(0.0, 0.0, 0.05, -1)
    with pytest.raises(GeometryError, match=r"modules M1 and M2 are both at \(0.3, 0\) m"):
        SwerveRobot([SwerveModule(0.3, 0.0, 0.05), SwerveModule(0.3, 0.0, 0.05)])
    with pytest.raises(GeometryError, match=r"at least 2 modules"):
        SwerveRobot([SwerveModule(0.3, 0.0, 0.05)])
    with pytest.raises(GeometryError, match=r"twist has shape \(2,\)"):
        SQUARE.module_states([1.0, 0.0])
    with pytest.raises(GeometryError, match=r"the robot has 4 modules"):
        SQUARE.body_twist(ModuleStates([1.0] * 3, [0.0] * 3))


# ------------------------------------------------------------------ the one-command fast path
@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from(list(EXAMPLES)),
    st.floats(-4, 4),
    st.floats(-4, 4),
    st.floats(-8, 8),
    st.sampled_from([list, tuple]),
)
def test_fast_path_equals_the_general_path(name, vx, vy, w, kind):
    robot = EXAMPLES[name]
    fast = robot.module_states(kind([vx, vy, w]))
    general = robot.module_states(np.array([vx, vy, w]))
    assert np.allclose(fast.speeds, general.speeds, rtol=1e-15, atol=1e-300)
    assert np.abs(np.angle(np.exp(1j * (fast.angles - general.angles)))).max() <= 1e-15
    assert np.all(fast.angles > -math.pi) and not fast.speeds.flags.writeable


@pytest.mark.parametrize(
    "bad",
    [
        [1.0, 0.0, float("nan")],
        [1.0, float("inf"), 0.0],
        [True, 0.0, 0.0],
        [1.0, 0.0],
        ["1", 0.0, 0.0],
    ],
    ids=["nan", "inf", "bool", "short", "text"],
)
def test_fast_path_leaves_bad_input_to_the_general_path(bad):
    with pytest.raises(GeometryError, match=r"twist"):
        SQUARE.module_states(bad)


def test_fast_path_backwards_is_plus_180():
    assert SQUARE.module_states([-1.0, -0.0, 0.0]).angles.tolist() == [math.pi] * 4


# ------------------------------------------------------------------ writing robot files
@pytest.mark.parametrize("name", list(EXAMPLES))
def test_a_swerve_robot_file_round_trips(tmp_path, name):
    from omnikin.formats.robot_yaml import write_robot_yaml

    robot = EXAMPLES[name]
    path = write_robot_yaml(robot, tmp_path / "r.yaml", comments=["written back"])
    assert load_robot(path, swerve=True) == robot
    assert "  - {type: swerve, x: " in path.read_text()
    bare = SwerveRobot([SwerveModule(0.2, 0.0, 0.04), SwerveModule(-0.2, 0.0, 0.04)])
    assert load_robot(write_robot_yaml(bare, tmp_path / "b.yaml"), swerve=True) == bare


# ------------------------------------------------------------------ error paths elsewhere
def test_error_paths_of_the_swerve_layers():
    from omnikin import presets
    from omnikin.errors import SimulationError
    from omnikin.interop.ros2 import NotExpressibleError
    from omnikin.interop.wpilib_swerve import to_wpilib_swerve
    from omnikin.kinematics.swerve_limits import swerve_feasible_region
    from omnikin.kinematics.swerve_odometry import swerve_odometry_step

    mecanum = presets.four_mecanum()
    with pytest.raises(GeometryError, match=r"must be an omnikin SwerveRobot"):
        SwerveCommandModel(mecanum)
    with pytest.raises(GeometryError, match=r"must be an omnikin SwerveRobot"):
        swerve_odometry_step(mecanum, [0, 0, 0], [0] * 4, [0] * 4)
    with pytest.raises(GeometryError, match=r"must be an omnikin SwerveRobot"):
        to_wpilib_swerve(mecanum)
    with pytest.raises(GeometryError, match=r"direction must be a non-zero twist"):
        swerve_feasible_region(SQUARE, 60.0).max_speed([0.0, 0.0, 0.0])
    with pytest.raises(GeometryError, match=r"accelerations has shape \(3, 2\)"):
        SQUARE.chassis_acceleration(np.zeros((3, 2)))
    with pytest.raises(GeometryError, match=r"previous_angles has shape \(3,\)"):
        SQUARE.module_states([1.0, 0.0, 0.0], previous_angles=[0.0] * 3, center=(0, 0))
    five = SwerveRobot(
        [
            SwerveModule(0.3 * math.cos(a), 0.3 * math.sin(a), 0.05)
            for a in np.linspace(0, 2 * math.pi, 5, endpoint=False)
        ]
    )
    with pytest.raises(
        NotExpressibleError,
        match=r"SwerveDrive\{2,3,4,6\}Kinematics only; .* 5 "
        r"modules",
    ):
        to_wpilib_swerve(five).to_python()
    with pytest.raises(SimulationError, match=r"the swerve command has shape \(4,\)"):
        SwervePlant(SQUARE, (0, 0, 0), dt=0.01).apply(np.zeros(4))
    with pytest.raises(SimulationError, match=r"optimise = 'best': must be one of robot, module"):
        SwervePlant(SQUARE, (0, 0, 0), dt=0.01, optimise="best")
    with pytest.raises(SimulationError, match=r"must be an omnikin SwerveRobot"):
        simulate_swerve(mecanum, ExponentialController(gain=1.0), (0, 0, 0), (1, 0, 0), 1.0, 0.01)
