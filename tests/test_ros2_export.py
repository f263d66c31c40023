"""ros2_control export and import.

The exported parameters are checked against the controllers' own inverse kinematics, written out
here from ros2_controllers (omni: ω_i = (sin θ_i·v_x − cos θ_i·v_y − R·ω)/r with
θ_i = wheel_offset + 2πi/n; mecanum: ω_FL = (v_x − v_y − kω)/r, ω_FR = (v_x + v_y + kω)/r,
ω_RR = (v_x − v_y + kω)/r, ω_RL = (v_x + v_y − kω)/r), and against omnikin's adapters
``conventions.robot_from_ros2_omni`` / ``robot_from_ros2_mecanum``: for every body twist the
controller's command of each joint equals the robot's wheel speed (negated for flipped wheels)
to 1e-12.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin import (
    ConfigError,
    GeometryError,
    OmnikinWarning,
    Robot,
    RollerPatternWarning,
    Wheel,
    load_robot,
    presets,
)
from omnikin.interop.conventions import (
    reverse_drive_directions,
    robot_from_ros2_mecanum,
    robot_from_ros2_omni,
    robot_from_wpilib_mecanum,
    to_ros2_mecanum_order,
)
from omnikin.files import parse_yaml
from omnikin.interop import (
    NotExpressibleError,
    read_ros2_parameters,
    read_urdf,
    ros2_conditions,
    to_ros2_control,
)

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).resolve().parent / "data"
EXAMPLES = ROOT / "examples" / "robots"
DEMO_JOINTS = [
    "front_left_wheel_joint",
    "rear_left_wheel_joint",
    "rear_right_wheel_joint",
    "front_right_wheel_joint",
]
TWISTS = np.random.default_rng(14).uniform(-2.0, 2.0, (50, 3))


def omni_commands(params: dict, twist) -> dict:
    """ros2 omni_wheel_drive_controller's joint commands [rad/s] by joint name."""
    names = params["wheel_names"]
    n = len(names)
    vx, vy, w = twist
    return {
        name: (math.sin(t) * vx - math.cos(t) * vy - params["robot_radius"] * w)
        / params["wheel_radius"]
        for name, t in zip(names, params["wheel_offset"] + 2 * math.pi * np.arange(n) / n)
    }


def mecanum_commands(params: dict, twist) -> dict:
    """ros2 mecanum_drive_controller's joint commands [rad/s] by joint name."""
    k = params["kinematics"]["sum_of_robot_center_projection_on_X_Y_axis"]
    r = params["kinematics"]["wheels_radius"]
    vx, vy, w = twist
    rows = {
        "front_left": vx - vy - k * w,
        "front_right": vx + vy + k * w,
        "rear_right": vx - vy + k * w,
        "rear_left": vx + vy - k * w,
    }
    return {params[f"{c}_wheel_command_joint_name"]: v / r for c, v in rows.items()}


def assert_controller_matches(robot: Robot, ctrl, joint_names) -> None:
    """Each joint's controller command = the robot's wheel speed (sign-flipped if flipped)."""
    commands = omni_commands if ctrl.kind == "omni" else mecanum_commands
    params = parse_yaml(ctrl.to_yaml())[ctrl.controller_name]["ros__parameters"]
    for twist in TWISTS:
        u = robot.body_wheel_speeds(twist)
        got = commands(params, twist)
        for i, name in enumerate(joint_names):
            sign = -1.0 if i in ctrl.flipped else 1.0
            assert got[name] == pytest.approx(sign * u[i], rel=1e-12, abs=1e-12), name


