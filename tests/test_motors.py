"""DC motors: the catalogue equals robotpy-wpimath's DCMotor factories, curves included."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omnikin.errors import ConfigError
from omnikin.motors import MOTORS, Battery, DCMotor
from omnikin.motors.catalogue import KGF_CM, motor_spec

plant = pytest.importorskip("wpimath.system.plant")

FRC = [name for name, spec in MOTORS.items() if spec.wpilib is not None]
HOBBY = [name for name, spec in MOTORS.items() if spec.wpilib is None]


def _rel(a, b):
    return abs(a - b) / max(abs(b), 1e-300)


@pytest.mark.parametrize("name", FRC, ids=FRC)
@pytest.mark.parametrize("count", [1, 2, 3])
def test_constants_equal_wpimath(name, count):
    ours = DCMotor.from_name(name, count)
    ref = getattr(plant.DCMotor, MOTORS[name].wpilib)(count)
    for mine, theirs in (
        (ours.nominal_voltage, ref.nominalVoltage),
        (ours.stall_torque, ref.stallTorque),
        (ours.stall_current, ref.stallCurrent),
        (ours.free_current, ref.freeCurrent),
        (ours.free_speed, ref.freeSpeed),
        (ours.R, ref.R),
        (ours.k_v, ref.Kv),
        (ours.k_t, ref.Kt),
    ):
        assert _rel(mine, theirs) <= 1e-12


@pytest.mark.parametrize("name", FRC, ids=FRC)
def test_curves_equal_wpimath(name):
    rng = np.random.default_rng(abs(hash(name)) % 2**32)
    ours = DCMotor.from_name(name, 2).with_gearing(6.75)
    ref = getattr(plant.DCMotor, MOTORS[name].wpilib)(2).withReduction(6.75)
    assert _rel(ours.free_speed, ref.freeSpeed) <= 1e-12
    assert _rel(ours.stall_torque, ref.stallTorque) <= 1e-12
    assert _rel(ours.k_v, ref.Kv) <= 1e-12
    for _ in range(50):
        w = float(rng.uniform(-1.2, 1.2) * ours.free_speed)
        v = float(rng.uniform(-13, 13))
        i = float(rng.uniform(-400, 400))
        tau = float(rng.uniform(-10, 10))
        for mine, theirs in (
            (ours.current(w, v), ref.current(w, v)),
            (ours.torque(i), ref.torque(i)),
            (ours.current_for_torque(tau), ref.current(tau)),
            (ours.voltage(tau, w), ref.voltage(tau, w)),
            (ours.speed(tau, v), ref.speed(tau, v)),
        ):
            assert abs(mine - theirs) <= 1e-12 * max(1.0, abs(theirs))


def test_curves_take_arrays():
    m = DCMotor.from_name("neo")
    w = np.linspace(0, m.free_speed, 5)
    np.testing.assert_array_equal(m.current(w, 12.0), [m.current(float(x), 12.0) for x in w])


@pytest.mark.parametrize("name", list(MOTORS), ids=list(MOTORS))
def test_shaft_torque_is_zero_at_free_speed_and_loses_free_current_at_stall(name):
    m = DCMotor.from_name(name)
    assert abs(m.shaft_torque(m.free_speed, m.nominal_voltage)) <= 1e-12 * m.stall_torque
    assert math.isclose(
        m.shaft_torque(0.0, m.nominal_voltage),
        m.k_t * (m.stall_current - m.free_current),
        rel_tol=1e-14,
    )
    # friction holds a motor at rest until the current exceeds the free current
    assert m.shaft_torque(0.0, 0.5 * m.free_current * m.R) == 0.0
    # backwards: the same line mirrored
    assert math.isclose(
        m.shaft_torque(-0.5 * m.free_speed, -m.nominal_voltage),
        -m.shaft_torque(0.5 * m.free_speed, m.nominal_voltage),
        rel_tol=1e-14,
    )


def test_gobilda_312_is_its_data_sheet():
    m = DCMotor.from_name("gobilda-5203-312")
    assert m.nominal_voltage == 12.0 and m.stall_current == 9.2 and m.free_current == 0.25
    assert math.isclose(m.free_speed, 312 * 2 * math.pi / 60, rel_tol=1e-15)
    assert math.isclose(m.stall_torque, 24.3 * 0.0980665, rel_tol=1e-15)
    assert KGF_CM == 0.0980665
    assert "5203-2402-0019" in motor_spec("gobilda-5203-312").source


@pytest.mark.parametrize(
    "alias, name",
    [
        ("KrakenX60", "kraken-x60"),
        ("neo_550", "neo-550"),
        ("vex775Pro", "775pro"),
        ("Falcon 500 FOC", "falcon-500-foc"),
    ],
)
def test_wpilib_spellings_are_accepted(alias, name):
    assert DCMotor.from_name(alias) == DCMotor.from_name(name)


def test_unknown_motor_lists_the_known_ones():
    with pytest.raises(
        ConfigError,
        match=r"unknown motor 'kraken-x61' \(did you mean "
        r"kraken-x60\?\); known motors: cim, mini-cim",
    ):
        DCMotor.from_name("kraken-x61")
    with pytest.raises(ConfigError, match="a name of 200 characters"):
        DCMotor.from_name("x" * 200)
    with pytest.raises(ConfigError, match="must be a motor name"):
        DCMotor.from_name(3)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(stall_torque=-1.0), "stall_torque = -1.0: must be > 0"),
        (dict(free_current=200.0), "free_current = 200.0 A: must be below stall_current"),
        (dict(free_speed=float("nan")), "free_speed = nan: must be a finite number"),
    ],
)
def test_bad_constants_are_refused(kwargs, match):
    base = dict(
        nominal_voltage=12.0,
        stall_torque=2.0,
        stall_current=100.0,
        free_current=2.0,
        free_speed=500.0,
    )
    with pytest.raises(ConfigError, match=match):
        DCMotor(**{**base, **kwargs})


def test_with_count_and_gearing_refuse_nonsense():
    m = DCMotor.from_name("cim")
    with pytest.raises(ConfigError, match="count = 0: must be a whole number"):
        m.with_count(0)
    with pytest.raises(ConfigError, match="reduction = -2: must be > 0"):
        m.with_gearing(-2)


@settings(max_examples=60, deadline=None)
@given(st.sampled_from(FRC), st.floats(0.5, 50), st.integers(1, 4))
def test_gearing_keeps_power_and_resistance(name, g, n):
    m = DCMotor.from_name(name, n)
    geared = m.with_gearing(g)
    assert math.isclose(
        geared.stall_torque * geared.free_speed, m.stall_torque * m.free_speed, rel_tol=1e-13
    )
    assert math.isclose(geared.R, m.R, rel_tol=1e-15)
    assert math.isclose(geared.k_t * geared.k_v, m.k_t * m.k_v, rel_tol=1e-13)


def test_battery_sag_and_checks():
    assert Battery(12.6, 0.02).bus_voltage(100.0) == pytest.approx(10.6, rel=1e-15)
    with pytest.raises(ConfigError, match="battery.resistance = -0.1: must be >= 0"):
        Battery(12.0, -0.1)
