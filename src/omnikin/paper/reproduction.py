"""Reproduce the paper's Sec V: the six experiments of Figures 7–12 with both schemes, and a
report that holds each claim of the text against what omnikin measures.

Choices where the paper is silent or inconsistent (also written into the report):

* wheel radius r = 0.05 m (never given; erratum 7 — the posture does not depend on r);
* the Euler step x_{k+1} = x_k + dt·G†u (the paper's Python simulation of Eq.28) for the figures;
  the exact (SE(2), zero-order-hold) integrator is compared in the report;
* moving targets run for 12 s like the static ones (the text's 0 ≤ t < 60 s would draw 60 laps
  of a 1 s period; erratum 12), all three from the one initial pose the text gives,
  (0.2 m, 0.2 m, −30°);
* the heading error is wrapped to (−π, π] in the figures; the literal behaviour (atan2's principal
  value, no wrapping) is drawn too for the figure-8 and measured for all moving cases.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..kinematics import presets
from ..control.laws import ExponentialController, PIController
from ..errors import ConfigError
from ..simulation.simulate import simulate
from .._checks import show
from .report import render_report

__all__ = [
    "Experiment",
    "EXPERIMENTS",
    "PAPER_DT",
    "PAPER_DURATION",
    "PAPER_LAMBDA",
    "PAPER_KP",
    "PAPER_KI",
    "run_experiment",
    "measure_claims",
    "render_report",
    "reproduce",
]

PAPER_DT = 0.01
PAPER_DURATION = 12.0
PAPER_LAMBDA = 0.8
PAPER_KP = 0.8
PAPER_KI = 0.4
PAPER_INTEGRATOR = "euler"
MOVING_INITIAL_POSE = (0.2, 0.2, math.radians(-30.0))
#: Measurements "after the transient" start here [s].
TRANSIENT_END = 6.0


@dataclass(frozen=True)
class Experiment:
    """One of the paper's six experiments (one figure)."""

    figure: int
    robot: str  # preset name
    kind: str  # "static" | "moving"
    initial_pose: tuple
    target_pose: tuple | None  # static target (x*, y*, θ*) or None for the moving target
    title: str

    @property
    def stem(self) -> str:
        return f"fig{self.figure:02d}"

    def make_robot(self):
        return presets.PRESETS[self.robot]()

    def make_target(self, printed: bool = False):
        from ..targets import PrintedPaperTarget, StaticTarget, paper_moving_target

        if self.kind == "static":
            assert self.target_pose is not None  # every static experiment has its pose
            return StaticTarget(self.target_pose)
        return PrintedPaperTarget(self.robot) if printed else paper_moving_target(self.robot)


_D = math.radians
EXPERIMENTS = (
    Experiment(
        7,
        "three_omni",
        "static",
        (0.2, 0.2, _D(-90)),
        (7.5, 8.0, _D(170)),
        "Fig. 7: three omni wheels, static target",
    ),
    Experiment(
        8,
        "four_mecanum",
        "static",
        (0.2, 0.2, _D(-30)),
        (-5.0, -8.0, _D(90)),
        "Fig. 8: four mecanum wheels, static target",
    ),
    Experiment(
        9,
        "six_omni",
        "static",
        (0.0, 0.0, 0.0),
        (5.0, 3.0, _D(135)),
        "Fig. 9: six omni wheels, static target",
    ),
    Experiment(
        10,
        "three_omni",
        "moving",
        MOVING_INITIAL_POSE,
        None,
        "Fig. 10: three omni wheels, moving target (circle)",
    ),
    Experiment(
        11,
        "four_mecanum",
        "moving",
        MOVING_INITIAL_POSE,
        None,
        "Fig. 11: four mecanum wheels, moving target (figure-8)",
    ),
    Experiment(
        12,
        "six_omni",
        "moving",
        MOVING_INITIAL_POSE,
        None,
        "Fig. 12: six omni wheels, moving target (sinusoid)",
    ),
)


def paper_controllers(wrap_heading: bool = True):
    """Scheme 1 (λ = 0.8) and Scheme 2 (k_p = 0.8, k_i = 0.4) of Sec V.A."""
    return (
        ExponentialController(PAPER_LAMBDA, wrap_heading=wrap_heading),
        PIController(PAPER_KP, PAPER_KI, wrap_heading=wrap_heading),
    )