# ------------------------------------------------------------------------------------ export
def test_four_mecanum_exports_k_and_the_corner_joints():
    robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
    ctrl = to_ros2_control(robot)
    assert ctrl.kind == "mecanum" and ctrl.type == "mecanum_drive_controller/MecanumDriveController"
    kin = ctrl.parameters["kinematics"]
    assert kin["sum_of_robot_center_projection_on_X_Y_axis"] == pytest.approx(0.35, abs=1e-15)
    assert kin["wheels_radius"] == 0.05
    assert ctrl.joint_names == (
        "front_left_wheel_joint",
        "front_right_wheel_joint",
        "rear_right_wheel_joint",
        "rear_left_wheel_joint",
    )
    assert ctrl.wheel_order == (0, 3, 2, 1) and ctrl.flipped == ()
    names = [f"{c}_wheel_joint" for c in ("front_left", "rear_left", "rear_right", "front_right")]
    assert_controller_matches(robot, ctrl, names)


def test_mecanum_export_agrees_with_the_conventions_adapter():
    robot = presets.four_mecanum(l1=0.3, l2=0.2, radius=0.04)
    ctrl = to_ros2_control(robot)
    kin = ctrl.parameters["kinematics"]
    adapter = robot_from_ros2_mecanum(
        kin["sum_of_robot_center_projection_on_X_Y_axis"], kin["wheels_radius"]
    )
    for twist in TWISTS:
        np.testing.assert_allclose(
            to_ros2_mecanum_order(adapter.body_wheel_speeds(twist)),
            robot.body_wheel_speeds(twist)[list(ctrl.wheel_order)],
            rtol=1e-12,
            atol=1e-12,
        )


def test_urdf_demo_to_ros2_gives_k_of_the_demo():
    read = read_urdf(DATA / "urdf" / "mecanum_demo.urdf", DEMO_JOINTS, mecanum=True)
    ctrl = to_ros2_control(read.robot, joint_names=read.joint_names)
    assert ctrl.parameters["kinematics"][
        "sum_of_robot_center_projection_on_X_Y_axis"
    ] == pytest.approx(1.1, abs=1e-15)  # 0.6 + 0.5, not half of it
    assert ctrl.parameters["front_left_wheel_command_joint_name"] == "front_left_wheel_joint"
    assert_controller_matches(read.robot, ctrl, read.joint_names)


def test_omni_urdf_exports_without_flips():
    read = read_urdf(
        DATA / "urdf" / "omni_three.urdf",
        ["wheel_1_joint", "wheel_2_joint", "wheel_3_joint"],
        beta=0.0,
    )
    ctrl = to_ros2_control(read.robot, joint_names=read.joint_names)
    assert ctrl.kind == "omni" and ctrl.flipped == ()
    assert ctrl.parameters["wheel_offset"] == pytest.approx(math.pi / 2, abs=1e-15)
    assert ctrl.parameters["robot_radius"] == pytest.approx(0.2, abs=1e-15)
    assert ctrl.parameters["wheel_names"] == list(read.joint_names)
    assert not any("flip" in n for n in ctrl.notes())
    assert_controller_matches(read.robot, ctrl, read.joint_names)


def test_paper_omni_exports_and_says_every_axis_must_be_flipped():
    robot = presets.three_omni(l=0.5, radius=0.05)
    ctrl = to_ros2_control(robot)
    assert ctrl.flipped == (0, 1, 2)
    assert ctrl.parameters["wheel_offset"] == pytest.approx(math.pi / 3, abs=1e-15)
    assert "every wheel joint's axis must be flipped" in ctrl.notes()[0]
    assert "the paper's omni presets drive the other way round" in ctrl.notes()[0]
    assert "# NOTE: the spin sense differs" in ctrl.to_yaml()
    assert_controller_matches(robot, ctrl, ["wheel_1_joint", "wheel_2_joint", "wheel_3_joint"])
    # the flipped robot is the adapter's robot, wheel for wheel
    adapter = robot_from_ros2_omni(0.5, 0.05, 3, wheel_offset=math.pi / 3)
    np.testing.assert_allclose(
        reverse_drive_directions(robot).body_jacobian, adapter.body_jacobian, rtol=0, atol=1e-12
    )


def test_a_file_name_cannot_break_out_of_the_header_comment():
    ctrl = to_ros2_control(presets.three_omni(), source_name="x\nupdate_rate: 1\r\n.yaml")
    data = parse_yaml(ctrl.to_yaml())
    assert data["controller_manager"]["ros__parameters"]["update_rate"] == 100
    assert ctrl.to_yaml().splitlines()[0].endswith("from x update_rate: 1 .yaml")


