"""Short, readable descriptions of results for the console and notebooks (no array dumps).

``result_repr`` / ``result_html`` describe a :class:`~omnikin.SimulationResult`, ``batch_repr``
/ ``batch_html`` a :class:`~omnikin.BatchResult`: what ran (robot, law, target, time grid) and
the few numbers one looks at first (settling time, final error, peak wheel speed).
"""

from __future__ import annotations

import math

import numpy as np

from .._display import facts_table

__all__ = ["result_repr", "result_html", "batch_repr", "batch_html"]


def _robot(robot) -> str:
    if robot is None:
        return "robot not stored"
    name = getattr(robot, "name", None)
    kinds = "/".join(sorted({w.kind for w in robot.wheels}))
    return f"{robot.n_wheels}-wheel {kinds} robot" + ("" if name is None else f" {name!r}")


def _law(controller) -> str:
    if controller is None:
        return "controller not stored"
    gains = [
        f"{sym}={getattr(controller, k):.4g}"
        for k, sym in (("gain", "λ"), ("kp", "kp"), ("ki", "ki"))
        if hasattr(controller, k)
    ]
    return f"{type(controller).__name__}({', '.join(gains)})"


def _target(target, none: str = "target not stored") -> str:
    if target is None:
        return none
    if getattr(target, "is_static", False) and hasattr(target, "pose"):
        x, y, th = (float(v) for v in target.pose)
        return f"static target ({x:.4g} m, {y:.4g} m, {th:.4g} rad)"
    name = getattr(target, "name", None)
    return f"moving target{'' if not name else ' ' + repr(name)}"


def _seconds(v: float) -> str:
    return f"{v:.4g} s" if math.isfinite(v) else "not within the run"


def _result_facts(result) -> list[tuple[str, str]]:
    m = result.metrics()
    e = m.final_error
    return [
        ("robot", _robot(result.robot)),
        ("law", _law(result.controller)),
        ("target", _target(result.target)),
        (
            "samples",
            f"{result.t.size} at dt = {result.dt:g} s, t = 0 … {result.t[-1]:.4g} s"
            + ("" if result.integrator is None else f", {result.integrator} integrator"),
        ),
        ("settling time", _seconds(m.settling_time) + " (2 % band)"),
        ("final error", f"({e[0]:.3g} m, {e[1]:.3g} m, {e[2]:.3g} rad)"),
        (
            "peak |u|",
            f"{m.peak_wheel_speed:.4g} rad/s"
            + (
                ", wheel-speed limited"
                if result.saturation is not None and np.any(np.asarray(result.saturation) < 1.0)
                else ""
            ),
        ),
    ]


_table = facts_table


def result_repr(result) -> str:
    """One line: ``SimulationResult(<robot>, <law>, <target>, K samples …; settling …)``."""
    m = result.metrics()
    return (
        f"SimulationResult({_robot(result.robot)}, {_law(result.controller)}, "
        f"{_target(result.target)}, {result.t.size} samples at dt = {result.dt:g} s; "
        f"settling {_seconds(m.settling_time)}, final |e_xy| "
        f"{math.hypot(*m.final_error[:2]):.3g} m, peak |u| {m.peak_wheel_speed:.4g} rad/s)"
    )


def result_html(result) -> str:
    """A small HTML table of :func:`result_repr`'s facts (Jupyter's rich display)."""
    return _table("SimulationResult", _result_facts(result))


def _batch_facts(result) -> list[tuple[str, str]]:
    st = np.asarray(result.settling_time)
    done = np.isfinite(st)
    gains = []
    for k, v in result.gains.items():
        v = np.asarray(v)
        sym = {"gain": "λ"}.get(k, k)
        gains.append(
            f"{sym} = {v.min():.4g}" if np.ptp(v) == 0 else f"{sym} {v.min():.4g} … {v.max():.4g}"
        )
    settle = (
        "no run settles"
        if not done.any()
        else f"median {np.median(st[done]):.4g} s, max {st[done].max():.4g} s"
        + (f", {int((~done).sum())} never" if not done.all() else "")
    )
    stored = "none" if result.t is None else f"{result.t.size} per run"
    return [
        ("runs", f"{result.n_runs}"),
        ("robot", _robot(result.robot)),
        ("law", f"{type(result.controller).__name__}, {', '.join(gains)}"),
        ("target", _target(result.target, "static targets")),
        (
            "steps",
            f"{result.n_steps} at dt = {result.dt:g} s, {result.integrator} integrator, "
            f"{result.backend}",
        ),
        ("settling time", settle),
        ("peak |u|", f"max {np.max(result.peak_wheel_speed):.4g} rad/s"),
        ("stored samples", stored),
    ]


def batch_repr(result) -> str:
    """One line: ``BatchResult(N runs, <robot>, <law and gain ranges>, …; settling …)``."""
    facts = dict(_batch_facts(result))
    return (
        f"BatchResult({facts['runs']} runs, {facts['robot']}, {facts['law']}, "
        f"{facts['target']}, {facts['steps']}; settling time {facts['settling time']}, "
        f"peak |u| {facts['peak |u|']})"
    )


def batch_html(result) -> str:
    """A small HTML table of :func:`batch_repr`'s facts (Jupyter's rich display)."""
    return _table("BatchResult", _batch_facts(result))
