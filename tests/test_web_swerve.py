"""Issue 22 item 5, the designer page: a swerve robot file shown with its module states and
limits (omnikin.web.swerve_api and ``POST /api/swerve``), numbers against the library."""

from __future__ import annotations

import math

import numpy as np
import pytest

import omnikin
from omnikin.formats.robot_file import load_robot
from omnikin.kinematics.swerve_limits import swerve_feasible_region
from omnikin.web.api import read_upload
from omnikin.web.swerve_api import swerve_analyse, swerve_presets, swerve_robot_yaml, swerve_table

ROBOTS = omnikin.data.example_path("robots")


def test_the_shipped_swerve_robots_are_offered_and_read_back():
    presets = swerve_presets(ROBOTS)
    assert [p["id"] for p in presets] == [
        "swerve:swerve_six_long",
        "swerve:swerve_square",
        "swerve:swerve_three",
    ]
    for p in presets:
        robot = load_robot(ROBOTS / f"{p['id'].split(':')[1]}.yaml", swerve=True)
        assert p["robot"] == swerve_table(robot)
        again = swerve_analyse({"robot": p["robot"]})
        assert again["modules"] == p["robot"] and again["n_modules"] == robot.n_modules


@pytest.mark.parametrize(
    "twist", [(1.0, 0.0, 0.0), (0.3, -0.8, 1.5), (0.0, 0.0, -2.0)], ids=["forward", "mixed", "spin"]
)
def test_module_states_and_limits_are_the_library_s(twist):
    robot = load_robot(ROBOTS / "swerve_square.yaml", swerve=True)
    r = swerve_analyse(
        {
            "robot": swerve_table(robot),
            "twist": dict(zip(("vx", "vy", "omega"), twist)),
            "wheel_speed_limit": 80.0,
        }
    )
    states = robot.module_states(np.array(twist))
    np.testing.assert_allclose([s["speed"] for s in r["states"]], states.speeds, rtol=1e-12)
    np.testing.assert_allclose([s["angle_deg"] for s in r["states"]], states.angles_deg, atol=1e-12)
    # spin = |contact velocity| / r for each module (independent of the library's states)
    w = robot.module_velocities(np.array(twist))
    np.testing.assert_allclose(
        np.abs([s["speed"] for s in r["states"]]), np.hypot(w[:, 0], w[:, 1]) / 0.0508, rtol=1e-12
    )
    region = swerve_feasible_region(robot, 80.0)
    f = r["feasible"]
    assert f["top_spin"] == pytest.approx(80.0 * 0.0508 / math.hypot(0.29, 0.29), rel=1e-12)
    assert f["top_speed"][0] == pytest.approx(80.0 * 0.0508, rel=1e-12)  # all modules along x
    np.testing.assert_allclose(
        f["top_speed"], [region.top_speed(math.radians(a)) for a in f["directions_deg"]], rtol=0
    )
    peak = float(np.max(np.abs(states.speeds)))
    assert r["peak"] == pytest.approx(peak, rel=1e-12)
    assert r["within_limit"] == (peak <= 80.0)
    assert r["scale_to_limit"] == pytest.approx(80.0 / peak, rel=1e-12)
    assert "omnidirectional" in r["mobility"]


@pytest.mark.parametrize(
    "body, match",
    [
        ({"robot": {"preset": "three_omni"}}, "not a swerve robot"),
        (
            {"robot": {"wheels": [{"type": "swerve", "x": 0, "y": 0, "radius": -1}] * 2}},
            r"page: robot\.wheels\[0\]\.radius",
        ),
        (
            {"robot": {"wheels": []}, "twist": {"vx": "fast"}},
            r"page: twist\.vx = a string of 4 characters: must be a number",
        ),
        ({"robot": {"wheels": []}, "wheel_speed_limit": 0}, r"wheel_speed_limit = 0: must be > 0"),
        ({"robot": {"wheels": []}, "file": "x.yaml"}, "file"),
    ],
    ids=["not-swerve", "bad-radius", "bad-twist", "bad-limit", "unknown-key"],
)
def test_bad_input_is_named_by_its_field(body, match):
    with pytest.raises(omnikin.OmnikinError, match=match):
        swerve_analyse(body)


