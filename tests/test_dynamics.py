"""Rigid-body dynamics driven by wheel torques: virtual work, Swedish-wheel force directions,
Coriolis terms, the acceleration limit, and a sprint against the closed-form DC-motor solution."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import reals, robots

from omnikin import presets
from omnikin.geometry import body_to_world
from omnikin.motors import Battery, DCMotor
from omnikin.motors import dynamics as dy
from omnikin.motors.drivetrain import GRAVITY, Drivetrain
from omnikin.motors.performance import analyse, speed_profile, sprint, top_speed

pytest.importorskip("scipy")


def _hobby(mu=2.0, **kw):
    """A 15 kg four-mecanum robot on goBILDA 312 rpm motors: traction does not bind at μ = 2."""
    robot = presets.four_mecanum(l1=0.2, l2=0.2, radius=0.048)
    base = dict(mass=15.0, mu=mu, efficiency=0.9, battery=Battery(12.0, 0.0))
    base.update(kw)
    return Drivetrain(robot, DCMotor.from_name("gobilda-5203-312"), **base)


def _random(robot, motor="neo", **kw):
    """A drivetrain on a random layout, its centre of mass at the wheels' centroid (the body
    origin of a random layout may lie outside the wheels' support)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return Drivetrain(
            robot, DCMotor.from_name(motor), com_offset=tuple(robot.positions.mean(axis=0)), **kw
        )


def _frc(**kw):
    robot = presets.four_mecanum(l1=0.28, l2=0.28, radius=0.0762)
    base = dict(mass=55.0, gearing=6.75, mu=1.1)
    base.update(kw)
    return Drivetrain(robot, DCMotor.from_name("kraken-x60"), **base)


# --------------------------------------------------------------------- virtual work, forces
@settings(max_examples=80, deadline=None)
@given(robots(), st.data())
def test_contact_forces_are_normal_to_the_rollers_and_sum_to_the_generalised_force(robot, data):
    """The wrench of the contact forces (w_i/r_i)(a_i, b_i) at the wheel centres is G_bᵀ·w
    (virtual work), and each force is normal to its rollers' free direction."""
    dt = _random(robot, mass=20.0, wheel_inertia=0.0)
    tau = np.array(
        data.draw(st.lists(reals(-5, 5), min_size=robot.n_wheels, max_size=robot.n_wheels))
    )
    f = dy.contact_forces(dt, np.zeros(3), tau, np.zeros(3))  # (n, 2)
    pos = robot.positions
    wrench = np.array(
        [f[:, 0].sum(), f[:, 1].sum(), np.sum(pos[:, 0] * f[:, 1] - pos[:, 1] * f[:, 0])]
    )
    np.testing.assert_allclose(
        wrench,
        robot.body_jacobian.T @ tau,
        rtol=1e-12,
        atol=1e-12 * np.abs(tau).sum() / robot.radii.min(),
    )
    for w, fi, ti in zip(robot.wheels, f, tau):
        free = np.array([-math.sin(w.alpha + w.beta), math.cos(w.alpha + w.beta)])
        assert abs(fi @ free) <= 1e-12 * (abs(ti) / w.radius + 1e-300) * 10
        assert math.isclose(
            np.hypot(*fi), abs(ti) / (w.radius * math.cos(w.beta)), rel_tol=1e-12, abs_tol=1e-300
        )


@settings(max_examples=80, deadline=None)
@given(robots(), reals(-2, 2), reals(-2, 2), reals(-3, 3), reals(-0.1, 0.1), reals(-0.1, 0.1))
def test_coriolis_does_no_work(robot, vx, vy, w, cx, cy):
    dt = _random(robot, mass=20.0)
    object.__setattr__(dt, "com_offset", (cx, cy))  # (normal forces not needed here)
    xi = np.array([vx, vy, w])
    assert abs(xi @ dy.coriolis(dt, xi)) <= 1e-12 * 20 * (xi @ xi + 1)