def test_one_reversed_wheel_names_only_its_joint():
    base = robot_from_ros2_omni(0.3, 0.05, 4, wheel_offset=0.2)
    wheels = list(base.wheels)
    wheels[2] = Wheel(wheels[2].x, wheels[2].y, wheels[2].alpha + math.pi, 0.0, 0.05)
    robot = Robot(wheels, name="one-reversed")
    names = ["a_joint", "b_joint", "c_joint", "d_joint"]
    ctrl = to_ros2_control(robot, joint_names=names)
    assert ctrl.flipped == (2,)
    assert "the axes of the joints c_joint must be flipped" in ctrl.notes()[0]
    assert_controller_matches(robot, ctrl, names)


def test_wheels_listed_clockwise_are_put_in_counter_clockwise_order():
    base = robot_from_ros2_omni(0.3, 0.05, 5, wheel_offset=-1.0)
    order = [0, 4, 3, 2, 1]
    robot = Robot([base.wheels[i] for i in order])
    names = [f"j{i}" for i in range(5)]
    ctrl = to_ros2_control(robot, joint_names=names)
    assert ctrl.parameters["wheel_names"] == ["j0", "j4", "j3", "j2", "j1"]
    assert ctrl.parameters["wheel_offset"] == pytest.approx(-1.0, abs=1e-12)
    assert_controller_matches(robot, ctrl, names)


def test_mecanum_with_a_reversed_motor_is_flipped_not_refused():
    robot = presets.four_mecanum(0.2, 0.2, 0.05)
    wheels = list(robot.wheels)
    w = wheels[1]
    wheels[1] = Wheel(w.x, w.y, math.pi, w.beta, w.radius)  # same rollers, joint turned round
    robot = Robot(wheels)
    ctrl = to_ros2_control(robot)
    assert ctrl.flipped == (1,) and "rear_left_wheel_joint" in ctrl.notes()[0]
    assert_controller_matches(
        robot,
        ctrl,
        [f"{c}_wheel_joint" for c in ("front_left", "rear_left", "rear_right", "front_right")],
    )


@settings(max_examples=200)
@given(
    big_r=st.floats(0.05, 2.0),
    r=st.floats(0.01, 0.3),
    n=st.integers(3, 12),
    offset=st.floats(-math.pi, math.pi),
    reverse=st.booleans(),
)
def test_every_ros2_omni_robot_exports_to_itself(big_r, r, n, offset, reverse):
    robot = robot_from_ros2_omni(big_r, r, n, offset)
    if reverse:
        robot = reverse_drive_directions(robot)
    ctrl = to_ros2_control(robot)
    assert ctrl.kind == "omni"
    assert ctrl.flipped == (tuple(range(n)) if reverse else ())
    p = ctrl.parameters
    assert abs(math.remainder(p["wheel_offset"] - offset, 2 * math.pi)) < 1e-12
    assert p["robot_radius"] == pytest.approx(big_r, rel=1e-12)
    assert p["wheel_radius"] == pytest.approx(r, rel=1e-13)  # rounded (issue 27 item 10)
    back = read_ros2_parameters(parse_yaml(ctrl.to_yaml())).robot
    sign = -1.0 if reverse else 1.0
    np.testing.assert_allclose(
        sign * robot.body_jacobian,
        back.body_jacobian,
        rtol=0,
        atol=1e-12 * np.abs(robot.body_jacobian).max(),
    )


