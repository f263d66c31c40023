"""Numerically impossible or edge settings (dt, duration, gains, limits) in scenario files:
refused before the run, or finite outputs and strict JSON, never NaN or inf; divergence writes
nothing (docs/hardening.md, Numerics)."""

from __future__ import annotations

import math
import re
import time
import tracemalloc

import pytest
from hostile_cli import (
    E2E_EXAMPLES,
    HANG_GUARD,
    assert_finite_outputs,
    assert_refused,
    cli,
    run_quietly,
    scenario_text,
    write,
)
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st


# =============================================================================== 3. numerics
@pytest.mark.parametrize(
    "changes, match",
    [
        (
            {"controller": {"type": "exponential", "gain": 200}},
            r"controller: the discrete closed loop of ExponentialController with dt = 0\.01 s diverges "
            r"\(spectral radius 1 >= 1; lambda\*dt must be < 2\): reduce the gains or dt$",
        ),
        (
            {"dt": 1.0, "duration": 12, "controller": {"type": "exponential", "gain": 2.5}},
            r"controller: the discrete closed loop of ExponentialController with dt = 1 s diverges",
        ),
        (
            {"controller": {"type": "pi", "kp": 0.8, "ki": 1000}},
            r"controller: the discrete closed loop of PIController with dt = 0\.01 s diverges .*the "
            r"eigenvalues of \[\[1 - kp\*dt, -ki\*dt\], \[dt, 1\]\] must lie inside the unit circle",
        ),
        ({"wheel_speed_limit": 0}, r"wheel_speed_limit = 0: must be > 0$"),
        (
            {"target": {"type": "trajectory", "x": "0", "y": "0"}},
            r"target: target x\* = '0', y\* = '0': the tangent heading theta\* = atan2\(y\*', x\*'\) "
            r"\(Eq\.48\) is undefined at t = 0 s: the trajectory stops there",
        ),
        (
            {"target": {"type": "trajectory", "x": "t*(t - 1)", "y": "0"}},
            r"target: .*the tangent heading .* is undefined at t = 0\.5 s: the trajectory stops",
        ),
        (
            {
                "duration": 8,
                "target": {"type": "trajectory", "x": "sign(t) - min(t, 6.378)", "y": "43.85"},
            },
            r"target: .*the tangent heading .* is undefined at t = 6\.378 s",
        ),
    ],
    ids=[
        "gain-times-dt-2",
        "dt-too-long",
        "pi-unstable",
        "zero-wheel-limit",
        "target-at-rest",
        "target-stops",
        "target-stops-later",
    ],
)
def test_numerically_impossible_runs_are_refused_before_the_run(tmp_path, capsys, changes, match):
    scenario = write(tmp_path / "s.yaml", scenario_text(**changes))
    start = time.perf_counter()
    tracemalloc.start()
    try:
        assert_refused(
            capsys,
            ["simulate", scenario, "--out", tmp_path / "out"],
            re.escape(str(scenario)) + ": " + match,
            out=tmp_path / "out",
        )
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert time.perf_counter() - start < 3.0 * HANG_GUARD
    assert peak < 50e6  # a stopping trajectory once bisected 2**28 intervals (> 4 GB)


def test_a_trajectory_that_stops_after_the_run_still_runs(tmp_path, capsys):
    scenario = write(
        tmp_path / "s.yaml",
        scenario_text(
            duration=5, target={"type": "trajectory", "x": "sign(t) - min(t, 6.378)", "y": "1"}
        ),
    )
    status, _, err = cli(capsys, "simulate", scenario, "--out", tmp_path / "out")
    assert status == 0, err
    assert_finite_outputs(tmp_path / "out", "s", steps=500)


def test_divergence_during_the_run_writes_nothing(tmp_path, capsys):
    """λ·dt = 1.99 is stable for a still target, but not while the heading turns 1 rad per step
    (the exact integrator needs λ·dt < φ·cot(φ/2) ≈ 1.92): stopped mid-run, old results kept."""
    scenario = write(
        tmp_path / "s.yaml",
        scenario_text(
            controller={"type": "exponential", "gain": 199},
            integrator="exact",
            duration=20,
            target={"type": "trajectory", "x": "cos(t)", "y": "sin(t)", "theta": "100*t"},
        ),
    )
    out = tmp_path / "out"
    write(out / "s.csv", "old\n")
    assert_refused(
        capsys,
        ["simulate", scenario, "--out", out],
        r"the closed loop diverged at t = [0-9.]+ s: position error .* m .*: reduce "
        r"the gains or dt$",
        warning=r"ExponentialController: lambda\*dt = 1\.99 > 1",
    )
    assert sorted(p.name for p in out.iterdir()) == ["s.csv"]
    assert (out / "s.csv").read_text() == "old\n"


