"""``omnikin physics ROBOT.yaml``: the kinematics checked on a roller-level MuJoCo model."""

from __future__ import annotations

import math
from pathlib import Path

import click

from ..formats.robot_file import load_robot
from ..kinematics.swerve import SwerveRobot
from ..errors import SimulationError
from ..files import atomic_path
from ..budget import check_physics
from ._common import check_output_dir, check_output_files, echo, output_path, use_agg_backend
from ..files import write_json
from ._lists import Whole

#: Error bounds of the acceptance test (docs/physics.md): omni-only robots, robots with mecanum.
OMNI_BOUND = 0.02
MECANUM_BOUND = 0.03


def acceptance_bound(robot) -> float:
    """2 % for a robot of omni wheels only, 3 % once any wheel is a mecanum wheel."""
    return OMNI_BOUND if all(w.kind == "omni" for w in robot.wheels) else MECANUM_BOUND


def _scenarios():
    """The closed-loop scenarios drawn by ``--out``: (file suffix, title, target, x0, duration).

    Gentle enough for μ = 1 (peak speed ≈ 1 m/s); the paper's own targets need 4–25 m/s.
    """
    from ..targets import StaticTarget, TrajectoryTarget

    circle = TrajectoryTarget.from_expressions(
        "0.5*cos(2*pi*t/10)", "0.5*sin(2*pi*t/10)", name="circle r = 0.5 m, period 10 s"
    )
    return [
        (
            "static",
            "static target (1 m, 0.5 m, 90°) from the origin",
            StaticTarget((1.0, 0.5, math.pi / 2)),
            (0.0, 0.0, 0.0),
            10.0,
        ),
        ("moving", "moving target: circle r = 0.5 m, period 10 s", circle, (0.3, -0.2, 1.0), 12.0),
    ]


def _closed_loop_figures(pm, out_dir: str, stem: str, kinematics=None) -> list[tuple[Path, str]]:
    use_agg_backend()
    import numpy as np

    from ..control.laws import ExponentialController, PIController
    from ..physics import closed_loop, comparison_figure
    from ..simulation.simulate import simulate

    written = []
    controllers = (
        ("model-based λ = 0.8", ExponentialController(gain=0.8)),
        ("P-I kp = 0.8, ki = 0.4", PIController(kp=0.8, ki=0.4)),
    )
    for suffix, title, target, x0, duration in _scenarios():
        runs, notes = [], []
        for label, ctrl in controllers:
            ideal = simulate(pm.robot, ctrl, target, x0, duration, 0.01)
            phys = closed_loop(pm, ctrl, target, x0, duration, 0.01, kinematics=kinematics)
            runs.append((label, ideal, phys))
            gap = float(np.max(np.hypot(*(phys.pose[:, :2] - ideal.pose[:, :2]).T)))
            notes.append(
                f"{label}: final |e_xy| ideal {np.hypot(*ideal.error[-1, :2]):.4f} m, "
                f"physics {np.hypot(*phys.error[-1, :2]):.4f} m; largest gap between "
                f"the paths {gap:.4f} m"
            )
        how = ", corrected kinematics" if kinematics is not None else ""
        fig = comparison_figure(
            runs,
            title=f"{pm.robot.name or stem}: {title} — ideal plant "
            f"vs MuJoCo ({pm.rollers} rollers per wheel{how})",
        )
        path = output_path(out_dir, f"{stem}_physics_{suffix}.png")
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=100)
        written.append((path, "; ".join(notes)))
    return written


