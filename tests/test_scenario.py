"""Scenario files (:mod:`omnikin.formats.scenario`): every example loads and runs, robots inline, by preset
or by a path relative to the scenario file, and every mistake is refused with a message naming
the file and the field."""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from omnikin import ConfigError, ExpressionError, RecordedTarget, Trajectory, presets
from omnikin.control import ExponentialController, PIController
from omnikin.formats.scenario import Scenario, load_scenario, scenario_from_mapping
from omnikin.simulation import simulate
from omnikin.targets import StaticTarget, TrajectoryTarget

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = sorted((ROOT / "examples" / "scenarios").glob("*.yaml"))
ROBOTS = ROOT / "examples" / "robots"
DEG = math.pi / 180.0
TOL = 1e-12

PRESET_OF = {
    "three_omni": presets.three_omni,
    "four_mecanum": presets.four_mecanum,
    "six_omni": presets.six_omni,
}


def _preset_for(stem: str):
    return next((make for key, make in PRESET_OF.items() if key in stem), None)


def test_the_examples_are_there():
    assert len(SCENARIOS) >= 13
    assert {p.stem[:5] for p in SCENARIOS} >= {"fig07", "fig08", "fig09", "fig10", "fig11", "fig12"}


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_every_example_loads_and_runs(path):
    sc = load_scenario(path, swerve=True)  # swerve_square_eight: tests/test_swerve_scenarios.py
    assert isinstance(sc, Scenario) and sc.name
    res = sc.run()
    assert res.t.size == round(sc.duration / sc.dt)
    assert res.wheel_speeds.shape == (res.t.size, sc.robot.n_wheels)
    for name in ("pose", "reference", "error", "wheel_speeds"):
        assert np.all(np.isfinite(getattr(res, name))), name
    np.testing.assert_allclose(res.pose[0], sc.initial_pose, atol=TOL)
    make = _preset_for(path.stem)
    if make is not None:  # the paper's robot files are the presets (Tables I–II)
        np.testing.assert_allclose(
            sc.robot.body_jacobian, make().body_jacobian, rtol=0, atol=TOL * 20
        )
    e0 = np.linalg.norm(res.error[0])
    m = res.metrics()
    if isinstance(sc.target, StaticTarget):
        # got there: the model-based error is down to (1 − λdt)^1200 ≈ 7e−5 of e₀; the P-I one
        # to its envelope √(1 + σ²/ω²)e^{−σT} ≈ 0.9 % (σ = k_p/2 = 0.4, T = 12 s)
        model = isinstance(sc.controller, ExponentialController)
        assert np.linalg.norm(res.error[-1]) < (1e-3 if model else 2e-2) * e0
        if isinstance(sc.controller, ExponentialController) and sc.wheel_speed_limit is None:
            # Euler, λ = 0.8, dt = 0.01: ⌈ln 50 / −ln 0.992⌉·dt
            assert m.settling_time == pytest.approx(4.88, abs=1e-9)
    else:
        # (issue 11: planned and recorded paths are moving targets too)
        assert isinstance(sc.target, (TrajectoryTarget, Trajectory, RecordedTarget))
        late = res.t >= 8.0  # after the transient
        assert np.max(np.linalg.norm(res.error[late, :2], axis=1)) < 0.2


def test_fig07_reads_as_the_paper_states_it():
    sc = load_scenario(ROOT / "examples" / "scenarios" / "fig07_three_omni_static_model.yaml")
    assert sc.controller == ExponentialController(0.8)
    np.testing.assert_allclose(sc.initial_pose, (0.2, 0.2, -90 * DEG), atol=TOL)
    np.testing.assert_allclose(sc.target.pose, (7.5, 8.0, 170 * DEG), atol=TOL)
    assert (sc.duration, sc.dt, sc.integrator) == (12.0, 0.01, "euler")
    assert sc.wheel_speed_limit is None and sc.motor_time_constant is None
    pi = load_scenario(ROOT / "examples" / "scenarios" / "fig07_three_omni_static_pi.yaml")
    assert pi.controller == PIController(0.8, 0.4)


def test_limited_example_is_limited():
    sc = load_scenario(ROOT / "examples" / "scenarios" / "hybrid_limited.yaml")
    assert (sc.wheel_speed_limit, sc.motor_time_constant, sc.integrator) == (40.0, 0.05, "exact")
    res = sc.run()
    assert np.any(res.saturation < 1.0)
    assert np.max(np.abs(res.wheel_speeds)) <= 40.0 * (1 + 1e-15)


def test_run_is_simulate_with_the_scenario_settings():
    sc = load_scenario(ROOT / "examples" / "scenarios" / "hybrid_limited.yaml")
    a = sc.run()
    b = simulate(
        sc.robot,
        sc.controller,
        sc.target,
        sc.initial_pose,
        sc.duration,
        sc.dt,
        integrator=sc.integrator,
        wheel_speed_limit=sc.wheel_speed_limit,
        motor_time_constant=sc.motor_time_constant,
    )
    np.testing.assert_array_equal(a.table(), b.table())
    other = sc.with_controller(PIController(1.5, 0.5, anti_windup=False))
    assert other.controller.anti_windup is False and sc.controller.anti_windup is True