def test_free_body_keeps_its_centre_of_mass_velocity_in_the_world():
    """No torques, no wheel inertia: the body-frame equations with the CoM off the origin must
    keep the world-frame velocity of the centre of mass and the spin constant."""
    from scipy.integrate import solve_ivp

    robot = presets.three_omni(l=0.3, radius=0.05)
    dt = Drivetrain(
        robot, DCMotor.from_name("neo"), mass=12.0, wheel_inertia=0.0, com_offset=(0.05, -0.03)
    )
    c = np.array(dt.com_offset)

    def rhs(_t, y):
        xi, th = y[:3], y[5]
        acc = dy.forward_dynamics(dt, xi, np.zeros(3))
        return np.concatenate([acc, body_to_world(xi, th)[:2], [xi[2]]])

    y0 = np.array([0.7, -0.2, 2.5, 0.0, 0.0, 0.3])
    sol = solve_ivp(rhs, (0, 3.0), y0, rtol=1e-11, atol=1e-12, dense_output=True)

    def com_velocity(y):
        vx, vy, w = y[:3]
        v_body = np.array([vx - w * c[1], vy + w * c[0]])
        th = y[5]
        return np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]]) @ v_body

    start = com_velocity(sol.y[:, 0])
    for k in range(sol.y.shape[1]):
        np.testing.assert_allclose(com_velocity(sol.y[:, k]), start, atol=1e-8)
        assert abs(sol.y[2, k] - 2.5) <= 1e-8


def test_mass_matrix_adds_the_reflected_wheel_inertia():
    dt = _frc(wheel_inertia=0.002)
    gb = dt.robot.body_jacobian
    m = dy.mass_matrix(dt)
    np.testing.assert_allclose(
        m - dy.body_mass_matrix(55.0, dt.moment_of_inertia),
        0.002 * gb.T @ gb,
        rtol=1e-14,
        atol=1e-14,
    )
    # forward: every wheel turns at v/r, so the effective mass is m + n·J/r²
    assert math.isclose(m[0, 0], 55.0 + 4 * 0.002 / 0.0762**2, rel_tol=1e-14)


# --------------------------------------------------------------------- acceleration limit
def test_mecanum_traction_limit_forward_is_mu_g_over_sqrt2():
    """A 45° roller passes its force at 45° to the drive direction: forward, each wheel's
    contact force is √2 times its share of the thrust, so a traction-limited four-mecanum
    robot accelerates at μg/√2 forward and sideways."""
    lim = dy.acceleration_limit(_frc(), [0.0, math.pi / 2, math.pi])
    np.testing.assert_allclose(lim.acceleration, 1.1 * GRAVITY / math.sqrt(2), rtol=1e-12)
    assert lim.binding == ["traction"] * 3


def test_motor_limited_acceleration_from_rest_is_the_stall_torque():
    dt = _hobby()
    m = dt.motor
    stall = dt.efficiency * m.k_t * (m.stall_current - m.free_current)  # per wheel [N·m]
    m_eff = 15.0 + 4 * dt.wheel_inertia[0] / 0.048**2
    lim = dy.acceleration_limit(dt, [0.0, math.pi / 2])
    np.testing.assert_allclose(lim.acceleration, 4 * stall / (0.048 * m_eff), rtol=1e-12)
    assert lim.binding == ["motor", "motor"]


@pytest.mark.parametrize("kind", ["stator", "supply"])
def test_current_limits(kind):
    dt = _frc(current_limit=40.0, current_limit_kind=kind, mu=3.0, wheel_inertia=0.0)
    m = dt.motor
    lim = dy.acceleration_limit(dt, [0.0], 2.0, sag=False)
    u = 2.0 / 0.0762
    stator, supply = dt.motor_currents(lim.wheel_torques, np.full((1, 4), u), 12.0)
    if kind == "stator":
        np.testing.assert_allclose(stator, 40.0, rtol=1e-12)
    else:
        np.testing.assert_allclose(supply, 40.0, rtol=1e-12)
        assert np.all(stator > 40.0)  # the motor draws more than the battery at low duty
    gain = dt.gearing * m.k_t
    assert lim.acceleration[0] == pytest.approx(
        4 * gain * (stator[0, 0] - m.free_current) / 0.0762 / 55.0, rel=1e-12
    )


def test_battery_sag_is_the_fixed_point():
    dt = _frc(mu=3.0, battery=Battery(12.6, 0.02))
    lim = dy.acceleration_limit(dt, np.radians([0, 30, 45]), 1.0)
    np.testing.assert_allclose(lim.bus_voltage, 12.6 - 0.02 * lim.battery_current, rtol=1e-9)
    assert np.all(lim.bus_voltage < 12.6)
    nosag = dy.acceleration_limit(dt, np.radians([0, 30, 45]), 1.0, sag=False)
    assert np.all(lim.acceleration < nosag.acceleration)


