"""What a new user hit (issue 14, item 6): exit codes of ``physics``, unit slips in files, bare
``omnikin``, ``check`` without python-control, the other file kind, install hints, mecanum
rollers the wrong way round."""

from __future__ import annotations

import math
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from omnikin import ConfigError, GeometryError, Robot, Wheel, load_robot, load_scenario, presets
from omnikin.cli import main
from omnikin.errors import (
    ImplausibleValueWarning,
    MissingDependencyError,
    RollerPatternWarning,
    install_hint,
)

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "examples" / "robots"
SCENARIOS = ROOT / "examples" / "scenarios"
FIG08 = SCENARIOS / "fig08_four_mecanum_static_pi.yaml"


def _yaml(path: Path, data) -> Path:
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _mecanum(betas_deg, l1=0.25, l2=0.1, name=None):
    pos = [(l1, l2), (-l1, l2), (-l1, -l2), (l1, -l2)]
    return Robot(
        [Wheel(x, y, 0.0, math.radians(b), 0.05) for (x, y), b in zip(pos, betas_deg)], name=name
    )


def _wheels(radius=0.05, scale=1.0, **extra):
    rows = [(0.25, 0.1, -45), (-0.25, 0.1, 45), (-0.25, -0.1, -45), (0.25, -0.1, 45)]
    return {
        "wheels": [
            {
                "x": x * scale,
                "y": y * scale,
                "alpha_deg": 0,
                "beta_deg": b,
                "radius": radius,
                **extra,
            }
            for x, y, b in rows
        ]
    }


# ------------------------------------------------------------------------ physics exit status
@pytest.mark.physics
def test_physics_exits_1_on_a_failed_check_and_still_reports(tmp_path, capsys):
    pytest.importorskip("mujoco")
    robot = _yaml(tmp_path / "big.yaml", {"preset": "three_omni", "radius": 76.2})
    report = tmp_path / "report.json"
    status = main(["physics", str(robot), "--json", str(report)])
    out, err = capsys.readouterr()
    assert status == 1
    assert "wheel radius 76.2 m (every wheel) is implausible" in err.splitlines()[0]
    assert "ABOVE the 2 % bound for omni robots" in out and report.exists()
    assert err.splitlines()[-1].startswith("omnikin: physics check failed: max error ")


