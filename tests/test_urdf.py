"""URDF import: the gz_ros2_control-style mecanum demo, an omni robot built through a chain of
fixed joints, its xacro twin, joint-origin composition against scipy's rotations, the robot file
round trip, and every refusal (hostile XML, a missing or unconnected joint, no radius, ...)."""

from __future__ import annotations

import math
import re
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from omnikin import ConfigError, GeometryError, OmnikinWarning, load_robot, presets
from omnikin.interop.conventions import robot_from_ros2_omni
from omnikin.interop import (
    read_urdf,
    robot_from_urdf,
    robot_to_yaml,
    wheel_joint_names,
    write_robot_yaml,
)
from omnikin.interop.urdf import MAX_URDF_BYTES

from strategies import robots

DATA = Path(__file__).resolve().parent / "data" / "urdf"
DEMO = DATA / "mecanum_demo.urdf"
DEMO_XACRO = DATA / "mecanum_demo.urdf.xacro"
OMNI = DATA / "omni_three.urdf"
#: the paper's order W1..W4 = front-left, rear-left, rear-right, front-right
DEMO_JOINTS = [
    "front_left_wheel_joint",
    "rear_left_wheel_joint",
    "rear_right_wheel_joint",
    "front_right_wheel_joint",
]
OMNI_JOINTS = ["wheel_1_joint", "wheel_2_joint", "wheel_3_joint"]


# ------------------------------------------------------------------------------- the demos
def test_mecanum_demo_is_the_papers_four_mecanum_robot():
    read = read_urdf(DEMO, DEMO_JOINTS, mecanum=True)
    # the demo: wheels at (±0.6, ±0.5), spin axis +y (roll -pi/2 of z), spheres of 0.3 m
    assert read.robot == presets.four_mecanum(l1=0.6, l2=0.5, radius=0.3)
    assert read.robot.name == "mecanum_demo" and read.base_link == "base_link"
    assert not read.xacro
    for w in read.wheels:
        assert w.radius_source == "collision sphere"
        np.testing.assert_allclose(w.axis, (0.0, 1.0, 0.0), atol=1e-15)
        assert w.position[2] == pytest.approx(0.3, abs=1e-15)
    assert "X pattern" in read.beta_source


def test_the_gazebo_friction_directions_agree_with_the_x_pattern():
    """The demo's mecanum exists only as friction: full grip along fdir1, none across it.  The
    rollers' free-sliding direction of the X pattern (the wheel's y axis turned by beta) must be
    perpendicular to each wheel's fdir1."""
    fdir1 = {
        "front_left": (1, -1),
        "front_right": (1, 1),
        "rear_left": (1, 1),
        "rear_right": (1, -1),
    }
    read = read_urdf(DEMO, DEMO_JOINTS, mecanum=True)
    for joint, w in zip(DEMO_JOINTS, read.robot.wheels):
        slide = (math.cos(w.alpha + math.pi / 2 + w.beta), math.sin(w.alpha + math.pi / 2 + w.beta))
        grip = np.array(fdir1[joint.removesuffix("_wheel_joint")], dtype=float)
        assert abs(np.dot(slide, grip)) < 1e-15, joint


def test_gazebo_friction_gives_the_same_beta_and_no_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read = read_urdf(DEMO, DEMO_JOINTS, mecanum=True)
    assert [w.friction_beta for w in read.wheels] == [w.beta for w in read.wheels]


def test_rollers_given_the_wrong_way_round_warn():
    with pytest.warns(
        OmnikinWarning,
        match=r"mecanum_demo\.urdf: the <gazebo> friction of the "
        r"wheels .* front_left_wheel_joint \(beta 45 deg, "
        r"friction -45 deg\); are the rollers the wrong way "
        r"round\?$",
    ):
        read_urdf(DEMO, DEMO_JOINTS, beta=[math.pi / 4, math.pi / 4, -math.pi / 4, math.pi / 4])


