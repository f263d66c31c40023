"""Swerve kinematics against robotpy-wpimath (``SwerveDrive4Kinematics``, ``SwerveDrive4Odometry``,
``ChassisSpeeds.discretize``, ``SwerveModuleState.optimize``/``cosineScale``) on 1000 random cases
each, to 1e-12, and WPILib's own test cases (``SwerveDriveKinematicsTest``,
``SwerveDriveOdometryTest`` of allwpilib, ported: same scenarios and expected numbers).

WPILib's module speeds are surface speeds [m/s]; omnikin's are wheel spin [rad/s] = m/s / r.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

wpimath = pytest.importorskip("wpimath")
from wpimath.geometry import Pose2d, Rotation2d, Translation2d
from wpimath.kinematics import (
    ChassisSpeeds,
    SwerveDrive4Kinematics,
    SwerveDrive4Odometry,
    SwerveModulePosition,
    SwerveModuleState,
)

from omnikin.geometry import wrap_angle
from omnikin.kinematics.discretize import discretize
from omnikin.kinematics.swerve import ModuleStates, SwerveModule, SwerveRobot
from omnikin.kinematics.swerve_limits import (
    desaturate_joystick,
    desaturate_states,
    limit_twist,
)
from omnikin.kinematics.swerve_odometry import swerve_odometry_step
from omnikin.kinematics.swerve_optimise import optimise_modules

CASES = 1000
TOL = 1e-12


def _pair(positions, radius):
    robot = SwerveRobot([SwerveModule(x, y, radius) for x, y in positions])
    kin = SwerveDrive4Kinematics(*(Translation2d(x, y) for x, y in positions))
    return robot, kin


def _random_layout(rng):
    while True:
        pos = rng.uniform(-0.6, 0.6, (4, 2))
        d = np.linalg.norm(pos[:, None] - pos[None], axis=-1) + np.eye(4)
        if d.min() > 0.05:
            return [tuple(p) for p in pos]


def _angle_error(a, b) -> float:
    return float(np.max(np.abs(wrap_angle(np.asarray(a) - np.asarray(b)))))


# ------------------------------------------------------------------ 1000 random cases each
def test_module_states_equal_wpilib_on_1000_random_cases():
    rng = np.random.default_rng(22)
    worst_speed = worst_angle = 0.0
    for _ in range(CASES):
        r = rng.uniform(0.03, 0.08)
        robot, kin = _pair(_random_layout(rng), r)
        twist = rng.uniform([-4, -4, -8], [4, 4, 8])
        center = rng.uniform(-0.5, 0.5, 2) if rng.random() < 0.5 else np.zeros(2)
        ref = kin.toSwerveModuleStates(ChassisSpeeds(*twist), Translation2d(*center))
        ours = robot.module_states(twist, center=center)
        worst_speed = max(
            worst_speed, float(np.max(np.abs(ours.speeds * r - [s.speed for s in ref])))
        )
        worst_angle = max(worst_angle, _angle_error(ours.angles, [s.angle.radians() for s in ref]))
    assert worst_speed <= TOL and worst_angle <= TOL


def test_forward_kinematics_equal_wpilib_on_1000_random_cases():
    rng = np.random.default_rng(23)
    worst = 0.0
    for _ in range(CASES):
        r = rng.uniform(0.03, 0.08)
        robot, kin = _pair(_random_layout(rng), r)
        speeds = rng.uniform(-4, 4, 4)  # m/s, consistent or not (slip)
        angles = rng.uniform(-math.pi, math.pi, 4)
        ref = kin.toChassisSpeeds(
            tuple(SwerveModuleState(s, Rotation2d(a)) for s, a in zip(speeds, angles))
        )
        ours = robot.body_twist(ModuleStates(speeds / r, angles))
        worst = max(worst, float(np.max(np.abs(ours - [ref.vx, ref.vy, ref.omega]))))
    assert worst <= TOL


def test_odometry_equals_wpilib_on_1000_random_steps():
    rng = np.random.default_rng(24)
    worst = 0.0
    for _ in range(CASES):
        r = rng.uniform(0.03, 0.08)
        positions = _random_layout(rng)
        robot, kin = _pair(positions, r)
        start = rng.uniform([-3, -3, -math.pi], [3, 3, math.pi])
        d0 = rng.uniform(-5, 5, 4)
        dd = rng.uniform(-0.2, 0.2, 4)
        a0, a1 = rng.uniform(-math.pi, math.pi, (2, 4))
        gyro0 = rng.uniform(-math.pi, math.pi)
        gyro1 = gyro0 + rng.uniform(-0.5, 0.5)
        odo = SwerveDrive4Odometry(
            kin,
            Rotation2d(gyro0),
            tuple(SwerveModulePosition(d, Rotation2d(a)) for d, a in zip(d0, a0)),
            Pose2d(start[0], start[1], Rotation2d(start[2])),
        )
        ref = odo.update(
            Rotation2d(gyro1),
            tuple(SwerveModulePosition(d, Rotation2d(a)) for d, a in zip(d0 + dd, a1)),
        )
        pose, _, _ = swerve_odometry_step(robot, start, dd, a1, heading=start[2] + (gyro1 - gyro0))
        worst = max(
            worst,
            abs(pose[0] - ref.X()),
            abs(pose[1] - ref.Y()),
            _angle_error(pose[2], ref.rotation().radians()),
        )
    assert worst <= TOL


def test_odometry_over_a_1000_step_drive_equals_wpilib():
    rng = np.random.default_rng(25)
    positions = [(0.29, 0.29), (0.29, -0.29), (-0.29, 0.29), (-0.29, -0.29)]
    robot, kin = _pair(positions, 0.0508)
    dist = np.zeros(4)
    angles = np.zeros(4)
    odo = SwerveDrive4Odometry(
        kin, Rotation2d(0.0), tuple(SwerveModulePosition(0.0, Rotation2d(0.0)) for _ in range(4))
    )
    pose = np.zeros(3)
    gyro = 0.0
    dt = 0.02
    for _ in range(1000):
        twist = rng.uniform([-2, -2, -3], [2, 2, 3])
        states = robot.module_states(twist, previous_angles=angles)
        dd = states.speeds * robot.radii * dt * (1 + rng.normal(0, 0.02, 4))  # with slip
        dist += dd
        angles = states.angles
        gyro += twist[2] * dt
        ref = odo.update(
            Rotation2d(gyro),
            tuple(SwerveModulePosition(d, Rotation2d(a)) for d, a in zip(dist, angles)),
        )
        pose, _, _ = swerve_odometry_step(robot, pose, dd, angles, heading=gyro)
    assert abs(pose[0] - ref.X()) <= 1e-10 and abs(pose[1] - ref.Y()) <= 1e-10
    assert _angle_error(pose[2], ref.rotation().radians()) <= 1e-12


def _exact_discretize(twist, dt):
    """log(ξ·dt)/dt in 40-digit arithmetic (mpmath): the independent reference."""
    mpmath = pytest.importorskip("mpmath")
    with mpmath.workdps(40):
        vx, vy, w = (mpmath.mpf(float(c)) for c in twist)
        t = mpmath.mpf(float(dt))
        h = w * t / 2
        a = h * mpmath.cot(h) if h != 0 else mpmath.mpf(1)
        return np.array([float(a * vx + h * vy), float(-h * vx + a * vy), float(w)])


def test_discretize_equals_wpilib_on_1000_random_cases():
    """Where WPILib is right: 1e-12 apart.  WPILib computes (φ/2)·sin φ/(1 − cos φ), which
    cancels for small φ = ω·dt ≥ 4.5e-5 (below it uses a series): there it is off by up to
    2e-8 m/s (φ = 1e-4) while omnikin stays within 1e-14 of the exact (40-digit) result.  Beyond
    |φ| = π WPILib's Rotation2d wraps the turn (next test)."""
    rng = np.random.default_rng(26)
    worst = worst_exact = worst_wpilib_exact = 0.0
    compared = 0
    for _ in range(CASES):
        dt = rng.uniform(0.005, 0.5)
        twist = rng.uniform([-5, -5, -0.99 * math.pi / dt], [5, 5, 0.99 * math.pi / dt])
        if rng.random() < 0.2:
            twist[2] = 10.0 ** rng.uniform(-8, -1) / dt * rng.choice([-1, 1])  # small turns
        ref = ChassisSpeeds.discretize(ChassisSpeeds(*twist), dt)
        ours = discretize(twist, dt)
        exact = _exact_discretize(twist, dt)
        wpi = np.array([ref.vx, ref.vy, ref.omega])
        worst_exact = max(worst_exact, float(np.max(np.abs(ours - exact))))
        worst_wpilib_exact = max(worst_wpilib_exact, float(np.max(np.abs(wpi - exact))))
        phi = abs(twist[2] * dt)
        if phi >= 0.05 or 1.0 - math.cos(phi) < 1e-9:  # WPILib right: no cancellation
            compared += 1
            worst = max(worst, float(np.max(np.abs(ours - wpi))))
    assert compared > 800
    assert worst <= TOL
    assert worst_exact <= 1e-13
    assert worst_wpilib_exact > 1e-11  # WPILib's cancellation, measured


