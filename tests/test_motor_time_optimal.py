"""Time-optimal straight-line moves under the motors' torque-speed lines and traction."""

from __future__ import annotations

import math

import numpy as np
import pytest

brentq = pytest.importorskip("scipy.optimize").brentq

from omnikin import presets
from omnikin.errors import SimulationError
from omnikin.motors import Battery, DCMotor
from omnikin.motors.drivetrain import Drivetrain
from omnikin.motors.time_optimal import straight_line_move


def _hobby(**kw):
    base = dict(mass=40.0, mu=3.0, efficiency=0.9, battery=Battery(12.0, 0.0))
    base.update(kw)
    return Drivetrain(
        presets.four_mecanum(l1=0.2, l2=0.2, radius=0.048),
        DCMotor.from_name("gobilda-5203-312"),
        **base,
    )


@pytest.mark.parametrize("distance", [0.3, 2.0])
def test_equals_the_bang_bang_closed_form(distance):
    """Forward, traction never binding: full forward voltage, then full reverse.  Both phases are
    linear first-order (time constant τ, equilibria v_∞ and −v_b), so the optimum is the switch
    time t_s with x_accel(t_s) + x_brake(v(t_s)) = D (Pontryagin: one switch)."""
    dt = _hobby()
    m, r, v0 = dt.motor, 0.048, 12.0
    m_eff = 40.0 + 4 * dt.wheel_inertia[0] / r**2
    tau = m.R * r * r * m.k_v * m_eff / (4 * dt.efficiency * m.k_t)
    v_inf = r * m.k_v * (v0 - m.R * m.free_current)
    v_b = r * m.k_v * (v0 + m.R * m.free_current)

    def brake(vs):
        tb = tau * math.log((vs + v_b) / v_b)
        return tb, (vs + v_b) * tau * (1 - math.exp(-tb / tau)) - v_b * tb

    def total(ts):
        vs = v_inf * (1 - math.exp(-ts / tau))
        return v_inf * (ts - tau * (1 - math.exp(-ts / tau))) + brake(vs)[1] - distance

    ts = brentq(total, 1e-9, 100.0, xtol=1e-15)
    vs = v_inf * (1 - math.exp(-ts / tau))
    t_opt = ts + brake(vs)[0]
    mv = straight_line_move(dt, 0.0, distance)
    assert mv.duration == pytest.approx(t_opt, rel=1e-6)
    assert mv.switch_time == pytest.approx(ts, rel=1e-6)
    assert mv.switch_speed == pytest.approx(vs, rel=1e-6)
    assert mv.distance[-1] == pytest.approx(distance, rel=1e-6)
    assert not np.any(mv.contact_forces > 0.999 * mv.traction)  # traction never bound


@pytest.mark.parametrize("deg, limit", [(0.0, None), (45.0, 60.0), (100.0, 40.0)])
def test_no_torque_above_its_curve_no_contact_force_above_mu_n_on_a_1ms_grid(deg, limit):
    dt = Drivetrain(
        presets.four_mecanum(l1=0.28, l2=0.26, radius=0.0762),
        DCMotor.from_name("kraken-x60"),
        mass=55.0,
        gearing=6.75,
        mu=1.1,
        current_limit=limit,
    )
    mv = straight_line_move(dt, math.radians(deg), 3.0, grid=1e-3)
    assert np.all(np.diff(mv.time) <= 1e-3 + 1e-15)
    scale = np.abs(mv.torque_high).max()
    assert np.all(mv.wheel_torques <= mv.torque_high + 1e-9 * scale)
    assert np.all(mv.wheel_torques >= mv.torque_low - 1e-9 * scale)
    assert np.all(mv.contact_forces <= mv.traction * (1 + 1e-9))
    assert mv.distance[-1] == pytest.approx(3.0, rel=1e-6)
    assert mv.speed[-1] == pytest.approx(0.0, abs=1e-6)
    # no move with |a| ≤ max|a| of this one can be faster than 2·sqrt(D/max|a|), and this one
    # is within a factor of it (it spends its time at the limits)
    bound = 2 * math.sqrt(3.0 / np.abs(mv.acceleration).max())
    assert bound <= mv.duration <= 1.6 * bound


def test_bad_distance_is_refused():
    with pytest.raises(SimulationError, match=r"distance = -1: must be a finite number > 0"):
        straight_line_move(_hobby(), 0.0, -1)