def test_vertex_enumeration_equals_highs():
    dt = _frc(mu=1.3, current_limit=60.0, battery=Battery(12.0, 0.0))
    for speed in (0.0, 3.0):
        ang = np.radians(np.arange(0, 360, 20))
        lim = dy.acceleration_limit(dt, ang, speed)
        b = dt.torque_bounds(
            (speed * np.stack([np.cos(ang), np.sin(ang), 0 * ang], 1)) @ dt.robot.body_jacobian.T,
            12.0,
        )
        old = dy.VERTEX_WHEEL_LIMIT
        try:
            dy.VERTEX_WHEEL_LIMIT = 0
            acc, *_ = dy._solve(
                dt,
                dy._directions(ang),
                (speed * np.stack([np.cos(ang), np.sin(ang), 0 * ang], 1))
                @ dt.robot.body_jacobian.T,
                b.low,
                b.high,
            )
        finally:
            dy.VERTEX_WHEEL_LIMIT = old
        np.testing.assert_allclose(lim.acceleration, acc, rtol=1e-8)


@settings(max_examples=40, deadline=None)
@given(
    robots(max_wheels=6),
    reals(0.1, 3.0),
    reals(1.0, 80.0),
    reals(-math.pi, math.pi),
    st.sampled_from(["neo", "kraken-x60", "gobilda-5203-435", "cim"]),
)
def test_acceleration_never_exceeds_mu_g(robot, mu, mass, angle, motor):
    dt = _random(robot, motor, mass=mass, mu=mu, wheel_inertia=0.0)
    lim = dy.acceleration_limit(dt, [angle])
    a = lim.acceleration[0]
    assert 0.0 < a <= mu * GRAVITY * (1 + 1e-9)
    # the torques found respect both limits
    b = dt.torque_bounds(np.zeros(robot.n_wheels), lim.bus_voltage[0])
    assert np.all(lim.wheel_torques[0] <= b.high + 1e-9 * np.abs(b.high).max())
    assert np.all(lim.wheel_torques[0] >= b.low - 1e-9 * np.abs(b.low).max())
    assert np.all(np.abs(lim.wheel_torques[0]) <= dt.traction_torque * (1 + 1e-9))


@settings(max_examples=20, deadline=None)
@given(reals(0.1, 0.5), reals(0.1, 0.5), reals(0.3, 2.0), st.integers(0, 23))
def test_top_speed_symmetry_of_symmetric_robots(l1, l2, mu, k):
    """A rectangular four-mecanum robot is symmetric under x → −x and y → −y: its top speed at
    θ equals that at −θ and π − θ; a regular three-omni robot repeats every 120°."""
    theta = 2 * math.pi * k / 24
    dt = Drivetrain(
        presets.four_mecanum(l1=l1, l2=l2, radius=0.05),
        DCMotor.from_name("neo"),
        mass=30.0,
        gearing=8.0,
        mu=mu,
    )
    v = top_speed(dt, [theta, -theta, math.pi - theta])
    np.testing.assert_allclose(v, v[0], rtol=1e-9)
    dt3 = Drivetrain(
        presets.three_omni(l=l1, radius=0.05),
        DCMotor.from_name("neo"),
        mass=20.0,
        gearing=10.0,
        mu=mu,
    )
    v3 = top_speed(dt3, [theta, theta + 2 * math.pi / 3, theta - 2 * math.pi / 3])
    np.testing.assert_allclose(v3, v3[0], rtol=1e-9)


def test_top_speed_without_losses_is_the_kinematic_limit():
    dt = _frc(battery=Battery(12.0, 0.0))
    ang = np.radians(np.arange(0, 360, 15))
    expected = dt.robot.max_speed(
        np.stack([np.cos(ang), np.sin(ang), 0 * ang], 1), dt.wheel_free_speed[0]
    )
    np.testing.assert_allclose(top_speed(dt, ang), expected, rtol=1e-12)
    assert math.isclose(expected[0], 6000 * 2 * math.pi / 60 / 6.75 * 0.0762, rel_tol=1e-12)


# --------------------------------------------------------------------- sprints
def test_sprint_matches_the_closed_form_dc_motor_driving_a_mass():
    """Forward, all four wheels turn at v/r and traction does not bind: (m + 4J/r²)·v̇ =
    4η k_t((V − v/(r k_v))/R − I_free)/r, an exponential approach to v_∞ = r·ω_free."""
    dt = _hobby()
    m, r = dt.motor, 0.048
    m_eff = 15.0 + 4 * dt.wheel_inertia[0] / r**2
    k = 4 * dt.efficiency * m.k_t / (m.R * r * m_eff)  # v̇ = k·(V − R I_f − v/(r k_v))
    v_inf = r * m.k_v * (12.0 - m.R * m.free_current)
    tau = r * m.k_v / k
    assert math.isclose(v_inf, r * m.free_speed, rel_tol=1e-12)
    sp = sprint(dt, [0.0], distance=5.0, rtol=1e-12)
    speeds = sp.speed[0, ::40]
    assert not dy.acceleration_limit(dt, np.zeros(len(speeds)), speeds).traction_bound.any()
    for t in np.linspace(0.0, sp.time[-1], 37):
        v = v_inf * (1 - math.exp(-t / tau))
        assert abs(sp.speed_at(t)[0] - v) <= 1e-6 * v_inf
    from scipy.optimize import brentq

    t5 = brentq(
        lambda t: v_inf * (t - tau * (1 - math.exp(-t / tau))) - 5.0, 0.0, 100.0, xtol=1e-14
    )
    assert abs(sp.time_to_distance(5.0)[0] - t5) <= 1e-6 * t5
    assert abs(sp.time_to_speed(0.99 * v_inf)[0] - tau * math.log(100)) <= 1e-6 * tau