def test_discretize_beyond_half_a_turn_per_step_is_where_wpilib_wraps():
    twist, dt = np.array([1.0, 0.0, 4.0]), 1.0  # 4 rad in one step: more than π
    ref = ChassisSpeeds.discretize(ChassisSpeeds(*twist), dt)
    assert ref.omega == pytest.approx(4.0 - 2 * math.pi)  # WPILib turns the other way round
    from omnikin.geometry import se2_exp

    assert se2_exp(discretize(twist, dt), dt) == pytest.approx([1.0, 0.0, 4.0], abs=1e-12)


def test_desaturate_equals_wpilib_on_1000_random_cases():
    rng = np.random.default_rng(27)
    worst = 0.0
    for _ in range(CASES):
        r = rng.uniform(0.03, 0.08)
        robot, kin = _pair(_random_layout(rng), r)
        twist = rng.uniform([-4, -4, -8], [4, 4, 8])
        top = rng.uniform(0.5, 5.0)  # m/s
        ref = SwerveDrive4Kinematics.desaturateWheelSpeeds(
            kin.toSwerveModuleStates(ChassisSpeeds(*twist)), top
        )
        ours = desaturate_states(robot, robot.module_states(twist), top / r)
        scaled, _ = limit_twist(robot, twist, top / r)  # the same, as a twist
        via_twist = robot.module_states(scaled)
        ref_speed = np.array([s.speed for s in ref])
        worst = max(
            worst,
            float(np.max(np.abs(ours.speeds * r - ref_speed))),
            float(np.max(np.abs(via_twist.speeds * r - ref_speed))),
            _angle_error(ours.angles, [s.angle.radians() for s in ref]),
        )
    assert worst <= TOL