def test_the_panel_s_robot_file_reads_back_as_the_robot_it_shows():
    robot = load_robot(ROBOTS / "swerve_six_long.yaml", swerve=True)
    text = swerve_robot_yaml(swerve_table(robot))
    assert text.startswith("# omnikin robot file, written by the designer page")
    back = load_robot_text(text)
    np.testing.assert_array_equal(back.positions, robot.positions)
    np.testing.assert_array_equal(back.radii, robot.radii)
    np.testing.assert_array_equal(back.steering_rate_limits, robot.steering_rate_limits)
    assert back.name == robot.name


def load_robot_text(text: str):
    from omnikin.files import parse_yaml
    from omnikin.formats.robot_file import robot_from_mapping

    return robot_from_mapping(parse_yaml(text), "download", swerve=True)


@pytest.mark.parametrize(
    "body, match",
    [
        ({"preset": "three_omni"}, r"page: robot: is not a swerve robot"),
        (
            {"wheels": [{"type": "swerve", "x": 0, "y": 0, "radius": 0.05}] * 2},
            r"two modules|same place|one place",
        ),
        ({"wheels": [{"type": "swerve", "x": 0, "y": 0, "radius": 0.05, "file": "a"}] * 2}, "file"),
    ],
    ids=["omni", "two-at-one-place", "unknown-key"],
)
def test_a_bad_panel_robot_gets_no_file(body, match):
    with pytest.raises(omnikin.OmnikinError, match=match):
        swerve_robot_yaml(body)


def test_an_uploaded_swerve_robot_file_goes_to_the_swerve_panel():
    raw = (ROBOTS / "swerve_square.yaml").read_bytes()
    got = read_upload(raw)
    assert got == {
        "swerve_robot": swerve_table(load_robot(ROBOTS / "swerve_square.yaml", swerve=True))
    }
    bad = raw.replace(b"radius: 0.0508", b"radius: -1", 1)
    with pytest.raises(omnikin.OmnikinError, match=r"upload: wheels\[0\]\.radius = -1"):
        read_upload(bad)
    # an omni robot still fills the wheel table
    assert "robot" in read_upload(b"preset: three_omni")


def _swerve_drive():
    robot = load_robot(ROBOTS / "swerve_three.yaml", swerve=True)
    return {
        "robot": swerve_table(robot),
        "controller": {"type": "exponential", "gain": 1.0},
        "target": {"type": "static", "x": 1.0, "y": -0.5, "theta_deg": 30},
        "initial_pose": {"x": 0, "y": 0, "theta_deg": 0},
        "duration": 5,
        "dt": 0.01,
        "wheel_speed_limit": 30,
    }


def test_a_drive_of_a_swerve_robot_is_the_library_s_run():
    from omnikin.formats.scenario import scenario_from_mapping
    from omnikin.web.api import MAX_FRAMES, drive

    data = _swerve_drive()
    r = drive(data)
    res = scenario_from_mapping(data, swerve=True).run()
    frames = np.unique(np.linspace(0, 499, min(500, MAX_FRAMES)).round().astype(int))
    np.testing.assert_array_equal(np.array(r["module_angles"]), res.module_angles[frames])
    np.testing.assert_array_equal(np.array(r["pose"]), res.pose[frames])
    np.testing.assert_array_equal(np.array(r["peak_u"]), res.module_speeds[frames].max(axis=1))
    assert r["n_wheels"] == 3 and r["drawing"]["wheels"] == []
    assert [m["center"] for m in r["drawing"]["modules"]] == res.robot.positions.tolist()


def test_a_swerve_drive_s_scenario_file_reads_back_as_the_same_run():
    from omnikin.files import parse_yaml
    from omnikin.formats.scenario import scenario_from_mapping
    from omnikin.web.api import scenario_yaml

    data = _swerve_drive()
    back = scenario_from_mapping(parse_yaml(scenario_yaml(data)), swerve=True)
    again = scenario_from_mapping(data, swerve=True)
    np.testing.assert_array_equal(back.run().pose, again.run().pose)