def run_experiment(
    exp: Experiment,
    *,
    wrap_heading: bool = True,
    integrator: str = PAPER_INTEGRATOR,
    printed: bool = False,
    robot=None,
    dt: float = PAPER_DT,
):
    """Both schemes on one experiment → (model-based result, P-I result)."""
    robot = robot or exp.make_robot()
    target = exp.make_target(printed=printed)
    return tuple(
        simulate(robot, c, target, exp.initial_pose, PAPER_DURATION, dt, integrator=integrator)
        for c in paper_controllers(wrap_heading)
    )


# ----------------------------------------------------------------------------------- measuring
def _after(result, t0=TRANSIENT_END):
    return result.t >= t0


def _pos_err(result):
    return np.linalg.norm(result.error[:, :2], axis=1)


def _exp_rate(result):
    """Fitted decay rate of ln‖e‖ over the first 8 s (a straight line if exponential)."""
    norm = np.linalg.norm(result.error, axis=1)
    sel = (result.t <= 8.0) & (norm > 1e-9)
    slope, _ = np.polyfit(result.t[sel], np.log(norm[sel]), 1)
    resid = np.log(norm[sel]) - np.polyval(
        np.polyfit(result.t[sel], np.log(norm[sel]), 1), result.t[sel]
    )
    return float(-slope), float(np.max(np.abs(resid)))


def _monotone(result) -> bool:
    norm = np.linalg.norm(result.error, axis=1)
    return bool(np.all(np.diff(norm) <= 1e-12))


def _heading_jumps(result) -> int:
    return int(np.sum(np.abs(np.diff(result.error[:, 2])) > math.pi))


def _peak_u_after(result, t0=TRANSIENT_END) -> float:
    return float(np.max(np.abs(result.wheel_speeds[_after(result, t0)])))


