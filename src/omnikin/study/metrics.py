"""The metrics a study can keep per case: name → unit, sense (which way is better), meaning.

Run metrics come from the run (the batch engine's or the physics loop's, the definitions of
:mod:`omnikin.simulation.metrics`, on the TRUE pose also when the controller sees an estimate);
design metrics come from the robot alone; estimation metrics compare a sensing case's estimate
with the true pose (:func:`omnikin.study.sensing.estimation_metrics`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["StudyMetric", "METRICS", "top_speed_slowest", "design_metrics", "run_metrics"]


@dataclass(frozen=True)
class StudyMetric:
    """A column of the results table: ``sense`` is ``"min"`` or ``"max"`` (the better way);
    ``needs`` names what the base scenario must have besides (``estimator``, ``slip_detector``,
    ``slip_events``)."""

    name: str
    unit: str
    sense: str
    meaning: str
    needs_limit: bool = False
    needs: tuple[str, ...] = ()


METRICS = {
    m.name: m
    for m in (
        StudyMetric("settling_time", "s", "min", "2 % settling time (inf: never within the run)"),
        StudyMetric("overshoot", "1", "min", "largest overshoot fraction of a component"),
        StudyMetric("iae", "m·s", "min", "∫‖e‖dt over the run"),
        StudyMetric("mean_error", "m", "min", "tracking error: mean ‖e‖ = iae / duration"),
        StudyMetric("final_error", "m", "min", "‖(e_x, e_y)‖ at the last sample"),
        StudyMetric("final_heading_error", "rad", "min", "|e_θ| at the last sample"),
        StudyMetric("peak_wheel_speed", "rad/s", "min", "max |u_i| over the run"),
        StudyMetric(
            "top_speed_slowest",
            "m/s",
            "max",
            "top translation speed in the slowest direction at the wheel speed limit",
            needs_limit=True,
        ),
        StudyMetric("condition_number", "1", "min", "condition number of G_b"),
        StudyMetric(
            "estimate_final_error",
            "m",
            "min",
            "‖(x̂ − x, ŷ − y)‖ at the last sample: the estimate's position error",
            needs=("estimator",),
        ),
        StudyMetric(
            "estimate_rms_error",
            "m",
            "min",
            "RMS over the run of ‖(x̂ − x, ŷ − y)‖",
            needs=("estimator",),
        ),
        StudyMetric(
            "estimate_final_heading_error",
            "rad",
            "min",
            "|θ̂ − θ| at the last sample (wrapped)",
            needs=("estimator",),
        ),
        StudyMetric(
            "slip_detection_rate",
            "1",
            "max",
            "injected slip events flagged during the event or its window + hold time after "
            "it, as a fraction of the events",
            needs=("slip_detector", "slip_events"),
        ),
        StudyMetric(
            "slip_false_alarms",
            "1",
            "min",
            "flagged episodes starting outside every injected event (and its window + hold time)",
            needs=("slip_detector",),
        ),
    )
}


def top_speed_slowest(robot, wheel_speed_limit: float) -> tuple[float, float]:
    """Top body speed of a pure translation (ω = 0) in its slowest direction, and that direction:
    :meth:`omnikin.feasible_region(robot, limit).slowest_direction()
    <omnikin.FeasibleRegion.slowest_direction>`, i.e. u_max / max_i ‖g_i‖ with g_i the first two
    entries of wheel i's row of G_b (Eq.25 at θ = 0).  Returns (speed [m/s], direction angle
    [rad] in the body frame).

    >>> from omnikin import presets
    >>> s, _ = top_speed_slowest(presets.four_mecanum(radius=0.05), 40.0)
    >>> round(s, 12) == round(40.0 * 0.05 * math.cos(math.pi / 4), 12)   # u_max·r·cos β
    True
    """
    from ..kinematics.feasibility import feasible_region

    slowest = feasible_region(robot, wheel_speed_limit).slowest_direction()
    return float(slowest.speed), float(slowest.angle)


def design_metrics(robot, wheel_speed_limit: float | None, names) -> dict[str, float]:
    """The design metrics among ``names`` for one robot."""
    from ..kinematics.swerve import is_swerve

    if is_swerve(robot):
        from .swerve import swerve_design_metrics

        return swerve_design_metrics(robot, wheel_speed_limit, names)
    out = {}
    if "top_speed_slowest" in names:
        out["top_speed_slowest"] = (
            math.nan
            if wheel_speed_limit is None
            else top_speed_slowest(robot, wheel_speed_limit)[0]
        )
    if "condition_number" in names:
        out["condition_number"] = float(robot.condition_number)
    return out


def run_metrics(
    settling_time, overshoot, iae, peak, final_error, duration: float, names
) -> dict[str, np.ndarray]:
    """The run metrics among ``names`` from per-run arrays (final_error of shape (N, 3))."""
    fe = np.asarray(final_error, dtype=float).reshape(-1, 3)
    table = {
        "settling_time": np.asarray(settling_time, dtype=float),
        "overshoot": np.asarray(overshoot, dtype=float),
        "iae": np.asarray(iae, dtype=float),
        "mean_error": np.asarray(iae, dtype=float) / duration,
        "final_error": np.hypot(fe[:, 0], fe[:, 1]),
        "final_heading_error": np.abs(fe[:, 2]),
        "peak_wheel_speed": np.asarray(peak, dtype=float),
    }
    return {k: v for k, v in table.items() if k in names}
