"""The reproduction report (Markdown): a template of the prose and a function formatting the numbers.

The text lives in ``templates/report.md`` (package data), with ``${name}`` placeholders filled by
:class:`string.Template` from :func:`report_values`; nothing in the template is evaluated, and a
placeholder without a value is an error (``KeyError``), never left in the report.  The tables'
rows are built here, since their number follows the experiments.
"""

from __future__ import annotations

import math
from functools import cache
from importlib import resources
from string import Template

__all__ = ["report_values", "render_report"]

#: The two schemes of every table, in order: key in the numbers, label in the report.
_SCHEMES = (("model_based", "model-based"), ("pi", "P-I"))


@cache
def _template(name: str) -> Template:
    text = resources.files("omnikin.paper").joinpath("templates", name).read_text(encoding="utf-8")
    return Template(text)


def _fmt(x, digits=3, unit=""):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "not within 12 s"
    return f"{x:.{digits}g}{unit}"


def _static_rows(s) -> str:
    rows = []
    for stem in ("fig07", "fig08", "fig09"):
        for name, lab in _SCHEMES:
            d = s[stem][name]
            ts = d["settling_time"]
            rows.append(
                f"| {stem} | {lab} | {_fmt(ts['0.05'], unit=' s')} | {_fmt(ts['0.02'], unit=' s')} | "
                f"{_fmt(ts['0.01'], unit=' s')} | {_fmt(d['settling_time_1cm'], unit=' s')} | "
                f"{100 * d['overshoot']:.1f} % | "
                f"({', '.join(f'{x:.2g}' for x in d['final_error'])}) |"
            )
    return "\n".join(rows)


def _static_decay_lines(s) -> str:
    euler_rate = -math.log(1 - 0.8 * 0.01) / 0.01
    lines = []
    for stem in ("fig07", "fig08", "fig09"):
        m, p = s[stem]["model_based"], s[stem]["pi"]
        lines.append(
            f"- {stem}: model-based ‖e‖ monotone: {m['error_norm_monotone']}, fitted decay rate of "
            f"ln‖e‖ {m['log_error_decay_rate']:.4f} /s (λ = 0.8; Euler gives −ln(1 − λ·dt)/dt = "
            f"{euler_rate:.4f}), max residual of the straight-line fit "
            f"{m['log_error_fit_max_residual']:.2g}; P-I ‖e‖ monotone: {p['error_norm_monotone']}, "
            f"overshoot {100 * p['overshoot']:.0f} %, fit residual "
            f"{p['log_error_fit_max_residual']:.2g} (not a straight line: a damped oscillation)."
        )
    return "\n".join(lines)


def _moving_rows(mv) -> str:
    rows = []
    for stem in ("fig10", "fig11", "fig12"):
        for name, lab in _SCHEMES:
            d = mv[stem][name]
            rows.append(
                f"| {stem} | {lab} | {d['position_error_at_10s']:.3g} m | "
                f"{d['position_error_rms_after_transient']:.3g} m | "
                f"{d['heading_error_max_after_transient']:.3g} rad | "
                f"{d['peak_wheel_speed_after_transient']:.4g} rad/s |"
            )
    return "\n".join(rows)


def _heading_wrap_rows(hw) -> str:
    rows = []
    for stem, d in hw.items():
        for name, lab in _SCHEMES:
            x = d[name]
            rows.append(
                f"| {stem} | {lab} | {x['heading_error_jumps_literal']} / "
                f"{x['heading_error_jumps_wrapped']} | "
                f"{x['peak_wheel_speed_after_transient_literal']:.4g} / "
                f"{x['peak_wheel_speed_after_transient_wrapped']:.4g} |"
            )
    return "\n".join(rows)


def _printed_rows(printed) -> str:
    rows = []
    for stem, d in printed.items():
        for name, lab in _SCHEMES:
            x = d[name]
            rows.append(
                f"| {stem} | {lab} | {x['position_error_rms_after_transient_printed']:.3g} / "
                f"{x['position_error_rms_after_transient_corrected']:.3g} m | "
                f"{x['peak_wheel_speed_printed']:.4g} / {x['peak_wheel_speed_corrected']:.4g} |"
            )
    return "\n".join(rows)


