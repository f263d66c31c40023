"""``omnikin simulate SCENARIO.yaml --out DIR``: one run → CSV + metrics JSON."""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import click

from ..formats.scenario import load_scenario
from ..simulation.simulate import time_grid
from .._checks import printable, show
from ._plan import echo_plan
from ..budget import check_csv_disk
from ..errors import ConfigError
from ._common import (
    RESERVED_STEMS,
    check_output_dir,
    check_output_files,
    echo,
    output_path,
    progress_bar,
    warn_target_demand,
)
from ..simulation.metrics import estimate_metrics
from ..files import atomic_paths, errors_name, json_text
from ._lists import NUMBER, Whole


def describe(scenario) -> dict:
    c = scenario.controller
    gains = {k: getattr(c, k) for k in ("gain", "kp", "ki") if hasattr(c, k)}
    return {
        "name": scenario.name,
        "robot": scenario.robot.name,
        "n_wheels": scenario.robot.n_wheels,
        "controller": {"type": type(c).__name__, **gains, "wrap_heading": c.wrap_heading},
        "initial_pose": list(scenario.initial_pose),
        "duration": scenario.duration,
        "dt": scenario.dt,
        "integrator": scenario.integrator,
        "wheel_speed_limit": scenario.wheel_speed_limit,
        "motor_time_constant": scenario.motor_time_constant,
        **_drivetrain(scenario),
    }


def _drivetrain(scenario) -> dict:
    """The ``drivetrain`` entry of a scenario whose robot has a drivetrain: section."""
    if getattr(scenario, "drivetrain", None) is None:
        return {}
    from .drivetrain import describe as describe_drivetrain

    lim = scenario.drivetrain_limits
    return {
        "wheel_acceleration_limit": scenario.wheel_acceleration_limit,
        "drivetrain": {
            **describe_drivetrain(scenario.drivetrain),
            "replaced_wheel_speed_limit": lim.replaced_speed_limit,
            "replaced_wheel_acceleration_limit": lim.replaced_acceleration_limit,
        },
    }


@click.command()
@click.argument("scenario_file", type=click.Path(dir_okay=False))
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="out",
    show_default=True,
    help="Folder for <scenario>.csv and <scenario>.metrics.json.",
)
@click.option(
    "--rel-tol",
    type=NUMBER,
    default=0.02,
    show_default=True,
    help="Settling band relative to each initial error component.",
)
@click.option(
    "--abs-tol",
    type=NUMBER,
    default=1e-3,
    show_default=True,
    help="Absolute floor of the settling band (m, rad).",
)
@click.option(
    "--log",
    "log_file",
    type=click.Path(),
    default=None,  # a .bag is a folder
    help="Also write the run as a log: NAME.mcap (Foxglove MCAP, needs omnikin[ros]) "
    "or NAME.bag (a ROS 2 bag folder, MCAP storage, for ros2 bag play; needs "
    "omnikin[logs]).",
)
@click.option(
    "--log-every",
    type=Whole(low=1),
    default=1,
    show_default=True,
    help="Log every k-th sample to the --log file.",
)
def simulate(
    scenario_file: str,
    out_dir: str,
    rel_tol: float,
    abs_tol: float,
    log_file: str | None,
    log_every: int,
) -> None:
    """Simulate SCENARIO_FILE; write the samples (CSV) and the metrics (JSON) into --out."""
    for name, v in (("--rel-tol", rel_tol), ("--abs-tol", abs_tol)):
        if not (math.isfinite(v) and v > 0):
            raise click.BadParameter(f"{show(v)}: must be a finite number > 0", param_hint=name)
    bag = log_file is not None and Path(log_file).suffix == ".bag"
    if bag:
        from ..interop.bag_write import check_bag_output
        from ..interop.bags import require_rosbags

        check_bag_output(log_file)
        require_rosbags()
    elif log_file is not None:
        from ..interop.mcap_log import require_mcap

        if Path(log_file).suffix != ".mcap":
            raise click.BadParameter(
                f"{log_file!r}: the file name must end in .mcap (Foxglove "
                f"MCAP) or .bag (ROS 2 bag)",
                param_hint="--log",
            )
        check_output_dir(log_file, "--log", file=True)
        require_mcap()
    scenario = load_scenario(scenario_file, swerve=True)
    stem = Path(scenario_file).stem
    if stem.endswith(RESERVED_STEMS):  # x.sweep.csv is sweep's output for x.yaml
        raise ConfigError(
            f"{printable(scenario_file)}: a scenario named '*{stem[stem.rindex('.') :]}"
            f".yaml' would write {printable(stem)}.csv, a name another command "
            f"uses for its output: rename the file"
        )
    csv_path = output_path(out_dir, f"{stem}.csv")
    json_path = output_path(out_dir, f"{stem}.metrics.json")
    check_output_dir(out_dir)
    check_output_files([csv_path, json_path], inputs=[scenario_file])
    if log_file is not None and not bag:
        check_output_files([log_file], inputs=[scenario_file, csv_path, json_path], option="--log")
    steps = time_grid(scenario.duration, scenario.dt).size
    swerve = getattr(scenario.robot, "kind", None) == "swerve"  # + a_1..a_n columns
    check_csv_disk(steps, scenario.robot.n_wheels * (2 if swerve else 1))
    if getattr(scenario, "drivetrain", None) is not None:  # the motors drive the run
        echo(f"plant: {scenario.drivetrain!r}")
        assert scenario.drivetrain_limits is not None  # set with the drivetrain
        echo(scenario.drivetrain_limits.describe())
    warn_target_demand(scenario, scenario_file)
    echo_plan(scenario, scenario_file)
    with progress_bar(f"simulating {stem}", steps) as progress:
        result = scenario.run(progress=progress)
    metrics = result.metrics(rel_tol=rel_tol, abs_tol=abs_tol)
    doc = {"scenario": describe(scenario), "metrics": metrics.to_dict()}
    sensing = estimate_metrics(result)
    if sensing is not None:  # the estimate against the truth, the slip detections
        doc["sensing"] = sensing
    report = json_text(doc)
    outputs = [csv_path, json_path] + ([] if log_file is None or bag else [Path(log_file)])
    if bag:
        from ..interop.bag_write import staged_bag, write_bag
    with (
        staged_bag(log_file) if bag else contextlib.nullcontext() as bag_tmp,
        atomic_paths(*outputs) as temps,
    ):  # all of them, or none
        csv_tmp, json_tmp = temps[:2]
        with errors_name(csv_tmp), open(csv_tmp, "w", encoding="utf-8", newline="\n") as fh:
            result.write_csv(fh)  # streamed in chunks
        json_tmp.write_bytes(report.encode("utf-8"))
        if bag:
            write_bag(result, bag_tmp, every=log_every)
        elif log_file is not None:
            from ..interop.mcap_log import write_mcap

            write_mcap(result, temps[2], every=log_every)
    settle = (
        f"{metrics.settling_time:.4g} s"
        if math.isfinite(metrics.settling_time)
        else "not within the run"
    )
    echo(
        f"{stem}: {steps} steps; settling time {settle} "
        f"(band max({rel_tol:g}*|e0|, {abs_tol:g})); final error "
        f"({', '.join(f'{x:.3g}' for x in metrics.final_error)}); peak |u| "
        f"{metrics.peak_wheel_speed:.4g} rad/s"
    )
    echo(
        f"wrote {csv_path} and {json_path}"
        + (
            ""
            if log_file is None
            else f" and {log_file} (ROS 2 bag, MCAP storage: ros2 bag play {log_file})"
            if bag
            else f" and {log_file} (MCAP, for Foxglove)"
        )
    )
