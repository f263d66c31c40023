"""Every line of CONVENTIONS.md, checked: the paper's frames, WPILib (against robotpy-wpimath
itself), both ros2_controllers controllers (against their published formulas) and Modern
Robotics' H(φ) (against the book's closed form, written here independently)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import headings, reals, robots, velocities

from omnikin import Robot, Wheel, presets
from omnikin.interop import conventions as cv
from omnikin.control.limits import desaturate
from omnikin.errors import GeometryError

wpimath_kinematics = pytest.importorskip("wpimath.kinematics")
wpimath_geometry = pytest.importorskip("wpimath.geometry")
ChassisSpeeds = wpimath_kinematics.ChassisSpeeds
MecanumDriveKinematics = wpimath_kinematics.MecanumDriveKinematics
MecanumDriveWheelSpeeds = wpimath_kinematics.MecanumDriveWheelSpeeds
Translation2d = wpimath_geometry.Translation2d
Rotation2d = wpimath_geometry.Rotation2d

ALGEBRA = 1e-12  # relative tolerance for algebra (CONVENTIONS / STYLE)
SWEEP = 1000  # seeded cases per wpimath cross-check

#: Worst relative disagreement with wpimath seen by each cross-check (printed by the last test).
WORST: dict[str, float] = {}


def rel_err(ours, ref) -> float:
    """max |ours − ref| / max |ref| (norm-wise, so near-zero entries do not blow up)."""
    ours, ref = np.asarray(ours, dtype=float), np.asarray(ref, dtype=float)
    scale = max(float(np.max(np.abs(ref))), 1e-300)
    return float(np.max(np.abs(ours - ref))) / scale


def record(key: str, err: float) -> None:
    WORST[key] = max(WORST.get(key, 0.0), err)


def rot(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def wpilib_pair(rng: np.random.Generator):
    """A random WPILib layout (FL, FR, RL, RR near their corners, not symmetric) and radius."""
    corners = np.array([(1, 1), (1, -1), (-1, 1), (-1, -1)], dtype=float)
    half = rng.uniform(0.15, 0.5, size=2)
    pos = corners * half + rng.uniform(-0.05, 0.05, size=(4, 2))
    radius = float(rng.uniform(0.03, 0.1))
    kin = MecanumDriveKinematics(*(Translation2d(float(x), float(y)) for x, y in pos))
    return pos, radius, kin, cv.robot_from_wpilib_mecanum(*pos, radius)


def speeds_array(ws) -> np.ndarray:
    return np.array([ws.frontLeft, ws.frontRight, ws.rearLeft, ws.rearRight])


def wheel_speeds_obj(values) -> MecanumDriveWheelSpeeds:
    return MecanumDriveWheelSpeeds(*(float(v) for v in values))


# ============================================================================ the paper
class TestPaperFrames:
    """x forward, y left, θ CCW; G(θ) maps world rates to spin; G(θ) = G_b·diag(R(θ)ᵀ, 1)."""

    @pytest.mark.parametrize(
        "twist, signs",
        [
            ((1.0, 0.0, 0.0), (1, 1, 1, 1)),  # forward: every wheel forward
            ((0.0, 1.0, 0.0), (-1, 1, -1, 1)),  # strafe left: FL, RR back; RL, FR forward
            ((0.0, 0.0, 1.0), (-1, -1, 1, 1)),
        ],  # CCW: left side back, right side forward
        ids=["forward", "strafe-left", "spin-ccw"],
    )
    def test_rep103_signs_on_the_four_mecanum(self, twist, signs):
        robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
        u = robot.body_wheel_speeds(twist)
        np.testing.assert_array_equal(np.sign(np.round(u, 12)), signs)

    @pytest.mark.parametrize(
        "robot",
        [presets.three_omni(), presets.four_mecanum(), presets.six_omni()],
        ids=["three-omni", "four-mecanum", "six-omni"],
    )
    @pytest.mark.parametrize(
        "theta", [0.0, 0.7, -2.5, math.pi, 11.0], ids=["0", "0.7", "-2.5", "pi", "11"]
    )
    def test_G_is_body_jacobian_times_world_to_body(self, robot, theta):
        block = np.eye(3)
        block[:2, :2] = rot(theta).T
        np.testing.assert_allclose(
            robot.inverse_jacobian(theta),
            robot.body_jacobian @ block,
            rtol=0,
            atol=ALGEBRA * np.abs(robot.body_jacobian).max(),
        )

    def test_heading_is_counter_clockwise(self):
        # Facing +y (θ = +90°), moving along world +x is moving to the robot's right (−y body).
        robot = presets.four_mecanum()
        np.testing.assert_allclose(
            robot.wheel_speeds([1.0, 0.0, 0.0], math.pi / 2),
            robot.body_wheel_speeds([0.0, -1.0, 0.0]),
            rtol=0,
            atol=1e-14,
        )
        np.testing.assert_allclose(
            cv.from_field_relative_speeds([1.0, 0.0, 0.0], math.pi / 2),
            [0.0, -1.0, 0.0],
            rtol=0,
            atol=1e-16,
        )

    def test_world_rates_are_body_origin_velocity_not_spatial_twist(self):
        # A robot at p = (3, 0), heading 0.3, spinning in place: its origin does not move, so
        # G(θ) takes (ẋ, ẏ, θ̇) = (0, 0, 1) and the wheels spin as for the body twist (0, 0, 1).
        # Modern Robotics' spatial twist of that motion has linear part ṗ − ω×p = (0, −3):
        # fed to G(θ) it would command a different motion.
        robot, theta = presets.four_mecanum(), 0.3
        spin = robot.body_wheel_speeds([0.0, 0.0, 1.0])
        np.testing.assert_allclose(robot.wheel_speeds([0.0, 0.0, 1.0], theta), spin, rtol=ALGEBRA)
        p, w = np.array([3.0, 0.0]), 1.0
        spatial_linear = np.zeros(2) - w * np.array([-p[1], p[0]])
        np.testing.assert_allclose(spatial_linear, [0.0, -3.0])
        assert np.abs(robot.wheel_speeds([*spatial_linear, w], theta) - spin).max() > 1.0

    def test_wheel_speed_from_wheel_frame_velocity(self):
        # u_i = (v_x^W + tan β_i v_y^W)/r_i, the wheel-centre velocity written in the wheel frame,
        # computed here from rigid-body motion, not from the Jacobian.
        rng = np.random.default_rng(7)
        for _ in range(200):
            x, y = rng.uniform(-1, 1, size=2)
            alpha, beta = rng.uniform(-math.pi, math.pi), rng.uniform(-1.3, 1.3)
            radius = rng.uniform(0.02, 0.2)
            vx, vy, w = rng.normal(size=3)
            centre = np.array([vx - w * y, vy + w * x])  # v + ω × p
            vw = rot(alpha).T @ centre
            expected = (vw[0] + math.tan(beta) * vw[1]) / radius
            row = Wheel(x, y, alpha, beta, radius).body_row()
            assert row @ (vx, vy, w) == pytest.approx(expected, rel=ALGEBRA, abs=ALGEBRA)

    def test_four_mecanum_order_and_rollers(self):
        l1, l2 = 0.3, 0.2
        robot = presets.four_mecanum(l1=l1, l2=l2, radius=0.05)
        assert cv.PAPER_MECANUM_ORDER == ("front_left", "rear_left", "rear_right", "front_right")
        np.testing.assert_array_equal(robot.positions, [(l1, l2), (-l1, l2), (-l1, -l2), (l1, -l2)])
        assert [w.beta_deg for w in robot.wheels] == pytest.approx([-45, 45, -45, 45], abs=1e-12)
        assert [w.alpha for w in robot.wheels] == [0.0] * 4
        # counter-clockwise from front-left
        angles = np.unwrap(np.arctan2(robot.positions[:, 1], robot.positions[:, 0]))
        assert np.all(np.diff(angles) > 0)


# ============================================================================ WPILib
class TestWpilibOrderAndUnits:
    def test_golden_wpilib_example(self):
        # WPILib MecanumDriveKinematicsTest: wheels at (±12, ±12), ChassisSpeeds(2, 3, 1).
        robot = cv.robot_from_wpilib_mecanum((12, 12), (12, -12), (-12, 12), (-12, -12), radius=1.0)
        ours = cv.to_wpilib_wheel_speeds(robot.body_wheel_speeds([2.0, 3.0, 1.0]), 1.0)
        np.testing.assert_allclose(ours, [-25.0, 29.0, -19.0, 23.0], rtol=ALGEBRA)
        kin = MecanumDriveKinematics(
            Translation2d(12, 12),
            Translation2d(12, -12),
            Translation2d(-12, 12),
            Translation2d(-12, -12),
        )
        np.testing.assert_allclose(
            speeds_array(kin.toWheelSpeeds(ChassisSpeeds(2, 3, 1))),
            [-25.0, 29.0, -19.0, 23.0],
            rtol=0,
        )

    def test_symmetric_wpilib_layout_is_the_paper_preset(self):
        l1, l2, r = 0.25, 0.1, 0.05
        robot = cv.robot_from_wpilib_mecanum((l1, l2), (l1, -l2), (-l1, l2), (-l1, -l2), r)
        assert robot == presets.four_mecanum(l1=l1, l2=l2, radius=r)

    def test_accepts_translation2d(self):
        robot = cv.robot_from_wpilib_mecanum(
            Translation2d(0.3, 0.2),
            Translation2d(0.3, -0.2),
            Translation2d(-0.3, 0.2),
            Translation2d(-0.3, -0.2),
            0.05,
        )
        assert robot == presets.four_mecanum(l1=0.3, l2=0.2, radius=0.05)

    @pytest.mark.parametrize(
        "twist",
        [(1.5, 0.0, 0.0), (0.0, -0.8, 0.0), (0.0, 0.0, 2.0), (0.7, 0.4, -1.3)],
        ids=["straight", "strafe-right", "spin", "diagonal-spinning"],
    )
    def test_standard_mecanum_formulas(self, twist):
        l1, l2, r = 0.28, 0.19, 0.0762
        k = l1 + l2
        vx, vy, w = twist
        # FL, FR, RL, RR
        expected = [vx - vy - k * w, vx + vy + k * w, vx + vy - k * w, vx - vy + k * w]
        robot = presets.four_mecanum(l1=l1, l2=l2, radius=r)
        ours = cv.to_wpilib_wheel_speeds(robot.body_wheel_speeds(twist), r)
        np.testing.assert_allclose(ours, expected, rtol=0, atol=ALGEBRA * max(map(abs, expected)))

    def test_order_maps_by_wheel_name(self):
        paper = np.array([1.0, 2.0, 3.0, 4.0])  # FL, RL, RR, FR
        np.testing.assert_array_equal(cv.to_wpilib_order(paper), [1.0, 4.0, 2.0, 3.0])
        np.testing.assert_array_equal(cv.from_wpilib_order([1.0, 4.0, 2.0, 3.0]), paper)
        named = dict(zip(cv.PAPER_MECANUM_ORDER, paper))
        np.testing.assert_array_equal(
            cv.to_wpilib_order(paper), [named[w] for w in cv.WPILIB_MECANUM_ORDER]
        )

    def test_surface_speed_is_radius_times_spin(self):
        u = np.array([10.0, -20.0, 30.0, -40.0])
        radii = np.array([0.05, 0.06, 0.07, 0.08])
        s = cv.to_wpilib_wheel_speeds(u, radii)
        np.testing.assert_allclose(s, [0.5, -3.2, -1.2, 2.1], rtol=ALGEBRA)
        np.testing.assert_allclose(cv.from_wpilib_wheel_speeds(s, radii), u, rtol=ALGEBRA)

    @given(st.lists(reals(-1e3, 1e3), min_size=4, max_size=4), reals(0.01, 1.0))
    def test_round_trips(self, values, radius):
        u = np.array(values)
        np.testing.assert_array_equal(cv.from_wpilib_order(cv.to_wpilib_order(u)), u)
        np.testing.assert_array_equal(cv.from_ros2_mecanum_order(cv.to_ros2_mecanum_order(u)), u)
        back = cv.from_wpilib_wheel_speeds(cv.to_wpilib_wheel_speeds(u, radius), radius)
        np.testing.assert_allclose(back, u, rtol=1e-15, atol=1e-300)

    def test_batches_keep_leading_axes(self):
        u = np.arange(24.0).reshape(2, 3, 4)
        s = cv.to_wpilib_wheel_speeds(u, 0.5)
        assert s.shape == (2, 3, 4)
        np.testing.assert_array_equal(s[1, 2], cv.to_wpilib_wheel_speeds(u[1, 2], 0.5))


class TestAgainstWpimath:
    """robotpy-wpimath is the ground truth: seeded sweeps of SWEEP cases plus hypothesis."""

    def test_field_relative_conversions(self):
        rng = np.random.default_rng(11)
        for _ in range(SWEEP):
            theta = float(rng.uniform(-20, 20))
            v = rng.normal(size=3) * (3.0, 3.0, 6.0)
            ref = ChassisSpeeds.fromFieldRelativeSpeeds(*map(float, v), Rotation2d(theta))
            body = cv.from_field_relative_speeds(v, theta)
            record("fromFieldRelativeSpeeds", rel_err(body, [ref.vx, ref.vy, ref.omega]))
            back = ChassisSpeeds.fromRobotRelativeSpeeds(*map(float, body), Rotation2d(theta))
            ours = cv.from_robot_relative_speeds(body, theta)
            record("fromRobotRelativeSpeeds", rel_err(ours, [back.vx, back.vy, back.omega]))
            np.testing.assert_allclose(ours, v, rtol=0, atol=1e-14 * np.abs(v).max())
        assert WORST["fromFieldRelativeSpeeds"] < ALGEBRA
        assert WORST["fromRobotRelativeSpeeds"] < ALGEBRA

    def test_world_frame_inverse_kinematics(self):
        rng = np.random.default_rng(12)
        for _ in range(SWEEP // 50):
            _, radius, kin, robot = wpilib_pair(rng)
            for _ in range(50):
                theta = float(rng.uniform(-20, 20))
                v = rng.normal(size=3) * (3.0, 3.0, 6.0)
                ref = kin.toWheelSpeeds(
                    ChassisSpeeds.fromFieldRelativeSpeeds(*map(float, v), Rotation2d(theta))
                )
                ours = cv.to_wpilib_wheel_speeds(robot.wheel_speeds(v, theta), radius)
                record("IK world frame", rel_err(ours, speeds_array(ref)))
        assert WORST["IK world frame"] < ALGEBRA

    def test_world_frame_forward_kinematics(self):
        rng = np.random.default_rng(13)
        for _ in range(SWEEP // 50):
            _, radius, kin, robot = wpilib_pair(rng)
            for _ in range(50):
                theta = float(rng.uniform(-20, 20))
                s = rng.normal(size=4) * 3.0  # any four speeds: least squares
                body = kin.toChassisSpeeds(wheel_speeds_obj(s))
                ref = ChassisSpeeds.fromRobotRelativeSpeeds(body, Rotation2d(theta))
                ours = robot.world_velocity(cv.from_wpilib_wheel_speeds(s, radius), theta)
                record("FK world frame", rel_err(ours, [ref.vx, ref.vy, ref.omega]))
        assert WORST["FK world frame"] < ALGEBRA

    def test_center_of_rotation_is_shifted_robot(self):
        rng = np.random.default_rng(14)
        for _ in range(SWEEP // 50):
            _, radius, kin, robot = wpilib_pair(rng)
            for _ in range(50):
                c = rng.uniform(-1.0, 1.0, size=2)
                twist = rng.normal(size=3) * (3.0, 3.0, 6.0)
                ref = kin.toWheelSpeeds(
                    ChassisSpeeds(*map(float, twist)), Translation2d(float(c[0]), float(c[1]))
                )
                ours = cv.to_wpilib_wheel_speeds(robot.shifted(c).body_wheel_speeds(twist), radius)
                record("centerOfRotation", rel_err(ours, speeds_array(ref)))
        assert WORST["centerOfRotation"] < ALGEBRA

    def test_rotating_about_a_wheel_leaves_it_still(self):
        robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
        fl = robot.positions[0]
        u = robot.shifted(fl).body_wheel_speeds([0.0, 0.0, 1.0])
        assert u[0] == pytest.approx(0.0, abs=1e-15)
        assert np.all(np.abs(u[1:]) > 1.0)

    def test_desaturate_matches_wpilib(self):
        rng = np.random.default_rng(15)
        for _ in range(SWEEP):
            s = rng.normal(size=4) * 5.0
            limit = float(rng.uniform(0.5, 8.0))
            ref = wheel_speeds_obj(s)
            ref.desaturate(limit)
            record("desaturate", rel_err(desaturate(s, limit), speeds_array(ref)))
            # and in rad/s, the paper's unit: the limit scales by 1/r with the speeds
            radius = 0.05
            u = cv.from_wpilib_wheel_speeds(s, radius)
            in_rad = cv.to_wpilib_wheel_speeds(desaturate(u, limit / radius), radius)
            record("desaturate (rad/s)", rel_err(in_rad, speeds_array(ref)))
        assert WORST["desaturate"] < 1e-15
        assert WORST["desaturate (rad/s)"] < 1e-14

    @given(
        theta=headings(),
        v=velocities(),
        half=st.tuples(reals(0.05, 1.0), reals(0.05, 1.0)),
        radius=reals(0.01, 0.2),
    )
    def test_property_world_ik_and_fk(self, theta, v, half, radius):
        vx, vy, w = map(float, v)
        l1, l2 = half
        pos = [(l1, l2), (l1, -l2), (-l1, l2), (-l1, -l2)]
        kin = MecanumDriveKinematics(*(Translation2d(*p) for p in pos))
        robot = cv.robot_from_wpilib_mecanum(*pos, radius)
        ref = speeds_array(
            kin.toWheelSpeeds(ChassisSpeeds.fromFieldRelativeSpeeds(vx, vy, w, Rotation2d(theta)))
        )
        ours = cv.to_wpilib_wheel_speeds(robot.wheel_speeds([vx, vy, w], theta), radius)
        if np.abs(ref).max() > 0:
            err = rel_err(ours, ref)
            record("IK world frame (hypothesis)", err)
            assert err < ALGEBRA
        back = ChassisSpeeds.fromRobotRelativeSpeeds(
            kin.toChassisSpeeds(wheel_speeds_obj(ref)), Rotation2d(theta)
        )
        fk = robot.world_velocity(cv.from_wpilib_wheel_speeds(ref, radius), theta)
        if max(abs(back.vx), abs(back.vy), abs(back.omega)) > 0:
            err = rel_err(fk, [back.vx, back.vy, back.omega])
            record("FK world frame (hypothesis)", err)
            assert err < ALGEBRA


# ============================================================================ ros2_controllers
def ros2_mecanum_commands(twist, k, r):
    """mecanum_drive_controller.cpp, update_and_write_commands (base_frame_offset = 0)."""
    vx, vy, w = twist
    return np.array(
        [
            (vx - vy - k * w) / r,  # front_left
            (vx + vy + k * w) / r,  # front_right
            (vx - vy + k * w) / r,  # rear_right
            (vx + vy - k * w) / r,
        ]
    )  # rear_left


def ros2_omni_commands(twist, big_r, r, n, offset):
    """omni_wheel_drive_controller.cpp, compute_and_set_wheel_velocities."""
    vx, vy, w = twist
    theta = 2 * np.pi / n * np.arange(n) + offset
    return (np.sin(theta) * vx - np.cos(theta) * vy - w * big_r) / r


SCENARIOS = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.3, -0.7, 2.1)]
SCENARIO_IDS = ["straight", "strafe", "spin", "mixed"]


class TestRos2Mecanum:
    @pytest.mark.parametrize("twist", SCENARIOS, ids=SCENARIO_IDS)
    @pytest.mark.parametrize("half_wheelbase", [None, 0.05, 0.3], ids=["even", "short", "long"])
    def test_matches_controller_formulas(self, twist, half_wheelbase):
        k, r = 0.35, 0.05
        robot = cv.robot_from_ros2_mecanum(k, r, half_wheelbase=half_wheelbase)
        expected = ros2_mecanum_commands(twist, k, r)
        ours = cv.to_ros2_mecanum_order(robot.body_wheel_speeds(twist))
        np.testing.assert_allclose(ours, expected, rtol=0, atol=ALGEBRA * np.abs(expected).max())

    def test_only_the_sum_matters(self):
        k, r = 0.4, 0.06
        ref = presets.four_mecanum(l1=0.1, l2=0.3, radius=r).body_jacobian
        for l1 in (0.01, 0.1, 0.2, 0.39):
            gb = cv.robot_from_ros2_mecanum(k, r, half_wheelbase=l1).body_jacobian
            np.testing.assert_allclose(gb, ref, rtol=0, atol=ALGEBRA * np.abs(ref).max())

    def test_order(self):
        assert cv.ROS2_MECANUM_ORDER == ("front_left", "front_right", "rear_right", "rear_left")
        paper = np.array([1.0, 2.0, 3.0, 4.0])  # FL, RL, RR, FR
        np.testing.assert_array_equal(cv.to_ros2_mecanum_order(paper), [1.0, 4.0, 3.0, 2.0])
        np.testing.assert_array_equal(cv.from_ros2_mecanum_order([1.0, 4.0, 3.0, 2.0]), paper)

    def test_feedback_gives_back_the_twist(self):
        k, r = 0.35, 0.05
        robot = cv.robot_from_ros2_mecanum(k, r)
        twist = np.array([0.4, -0.2, 0.9])
        state = ros2_mecanum_commands(twist, k, r)  # joint velocities, ros2 order
        np.testing.assert_allclose(
            robot.body_twist(cv.from_ros2_mecanum_order(state)), twist, rtol=ALGEBRA
        )

    def test_is_wpilib_divided_by_radius(self):
        l1, l2, r = 0.25, 0.1, 0.05
        kin = MecanumDriveKinematics(
            Translation2d(l1, l2),
            Translation2d(l1, -l2),
            Translation2d(-l1, l2),
            Translation2d(-l1, -l2),
        )
        twist = (0.3, -0.7, 2.1)
        wpilib = speeds_array(kin.toWheelSpeeds(ChassisSpeeds(*twist)))  # FL FR RL RR, m/s
        ros2 = ros2_mecanum_commands(twist, l1 + l2, r)  # FL FR RR RL, rad/s
        np.testing.assert_allclose(ros2, wpilib[[0, 1, 3, 2]] / r, rtol=ALGEBRA)
        robot = cv.robot_from_ros2_mecanum(l1 + l2, r, half_wheelbase=l1)
        np.testing.assert_allclose(
            cv.to_ros2_mecanum_order(robot.body_wheel_speeds(twist)), ros2, rtol=ALGEBRA
        )


class TestRos2Omni:
    @pytest.mark.parametrize("n", [3, 4, 5, 8], ids=lambda n: f"n={n}")
    @pytest.mark.parametrize("offset", [0.0, math.pi / 3, -1.1], ids=["0", "pi/3", "-1.1"])
    @pytest.mark.parametrize("twist", SCENARIOS, ids=SCENARIO_IDS)
    def test_matches_controller_formula(self, n, offset, twist):
        big_r, r = 0.2, 0.04
        robot = cv.robot_from_ros2_omni(big_r, r, n, offset)
        expected = ros2_omni_commands(twist, big_r, r, n, offset)
        np.testing.assert_allclose(
            robot.body_wheel_speeds(twist), expected, rtol=0, atol=ALGEBRA * np.abs(expected).max()
        )

    def test_model_is_alpha_theta_minus_90_beta_0(self):
        robot = cv.robot_from_ros2_omni(0.3, 0.05, 5, wheel_offset=0.4)
        theta = 0.4 + 2 * np.pi * np.arange(5) / 5
        np.testing.assert_allclose(
            robot.positions, 0.3 * np.c_[np.cos(theta), np.sin(theta)], rtol=0, atol=1e-15
        )
        alpha = np.array([w.alpha for w in robot.wheels])
        np.testing.assert_allclose(np.cos(alpha - (theta - np.pi / 2)), 1.0, rtol=0, atol=1e-15)
        assert all(w.beta == 0.0 for w in robot.wheels)

    @pytest.mark.parametrize(
        "preset", [presets.three_omni, presets.six_omni], ids=["three-omni", "six-omni"]
    )
    def test_paper_presets_use_theta_plus_90(self, preset):
        robot = preset()
        placement = np.arctan2(robot.positions[:, 1], robot.positions[:, 0])
        alpha = np.array([w.alpha for w in robot.wheels])
        np.testing.assert_allclose(np.cos(alpha - (placement + np.pi / 2)), 1.0, rtol=0, atol=1e-15)

    @pytest.mark.parametrize("twist", SCENARIOS, ids=SCENARIO_IDS)
    def test_three_omni_spins_the_opposite_sense(self, twist):
        l, r = 0.5, 0.05
        paper = presets.three_omni(l=l, radius=r)
        ros2 = cv.robot_from_ros2_omni(l, r, 3, wheel_offset=math.pi / 3)
        np.testing.assert_allclose(ros2.positions, paper.positions, rtol=0, atol=1e-15)
        theta = 0.8
        u_paper = paper.wheel_speeds(twist, theta)
        expected = ros2_omni_commands(
            cv.from_field_relative_speeds(twist, theta), l, r, 3, math.pi / 3
        )
        atol = ALGEBRA * np.abs(expected).max()
        np.testing.assert_allclose(cv.flip_spin_sense(u_paper), expected, rtol=0, atol=atol)
        np.testing.assert_allclose(cv.flip_spin_sense(expected), u_paper, rtol=0, atol=atol)
        np.testing.assert_allclose(
            cv.reverse_drive_directions(ros2).wheel_speeds(twist, theta), u_paper, rtol=0, atol=atol
        )

    def test_spin_in_place_signs(self):
        # CCW at 1 rad/s: the paper's three-omni turns every wheel +l/r, ros2's −R/r.
        paper = presets.three_omni(l=0.5, radius=0.05)
        ros2 = cv.robot_from_ros2_omni(0.5, 0.05, 3, math.pi / 3)
        np.testing.assert_allclose(paper.body_wheel_speeds([0, 0, 1]), [10, 10, 10], rtol=1e-15)
        np.testing.assert_allclose(ros2.body_wheel_speeds([0, 0, 1]), [-10, -10, -10], rtol=1e-15)

    @pytest.mark.parametrize(
        "robot", [presets.four_mecanum(), presets.six_omni()], ids=["four-mecanum", "six-omni"]
    )
    def test_reversing_twice_is_the_identity(self, robot):
        once = cv.reverse_drive_directions(robot, name="reversed")
        assert once.name == "reversed"
        np.testing.assert_allclose(once.body_jacobian, -robot.body_jacobian, rtol=0, atol=1e-14)
        np.testing.assert_allclose(
            cv.reverse_drive_directions(once).body_jacobian, robot.body_jacobian, rtol=0, atol=1e-14
        )


# ============================================================================ Modern Robotics
def mr_h_closed_form(x, y, beta, gamma, r, phi):
    """MR (13.4): h_i(φ) = 1/(r cos γ)·[x sin(β+γ) − y cos(β+γ), cos(β+γ+φ), sin(β+γ+φ)]."""
    return np.array(
        [
            x * math.sin(beta + gamma) - y * math.cos(beta + gamma),
            math.cos(beta + gamma + phi),
            math.sin(beta + gamma + phi),
        ]
    ) / (r * math.cos(gamma))


def mr_h_product(x, y, beta, gamma, r, phi):
    """MR (13.5): (1/r)[1, tan γ] R(β)ᵀ [[−y, 1, 0], [x, 0, 1]] diag(1, R(φ)ᵀ)."""
    body = np.array([[-y, 1.0, 0.0], [x, 0.0, 1.0]])
    turn = np.eye(3)
    turn[1:, 1:] = rot(phi).T
    return np.array([1.0, math.tan(gamma)]) @ rot(beta).T @ body @ turn / r


def random_robot(rng, n):
    while True:
        wheels = [
            Wheel(
                *rng.uniform(-0.5, 0.5, size=2),
                rng.uniform(-math.pi, math.pi),
                rng.choice([0.0, math.pi / 4, -math.pi / 4, rng.uniform(-1.2, 1.2)]),
                rng.uniform(0.02, 0.1),
            )
            for _ in range(n)
        ]
        try:
            return Robot(wheels)
        except GeometryError:
            continue


MR_ROBOTS = {
    "three-omni": presets.three_omni(),
    "four-mecanum": presets.four_mecanum(),
    "six-omni": presets.six_omni(),
    "random-5": random_robot(np.random.default_rng(3), 5),
}


class TestModernRobotics:
    @pytest.mark.parametrize("name", list(MR_ROBOTS))
    @pytest.mark.parametrize("phi", [0.0, 0.9, -2.2, 7.5], ids=["0", "0.9", "-2.2", "7.5"])
    @pytest.mark.parametrize("form", [mr_h_closed_form, mr_h_product], ids=["closed", "product"])
    def test_H_matches_the_book(self, name, phi, form):
        robot = MR_ROBOTS[name]
        # MR's β_i is our α_i (drive direction), MR's γ_i our β_i (roller angle)
        book = np.stack([form(w.x, w.y, w.alpha, w.beta, w.radius, phi) for w in robot.wheels])
        ours = cv.modern_robotics_H(robot, phi)
        np.testing.assert_allclose(ours, book, rtol=0, atol=ALGEBRA * np.abs(book).max())

    @given(robot=robots(), phi=headings())
    def test_property_H_closed_form(self, robot, phi):
        book = np.stack(
            [mr_h_closed_form(w.x, w.y, w.alpha, w.beta, w.radius, phi) for w in robot.wheels]
        )
        np.testing.assert_allclose(
            cv.modern_robotics_H(robot, phi), book, rtol=0, atol=ALGEBRA * np.abs(book).max()
        )

    @pytest.mark.parametrize("name", list(MR_ROBOTS))
    def test_G_is_H_with_columns_reordered(self, name):
        robot = MR_ROBOTS[name]
        phi = np.array([0.0, 1.0, -3.0])
        h = cv.modern_robotics_H(robot, phi)
        assert h.shape == (3, robot.n_wheels, 3)
        np.testing.assert_array_equal(cv.from_modern_robotics_order(h), robot.inverse_jacobian(phi))
        np.testing.assert_array_equal(h[..., 0], robot.inverse_jacobian(phi)[..., 2])
        q_dot = np.array([0.5, 1.0, -2.0])  # (φ̇, ẋ, ẏ)
        np.testing.assert_allclose(
            h[1] @ q_dot,
            robot.wheel_speeds(cv.from_modern_robotics_order(q_dot), 1.0),
            rtol=ALGEBRA,
        )

    @pytest.mark.parametrize("name", list(MR_ROBOTS))
    def test_F_is_pseudo_inverse_of_H0(self, name):
        robot = MR_ROBOTS[name]
        f = cv.modern_robotics_F(robot)
        h0 = cv.modern_robotics_H(robot, 0.0)
        np.testing.assert_allclose(f, np.linalg.pinv(h0), rtol=0, atol=ALGEBRA * np.abs(f).max())
        np.testing.assert_allclose(f @ h0, np.eye(3), rtol=0, atol=ALGEBRA)
        twist = np.array([0.3, -0.4, 1.2])  # (v_x, v_y, ω)
        vb = f @ robot.body_wheel_speeds(twist)  # (ω, v_bx, v_by)
        np.testing.assert_allclose(vb, [1.2, 0.3, -0.4], rtol=ALGEBRA)

    def test_order_round_trip_on_any_axis(self):
        a = np.arange(3 * 5.0).reshape(3, 5)
        mr = cv.to_modern_robotics_order(a, axis=0)
        np.testing.assert_array_equal(mr[0], a[2])
        np.testing.assert_array_equal(cv.from_modern_robotics_order(mr, axis=0), a)
        np.testing.assert_array_equal(cv.to_modern_robotics_order([1.0, 2.0, 3.0]), [3.0, 1.0, 2.0])


# ============================================================================ bad inputs
GOOD = ((0.3, 0.2), (0.3, -0.2), (-0.3, 0.2), (-0.3, -0.2))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: cv.robot_from_wpilib_mecanum(*GOOD, radius=0.0), r"radius = 0\.0: must be > 0"),
        (
            lambda: cv.robot_from_wpilib_mecanum(*GOOD, radius=-0.05),
            r"radius = -0\.05: must be > 0",
        ),
        (
            lambda: cv.robot_from_wpilib_mecanum(*GOOD, radius=math.nan),
            r"radius = nan: must be a finite",
        ),
        (
            lambda: cv.robot_from_wpilib_mecanum(*GOOD, radius=True),
            r"radius = True: must be a number",
        ),
        (
            lambda: cv.robot_from_wpilib_mecanum(*GOOD, radius="big"),
            r"radius = 'big': must be a number",
        ),
        (
            lambda: cv.robot_from_wpilib_mecanum((0.3, 0.2, 0.0), *GOOD[1:], 0.05),
            r"front_left has shape \(3,\): expected \(\.\.\., 2\)",
        ),
        (
            lambda: cv.robot_from_wpilib_mecanum(GOOD[0], (math.inf, 0.0), *GOOD[2:], 0.05),
            r"front_right = \(inf, 0\.0\): entries must be finite",
        ),
        (
            lambda: cv.robot_from_wpilib_mecanum(GOOD[0], GOOD[0], *GOOD[2:], 0.05),
            r"wheels W1 and W4 are both at",
        ),
        (
            lambda: cv.to_wpilib_wheel_speeds([1.0, 2.0, 3.0], 0.05),
            r"wheel_speeds has shape \(3,\): expected \(\.\.\., 4\), one entry per wheel in paper",
        ),
        (
            lambda: cv.from_wpilib_wheel_speeds([1.0, 2.0, 3.0, 4.0, 5.0], 0.05),
            r"wheel_speeds has shape \(5,\): expected \(\.\.\., 4\), one entry per wheel in WPILib",
        ),
        (
            lambda: cv.to_wpilib_wheel_speeds([1.0, math.nan, 3.0, 4.0], 0.05),
            r"wheel_speeds = .*nan.*: entries must be finite",
        ),
        (
            lambda: cv.to_wpilib_wheel_speeds([1.0] * 4, [0.05, 0.05, -0.05, 0.05]),
            r"radius\[2\] = -0\.05: must be > 0",
        ),
        (
            lambda: cv.to_wpilib_wheel_speeds([1.0] * 4, [0.05, 0.05]),
            r"radius has shape \(2,\): expected \(\.\.\., 4\)",
        ),
        (lambda: cv.to_wpilib_order("abcd"), r"values = 'abcd': must be an array of real numbers"),
        (
            lambda: cv.from_field_relative_speeds([1.0, 2.0], 0.0),
            r"velocity has shape \(2,\): expected \(\.\.\., 3\)",
        ),
        (
            lambda: cv.from_field_relative_speeds([1.0, 2.0, 3.0], math.nan),
            r"theta = nan: must be finite",
        ),
        (
            lambda: cv.from_robot_relative_speeds([1.0, 2.0, math.inf], 0.0),
            r"twist = .*inf.*: entries must be finite",
        ),
        (
            lambda: cv.robot_from_ros2_mecanum(0.0, 0.05),
            r"kinematics\.sum_of_robot_center_projection_on_X_Y_axis = 0\.0: must be > 0",
        ),
        (
            lambda: cv.robot_from_ros2_mecanum(0.35, -0.05),
            r"kinematics\.wheels_radius = -0\.05: must be > 0",
        ),
        (
            lambda: cv.robot_from_ros2_mecanum(math.inf, 0.05),
            r"sum_of_robot_center_projection_on_X_Y_axis = inf: must be a finite",
        ),
        (
            lambda: cv.robot_from_ros2_mecanum(0.35, 0.05, half_wheelbase=0.35),
            r"half_wheelbase = 0\.35: must lie strictly between 0 and",
        ),
        (lambda: cv.robot_from_ros2_omni(0.2, 0.05, 2), r"n_wheels = 2: must be an integer >= 3"),
        (
            lambda: cv.robot_from_ros2_omni(0.2, 0.05, 3.0),
            r"n_wheels = 3\.0: must be an integer >= 3",
        ),
        (lambda: cv.robot_from_ros2_omni(0.2, 0.05, True), r"n_wheels = True: must be an integer"),
        (lambda: cv.robot_from_ros2_omni(0.0, 0.05, 3), r"robot_radius = 0\.0: must be > 0"),
        (
            lambda: cv.robot_from_ros2_omni(0.2, math.nan, 3),
            r"wheel_radius = nan: must be a finite",
        ),
        (lambda: cv.robot_from_ros2_omni(0.2, 0.05, 3, math.inf), r"wheel_offset = inf: must be a"),
        (
            lambda: cv.reverse_drive_directions("robot"),
            r"robot = a string of 5 characters: must be an omnikin\.Robot",
        ),
        (lambda: cv.flip_spin_sense(3.0), r"wheel_speeds has shape \(\): expected \(\.\.\., n\)"),
        (
            lambda: cv.flip_spin_sense([1.0, math.nan, 2.0]),
            r"wheel_speeds = .*: entries must be finite",
        ),
        (lambda: cv.modern_robotics_H(None, 0.0), r"robot = None: must be an omnikin\.Robot"),
        (
            lambda: cv.modern_robotics_H(presets.three_omni(), math.nan),
            r"phi = nan: must be finite",
        ),
        (
            lambda: cv.modern_robotics_F([1, 2]),
            r"robot = a list of 2 entries: must be an omnikin\.Robot",
        ),
        (
            lambda: cv.to_modern_robotics_order([1.0, 2.0]),
            r"values has shape \(2,\): expected \(\.\.\., 3\)",
        ),
        (
            lambda: cv.from_modern_robotics_order(np.zeros((4, 3)), axis=0),
            r"values has shape \(4, 3\): expected length 3 along axis 0",
        ),
        (
            lambda: cv.to_modern_robotics_order(np.zeros(3), axis=1),
            r"values has shape \(3,\): expected length 3 along axis 1",
        ),
    ],
    ids=[
        "radius-zero",
        "radius-negative",
        "radius-nan",
        "radius-bool",
        "radius-str",
        "position-length",
        "position-inf",
        "coincident-wheels",
        "speeds-short",
        "speeds-long",
        "speeds-nan",
        "radius-array-negative",
        "radius-array-length",
        "order-not-numbers",
        "velocity-length",
        "theta-nan",
        "twist-inf",
        "ros2-k-zero",
        "ros2-r-negative",
        "ros2-k-inf",
        "ros2-l1-out-of-range",
        "omni-n-2",
        "omni-n-float",
        "omni-n-bool",
        "omni-R-zero",
        "omni-r-nan",
        "omni-offset-inf",
        "reverse-not-robot",
        "flip-scalar",
        "flip-nan",
        "H-not-robot",
        "H-phi-nan",
        "F-not-robot",
        "mr-order-length",
        "mr-order-axis-length",
        "mr-order-axis-out-of-range",
    ],
)
def test_bad_inputs_raise_geometry_error(call, match):
    with pytest.raises(GeometryError, match=match) as info:
        call()
    assert isinstance(info.value, ValueError)
    assert "\n" not in str(info.value)


def test_zz_report_worst_disagreement_with_wpimath(capsys):
    """Prints the worst relative disagreement each cross-check above measured (run with -s)."""
    with capsys.disabled():
        for key, err in sorted(WORST.items()):
            print(f"\n  worst relative disagreement vs wpimath, {key}: {err:.3e}", end="")
        print()
    assert all(err < ALGEBRA for err in WORST.values())
