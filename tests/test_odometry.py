"""Wheel odometry: exact SE(2) integration of the least-squares twist increment, its residual as a
slip indicator, the gyro override, and agreement with WPILib's MecanumDriveOdometry and with
Modern Robotics' closed-form odometry (§13.4, written here independently)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from strategies import reals

from omnikin import presets
from omnikin.interop import conventions as cv
from omnikin.errors import GeometryError
from omnikin.kinematics.odometry import Odometry, odometry_step

wpimath_kinematics = pytest.importorskip("wpimath.kinematics")
wpimath_geometry = pytest.importorskip("wpimath.geometry")

ALGEBRA = 1e-12
ROBOTS = {
    "three-omni": presets.three_omni(l=0.5, radius=0.05),
    "four-mecanum": presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05),
    "six-omni": presets.six_omni(l=0.5, radius=0.05),
}
WORST: dict[str, float] = {}


def rot(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(40)


def arc_end(pose, twist):
    """Where a constant body twist ξ = (Δx_b, Δy_b, Δθ) takes ``pose`` over unit time, by
    quadrature of ṗ = R(θ0 + Δθ·s)·(Δx_b, Δy_b), s ∈ [0, 1] (40-point Gauss–Legendre: exact to
    rounding for |Δθ| up to several turns, and well conditioned at Δθ → 0, unlike the closed
    form about the instantaneous centre of rotation)."""
    x, y, th = pose
    vx, vy, w = twist
    s = (_NODES + 1.0) / 2.0
    heading = th + w * s
    dx = np.cos(heading) * vx - np.sin(heading) * vy
    dy = np.sin(heading) * vx + np.cos(heading) * vy
    return np.array([x + _WEIGHTS @ dx / 2.0, y + _WEIGHTS @ dy / 2.0, th + w])


def wrap(a: float) -> float:
    return math.remainder(a, 2 * math.pi)


# ============================================================================ physical scenarios
SCENARIOS = {
    "straight": (1.0, 0.0, 0.0),
    "strafe": (0.0, -0.6, 0.0),
    "spin": (0.0, 0.0, 1.3),
    "arc": (0.8, 0.0, 0.9),
    "arc-strafing": (0.5, 0.4, -2.0),
    "tiny-turn": (1.0, 0.2, 1e-7),
}


@pytest.mark.parametrize("name", list(ROBOTS))
@pytest.mark.parametrize("scenario", list(SCENARIOS))
def test_one_update_follows_the_exact_arc(name, scenario):
    robot = ROBOTS[name]
    twist = np.array(SCENARIOS[scenario])
    start = (1.0, -2.0, 0.7)
    odo = Odometry(robot, start).update(robot.body_wheel_speeds(twist))
    np.testing.assert_allclose(odo.pose, arc_end(start, twist), rtol=0, atol=ALGEBRA)
    np.testing.assert_allclose(odo.twist, twist, rtol=0, atol=ALGEBRA)
    assert odo.residual_norm < ALGEBRA


@pytest.mark.parametrize("steps", [1, 7, 100], ids=lambda n: f"{n}-steps")
def test_result_does_not_depend_on_the_sampling(steps):
    # Exact integration: a circle driven in 1 or 100 samples ends at the same place (Euler would
    # not: a chord per sample).
    robot = ROBOTS["four-mecanum"]
    twist = np.array([1.0, 0.3, 2 * math.pi])  # one full turn plus a strafe
    odo = Odometry(robot)
    for _ in range(steps):
        odo = odo.update(robot.body_wheel_speeds(twist / steps))
    np.testing.assert_allclose(odo.pose, arc_end((0.0, 0.0, 0.0), twist), rtol=0, atol=ALGEBRA)
    np.testing.assert_allclose(odo.pose, [0.0, 0.0, 2 * math.pi], rtol=0, atol=ALGEBRA)


def test_speeds_times_dt_are_angle_increments():
    robot = ROBOTS["six-omni"]
    twist, dt = np.array([0.4, -0.1, 0.5]), 0.02
    pose, inc, _ = odometry_step(robot, [0.0, 0.0, 0.0], robot.body_wheel_speeds(twist) * dt)
    np.testing.assert_allclose(inc, twist * dt, rtol=ALGEBRA)
    np.testing.assert_allclose(pose, arc_end((0.0, 0.0, 0.0), twist * dt), rtol=0, atol=ALGEBRA)


# ============================================================================ value semantics
def test_update_returns_a_new_value():
    robot = ROBOTS["four-mecanum"]
    odo = Odometry.start(robot, (1.0, 2.0, 0.5))
    moved = odo.update([1.0, 2.0, 3.0, 4.0])
    assert moved is not odo
    assert odo.pose == (1.0, 2.0, 0.5)
    assert odo.residual == (0.0, 0.0, 0.0, 0.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        odo.pose = (0.0, 0.0, 0.0)
    assert odo == Odometry(robot, (1.0, 2.0, 0.5))
    assert hash(odo) == hash(Odometry(robot, (1.0, 2.0, 0.5)))
    assert moved != odo
    assert isinstance(moved.pose, tuple) and all(isinstance(v, float) for v in moved.pose)


def test_batch_step_equals_single_steps():
    robot = ROBOTS["three-omni"]
    rng = np.random.default_rng(5)
    poses, deltas = rng.normal(size=(6, 3)), rng.normal(size=(6, 3))
    new, twist, res = odometry_step(robot, poses, deltas)
    for i in range(6):
        one = odometry_step(robot, poses[i], deltas[i])
        np.testing.assert_allclose(new[i], one[0], rtol=0, atol=1e-15)
        np.testing.assert_allclose(twist[i], one[1], rtol=0, atol=1e-15)
        np.testing.assert_allclose(res[i], one[2], rtol=0, atol=1e-15)


# ============================================================================ residual = slip
@pytest.mark.parametrize("slipping", [0, 1, 2, 3], ids=["FL", "RL", "RR", "FR"])
def test_a_slipping_mecanum_wheel_shows_in_the_residual(slipping):
    # Rolling mecanum wheels obey u_FL + u_FR = u_RL + u_RR: the left null vector of G_b is
    # n = (1, −1, −1, 1) in paper order.  A wheel that slips by ε leaves (n·Δφ)/|n|² n.
    robot = ROBOTS["four-mecanum"]
    rolling = robot.body_wheel_speeds([0.3, 0.2, 0.5])
    slip = np.zeros(4)
    slip[slipping] = 0.8
    odo = Odometry(robot).update(rolling + slip)
    n = np.array([1.0, -1.0, -1.0, 1.0])
    np.testing.assert_allclose(odo.residual, (n @ slip) / 4.0 * n, rtol=0, atol=ALGEBRA)
    assert odo.residual_norm == pytest.approx(0.4, rel=ALGEBRA)


def test_three_wheels_cannot_detect_slip():
    robot = ROBOTS["three-omni"]
    odo = Odometry(robot).update([5.0, -3.0, 0.7])  # anything: G_b is square
    assert odo.residual_norm < ALGEBRA


@pytest.mark.parametrize("theta", [0.0, 2.0, -3.0], ids=["0", "2", "-3"])
def test_residual_does_not_depend_on_heading(theta):
    robot = ROBOTS["six-omni"]
    d = np.array([1.0, -2.0, 0.5, 0.3, -0.7, 2.2])
    _, _, res = odometry_step(robot, [0.0, 0.0, theta], d)
    np.testing.assert_allclose(res, robot.residual(d), rtol=0, atol=ALGEBRA)
    assert np.linalg.norm(res) > 0.1


# ============================================================================ gyro
def test_gyro_replaces_the_wheel_heading_and_keeps_translation():
    robot = ROBOTS["four-mecanum"]
    d = robot.body_wheel_speeds([0.5, 0.0, 0.2])  # wheels say: Δθ = 0.2
    odo = Odometry(robot, (0.0, 0.0, 1.0)).update(d, gyro_angle=1.3)  # gyro says: Δθ = 0.3
    np.testing.assert_allclose(odo.twist, [0.5, 0.0, 0.3], rtol=0, atol=ALGEBRA)
    np.testing.assert_allclose(
        odo.pose, arc_end((0.0, 0.0, 1.0), (0.5, 0.0, 0.3)), rtol=0, atol=ALGEBRA
    )


def test_gyro_heading_stays_continuous_across_pi():
    robot = ROBOTS["four-mecanum"]
    odo = Odometry(robot, (0.0, 0.0, 3.1)).update([0.0] * 4, gyro_angle=-3.1)  # wrapped gyro
    assert odo.theta == pytest.approx(3.1 + (2 * math.pi - 6.2), abs=ALGEBRA)
    assert math.remainder(odo.theta - (-3.1), 2 * math.pi) == pytest.approx(0.0, abs=ALGEBRA)


def test_gyro_offset_from_start():
    robot = ROBOTS["four-mecanum"]
    odo = Odometry.start(robot, (0.0, 0.0, math.pi / 2), gyro_angle=0.25)  # gyro reads 0.25 now
    assert odo.gyro_offset == pytest.approx(math.pi / 2 - 0.25)
    odo = odo.update([0.0] * 4, gyro_angle=0.35)
    assert odo.theta == pytest.approx(math.pi / 2 + 0.1, abs=ALGEBRA)


# ============================================================================ properties
twists = st.tuples(reals(-2, 2), reals(-2, 2), reals(-4, 4))
poses = st.tuples(reals(-10, 10), reals(-10, 10), reals(-10, 10))


@given(name=st.sampled_from(list(ROBOTS)), pose=poses, twist=twists)
def test_property_rolling_wheels(name, pose, twist):
    robot = ROBOTS[name]
    odo = Odometry(robot, pose).update(robot.body_wheel_speeds(twist))
    np.testing.assert_allclose(odo.twist, twist, rtol=0, atol=ALGEBRA * 10)
    np.testing.assert_allclose(odo.pose, arc_end(pose, twist), rtol=0, atol=ALGEBRA * 20)
    back = odo.update(-robot.body_wheel_speeds(twist))  # drive the same arc backwards
    np.testing.assert_allclose(back.pose, pose, rtol=0, atol=ALGEBRA * 20)


# ============================================================================ Modern Robotics
def mr_odometry(q, f, dtheta):
    """MR §13.4: V_b = F Δθ; Δq_b from the book's two cases; Δq = R(φ_k) Δq_b; q in (φ, x, y).

    Returns the new q and the rounding error bound of the book's closed form: (1 − cos ω)/ω
    cancels for small ω, losing about ε·|v|/|ω| (omnikin's se2_exp uses series there).
    """
    w, vx, vy = f @ dtheta
    if w == 0.0:
        dqb, bound = np.array([0.0, vx, vy]), 0.0
    else:
        dqb = np.array(
            [
                w,
                (vx * math.sin(w) + vy * (math.cos(w) - 1.0)) / w,
                (vy * math.sin(w) + vx * (1.0 - math.cos(w))) / w,
            ]
        )
        bound = 2.0 * np.finfo(float).eps * max(abs(vx), abs(vy)) / abs(w)
    phi = q[0]
    turn = np.array(
        [[1.0, 0.0, 0.0], [0.0, math.cos(phi), -math.sin(phi)], [0.0, math.sin(phi), math.cos(phi)]]
    )
    return q + turn @ dqb, bound


@pytest.mark.parametrize("name", list(ROBOTS))
def test_matches_modern_robotics_odometry(name):
    robot = ROBOTS[name]
    f = cv.modern_robotics_F(robot)
    rng = np.random.default_rng(21)
    odo = Odometry(robot, (0.5, -0.2, 0.3))
    for _ in range(300):
        d = robot.body_wheel_speeds(rng.normal(size=3) * (0.05, 0.05, 0.2))
        d = d + rng.normal(size=robot.n_wheels) * 0.02  # some slip: least squares
        previous = odo.pose
        q, bound = mr_odometry(cv.to_modern_robotics_order(previous), f, d)  # step by step
        odo = odo.update(d)
        np.testing.assert_allclose(
            cv.to_modern_robotics_order(odo.pose), q, rtol=0, atol=ALGEBRA + bound
        )
        # and where the book's formula cancels, omnikin still matches the exact arc
        np.testing.assert_allclose(odo.pose, arc_end(previous, odo.twist), rtol=0, atol=ALGEBRA)


# ============================================================================ WPILib
@pytest.mark.parametrize("gyro", ["wheels", "noisy-gyro"])
def test_matches_wpilib_mecanum_drive_odometry(gyro):
    """wpimath's odometry reads wheel distances [m] (r·φ, WPILib order) and always a gyro: fed
    our own heading it must follow the wheels; fed an independent noisy gyro, both use it."""
    kin_mod, geo = wpimath_kinematics, wpimath_geometry
    rng = np.random.default_rng(31 if gyro == "wheels" else 32)
    corners = np.array([(1, 1), (1, -1), (-1, 1), (-1, -1)], dtype=float)
    pos = corners * (0.3, 0.22) + rng.uniform(-0.03, 0.03, size=(4, 2))
    radius = 0.0762
    kin = kin_mod.MecanumDriveKinematics(*(geo.Translation2d(*map(float, p)) for p in pos))
    robot = cv.robot_from_wpilib_mecanum(*pos, radius)

    def positions(dist):
        wp = kin_mod.MecanumDriveWheelPositions()
        wp.frontLeft, wp.frontRight, wp.rearLeft, wp.rearRight = map(float, dist)
        return wp

    start, gyro0 = (1.0, 2.0, 0.5), 0.2
    distance = rng.uniform(-5, 5, size=4)  # encoders need not start at zero
    ref = kin_mod.MecanumDriveOdometry(
        kin,
        geo.Rotation2d(gyro0),
        positions(distance),
        geo.Pose2d(start[0], start[1], geo.Rotation2d(start[2])),
    )
    odo = Odometry.start(robot, start, gyro_angle=gyro0)
    gyro_reading, worst = gyro0, 0.0
    for _ in range(1000):
        d = robot.body_wheel_speeds(rng.normal(size=3) * (0.04, 0.04, 0.15))
        d = d + rng.normal(size=4) * 0.005  # slipping wheels
        distance = distance + cv.to_wpilib_wheel_speeds(d, radius)
        if gyro == "wheels":
            odo = odo.update(d)
            gyro_reading = odo.theta - odo.gyro_offset
        else:
            gyro_reading += float(rng.normal(0.0, 0.1))
            odo = odo.update(d, gyro_angle=gyro_reading)
        p = ref.update(geo.Rotation2d(gyro_reading), positions(distance))
        scale = max(abs(p.x), abs(p.y), 1.0)
        err = (
            max(abs(odo.x - p.x), abs(odo.y - p.y), abs(wrap(odo.theta - p.rotation().radians())))
            / scale
        )
        worst = max(worst, err)
    WORST[f"odometry ({gyro})"] = worst
    assert worst < ALGEBRA


def test_zz_report_worst_disagreement_with_wpimath(capsys):
    """Prints the worst relative pose disagreement with wpimath's odometry (run with -s)."""
    with capsys.disabled():
        for key, err in sorted(WORST.items()):
            print(f"\n  worst relative disagreement vs wpimath, {key}: {err:.3e}", end="")
        print()
    assert all(err < ALGEBRA for err in WORST.values())


# ============================================================================ bad inputs
FOUR = ROBOTS["four-mecanum"]


@pytest.mark.parametrize(
    "call, match",
    [
        (
            lambda: Odometry(FOUR).update([1.0, 2.0, 3.0]),
            r"wheel_angle_deltas has shape \(3,\): expected \(\.\.\., 4\), one entry per wheel",
        ),
        (
            lambda: Odometry(FOUR).update([1.0, 2.0, math.nan, 3.0]),
            r"wheel_angle_deltas = .*nan.*: entries must be finite",
        ),
        (
            lambda: Odometry(FOUR).update(np.zeros((2, 4))),
            r"wheel_angle_deltas has shape \(2, 4\): expected \(4,\); use odometry_step",
        ),
        (
            lambda: Odometry(FOUR).update([0.0] * 4, gyro_angle=math.inf),
            r"gyro_angle = inf: must be a finite number",
        ),
        (
            lambda: Odometry(FOUR).update([0.0] * 4, gyro_angle="north"),
            r"gyro_angle = 'north': must be a number",
        ),
        (lambda: Odometry(FOUR, (0.0, 0.0)), r"pose has shape \(2,\): expected \(\.\.\., 3\)"),
        (lambda: Odometry(FOUR, (0.0, math.nan, 0.0)), r"pose = .*nan.*: entries must be finite"),
        (lambda: Odometry("robot"), r"robot = 'robot': must be an omnikin\.Robot"),
        (lambda: Odometry.start(FOUR, gyro_angle=math.nan), r"gyro_angle = nan: must be a finite"),
        (
            lambda: Odometry(FOUR, residual=(0.0,) * 3),
            r"residual has shape \(3,\): expected \(\.\.\., 4\)",
        ),
        (
            lambda: odometry_step(FOUR, (0.0, 0.0, 0.0), [0.0] * 4, heading=math.nan),
            r"heading = nan: must be finite",
        ),
        (
            lambda: odometry_step(FOUR, (0.0, 0.0, 0.0, 0.0), [0.0] * 4),
            r"pose has shape \(4,\): expected \(\.\.\., 3\)",
        ),
    ],
    ids=[
        "deltas-short",
        "deltas-nan",
        "deltas-batch",
        "gyro-inf",
        "gyro-str",
        "pose-short",
        "pose-nan",
        "not-a-robot",
        "start-gyro-nan",
        "residual-length",
        "heading-nan",
        "step-pose-long",
    ],
)
def test_bad_inputs_raise_geometry_error(call, match):
    with pytest.raises(GeometryError, match=match) as info:
        call()
    assert isinstance(info.value, ValueError)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("heading", ["x", True, float("nan")], ids=["text", "bool", "nan"])
def test_odometry_step_refuses_a_heading_that_is_not_an_angle(heading):
    from omnikin.kinematics.odometry import odometry_step

    with pytest.raises(
        GeometryError, match=r"heading = .*: must be (an angle in radians|finite \(radians\))"
    ):
        odometry_step(presets.four_mecanum(), (0.0, 0.0, 0.0), [0.1, 0.1, 0.1, 0.1], heading)
