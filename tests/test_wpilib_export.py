"""WPILib export, cross-checked against robotpy-wpimath's ``MecanumDriveKinematics``: the
kinematics built from the exported module positions (as data, from the generated Python snippet
and from the numbers in the Java snippet) give wheel surface speeds equal to omnikin's wheel spin
times the exported m/s-per-rad/s factors, to 1e-12."""

from __future__ import annotations

import json
import math
import re
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import GeometryError, Robot, RollerPatternWarning, Wheel, presets
from omnikin.interop.conventions import robot_from_wpilib_mecanum
from omnikin.interop import NotExpressibleError, to_wpilib_mecanum

wpimath = pytest.importorskip("wpimath")
from wpimath.geometry import Translation2d
from wpimath.kinematics import ChassisSpeeds, MecanumDriveKinematics

ORDER = ("front_left", "front_right", "rear_left", "rear_right")
TWISTS = np.random.default_rng(7).uniform(-3.0, 3.0, (40, 3))


def _wpilib_speeds(kinematics, twist) -> np.ndarray:
    s = kinematics.toWheelSpeeds(ChassisSpeeds(*map(float, twist)))
    return np.array([s.frontLeft, s.frontRight, s.rearLeft, s.rearRight])


def _check(robot: Robot, kinematics, form) -> None:
    for twist in TWISTS:
        ours = form.surface_speeds(robot.body_wheel_speeds(twist))
        np.testing.assert_allclose(_wpilib_speeds(kinematics, twist), ours, rtol=1e-12, atol=1e-12)


def _kinematics(form) -> MecanumDriveKinematics:
    return MecanumDriveKinematics(*(Translation2d(*form.positions[c]) for c in ORDER))


def test_paper_robot_matches_wpimath():
    robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
    form = to_wpilib_mecanum(robot)
    assert form.order == ORDER
    assert form.robot_wheel == {"front_left": 0, "front_right": 3, "rear_left": 1, "rear_right": 2}
    assert form.positions["rear_left"] == (-0.25, 0.1)
    _check(robot, _kinematics(form), form)


@settings(max_examples=60)
@given(
    corners=st.tuples(*[st.tuples(st.floats(0.05, 1.0), st.floats(0.05, 1.0))] * 4),
    radii=st.tuples(*[st.floats(0.02, 0.2)] * 4),
    flip=st.tuples(*[st.booleans()] * 4),
)
def test_any_x_pattern_layout_matches_wpimath(corners, radii, flip):
    """Any four positions (one per corner), per-wheel radii, any wheel turned round (α = 180°)."""
    signs = {
        "front_left": (1, 1),
        "rear_left": (-1, 1),
        "rear_right": (-1, -1),
        "front_right": (1, -1),
    }
    paper = robot_from_wpilib_mecanum(
        *[(sx * c[0], sy * c[1]) for c, (sx, sy) in zip(corners, [signs[k] for k in ORDER])], 1.0
    )
    wheels = [
        Wheel(w.x, w.y, math.pi if f else 0.0, w.beta, r)
        for w, r, f in zip(paper.wheels, radii, flip)
    ]
    with warnings.catch_warnings():  # long, narrow X layouts are better conditioned as O:
        warnings.simplefilter("ignore", RollerPatternWarning)  # still WPILib's X pattern
        robot = Robot(wheels)
    form = to_wpilib_mecanum(robot)
    assert sorted(i for c, i in form.robot_wheel.items() if form.sign[c] < 0) == [
        i for i, f in enumerate(flip) if f
    ]
    _check(robot, _kinematics(form), form)
    u = robot.body_wheel_speeds(TWISTS[0])
    np.testing.assert_allclose(form.wheel_speeds(form.surface_speeds(u)), u, rtol=1e-14)


def test_python_snippet_runs_and_matches():
    robot = presets.four_mecanum(l1=0.3, l2=0.2, radius=0.04)
    form = to_wpilib_mecanum(robot)
    namespace: dict = {}
    exec(compile(form.to_python(), "snippet", "exec"), namespace)
    np.testing.assert_array_equal(
        namespace["METERS_PER_RADIAN"], form.meters_per_second_per_radian_per_second()
    )
    for twist in TWISTS:
        u = robot.body_wheel_speeds(twist)
        idx = [form.robot_wheel[c] for c in ORDER]
        np.testing.assert_allclose(
            _wpilib_speeds(namespace["KINEMATICS"], twist),
            u[idx] * np.array(namespace["METERS_PER_RADIAN"]),
            rtol=1e-12,
            atol=1e-12,
        )


