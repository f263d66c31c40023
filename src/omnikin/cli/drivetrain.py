"""``omnikin drivetrain ROBOT.yaml --motor kraken-x60 --gearing 6.75 --mass 55``: what the
motors, the mass and the floor let the robot do, in every direction."""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from ..files import json_text, write_json
from ._common import echo, check_output_dir, use_agg_backend

#: Directions printed in the table [deg] (the JSON has every analysed direction).
_TABLE_DEG = (0, 45, 90, 135, 180, 225, 270, 315)


def _options(**kw) -> dict:
    return {k: v for k, v in kw.items() if v is not None}


@click.command()
@click.argument("robot_file", type=click.Path())
@click.option(
    "--motor",
    default=None,
    help="Motor name (omnikin.motors catalogue), e.g. "
    "kraken-x60, neo, falcon-500-foc, gobilda-5203-312.",
)
@click.option(
    "--gearing", type=float, default=None, help="Reduction, motor turns per wheel turn (e.g. 6.75)."
)
@click.option(
    "--mass", type=float, default=None, help="Robot mass [kg], battery and bumpers included."
)
@click.option(
    "--mu",
    type=float,
    default=None,
    help="Friction coefficient of the wheels on the floor, in (0, 3].",
)
@click.option("--motors-per-wheel", type=int, default=None, help="Motors driving each wheel.")
@click.option("--current-limit", type=float, default=None, help="Current limit per motor [A].")
@click.option(
    "--current-limit-kind",
    type=click.Choice(["stator", "supply"]),
    default=None,
    help="What the current limit bounds (default stator).",
)
@click.option("--efficiency", type=float, default=None, help="Gearbox efficiency in (0, 1].")
@click.option(
    "--battery-voltage",
    type=float,
    default=None,
    help="Open-circuit battery voltage [V] (default 12).",
)
@click.option(
    "--battery-resistance",
    type=float,
    default=None,
    help="Battery internal resistance [ohm] (default 0.015).",
)
@click.option(
    "--directions",
    type=click.IntRange(4, 360),
    default=24,
    show_default=True,
    help="Number of equally spaced body directions analysed.",
)
@click.option(
    "--distance",
    type=click.FloatRange(0.01, 1000.0),
    default=5.0,
    show_default=True,
    help="Sprint distance [m] timed in each direction.",
)
@click.option("--no-sag", is_flag=True, help="Hold the battery at its open-circuit voltage.")
@click.option(
    "--json",
    "json_file",
    type=click.Path(dir_okay=False, allow_dash=True),
    default=None,
    help="Also write the report as JSON to this file ('-': stdout, instead of the table).",
)
@click.option(
    "--out",
    "fig_file",
    type=click.Path(dir_okay=False),
    default=None,
    help="Also draw the polar plots and speed-time curves to this .png/.svg/.pdf.",
)
def drivetrain(
    robot_file,
    motor,
    gearing,
    mass,
    mu,
    motors_per_wheel,
    current_limit,
    current_limit_kind,
    efficiency,
    battery_voltage,
    battery_resistance,
    directions,
    distance,
    no_sag,
    json_file,
    fig_file,
) -> None:
    """Top speed, acceleration (motor- or traction-limited), time to DISTANCE, current draw and
    battery sag of ROBOT_FILE in every body direction, from its motors, gearing, mass and
    friction (the robot file's drivetrain: section, overridden by the options)."""
    from ..formats.drivetrain_file import check_overrides, load_drivetrain
    from ..motors.performance import analyse

    if fig_file is not None:
        from ..figures.run import FIGURE_FORMATS

        if Path(fig_file).suffix.lower().lstrip(".") not in FIGURE_FORMATS:
            raise click.BadParameter(
                f"{fig_file!r}: must end in .png, .svg or .pdf", param_hint="--out"
            )
    overrides = check_overrides(
        _options(
            motor=motor,
            gearing=gearing,
            mass=mass,
            mu=mu,
            motors_per_wheel=motors_per_wheel,
            current_limit=current_limit,
            current_limit_kind=current_limit_kind,
            efficiency=efficiency,
            battery_voltage=battery_voltage,
            battery_resistance=battery_resistance,
        ),
        "command line",
    )
    robot, dt = load_drivetrain(robot_file, overrides)
    for path, opt in ((json_file, "--json"), (fig_file, "--out")):
        if path is not None and path != "-":
            check_output_dir(path, opt, file=True)
    rep = analyse(dt, directions, distance=distance, sag=not no_sag)
    from ..simulation.drivetrain_plant import feedforward_gains

    ks, kv, ka = feedforward_gains(dt)
    data = {
        "robot": robot.name,
        "drivetrain": describe(dt),
        **rep.to_dict(),
        "feedforward": {"k_s": ks, "k_v": kv, "k_a": ka.tolist()},
    }
    if fig_file is not None:
        use_agg_backend()
        from ..figures.drivetrain import drivetrain_figure
        from ..figures.run import save_figure

        fig = drivetrain_figure(rep, title=f"{robot.name or robot_file}: {_summary(dt)}")
        save_figure(fig, fig_file, dpi=90)
    if json_file == "-":
        echo(json_text(data), nl=False)
        return
    if json_file is not None:
        write_json(json_file, data)
    _print(robot_file, robot, dt, rep)
    echo(
        f"wheel feedforward (motor model): k_S {ks:.4g} V, k_V {kv:.4g} V/(rad/s), "
        f"k_A {', '.join(f'{a:.4g}' for a in ka)} V/(rad/s^2)"
    )
    for path in (json_file, fig_file):
        if path is not None:
            echo(f"wrote {path}")


