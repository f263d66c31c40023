"""The paper on a real robot: the six scenarios of Sec V re-run with the wheel limits a robot of
the paper's size has, the paper's two laws (with the direction-keeping saturation) against the
decoupled law and MPC; and the Fig. 11 figure-8 over a range of wheel-speed limits.

The limits (:class:`RealLimits`)
--------------------------------
* Wheel speed: a 312 rpm gear-motor (a common 12 V class of planetary gear-motor for robots of
  this size, e.g. 19.2:1 on a 6000 rpm motor) → 312·2π/60 = 32.7 rad/s; with the paper's 5 cm
  wheels that is 1.63 m/s, a brisk indoor robot.
* Wheel acceleration: traction, not torque, limits a light robot: a wheel cannot push harder than
  μ·g of the load it carries, so the rim accelerates at most μ·g and the wheel at μ·g / r; with
  μ = 0.6 (rubber rollers on a hard floor) and r = 0.05 m: 117.7 rad/s² (5.9 m/s²).  (A motor
  with 2.4 N·m stall torque on a 10 kg four-wheel robot could give 4·2.4/0.05/10 = 19 m/s²: the
  tyres, not the motor, set the limit.)

The paper's moving targets (Eq.51–52) run at up to 12.6 m/s (Fig. 10), 9.8 m/s (Fig. 11) and
25 m/s (Fig. 12): far beyond such a robot.  On them every law is at its limits all the time;
what is compared there is how gracefully each degrades.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..data import example_path

__all__ = [
    "RealLimits",
    "SEC_V_SCENARIOS",
    "run_real_robot",
    "limit_sweep",
    "plot_sweep",
    "time_optimal_lap",
    "real_robot_section",
    "DEFAULT_SWEEP",
]

#: The model-based scenario file of each figure of Sec V (examples/scenarios/).
SEC_V_SCENARIOS = (
    "fig07_three_omni_static_model",
    "fig08_four_mecanum_static_model",
    "fig09_six_omni_static_model",
    "fig10_three_omni_circle_model",
    "fig11_four_mecanum_eight_model",
    "fig12_six_omni_sinusoid_model",
)
#: Wheel-speed limits [rad/s] of the Fig. 11 sweep (with 3000 rad/s²).
DEFAULT_SWEEP = tuple(range(150, 351, 10))
_G = 9.81


@dataclass(frozen=True)
class RealLimits:
    """Wheel limits of a real robot of the paper's size (module documentation)."""

    rated_speed_rpm: float = 312.0
    friction: float = 0.6

    @property
    def wheel_speed_limit(self) -> float:
        """[rad/s]"""
        return self.rated_speed_rpm * 2.0 * math.pi / 60.0

    def wheel_acceleration_limit(self, robot) -> float:
        """μ·g / r_max [rad/s²] (the largest wheel slips first)."""
        return self.friction * _G / float(np.max(robot.radii))


def _scenario_dir() -> Path:
    return example_path("scenarios")


def run_real_robot(
    scenario_dir=None,
    controllers=("exponential", "pi", "decoupled", "mpc"),
    limits: RealLimits = RealLimits(),
    transient: float = 2.0,
) -> dict:
    """The six Sec V scenarios with ``limits``: ``{stem: Comparison.to_dict()}`` plus
    ``"limits"``.  ``scenario_dir`` defaults to the repository's examples/scenarios."""
    from .comparison import compare
    from ..formats.scenario import load_scenario

    folder = Path(scenario_dir) if scenario_dir is not None else _scenario_dir()
    out = {
        "limits": {
            "wheel_speed_limit": limits.wheel_speed_limit,
            "rated_speed_rpm": limits.rated_speed_rpm,
            "friction": limits.friction,
        }
    }
    for stem in SEC_V_SCENARIOS:
        sc = load_scenario(folder / f"{stem}.yaml")
        sc = replace(
            sc,
            wheel_speed_limit=limits.wheel_speed_limit,
            wheel_acceleration_limit=limits.wheel_acceleration_limit(sc.robot),
        )
        out[stem] = compare(sc, controllers, transient=transient).to_dict()
    return out