@settings(max_examples=200)
@given(
    l1=st.floats(0.05, 1.0),
    l2=st.floats(0.05, 1.0),
    r=st.floats(0.01, 0.3),
    order=st.permutations(range(4)),
)
def test_every_paper_mecanum_robot_exports_to_itself(l1, l2, r, order):
    paper = presets.four_mecanum(l1, l2, r)
    robot = Robot([paper.wheels[i] for i in order])
    ctrl = to_ros2_control(robot)
    assert ctrl.kind == "mecanum" and ctrl.flipped == ()
    kin = ctrl.parameters["kinematics"]
    assert kin["sum_of_robot_center_projection_on_X_Y_axis"] == pytest.approx(l1 + l2, rel=1e-15)
    names = [f"{c}_wheel_joint" for c in ("front_left", "rear_left", "rear_right", "front_right")]
    assert_controller_matches(robot, ctrl, [names[i] for i in order])
    back = read_ros2_parameters(parse_yaml(ctrl.to_yaml()))
    np.testing.assert_allclose(
        back.robot.body_jacobian,
        paper.body_jacobian,
        rtol=0,
        atol=1e-12 * np.abs(paper.body_jacobian).max(),
    )
    assert back.joint_names == tuple(names)


def test_a_layout_within_the_tolerance_exports():
    """Angles off by 5e-10 rad (within the 1e-9 of the conditions) on a small robot."""
    base = robot_from_ros2_omni(0.05, 0.01, 3, 0.0)
    wheels = []
    for i, w in enumerate(base.wheels):
        t = math.atan2(w.y, w.x) + 5e-10 * (i == 1)
        wheels.append(Wheel(0.05 * math.cos(t), 0.05 * math.sin(t), t - math.pi / 2, 0.0, 0.01))
    ctrl = to_ros2_control(Robot(wheels))
    assert ctrl.kind == "omni" and ctrl.flipped == ()


# ------------------------------------------------------------------------------------ refusals
def _asymmetric_mecanum():
    return robot_from_wpilib_mecanum((0.3, 0.2), (0.3, -0.2), (-0.25, 0.2), (-0.25, -0.2), 0.05)


def _mirrored_mecanum():
    """The O pattern (every roller mirrored): omnikin warns that it looks like a mistake."""
    r = presets.four_mecanum()
    with pytest.warns(RollerPatternWarning, match="rollers look the wrong way round"):
        return Robot([Wheel(w.x, w.y, w.alpha, -w.beta, w.radius) for w in r.wheels])


def _two_radii_mecanum():
    r = presets.four_mecanum()
    return Robot(
        [Wheel(w.x, w.y, w.alpha, w.beta, 0.05 + 0.01 * (i == 0)) for i, w in enumerate(r.wheels)]
    )


@pytest.mark.parametrize(
    "robot, messages",
    [
        (
            presets.six_omni(),
            [
                r"omni_wheel_drive_controller: the wheels are not equally spaced by "
                r"360/6 = 60 deg \(gaps 90, 45, 45, 45, 45, 90 deg",
                r"nor by mecanum_drive_controller: it has 6 wheels",
            ],
        ),
        (
            _asymmetric_mecanum(),
            [
                r"\|x\| \+ \|y\| differs between the wheels \(0.5, 0.45, 0.45, "
                r"0.5 m\): the controller has one sum_of_robot_center_projection"
            ],
        ),
        (
            _mirrored_mecanum(),
            [
                r"W1 \(front-left\) has its rollers mirrored: the X pattern needs "
                r"beta = -45 deg there"
            ],
        ),
        (
            _two_radii_mecanum(),
            [
                r"mecanum_drive_controller: the radii differ \(0.06, 0.05, 0.05, "
                r"0.05 m\): the controller has one wheel radius"
            ],
        ),
        (
            load_robot(EXAMPLES / "mixed_hybrid.yaml"),
            [
                r"W1, W4 have rollers at beta != 0",
                r"W2, W3 drive at alpha = 90, 90 deg \(along the "
                r"body x axis",
            ],
        ),
        (
            load_robot(EXAMPLES / "five_omni_irregular.yaml"),
            [
                r"the wheels are not on one circle about the body origin",
                r"do not drive along the "
                r"tangent of the circle",
            ],
        ),
    ],
    ids=["six-omni", "unequal-k", "mirrored-rollers", "two-radii", "hybrid", "irregular"],
)
def test_robots_ros2_cannot_express_are_refused_naming_each_condition(robot, messages):
    with pytest.raises(
        NotExpressibleError,
        match=r"cannot be expressed by "
        r"omni_wheel_drive_controller: ",
    ) as info:
        to_ros2_control(robot)
    for message in messages:
        assert __import__("re").search(message, str(info.value)), message
    assert isinstance(info.value, GeometryError) and info.value.conditions
    assert list(info.value.conditions) == ros2_conditions(robot, "omni") + ros2_conditions(
        robot, "mecanum"
    )