def describe(dt) -> dict:
    """The drivetrain's settings as plain data (in the JSON report)."""
    return {
        "motor": dt.motor.name,
        "gearing": dt.gearing,
        "motors_per_wheel": dt.motors_per_wheel,
        "efficiency": dt.efficiency,
        "current_limit": dt.current_limit,
        "current_limit_kind": dt.current_limit_kind,
        "battery_voltage": dt.battery.voltage,
        "battery_resistance": dt.battery.resistance,
        "mass": dt.mass,
        "moment_of_inertia": dt.moment_of_inertia,
        "wheel_inertia": dt.wheel_inertia.tolist(),
        "mu": dt.mu,
        "com_offset": list(dt.com_offset),
        "com_height": dt.com_height,
        "rolling_resistance": dt.rolling_resistance,
    }


def _summary(dt) -> str:
    lim = (
        ""
        if dt.current_limit is None
        else f", {dt.current_limit:g} A {dt.current_limit_kind} limit"
    )
    return (
        f"{dt.motors_per_wheel} x {dt.motor.name} per wheel, {dt.gearing:g}:1, "
        f"{dt.mass:g} kg, mu {dt.mu:g}{lim}"
    )


def _print(robot_file, robot, dt, rep) -> None:
    echo(f"robot: {robot.name or robot_file} ({robot.n_wheels} wheels), {_summary(dt)}")
    echo(
        f"battery {dt.battery.voltage:g} V, {dt.battery.resistance:g} ohm; efficiency "
        f"{dt.efficiency:g}; moment of inertia {dt.moment_of_inertia:.4g} kg m^2"
    )
    key = f"{rep.distance:g} m"
    echo(
        f"{'dir':>5} {'top':>7} {'accel from rest':>20} {'at half speed':>20} "
        f"{'to 99% top':>14} {key:>7} {'peak':>6} {'min':>6}"
    )
    echo(
        f"{'[deg]':>5} {'[m/s]':>7} {'[m/s^2]':>20} {'[m/s^2]':>20} "
        f"{'[s]    [m]':>14} {'[s]':>7} {'[A]':>6} {'[V]':>6}"
    )
    deg = rep.directions_deg
    rows = [j for j in range(len(deg)) if any(abs(deg[j] - t) < 1e-9 for t in _TABLE_DEG)]
    for j in rows or range(len(deg)):
        echo(
            f"{deg[j]:5.0f} {rep.top_speed[j]:7.3f} "
            f"{rep.acceleration[j]:7.3f} {rep.binding[j]:>12} "
            f"{rep.acceleration_at_half_speed[j]:7.3f} {rep.binding_at_half_speed[j]:>12} "
            f"{rep.time_to_top_speed[j]:6.3f} {rep.distance_to_top_speed[j]:7.3f} "
            f"{rep.time_to_distance[j]:7.3f} {rep.peak_battery_current[j]:6.0f} "
            f"{rep.min_bus_voltage[j]:6.2f}"
        )
    v = rep.top_speed  # the first of equal speeds (to rounding), not the last
    fast = int(np.argmax(v >= v.max() * (1 - 1e-9)))
    slow = int(np.argmax(v <= v.min() * (1 + 1e-9)))
    echo(
        f"top speed {rep.top_speed[fast]:.4g} m/s at {deg[fast]:g} deg, "
        f"{rep.top_speed[slow]:.4g} m/s at {deg[slow]:g} deg; {key} in "
        f"{rep.time_to_distance.min():.3f} to {rep.time_to_distance.max():.3f} s"
    )
    echo(
        f"rotation rate {rep.rotation_rate:.4g} rad/s ({math.degrees(rep.rotation_rate):.4g}"
        f" deg/s) in place, no load"
    )
    echo(
        f"implied limits: wheel_speed_limit {rep.wheel_speed_limit[0]:.4g} rad/s (no-load "
        f"wheel speed), wheel_acceleration_limit {rep.wheel_acceleration_limit:.4g} "
        f"rad/s^2 (reached from rest in every direction)"
    )
