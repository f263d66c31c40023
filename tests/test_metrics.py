"""Performance metrics of a run (:mod:`omnikin.simulation.metrics`): the settling time in the
documented band max(rel_tol·|e_c(0)|, abs_tol), overshoot, IAE, RMS, peak |u|, final error — on
synthetic error histories with hand-computed answers, and on simulated runs of the paper's static
cases, where the model-based law's 2 % settling time is known in closed form."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from omnikin import presets
from omnikin.control import ExponentialController, PIController
from omnikin.simulation import Metrics, compute_metrics, simulate
from omnikin.simulation.metrics import DEFAULT_ABS_TOL, DEFAULT_REL_TOL, settling_bands
from omnikin.targets import StaticTarget
from strategies import reals

DEG = math.pi / 180.0
TOL = 1e-12


def _errors(*columns):
    """(K, 3) from up to three columns; missing columns are zero."""
    cols = [np.asarray(c, dtype=float) for c in columns]
    k = cols[0].size
    cols += [np.zeros(k)] * (3 - len(cols))
    return np.column_stack(cols)


def _metrics(e, u=None, dt=1.0, **kw):
    e = np.asarray(e, dtype=float)
    t = np.arange(e.shape[0]) * dt
    u = np.zeros((e.shape[0], 3)) if u is None else u
    return compute_metrics(t, e, u, **kw)


# ------------------------------------------------------------------ the settling band


def test_defaults_are_two_percent_and_one_millimetre():
    assert DEFAULT_REL_TOL == 0.02 and DEFAULT_ABS_TOL == 1e-3
    np.testing.assert_allclose(settling_bands([10.0, -0.01, 0.0]), [0.2, 1e-3, 1e-3], atol=TOL)


@pytest.mark.parametrize(
    "x, expected",
    [
        ([1.0, 0.5, 0.03, 0.019, 0.01], 3.0),  # last sample outside 2 % is t = 2
        ([1.0, 0.5, 0.01, 0.03, 0.01], 4.0),  # leaves the band again: the last exit counts
        ([1.0, 0.5, 0.1, 0.05, 0.021], math.inf),  # the last sample is outside
        ([1.0, 0.02, 0.02, 0.02], 1.0),  # exactly on the band edge is inside
        ([-4.0, -1.0, 0.09, -0.05], 3.0),  # band 0.08 for e₀ = −4
    ],
    ids=["decaying", "re-entering", "never-settles", "on-the-edge", "negative-start"],
)
def test_settling_time_is_the_first_sample_after_the_last_exit(x, expected):
    m = _metrics(_errors(x))
    assert m.settling_time_components[0] == expected
    assert m.settling_time == expected  # y, θ start at 0: settled at t₀


def test_settling_uses_the_absolute_floor_for_small_initial_errors():
    """e₀ = 1 cm: 2 % would be 0.2 mm, but the band is never tighter than 1 mm."""
    m = _metrics(_errors([0.01, 0.005, 0.0015, 0.0009, 0.0002]))
    assert m.settling_time == 3.0
    tighter = _metrics(_errors([0.01, 0.005, 0.0015, 0.0009, 0.0002]), abs_tol=1e-4)
    assert tighter.settling_time == 4.0


def test_settling_time_is_the_latest_component_and_starts_at_zero_when_inside():
    m = _metrics(
        _errors([1.0, 0.01, 0.0, 0.0], [2.0, 1.0, 0.5, 0.01], [0.0, 0.0, 0.0, 0.0]), dt=0.5
    )
    assert m.settling_time_components == (0.5, 1.5, 0.0)
    assert m.settling_time == 1.5


def test_custom_band():
    e = _errors([1.0, 0.5, 0.2, 0.08, 0.04])
    assert _metrics(e, rel_tol=0.1).settling_time == 3.0
    assert _metrics(e, rel_tol=0.25).settling_time == 2.0
    m = _metrics(e, rel_tol=0.1, abs_tol=0.5)
    assert m.settling_time == 1.0 and m.rel_tol == 0.1 and m.abs_tol == 0.5


# ------------------------------------------------------------------ the other summaries


@pytest.mark.parametrize(
    "x, y, expected",
    [
        ([1.0, 0.2, -0.3, 0.1, 0.0], [0.0] * 5, 0.3),
        ([-2.0, -0.5, 0.5, 0.1, 0.0], [0.0] * 5, 0.25),
        ([1.0, 0.5, 0.2, 0.1, 0.0], [0.0] * 5, 0.0),  # monotone: no overshoot
        ([1.0, -0.1, 0.0, 0.0, 0.0], [2.0, 1.0, -0.6, 0.0, 0.0], 0.3),  # the largest component
        (
            [1.0, 0.5, 0.0, 0.0, 0.0],
            [0.0005, -0.0009, 0.0, 0.0, 0.0],
            0.0,
        ),  # below abs_tol: ignored
    ],
    ids=["crosses-30pct", "negative-start", "monotone", "worst-component", "tiny-start-ignored"],
)
def test_overshoot(x, y, expected):
    assert _metrics(_errors(x, y)).overshoot == pytest.approx(expected, abs=TOL)


def test_iae_rms_peak_and_final_error():
    e = _errors([3.0, -1.0, 0.5], [4.0, 0.0, 0.0], [0.0, 1.0, -0.5])
    u = np.array([[1.0, -7.5, 2.0], [0.0, 3.0, 0.0], [-1.0, 0.0, 6.0]])
    m = _metrics(e, u, dt=0.1)
    assert m.iae == pytest.approx(0.1 * (5.0 + math.sqrt(2.0) + math.sqrt(0.5)), abs=TOL)
    np.testing.assert_allclose(m.iae_components, [0.1 * 4.5, 0.1 * 4.0, 0.1 * 1.5], atol=TOL)
    np.testing.assert_allclose(
        m.rms_error, [math.sqrt(10.25 / 3), math.sqrt(16 / 3), math.sqrt(1.25 / 3)], atol=TOL
    )
    assert m.peak_wheel_speed == 7.5
    assert m.final_error == (0.5, 0.0, -0.5)


@given(
    e=st.lists(st.tuples(reals(-10, 10), reals(-10, 10), reals(-3, 3)), min_size=2, max_size=50),
    dt=reals(1e-3, 1.0),
)
def test_metrics_invariants(e, dt):
    e = np.asarray(e)
    m = _metrics(e, np.column_stack([e, -e]), dt=dt)
    assert m.overshoot >= 0.0 and m.iae >= 0.0
    assert m.settling_time == max(m.settling_time_components)
    band = settling_bands(e[0])
    for c, ts in enumerate(m.settling_time_components):
        if math.isinf(ts):
            assert abs(e[-1, c]) > band[c]
        else:
            k = int(round(ts / dt))
            assert np.all(np.abs(e[k:, c]) <= band[c])
            assert k == 0 or abs(e[k - 1, c]) > band[c]
    assert m.peak_wheel_speed == float(np.max(np.abs(e)))
    assert m.iae <= sum(m.iae_components) * (1 + 1e-12) + 1e-300
    json.dumps(m.to_dict(), allow_nan=False)


# ------------------------------------------------------------------ JSON


def test_to_dict_is_strict_json_with_inf_as_null():
    m = _metrics(_errors([1.0, 0.5, 0.1], [2.0, 1.0, 0.01]))
    assert math.isinf(m.settling_time)
    d = m.to_dict()
    assert set(d) == {f.name for f in dataclasses.fields(Metrics)}
    assert d["settling_time"] is None
    assert d["settling_time_components"] == [None, 2.0, 0.0]
    text = json.dumps(d, allow_nan=False)
    back = json.loads(text)
    assert back["final_error"] == [0.1, 0.01, 0.0]
    assert back["overshoot"] == 0.0 and back["rel_tol"] == 0.02


# ------------------------------------------------------------------ simulated runs

FIGS = {
    "fig7-three-omni": (presets.three_omni, (0.2, 0.2, -90 * DEG), (7.5, 8.0, 170 * DEG)),
    "fig8-four-mecanum": (presets.four_mecanum, (0.2, 0.2, -30 * DEG), (-5.0, -8.0, 90 * DEG)),
    "fig9-six-omni": (presets.six_omni, (0.0, 0.0, 0.0), (5.0, 3.0, 135 * DEG)),
}


@pytest.mark.parametrize(
    "lam, dt",
    [(0.8, 0.01), (2.0, 0.005), (0.5, 0.02), (5.0, 0.01)],
    ids=["paper", "fast-fine", "slow-coarse", "stiff"],
)
@pytest.mark.parametrize("case", list(FIGS.values()), ids=list(FIGS))
def test_model_based_settling_time_is_closed_form(case, lam, dt):
    """Euler: |e_k| = |e₀|(1 − λdt)^k, so it enters the 2 % band at the first k with
    (1 − λdt)^k ≤ 1/50: t_s = ⌈ln 50 / (−ln(1 − λdt))⌉·dt (≈ ln 50/λ = 4.89 s for λ = 0.8)."""
    make, x0, xs = case
    res = simulate(
        make(), ExponentialController(lam), StaticTarget(xs), x0, 12.0, dt, integrator="euler"
    )
    k_real = math.log(50.0) / -math.log1p(-lam * dt)
    assert abs(k_real - round(k_real)) > 1e-6  # not on a sample: no rounding tie
    expected = math.ceil(k_real) * dt
    m = res.metrics()
    assert m.settling_time == pytest.approx(expected, rel=1e-12)
    np.testing.assert_allclose(
        [c for c, e0 in zip(m.settling_time_components, res.error[0]) if abs(e0) > 0.05],
        expected,
        rtol=1e-12,
    )
    assert m.overshoot == 0.0
    # IAE of a geometric sequence: dt·|e₀|·(1 − q^K)/(1 − q)
    q, n = 1.0 - lam * dt, res.t.size
    iae = dt * np.linalg.norm(res.error[0]) * (1 - q**n) / (1 - q)
    assert m.iae == pytest.approx(iae, rel=1e-10)
    # peak |u| of Eq.36: the heading turns, so G(θ) changes and the peak need not be at t = 0
    robot = make()
    u = np.einsum("kij,kj->ki", robot.inverse_jacobian(res.pose[:, 2]), -lam * res.error)
    assert m.peak_wheel_speed == pytest.approx(float(np.max(np.abs(u))), rel=1e-12)


def test_pi_and_model_based_settling_on_fig7():
    """Erratum 13, measured (not assumed): Fig. 7 with the paper's gains at dt = 0.01 s, 2 % band.
    The model-based law settles at ⌈ln 50/−ln 0.992⌉·dt = 4.88 s without overshoot; the P-I law
    overshoots by about 24 % and settles later, near 7.5 s — the paper's "P-I converged faster
    (6 s vs 12 s)" is not reproduced with Eq.37 as written."""
    make, x0, xs = FIGS["fig7-three-omni"]
    runs = {
        c.name: simulate(make(), c, StaticTarget(xs), x0, 12.0, 0.01, integrator="euler")
        for c in (ExponentialController(0.8), PIController(0.8, 0.4))
    }
    model, pi = runs["model-based"].metrics(), runs["P-I"].metrics()
    assert model.settling_time == pytest.approx(4.88, abs=1e-9) and model.overshoot == 0.0
    assert 7.0 < pi.settling_time < 8.0
    assert 0.2 < pi.overshoot < 0.3
    assert pi.settling_time > model.settling_time


def test_result_metrics_pass_the_band_through():
    make, x0, xs = FIGS["fig9-six-omni"]
    res = simulate(
        make(), ExponentialController(0.8), StaticTarget(xs), x0, 12.0, 0.01, integrator="euler"
    )
    loose, tight = res.metrics(rel_tol=0.1), res.metrics(rel_tol=1e-5, abs_tol=1e-9)
    assert loose.settling_time == pytest.approx(math.ceil(math.log(10) / -math.log(0.992)) * 0.01)
    assert math.isinf(tight.settling_time)  # 10⁻⁵ needs ln(10⁵)/λ ≈ 14.3 s > 12 s
    assert (tight.rel_tol, tight.abs_tol) == (1e-5, 1e-9)