@click.command()
@click.argument("robot_file", type=click.Path(dir_okay=False))
@click.option(
    "--rollers", type=Whole(), default=None, help="Passive rollers per wheel (>= 3; default 12)."
)
@click.option(
    "--corrected",
    is_flag=True,
    help="Command with the finite-roller corrected kinematics (effective β), open and closed loop.",
)
@click.option(
    "--json",
    "json_out",
    type=click.Path(dir_okay=False),
    default=None,
    help="Write {cases, max_error, real_time_factor} as JSON to this file.",
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default=None,
    help="Folder for the closed-loop figures (ideal plant vs physics).",
)
def physics(
    robot_file: str, rollers: int | None, corrected: bool, json_out: str | None, out_dir: str | None
) -> None:
    """Check the kinematics of ROBOT_FILE on a roller-level MuJoCo model.

    Twelve body twists are commanded open loop as u = G_b·ξ; the table shows the commanded and
    the achieved twist (chassis, averaged after settling) and the error
    ‖Δ(v_x, v_y, L·ω)‖/‖(v_x, v_y, L·ω)‖ with L the RMS wheel distance.

    Exit status: 0 when the largest error is within the bound (2 % omni, 3 % with mecanum
    wheels), 1 when it is above (the outputs are still written), 2 on bad input.

    A swerve robot gets a model with a steer and a drive hinge per module (a standard wheel with
    friction); its twelve twists are commanded as module states; bound 2 %.
    """
    from ..physics import DEFAULT_ROLLERS, MIN_ROLLERS, corrected_robot, load_model, open_loop

    n = DEFAULT_ROLLERS if rollers is None else rollers
    if n < MIN_ROLLERS:
        raise SimulationError(f"--rollers = {n}: must be >= {MIN_ROLLERS} (rollers per wheel)")
    robot = load_robot(robot_file, swerve=True)
    check_output_files([json_out], inputs=[robot_file], option="--json")  # before any work
    if isinstance(robot, SwerveRobot):
        from ._swerve import run_physics

        if rollers is not None or corrected or out_dir is not None:
            raise click.UsageError(
                "--rollers, --corrected and --out are for omni/mecanum robots "
                "(a swerve model has standard wheels, no rollers)"
            )
        run_physics(robot, robot_file, json_out, OMNI_BOUND)
        return
    figures = (
        []
        if out_dir is None
        else [
            output_path(out_dir, f"{Path(robot_file).stem}_physics_{s[0]}.png")
            for s in _scenarios()
        ]
    )
    if out_dir is not None:
        check_output_dir(out_dir)
    check_output_files([json_out], inputs=[robot_file], option="--json")  # before any work
    check_output_files([json_out, *figures], inputs=[robot_file])
    check_physics(n, robot.n_wheels)  # bodies of the MuJoCo model, before building it
    pm = load_model(robot, rollers=n)
    kin = corrected_robot(robot, n) if corrected else None
    report = open_loop(pm, kinematics=kin)
    bound = acceptance_bound(robot)
    length = robot.characteristic_length
    echo(
        f"robot: {robot.name or robot_file} ({robot.n_wheels} wheels), {n} rollers per "
        f"wheel, timestep {pm.timestep * 1e3:g} ms, L = {length:.4f} m"
        + (", corrected kinematics" if corrected else "")
    )
    echo(
        f"{'case':>4}  {'commanded (vx, vy, w)':>28}  {'achieved (vx, vy, w)':>28}  "
        f"{'error':>7}  {'slip':>6}"
    )
    for i, c in enumerate(report.cases, start=1):
        cmd = ", ".join(f"{v:7.4f}" for v in c.commanded)
        ach = ", ".join(f"{v:7.4f}" for v in c.achieved)
        echo(f"{i:>4}  ({cmd})  ({ach})  {c.error * 100:6.3f}%  {c.slip_error * 100:5.2f}%")
    verdict = "within" if report.max_error <= bound else "ABOVE"
    echo(
        f"max error: {report.max_error * 100:.3f} % ({verdict} the {bound * 100:g} % "
        f"bound for {'omni' if bound == OMNI_BOUND else 'mecanum'} robots)"
    )
    echo(
        f"real-time factor: {report.real_time_factor:.1f}x "
        f"({report.sim_time:g} s simulated in {report.wall_time:.2f} s)"
    )
    if json_out is not None:
        write_json(json_out, report.to_dict())
        echo(f"wrote {json_out}")
    if out_dir is not None:
        for path, note in _closed_loop_figures(pm, out_dir, Path(robot_file).stem, kin):
            echo(f"wrote {path} ({note})")
    if report.max_error > bound:
        echo(
            f"omnikin: physics check failed: max error {report.max_error * 100:.3f} % is "
            f"above the {bound * 100:g} % bound",
            err=True,
        )
        raise click.exceptions.Exit(1)