# ------------------------------------------------------------------ robots: inline, preset, path

BASE = {
    "controller": {"type": "exponential", "gain": 0.8},
    "target": {"type": "static", "x": 7.5, "y": 8.0, "theta_deg": 170},
    "initial_pose": {"x": 0.2, "y": 0.2, "theta_deg": -90},
    "duration": 12,
    "dt": 0.01,
}


def _write(path: Path, data) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def test_inline_robot_mapping(tmp_path):
    wheels = [
        {
            "x": 0.5 * math.cos(p * DEG),
            "y": 0.5 * math.sin(p * DEG),
            "alpha_deg": a,
            "beta_deg": 0,
            "radius": 0.05,
        }
        for p, a in ((60, 150), (180, -90), (-60, 30))
    ]
    path = _write(tmp_path / "inline.yaml", {"robot": {"name": "mine", "wheels": wheels}, **BASE})
    sc = load_scenario(path)
    assert sc.robot.name == "mine" and sc.robot.n_wheels == 3
    np.testing.assert_allclose(
        sc.robot.body_jacobian, presets.three_omni().body_jacobian, atol=TOL * 20
    )


@pytest.mark.parametrize(
    "robot, expected",
    [
        ({"preset": "four_mecanum"}, presets.four_mecanum()),
        (
            {"preset": "four_mecanum", "l1": 0.3, "l2": 0.2, "radius": 0.1},
            presets.four_mecanum(l1=0.3, l2=0.2, radius=0.1),
        ),
        ({"preset": "six_omni", "l": 0.4}, presets.six_omni(l=0.4)),
    ],
    ids=["four-mecanum", "four-mecanum-sized", "six-omni-sized"],
)
def test_preset_robot(tmp_path, robot, expected):
    sc = load_scenario(_write(tmp_path / "preset.yaml", {"robot": robot, **BASE}))
    np.testing.assert_allclose(sc.robot.body_jacobian, expected.body_jacobian, atol=TOL * 20)


def test_robot_path_is_relative_to_the_scenario_file(tmp_path, monkeypatch):
    (tmp_path / "robots").mkdir()
    shutil.copy(ROBOTS / "four_mecanum.yaml", tmp_path / "robots" / "r.yaml")
    path = _write(tmp_path / "runs" / "deep" / "s.yaml", {"robot": "../../robots/r.yaml", **BASE})
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)  # the working directory must not matter
    sc = load_scenario(path)
    np.testing.assert_allclose(
        sc.robot.body_jacobian, presets.four_mecanum().body_jacobian, atol=TOL * 20
    )
    # an absolute path works too
    absolute = _write(tmp_path / "abs.yaml", {"robot": str(tmp_path / "robots" / "r.yaml"), **BASE})
    assert load_scenario(absolute).robot.n_wheels == 4
    # and a relative path that is only right from the working directory is not found
    monkeypatch.chdir(tmp_path)
    wrong = _write(tmp_path / "runs" / "s2.yaml", {"robot": "robots/r.yaml", **BASE})
    with pytest.raises(ConfigError, match=re.escape(str(tmp_path / "runs" / "robots" / "r.yaml"))):
        load_scenario(wrong)


# ------------------------------------------------------------------ refusals naming file and field


def _with(**changes):
    data = {"robot": {"preset": "three_omni"}, **BASE}
    for key, value in changes.items():
        if value is None:
            data.pop(key)
        else:
            data[key] = value
    return data