def test_per_module_optimise_and_cosine_scale_equal_wpilib_on_1000_random_cases():
    rng = np.random.default_rng(28)
    robot = SwerveRobot.square(0.3, 0.05)
    worst = 0.0
    for _ in range(CASES):
        speeds = rng.uniform(0.1, 4, 4)
        target = rng.uniform(-math.pi, math.pi, 4)
        current = rng.uniform(-math.pi, math.pi, 4)
        ref_s, ref_a = [], []
        for s, a, c in zip(speeds, target, current):
            st = SwerveModuleState(s, Rotation2d(a))
            st.optimize(Rotation2d(c))
            st.cosineScale(Rotation2d(c))
            ref_s.append(st.speed)
            ref_a.append(st.angle.radians())
        ours = optimise_modules(
            robot,
            ModuleStates(speeds / 0.05, target),
            current,
            method="module",
            cosine_compensation=True,
        )
        worst = max(
            worst,
            float(np.max(np.abs(ours.speeds * 0.05 - ref_s))),
            _angle_error(ours.angles, ref_a),
        )
    assert worst <= TOL


# -------------------------------------------------- WPILib's SwerveDriveKinematicsTest, ported
# modules at (±12, ±12) in the order FL, FR, BL, BR; WPILib's units are whatever the positions'
# (inches here), speeds in those units per second: radius 1 makes rad/s the same number.
FL, FR, BL, BR = (12.0, 12.0), (12.0, -12.0), (-12.0, 12.0), (-12.0, -12.0)
WPI = SwerveRobot([SwerveModule(x, y, 1.0) for x, y in (FL, FR, BL, BR)])
EPS = 1e-9