def test_speed_profile_agrees_with_the_time_integration():
    dt = _frc(current_limit=60.0)
    ang = np.radians([0.0, 30.0, 45.0, 100.0])
    sp = sprint(dt, ang, rtol=1e-9)
    pr = speed_profile(dt, ang)
    np.testing.assert_allclose(pr.top_speed, sp.top_speed, rtol=1e-12)
    np.testing.assert_allclose(pr.time_to_distance(5.0), sp.time_to_distance(5.0), rtol=2e-4)
    np.testing.assert_allclose(
        pr.time_to_speed(0.99 * pr.top_speed), sp.time_to_speed(0.99 * sp.top_speed), rtol=2e-4
    )


def test_analyse_reports_every_direction_and_implied_limits():
    dt = _frc(current_limit=80.0)
    rep = analyse(dt, 8)
    d = rep.to_dict()
    for key in ("directions_deg", "top_speed", "acceleration", "time_to_5m"):
        assert len(d[key]) == 8
    assert isinstance(d["rotation_rate"], float)
    assert d["directions_deg"][2] == 90.0
    # the implied acceleration limit is reached in every direction from rest
    gb = dt.robot.body_jacobian
    for j, deg in enumerate(rep.directions_deg):
        dvec = np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg)), 0.0])
        assert rep.wheel_acceleration_limit <= rep.acceleration[j] * np.abs(gb @ dvec).max() * (
            1 + 1e-12
        )
    np.testing.assert_allclose(rep.wheel_speed_limit, 6000 * math.pi / 30 / 6.75, rtol=1e-12)
    assert np.all(rep.min_bus_voltage < 12.0) and np.all(rep.peak_battery_current > 0)
    assert np.all(rep.time_to_distance > 5.0 / rep.top_speed)


# --------------------------------------------------------------------- the drive calculators
CONFIGS = {
    # name: motor, gearing, wheel radius (6 in), mass (120 lb with battery and bumpers), limit
    "4 CIM 10.71:1 6in": ("cim", 10.71, 0.0762, 54.4, None),
    "4 NEO 8.45:1 6in 40A": ("neo", 8.45, 0.0762, 54.4, 40.0),
}


@pytest.mark.parametrize("name", list(CONFIGS), ids=list(CONFIGS))
@pytest.mark.parametrize("mu", [1.0, 3.0], ids=["mu1", "mu3"])
def test_forward_sprint_equals_the_straight_line_closed_form(name, mu):
    from drivetrain_reference import straight_line

    motor, g, r, m, lim = CONFIGS[name]
    dt = Drivetrain(
        presets.four_mecanum(l1=0.26, l2=0.28, radius=r),
        DCMotor.from_name(motor),
        mass=m,
        gearing=g,
        mu=mu,
        current_limit=lim,
        wheel_inertia=0.0,
        battery=Battery(12.0, 0.0),
    )
    ref = straight_line(
        DCMotor.from_name(motor), gearing=g, radius=r, mass=m, mu=mu, current_limit=lim
    )
    sp = sprint(dt, [0.0], rtol=1e-12)
    assert sp.top_speed[0] == pytest.approx(ref["top_speed"], rel=1e-12)
    assert sp.time_to_distance(5.0)[0] == pytest.approx(ref["time_to_distance"], rel=1e-6)
    a0 = dy.acceleration_limit(dt, [0.0]).acceleration[0]
    assert a0 == pytest.approx(ref["acceleration"], rel=1e-12)


def test_cumulative_simpson_is_exact_for_quadratics():
    from omnikin.motors.performance import _cumulative_simpson

    s = np.linspace(0.0, 2.0, 9)
    y = 3 * s**2 - s + 0.5
    np.testing.assert_allclose(
        _cumulative_simpson(y, s[1] - s[0]), s**3 - s**2 / 2 + s / 2, rtol=1e-14, atol=1e-14
    )
