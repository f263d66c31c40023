"""Gain design: specifications and LQR costs give gains that do what they promise in the
simulator (the ideal plant is the same scalar loop on every axis, for every robot)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from omnikin import presets
from omnikin.control.design import (
    error_model,
    exponential_for_settling_time,
    lqr_exponential,
    lqr_pi,
    pi_for_damping,
)
from omnikin.errors import SimulationError
from omnikin.simulation import simulate
from omnikin.targets import StaticTarget


@pytest.mark.parametrize("settling_time", [1.0, 4.88, 9.5], ids=["1s", "paper", "slow"])
def test_exponential_gain_settles_on_the_sample_grid_at_the_specified_time(settling_time):
    dt = 0.01
    ctrl = exponential_for_settling_time(settling_time, tolerance=0.02, dt=dt)
    res = simulate(
        presets.four_mecanum(),
        ctrl,
        StaticTarget((2.0, -1.0, 1.0)),
        (0.0, 0.0, 0.0),
        settling_time + 2.0,
        dt,
        integrator="euler",
    )
    ts = res.metrics(rel_tol=0.02, abs_tol=1e-15).settling_time
    # (1 − λdt)^k = tol exactly at k = t_s/dt: the first sample inside the band is the next one
    assert ts == pytest.approx(settling_time, abs=dt + 1e-9)


def test_exponential_continuous_formula():
    assert exponential_for_settling_time(5.0).gain == pytest.approx(math.log(50) / 5.0, rel=1e-15)


def test_paper_pi_gains_are_damping_0632():
    z = 0.8 / (2 * math.sqrt(0.4))
    ctrl = pi_for_damping(z, math.sqrt(0.4))
    assert (ctrl.kp, ctrl.ki) == pytest.approx((0.8, 0.4), rel=1e-14)


def test_pi_damping_sets_the_discrete_poles():
    dt, z, wn = 0.01, 0.7, 1.3
    ctrl = pi_for_damping(z, wn)
    eig = np.linalg.eigvals(ctrl.discrete_loop(dt))
    s = np.log(eig.astype(complex)) / dt  # back to continuous poles
    expected = -z * wn + 1j * wn * math.sqrt(1 - z * z)
    assert min(abs(s - expected)) < 5 * dt * wn * wn  # Euler: O(dt) pole shift


def test_lqr_exponential_is_sqrt_q_over_r():
    assert lqr_exponential(0.64, 1.0).gain == pytest.approx(0.8, rel=1e-12)
    assert lqr_exponential(9.0, 4.0).gain == pytest.approx(1.5, rel=1e-12)


def test_lqr_pi_matches_the_closed_form():
    # A = [[0,0],[1,0]], B = [1,0]ᵀ: K = [√((q_e + 2√(q_J r))/r), √(q_J/r)]
    q_e, q_j, r = 1.0, 0.16, 1.0
    ctrl = lqr_pi(q_e, q_j, r)
    assert ctrl.kp == pytest.approx(math.sqrt((q_e + 2 * math.sqrt(q_j * r)) / r), rel=1e-10)
    assert ctrl.ki == pytest.approx(math.sqrt(q_j / r), rel=1e-10)


def _discrete_cost(kp, ki, dt, q, r, e0=1.0):
    """Σ (zᵀQz + r w²)·dt of the simulator's sampled PI loop from z0 = (e0, 0)."""
    a, b = error_model(True, dt)
    k = np.array([[kp, ki]])
    acl = a - b @ k
    qq = (q + k.T * r @ k) * dt
    # discrete Lyapunov P = qq + aclᵀ P acl, solved by vectorisation
    n = acl.shape[0]
    p = np.linalg.solve(np.eye(n * n) - np.kron(acl.T, acl.T), qq.reshape(-1)).reshape(n, n)
    z0 = np.array([e0, 0.0])
    return float(z0 @ p @ z0)


def test_discrete_lqr_pi_is_optimal_for_the_sampled_loop():
    dt, q, r = 0.01, np.diag([1.0, 0.16]), 1.0
    ctrl = lqr_pi(1.0, 0.16, r, dt=dt)
    best = _discrete_cost(ctrl.kp, ctrl.ki, dt, q, r)
    for dkp, dki in ((0.01, 0), (-0.01, 0), (0, 0.01), (0, -0.01), (0.01, 0.01)):
        assert _discrete_cost(ctrl.kp + dkp, ctrl.ki + dki, dt, q, r) > best
    # and the sampled loop it designs is the one PIController runs
    a, b = error_model(True, dt)
    np.testing.assert_allclose(
        a - b @ np.array([[ctrl.kp, ctrl.ki]]), ctrl.discrete_loop(dt), rtol=0, atol=1e-15
    )


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: exponential_for_settling_time(-1.0), r"settling_time = -1.0: must be > 0"),
        (
            lambda: exponential_for_settling_time(2.0, tolerance=1.5),
            r"tolerance = 1.5: must be < 1",
        ),
        (lambda: exponential_for_settling_time(2.0, dt=3.0), r"dt = 3.0: must be shorter"),
        (lambda: pi_for_damping("0.7", 1.0), r"damping = '0.7': must be a number"),
        (lambda: lqr_pi(1.0, float("nan")), r"q_integral = nan: must be a finite number"),
        (lambda: lqr_exponential(1.0, 0.0), r"r = 0.0: must be > 0"),
    ],
    ids=["negative-ts", "tolerance", "dt-too-long", "string", "nan", "zero-r"],
)
def test_bad_specifications_are_refused(call, match):
    with pytest.raises(SimulationError, match=match):
        call()