def test_asking_for_one_controller_lists_only_its_conditions():
    with pytest.raises(
        NotExpressibleError,
        match=r"^four-mecanum cannot be expressed by "
        r"omni_wheel_drive_controller: W1, W2, W3, W4 "
        r"have rollers at beta != 0 .*deg\)$",
    ):
        to_ros2_control(presets.four_mecanum(), kind="omni")
    with pytest.raises(
        NotExpressibleError,
        match=r"three-omni cannot be expressed by "
        r"mecanum_drive_controller: it has 3 wheels",
    ):
        to_ros2_control(presets.three_omni(), kind="mecanum")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"kind": "swerve"}, r"kind = 'swerve': must be 'auto', 'omni' or 'mecanum'"),
        ({"joint_names": ["a", "b"]}, r"joint_names = \['a', 'b'\]: expected 3 joint names"),
        ({"joint_names": ["a", "a", "b"]}, r"a joint name is repeated"),
        ({"joint_names": 3}, r"joint_names = 3: expected 3 joint names"),
        ({"update_rate": 0}, r"update_rate = 0: must be an integer > 0"),
        ({"update_rate": 99.5}, r"update_rate = 99.5: must be an integer > 0"),
        (
            {"controller_name": "my controller"},
            r"controller_name = 'my controller': must be a ROS "
            r"name",
        ),
    ],
    ids=[
        "kind",
        "names-length",
        "names-repeated",
        "names-not-a-list",
        "rate-zero",
        "rate-float",
        "name",
    ],
)
def test_bad_export_arguments(kwargs, message):
    with pytest.raises(GeometryError, match=message):
        to_ros2_control(presets.three_omni(), **kwargs)


# ------------------------------------------------------------------------------------ import
def test_import_the_omni_test_configuration_warns_about_undeclared_parameters():
    with pytest.warns(
        OmnikinWarning,
        match=r"omni_base: ignored parameters that omni_base does "
        r"not declare: pose_covariance_diagonal, "
        r"publish_limited_velocity",
    ):
        read = read_ros2_parameters(DATA / "ros2" / "omni_wheel_drive_controller.yaml")
    assert read.kind == "omni" and read.controller_name == "omni_base"
    assert read.joint_names == (
        "front_wheel_joint",
        "left_wheel_joint",
        "back_wheel_joint",
        "right_wheel_joint",
    )
    np.testing.assert_allclose(
        read.robot.body_jacobian, robot_from_ros2_omni(0.2, 0.02, 4, 0.0).body_jacobian, atol=0
    )


def test_import_the_mecanum_file_gives_the_demo_robots_kinematics():
    read = read_ros2_parameters(DATA / "ros2" / "mecanum_drive_controller.yaml")
    assert read.kind == "mecanum" and read.joint_names == tuple(DEMO_JOINTS)
    demo = read_urdf(DATA / "urdf" / "mecanum_demo.urdf", DEMO_JOINTS, mecanum=True).robot
    np.testing.assert_allclose(read.robot.body_jacobian, demo.body_jacobian, rtol=0, atol=1e-15)


def test_export_then_import_round_trips_the_kinematics(tmp_path):
    robot = presets.four_mecanum(l1=0.3, l2=0.2, radius=0.04)
    path = tmp_path / "params.yaml"
    path.write_text(to_ros2_control(robot).to_yaml())
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # our own export: nothing ignored
        back = read_ros2_parameters(path)
    np.testing.assert_allclose(back.robot.body_jacobian, robot.body_jacobian, rtol=0, atol=1e-12)