def _integrator_rows(diff) -> str:
    return "\n".join(
        f"| {stem} | {d['model_based']:.3g} | {d['pi']:.3g} |" for stem, d in diff.items()
    )


def _real_robot(numbers) -> str:
    if "real_robot" in numbers:
        from .real_robot import real_robot_section

        return real_robot_section(numbers["real_robot"])
    return _template("real_robot_not_run.md").template


def report_values(numbers: dict) -> dict[str, str]:
    """The text of every placeholder of the report template, formatted from the numbers.

    Parameters
    ----------
    numbers : dict
        What :func:`omnikin.paper.reproduction.measure_claims` returns (or ``report.json`` read
        back): ``settings``, ``static``, ``moving``, ``errata`` and, after
        ``reproduce(real_robot=True)``, ``real_robot``.

    Returns
    -------
    dict of str to str
        Placeholder name → formatted text (numbers with their printed precision, the tables'
        rows joined by newlines, the real-robot section).

    Raises
    ------
    KeyError
        When ``numbers`` lacks a measurement the report states.

    Examples
    --------
    >>> from omnikin.paper.report import _fmt
    >>> _fmt(4.8912, unit=" s"), _fmt(None)
    ('4.89 s', 'not within 12 s')
    """
    s, mv, er = numbers["static"], numbers["moving"], numbers["errata"]
    st = numbers["settings"]
    radius = er["radius_independence"]
    f7, f8, f9 = s["fig07"], s["fig08"], s["fig09"]
    fl = er["dt_floor"]
    hw = er["heading_wrap"]
    f11 = mv["fig11"]["model_based"]
    hw11 = hw["fig11"]["model_based"]
    f12 = mv["fig12"]["model_based"]
    k = er["kinematics"]
    return {
        # assumptions
        "wheel_radius": f"{st['wheel_radius']}",
        "radius_pose_difference": _fmt(radius["max_pose_difference"]),
        "radius_speed_ratio": f"{radius['wheel_speed_ratio_r005_over_r010']:.6g}",
        "dt": f"{st['dt']}",
        "duration": f"{st['duration']:g}",
        "lambda_": f"{st['lambda']}",
        "kp": f"{st['kp']}",
        "ki": f"{st['ki']}",
        "transient_end": f"{st['transient_end']:g}",
        # Sec V.A
        "static_rows": _static_rows(s),
        "fig07_model_based_settling_2": _fmt(f7["model_based"]["settling_time"]["0.02"]),
        "fig07_pi_settling_2": _fmt(f7["pi"]["settling_time"]["0.02"]),
        "fig07_pi_overshoot": f"{100 * f7['pi']['overshoot']:.0f}",
        "static_decay_lines": _static_decay_lines(s),
        "fig08_model_based_heading_rate_min": f"{f8['model_based']['heading_rate_min']:.3g}",
        "fig08_pi_heading_rate_min": f"{f8['pi']['heading_rate_min']:.3g}",
        "fig09_model_based_final_wheel_speed": f"{f9['model_based']['final_wheel_speed']:.3g}",
        "fig09_pi_final_wheel_speed": f"{f9['pi']['final_wheel_speed']:.3g}",
        "fig09_model_based_peak_wheel_speed": f"{f9['model_based']['peak_wheel_speed']:.3g}",
        "fig09_pi_peak_wheel_speed": f"{f9['pi']['peak_wheel_speed']:.3g}",
        # Sec V.B
        "moving_rows": _moving_rows(mv),
        "fig10_model_based_error_at_10s": f"{mv['fig10']['model_based']['position_error_at_10s']:.3g}",
        "fig10_pi_error_at_10s": f"{mv['fig10']['pi']['position_error_at_10s']:.3g}",
        "fig10_floor_dt_0_02": f"{fl['fig10']['0.02']:.3g}",
        "fig10_floor_dt_0_01": f"{fl['fig10']['0.01']:.3g}",
        "fig10_floor_dt_0_005": f"{fl['fig10']['0.005']:.3g}",
        "fig10_exact_rms_error": (
            f"{er['exact_integrator_rms_position_error_after_transient']['fig10']:.2g}"
        ),
        "fig11_target_heading_rate_peak": f"{f11['target_heading_rate_peak']:.3g}",
        "fig11_target_heading_rate_peaks_count": f"{f11['target_heading_rate_peaks_count']}",
        "fig11_peak_feedforward_turning": (
            f"{f11['peak_wheel_speed_feedforward_turning_after_transient']:.4g}"
        ),
        "fig11_peak_feedforward": f"{f11['peak_wheel_speed_feedforward_after_transient']:.4g}",
        "fig11_heading_error_max": f"{f11['heading_error_max_after_transient']:.3g}",
        "fig11_peak_feedback": f"{f11['peak_wheel_speed_feedback_after_transient']:.3g}",
        "fig11_jumps_literal": f"{hw11['heading_error_jumps_literal']}",
        "fig11_jumps_wrapped": f"{hw11['heading_error_jumps_wrapped']}",
        "fig11_peak_literal": f"{hw11['peak_wheel_speed_after_transient_literal']:.4g}",
        "fig11_peak_wrapped": f"{hw11['peak_wheel_speed_after_transient_wrapped']:.4g}",
        "heading_wrap_rows": _heading_wrap_rows(hw),
        "fig12_model_based_rms_error": f"{f12['position_error_rms_after_transient']:.3g}",
        "fig12_pi_rms_error": f"{mv['fig12']['pi']['position_error_rms_after_transient']:.3g}",
        "fig12_floor_dt_0_02": f"{fl['fig12']['0.02']:.3g}",
        "fig12_floor_dt_0_01": f"{fl['fig12']['0.01']:.3g}",
        "fig12_floor_dt_0_005": f"{fl['fig12']['0.005']:.3g}",
        "fig12_target_heading_rate_peak": f"{f12['target_heading_rate_peak']:.3g}",
        "fig12_heading_error_max": f"{f12['heading_error_max_after_transient']:.3g}",
        "fig12_peak_wheel_speed": f"{f12['peak_wheel_speed_after_transient']:.4g}",
        "fig12_peak_wheel_speed_rpm": (
            f"{f12['peak_wheel_speed_after_transient'] * 60 / (2 * math.pi):.0f}"
        ),
        # errata
        "eq39_printed_deviation": f"{k['eq39_row1_printed_max_abs_deviation']:.4g}",
        "eq39_corrected_deviation": f"{k['eq39_row1_corrected_max_abs_deviation']:.2g}",
        "four_mecanum_rank": f"{k['eq28_four_mecanum_rank_GGt']}",
        "four_mecanum_size": f"{k['eq28_four_mecanum_size_GGt']}",
        "six_omni_rank": f"{k['eq28_six_omni_rank_GGt']}",
        "six_omni_size": f"{k['eq28_six_omni_size_GGt']}",
        "printed_rows": _printed_rows(er["printed_derivatives"]),
        "integrator_rows": _integrator_rows(er["integrator_max_pose_difference"]),
        "real_robot": _real_robot(numbers),
    }


def render_report(numbers: dict) -> str:
    """The claims report (Markdown) from :func:`~omnikin.paper.reproduction.measure_claims`'
    numbers: ``templates/report.md`` filled with :func:`report_values`.

    Parameters
    ----------
    numbers : dict
        The measured numbers (see :func:`report_values`).

    Returns
    -------
    str
        The report, ending with one newline.

    Raises
    ------
    KeyError
        When ``numbers`` lacks a measurement, or the template names a placeholder
        :func:`report_values` does not fill.

    Examples
    --------
    >>> text = _template("report.md").template
    >>> text.splitlines()[0]
    '# omnikin reproduction report: Siradjuddin et al., Sec V'
    """
    return _template("report.md").substitute(report_values(numbers))