def measure_claims(runs: dict, extra: dict) -> dict:
    """Numbers of the report from the simulation results (plain data, JSON-ready)."""
    out = {"static": {}, "moving": {}, "errata": {}, "settings": {}}
    tolerances = (0.05, 0.02, 0.01)
    for exp in EXPERIMENTS:
        model, pi = runs[exp.stem]
        entry: dict[str, Any] = {"title": exp.title}  # JSON-ready: a title and a dict per law
        for name, res in (("model_based", model), ("pi", pi)):
            m = res.metrics()
            rate, resid = _exp_rate(res)
            entry[name] = {
                "settling_time": {
                    f"{tol:g}": res.metrics(rel_tol=tol).settling_time for tol in tolerances
                },
                "settling_time_1cm": res.metrics(rel_tol=1e-12, abs_tol=0.01).settling_time,
                "overshoot": m.overshoot,
                "final_error": list(m.final_error),
                "peak_wheel_speed": m.peak_wheel_speed,
                "final_wheel_speed": float(np.max(np.abs(res.wheel_speeds[-1]))),
                "error_norm_monotone": _monotone(res),
                "log_error_decay_rate": rate,
                "log_error_fit_max_residual": resid,
                "position_error_at_10s": float(_pos_err(res)[np.argmin(np.abs(res.t - 10.0))]),
                "position_error_rms_after_transient": float(
                    np.sqrt(np.mean(_pos_err(res)[_after(res)] ** 2))
                ),
                "heading_error_max_after_transient": float(
                    np.max(np.abs(res.error[_after(res), 2]))
                ),
                "peak_wheel_speed_after_transient": _peak_u_after(res),
                "heading_rate_min": float(np.min(np.diff(res.pose[:, 2]))) / res.dt,
            }
            if exp.kind == "moving":
                after = _after(res)
                robot = res.robot
                th = res.pose[after, 2]
                ff = robot.wheel_speeds(res.reference_velocity[after], th)
                ff_turn = robot.wheel_speeds(res.reference_velocity[after] * [0.0, 0.0, 1.0], th)
                fb = res.wheel_speeds[after] - ff
                rate = np.abs(res.reference_velocity[:, 2])
                peaks = (
                    (rate[1:-1] > rate[:-2])
                    & (rate[1:-1] >= rate[2:])
                    & (rate[1:-1] > 0.5 * rate.max())
                )
                entry[name].update(
                    {
                        "target_heading_rate_peak": float(rate.max()),
                        "target_heading_rate_peaks_count": int(np.sum(peaks)),
                        "peak_wheel_speed_feedforward_after_transient": float(np.max(np.abs(ff))),
                        "peak_wheel_speed_feedforward_turning_after_transient": float(
                            np.max(np.abs(ff_turn))
                        ),
                        "peak_wheel_speed_feedback_after_transient": float(np.max(np.abs(fb))),
                    }
                )
        out[exp.kind][exp.stem] = entry
    for stem, (model, pi) in extra["literal"].items():
        out["errata"].setdefault("heading_wrap", {})[stem] = {
            name: {
                "heading_error_jumps_literal": _heading_jumps(lit),
                "heading_error_jumps_wrapped": _heading_jumps(wrp),
                "peak_wheel_speed_after_transient_literal": _peak_u_after(lit),
                "peak_wheel_speed_after_transient_wrapped": _peak_u_after(wrp),
            }
            for name, lit, wrp in (("model_based", model, runs[stem][0]), ("pi", pi, runs[stem][1]))
        }
    for stem, (model, pi) in extra["printed"].items():
        out["errata"].setdefault("printed_derivatives", {})[stem] = {
            name: {
                "position_error_rms_after_transient_printed": float(
                    np.sqrt(np.mean(_pos_err(p)[_after(p)] ** 2))
                ),
                "position_error_rms_after_transient_corrected": float(
                    np.sqrt(np.mean(_pos_err(c)[_after(c)] ** 2))
                ),
                "peak_wheel_speed_printed": float(np.max(np.abs(p.wheel_speeds))),
                "peak_wheel_speed_corrected": float(np.max(np.abs(c.wheel_speeds))),
            }
            for name, p, c in (("model_based", model, runs[stem][0]), ("pi", pi, runs[stem][1]))
        }
    ex = {}
    for stem, (model, pi) in extra["exact"].items():
        ex[stem] = {
            name: float(np.max(np.abs(a.pose - b.pose)))
            for name, a, b in (("model_based", model, runs[stem][0]), ("pi", pi, runs[stem][1]))
        }
    out["errata"]["integrator_max_pose_difference"] = ex
    out["errata"]["exact_integrator_rms_position_error_after_transient"] = {
        stem: float(np.sqrt(np.mean(_pos_err(model)[_after(model)] ** 2)))
        for stem, (model, _pi) in extra["exact"].items()
        if stem in extra["literal"]
    }
    out["errata"]["dt_floor"] = extra["dt_floor"]
    out["errata"]["radius_independence"] = extra["radius"]
    out["errata"]["kinematics"] = extra["kinematics"]
    out["settings"] = {
        "dt": PAPER_DT,
        "duration": PAPER_DURATION,
        "lambda": PAPER_LAMBDA,
        "kp": PAPER_KP,
        "ki": PAPER_KI,
        "integrator": PAPER_INTEGRATOR,
        "wheel_radius": presets.DEFAULT_RADIUS,
        "moving_initial_pose": list(MOVING_INITIAL_POSE),
        "transient_end": TRANSIENT_END,
        "settling_band": "per component max(rel*|e_c(0)|, 1e-3)",
    }
    return out


def _kinematics_errata() -> dict:
    """Erratum 1 (Eq.39 row 1) and erratum 2 (Eq.28) measured on the presets."""
    three = presets.three_omni()
    th = np.linspace(-math.pi, math.pi, 721)
    g = three.inverse_jacobian(th)
    r, l = presets.DEFAULT_RADIUS, 0.5
    printed = (
        np.stack(
            [np.cos(th + 2 * math.pi / 3), np.sin(th + 2 * math.pi / 3), np.full_like(th, l)],
            axis=-1,
        )
        / r
    )
    corrected = (
        np.stack(
            [np.cos(th + 5 * math.pi / 6), np.sin(th + 5 * math.pi / 6), np.full_like(th, l)],
            axis=-1,
        )
        / r
    )
    out = {
        "eq39_row1_printed_max_abs_deviation": float(np.max(np.abs(printed - g[:, 0]))),
        "eq39_row1_corrected_max_abs_deviation": float(np.max(np.abs(corrected - g[:, 0]))),
    }
    for name in ("four_mecanum", "six_omni"):
        G = presets.PRESETS[name]().inverse_jacobian(0.3)
        ggt = G @ G.T
        out[f"eq28_{name}_rank_GGt"] = int(np.linalg.matrix_rank(ggt))
        out[f"eq28_{name}_size_GGt"] = int(ggt.shape[0])
    return out