def _deg(states):
    return np.degrees(states.angles)


@pytest.mark.parametrize(
    "twist, speed, angle",
    [
        ((5, 0, 0), [5] * 4, [0] * 4),
        ((0, 5, 0), [5] * 4, [90] * 4),
    ],
    ids=["straight", "strafe"],
)
def test_wpilib_straight_and_strafe_inverse(twist, speed, angle):
    s = WPI.module_states(twist)
    assert np.allclose(s.speeds, speed, atol=EPS, rtol=0) and np.allclose(_deg(s), angle, atol=EPS)


@pytest.mark.parametrize(
    "angle, twist", [(0.0, (5, 0, 0)), (90.0, (0, 5, 0))], ids=["straight", "strafe"]
)
def test_wpilib_straight_and_strafe_forward_and_deltas(angle, twist):
    s = ModuleStates([5.0] * 4, [math.radians(angle)] * 4)
    assert np.allclose(WPI.body_twist(s), twist, atol=EPS, rtol=0)
    _, delta, _ = swerve_odometry_step(WPI, [0, 0, 0], [5.0] * 4, [math.radians(angle)] * 4)
    assert np.allclose(delta, twist, atol=EPS, rtol=0)


def test_wpilib_conserve_and_reset_wheel_angle():
    spin = WPI.module_states([0, 0, 2 * math.pi])
    rest = WPI.module_states([0, 0, 0], previous_angles=spin.angles)
    assert np.allclose(rest.speeds, 0, atol=EPS)
    assert np.allclose(_deg(rest), [135, 45, -135, -45], atol=EPS)
    reset = WPI.module_states([0, 0, 0], previous_angles=[0, math.pi / 2, math.pi, 3 * math.pi / 2])
    assert np.allclose(_deg(reset), [0, 90, 180, -90], atol=EPS)


def test_wpilib_turn_in_place():
    s = WPI.module_states([0, 0, 2 * math.pi])
    assert np.allclose(s.speeds, 106.63, atol=0.1) and np.allclose(
        _deg(s), [135, 45, -135, -45], atol=EPS
    )
    back = ModuleStates([106.629] * 4, np.radians([135, 45, -135, -45]))
    assert np.allclose(WPI.body_twist(back)[:2], 0, atol=EPS)
    assert WPI.body_twist(back)[2] == pytest.approx(2 * math.pi, abs=0.1)


def test_wpilib_off_centre_rotation():
    s = WPI.module_states([0, 0, 2 * math.pi], center=FL)
    assert np.allclose(s.speeds, [0, 150.796, 150.796, 213.258], atol=0.1)
    assert np.allclose(_deg(s), [0, 0, -90, -45], atol=EPS)
    back = ModuleStates([0, 150.796, 150.796, 213.258], np.radians([0, 0, -90, -45]))
    assert np.allclose(WPI.body_twist(back), [75.398, -75.398, 2 * math.pi], atol=0.1)


def test_wpilib_off_centre_rotation_and_translation():
    s = WPI.module_states([0, 3, 1.5], center=(24, 0))
    assert np.allclose(s.speeds, [23.43, 23.43, 54.08, 54.08], atol=0.1)
    assert np.allclose(_deg(s), [-140.19, -39.81, -109.44, -70.56], atol=0.1)
    back = ModuleStates(
        [23.43, 23.43, 54.08, 54.08], np.radians([-140.19, -39.81, -109.44, -70.56])
    )
    assert np.allclose(WPI.body_twist(back), [0, -33, 1.5], atol=0.1)


def test_wpilib_desaturate():
    s = ModuleStates([5, 6, 4, 7], [0] * 4)
    assert np.allclose(
        desaturate_states(WPI, s, 5.5).speeds, np.array([5, 6, 4, 7]) * 5.5 / 7, atol=EPS
    )
    neg = ModuleStates([1, 1, -2, -2], [0] * 4)
    assert np.allclose(desaturate_states(WPI, neg, 1.0).speeds, [0.5, 0.5, -1, -1], atol=EPS)


def test_wpilib_desaturate_smooth():
    s = ModuleStates([5, 6, 4, 7], [0] * 4)
    out = desaturate_joystick(s, WPI.body_twist(s), 5.5, 5.5, 3.5)
    assert np.allclose(out.speeds, np.array([5, 6, 4, 7]) * 5.5 / 7, atol=EPS)