@pytest.mark.physics
def test_physics_exits_0_within_the_bound_and_2_on_bad_input(tmp_path, capsys):
    pytest.importorskip("mujoco")
    assert main(["physics", str(ROBOTS / "three_omni.yaml")]) == 0
    assert "within the 2 % bound" in capsys.readouterr().out
    assert main(["physics", str(tmp_path / "missing.yaml")]) == 2
    assert main(["physics", str(ROBOTS / "three_omni.yaml"), "--rollers", "2"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("omnikin: error: ") and "cannot read" in err[0]
    assert err[1] == "omnikin: error: --rollers = 2: must be >= 3 (rollers per wheel)"


# ----------------------------------------------------------------------------- unit slips
def test_radius_in_millimetres_warns_with_the_metre_value(tmp_path):
    path = _yaml(tmp_path / "mm.yaml", _wheels(radius=76.2))
    with pytest.warns(
        ImplausibleValueWarning,
        match=r"mm\.yaml: wheels: wheel radius 76\.2 m \(every wheel\) is "
        r"implausible \(expected 0\.005 to 1 m; lengths are in metres\); in "
        r"millimetres 76\.2 is 0\.0762 m$",
    ):
        load_robot(path)


def test_wheels_150_m_from_the_centre_warn(tmp_path):
    path = _yaml(tmp_path / "far.yaml", _wheels(scale=600))  # (150, 60) m
    with pytest.warns(
        ImplausibleValueWarning,
        match=r"far\.yaml: wheels: wheel centres up to 161\.555 m from the body "
        r"origin \(every wheel\) are implausible .*in millimetres W1 would "
        r"be at \(0\.15, 0\.06\) m$",
    ):
        load_robot(path)


def test_preset_lengths_are_checked_too(tmp_path):
    path = _yaml(tmp_path / "p.yaml", {"preset": "three_omni", "l": 500, "radius": 3})
    with pytest.warns(ImplausibleValueWarning) as record:
        load_robot(path)
    text = [str(w.message) for w in record]
    assert any("in centimetres 3 is 0.03 m" in t for t in text)
    assert any("in millimetres W1 would be at (0.25, 0.433013) m" in t for t in text)


def test_theta_rad_90_warns_and_says_theta_deg(tmp_path):
    data = yaml.safe_load(FIG08.read_text())
    data["robot"] = str(ROBOTS / "four_mecanum.yaml")
    data["initial_pose"] = {"x": 0.2, "y": 0.2, "theta_rad": 90}
    path = _yaml(tmp_path / "s.yaml", data)
    with pytest.warns(
        ImplausibleValueWarning,
        match=r"s\.yaml: initial_pose\.theta_rad = 90\.0: 90 rad is 14\.3 turns; if it "
        r"is in degrees, write theta_deg: 90 \(1\.571 rad\)$",
    ):
        scenario = load_scenario(path)
    assert scenario.initial_pose[2] == 90.0  # a warning, not a change of the value


def test_absurd_radius_is_refused(tmp_path):
    path = _yaml(tmp_path / "huge.yaml", _wheels(radius=150.0))
    with pytest.raises(
        ConfigError,
        match=r"huge\.yaml: wheels\[0\]\.radius = 150\.0: no wheel has "
        r"a radius above 100 m \(lengths are in metres\)$",
    ):
        load_robot(path)
    preset = _yaml(tmp_path / "hp.yaml", {"preset": "four_mecanum", "radius": 500})
    with pytest.raises(ConfigError, match=r"hp\.yaml: radius = 500\.0: no wheel has a radius"):
        load_robot(preset)


@pytest.mark.parametrize(
    "path", sorted(ROBOTS.glob("*.yaml")) + sorted(SCENARIOS.glob("*.yaml")), ids=lambda p: p.name
)
def test_the_examples_raise_no_unit_or_roller_warning(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        (load_robot if path.parent == ROBOTS else load_scenario)(path, swerve=True)


# --------------------------------------------------------------------------- bare omnikin
def test_bare_omnikin_prints_the_normal_help(capsys):
    assert main([]) == 0
    out, err = capsys.readouterr()
    assert out.startswith("Usage: omnikin [OPTIONS] COMMAND") or out.startswith("Usage: omnikin")
    assert "Commands:" in out and "check" in out and "simulate" in out and err == ""
    assert main(["--help"]) == 0 and capsys.readouterr().out == out


# --------------------------------------------------------------- check without python-control
@pytest.mark.parametrize(
    "factory",
    [presets.three_omni, presets.four_mecanum, presets.six_omni],
    ids=["three_omni", "four_mecanum", "six_omni"],
)
def test_controllability_matrix_matches_python_control(factory):
    control = pytest.importorskip("control")
    robot = factory()
    for theta in (0.0, 0.7, -2.5):
        a, b = robot.state_space(theta)
        np.testing.assert_allclose(
            robot.controllability_matrix(theta), np.asarray(control.ctrb(a, b)), rtol=0, atol=1e-12
        )
        assert robot.is_controllable(theta)


def test_check_does_not_import_python_control():
    code = (
        "import sys\nfrom omnikin.cli import main\n"
        f"status = main(['check', {str(ROBOTS / 'four_mecanum.yaml')!r}])\n"
        "print('IMPORTED' if 'control' in sys.modules else 'CLEAN', status)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert out.splitlines()[-1] == "CLEAN 0"


# ------------------------------------------------------------------------ the other file kind
def test_check_of_a_scenario_file_says_so(capsys):
    assert main(["check", str(FIG08)]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"omnikin: error: {FIG08}: this is a scenario file (it has robot, controller "
        f"and target), not a robot file: run it with 'omnikin simulate' or "
        f"omnikin.load_scenario; its robot: entry is the robot\n"
    )


def test_simulate_of_a_robot_file_says_so(tmp_path, capsys):
    robot = ROBOTS / "four_mecanum.yaml"
    assert main(["simulate", str(robot), "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.startswith(
        f"omnikin: error: {robot}: this is a robot file (it has wheels), not a scenario file: "
        f"describe it with 'omnikin check'"
    )
    preset = _yaml(tmp_path / "p.yaml", {"preset": "three_omni"})
    with pytest.raises(ConfigError, match=r"p\.yaml: this is a robot file \(it has preset\)"):
        load_scenario(preset)
    assert not (tmp_path / "o").exists()


# ------------------------------------------------------------------------------ install hints
def test_install_hints_are_quoted_for_the_shell():
    assert install_hint("physics") == (
        'pip install "omnikin[physics]" (from a checkout: pip install -e ".[physics]")'
    )


def test_missing_mujoco_gives_the_quoted_hint(monkeypatch):
    from omnikin.physics import PhysicsUnavailableError, load_model

    monkeypatch.setitem(sys.modules, "mujoco", None)
    with pytest.raises(
        PhysicsUnavailableError,
        match=r'pip install "omnikin\[physics\]" \(from a '
        r'checkout: pip install -e "\.\[physics\]"\)',
    ):
        load_model(presets.three_omni())


def test_missing_ffmpeg_gives_the_quoted_hint(monkeypatch, tmp_path):
    from omnikin.figures.animation import animate_result

    res = load_scenario(SCENARIOS / "fig07_three_omni_static_model.yaml").run()
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)
    with pytest.raises(
        MissingDependencyError,
        match=r'imageio-ffmpeg package: pip install '
        r'"omnikin\[video\]"',
    ):
        animate_result(res, tmp_path / "run.mp4")
    assert list(tmp_path.iterdir()) == []


# ----------------------------------------------------------------------- mecanum roller layout
@pytest.mark.parametrize(
    "l1, l2",
    [(0.25, 0.1), (0.2, 0.19), (0.3, 0.15), (75.0, 30.0)],
    ids=["paper-size", "almost-square", "two-to-one", "huge"],
)
def test_o_pattern_warns_with_both_condition_numbers(l1, l2):
    """The X pattern inverted (β → −β: an O) rotates by the lever |l1 − l2| instead of
    l1 + l2.  On the twist (v_x, v_y, L·ω) (L² = l1² + l2²) the X's condition number is
    (l1 + l2)/L and the O's L/|l1 − l2|, whatever the robot's size; the O warns."""
    length = math.hypot(l1, l2)
    cond_x, cond_o = (l1 + l2) / length, length / abs(l1 - l2)
    with pytest.warns(
        RollerPatternWarning,
        match=rf"robot 'o': the mecanum rollers look the wrong way round: condition "
        rf"number {cond_o:.3g} \(of \(v_x, v_y, L\*omega\)\), with every "
        rf"roller mirrored \(beta -> -beta\) {cond_x:.3g} \(an O pattern",
    ):
        _mecanum((45, -45, 45, -45), l1, l2, name="o")


@pytest.mark.parametrize(
    "betas, l1",
    [
        ((-45, 45, -45, 45), 0.25),
        ((-45, -45, 45, 45), 0.25),
        ((-45, 45, 45, -45), 0.25),
        ((-45, 45, -45, -45), 0.25),
        ((45, -45, 45, -45), 0.5),
    ],
    ids=["X", "sides-paired", "ends-paired", "one-flipped", "long-O"],
)
def test_unusual_but_working_layouts_do_not_warn(betas, l1):
    """Mirror-symmetric patterns (sides or ends paired, one wheel flipped) are no better
    mirrored; a 5:1 O pattern keeps 2/3 of the X's lever (ratio 1.08 < 1.25)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _mecanum(betas, l1=l1)
        presets.four_mecanum()
        load_robot(ROBOTS / "mixed_hybrid.yaml")


def test_all_rollers_equal_is_refused_with_the_reason():
    with pytest.raises(
        GeometryError,
        match=r"rank G = 2 < 3.*every roller is at 45 deg: a mecanum "
        r"robot needs mirrored rollers",
    ):
        _mecanum((45, 45, 45, 45))


def test_square_o_pattern_is_refused_and_says_mirroring_fixes_it():
    with pytest.raises(
        GeometryError,
        match=r"cannot rotate in place.*with every roller mirrored "
        r"\(beta -> -beta\) it would be omnidirectional",
    ):
        _mecanum((45, -45, 45, -45), 0.2, 0.2)


def test_check_out_draws_the_robot(tmp_path, capsys):
    for ext, magic in (("png", b"\x89PNG"), ("svg", b"<?xml"), ("pdf", b"%PDF")):
        out = tmp_path / f"robot.{ext}"
        assert main(["check", str(ROBOTS / "four_mecanum.yaml"), "--out", str(out)]) == 0
        assert out.read_bytes().startswith(magic)
        assert capsys.readouterr().out.splitlines()[-1] == f"wrote {out}"
    assert main(["check", str(ROBOTS / "four_mecanum.yaml"), "--out", str(tmp_path / "r.gif")]) == 2
    assert "must end in .png, .svg or .pdf" in capsys.readouterr().err


def test_irregular_layouts_are_not_judged_by_the_mirror():
    """Any α, any β: a design, not the usual build; even where mirroring the rollers would
    condition it 1.5× better (this five-wheel robot), nothing warns."""
    wheels = [
        Wheel(0.3, 0.1, 0.2, 0.0, 0.05),
        Wheel(-0.2, 0.35, 2.0, 0.6, 0.04),
        Wheel(-0.3, -0.2, -2.5, -0.4, 0.06),
        Wheel(0.1, -0.3, -1.2, 0.0, 0.05),
        Wheel(0.25, -0.05, 1.3, 0.785, 0.03),
    ]
    from omnikin.kinematics.robot import mirrored_rollers_condition

    own, mirrored = mirrored_rollers_condition(wheels)
    assert own > 1.5 * mirrored
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        Robot(wheels)
