"""Time-optimal trajectories under wheel limits (omnikin.time_optimal_trajectory).

Every result is checked independently of the solver: wheel speeds through the robot's world-frame
G(θ) from the trajectory's own pose and velocity, accelerations by finite differences on a 1 ms
grid, and the total time against the optimum of the same curve computed here (a quadrature of
1/ṡ_max for speed limits, a fine forward-backward pass for acceleration limits, closed forms for
straight lines and turns in place).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import reals, robots

import omnikin
from omnikin import ExponentialController, SimulationError, presets, time_optimal_trajectory

pytest.importorskip("toppra")

R, L, ACC = 0.05, 60.0, 300.0
MECANUM = presets.four_mecanum(l1=0.25, l2=0.1, radius=R)
THREE = presets.three_omni(l=0.5, radius=R)
_ang = np.linspace(0.0, 2.0 * math.pi, 13)
CIRCLE = np.column_stack([2.0 * np.cos(_ang), 2.0 * np.sin(_ang), _ang])
WIGGLE = np.array(
    [
        [0.0, 0.0, 0.0],
        [1.0, 0.6, 0.8],
        [2.0, -0.4, 1.6],
        [3.2, 0.5, 0.4],
        [4.0, 0.0, -1.0],
        [5.0, 0.8, -0.2],
    ]
)


# ------------------------------------------------------------------ independent references
def _unit_wheel_speeds(robot, path, s, h=1e-6):
    """a(s): wheel speeds per unit path speed, G(θ)·dq/ds with dq/ds by central differences."""
    lo, hi = np.clip(s - h, 0, path.length), np.clip(s + h, 0, path.length)
    q0, q1 = path.evaluate(lo)[0], path.evaluate(hi)[0]
    dq = (q1 - q0) / (hi - lo)[:, None]
    theta = path.evaluate(s)[0][:, 2]
    return np.stack([robot.wheel_speeds(d, th) for d, th in zip(dq, theta)])


def _speed_optimum(robot, path, limits, n=100_001):
    """∫ ds / ṡ_max(s), ṡ_max = min_i L_i/|a_i(s)|: the least time under speed limits only."""
    s = np.linspace(0.0, path.length, n)
    a = _unit_wheel_speeds(robot, path, s)
    f = np.max(np.abs(a) / limits, axis=1)  # = 1 / ṡ_max
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(s)))


def _forward_backward_optimum(robot, path, limits, acc, n=6001):
    """The classic numerical-integration optimum (forward and backward passes in (s, ṡ²)) with
    wheel speed and acceleration limits, on a fine grid; u̇ = a·s̈ + b·ṡ², b = da/ds."""
    s = np.linspace(0.0, path.length, n)
    h = 1e-5
    a = _unit_wheel_speeds(robot, path, s)
    b = (
        _unit_wheel_speeds(robot, path, np.clip(s + h, 0, path.length))
        - _unit_wheel_speeds(robot, path, np.clip(s - h, 0, path.length))
    ) / (2 * h)
    b[0] = b[1]
    b[-1] = b[-2]
    with np.errstate(divide="ignore"):
        xmax = np.min(np.where(np.abs(a) > 0, (limits / np.abs(a)) ** 2, np.inf), axis=1)

    def interval(k, x):
        lo = np.where(a[k] > 0, (-acc - b[k] * x) / a[k], (acc - b[k] * x) / a[k])
        hi = np.where(a[k] > 0, (acc - b[k] * x) / a[k], (-acc - b[k] * x) / a[k])
        return lo.max(), hi.min()

    for k in range(n):  # the acceleration limit's own bound on ṡ²
        lo, hi = interval(k, xmax[k])
        if lo > hi:
            x0, x1 = 0.0, xmax[k]
            for _ in range(50):
                m = 0.5 * (x0 + x1)
                lo, hi = interval(k, m)
                x0, x1 = (m, x1) if lo <= hi else (x0, m)
            xmax[k] = x0
    ds = np.diff(s)
    back = np.empty(n)
    back[-1] = 0.0
    for k in range(n - 2, -1, -1):
        back[k] = min(xmax[k], back[k + 1] - 2 * ds[k] * interval(k + 1, back[k + 1])[0])
    x = np.empty(n)
    x[0] = 0.0
    for k in range(n - 1):
        x[k + 1] = min(back[k + 1], x[k] + 2 * ds[k] * interval(k, x[k])[1])
    v = np.sqrt(np.maximum(x, 0.0))
    return float(np.sum(2 * ds / (v[1:] + v[:-1])))


def _check_limits(robot, traj, limits, acc=None, dt=1e-3):
    """Wheel speeds through G(θ) of the trajectory's pose and velocity on a 1 ms grid; returns
    (max |u_i|/L_i, max |u̇_i|/α_i) with u̇ by central differences."""
    t = np.arange(0.0, traj.duration + dt, dt)
    pose, vel = traj.evaluate(t)
    u = robot.wheel_speeds(vel, pose[:, 2])
    speed = float(np.max(np.abs(u) / limits))
    if acc is None:
        return speed, None
    du = (u[2:] - u[:-2]) / (2 * dt)
    return speed, float(np.max(np.abs(du) / acc))


# ------------------------------------------------------------------ closed forms
def test_straight_line_speed_limit_only():
    traj = time_optimal_trajectory(MECANUM, [[0, 0, 0], [3, 0, 0]], wheel_speed_limit=L)
    assert traj.duration == pytest.approx(3.0 / (R * L), rel=5e-3)
    assert traj.duration >= 3.0 / (R * L)
    assert _check_limits(MECANUM, traj, L)[0] <= 1.0 + 1e-9


@pytest.mark.parametrize("distance", [3.0, 0.2], ids=["trapezoid", "triangle"])
def test_straight_line_with_acceleration_limit(distance):
    v, a = R * L, R * ACC  # forward: every wheel at r·u
    exact = distance / v + v / a if distance >= v * v / a else 2.0 * math.sqrt(distance / a)
    traj = time_optimal_trajectory(
        MECANUM, [[0, 0, 0], [distance, 0, 0]], wheel_speed_limit=L, wheel_acceleration_limit=ACC
    )
    assert traj.duration == pytest.approx(exact, rel=1e-3)
    speed, accel = _check_limits(MECANUM, traj, L, ACC)
    assert speed <= 1.001 and accel <= 1.02


def test_turn_in_place_sideways_and_diagonal_use_the_exact_top_speeds():
    spin = time_optimal_trajectory(THREE, [[0, 0, 0], [0, 0, math.pi]], wheel_speed_limit=L)
    assert spin.duration == pytest.approx(math.pi / THREE.max_speed([0, 0, 1], L), rel=5e-3)
    side = time_optimal_trajectory(MECANUM, [[0, 0, 0], [0, 2, 0]], wheel_speed_limit=L)
    assert side.duration == pytest.approx(2.0 / (R * L), rel=5e-3)
    diag = time_optimal_trajectory(MECANUM, [[0, 0, 0], [1, 1, 0]], wheel_speed_limit=L)
    top = MECANUM.max_speed([1, 1, 0], L) * math.sqrt(2.0)
    assert diag.duration == pytest.approx(math.sqrt(2.0) / top, rel=5e-3)


# ------------------------------------------------------------------ near-optimality
@pytest.mark.parametrize(
    "robot, poses, heading",
    [
        (MECANUM, CIRCLE, None),
        (MECANUM, CIRCLE[:, :2], None),
        (THREE, WIGGLE, None),
        (THREE, WIGGLE, "tangent"),
        (presets.six_omni(), WIGGLE, None),
    ],
    ids=[
        "mecanum-circle",
        "mecanum-circle-tangent",
        "three-wiggle",
        "three-wiggle-tangent",
        "six-wiggle",
    ],
)
def test_speed_limited_time_is_within_one_percent_of_the_optimum(robot, poses, heading):
    traj = time_optimal_trajectory(robot, poses, wheel_speed_limit=L, heading=heading)
    best = _speed_optimum(robot, traj.path, np.full(robot.n_wheels, L))
    assert best * (1 - 1e-4) <= traj.duration <= 1.005 * best
    speed, _ = _check_limits(robot, traj, L)
    assert speed <= 1.001


@pytest.mark.parametrize(
    "robot, poses, heading",
    [
        (MECANUM, CIRCLE, None),
        (THREE, WIGGLE, "tangent"),
        (MECANUM, WIGGLE, None),
    ],
    ids=["mecanum-circle", "three-wiggle-tangent", "mecanum-wiggle"],
)
def test_acceleration_limited_time_is_within_one_percent_of_the_optimum(robot, poses, heading):
    traj = time_optimal_trajectory(
        robot, poses, wheel_speed_limit=L, wheel_acceleration_limit=ACC, heading=heading
    )
    n = robot.n_wheels
    best = _forward_backward_optimum(robot, traj.path, np.full(n, L), np.full(n, ACC))
    assert abs(traj.duration / best - 1.0) <= 0.01
    speed, accel = _check_limits(robot, traj, L, ACC)
    assert speed <= 1.001 and accel <= 1.02
    # time-optimal: some wheel is at (95 % of) a limit almost all the time
    u, du = traj.wheel_state(np.arange(0.0, traj.duration, 1e-3))
    busy = np.maximum(np.abs(u).max(axis=1) / L, np.abs(du).max(axis=1) / ACC)
    assert np.mean(busy >= 0.95) >= 0.9


@settings(max_examples=12, deadline=None)
@given(
    robots(max_wheels=6),
    st.lists(
        st.tuples(reals(-2, 2), reals(-2, 2), reals(-3, 3)), min_size=2, max_size=5, unique=True
    ),
    st.floats(20.0, 100.0),
    st.one_of(st.none(), st.floats(50.0, 500.0)),
)
def test_random_robots_and_paths_never_exceed_their_limits(robot, poses, limit, acc):
    poses = np.array(poses)
    step = np.linalg.norm(np.diff(poses, axis=0), axis=1)
    if np.any(step < 1e-3):
        return
    traj = time_optimal_trajectory(
        robot, poses, wheel_speed_limit=limit, wheel_acceleration_limit=acc
    )
    speed, accel = _check_limits(robot, traj, limit, acc)
    assert speed <= 1.001
    if acc is not None:
        assert accel <= 1.02


def test_per_wheel_limits_are_each_respected():
    lim = np.array([60.0, 30.0, 60.0, 45.0])
    acc = np.array([300.0, 300.0, 150.0, 300.0])
    traj = time_optimal_trajectory(
        MECANUM, WIGGLE, wheel_speed_limit=lim, wheel_acceleration_limit=acc
    )
    speed, accel = _check_limits(MECANUM, traj, lim, acc)
    assert speed <= 1.001 and accel <= 1.02
    assert (
        traj.duration
        > time_optimal_trajectory(
            MECANUM, WIGGLE, wheel_speed_limit=60, wheel_acceleration_limit=300
        ).duration
    )


# ------------------------------------------------------------------ the trajectory itself
def test_trajectory_passes_the_poses_starts_and_ends_at_rest():
    traj = time_optimal_trajectory(
        MECANUM, WIGGLE, wheel_speed_limit=L, wheel_acceleration_limit=ACC
    )
    assert traj.t[0] == 0.0 and traj.t[-1] == pytest.approx(traj.duration, abs=1e-12)
    assert np.all(np.diff(traj.t) <= 0.01 + 1e-12)
    assert traj.pose.shape == (traj.t.size, 3) and traj.wheel_speeds.shape == (traj.t.size, 4)
    assert np.allclose(traj.pose[0], WIGGLE[0], atol=1e-12)
    assert np.allclose(traj.pose[-1], WIGGLE[-1], atol=1e-9)
    assert np.allclose(traj.velocity[[0, -1]], 0.0, atol=1e-12)
    t = np.linspace(0, traj.duration, 20001)
    pose, _ = traj.evaluate(t)
    for p in WIGGLE:  # goes through every pose, in order
        assert np.min(np.linalg.norm(pose - p, axis=1)) < 2e-3
    # the velocity is the derivative of the pose
    h = 1e-6
    tm = np.linspace(0.1, traj.duration - 0.1, 50)
    fd = (traj.evaluate(tm + h)[0] - traj.evaluate(tm - h)[0]) / (2 * h)
    assert np.allclose(fd, traj.evaluate(tm)[1], rtol=1e-5, atol=1e-5)
    # wheel speeds sampled = G(θ) · velocity
    assert np.allclose(
        traj.wheel_speeds, MECANUM.wheel_speeds(traj.velocity, traj.pose[:, 2]), atol=1e-9
    )
    # before and after: at rest at the ends
    p, v = traj.evaluate([-1.0, traj.duration + 5.0])
    assert np.allclose(p, WIGGLE[[0, -1]], atol=1e-9) and np.allclose(v, 0.0)


def test_tangent_heading_faces_the_direction_of_travel():
    traj = time_optimal_trajectory(MECANUM, WIGGLE[:, :2], wheel_speed_limit=L)
    t = np.linspace(0.05, traj.duration - 0.05, 200)
    pose, vel = traj.evaluate(t)
    travel = np.arctan2(vel[:, 1], vel[:, 0])
    assert np.allclose(omnikin.wrap_angle(pose[:, 2] - travel), 0.0, atol=1e-9)
    assert np.all(np.abs(np.diff(pose[:, 2])) < 0.5)  # continuous


def test_trajectory_is_a_simulate_target():
    traj = time_optimal_trajectory(
        MECANUM, WIGGLE, wheel_speed_limit=L, wheel_acceleration_limit=ACC
    )
    res = omnikin.simulate(
        MECANUM,
        ExponentialController(2.0),
        traj,
        tuple(WIGGLE[0]),
        duration=traj.duration + 0.5,
        dt=0.01,
        wheel_speed_limit=L,
    )
    err = np.linalg.norm(res.pose[:, :2] - res.reference[:, :2], axis=1)
    assert err.max() < 0.02  # the feedforward, sampled at dt = 10 ms
    assert np.allclose(res.reference[-1], WIGGLE[-1], atol=1e-9)
    assert np.allclose(res.pose[-1], WIGGLE[-1], atol=2e-3)


def test_omnikin_beats_wpilib_on_its_own_path_within_the_same_wheel_limit():
    """WPILib feeds the field-frame velocity to the kinematics as robot-relative: its trajectory
    keeps the wheels below the limit and takes longer; omnikin reaches the limit."""
    pytest.importorskip("wpimath")
    from wpimath.geometry import Pose2d, Rotation2d, Translation2d
    from wpimath.kinematics import MecanumDriveKinematics
    from wpimath.trajectory import TrajectoryConfig, TrajectoryGenerator
    from wpimath.trajectory.constraint import MecanumDriveKinematicsConstraint

    kin = MecanumDriveKinematics(
        Translation2d(0.25, 0.1),
        Translation2d(0.25, -0.1),
        Translation2d(-0.25, 0.1),
        Translation2d(-0.25, -0.1),
    )
    config = TrajectoryConfig(30.0, 1e6)
    config.addConstraint(MecanumDriveKinematicsConstraint(kin, R * L))
    wp = TrajectoryGenerator.generateTrajectory(
        Pose2d(0, 0, Rotation2d(0)),
        [Translation2d(1, 1), Translation2d(2, -1)],
        Pose2d(3, 0, Rotation2d(0)),
        config,
    )
    pts = np.array([[s.pose.X(), s.pose.Y()] for s in wp.states()])
    traj = time_optimal_trajectory(MECANUM, pts, wheel_speed_limit=L)
    assert traj.duration < 0.9 * wp.totalTime()
    peak = 0.0
    for t in np.arange(0, wp.totalTime(), 0.01):
        s = wp.sample(float(t))
        th = s.pose.rotation().radians()
        vel = [s.velocity * math.cos(th), s.velocity * math.sin(th), s.velocity * s.curvature]
        peak = max(peak, float(np.abs(MECANUM.wheel_speeds(vel, th)).max()))
    assert peak <= L * 1.001
    assert _check_limits(MECANUM, traj, L)[0] <= 1.001


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "poses, kw, match",
    [
        ([[0, 0, 0]], {}, r"poses has 1 pose\(s\): a path needs at least 2"),
        ([[0, 0, 0], [1, 0, 0], [1, 0, 0]], {}, r"poses\[2\] repeats poses\[1\]"),
        (
            [[0, 0, 0], [1, float("nan"), 0]],
            {},
            r"poses\[1\] = \[1.0, nan, 0.0\]: entries must be finite",
        ),
        ([[0, 0, 0, 0], [1, 0, 0, 0]], {}, r"poses has shape \(2, 4\)"),
        ("abc", {}, r"poses has shape None"),
        (
            [[0, 0], [1, 0]],
            {"heading": "poses"},
            r"heading = 'poses' needs poses of shape \(M, 3\)",
        ),
        (
            [[0, 0], [1, 0]],
            {"heading": "north"},
            r"heading = 'north': must be one of poses, tangent",
        ),
        ([[0, 0], [1, 0], [0, 0]], {}, r"poses\[1\]: the path stops or turns back on itself"),
        ([[0, 0, 0], [1, 0, 0]], {"wheel_speed_limit": 0}, r"wheel_speed_limit = 0.0: must be"),
        ([[0, 0, 0], [1, 0, 0]], {"wheel_speed_limit": -1}, r"wheel_speed_limit = -1.0: must be"),
        (
            [[0, 0, 0], [1, 0, 0]],
            {"wheel_acceleration_limit": 0},
            r"wheel_acceleration_limit = 0.0: must be a finite number > 0 \[rad/s²\]",
        ),
        (
            [[0, 0, 0], [1, 0, 0]],
            {"wheel_acceleration_limit": [1, 2]},
            r"wheel_acceleration_limit has shape \(2,\)",
        ),
        ([[0, 0, 0], [1, 0, 0]], {"dt": 0}, r"dt = 0: must be > 0"),
        ([[0, 0, 0], [1, 0, 0]], {"grid_points": 1}, r"grid_points = 1: must be an integer"),
    ],
    ids=[
        "one-pose",
        "repeated",
        "nan",
        "shape",
        "text",
        "poses-without-theta",
        "bad-heading",
        "cusp",
        "zero-limit",
        "negative-limit",
        "zero-accel",
        "accel-shape",
        "dt",
        "grid",
    ],
)
def test_bad_input(poses, kw, match):
    args = {"wheel_speed_limit": L, **kw}
    with pytest.raises(SimulationError, match=match):
        time_optimal_trajectory(MECANUM, poses, **args)


def test_unknown_keyword_is_refused():
    with pytest.raises(TypeError):
        time_optimal_trajectory(MECANUM, WIGGLE, wheel_speed_limit=L, max_speed=3)


def test_times_must_be_finite():
    traj = time_optimal_trajectory(MECANUM, WIGGLE, wheel_speed_limit=L)
    with pytest.raises(SimulationError, match=r"t\[1\] = nan: times must be finite"):
        traj.evaluate([0.0, float("nan")])


def test_arrays_are_read_only():
    traj = time_optimal_trajectory(MECANUM, WIGGLE, wheel_speed_limit=L)
    with pytest.raises(ValueError):
        traj.pose[0, 0] = 1.0


def test_figures_draw_without_pyplot(tmp_path):
    pytest.importorskip("matplotlib")
    from omnikin.figures.limits import (
        limits_figure,
        plot_feasible_polygon,
        plot_trajectory_wheels,
        trajectory_figure,
    )

    traj = time_optimal_trajectory(
        MECANUM, WIGGLE, wheel_speed_limit=L, wheel_acceleration_limit=ACC
    )
    fig = trajectory_figure(traj, title="t")
    assert len(fig.axes) >= 3
    fig.savefig(tmp_path / "t.png", dpi=40)
    region = omnikin.feasible_region(THREE, L)
    fig = limits_figure(region)
    fig.savefig(tmp_path / "l.png", dpi=40)
    from matplotlib.figure import Figure

    ax = Figure().add_subplot()
    assert plot_feasible_polygon(region, ax, omega=1.0)
    lines = plot_trajectory_wheels(traj, Figure().add_subplot(), accelerations=True)
    assert len(lines) == 4 + 2
    assert (tmp_path / "t.png").stat().st_size > 1000


def test_without_toppra_the_error_names_the_extra(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "toppra", None)  # import toppra → ImportError
    with pytest.raises(omnikin.OmnikinError, match=r'pip install "omnikin\[planning\]"'):
        time_optimal_trajectory(MECANUM, WIGGLE, wheel_speed_limit=L)