def _params(kind: str, **changes) -> dict:
    ctrl = to_ros2_control(presets.three_omni() if kind == "omni" else presets.four_mecanum())
    data = parse_yaml(ctrl.to_yaml())
    params = data[ctrl.controller_name]["ros__parameters"]
    for key, value in changes.items():
        if value is None:
            params.pop(key)
        else:
            params[key] = value
    return data


@pytest.mark.parametrize(
    "data, message",
    [
        (
            _params("omni", wheel_radius=None),
            r"omni_wheel_drive_controller.ros__parameters: "
            r"missing required key 'wheel_radius'",
        ),
        (
            _params("omni", robot_radius=-0.2),
            r"omni_wheel_drive_controller.ros__parameters."
            r"robot_radius = -0.2: must be > 0",
        ),
        (
            _params("omni", wheel_names=["a", "b"]),
            r"wheel_names = a list of 2 entries: must have at "
            r"least 3 entries",
        ),
        (_params("omni", wheel_names=["a", "b", "a"]), r"wheel_names: a joint name is repeated"),
        (
            _params("omni", wheel_offset="0"),
            r"wheel_offset = a string of 1 character: must be a "
            r"number",
        ),
        (
            _params("mecanum", kinematics={"wheels_radius": 0.05}),
            r"kinematics: missing required key 'sum_of_robot_center_projection_on_X_Y_axis'",
        ),
        (
            _params(
                "mecanum",
                kinematics={
                    "wheels_radius": 0.05,
                    "sum_of_robot_center_projection_on_X_Y_axis": 0.35,
                    "base_frame_offset": {"x": 0.1},
                },
            ),
            r"kinematics.base_frame_offset: a non-zero base frame offset is not modelled",
        ),
        (
            _params("mecanum", front_left_wheel_command_joint_name=None),
            r"missing required key 'front_left_wheel_command_joint_name'",
        ),
        (
            {"a": {"ros__parameters": {"x": 1}}},
            r"expected one omni_wheel_drive_controller or "
            r"mecanum_drive_controller block .*; found none",
        ),
    ],
    ids=[
        "no-wheel-radius",
        "negative-radius",
        "two-wheels",
        "repeated",
        "offset-text",
        "no-k",
        "offset",
        "no-fl",
        "no-controller",
    ],
)
def test_bad_parameter_files(data, message):
    with pytest.raises(ConfigError, match=message):
        read_ros2_parameters(data)


def test_two_controllers_need_a_name():
    data = _params("omni")
    data.update({k: v for k, v in _params("mecanum").items() if k != "controller_manager"})
    with pytest.raises(
        ConfigError,
        match=r"found omni_wheel_drive_controller, "
        r"mecanum_drive_controller",
    ):
        read_ros2_parameters(data)
    assert read_ros2_parameters(data, controller="mecanum_drive_controller").kind == "mecanum"
    with pytest.raises(ConfigError, match=r"no controller 'diff' with ros__parameters"):
        read_ros2_parameters(data, controller="diff")


def test_a_declared_type_of_another_controller_is_refused():
    data = _params("omni")
    data["controller_manager"]["ros__parameters"]["omni_wheel_drive_controller"]["type"] = (
        "diff_drive_controller/DiffDriveController"
    )
    with pytest.raises(
        ConfigError,
        match=r"type 'diff_drive_controller/DiffDriveController' is "
        r"neither",
    ):
        read_ros2_parameters(data, controller="omni_wheel_drive_controller")


def test_a_list_is_not_a_parameter_file(tmp_path):
    path = tmp_path / "list.yaml"
    path.write_text("- 1\n- 2\n")
    with pytest.raises(ConfigError, match=r"list\.yaml: must be a ros2 parameter file"):
        read_ros2_parameters(path)


def test_parameter_file_is_read_strictly(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("a: &x {ros__parameters: {}}\nb: *x\n")
    with pytest.raises(
        ConfigError,
        match=r"p\.yaml: line 2, column 4: aliases \(\*x\) are not "
        r"accepted",
    ):
        read_ros2_parameters(path)