BAD = {
    "unknown-key": (
        _with(speed=3),
        r"speed: unknown key; expected one of: controller, dt, duration",
    ),
    "missing-key": (_with(dt=None), r"missing required key 'dt'"),
    "missing-target": (_with(target=None), r"missing required key 'target'"),
    "bad-controller-type": (
        _with(controller={"type": "pid", "gain": 1.0}),
        r"controller\.type = 'pid': must be one of: exponential, pi",
    ),
    "string-gain": (
        _with(controller={"type": "exponential", "gain": "0.8"}),
        r"controller\.gain = a string of 3 characters: must be a number",
    ),
    "string-kp": (
        _with(controller={"type": "pi", "kp": "fast", "ki": 0.4}),
        r"controller\.kp = a string of 4 characters: must be a number",
    ),
    "negative-ki": (
        _with(controller={"type": "pi", "kp": 0.8, "ki": -0.4}),
        r"controller\.ki = -0\.4: must be >= 0",
    ),
    "missing-ki": (
        _with(controller={"type": "pi", "kp": 0.8}),
        r"controller: missing required key 'ki'",
    ),
    "gain-for-pi": (
        _with(controller={"type": "exponential", "gain": 0.8, "kp": 1.0}),
        r"controller\.kp: unknown key",
    ),
    "wrap-not-bool": (
        _with(controller={"type": "exponential", "gain": 0.8, "wrap_heading": "yes"}),
        r"controller\.wrap_heading = a string of 3 characters: must be true or false",
    ),
    "negative-dt": (_with(dt=-0.01), r"dt = -0\.01: must be > 0"),
    "zero-duration": (_with(duration=0), r"duration = 0: must be > 0"),
    "dt-over-duration": (_with(dt=20), r"dt = 20: must not exceed duration \(12 s\)"),
    "unstable-gain": (
        _with(controller={"type": "exponential", "gain": 200}),
        r"controller: the discrete closed loop of ExponentialController with "
        r"dt = 0\.01 s diverges .*lambda\*dt must be < 2",
    ),
    "unstable-pi": (
        _with(controller={"type": "pi", "kp": 0.8, "ki": 1000}),
        r"controller: the discrete closed loop of PIController .* diverges",
    ),
    "too-many-steps": (_with(duration=1e5, dt=1e-4), r"dt: duration/dt = 1e\+09 steps"),
    "bad-integrator": (
        _with(integrator="rk4"),
        r"integrator = 'rk4': must be one of: exact, euler",
    ),
    "bad-limit": (_with(wheel_speed_limit=0), r"wheel_speed_limit = 0: must be > 0"),
    "bad-tau": (_with(motor_time_constant=-1), r"motor_time_constant = -1: must be > 0"),
    "string-pose": (
        _with(initial_pose={"x": 0, "y": ".1"}),
        r"initial_pose\.y = a string of 2 characters: must be a number",
    ),
    "bad-target-type": (
        _with(target={"type": "circle"}),
        r"target\.type = 'circle': must be one of: static, trajectory, paper",
    ),
    "target-missing-y": (
        _with(target={"type": "static", "x": 1.0}),
        r"target: missing required key 'y'",
    ),
    "bad-paper-target": (
        _with(target={"type": "paper", "name": "five_omni"}),
        r"target\.name = 'five_omni': must be one of",
    ),
    "unsafe-expression": (
        _with(target={"type": "trajectory", "x": "__import__('os')", "y": "0"}),
        r"target\.x = .*__import__ is not an allowed function",
    ),
    "target-undefined-in-run": (
        _with(target={"type": "trajectory", "x": "1/(t - 0.5)", "y": "0"}),
        r"target: .*x\* = inf at t = 0\.5 s",
    ),
    "bad-robot-preset": (
        _with(robot={"preset": "five_omni"}),
        r"robot\.preset = 'five_omni': must be one of",
    ),
    "robot-not-mapping": (
        _with(robot=5),
        r"robot = 5: must be a robot file path or a robot mapping",
    ),
}


@pytest.mark.parametrize("data, match", list(BAD.values()), ids=list(BAD))
def test_mistakes_name_the_file_and_the_field(tmp_path, data, match):
    path = _write(tmp_path / "bad.yaml", data)
    with pytest.raises(ConfigError, match="^" + re.escape(str(path)) + ": " + match) as info:
        load_scenario(path)
    assert "\n" not in str(info.value)


def test_unsafe_expression_is_an_expression_error(tmp_path):
    path = _write(tmp_path / "bad.yaml", BAD["unsafe-expression"][0])
    with pytest.raises(ExpressionError, match="__import__"):
        load_scenario(path)


def test_missing_robot_file_names_the_scenario_and_the_robot_file(tmp_path):
    path = _write(tmp_path / "s.yaml", _with(robot="nowhere.yaml"))
    with pytest.raises(
        ConfigError, match=re.escape(f"{path}: robot: {tmp_path / 'nowhere.yaml'}: cannot read")
    ):
        load_scenario(path)


@pytest.mark.parametrize(
    "text, match",
    [
        ("robot: [unclosed\n", r"line \d+, column \d+"),
        ("- just\n- a list\n", r"must be a mapping"),
        ("dt: 0.01\ndt: 0.02\n", r"duplicate key 'dt'"),
    ],
    ids=["not-yaml", "not-a-mapping", "duplicate-key"],
)
def test_malformed_files(tmp_path, text, match):
    path = tmp_path / "broken.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=re.escape(str(path)) + ".*" + match):
        load_scenario(path)


def test_scenario_from_mapping_uses_the_given_source_name():
    with pytest.raises(ConfigError, match=r"^inline: dt = -1: must be > 0"):
        scenario_from_mapping(_with(dt=-1), "inline")


def test_a_pole_between_the_samples_is_refused_naming_the_file_and_field(tmp_path):
    path = tmp_path / "tan.yaml"
    path.write_text(
        "robot: {preset: three_omni}\ncontroller: {type: exponential, gain: 0.8}\n"
        "target: {type: trajectory, x: \"tan(t)\", y: \"0\"}\n"
        "initial_pose: {x: 0, y: 0}\nduration: 3\ndt: 0.01\n",
        encoding="utf-8",
    )
    with pytest.raises(
        ConfigError,
        match="^"
        + re.escape(
            f"{path}: target: target x* = 'tan(t)' is unbounded or undefined near t = 1.5708 s"
        ),
    ):
        load_scenario(path)
