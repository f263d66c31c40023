"""Drivetrain values and the robot file's drivetrain: section: defaults, normal forces, bad input."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from omnikin import load_robot, presets
from omnikin.errors import ConfigError
from omnikin.formats.drivetrain_file import load_drivetrain
from omnikin.motors import Battery, DCMotor
from omnikin.motors.drivetrain import DEFAULT_WHEEL_MASS, GRAVITY, Drivetrain

ROBOT = """\
name: frc-mecanum
preset: four_mecanum
l1: 0.28
l2: 0.25
radius: 0.0762
"""


def _file(tmp_path, drivetrain: str, robot: str = ROBOT):
    p = tmp_path / "robot.yaml"
    p.write_text(
        robot + ("drivetrain:\n" + textwrap.indent(drivetrain, "  ") if drivetrain else "")
    )
    return p


def test_defaults_moment_of_inertia_wheel_inertia_and_normal_forces():
    robot = presets.four_mecanum(l1=0.28, l2=0.25, radius=0.0762)
    dt = Drivetrain(robot, DCMotor.from_name("neo"), mass=40.0)
    assert math.isclose(dt.moment_of_inertia, 40.0 * (0.56**2 + 0.5**2) / 12, rel_tol=1e-14)
    np.testing.assert_allclose(dt.wheel_inertia, 0.5 * DEFAULT_WHEEL_MASS * 0.0762**2, rtol=1e-14)
    np.testing.assert_allclose(dt.normal_forces, 40.0 * GRAVITY / 4, rtol=1e-14)
    np.testing.assert_allclose(
        dt.traction_torque, dt.mu * 40 * GRAVITY / 4 * 0.0762 * math.cos(math.pi / 4), rtol=1e-14
    )
    assert dt.battery == Battery(12.0, 0.015)


def test_normal_forces_carry_an_offset_centre_of_mass():
    robot = presets.three_omni(l=0.3, radius=0.05)
    dt = Drivetrain(robot, DCMotor.from_name("neo"), mass=10.0, com_offset=(0.05, 0.02))
    n = dt.normal_forces
    pos = robot.positions
    assert math.isclose(n.sum(), 10 * GRAVITY, rel_tol=1e-14)
    np.testing.assert_allclose(n @ pos, 10 * GRAVITY * np.array([0.05, 0.02]), atol=1e-12)
    with pytest.raises(
        ConfigError,
        match=r"com_offset = \(0.5, 0\) m: the centre of mass lies "
        r"outside the wheels' support",
    ):
        Drivetrain(robot, DCMotor.from_name("neo"), mass=10.0, com_offset=(0.5, 0.0))


def test_wheel_motor_is_wpilib_gearbox():
    dt = Drivetrain(
        presets.four_mecanum(),
        DCMotor.from_name("kraken-x60"),
        mass=50,
        gearing=6.75,
        motors_per_wheel=2,
    )
    assert dt.wheel_motor == DCMotor.from_name("kraken-x60", 2).with_gearing(6.75)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(mass=0.0), "mass = 0.0: must be > 0"),
        (
            dict(mass=1500.0),
            r"mass = 1500: no wheeled robot of this kind weighs more than 1000 kg "
            r"\(masses are in kg; 1500 lb would be 680.4 kg\)",
        ),
        (dict(mass=50, gearing=-1.0), "gearing = -1.0: must be > 0"),
        (dict(mass=50, mu=0.0), "mu = 0.0: must be > 0 and <= 3"),
        (dict(mass=50, mu=3.5), "mu = 3.5: must be > 0 and <= 3"),
        (dict(mass=50, efficiency=1.2), "efficiency = 1.2: must be > 0 and <= 1"),
        (dict(mass=50, motors_per_wheel=0), "motors_per_wheel = 0: must be a whole number"),
        (dict(mass=50, current_limit_kind="peak"), "current_limit_kind = 'peak': must be one of"),
        (dict(mass=50, wheel_inertia=[1.0, 2.0]), "wheel_inertia: must be one number or 4"),
    ],
)
def test_bad_values_are_refused(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        Drivetrain(presets.four_mecanum(), DCMotor.from_name("neo"), **kwargs)


def test_robot_file_drivetrain_section(tmp_path):
    p = _file(
        tmp_path,
        textwrap.dedent("""\
        motor: kraken-x60
        gearing: 6.75
        mass: 55
        mu: 1.1
        current_limit: 60
        current_limit_kind: supply
        battery_voltage: 12.6
        battery_resistance: 0.02
        efficiency: 0.97
        wheel_inertia: [0.001, 0.001, 0.002, 0.002]
        com_offset: {x: 0.02, y: 0.0}
        rolling_resistance: 0.01
        """),
    )
    assert load_robot(p).name == "frc-mecanum"  # the section is allowed and checked
    _, dt = load_drivetrain(p)
    assert dt.motor == DCMotor.from_name("kraken-x60") and dt.gearing == 6.75
    assert (dt.mass, dt.mu, dt.current_limit, dt.current_limit_kind) == (55, 1.1, 60, "supply")
    assert dt.battery == Battery(12.6, 0.02) and dt.efficiency == 0.97
    assert dt.wheel_inertia.tolist() == [0.001, 0.001, 0.002, 0.002]
    assert dt.com_offset == (0.02, 0.0) and dt.rolling_resistance == 0.01
    _, lighter = load_drivetrain(p, {"mass": 40.0, "motor": "neo"})
    assert lighter.mass == 40.0 and lighter.motor.name == "neo"


@pytest.mark.parametrize(
    "section, match",
    [
        (
            "motor: kraken-x61\nmass: 50\n",
            r"robot.yaml: drivetrain.motor: unknown motor "
            r"'kraken-x61' \(did you mean kraken-x60\?\); known motors:",
        ),
        (
            "motor: neo\nmass: 4500\n",
            r"robot.yaml: drivetrain.mass = 4500: no wheeled robot .* "
            r"4500 lb would be 2041 kg",
        ),
        ("motor: neo\nmass: -3\n", r"robot.yaml: drivetrain.mass = -3: must be > 0"),
        ("motor: neo\nmass: 50\ngearing: 0\n", r"robot.yaml: drivetrain.gearing = 0: must be > 0"),
        ("motor: neo\nmass: 50\nmu: 4\n", r"robot.yaml: drivetrain.mu = 4: must be > 0 and <= 3"),
        ("motor: neo\nmass: 50\nmu: 0\n", r"robot.yaml: drivetrain.mu = 0: must be > 0 and <= 3"),
        (
            "motor: neo\nmass: 50\ngear: 5\n",
            r"robot.yaml: drivetrain.gear: unknown key; expected "
            r"one of: battery_resistance",
        ),
        (
            "motor: neo\nmass: 50\nefficiency: 97\n",
            r"drivetrain.efficiency = 97: must be > 0 and "
            r"<= 1 \(a fraction",
        ),
        (
            "motor: neo\nmass: fifty\n",
            r"drivetrain.mass = a string of 5 characters: must be a "
            r"number",
        ),
        ("mass: 50\n", r"robot.yaml: drivetrain: missing 'motor'"),
    ],
)
def test_bad_sections_name_file_field_and_value(tmp_path, section, match):
    p = _file(tmp_path, section)
    if match is None:
        load_drivetrain(p)
        return
    with pytest.raises(ConfigError, match=match):
        load_robot(p) if "missing" not in match else load_drivetrain(p)


def test_a_mass_that_looks_like_pounds_warns(tmp_path):
    from omnikin.errors import ImplausibleValueWarning

    with pytest.warns(
        ImplausibleValueWarning,
        match=r"mass = 250 kg is heavy .* if it is in "
        r"pounds, write mass: 113.4 \(kg\)",
    ):
        load_drivetrain(_file(tmp_path, "motor: neo\nmass: 250\n"))


def test_section_on_a_wheels_robot_file(tmp_path):
    robot = textwrap.dedent("""\
        wheels:
          - {x: 0.2, y: 0.0, alpha_deg: 90, beta_deg: 0, radius: 0.05}
          - {x: -0.1, y: 0.1732, alpha_deg: 210, beta_deg: 0, radius: 0.05}
          - {x: -0.1, y: -0.1732, alpha_deg: 330, beta_deg: 0, radius: 0.05}
        """)
    p = _file(tmp_path, "motor: gobilda-5203-435\nmass: 6\n", robot)
    _, dt = load_drivetrain(p)
    assert dt.robot.n_wheels == 3 and dt.motor.name == "gobilda-5203-435"
    p = _file(tmp_path, "motor: neo\nmass: 6\nrolling: 1\n", robot)
    with pytest.raises(ConfigError, match="drivetrain.rolling: unknown key"):
        load_robot(p)


def test_missing_scipy_names_what_needs_it(monkeypatch):
    import sys

    from omnikin.errors import MissingDependencyError
    from omnikin.motors._deps import scipy_module

    monkeypatch.setitem(sys.modules, "scipy.integrate", None)
    with pytest.raises(
        MissingDependencyError,
        match=r"sprint needs scipy, which is not "
        r"installed: pip install scipy",
    ):
        scipy_module("integrate", "sprint")
