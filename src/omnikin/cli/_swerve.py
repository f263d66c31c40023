"""What ``check``, ``ik``, ``fk`` and ``limits`` print for a swerve robot (the library computes;
this module only lays the numbers out)."""

from __future__ import annotations

import math

import click

from ..files import json_text
from ._common import echo
import numpy as np

from ..kinematics.swerve import ModuleStates, SwerveRobot
from ..kinematics.swerve_limits import swerve_feasible_region


def _label(robot: SwerveRobot, robot_file: str) -> str:
    return robot.name or robot_file


def check_report(robot: SwerveRobot) -> dict:
    mob = robot.mobility
    sv = np.linalg.svd(robot.velocity_matrix, compute_uv=False)
    return {
        "name": robot.name,
        "kind": "swerve",
        "n_wheels": robot.n_modules,
        "modules": [
            {
                "index": i + 1,
                "kind": "swerve",
                "x": m.x,
                "y": m.y,
                "radius": m.radius,
                "steering_rate_limit": m.steering_rate_limit,
            }
            for i, m in enumerate(robot.modules)
        ],
        "mobility": {
            "degree_of_mobility": mob.degree_of_mobility,
            "degree_of_steerability": mob.degree_of_steerability,
            "degree_of_maneuverability": mob.degree_of_maneuverability,
            "summary": mob.describe(),
        },
        "rank": int(np.sum(sv > 1e-9 * sv[0])),
        "condition_number": float(sv[0] / sv[-1]),
        "forward_kinematics_equations": 2 * robot.n_modules,
    }


def print_check(robot: SwerveRobot, robot_file: str, as_json: bool) -> None:
    rep = check_report(robot)
    if as_json:
        echo(json_text(rep))
        return
    echo(f"robot: {_label(robot, robot_file)} ({robot.n_modules} swerve modules)")
    echo(f"{'module':>6} {'kind':>7} {'x [m]':>9} {'y [m]':>9} {'r [m]':>7} {'steer [rad/s]':>13}")
    for m in rep["modules"]:
        rate = "-" if m["steering_rate_limit"] is None else f"{m['steering_rate_limit']:.4g}"
        echo(
            f"{'M' + str(m['index']):>6} {'swerve':>7} {m['x']:9.4f} {m['y']:9.4f} "
            f"{m['radius']:7.4f} {rate:>13}"
        )
    echo(f"mobility: {rep['mobility']['summary']}")
    echo(
        f"rank of the module velocity map A = {rep['rank']} (3 needed), condition "
        f"number = {rep['condition_number']:.6g}"
    )
    echo(
        f"forward kinematics: {rep['forward_kinematics_equations']} equations (2 per "
        f"module) for 3 unknowns, least squares; the residual is the slip signal"
    )


def ik_report(robot: SwerveRobot, rep: dict, twist) -> dict:
    states = robot.module_states(twist)
    rep = dict(rep)
    rep["wheel_speeds"] = states.speeds.tolist()
    rep["wheel_rpm"] = (states.speeds * 60.0 / (2.0 * math.pi)).tolist()
    rep["wheel_surface_speeds"] = (states.speeds * robot.radii).tolist()
    rep["modules"] = states.to_list()
    return rep


def print_ik(rep: dict, robot_file: str, what: str) -> None:
    echo(f"robot: {rep['name'] or robot_file}; {what}")
    echo(f"{'module':>6} {'u [rad/s]':>12} {'angle [deg]':>12} {'[rpm]':>10} {'r·u [m/s]':>10}")
    for i, (m, rpm, sv) in enumerate(
        zip(rep["modules"], rep["wheel_rpm"], rep["wheel_surface_speeds"])
    ):
        echo(
            f"{'M' + str(i + 1):>6} {m['speed']:12.6g} {m['angle_deg']:12.6g} "
            f"{rpm:10.5g} {sv:10.5g}"
        )


def fk_report(robot: SwerveRobot, speeds, angles_deg, theta_deg: float) -> dict:
    from ..geometry import body_to_world

    states = ModuleStates(speeds, np.radians(angles_deg))
    twist = robot.body_twist(states)
    res = robot.residual(states)
    w = states.vectors(robot.radii)
    norm = float(np.linalg.norm(w))
    rnorm = float(np.linalg.norm(res))
    return {
        "name": robot.name,
        "kind": "swerve",
        "wheel_speeds": states.speeds.tolist(),
        "angles_deg": list(map(float, angles_deg)),
        "theta_deg": theta_deg,
        "body_twist": twist.tolist(),
        "world_velocity": np.asarray(body_to_world(twist, math.radians(theta_deg))).tolist(),
        "residual": res.tolist(),
        "residual_norm": rnorm,
        "relative_residual": rnorm / norm if norm > 0 else 0.0,
    }