def _collect(progress=None):
    runs, literal, printed, exact = {}, {}, {}, {}
    for exp in EXPERIMENTS:
        runs[exp.stem] = run_experiment(exp)
        exact[exp.stem] = run_experiment(exp, integrator="exact")
        if exp.kind == "moving":
            literal[exp.stem] = run_experiment(exp, wrap_heading=False)
            printed[exp.stem] = run_experiment(exp, printed=True)
        if progress:
            progress(exp)
    # discretisation floor of moving-target tracking: halve dt, the floor halves
    floor = {}
    for exp in EXPERIMENTS[3:]:
        vals = {}
        for dt in (0.02, 0.01, 0.005):
            res = run_experiment(exp, dt=dt)[0]
            vals[f"{dt:g}"] = float(np.sqrt(np.mean(_pos_err(res)[_after(res)] ** 2)))
        floor[exp.stem] = vals
    # posture independent of r, u ∝ 1/r
    exp = EXPERIMENTS[0]
    a = run_experiment(exp, robot=presets.three_omni(radius=0.05))[0]
    b = run_experiment(exp, robot=presets.three_omni(radius=0.10))[0]
    radius = {
        "max_pose_difference": float(np.max(np.abs(a.pose - b.pose))),
        "wheel_speed_ratio_r005_over_r010": float(
            np.max(np.abs(a.wheel_speeds)) / np.max(np.abs(b.wheel_speeds))
        ),
    }
    extra = {
        "literal": literal,
        "printed": printed,
        "exact": exact,
        "dt_floor": floor,
        "radius": radius,
        "kinematics": _kinematics_errata(),
    }
    return runs, extra


def reproduce(
    out_dir="out", *, progress=None, figure_format: str = "png", real_robot: bool = False
) -> dict:
    """Run everything, write ``fig07.png`` … ``fig12.png``, ``fig11_literal.png`` (or .svg /
    .pdf by ``figure_format``), ``report.md`` and ``report.json`` into ``out_dir`` (each
    atomically).  With ``real_robot`` the report also holds "The paper on a real robot"
    (:mod:`omnikin.paper.real_robot`: the six scenarios at a real motor's limits, a sweep of wheel
    limits and the time-optimal lap; about 2 minutes more).  Returns the numbers.
    """
    from ..files import atomic_write_text, write_json
    from ..figures.run import FIGURE_FORMATS, paper_figure, save_figure

    if figure_format not in FIGURE_FORMATS:
        raise ConfigError(
            f"figure_format = {show(figure_format)}: must be one of {', '.join(FIGURE_FORMATS)}"
        )

    out = Path(out_dir)
    t0 = time.perf_counter()
    runs, extra = _collect(progress)
    numbers = measure_claims(runs, extra)
    if real_robot:
        from .real_robot import limit_sweep, run_real_robot, time_optimal_lap

        numbers["real_robot"] = {
            "real": run_real_robot(),
            "sweep": limit_sweep(),
            "time_optimal": time_optimal_lap(),
        }
    numbers["settings"]["simulation_seconds"] = time.perf_counter() - t0
    for exp in EXPERIMENTS:
        fig = paper_figure(*runs[exp.stem], title=exp.title)
        save_figure(fig, out / f"{exp.stem}.{figure_format}")
    lit = extra["literal"]["fig11"]
    fig = paper_figure(
        *lit,
        title="Fig. 11, literal heading: θ* = atan2 principal value, "
        "e_θ not wrapped (the paper's spikes)",
    )
    save_figure(fig, out / f"fig11_literal.{figure_format}")
    atomic_write_text(out / "report.md", render_report(numbers))
    write_json(out / "report.json", numbers)
    return numbers