def limit_sweep(
    scenario_path=None,
    speed_limits=DEFAULT_SWEEP,
    acceleration_limit=3000.0,
    controllers=("exponential", "decoupled", "mpc"),
    transient: float = 2.0,
) -> dict:
    """The Fig. 11 figure-8 (or ``scenario_path``) for each wheel-speed limit:
    ``{"limits": [...], "rows": {controller: [ComparisonRow dict per limit]}}``."""
    from .comparison import compare
    from ..formats.scenario import load_scenario

    path = scenario_path or _scenario_dir() / "fig11_four_mecanum_eight_model.yaml"
    base = load_scenario(path)
    rows = {c: [] for c in controllers}
    for lim in speed_limits:
        sc = replace(
            base, wheel_speed_limit=float(lim), wheel_acceleration_limit=float(acceleration_limit)
        )
        table = compare(sc, controllers, transient=transient)
        for c in controllers:
            rows[c].append(table.row(c).to_dict())
    return {
        "speed_limits": [float(x) for x in speed_limits],
        "acceleration_limit": float(acceleration_limit),
        "transient": transient,
        "rows": rows,
    }


def _fmt(x, digits=3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return f"{x:.{digits}g}"


def real_robot_section(numbers: dict) -> str:
    """Markdown for the report: ``numbers`` = ``{"real": run_real_robot(), "sweep":
    limit_sweep(), "time_optimal": time_optimal_lap()}`` (any may be absent)."""
    lines = ["## The paper on a real robot", ""]
    real = numbers.get("real")
    if real:
        lim = real["limits"]
        lines += [
            f"Wheel limits {lim['wheel_speed_limit']:.1f} rad/s ({lim['rated_speed_rpm']:g} "
            f"rpm gear-motor) and μ·g/r (μ = {lim['friction']:g}); RMS errors after 2 s.",
            "",
            "| scenario | controller | rms pos [m] | rms θ [rad] | settle [s] | "
            "limit active [s] | step p50 [ms] | flags |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for stem in SEC_V_SCENARIOS:
            if stem not in real:
                continue
            for r in real[stem]["rows"]:
                lines.append(
                    f"| {stem.split('_')[0]} | {r['controller']} | "
                    f"{_fmt(r['rms_position_error'])} | {_fmt(r['rms_heading_error'])} | "
                    f"{_fmt(r['settling_time'])} | {_fmt(r['limit_active_time'])} | "
                    f"{_fmt(r['step_time_median'] * 1e3)} | {r['flagged_steps']} |"
                )
        lines += [
            "",
            "What following each moving target exactly asks of the wheels "
            "(`omnikin.wheel_demand`; a static target asks for nothing: a robot on it "
            "stands still):",
            "",
            "| scenario | peak wheel speed [rad/s] | × limit | peak wheel acceleration "
            "[rad/s²] | × limit | samples beyond the speed limit |",
            "|---|---|---|---|---|---|",
        ]
        for stem in SEC_V_SCENARIOS:
            d = real.get(stem, {}).get("target_demand")
            if d and d["peak_speed"] > 0.0:
                lines.append(
                    f"| {stem.split('_')[0]} | {_fmt(d['peak_speed'])} | "
                    f"{_fmt(d['peak_speed'] / lim['wheel_speed_limit'], 2)} | "
                    f"{_fmt(d['peak_acceleration'])} | "
                    f"{_fmt(d['peak_acceleration'] / d['wheel_acceleration_limit'], 2)} | "
                    f"{d['over_speed_fraction']:.0%} |"
                )
        lines.append("")
    sweep = numbers.get("sweep")
    if sweep:
        names = list(sweep["rows"])
        ref = names[0]
        lines += [
            f"Fig. 11 figure-8, {sweep['acceleration_limit']:g} rad/s²: RMS position error "
            f"after {sweep['transient']:g} s [m] (ratio to {ref}).",
            "",
            "| limit [rad/s] | " + " | ".join(names) + " |",
            "|---|" + "---|" * len(names),
        ]
        for i, lim in enumerate(sweep["speed_limits"]):
            base = sweep["rows"][ref][i]["rms_position_error"]
            cells = [
                f"{_fmt(sweep['rows'][n][i]['rms_position_error'])}"
                + ("" if n == ref else f" ({sweep['rows'][n][i]['rms_position_error'] / base:.2f})")
                for n in names
            ]
            lines.append(f"| {lim:g} | " + " | ".join(cells) + " |")
        lines.append("")
    lap = numbers.get("time_optimal")
    if lap:
        names = list(lap["rows"])
        lines += [
            f"Fig. 11 path re-timed to the limits (time-optimal, {lap['acceleration_limit']:g} "
            "rad/s², from rest to rest; the paper's lap takes 1 s): lap time and RMS "
            "position error over the lap [m].",
            "",
            "| limit [rad/s] | lap [s] | " + " | ".join(names) + " |",
            "|---|---|" + "---|" * len(names),
        ]
        for i, lim in enumerate(lap["speed_limits"]):
            lines.append(
                f"| {lim:g} | {lap['lap_time'][i]:.3f} | "
                + " | ".join(_fmt(lap["rows"][n][i]["rms_position_error"]) for n in names)
                + " |"
            )
        lines.append("")
    return "\n".join(lines)


def plot_sweep(sweep: dict, ax=None):
    """RMS position error against the wheel-speed limit, one line per controller (log scale).
    Returns the axes (matplotlib, imported here)."""
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 3.4))
    for name, rows in sweep["rows"].items():
        ax.semilogy(
            sweep["speed_limits"],
            [r["rms_position_error"] for r in rows],
            "o-",
            ms=3,
            lw=1,
            label=name,
        )
    ax.set_xlabel("wheel-speed limit [rad/s]")
    ax.set_ylabel("RMS position error [m]")
    ax.set_title(
        f"Fig. 11 figure-8, {sweep['acceleration_limit']:g} rad/s², after {sweep['transient']:g} s",
        fontsize=9,
    )
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    return ax