def test_fdir1_in_the_wheel_links_frame():
    # roll -pi/2 maps the link's (1, 0, -1) onto base_link's (1, -1, 0)
    text = DEMO.read_text().replace(
        '<fdir1 gz:expressed_in="base_link">1 -1 0</fdir1>', '<fdir1>1 0 -1</fdir1>', 1
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        read = read_urdf(text, DEMO_JOINTS, mecanum=True)
    assert read.wheels[0].friction_beta == pytest.approx(-math.pi / 4, abs=1e-15)
    no_grip = text.replace("<mu2>0.0</mu2>", "<mu2>1.0</mu2>")
    assert {w.friction_beta for w in read_urdf(no_grip, DEMO_JOINTS, mecanum=True).wheels} == {None}


def test_empty_mu2_implies_no_roller_angle():
    # an empty <mu2/> is read like a mu2 that is not a number: no friction_beta (was a TypeError)
    text = DEMO.read_text().replace("<mu2>0.0</mu2>", "<mu2></mu2>")
    assert {w.friction_beta for w in read_urdf(text, DEMO_JOINTS, mecanum=True).wheels} == {None}


def test_wheel_joint_candidates_in_file_order():
    assert wheel_joint_names(OMNI) == [
        "wheel_1_joint",
        "wheel_2_joint",
        "wheel_3_joint",
        "lidar_joint",
    ]


def test_wheel_order_follows_the_joints_given():
    order = [3, 0, 2, 1]
    robot = robot_from_urdf(DEMO, [DEMO_JOINTS[i] for i in order], mecanum=True)
    paper = presets.four_mecanum(l1=0.6, l2=0.5, radius=0.3)
    assert robot.wheels == tuple(paper.wheels[i] for i in order)


def test_xacro_twin_expands_to_the_same_robot():
    read = read_urdf(DEMO_XACRO, DEMO_JOINTS, mecanum=True)
    assert read.xacro
    assert read.robot == robot_from_urdf(DEMO, DEMO_JOINTS, mecanum=True)


def test_xacro_include_through_find_is_refused_even_trusted(tmp_path):
    path = tmp_path / "inc.urdf.xacro"
    path.write_text(
        '<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<xacro:include filename="$(find my_robot_description)/urdf/wheels.xacro"/>'
        '<link name="base_link"/></robot>'
    )
    with pytest.raises(
        ConfigError,
        match=r"inc\.urdf\.xacro: xacro: <xacro:include>: refused: "
        r"an include through \$\(find \.\.\.\): omnikin never "
        r"resolves ROS packages",
    ):
        read_urdf(path, DEMO_JOINTS, mecanum=True, trust=True)


def test_xacro_includes_relative_to_the_file(tmp_path):
    (tmp_path / "robot.urdf.xacro").write_text(
        '<robot name="inc" xmlns:xacro="http://www.ros.org/wiki/xacro">'
        '<xacro:include filename="parts/demo.xacro"/></robot>'
    )
    (tmp_path / "parts").mkdir()
    body = DEMO_XACRO.read_text().split("<robot", 1)[1].split(">", 1)[1].rsplit("</robot>", 1)[0]
    body = re.sub(r"<gazebo>.*?</gazebo>", "", body, flags=re.S)  # no $(find) in the include
    (tmp_path / "parts" / "demo.xacro").write_text(
        f'<robot xmlns:xacro="http://www.ros.org/wiki/xacro">{body}</robot>'
    )
    assert robot_from_urdf(
        tmp_path / "robot.urdf.xacro", DEMO_JOINTS, mecanum=True, trust=True
    ) == robot_from_urdf(DEMO, DEMO_JOINTS, mecanum=True)


def test_xacro_text_is_expanded_when_asked():
    text = DEMO_XACRO.read_text()
    assert robot_from_urdf(text, DEMO_JOINTS, mecanum=True, xacro=True) == robot_from_urdf(
        DEMO, DEMO_JOINTS, mecanum=True
    )
    with pytest.raises(
        ConfigError,
        match=r"<urdf>: has <xacro:\.\.\.> elements, but it is a URDF "
        r"file and xacro is not expanded in it \(pass "
        r"xacro=True if it is meant as xacro\)",
    ):
        robot_from_urdf(text, DEMO_JOINTS, mecanum=True)


def test_omni_robot_through_fixed_mounts_is_the_ros2_omni_layout():
    """Wheels 0.2 m out along mounts turned by 90, 210, 330 deg below a base_link that is itself
    4 cm above base_footprint; spin axes radial: the ros2 omni controller's wheels."""
    read = read_urdf(OMNI, OMNI_JOINTS, beta=0.0)
    reference = robot_from_ros2_omni(0.2, 0.03, 3, wheel_offset=math.pi / 2)
    np.testing.assert_allclose(
        read.robot.body_jacobian, reference.body_jacobian, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(read.robot.positions, reference.positions, rtol=0, atol=1e-15)
    assert [w.radius_source for w in read.wheels] == ["collision cylinder"] * 3
    assert [w.position[2] for w in read.wheels] == pytest.approx([-0.01] * 3, abs=1e-15)


def test_given_radius_wins_over_the_collision_geometry():
    robot = robot_from_urdf(OMNI, OMNI_JOINTS, beta=0.0, radius=[0.05, 0.06, 0.07])
    assert [w.radius for w in robot.wheels] == [0.05, 0.06, 0.07]
    read = read_urdf(OMNI, OMNI_JOINTS, beta=0.0, radius=0.04)
    assert {w.radius_source for w in read.wheels} == {"given"}


def test_text_with_a_byte_order_mark_is_text():
    text = "\ufeff" + OMNI.read_text()
    assert robot_from_urdf(text, OMNI_JOINTS, beta=0.0) == robot_from_urdf(
        OMNI, OMNI_JOINTS, beta=0.0
    )


def test_per_wheel_beta():
    beta = [0.0, math.radians(30), math.radians(-30)]
    robot = robot_from_urdf(OMNI, OMNI_JOINTS, beta=beta)
    assert [w.beta for w in robot.wheels] == beta


def test_base_footprint_as_base_link_keeps_the_same_plan_view():
    read = read_urdf(OMNI, OMNI_JOINTS, beta=0.0, base_link="base_footprint")
    assert read.robot == robot_from_urdf(OMNI, OMNI_JOINTS, beta=0.0)
    # base_link is 4 cm above the footprint, the wheel centres 1 cm below base_link: z = r
    assert [w.position[2] for w in read.wheels] == pytest.approx([0.03] * 3, abs=1e-15)


# ---------------------------------------------------------------------- composition property
def _urdf_chain(chain, wheel_xyz, wheel_rpy, axis) -> str:
    links = ['<link name="base_link"/>']
    joints = []
    parent = "base_link"
    for k, (xyz, rpy) in enumerate(chain):
        links.append(f'<link name="l{k}"/>')
        joints.append(
            f'<joint name="f{k}" type="fixed"><parent link="{parent}"/>'
            f'<child link="l{k}"/><origin xyz="{" ".join(map(repr, xyz))}" '
            f'rpy="{" ".join(map(repr, rpy))}"/></joint>'
        )
        parent = f"l{k}"
    for i, (x, y) in enumerate([(0.0, 0.0), (0.0, 0.5), (0.5, 0.0)]):
        name = "w" if i == 0 else f"aux{i}"
        p = parent if i == 0 else "base_link"
        xyz = wheel_xyz if i == 0 else (x - 0.7, y - 0.7, 0.0)
        rpy = wheel_rpy if i == 0 else (0.0, 0.0, 0.0)
        ax = axis if i == 0 else ((1.0, 0.0, 0.0) if i == 1 else (0.0, 1.0, 0.0))
        links.append(f'<link name="{name}_link"/>')
        joints.append(
            f'<joint name="{name}" type="continuous"><parent link="{p}"/>'
            f'<child link="{name}_link"/><origin xyz="{" ".join(map(repr, xyz))}" '
            f'rpy="{" ".join(map(repr, rpy))}"/>'
            f'<axis xyz="{" ".join(map(repr, ax))}"/></joint>'
        )
    return f'<robot name="chain">{"".join(links)}{"".join(joints)}</robot>'


_real = st.floats(-2.0, 2.0, allow_nan=False)
_angle = st.floats(-math.pi, math.pi, allow_nan=False)
_frame = st.tuples(st.tuples(_real, _real, _real), st.tuples(_angle, _angle, _angle))


@settings(max_examples=150)
@given(
    chain=st.lists(_frame, min_size=0, max_size=3),
    wheel=_frame,
    heading=st.floats(-math.pi, math.pi, allow_nan=False),
)
def test_joint_origins_compose_like_scipy_rotations(chain, wheel, heading):
    """Position = the composed origins (R = Rz·Ry·Rx, scipy's extrinsic 'xyz'); a wheel whose
    spin axis is turned into the horizontal direction h rolls along h × z."""
    rot = Rotation.identity()
    pos = np.zeros(3)
    for xyz, rpy in chain + [wheel]:
        pos = pos + rot.apply(xyz)
        rot = rot * Rotation.from_euler("xyz", rpy)
    h = np.array([math.cos(heading), math.sin(heading), 0.0])
    axis = rot.inv().apply(h)  # the joint-frame axis that points along h
    text = _urdf_chain(chain, wheel[0], wheel[1], tuple(float(a) for a in axis))
    read = read_urdf(text, ["w", "aux1", "aux2"], beta=0.0, radius=0.05)
    got = read.wheels[0]
    np.testing.assert_allclose(got.position, pos, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.axis, h, rtol=0, atol=1e-12)
    d = np.cross(h, [0.0, 0.0, 1.0])
    assert abs(math.remainder(got.alpha - math.atan2(d[1], d[0]), 2 * math.pi)) < 1e-12


@settings(max_examples=100)
@given(robot=robots())
def test_robot_file_written_loads_back(tmp_path_factory, robot):
    path = tmp_path_factory.mktemp("rt") / "robot.yaml"
    write_robot_yaml(robot, path, ["a comment", "another"])
    back = load_robot(path)
    for a, b in zip(robot.wheels, back.wheels):
        # rounded to 1e-14 of the robot's size (radius: of itself), issue 27 item 10
        size = max(max(abs(w.x), abs(w.y), w.radius) for w in robot.wheels)
        assert abs(a.x - b.x) <= 1e-14 * size and abs(a.y - b.y) <= 1e-14 * size
        assert abs(a.radius - b.radius) <= 1e-14 * a.radius
        assert abs(a.alpha - b.alpha) < 1e-12 and abs(a.beta - b.beta) < 1e-12
    assert back.name == robot.name


def test_robot_file_keeps_the_name_and_comments(tmp_path):
    robot = robot_from_urdf(DEMO, DEMO_JOINTS, mecanum=True)
    text = robot_to_yaml(robot, ["from the demo\nwith a newline"])
    assert text.splitlines()[0] == "# from the demo with a newline"
    write_robot_yaml(robot, tmp_path / "r.yaml")
    assert load_robot(tmp_path / "r.yaml").name == "mecanum_demo"


# ------------------------------------------------------------------------------------ refusals
def test_missing_joint_is_named_with_the_file(tmp_path):
    with pytest.raises(
        ConfigError,
        match=r"mecanum_demo\.urdf: joint 'front_left_wheel' not "
        r"found \(wheel-like joints in the file: front_left_",
    ):
        read_urdf(DEMO, ["front_left_wheel"] + DEMO_JOINTS[1:], mecanum=True)


def test_joint_not_connected_to_the_base_link():
    with pytest.raises(
        ConfigError,
        match=r"omni_three\.urdf: joint 'lidar_joint' is not connected "
        r"to the base link 'base_link' \(its chain of parents "
        r"ends at link 'base_footprint'\)",
    ):
        read_urdf(OMNI, ["wheel_1_joint", "wheel_2_joint", "lidar_joint"], beta=0.0, radius=0.03)


def test_vertical_spin_axis_is_not_a_wheel():
    with pytest.raises(
        ConfigError,
        match=r"joint 'lidar_joint': its spin axis in "
        r"'base_footprint' is \(0, 0, 1\), 90 deg out of the "
        r"floor",
    ):
        read_urdf(
            OMNI,
            ["wheel_1_joint", "wheel_2_joint", "lidar_joint"],
            beta=0.0,
            radius=0.03,
            base_link="base_footprint",
        )


def test_fixed_joint_is_not_a_wheel():
    with pytest.raises(
        ConfigError,
        match=r"joint 'mount_1_joint' is of type 'fixed'; a wheel "
        r"joint is continuous or revolute",
    ):
        read_urdf(OMNI, ["mount_1_joint", "wheel_2_joint", "wheel_3_joint"], beta=0.0)


def test_no_collision_geometry_asks_for_the_radius():
    text = OMNI.read_text().replace(
        '<cylinder radius="0.03" length="0.025"/>', '<mesh filename="wheel.stl"/>'
    )
    with pytest.raises(
        ConfigError,
        match=r"<urdf>: joint 'wheel_1_joint': its link 'wheel_1' has "
        r"no collision cylinder or centred sphere .* give the "
        r"radius",
    ):
        read_urdf(text, OMNI_JOINTS, beta=0.0)
    assert robot_from_urdf(text, OMNI_JOINTS, beta=0.0, radius=0.03).n_wheels == 3


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({}, r"the roller angle beta is not in URDF: give beta \(0 for omni wheels"),
        ({"beta": 0.0, "mecanum": True}, r"give beta or mecanum=True, not both"),
        ({"beta": [0.0, 0.0]}, r"beta has 2 values for 3 wheels"),
        ({"beta": "0"}, r"beta = '0': must be a number"),
        ({"beta": 0.0, "radius": -0.1}, r"radius = -0.1: must be a finite number > 0"),
        ({"beta": 0.0, "radius": [0.1, 0.1]}, r"radius has 2 values for 3 wheels"),
        ({"beta": 0.0, "base_link": "chassis"}, r"base link 'chassis' not found \(links: "),
    ],
    ids=[
        "no-beta",
        "both",
        "beta-length",
        "beta-text",
        "radius-negative",
        "radius-length",
        "base-missing",
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(ConfigError, match=message):
        read_urdf(OMNI, OMNI_JOINTS, **kwargs)


def test_mecanum_pattern_needs_wheels_driving_along_x():
    with pytest.raises(
        ConfigError,
        match=r"joint 'wheel_2_joint' drives at alpha = 120 deg; the "
        r"mecanum X pattern needs wheels that drive along the "
        r"body x axis",
    ):
        read_urdf(OMNI, ["wheel_2_joint", "wheel_1_joint", "wheel_3_joint"], mecanum=True)


def test_mecanum_pattern_needs_a_quadrant():
    text = DEMO.read_text().replace('xyz="0.6 0.5 0.3"', 'xyz="0.6 0 0.3"')
    with pytest.raises(
        ConfigError,
        match=r"joint 'front_left_wheel_joint' sits on an axis of "
        r"'base_link' \(x = 0.6, y = 0\): no quadrant",
    ):
        read_urdf(text, DEMO_JOINTS, mecanum=True)


def test_wheels_that_cannot_move_the_robot_are_a_geometry_error():
    with (
        pytest.warns(OmnikinWarning, match="friction"),
        pytest.raises(
            GeometryError,
            match=r"mecanum_demo\.urdf: wheels .*: robot is not "
            r"omnidirectional",
        ),
    ):
        read_urdf(DEMO, DEMO_JOINTS, beta=0.0)  # four omni wheels all driving along x


@pytest.mark.parametrize(
    "wheels, message",
    [
        (["wheel_1_joint", "wheel_2_joint"], r"2 wheel joints given; a robot needs at least 3"),
        (["wheel_1_joint", "wheel_1_joint", "wheel_2_joint"], r"a wheel joint is listed twice"),
        ("wheel_1_joint", r"wheels = 'wheel_1_joint': expected a list of joint names"),
    ],
    ids=["two", "repeated", "string"],
)
def test_bad_wheel_lists(wheels, message):
    with pytest.raises(ConfigError, match=message):
        read_urdf(OMNI, wheels, beta=0.0)


BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE robot [
  <!ENTITY a "aaaaaaaaaa">
  <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
  <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
  <!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">
  <!ENTITY e "&d;&d;&d;&d;&d;&d;&d;&d;&d;&d;">
  <!ENTITY f "&e;&e;&e;&e;&e;&e;&e;&e;&e;&e;">
  <!ENTITY g "&f;&f;&f;&f;&f;&f;&f;&f;&f;&f;">
  <!ENTITY h "&g;&g;&g;&g;&g;&g;&g;&g;&g;&g;">
]>
<robot name="&h;"><link name="base_link"/></robot>
"""
EXTERNAL = """<?xml version="1.0"?>
<!DOCTYPE robot [<!ENTITY secret SYSTEM "file:///etc/passwd">]>
<robot name="&secret;"><link name="base_link"/></robot>
"""


@pytest.mark.parametrize("text", [BILLION_LAUGHS, EXTERNAL], ids=["entity-bomb", "external"])
def test_hostile_xml_is_refused_before_expansion(tmp_path, text):
    path = tmp_path / "hostile.urdf"
    path.write_text(text)
    start = time.perf_counter()
    with pytest.raises(
        ConfigError,
        match=r"hostile\.urdf: DOCTYPE and ENTITY declarations are "
        r"not accepted",
    ):
        read_urdf(path, ["a", "b", "c"], beta=0.0)
    assert time.perf_counter() - start < 0.5


def test_doctype_hidden_from_the_text_search_is_still_refused():
    # an encoding trick is no way round: the text is decoded first, and expat refuses the rest
    with pytest.raises(ConfigError, match=r"not UTF-8 text"):
        read_urdf(BILLION_LAUGHS.encode("utf-16"), ["a", "b", "c"], beta=0.0)


def test_too_large_file_is_refused_before_reading(tmp_path):
    path = tmp_path / "big.urdf"
    with open(path, "wb") as fh:
        fh.truncate(MAX_URDF_BYTES + 1)
    with pytest.raises(
        ConfigError,
        match=rf"big\.urdf: file is {MAX_URDF_BYTES + 1} bytes; the "
        rf"limit for a URDF file is {MAX_URDF_BYTES} bytes",
    ):
        read_urdf(path, OMNI_JOINTS, beta=0.0)


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "<robot><link name='a'></robot>",
            r"<urdf>: not well-formed XML \(line 1, column 25\): "
            r"mismatched tag",
        ),
        (
            "<model name='x'><link name='a'/></model>",
            r"the root element is <model>; a URDF file's is "
            r"<robot>",
        ),
        ("<robot name='x'/>", r"no <link> elements: not a URDF robot"),
        ("<robot><link name='a'/><link name='a'/></robot>", r"link 'a' is defined twice"),
        (
            "<robot><link name='a'/><joint name='j' type='continuous'><parent link='a'/></joint>"
            "</robot>",
            r"joint 'j' has no <child link=...>",
        ),
    ],
    ids=["malformed", "not-robot", "no-links", "duplicate-link", "no-child"],
)
def test_malformed_urdf(text, message):
    with pytest.raises(ConfigError, match=message):
        read_urdf(text, ["j", "k", "l"], beta=0.0)


def test_bad_numbers_are_named_not_echoed_at_length():
    text = OMNI.read_text().replace('<origin xyz="0.2 0 0"/>', '<origin xyz="0.2 zero 0"/>', 1)
    with pytest.raises(
        ConfigError,
        match=r"joint 'wheel_1_joint' origin xyz = '0.2 zero 0': "
        r"expected 3 finite numbers",
    ):
        read_urdf(text, OMNI_JOINTS, beta=0.0)


def test_not_utf8_and_not_a_file(tmp_path):
    bad = tmp_path / "latin1.urdf"
    bad.write_bytes("<robot name='caf\xe9'/>".encode("latin-1"))
    with pytest.raises(
        ConfigError,
        match=r"latin1\.urdf: not UTF-8 text \(invalid byte at "
        r"offset 16\)",
    ):
        read_urdf(bad, OMNI_JOINTS, beta=0.0)
    with pytest.raises(ConfigError, match=r"nothing\.urdf: no such file"):
        read_urdf(tmp_path / "nothing.urdf", OMNI_JOINTS, beta=0.0)
    with pytest.raises(ConfigError, match=r": not a regular file"):
        read_urdf(tmp_path, OMNI_JOINTS, beta=0.0)
    with pytest.raises(ConfigError, match=r"path_or_text = 3: expected a file name or URDF text"):
        read_urdf(3, OMNI_JOINTS, beta=0.0)


def test_xacro_needs_no_xacro_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "xacro", None)  # import xacro -> ImportError
    assert read_urdf(DEMO_XACRO, DEMO_JOINTS, mecanum=True).robot == robot_from_urdf(
        DEMO, DEMO_JOINTS, mecanum=True
    )


def test_xacro_that_fails_is_reported_without_its_contents(tmp_path):
    path = tmp_path / "broken.urdf.xacro"
    path.write_text(DEMO_XACRO.read_text().replace("${wheel_radius}", "${secret_value}"))
    with pytest.raises(
        ConfigError,
        match=r"broken\.urdf\.xacro: xacro: <sphere radius>: a name "
        r"that is no property defined before it, nor pi, e, "
        r"True or False",
    ) as info:
        read_urdf(path, DEMO_JOINTS, mecanum=True)
    assert "secret_value" not in str(info.value)