def test_desaturate_joystick_equals_wpilib_on_1000_random_cases():
    rng = np.random.default_rng(4516)
    worst = 0.0
    for _ in range(CASES):
        r = rng.uniform(0.03, 0.08)
        robot, kin = _pair(_random_layout(rng), r)
        twist = rng.uniform([-4, -4, -8], [4, 4, 8])
        u_max, v_max, w_max = rng.uniform(1, 5), rng.uniform(1, 5), rng.uniform(2, 10)
        ref = SwerveDrive4Kinematics.desaturateWheelSpeeds(
            kin.toSwerveModuleStates(ChassisSpeeds(*twist)),
            ChassisSpeeds(*twist),
            u_max,
            v_max,
            w_max,
        )
        ours = desaturate_joystick(robot.module_states(twist), twist, u_max / r, v_max, w_max)
        worst = max(worst, float(np.max(np.abs(ours.speeds * r - [m.speed for m in ref]))))
    assert worst <= TOL


def test_wpilib_turn_in_place_accelerations():
    """WPILib's chassis acceleration a = v̇ + ω·J·v; at v = 0 it is the twist rate."""
    w = 2 * math.pi
    rates = WPI.module_rates([0, 0, w], [0, 0, 2 * math.pi])
    dist = math.hypot(12, 12)
    expected = math.hypot(dist * 2 * math.pi, dist * w * w)
    assert np.allclose(np.hypot(*rates.accelerations.T), expected, atol=EPS)
    for (x, y), acc in zip((FL, FR, BL, BR), rates.accelerations):
        ang = math.atan2(y, x)
        tx, ty = -math.sin(ang) * dist * 2 * math.pi, math.cos(ang) * dist * 2 * math.pi
        cx, cy = -math.cos(ang) * dist * w * w, -math.sin(ang) * dist * w * w
        assert acc == pytest.approx([tx + cx, ty + cy], abs=1e-9)


def test_wpilib_off_centre_rotation_accelerations():
    rates = WPI.module_rates([0, 0, 1.0], [0, 0, 1.0], center=FL)
    for (x, y), acc in zip((FL, FR, BL, BR), rates.accelerations):
        rx, ry = x - FL[0], y - FL[1]
        # tangential α·J·r plus centripetal −ω²·r
        assert acc == pytest.approx([-ry - rx, rx - ry], abs=EPS)


def test_wpilib_turn_in_place_forward_accelerations():
    acc = 106.629 * np.stack(
        [np.cos(np.radians([135, 45, -135, -45])), np.sin(np.radians([135, 45, -135, -45]))], axis=1
    )
    a = WPI.chassis_acceleration(acc)
    assert np.allclose(a[:2], 0.0, atol=EPS) and a[2] == pytest.approx(2 * math.pi, abs=0.1)


def test_chassis_acceleration_inverts_module_rates():
    rng = np.random.default_rng(8185)
    for _ in range(100):
        xi, dxi = rng.uniform(-2, 2, 3), rng.uniform(-3, 3, 3)
        acc = WPI.module_rates(xi, dxi).accelerations
        expected = [dxi[0] - xi[2] * xi[1], dxi[1] + xi[2] * xi[0], dxi[2]]  # a = v̇ + ωJv
        assert WPI.chassis_acceleration(acc) == pytest.approx(expected, abs=1e-9)


@pytest.mark.parametrize(
    "deltas, angles_deg, expected",
    [
        ([106.629] * 4, [135, 45, -135, -45], (0.0, 0.0, 2 * math.pi)),
        ([0.0, 150.796, 150.796, 213.258], [0, 0, -90, -45], (75.398, -75.398, 2 * math.pi)),
        ([23.43, 23.43, 54.08, 54.08], [-140.19, -39.81, -109.44, -70.56], (0.0, -33.0, 1.5)),
    ],
    ids=["turn-in-place", "off-centre", "off-centre-and-translation"],
)
def test_wpilib_forward_kinematics_with_deltas(deltas, angles_deg, expected):
    _, twist, _ = swerve_odometry_step(WPI, [0, 0, 0], deltas, np.radians(angles_deg))
    assert twist == pytest.approx(expected, abs=0.1)


