"""Issue 27 (a new user, round 3): items 1, 2, 6, 10 and 13 — false refusals and alarms, float
noise in written files, planned paths that overshoot their waypoints, figures."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from omnikin import Robot, load_robot, presets
from omnikin.cli import main
from omnikin.files import parse_yaml
from omnikin.formats.robot_yaml import robot_to_yaml
from omnikin.formats.rounding import round_degrees, round_length, round_radians
from omnikin.interop.ros2 import _apart, ros2_conditions, to_ros2_control
from omnikin.kinematics.wheel import Wheel

# a three-omni robot typed by hand: wheels at 0.2 m, 120 deg apart, to four decimals
KIWI = """name: kiwi
wheels:
  - {x: 0.2, y: 0.0, alpha_deg: 90, beta_deg: 0, radius: 0.05}
  - {x: -0.1, y: 0.1732, alpha_deg: 210, beta_deg: 0, radius: 0.05}
  - {x: -0.1, y: -0.1732, alpha_deg: 330, beta_deg: 0, radius: 0.05}
"""


def _run(capsys, *args):
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return status, out, err


# ------------------------------------------------------------------ 1: measurement tolerance
def test_a_hand_typed_kiwi_robot_exports_with_the_fitted_ideal_values(tmp_path, capsys):
    path = tmp_path / "kiwi.yaml"
    path.write_text(KIWI)
    robot = load_robot(path)
    assert ros2_conditions(robot, "omni") == []
    status, out, err = _run(capsys, "export", "ros2", path)
    assert status == 0, err
    params = parse_yaml(out)["omni_wheel_drive_controller"]["ros__parameters"]
    rho = np.hypot(robot.positions[:, 0], robot.positions[:, 1])
    assert params["robot_radius"] == pytest.approx(rho.mean(), rel=1e-13)
    assert params["wheel_radius"] == 0.05 and params["wheel_offset"] == 0.0
    note = [ln for ln in out.splitlines() if "fitted ideal values" in ln]
    assert len(note) == 1 and "0.1 % on distances, angles 0.05 deg" in note[0]
    # the note's number is the real difference of the controller's IK from the robot's
    diff = float(re.search(r"by ([0-9.e+-]+) of the largest", note[0]).group(1))
    ctrl = to_ros2_control(robot)
    from omnikin.interop.conventions import robot_from_ros2_omni

    ref = robot_from_ros2_omni(params["robot_radius"], 0.05, 3, 0.0)
    got = np.abs(robot.body_jacobian + ref.body_jacobian).max() / np.abs(ref.body_jacobian).max()
    assert got == pytest.approx(diff, rel=0.05) and 1e-7 < got < 1e-4
    assert ctrl.flipped == (0, 1, 2)


def test_an_exact_robot_exports_without_the_fitted_note():
    ctrl = to_ros2_control(presets.three_omni(l=0.2, radius=0.05))
    assert ctrl.fitted is None and not any("fitted" in n for n in ctrl.notes())


def test_a_robot_off_by_more_than_the_tolerance_is_refused_with_numbers_that_differ(
    tmp_path, capsys
):
    path = tmp_path / "kiwi.yaml"
    path.write_text(KIWI.replace("0.1732", "0.1712"))  # 1 % off: beyond 0.1 %
    status, out, err = _run(capsys, "export", "ros2", path)
    assert status == 2 and "Traceback" not in err
    assert "tolerance: 0.1 % on distances, angles 0.05 deg" in err
    dists = re.search(r"distances ([^m]+) m", err).group(1).split(", ")
    assert len(set(dists)) == 2  # 0.2 and 0.198266 print apart
    gaps = re.search(r"gaps ([^d]+) deg", err).group(1).split(", ")
    assert "120" not in gaps and len(set(gaps)) == 2


def test_a_refusal_never_prints_numbers_that_look_equal():
    # 0.2 and 0.2 + 2e-7 differ by far less than 6 digits show; a gap 0.0001 deg off 120
    assert _apart([0.2, 0.2000002, 0.2]) == ["0.2", "0.2000002", "0.2"]
    assert _apart([120.0001, 119.9999, 120.0]) == ["120.0001", "119.9999", "120"]
    assert _apart([90.00001], 90.0) == ["90.00001"]
    # rounding noise is not a difference
    assert _apart([0.2, 0.19999999999999998]) == ["0.2", "0.2"]
    # a kiwi robot whose W2 is 0.06 deg off the tangent is refused with that deviation shown
    w = [
        Wheel(0.2 * math.cos(t), 0.2 * math.sin(t), t + math.pi / 2, 0.0, 0.05)
        for t in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)
    ]
    w[1] = Wheel(w[1].x, w[1].y, w[1].alpha + math.radians(0.06), 0.0, 0.05)
    broken = ros2_conditions(Robot(w), "omni")
    assert len(broken) == 1 and "alpha - angle = 90.06 deg" in broken[0]
    w[1] = Wheel(w[1].x, w[1].y, w[1].alpha - math.radians(0.02), 0.0, 0.05)  # 0.04 deg: fine
    assert ros2_conditions(Robot(w), "omni") == []


# ------------------------------------------------------------------ 10: no float noise written
def test_rounding_removes_float_noise_only():
    assert round_length(0.19999999999999998) == 0.2
    assert round_length(1.2246467991473531e-17, 0.2) == 0.0
    assert round_degrees(119.99999999999999) == 120.0
    assert round_radians(1.0471975511965974) == math.radians(60.0)
    assert round_length(0.12024668879263975) == pytest.approx(0.12024668879263975, rel=1e-14)
    assert repr(round_length(-1e-18, 1.0)) == "0.0"


def test_written_robot_files_and_exports_have_no_float_noise(tmp_path, capsys):
    robot = Robot(
        [
            Wheel(0.2 * math.cos(t), 0.2 * math.sin(t), t + math.pi / 2, 0.0, 0.05)
            for t in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)
        ],
        name="kiwi",
    )
    text = robot_to_yaml(robot)
    assert "e-17" not in text and "99999" not in text and "00000000" not in text, text
    assert "alpha_deg: 210.0" in text and "x: -0.1," in text
    out = to_ros2_control(robot).to_yaml()
    assert "e-1" not in out and "99999" not in out and "robot_radius: 0.2\n" in out, out
    # import-ros2 of a noisy parameter file writes clean numbers and says α is turned by 180°
    params = tmp_path / "p.yaml"
    params.write_text(
        "omni:\n  ros__parameters:\n    wheel_names: [a, b, c, d]\n"
        "    wheel_offset: 0.0\n    robot_radius: 0.19999999999999998\n"
        "    wheel_radius: 0.05\n"
    )
    status, out, err = _run(capsys, "import-ros2", params, "--out", tmp_path / "r.yaml")
    assert status == 0, err
    written = (tmp_path / "r.yaml").read_text()
    assert "e-17" not in written and "0.19999" not in written, written
    assert "x: 0.0, y: 0.2," in written
    assert "every alpha turned by 180 deg" in out and "every alpha turned by 180 deg" in written


# ------------------------------------------------------------------ 2: a plan touching its limit
EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[1] / "examples"


def test_a_time_optimal_plan_on_its_limit_is_not_a_false_alarm(capsys):
    from omnikin.formats.scenario import load_scenario

    scenario = EXAMPLES / "scenarios" / "waypoints_four_mecanum.yaml"
    demand = load_scenario(scenario).wheel_demand
    # the plan touches 60 rad/s up to rounding (60.000014 today), by design
    assert demand.peak_speed == pytest.approx(60.0, rel=1e-6) and demand.peak_speed > 60.0
    assert demand.within_limits and demand.message() == ""


def test_a_demand_beyond_the_limit_is_printed_apart_from_it():
    from omnikin.targets.demand import WheelDemand

    d = WheelDemand(60.0002, 2.0, 10.0, 0.0, 0.0, 0.004, 0.0, 60.0, None)
    msg = d.message()
    assert "up to 60.0002 rad/s" in msg and "limit of 60 rad/s" in msg
    assert "0.004 (under 1%) of the samples" in msg  # never "0% of the samples"
    from omnikin.targets.demand import wheel_demand
    import omnikin

    fast = omnikin.TrajectoryTarget.from_expressions("t", "0")  # u* = 20 rad/s at 1 m/s
    robot = presets.four_mecanum()
    assert wheel_demand(robot, fast, [0.0, 1.0], wheel_speed_limit=20.0 / (1 + 1e-7)).within_limits
    assert not wheel_demand(robot, fast, [0.0, 1.0], wheel_speed_limit=19.99).within_limits


# ------------------------------------------------------------------ 6: planned targets
def _waypoint_scenario(tmp_path, duration):
    text = (EXAMPLES / "scenarios" / "waypoints_four_mecanum.yaml").read_text()
    robot = (EXAMPLES / "robots" / "four_mecanum.yaml").resolve()
    text = text.replace("../robots/four_mecanum.yaml", str(robot))
    text = text.replace("duration: 10", f"duration: {duration}")
    path = tmp_path / "wp.yaml"
    path.write_text(text)
    return path


def test_simulate_prints_the_plan_and_warns_when_the_run_ends_first(tmp_path, capsys):
    from omnikin.formats.scenario import load_scenario

    path = _waypoint_scenario(tmp_path, 3)
    plan = load_scenario(path).target.duration
    assert 3.5 < plan < 6.0
    status, out, err = _run(capsys, "simulate", path, "--out", tmp_path / "out")
    assert status == 0, err
    assert f"time-optimal duration {plan:.4g} s (scenario duration 3 s)" in out
    assert f"duration 3 s ends before the plan does ({plan:.4g} s)" in err
    # the shipped scenario (duration 10 s) is long enough: no such warning
    status, out, err = _run(
        capsys, "simulate", _waypoint_scenario(tmp_path, 10), "--out", tmp_path / "out2"
    )
    assert status == 0 and "ends before the plan" not in err and "time-optimal duration" in out


def test_a_path_with_headings_does_not_overshoot_its_waypoints():
    from omnikin.planning.path import pose_path

    poses = [[0, 0, 0], [1.5, 0.5, 0.785], [3, 0, 1.571], [3, 2, 3.14], [0.5, 2, 3.14]]
    path = pose_path(poses, length_scale=0.27)
    s = np.linspace(0, path.length, 20001)
    q, d1, _ = path.evaluate(s)
    out = np.maximum(np.maximum(-q[:, :2], 0), np.maximum(q[:, :2] - [3.0, 2.0], 0))
    assert path.overshoot == pytest.approx(np.hypot(out[:, 0], out[:, 1]).max(), rel=1e-2)
    # the C² spline swung out by 1.0 m here; now only the pose where every coordinate turns
    # (3, 2, 180 deg) takes a short tangent, and the path leaves the box by under 3 cm
    assert path.overshoot < 0.03
    # each segment between poses whose coordinates all keep their tangents stays in its box
    k = path.knots
    for i in (0, 1):
        seg = (s >= k[i]) & (s <= k[i + 1])
        lo, hi = np.minimum(poses[i], poses[i + 1]), np.maximum(poses[i], poses[i + 1])
        assert np.all(q[seg] >= lo - 1e-12) and np.all(q[seg] <= hi + 1e-12)
    # the path never stops: the time-optimal timing needs |q'| > 0
    assert np.min(np.linalg.norm(d1 * [1, 1, 0.27], axis=1)) > 0.05
    # C¹: q' continuous at the poses
    for knot in k[1:-1]:
        left, right = path.evaluate([knot - 1e-9])[1], path.evaluate([knot + 1e-9])[1]
        np.testing.assert_allclose(left, right, atol=1e-6)


def test_the_tangent_heading_spline_states_its_overshoot():
    from omnikin.cli._plan import plan_lines
    from omnikin.formats.scenario import load_scenario
    from omnikin.planning.path import TANGENT_OVERSHOOT, pose_path

    straight = pose_path([[0, 0, 0], [1, 0, 0], [2, 0, 0]])
    assert straight.overshoot == 0.0
    corner = pose_path([[0, 0], [3, 0], [3, 2], [0.5, 2]], heading="tangent")
    # the C² spline swung out by 0.9 m here; the shape-preserving C² path leaves the box only
    # beside the corner (3, 0), where both coordinates turn, within its stated bound
    assert 0.0 < corner.overshoot <= TANGENT_OVERSHOOT * 3.0
    notes, _ = plan_lines(load_scenario(EXAMPLES / "scenarios" / "waypoints_four_mecanum.yaml"))
    assert not any("leaves the waypoints' box" in n for n in notes)  # 0.028 m: < 1 %


def test_the_posture_panel_draws_the_waypoints():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from omnikin.figures.run import plot_result
    from omnikin.formats.scenario import load_scenario

    scenario = load_scenario(EXAMPLES / "scenarios" / "waypoints_four_mecanum.yaml")
    scenario = __import__("dataclasses").replace(scenario, duration=0.5)
    result = scenario.run()
    axes = plot_result(result)
    lines = [ln for ln in axes[0].get_lines() if ln.get_label() == "waypoints"]
    assert len(lines) == 1
    np.testing.assert_allclose(
        np.column_stack(lines[0].get_data()), [[0, 0], [1.5, 0.5], [3, 0], [3, 2], [0.5, 2]]
    )
    plt.close(axes[0].figure)


# ------------------------------------------------------------------ 13: figures
def _agg():
    import matplotlib

    matplotlib.use("Agg")


def test_the_forward_line_is_drawn_on_top_and_dashed():
    _agg()
    import omnikin
    from omnikin.figures.limits import limits_figure

    region = omnikin.feasible_region(presets.four_mecanum(), 60.0)
    fig = limits_figure(region)
    lines = {ln.get_label().split(":")[0]: ln for ln in fig.axes[0].get_lines()}
    fwd, fast = lines["forward"], lines["fastest"]
    # a four-mecanum robot is fastest forward: the two lines coincide
    np.testing.assert_allclose(fwd.get_xydata(), fast.get_xydata(), atol=1e-9)
    assert fwd.get_zorder() > max(lines[k].get_zorder() for k in ("fastest", "slowest", "sideways"))
    assert fwd.get_linestyle() == "--" and fast.get_linewidth() > fwd.get_linewidth()
    # the 3-D panel's ω label is padded away from its tick labels and inside the figure
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    ax3 = fig.axes[2]
    box = ax3.zaxis.label.get_window_extent(fig.canvas.get_renderer())
    assert ax3.zaxis.labelpad >= 10 and 0 <= box.x0 and box.x1 <= fig.bbox.x1


def test_plot_titles_the_figure_with_the_csv_name(tmp_path, capsys, monkeypatch):
    _agg()
    import omnikin.figures.run as run

    scenario = EXAMPLES / "scenarios" / "fig08_four_mecanum_static_pi.yaml"
    assert _run(capsys, "simulate", scenario, "--out", tmp_path)[0] == 0
    titles = []
    real = run.plot_result
    monkeypatch.setattr(
        run,
        "plot_result",
        lambda r, axes=None, *, title=None: titles.append(title) or real(r, axes, title=title),
    )
    csv = tmp_path / "fig08_four_mecanum_static_pi.csv"
    status, out, err = _run(capsys, "plot", csv, "--out", tmp_path / "f.png")
    assert status == 0, err
    from omnikin.formats.scenario import load_scenario

    name = load_scenario(scenario).name
    assert titles == [f"{name} (PIController, robot four-mecanum)"]
    # without the metrics file beside it: what the CSV itself says
    (tmp_path / "fig08_four_mecanum_static_pi.metrics.json").unlink()
    titles.clear()
    assert _run(capsys, "plot", csv, "--out", tmp_path / "g.png")[0] == 0
    assert re.fullmatch(r"simulated run: 4 wheels, t = 0 to [0-9.]+ s, [0-9]+ samples", titles[0])


def test_the_heading_arrows_at_the_target_stay_inside_the_posture_panel():
    _agg()
    import matplotlib.pyplot as plt
    from omnikin.figures.run import plot_posture
    from omnikin.simulation.simulate import simulate
    import omnikin

    robot = presets.four_mecanum()
    # drive 2 m along +y to a target that faces +y, in a wide panel: the target's arrow points
    # out of the data along the short axis
    target = omnikin.StaticTarget([0.0, 2.0, math.pi / 2])
    result = simulate(
        robot,
        omnikin.PIController(kp=2.0, ki=0.5),
        target,
        [0.0, 0.0, math.pi / 2],
        duration=3.0,
        dt=0.01,
    )
    fig, ax = plt.subplots(figsize=(6, 3))
    plot_posture(result, ax)
    fig.canvas.draw()
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    quivers = [a for a in ax.collections if type(a).__name__ == "Quiver"]
    assert len(quivers) == 2
    for q in quivers:
        # the arrow tips in data units, whatever units the quiver was drawn in
        unit = {"xy": 1.0, "width": x1 - x0}[q.scale_units] / q.scale
        tips = q.get_offsets() + np.column_stack([q.U, q.V]) * unit
        assert np.all((tips[:, 0] >= x0) & (tips[:, 0] <= x1)), (tips, x0, x1)
        assert np.all((tips[:, 1] >= y0) & (tips[:, 1] <= y1)), (tips, y0, y1)
    plt.close(fig)
