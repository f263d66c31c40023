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

import numpy as np

from ..kinematics import presets
from ..control.laws import ExponentialController, PIController
from ..errors import ConfigError
from ..simulation.simulate import simulate
from .._checks import show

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
        entry = {"title": exp.title}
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


# ----------------------------------------------------------------------------------- report
def _fmt(x, digits=3, unit=""):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "not within 12 s"
    return f"{x:.{digits}g}{unit}"


def render_report(numbers: dict) -> str:
    """The claims report (Markdown) from :func:`measure_claims`' numbers."""
    s, mv, er = numbers["static"], numbers["moving"], numbers["errata"]
    L = []
    w = L.append
    w("# omnikin reproduction report: Siradjuddin et al., Sec V\n")
    w(
        "Generated by `omnikin reproduce`. Every number below is measured by omnikin's simulator "
        "with the settings listed under *Assumptions*; `report.json` holds the same numbers.\n"
    )
    w("## Assumptions (where the paper is silent or inconsistent)\n")
    st = numbers["settings"]
    w(
        f"- Wheel radius r = {st['wheel_radius']} m (the paper gives none, erratum 7). The posture "
        f"does not depend on r: the three-omni static run with r = 0.05 m and r = 0.10 m differs by "
        f"{_fmt(er['radius_independence']['max_pose_difference'])} in pose, and its wheel speeds "
        f"scale by {er['radius_independence']['wheel_speed_ratio_r005_over_r010']:.6g} (= 2)."
    )
    w(
        f"- Integrator: forward Euler of the ideal plant, x_(k+1) = x_k + dt·G†u_k (the paper's "
        f"Python simulation of Eq.28), dt = {st['dt']} s, 0 ≤ t < {st['duration']:g} s for all six "
        f"experiments. The moving targets have a period of 1 s, so the text's 0 ≤ t < 60 s would "
        f"draw 60 laps; 12 s shows the transient and the steady tracking (erratum 12)."
    )
    w(
        "- Forward kinematics as least squares (GᵀG)⁻¹Gᵀ (erratum 2); the closed form of Eq.39 with "
        "row 1 corrected (erratum 1); moving-target derivatives exact, from the symbolic x*(t), y*(t) "
        "(errata 8–11)."
    )
    w(
        f"- Gains λ = {st['lambda']}, k_p = {st['kp']}, k_i = {st['ki']} (the text's \"α = 0.8\" is "
        f"λ, erratum 5); the integral of Eq.37 runs over [0, t] as a forward rectangle sum."
    )
    w(
        "- The text gives an initial pose only for the three-omni moving case; all three moving "
        "cases start at (0.2 m, 0.2 m, −30°)."
    )
    w(
        "- The heading error is wrapped to (−π, π] in the figures. The literal reading (θ* = atan2's "
        "principal value, no wrapping) is measured below and drawn in `fig11_literal.png`. With "
        "wrapping, the Fig. 7 robot turns the short way (−90° → −190° ≡ 170°, 100°) instead of "
        "the literal +260°."
    )
    w(
        f"- Settling time: the first sample after which every error component stays within "
        f"max(tol·|e_c(0)|, 1 mm or 1 mrad) until t = 12 s; \"after the transient\" means "
        f"t ≥ {st['transient_end']:g} s.\n"
    )

    w("## Claims of Sec V.A (static targets)\n")
    f7 = s["fig07"]
    w(
        "**\"The P-I controller converged faster at t = 6 s than the model based controller which "
        "converged at t = 12 s.\"** — *does not hold.*\n"
    )
    w(
        "| experiment | scheme | settling 5 % | settling 2 % | settling 1 % | within 1 cm/10 mrad | "
        "overshoot | final ‖e‖ components |"
    )
    w("|---|---|---|---|---|---|---|---|")
    for stem in ("fig07", "fig08", "fig09"):
        for name, lab in (("model_based", "model-based"), ("pi", "P-I")):
            d = s[stem][name]
            ts = d["settling_time"]
            w(
                f"| {stem} | {lab} | {_fmt(ts['0.05'], unit=' s')} | {_fmt(ts['0.02'], unit=' s')} | "
                f"{_fmt(ts['0.01'], unit=' s')} | {_fmt(d['settling_time_1cm'], unit=' s')} | "
                f"{100 * d['overshoot']:.1f} % | "
                f"({', '.join(f'{x:.2g}' for x in d['final_error'])}) |"
            )
    w("")
    w(
        f"The model-based law settles in {_fmt(f7['model_based']['settling_time']['0.02'])} s (2 % "
        f"band) — e(t) = e₀(1 − λ·dt)^k, i.e. ln 50 / 0.8 ≈ 4.9 s — and the P-I law in "
        f"{_fmt(f7['pi']['settling_time']['0.02'])} s: with k_p = 0.8, k_i = 0.4 each axis obeys "
        f"e″ + 0.8e′ + 0.4e = 0 (ζ = 0.63, ω_n = 0.63 rad/s), so the P-I error overshoots by "
        f"{100 * f7['pi']['overshoot']:.0f} % and decays with the envelope e^(−0.4t), slower than "
        f"e^(−0.8t). The ordering is the reverse of the text's at every tolerance measured.\n"
    )
    w(
        "**\"The error signals reduce exponentially in both control schemes.\"** — *holds for the "
        "model-based law only.*\n"
    )
    for stem in ("fig07", "fig08", "fig09"):
        m, p = s[stem]["model_based"], s[stem]["pi"]
        w(
            f"- {stem}: model-based ‖e‖ monotone: {m['error_norm_monotone']}, fitted decay rate of "
            f"ln‖e‖ {m['log_error_decay_rate']:.4f} /s (λ = 0.8; Euler gives −ln(1 − λ·dt)/dt = "
            f"{-math.log(1 - 0.8 * 0.01) / 0.01:.4f}), max residual of the straight-line fit "
            f"{m['log_error_fit_max_residual']:.2g}; P-I ‖e‖ monotone: {p['error_norm_monotone']}, "
            f"overshoot {100 * p['overshoot']:.0f} %, fit residual "
            f"{p['log_error_fit_max_residual']:.2g} (not a straight line: a damped oscillation)."
        )
    f8 = s["fig08"]
    w(
        f"\n**Fig. 8: \"the control signals correct the robot orientation in the positive direction "
        f"of rotation (counter clock wise)\"** — *holds*: from −30° to 90° the heading rate never "
        f"goes negative (min θ̇ = {f8['model_based']['heading_rate_min']:.3g} rad/s model-based, "
        f"{f8['pi']['heading_rate_min']:.3g} rad/s P-I; the P-I overshoot later turns it back).\n"
    )
    f9 = s["fig09"]
    w(
        f"**Fig. 9: \"the state error of both schemes decreased exponentially and the angular "
        f"velocities of the six omni-wheels converged to zero\"** — max |u_i| at t = 11.99 s: "
        f"{f9['model_based']['final_wheel_speed']:.3g} rad/s model-based, "
        f"{f9['pi']['final_wheel_speed']:.3g} rad/s P-I (from peaks of "
        f"{f9['model_based']['peak_wheel_speed']:.3g} and {f9['pi']['peak_wheel_speed']:.3g}); "
        f"converging, the P-I one not yet at zero after its overshoot. Exponential decrease: as "
        f"above, only for the model-based law.\n"
    )

    w("## Claims of Sec V.B (moving targets)\n")
    w(
        "| experiment | scheme | ‖e_xy‖ at t = 10 s | RMS ‖e_xy‖ for t ≥ 6 s | max |e_θ| for t ≥ 6 s | "
        "peak |u| for t ≥ 6 s |"
    )
    w("|---|---|---|---|---|---|")
    for stem in ("fig10", "fig11", "fig12"):
        for name, lab in (("model_based", "model-based"), ("pi", "P-I")):
            d = mv[stem][name]
            w(
                f"| {stem} | {lab} | {d['position_error_at_10s']:.3g} m | "
                f"{d['position_error_rms_after_transient']:.3g} m | "
                f"{d['heading_error_max_after_transient']:.3g} rad | "
                f"{d['peak_wheel_speed_after_transient']:.4g} rad/s |"
            )
    fl = er["dt_floor"]
    w("")
    w(
        f"**Fig. 10: \"the robot approaches the moving target with small errors at t = 10 s\"** — "
        f"*holds*: {mv['fig10']['model_based']['position_error_at_10s']:.3g} m (model-based) and "
        f"{mv['fig10']['pi']['position_error_at_10s']:.3g} m (P-I) at t = 10 s on a 2 m circle run "
        f"at 4π ≈ 12.6 m/s. The sampled "
        f"law leaves a discretisation floor proportional to dt: RMS position error after the "
        f"transient {fl['fig10']['0.02']:.3g} m, {fl['fig10']['0.01']:.3g} m, "
        f"{fl['fig10']['0.005']:.3g} m for dt = 0.02, 0.01, 0.005 s (model-based). The error "
        f"never reaches zero, as the text says, because the feedforward ẋ*(t_k) is held over a step "
        f"while the target curves away. With the exact (zero-order-hold SE(2)) integrator the "
        f"circle — one constant body twist — is tracked to "
        f"{er['exact_integrator_rms_position_error_after_transient']['fig10']:.2g} m RMS for "
        f"t ≥ 6 s, and that error is the transient still decaying as e^(−λt), not a floor."
    )
    hw = er["heading_wrap"]
    f11 = mv["fig11"]["model_based"]
    w(
        f"\n**Fig. 11: \"big sudden control signals at every corner of the curve ... due to big "
        f"error between the current robot orientation and the target orientation\"** — *the spikes "
        f"are real, the explanation is not.* The tangent heading θ* of the figure-8 turns at up to "
        f"{f11['target_heading_rate_peak']:.3g} rad/s at the four corners of each lap "
        f"({f11['target_heading_rate_peaks_count']} in 12 s); the feedforward term "
        f"G(θ)ẋ* of Eq.36 turns that into wheel-speed peaks of up to "
        f"{f11['peak_wheel_speed_feedforward_turning_after_transient']:.4g} rad/s from θ̇* alone "
        f"(all feedforward: {f11['peak_wheel_speed_feedforward_after_transient']:.4g} rad/s), while "
        f"the heading error stays below {f11['heading_error_max_after_transient']:.3g} rad after the "
        f"transient and the feedback part of u peaks at "
        f"{f11['peak_wheel_speed_feedback_after_transient']:.3g} rad/s. The literal atan2 heading "
        f"(principal value, no wrapping, erratum 14) adds 2π jumps of e_θ — "
        f"{hw['fig11']['model_based']['heading_error_jumps_literal']} in 12 s — each worth "
        f"λ·2π of commanded yaw rate; wrapping the heading error removes them "
        f"({hw['fig11']['model_based']['heading_error_jumps_wrapped']} jumps) but not the corner "
        f"peaks: peak |u| after the transient is "
        f"{hw['fig11']['model_based']['peak_wheel_speed_after_transient_literal']:.4g} rad/s literal "
        f"and {hw['fig11']['model_based']['peak_wheel_speed_after_transient_wrapped']:.4g} rad/s "
        f"wrapped (model-based). Decoupling translation and heading (the paper's future work), or a "
        f"heading reference that does not follow the tangent, is what would remove them."
    )
    w(
        "\n| experiment | scheme | 2π jumps of e_θ: literal / wrapped | peak |u| t ≥ 6 s: literal / "
        "wrapped [rad/s] |"
    )
    w("|---|---|---|---|")
    for stem, d in hw.items():
        for name, lab in (("model_based", "model-based"), ("pi", "P-I")):
            x = d[name]
            w(
                f"| {stem} | {lab} | {x['heading_error_jumps_literal']} / "
                f"{x['heading_error_jumps_wrapped']} | "
                f"{x['peak_wheel_speed_after_transient_literal']:.4g} / "
                f"{x['peak_wheel_speed_after_transient_wrapped']:.4g} |"
            )
    f12 = mv["fig12"]["model_based"]
    w(
        f"\n**Fig. 12: \"both schemes have demonstrated the successful tracking\"** — *holds for "
        f"the position*: RMS position error after the transient "
        f"{f12['position_error_rms_after_transient']:.3g} m (model-based), "
        f"{mv['fig12']['pi']['position_error_rms_after_transient']:.3g} m (P-I), on a sinusoid of "
        f"amplitude 4 m, with the same O(dt) floor (dt = 0.02 / 0.01 / 0.005 s: "
        f"{fl['fig12']['0.02']:.3g} / {fl['fig12']['0.01']:.3g} / {fl['fig12']['0.005']:.3g} m). "
        f"The heading lags at the crests, where the tangent turns at "
        f"{f12['target_heading_rate_peak']:.3g} rad/s: max |e_θ| "
        f"{f12['heading_error_max_after_transient']:.3g} rad, and the wheels are asked for "
        f"{f12['peak_wheel_speed_after_transient']:.4g} rad/s (about "
        f"{f12['peak_wheel_speed_after_transient'] * 60 / (2 * math.pi):.0f} rpm).\n"
    )

    w("## Effect of the errata\n")
    k = er["kinematics"]
    w(
        f"- Erratum 1: the printed Eq.39 row 1 (2π/3) deviates from the generic G(θ) by up to "
        f"{k['eq39_row1_printed_max_abs_deviation']:.4g} rad/s per unit velocity (r = 0.05 m); "
        f"the corrected row (5π/6) by {k['eq39_row1_corrected_max_abs_deviation']:.2g}."
    )
    w(
        f"- Erratum 2: the printed G† = Gᵀ(GGᵀ)⁻¹ needs GGᵀ invertible; GGᵀ has rank "
        f"{k['eq28_four_mecanum_rank_GGt']} of {k['eq28_four_mecanum_size_GGt']} for the four "
        f"mecanum robot and {k['eq28_six_omni_rank_GGt']} of {k['eq28_six_omni_size_GGt']} for "
        f"the six omni robot, so it does not exist; omnikin uses (GᵀG)⁻¹Gᵀ."
    )
    w(
        "- Errata 8–11: simulating the moving targets with the printed derivatives (Eq.53–56) and "
        "the printed Eq.50 (no squares) instead of the exact ones:\n"
    )
    w(
        "| experiment | scheme | RMS ‖e_xy‖ t ≥ 6 s: printed / corrected | peak |u|: printed / "
        "corrected [rad/s] |"
    )
    w("|---|---|---|---|")
    for stem, d in er["printed_derivatives"].items():
        for name, lab in (("model_based", "model-based"), ("pi", "P-I")):
            x = d[name]
            w(
                f"| {stem} | {lab} | {x['position_error_rms_after_transient_printed']:.3g} / "
                f"{x['position_error_rms_after_transient_corrected']:.3g} m | "
                f"{x['peak_wheel_speed_printed']:.4g} / {x['peak_wheel_speed_corrected']:.4g} |"
            )
    w(
        "\n- Integrator: the exact (zero-order hold, SE(2) exponential) integrator against Euler, "
        "largest pose difference over the run:\n"
    )
    w("| experiment | model-based | P-I |")
    w("|---|---|---|")
    for stem, d in er["integrator_max_pose_difference"].items():
        w(f"| {stem} | {d['model_based']:.3g} | {d['pi']:.3g} |")
    w("")
    if "real_robot" in numbers:
        from .real_robot import real_robot_section

        w(real_robot_section(numbers["real_robot"]))
    else:
        w("## The paper on a real robot")
        w("")
        w(
            "Not run this time: `omnikin reproduce --real-robot` re-runs the six scenarios with a "
            "real motor's wheel limits and compares the paper's laws with the decoupled law, MPC "
            "and the time-optimal trajectory (about 2 minutes); the measured tables are in "
            "docs/real-robot.md."
        )
        w("")
    return "\n".join(L) + "\n"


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