def test_java_snippet_holds_the_exact_positions():
    robot = presets.four_mecanum(l1=0.1 + 0.2, l2=1 / 3, radius=0.05)
    java = to_wpilib_mecanum(robot).to_java()
    found = dict(re.findall(r"k(\w+)Location = new Translation2d\(([^)]*)\)", java))
    positions = {k: tuple(float(v) for v in text.split(",")) for k, text in found.items()}
    # written rounded to 1e-14 of the robot's size (issue 27 item 10): 0.1 + 0.2 is 0.3
    expected = {
        "FrontLeft": (0.3, 1 / 3),
        "FrontRight": (0.3, -1 / 3),
        "RearLeft": (-0.3, 1 / 3),
        "RearRight": (-0.3, -1 / 3),
    }
    assert positions.keys() == expected.keys()
    for k, (x, y) in expected.items():
        assert positions[k][0] == x and abs(positions[k][1] - y) <= 1e-14 / 3
    assert (
        "new MecanumDriveKinematics(kFrontLeftLocation, kFrontRightLocation, "
        "kRearLeftLocation, kRearRightLocation)" in java
    )
    assert "kRearRightMetersPerRadian = 0.05;" in java


def test_json_form():
    form = to_wpilib_mecanum(presets.four_mecanum(0.25, 0.1, 0.05))
    data = json.loads(form.to_json())
    assert data["order"] == list(ORDER)
    assert data["positions_m"]["front_right"] == [0.25, -0.1]
    assert data["robot_wheel"] == {
        "front_left": "W1",
        "front_right": "W4",
        "rear_left": "W2",
        "rear_right": "W3",
    }
    assert data["wheel_radius_m"]["rear_left"] == 0.05 and data["spin_sign"]["rear_left"] == 1
    assert "m/s" in data["conversion"]


def _no_rear():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RollerPatternWarning)
        return Robot(
            [
                Wheel(abs(w.x) + (0.3 if w.x < 0 else 0.0), w.y, w.alpha, w.beta, w.radius)
                for w in presets.four_mecanum().wheels
            ],
            name="no-rear",
        )


def _mirrored():
    """The O pattern (every roller mirrored): omnikin warns that it looks like a mistake."""
    with pytest.warns(RollerPatternWarning, match="rollers look the wrong way round"):
        return Robot(
            [Wheel(w.x, w.y, w.alpha, -w.beta, w.radius) for w in presets.four_mecanum().wheels],
            name="mirrored",
        )


@pytest.mark.parametrize(
    "robot, message",
    [
        (
            presets.three_omni(),
            r"three-omni cannot be expressed by WPILib's MecanumDriveKinematics: "
            r"it has 3 wheels",
        ),
        (_mirrored(), r"W1 \(front-left\) has its rollers mirrored"),
        (
            Robot(
                [
                    Wheel(w.x, w.y, math.pi / 2 if i == 0 else 0.0, w.beta, w.radius)
                    for i, w in enumerate(presets.four_mecanum().wheels)
                ],
                name="sideways",
            ),
            r"W1 drives at alpha = 90 deg \(along the body x axis",
        ),
        (
            Robot(
                [
                    Wheel(w.x, w.y, w.alpha, 0.5 * w.beta, w.radius)
                    for w in presets.four_mecanum().wheels
                ],
                name="shallow",
            ),
            r"W1, W2, W3, W4: rollers at beta = -22.5, 22.5, -22.5, 22.5 deg \(45 deg",
        ),
        (_no_rear(), r"no-rear cannot be expressed .*: the wheels are not one per corner"),
    ],
    ids=["omni", "mirrored", "sideways", "shallow-rollers", "two-per-corner"],
)
def test_robots_wpilib_cannot_express(robot, message):
    with pytest.raises(NotExpressibleError, match=message):
        to_wpilib_mecanum(robot)


def test_bad_speed_shapes():
    form = to_wpilib_mecanum(presets.four_mecanum())
    with pytest.raises(
        GeometryError,
        match=r"wheel_speeds has shape \(3,\): expected "
        r"\(\.\.\., 4\)",
    ):
        form.surface_speeds([1.0, 2.0, 3.0])
    with pytest.raises(GeometryError, match=r"surface_speeds has shape \(5,\)"):
        form.wheel_speeds([1.0] * 5)
