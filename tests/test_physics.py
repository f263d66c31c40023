"""The roller-level MuJoCo model: generation, roller geometry against Eq.19–21, open-loop twists
within the acceptance bounds, the mecanum sign pattern, the closed loop, and ``omnikin physics``.

Short by design (a few seconds): the full tables live in ``benchmarks/bench_physics.py``.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.physics
mujoco = pytest.importorskip("mujoco")

from omnikin import OmnikinWarning, Robot, SimulationError, Wheel, load_robot, presets
from omnikin.cli import main
from omnikin.control.laws import ExponentialController
from omnikin.physics import (
    DEFAULT_ROLLERS,
    PhysicsOptions,
    build_model,
    closed_loop,
    comparison_figure,
    corrected_robot,
    default_twists,
    load_model,
    open_loop,
    roller_axis,
    roller_gain,
    twist_error,
)
from omnikin.simulation.result import SimulationResult
from omnikin.simulation.simulate import simulate

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "robots"
OMNI_BOUND, MECANUM_BOUND = 0.02, 0.03


class _Static:
    """A fixed target following the target protocol (kept local: no dependency on targets.py)."""

    def __init__(self, pose):
        self.pose = np.asarray(pose, dtype=float)

    def evaluate(self, t):
        t = np.asarray(t, dtype=float)
        return np.tile(self.pose, (t.size, 1)), np.zeros((t.size, 3))


def _robots():
    return {
        "three_omni": presets.three_omni(),
        "four_mecanum": presets.four_mecanum(),
        "six_omni": presets.six_omni(),
        "five_omni_irregular": load_robot(EXAMPLES / "five_omni_irregular.yaml"),
        "mixed_hybrid": load_robot(EXAMPLES / "mixed_hybrid.yaml"),
        "four_mecanum_r0.1": presets.four_mecanum(l1=0.3, l2=0.2, radius=0.1),
    }


ROBOTS = _robots()


@pytest.fixture(scope="module")
def mecanum():
    return load_model(ROBOTS["four_mecanum"])


@pytest.fixture(scope="module")
def omni():
    return load_model(ROBOTS["three_omni"])


# --------------------------------------------------------------------------- import hygiene
def test_import_omnikin_and_physics_does_not_import_mujoco():
    code = (
        "import sys, omnikin, omnikin.physics; omnikin.physics.build_model("
        "omnikin.presets.three_omni()); print('mujoco' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


# --------------------------------------------------------------------------- model generation
@pytest.mark.parametrize("name", list(ROBOTS), ids=list(ROBOTS))
def test_model_compiles_with_the_right_counts(name):
    robot, n_rollers = ROBOTS[name], 10
    pm = load_model(robot, rollers=n_rollers)
    n = robot.n_wheels
    assert pm.counts() == {
        "wheels": n,
        "rollers_per_wheel": n_rollers,
        "roller_geoms": n * n_rollers,
        "hinges": n * (n_rollers + 1),
        "free_joints": 1,
        "actuators": n,
        "dof": 6 + n * (n_rollers + 1),
    }
    for i in range(1, n + 1):  # actuator i drives hub i, in the robot's wheel order
        act = mujoco.mj_name2id(pm.model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"motor{i}")
        joint = mujoco.mj_name2id(pm.model, mujoco.mjtObj.mjOBJ_JOINT, f"hub{i}")
        assert pm.model.actuator_trnid[act, 0] == joint
        assert not pm.model.actuator_ctrllimited[act] and not pm.model.actuator_forcelimited[act]


def test_build_model_is_deterministic_text_and_defaults_to_12_rollers():
    robot = ROBOTS["mixed_hybrid"]
    xml = build_model(robot)
    assert xml == build_model(robot) and xml.startswith('<mujoco model="hybrid-mecanum-omni">')
    assert DEFAULT_ROLLERS == 12 and xml.count('type="ellipsoid"') == 4 * 12


@pytest.mark.parametrize(
    "settings, match",
    [
        ({"rollers": 2}, r"rollers = 2: must be a whole number from 3"),
        ({"rollers": 12.5}, r"rollers = 12.5"),
        ({"friction": -1.0}, r"friction = -1.0: must be > 0"),
        ({"colour": "red"}, r"unknown physics setting\(s\) colour"),
        (
            {"timestep": 0.002, "contact_timeconst": 0.003},
            r"contact_timeconst = 0.003 s: must be >= ",
        ),
    ],
    ids=["too-few-rollers", "fractional-rollers", "negative-friction", "unknown", "stiff-contact"],
)
def test_bad_settings_are_refused(settings, match):
    with pytest.raises(SimulationError, match=match):
        build_model(ROBOTS["three_omni"], **settings)


def test_a_light_hub_warns_of_the_soft_contact_artifact():
    with pytest.warns(OmnikinWarning, match="chassis velocity will lead"):
        build_model(ROBOTS["three_omni"], hub_armature=1e-4)


# --------------------------------------------------------------------------- roller geometry
@pytest.mark.parametrize("beta_deg", [0.0, 45.0, -45.0, 30.0], ids=lambda b: f"beta{b:g}")
def test_roller_at_the_floor_slides_where_eq19_says(beta_deg):
    """The bottom roller's axis (cos β, sin β) is perpendicular to the slip the hub leaves when it
    spins at u = (v_x + tan β·v_y)/r (Eq.19–21): the rollers absorb exactly that slip."""
    w = Wheel.from_degrees(0.0, 0.0, alpha_deg=0.0, beta_deg=beta_deg, radius=0.05)
    axis = roller_axis(w, -math.pi / 2)
    b = math.radians(beta_deg)
    np.testing.assert_allclose(axis, [math.cos(b), math.sin(b), 0.0], atol=1e-15)
    rng = np.random.default_rng(1)
    for vx, vy in rng.normal(size=(20, 2)):
        u = (vx + math.tan(b) * vy) / w.radius
        slip = np.array([vx - w.radius * u, vy, 0.0])
        assert abs(slip @ axis) < 1e-12


@pytest.mark.parametrize("name", ["four_mecanum", "mixed_hybrid"])
def test_roller_outline_follows_the_wheel_cylinder(name):
    """At rest every wheel's lowest roller point is on the floor; as the hub turns by γ ≤ π/N the
    outline stays within ρ(1 + ρ/b)γ⁴/8 of the cylinder of radius r (not a larger wheel)."""
    robot = ROBOTS[name]
    pm = load_model(robot, rollers=12)
    m, d = pm.model, pm.make_data()
    k = pm.options.roller_radius_ratio
    for gamma in np.linspace(0.0, math.pi / 12, 5):
        d.qpos[pm.hub_qpos] = gamma
        mujoco.mj_kinematics(m, d)
        lowest = {}
        for g in np.flatnonzero(m.geom_type == mujoco.mjtGeom.mjGEOM_ELLIPSOID):
            rot = d.geom_xmat[g].reshape(3, 3)
            depth = math.sqrt(np.sum((m.geom_size[g] * rot[2]) ** 2))
            hub = m.body_parentid[m.geom_bodyid[g]]
            lowest[hub] = min(lowest.get(hub, np.inf), d.geom_xpos[g][2] - depth)
        for i, w in enumerate(robot.wheels):
            hub = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"hub{i + 1}")
            rho, b = (1 - k) * w.radius, k * w.radius
            bound = rho * (1 + rho / b) * gamma**4 / 8
            assert -1e-12 <= lowest[hub] <= 1.02 * bound + 1e-12, (name, i, gamma)


def test_free_joint_velocity_is_read_in_the_body_frame(mecanum):
    robot = mecanum.robot
    d = mecanum.make_data((0.3, -0.2, 2.5))
    mecanum.command(d, robot.body_wheel_speeds([0.3, 0.2, 0.5]))
    mecanum.step(d, 300)
    before = mecanum.pose(d)
    mecanum.step(d, 1)
    after, twist = mecanum.pose(d), mecanum.body_twist(d)
    rate = (after - before) / mecanum.timestep  # semi-implicit Euler: q₁ = q₀ + h·v₁
    c, s = math.cos(before[2]), math.sin(before[2])
    np.testing.assert_allclose(
        [c * rate[0] + s * rate[1], -s * rate[0] + c * rate[1], rate[2]], twist, atol=2e-3
    )


# --------------------------------------------------------------------------- open loop
CASES = {"forward": [1, 0, 0], "strafe-left": [0, 1, 0], "spin-ccw": [0, 0, 1]}


def _pure(robot, speed=0.5):
    out = np.array(list(CASES.values()), float) * speed
    out[:, 2] /= robot.characteristic_length
    return out


@pytest.mark.parametrize("which, bound", [("mecanum", MECANUM_BOUND), ("omni", OMNI_BOUND)])
def test_open_loop_pure_twists_within_the_acceptance_bounds(request, which, bound):
    pm = request.getfixturevalue(which)
    report = open_loop(pm, _pure(pm.robot))
    for name, case in zip(CASES, report.cases):
        assert case.error <= bound, (which, name, case.achieved)
        assert case.tracking_error < 0.002, (which, name)  # the speed loops follow u
        assert case.relative_drift <= bound, (which, name)
        assert case.error == pytest.approx(
            twist_error(case.achieved, case.commanded, pm.robot.characteristic_length)
        )
    assert report.max_error == max(c.error for c in report.cases)
    assert report.real_time_factor > 1.0


def test_mecanum_sign_pattern_strafe_left_goes_left(mecanum):
    """u = G_b·(0, v, 0) with the paper's β = (−45°, 45°, −45°, 45°) must move the robot left; the
    same commands on a model whose rollers are mirrored (β → −β) move it right."""
    robot = mecanum.robot
    xi = np.array([[0.0, 0.5, 0.0]])
    left = open_loop(mecanum, xi).cases[0].achieved
    assert left[1] > 0.48 and abs(left[0]) < 0.005 and abs(left[2]) < 0.02
    from omnikin.errors import OmnikinWarning

    with pytest.warns(OmnikinWarning, match=r"roller"):  # the O pattern, on purpose
        mirrored = Robot([Wheel(w.x, w.y, w.alpha, -w.beta, w.radius) for w in robot.wheels])
    wrong = open_loop(load_model(mirrored), xi, kinematics=robot).cases[0].achieved
    assert wrong[1] < -0.48


def test_the_residual_mecanum_error_is_the_finite_roller_gain_and_the_correction_removes_it(
    mecanum,
):
    robot = mecanum.robot
    xi = _pure(robot)[1:2]  # strafe: the lateral gain is sinc(π/N)
    plain = open_loop(mecanum, xi).cases[0]
    loss = 1.0 - roller_gain(mecanum.rollers)  # 1.14 % for N = 12
    assert plain.achieved[1] / xi[0, 1] == pytest.approx(1.0 - loss, abs=0.3 * loss)
    fixed = open_loop(mecanum, xi, kinematics=corrected_robot(robot, mecanum.rollers)).cases[0]
    assert fixed.error < 0.4 * plain.error


def test_corrected_robot_changes_only_the_mecanum_rollers():
    robot = ROBOTS["mixed_hybrid"]
    fixed = corrected_robot(robot, 12)
    g = roller_gain(12)
    assert g == pytest.approx(math.sin(math.pi / 12) / (math.pi / 12))
    for w, c in zip(robot.wheels, fixed.wheels):
        assert (c.x, c.y, c.alpha, c.radius) == (w.x, w.y, w.alpha, w.radius)
        assert math.tan(c.beta) == pytest.approx(math.tan(w.beta) / g, rel=1e-12)
    assert corrected_robot(ROBOTS["three_omni"], 12) == ROBOTS["three_omni"]


def test_open_loop_refuses_twists_faster_than_the_model_resolves(omni):
    with pytest.raises(SimulationError, match=r"more than the .* rad/s this model resolves"):
        open_loop(omni, default_twists(omni.robot, speed=10.0))


# --------------------------------------------------------------------------- closed loop
@pytest.fixture(scope="module")
def static_runs(omni):
    ctrl = ExponentialController(gain=0.8)
    target, x0 = _Static([0.6, 0.3, 0.8]), (0.0, 0.0, 0.0)
    return (
        simulate(omni.robot, ctrl, target, x0, 4.0, 0.01),
        closed_loop(omni, ctrl, target, x0, 4.0, 0.01),
    )


def test_closed_loop_returns_a_simulation_result_like_the_ideal_plant(static_runs):
    ideal, phys = static_runs
    assert isinstance(phys, SimulationResult) and phys.integrator == "mujoco"
    for name in ("t", "pose", "reference", "error", "wheel_speeds"):
        assert getattr(phys, name).shape == getattr(ideal, name).shape, name
    np.testing.assert_array_equal(phys.t, ideal.t)
    np.testing.assert_array_equal(phys.pose[0], [0.0, 0.0, 0.0])


def test_closed_loop_error_decays_at_the_designed_rate(static_runs):
    """ė = −λe on the physics too (λ = 0.8 /s, within 5 %) — a light hub made it 0.68 /s."""
    ideal, phys = static_runs
    for res in (ideal, phys):
        e = np.linalg.norm(res.error[:, :2], axis=1)
        rate = math.log(e[100] / e[350]) / 2.5
        assert rate == pytest.approx(0.8, rel=0.05), res.integrator
    assert np.abs(phys.pose - ideal.pose).max() < 0.05


def test_closed_loop_checks_its_settings(omni):
    ctrl = ExponentialController(gain=0.8)
    with pytest.raises(SimulationError, match="whole multiple of the physics timestep"):
        closed_loop(omni, ctrl, _Static([1, 0, 0]), (0, 0, 0), 1.0, dt=0.003)


def test_comparison_figure_has_a_row_per_run(static_runs):
    ideal, phys = static_runs
    fig = comparison_figure([("a", ideal, phys), ("b", ideal, phys)], title="t")
    assert len(fig.axes) == 6


# --------------------------------------------------------------------------- CLI
def test_cli_json_has_exactly_the_documented_schema(tmp_path, capsys):
    out = tmp_path / "sub" / "physics.json"
    status = main(
        ["physics", str(EXAMPLES / "three_omni.yaml"), "--rollers", "10", "--json", str(out)]
    )
    printed, err = capsys.readouterr()
    assert status == 0 and err == ""
    data = json.loads(out.read_text())
    assert set(data) == {"cases", "max_error", "real_time_factor"}
    assert len(data["cases"]) == 12
    for case in data["cases"]:
        assert set(case) == {"commanded", "achieved", "error"}
        assert len(case["commanded"]) == len(case["achieved"]) == 3
        assert 0 <= case["error"] <= OMNI_BOUND
    assert data["max_error"] == max(c["error"] for c in data["cases"])
    assert data["real_time_factor"] > 1.0
    assert "10 rollers per wheel" in printed and "max error:" in printed
    assert "real-time factor:" in printed and printed.count("%") >= 24
    assert not list(out.parent.glob(".*"))  # no temporary file left behind


@pytest.mark.parametrize(
    "args, match",
    [
        (["--rollers", "2"], r"--rollers = 2: must be >= 3"),
        (["--rollers", "-1"], r"--rollers = -1: must be >= 3"),
    ],
    ids=["two-rollers", "negative"],
)
def test_cli_bad_rollers_exit_2_with_one_line(capsys, args, match):
    status = main(["physics", str(EXAMPLES / "three_omni.yaml"), *args])
    out, err = capsys.readouterr()
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and err.startswith("omnikin: error: ")
    assert pytest.importorskip("re").search(match, err)


def test_cli_missing_file_exits_2_with_one_line(tmp_path, capsys):
    status = main(["physics", str(tmp_path / "nope.yaml")])
    out, err = capsys.readouterr()
    assert status == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "nope.yaml" in err and "cannot read" in err


def test_physics_settings_type_is_a_frozen_value():
    opt = PhysicsOptions(rollers=16)
    assert opt.solref == (2 * opt.timestep, 1.0)
    with pytest.raises(AttributeError), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        opt.rollers = 3


def test_a_model_string_where_a_model_is_expected_is_described_not_echoed():
    # issue 27 item 14: an MJCF string passed for a robot or a loaded model is named by its
    # type and size, never quoted
    xml = build_model(presets.three_omni())
    for call, name in (
        (lambda: load_model(xml), "robot"),
        (
            lambda: closed_loop(
                xml, ExponentialController(1.0), (1, 0, 0), (0, 0, 0), duration=0.1, dt=0.01
            ),
            "model",
        ),
    ):
        with pytest.raises(SimulationError, match=rf"^{name} = a string of {len(xml)} characters:"):
            call()