def time_optimal_lap(
    speed_limits=(150, 200, 250, 300, 350),
    acceleration_limit=3000.0,
    controllers=("exponential", "decoupled", "mpc"),
    scenario_path=None,
    samples: int = 201,
) -> dict:
    """The other way to meet the limits: re-time one lap of the Fig. 11 figure-8 (the target's
    poses over its 1 s period, tangent heading) with :func:`omnikin.time_optimal_trajectory`
    (issue 11; needs ``omnikin[planning]``), then track it from its start, at rest, with each
    controller.  Returns ``{"speed_limits", "lap_time": [s per limit], "rows": {controller:
    [ComparisonRow dict per limit]}}``; the paper's lap takes 1 s."""
    from .comparison import compare
    from ..planning import time_optimal_trajectory
    from ..formats.scenario import load_scenario

    path = scenario_path or _scenario_dir() / "fig11_four_mecanum_eight_model.yaml"
    base = load_scenario(path)
    poses, _ = base.target.evaluate(np.linspace(0.0, 1.0, samples))
    laps, rows = [], {c: [] for c in controllers}
    for lim in speed_limits:
        traj = time_optimal_trajectory(
            base.robot,
            poses,
            wheel_speed_limit=float(lim),
            wheel_acceleration_limit=float(acceleration_limit),
            dt=base.dt,
        )
        laps.append(float(traj.duration))
        sc = replace(
            base,
            target=traj,
            initial_pose=tuple(float(x) for x in poses[0]),
            duration=float(traj.duration),
            wheel_speed_limit=float(lim),
            wheel_acceleration_limit=float(acceleration_limit),
        )
        table = compare(sc, controllers, transient=0.0)
        for c in controllers:
            rows[c].append(table.row(c).to_dict())
    return {
        "speed_limits": [float(x) for x in speed_limits],
        "acceleration_limit": float(acceleration_limit),
        "lap_time": laps,
        "rows": rows,
    }
