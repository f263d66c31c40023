"""Draw the figures of docs/limits.md: ``python docs/limits_figures.py`` (writes docs/figures/)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np

import omnikin
from omnikin.figures.limits import limits_figure, trajectory_figure

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "docs" / "figures"
LIMIT, ACC = 60.0, 300.0


def main() -> None:
    OUT.mkdir(exist_ok=True)
    for path in sorted((ROOT / "examples" / "robots").glob("*.yaml")):
        robot = omnikin.load_robot(path)
        region = omnikin.feasible_region(robot, LIMIT)
        fig = limits_figure(
            region, title=f"{robot.name}: feasible body twists, |u_i| ≤ {LIMIT:g} rad/s"
        )
        fig.savefig(OUT / f"limits_{path.stem}.png", dpi=60)
    robot = omnikin.load_robot(ROOT / "examples" / "robots" / "four_mecanum.yaml")
    poses = np.array(
        [
            [0.0, 0.0, 0.0],
            [1.5, 0.5, np.pi / 4],
            [3.0, 0.0, np.pi / 2],
            [3.0, 2.0, np.pi],
            [0.5, 2.0, np.pi],
        ]
    )
    traj = omnikin.time_optimal_trajectory(
        robot, poses, wheel_speed_limit=LIMIT, wheel_acceleration_limit=ACC
    )
    fig = trajectory_figure(
        traj,
        title=f"four mecanum through 5 poses: |u_i| ≤ {LIMIT:g} rad/s, |du_i/dt| ≤ {ACC:g} rad/s²",
    )
    fig.savefig(OUT / "limits_trajectory.png", dpi=60)


if __name__ == "__main__":
    main()