def print_fk(rep: dict, robot_file: str) -> None:
    echo(
        f"robot: {rep['name'] or robot_file}; module speeds [rad/s] = "
        f"({', '.join(f'{v:g}' for v in rep['wheel_speeds'])}), angles [deg] = "
        f"({', '.join(f'{v:g}' for v in rep['angles_deg'])})"
    )
    echo(
        "body twist (v_x, v_y, ω) = ({:.6g} m/s, {:.6g} m/s, {:.6g} rad/s)".format(
            *rep["body_twist"]
        )
    )
    echo(
        "world rates (ẋ, ẏ, θ̇) at θ = {:g} deg = ({:.6g}, {:.6g}, {:.6g})".format(
            rep["theta_deg"], *rep["world_velocity"]
        )
    )
    echo(
        f"least-squares residual |w − A·A⁺·w| = {rep['residual_norm']:.3g} m/s "
        f"({100 * rep['relative_residual']:.3g} % of the contact velocities)"
    )
    echo(
        "per module (x, y) [m/s]: "
        + ", ".join(f"M{i + 1} ({r[0]:+.3g}, {r[1]:+.3g})" for i, r in enumerate(rep["residual"]))
    )


def limits_report(robot: SwerveRobot, limit) -> dict:
    region = swerve_feasible_region(robot, limit)
    top_w = region.max_rotation_rate
    return {
        "name": robot.name,
        "kind": "swerve",
        "n_wheels": robot.n_modules,
        "wheel_speed_limit": region.wheel_speed_limit.tolist(),
        "contact_speed_limit": region.contact_speed_limit.tolist(),
        "top_forward_speed": region.top_speed(0.0),
        "top_backward_speed": region.top_speed(math.pi),
        "top_sideways_speed": region.top_speed(math.pi / 2),
        "top_rotation_rate": top_w,
        "top_forward_speed_at_half_rotation": region.top_speed(0.0, 0.5 * top_w),
        "translation_boundary_at_half_rotation": region.translation_boundary(
            0.5 * top_w, 72
        ).tolist(),
        "feasible_set": "intersection of one second-order cone per module, |w_i| <= r_i*L_i "
        "(exact, not a polytope)",
    }


def print_limits(rep: dict, robot_file: str) -> None:
    lim = rep["wheel_speed_limit"]
    shown = f"{lim[0]:g}" if len(set(lim)) == 1 else ",".join(f"{v:g}" for v in lim)
    echo(
        f"robot: {rep['name'] or robot_file} ({rep['n_wheels']} swerve modules), "
        f"|u_i| <= {shown} rad/s"
    )
    echo(
        f"top speed, every direction  {rep['top_forward_speed']:.6g} m/s at ω = 0 "
        f"(forward, backward {rep['top_backward_speed']:.6g}, sideways "
        f"{rep['top_sideways_speed']:.6g}: a swerve robot translates equally fast every "
        f"way)"
    )
    echo(
        f"top rotation rate           {rep['top_rotation_rate']:.6g} rad/s "
        f"({math.degrees(rep['top_rotation_rate']):.6g} deg/s)"
    )
    echo(
        f"top forward speed at half the top rotation rate "
        f"{rep['top_forward_speed_at_half_rotation']:.6g} m/s"
    )
    echo("feasible twists: one second-order cone per module (exact, not a polytope)")


def run_physics(robot: SwerveRobot, robot_file: str, json_out: str | None, bound: float) -> None:
    """``omnikin physics`` on a swerve robot: the open-loop table, JSON, exit 1 above ``bound``."""
    from ..files import write_json
    from ..physics.swerve_model import load_swerve_model, swerve_open_loop

    model = load_swerve_model(robot)
    rep = swerve_open_loop(model)
    echo(
        f"robot: {_label(robot, robot_file)} ({robot.n_modules} swerve modules), MuJoCo "
        f"model with a steer and a drive hinge per module, timestep "
        f"{model.timestep * 1e3:g} ms, L = {robot.characteristic_length:.4f} m"
    )
    echo(f"{'case':>4}  {'commanded (vx, vy, w)':>28}  {'achieved (vx, vy, w)':>28}  {'error':>7}")
    for i, (c, a, e) in enumerate(zip(rep.commanded, rep.achieved, rep.errors), start=1):
        cmd = ", ".join(f"{v:7.4f}" for v in c)
        ach = ", ".join(f"{v:7.4f}" for v in a)
        echo(f"{i:>4}  ({cmd})  ({ach})  {e * 100:6.3f}%")
    verdict = "within" if rep.max_error <= bound else "ABOVE"
    echo(f"max error: {rep.max_error * 100:.3f} % ({verdict} the {bound * 100:g} % bound)")
    echo(
        f"real-time factor: {rep.real_time_factor:.1f}x ({rep.sim_time:g} s simulated in "
        f"{rep.wall_time:.2f} s)"
    )
    if json_out is not None:
        write_json(
            json_out,
            {
                "cases": [
                    {"commanded": c.tolist(), "achieved": a.tolist(), "error": float(e)}
                    for c, a, e in zip(rep.commanded, rep.achieved, rep.errors)
                ],
                "max_error": rep.max_error,
                "real_time_factor": rep.real_time_factor,
            },
        )
        echo(f"wrote {json_out}")
    if rep.max_error > bound:
        echo(
            f"omnikin: physics check failed: max error {rep.max_error * 100:.3f} % is "
            f"above the {bound * 100:g} % bound",
            err=True,
        )
        raise click.exceptions.Exit(1)