# ---------------------------------------------------- WPILib's SwerveDriveOdometryTest, ported
def test_wpilib_odometry_two_iterations():
    pose, _, _ = swerve_odometry_step(WPI, [0, 0, 0], [0.0] * 4, [0.0] * 4, heading=0.0)
    pose, _, _ = swerve_odometry_step(WPI, pose, [0.5] * 4, [0.0] * 4, heading=0.0)
    assert pose == pytest.approx([0.5, 0, 0], abs=0.01)


def test_wpilib_odometry_90_degree_turn():
    deltas = [18.85, 42.15, 18.85, 42.15]
    angles = np.radians([90, 26.565, -90, -26.565])
    pose, _, _ = swerve_odometry_step(WPI, [0, 0, 0], deltas, angles, heading=math.pi / 2)
    assert pose == pytest.approx([12, 12, math.pi / 2], abs=0.01)


def test_wpilib_odometry_gyro_offset():
    """Reset with the gyro at 90° and the field angle 0: the heading given is the field's."""
    pose, _, _ = swerve_odometry_step(WPI, [0, 0, 0], [1.0] * 4, [0.0] * 4, heading=0.0)
    assert pose == pytest.approx([1, 0, 0], abs=0.1)


def _spline_trajectory():
    from wpimath.trajectory import TrajectoryConfig, TrajectoryGenerator

    poses = [
        Pose2d(0, 0, Rotation2d.fromDegrees(45)),
        Pose2d(3, 0, Rotation2d.fromDegrees(-90)),
        Pose2d(0, 0, Rotation2d.fromDegrees(135)),
        Pose2d(-3, 0, Rotation2d.fromDegrees(-90)),
        Pose2d(0, 0, Rotation2d.fromDegrees(45)),
    ]
    return TrajectoryGenerator.generateTrajectory(poses, TrajectoryConfig(0.5, 2))


ACCURACY = SwerveRobot([SwerveModule(x, y, 1.0) for x, y in ((1, 1), (1, -1), (-1, -1), (-1, 1))])


@pytest.mark.parametrize("facing", ["trajectory", "x-axis"])
def test_wpilib_odometry_accuracy_on_a_spline(facing):
    """WPILib's testAccuracyFacingTrajectory / testAccuracyFacingXAxis: a figure-eight spline at
    0.5 m/s, module noise (0.005 rad, 0.1 m/s) or none, gyro noise 0.05 rad, 20 ms steps; the
    same bounds (final pose within 0.1 m and 10°, mean error ≤ 0.05/0.06 m, max ≤ 0.125 m)."""
    traj = _spline_trajectory()
    rng = np.random.default_rng(4915)
    dt, t = 0.02, 0.0
    pose = np.array([0.0, 0.0, 0.0])
    errors = []
    angles = np.zeros(4)
    while t <= traj.totalTime():
        st = traj.sample(t)
        truth = np.array([st.pose.X(), st.pose.Y()])
        if facing == "trajectory":
            s = ACCURACY.module_states(
                [st.velocity, 0.0, st.velocity * st.curvature], previous_angles=angles
            )
            angles = s.angles + rng.normal(0, 0.005, 4)
            dist = (s.speeds + rng.normal(0, 0.1, 4)) * dt
            gyro = st.pose.rotation().radians() + rng.normal(0, 0.05)
        else:  # modules point along the path while the robot keeps facing +x
            angles = np.full(4, st.pose.rotation().radians())
            dist = np.full(4, st.velocity * dt + 0.5 * st.acceleration * dt * dt)
            gyro = rng.normal(0, 0.05)
        pose, _, _ = swerve_odometry_step(ACCURACY, pose, dist, angles, heading=gyro)
        errors.append(float(np.hypot(*(truth - pose[:2]))))
        t += dt
    final_heading = math.pi / 4 if facing == "trajectory" else 0.0
    assert abs(pose[0]) < 0.1 and abs(pose[1]) < 0.1
    assert abs(wrap_angle(pose[2] - final_heading)) < math.radians(10)
    assert np.mean(errors) < (0.05 if facing == "trajectory" else 0.06)
    assert max(errors) < 0.125