@pytest.mark.parametrize(
    "changes",
    [
        {"controller": {"type": "exponential", "gain": 199.9}, "integrator": "euler"},
        {"controller": {"type": "pi", "kp": 100, "ki": 2400}, "integrator": "euler"},
        {"wheel_speed_limit": 1e-9},
        {"motor_time_constant": 1e-9},
        {"motor_time_constant": 1e3, "integrator": "exact"},
        {"target": {"type": "static", "x": 1e6, "y": -1e6, "theta_deg": 1e6}},
        {"initial_pose": {"x": 1e9, "y": 1e9, "theta_deg": -1e6}},
    ],
    ids=[
        "gain-dt-just-under-2",
        "pi-near-the-edge",
        "tiny-wheel-limit",
        "tiny-motor-lag",
        "huge-motor-lag",
        "far-target",
        "far-start",
    ],
)
def test_edge_settings_give_finite_outputs_and_strict_json(tmp_path, capsys, changes):
    scenario = write(tmp_path / "s.yaml", scenario_text(**changes))
    status, _, err = cli(capsys, "simulate", scenario, "--out", tmp_path)
    expected = (
        "omnikin: warning: ExponentialController: lambda*dt = 1.999 > 1"
        if changes.get("controller", {}).get("gain") == 199.9
        else None
    )
    assert status == 0 and (
        err == "" if expected is None else err.startswith(expected) and err.count("\n") == 1
    ), err
    doc = assert_finite_outputs(tmp_path, "s", steps=200)
    assert doc["metrics"]["settling_time"] is None or math.isfinite(doc["metrics"]["settling_time"])


_SETTINGS = st.fixed_dictionaries(
    {
        "integrator": st.sampled_from(["exact", "euler"]),
        "dt": st.sampled_from([0.01, 0.05, 0.2, 0.5]),
        "controller": st.one_of(
            st.builds(lambda g: {"type": "exponential", "gain": g}, st.floats(1e-3, 1e3)),
            st.builds(
                lambda kp, ki, aw: {"type": "pi", "kp": kp, "ki": ki, "anti_windup": aw},
                st.floats(1e-3, 300),
                st.floats(0, 3e3),
                st.booleans(),
            ),
        ),
        "target": st.one_of(
            st.builds(
                lambda x, y, th: {"type": "static", "x": x, "y": y, "theta_deg": th},
                st.floats(-1e6, 1e6),
                st.floats(-1e6, 1e6),
                st.floats(-1e6, 1e6),
            ),
            st.sampled_from(
                [
                    {"type": "paper", "name": n, "formulas": f}
                    for n in ("three_omni", "four_mecanum", "six_omni")
                    for f in ("corrected", "printed")
                ]
            ),
        ),
    },
    optional={
        "wheel_speed_limit": st.floats(1e-6, 1e6),
        "motor_time_constant": st.floats(1e-6, 1e3),
    },
)


@settings(
    max_examples=E2E_EXAMPLES,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(changes=_SETTINGS)
def test_fuzz_numerical_settings_through_simulate(tmp_path_factory, changes):
    """Random gains, steps, limits and lags: refused before or during the run (exit 2, one line),
    or finite outputs and strict JSON."""
    tmp = tmp_path_factory.mktemp("num")
    scenario = write(tmp / "s.yaml", scenario_text(**changes))
    out = tmp / "out"
    status, _, stderr = run_quietly("simulate", scenario, "--out", out)
    if status == 0:
        steps = math.ceil(round(2 / changes["dt"], 9))
        assert_finite_outputs(out, "s", steps=steps)
    else:
        assert status == 2, stderr
        # one error line, after at most the one warning that a gain*dt above 1 alternates
        lines = [
            ln
            for ln in stderr.splitlines()
            if not re.match(r"omnikin: warning: \w+Controller: (lambda|kp)\*dt", ln)
        ]
        assert len(lines) == 1 and len(stderr.splitlines()) <= 2, stderr
        assert "Traceback" not in stderr
        assert re.match(r"omnikin: error: .*(diverge|must be)", lines[0]), stderr
        assert not out.exists() or not any(out.iterdir())
