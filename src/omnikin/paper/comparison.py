"""Several controllers on one scenario: the runs and a table of metrics (``omnikin compare``).

:func:`compare` runs a :class:`~omnikin.formats.scenario.Scenario` once per controller (same robot,
target, start, limits and integrator) and measures each run (:class:`ComparisonRow`):

* settling time (the run's :meth:`~omnikin.SimulationResult.metrics`; ``inf`` if never settled);
* RMS position error √mean(e_x² + e_y²) and RMS heading error over t ≥ ``transient``;
* the peak wheel speed and the peak wheel acceleration max|u_k − u_{k−1}|/dt (u_{−1} = 0);
* the time any wheel limit was active: steps at which the loop scaled the command
  (its saturation factor < 1) or the command sent sits on the speed limit (within 1e-9
  relative) or changes by the acceleration limit·dt (within 1e-6 relative);
* the wall time of the controller's ``step`` (median and 99th percentile) — for MPC, essentially
  the QP solve; the steps the controller flagged as not solved or failed (flags 1 and 2) and
  those it flagged as limited (flag 3: the target not trackable within the limits there).

Controllers are named as in ``omnikin compare --controllers``: ``model`` (the paper's
model-based law, Eq.36), ``pi`` (P-I, Eq.38) — each with the scenario's own gains when the
scenario uses that law, else the paper's (λ = 0.8; k_p = 0.8, k_i = 0.4) — ``decoupled`` and
``mpc`` with their defaults, ``limited`` (the scenario's law behind a twist limiter with the
per-axis limits its wheel limits allow), or any type of
:data:`omnikin.formats.scenario.CONTROLLERS` with its defaults.

Examples
--------
>>> import omnikin
>>> from omnikin.paper.comparison import compare
>>> from omnikin.formats.scenario import Scenario
>>> sc = Scenario(omnikin.presets.three_omni(), omnikin.ExponentialController(0.8),
...               omnikin.StaticTarget((1.0, 0.0, 0.0)), (0.0, 0.0, 0.0), 3.0, 0.01,
...               wheel_speed_limit=20.0, wheel_acceleration_limit=400.0)
>>> table = compare(sc, ["model", "decoupled"], transient=1.0)
>>> [row.controller for row in table.rows]       # 'model' is the old name of 'exponential'
['exponential', 'decoupled']
>>> all(row.peak_wheel_speed <= 20.0 for row in table.rows)
True
"""

from __future__ import annotations

import csv
import io
import math
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, fields, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import SimulationError
from .._checks import show

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..control.controller import Controller, ControlOutput, ControlStep
    from ..formats.scenario import Scenario
    from ..kinematics.robot import Robot
    from ..simulation.result import SimulationResult
    from ..targets.demand import WheelDemand

__all__ = [
    "ComparisonRow",
    "Comparison",
    "compare",
    "controller_for",
    "law_parameters",
    "CONTROLLER_NAMES",
    "DEFAULT_TRANSIENT",
    "plot_comparison",
]

#: The default transient excluded from the RMS errors [s] (capped at half the run).
DEFAULT_TRANSIENT = 2.0
#: The short names ``omnikin compare`` knows besides the scenario controller types.
CONTROLLER_NAMES = ("exponential", "pi", "decoupled", "mpc", "limited")


def controller_for(name: str, scenario: Scenario) -> Controller:
    """The controller called ``name`` for ``scenario``: the scenario's own law when it is of
    that type (its gains kept), else the registered law with its defaults
    (:mod:`omnikin.control.registry`; ``model`` is an alias of ``exponential``)."""
    from ..control.registry import CONTROLLERS, canonical_name, default_controller

    name = canonical_name(name)
    own = scenario.controller
    if type(own) is CONTROLLERS[name]:
        return own
    return default_controller(name, scenario)


class _Timed:
    """``inner`` with the wall time of each ``step`` recorded (a run-scoped helper)."""

    def __init__(self, inner: Controller) -> None:
        self.inner = inner
        self.times: list[float] = []
        self.wrap_heading = bool(getattr(inner, "wrap_heading", True))

    def start(self, robot: Robot, dt: float) -> Any:
        return self.inner.start(robot, dt)

    def step(self, s: ControlStep, state: Any) -> ControlOutput:
        t0 = time.perf_counter()
        out = self.inner.step(s, state)
        self.times.append(time.perf_counter() - t0)
        return out


@dataclass(frozen=True)
class ComparisonRow:
    """The metrics of one controller's run (module documentation); SI units."""

    controller: str
    settling_time: float
    rms_position_error: float
    rms_heading_error: float
    peak_wheel_speed: float
    peak_wheel_acceleration: float
    limit_active_time: float
    limit_active_fraction: float
    step_time_median: float
    step_time_p99: float
    flagged_steps: int
    limited_steps: int
    speed_limit_excess: float
    acceleration_limit_excess: float
    gains: str = ""  # the law's parameters, e.g. "gain=0.8" or "kp=0.8, ki=0.4"

    def to_dict(self) -> dict:
        return asdict(self)


def law_parameters(controller: object) -> str:
    """The numeric parameters of a dataclass law as ``"name=value, ..."`` (``""`` otherwise);
    a field that is itself a dataclass (a wrapped law, a limiter) as ``field(...)`` with its
    own parameters (``field(none set)`` for a field of the law without any; deeper, left out),
    NaN (a limit that is off) and ``None`` left out.

    >>> from omnikin import PIController, LimitedController
    >>> from omnikin.control.twist_limiter import AxisLimits, TwistLimiter
    >>> law_parameters(PIController(0.8, 0.4))
    'kp=0.8, ki=0.4'
    >>> law_parameters(LimitedController(PIController(0.8, 0.4),
    ...                TwistLimiter(linear_x=AxisLimits(max_velocity=0.5))))
    'inner(kp=0.8, ki=0.4), limiter(linear_x(max_velocity=0.5))'
    """
    return _parameters(controller, 0)


def _parameters(controller, depth: int) -> str:
    import dataclasses

    inner = getattr(controller, "inner", None)
    if inner is not None and not dataclasses.is_dataclass(controller):
        controller = inner
    if not dataclasses.is_dataclass(controller) or isinstance(controller, type):
        return ""
    out = []
    for f in dataclasses.fields(controller):
        v = getattr(controller, f.name, None)
        if dataclasses.is_dataclass(v) and not isinstance(v, type):
            nested = _parameters(v, depth + 1)
            if nested or depth == 0:
                out.append(f"{f.name}({nested or 'none set'})")
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)) or math.isnan(v):
            continue
        out.append(f"{f.name}={v:.4g}")
    return ", ".join(out)


@dataclass(frozen=True, eq=False)
class Comparison:
    """The runs (``results[name]``, :class:`~omnikin.SimulationResult`) and the table."""

    scenario: Scenario
    names: tuple[str, ...]
    results: dict[str, SimulationResult]
    rows: tuple[ComparisonRow, ...]
    transient: float
    demand: WheelDemand | None = None  # the target's demand against the limits, or None

    def row(self, name: str) -> ComparisonRow:
        return self.rows[self.names.index(name)]

    def to_csv_text(self) -> str:
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        keys = [f.name for f in fields(ComparisonRow)]
        w.writerow(keys)
        for r in self.rows:
            w.writerow(
                [repr(v) if isinstance(v, float) else v for v in (getattr(r, k) for k in keys)]
            )
        return buf.getvalue()

    def to_dict(self) -> dict:
        sc = self.scenario
        return {
            "title": self.title,
            "scenario": sc.name,
            "robot": sc.robot.name,
            "target_moving": not getattr(sc.target, "is_static", True),
            "duration": sc.duration,
            "dt": sc.dt,
            "wheel_speed_limit": sc.wheel_speed_limit,
            "wheel_acceleration_limit": sc.wheel_acceleration_limit,
            "transient": self.transient,
            "target_demand": None if self.demand is None else self.demand.to_dict(),
            "rows": [r.to_dict() for r in self.rows],
        }

    @property
    def title(self) -> str:
        """What was compared: ``"fig11: exponential vs decoupled vs mpc, four-mecanum, |u| ≤ 200
        rad/s, |du/dt| ≤ 3000 rad/s²"``."""
        sc = self.scenario
        limits = []
        if sc.wheel_speed_limit is not None:
            limits.append(f"|u| ≤ {sc.wheel_speed_limit:.4g} rad/s")
        if sc.wheel_acceleration_limit is not None:
            limits.append(f"|du/dt| ≤ {sc.wheel_acceleration_limit:.4g} rad/s²")
        robot = getattr(sc.robot, "name", None) or f"{sc.robot.n_wheels}-wheel robot"
        return ", ".join(
            [f"{sc.name or 'scenario'}: {' vs '.join(self.names)}", robot]
            + (limits or ["no wheel limits"])
        )

    def to_text(self) -> str:
        """A fixed-width table for a terminal: the title, then one row per law.  On a moving
        target nothing settles: the tracking metric is the RMS position error after the
        transient, and ``settle`` says ``moving``."""
        moving = not getattr(self.scenario.target, "is_static", True)
        head = (
            f"{'controller':<12} {'settle[s]':>9} {'rms pos[m]':>10} {'rms th[rad]':>11} "
            f"{'peak u':>8} {'peak du/dt':>10} {'limit[s]':>8} {'step p50':>9} "
            f"{'step p99':>9} {'flags':>5} {'limited':>7}  gains"
        )
        lines = [self.title, f"(RMS errors after t = {self.transient:g} s)", head]
        for r in self.rows:
            settle = "moving" if moving else f"{r.settling_time:.3g}"
            lines.append(
                f"{r.controller:<12} {settle:>9} {r.rms_position_error:>10.4g} "
                f"{r.rms_heading_error:>11.4g} {r.peak_wheel_speed:>8.4g} "
                f"{r.peak_wheel_acceleration:>10.4g} {r.limit_active_time:>8.3g} "
                f"{r.step_time_median * 1e3:>7.3g}ms {r.step_time_p99 * 1e3:>7.3g}ms "
                f"{r.flagged_steps:>5d} {r.limited_steps:>7d}  {r.gains}"
            )
        return "\n".join(lines)


def _row(
    name: str,
    res: SimulationResult,
    times: list[float],
    transient: float,
    limit: float | None,
    accel: float | None,
) -> ComparisonRow:
    t, e, u, dt = res.t, res.error, res.wheel_speeds, res.dt
    after = t >= transient - 1e-12
    if not after.any():
        after = np.ones_like(t, dtype=bool)
    rms_p = float(np.sqrt(np.mean(e[after, 0] ** 2 + e[after, 1] ** 2)))
    rms_h = float(np.sqrt(np.mean(e[after, 2] ** 2)))
    du = np.abs(np.diff(np.vstack([np.zeros((1, u.shape[1])), u]), axis=0))
    peak = np.max(np.abs(u), axis=1)
    assert res.saturation is not None  # a run's result (only a CSV read back lacks it)
    active = res.saturation < 1.0
    speed_excess = accel_excess = 0.0
    if limit is not None:
        active |= peak >= limit * (1.0 - 1e-9)
        speed_excess = max(0.0, float(peak.max()) / limit - 1.0)
    if accel is not None:
        step = du.max(axis=1)
        active |= step >= accel * dt * (1.0 - 1e-6)
        accel_excess = max(0.0, float(step.max()) / (accel * dt) - 1.0)
    tt = np.asarray(times) if times else np.zeros(1)
    flags = res.controller_flags
    return ComparisonRow(
        controller=name,
        settling_time=float(res.metrics().settling_time),
        rms_position_error=rms_p,
        rms_heading_error=rms_h,
        peak_wheel_speed=float(peak.max()),
        peak_wheel_acceleration=float(du.max() / dt),
        limit_active_time=float(active.sum() * dt),
        limit_active_fraction=float(active.mean()),
        step_time_median=float(np.median(tt)),
        step_time_p99=float(np.percentile(tt, 99)),
        flagged_steps=int(0 if flags is None else np.count_nonzero((flags == 1) | (flags == 2))),
        limited_steps=int(0 if flags is None else np.count_nonzero(flags == 3)),
        speed_limit_excess=speed_excess,
        acceleration_limit_excess=accel_excess,
    )


def compare(
    scenario: Scenario,
    controllers: Iterable[str | Controller],
    *,
    transient: float | None = None,
    progress: Callable[[int, int], object] | None = None,
) -> Comparison:
    """Run ``scenario`` with each controller (names or Controller objects) → :class:`Comparison`.

    ``transient`` [s] (default :data:`DEFAULT_TRANSIENT`, at most half the run) is excluded
    from the RMS errors.  ``progress(i, n)`` is called before each run.
    """
    items = list(controllers)
    if not items:
        raise SimulationError("controllers = []: give at least one controller")
    if transient is None:
        transient = min(DEFAULT_TRANSIENT, scenario.duration / 2.0)
    elif not (
        isinstance(transient, (int, float))
        and math.isfinite(transient)
        and 0.0 <= transient < scenario.duration
    ):
        raise SimulationError(
            f"transient = {show(transient)}: must be >= 0 s and shorter than the "
            f"run ({scenario.duration:g} s)"
        )
    from ..control.registry import canonical_name

    built = [
        (canonical_name(c), controller_for(c, scenario))
        if isinstance(c, str)
        else (getattr(c, "name", type(c).__name__), c)
        for c in items
    ]
    names = [n for n, _ in built]
    if len(set(names)) != len(names):
        raise SimulationError(f"controllers = {names}: each controller may appear only once")
    results, rows = {}, []
    for i, (name, ctrl) in enumerate(built):
        if progress is not None:
            progress(i, len(built))
        timed = _Timed(ctrl)
        res = replace(scenario, controller=timed).run()
        res = replace(res, controller=ctrl)
        results[name] = res
        rows.append(
            replace(
                _row(
                    name,
                    res,
                    timed.times,
                    transient,
                    scenario.wheel_speed_limit,
                    scenario.wheel_acceleration_limit,
                ),
                gains=law_parameters(ctrl),
            )
        )
    return Comparison(
        scenario, tuple(names), results, tuple(rows), float(transient), scenario.wheel_demand
    )


def plot_comparison(comparison: Comparison, fig: Figure | None = None) -> Figure:
    """One figure: the paths (x, y) against the target, the wheel speeds against their limit,
    the position and heading errors.  Returns the figure (matplotlib, imported here)."""
    import matplotlib.pyplot as plt

    figure = plt.figure(figsize=(11, 7.5)) if fig is None else fig
    ax = figure.subplots(2, 2)
    sc = comparison.scenario
    first = comparison.results[comparison.names[0]]
    ax[0, 0].plot(first.reference[:, 0], first.reference[:, 1], "k--", lw=1, label="target")
    for name in comparison.names:
        r = comparison.results[name]
        ax[0, 0].plot(r.pose[:, 0], r.pose[:, 1], lw=1, label=name)
        ax[0, 1].plot(r.t, np.max(np.abs(r.wheel_speeds), axis=1), lw=1, label=name)
        ax[1, 0].plot(r.t, np.hypot(r.error[:, 0], r.error[:, 1]), lw=1, label=name)
        ax[1, 1].plot(r.t, r.error[:, 2], lw=1, label=name)
    if sc.wheel_speed_limit is not None:
        ax[0, 1].axhline(sc.wheel_speed_limit, color="k", ls=":", lw=1, label="limit")
    for a, (xl, yl, title) in zip(
        ax.flat,
        [
            ("x [m]", "y [m]", "posture"),
            ("t [s]", "max |u_i| [rad/s]", "wheel speeds"),
            ("t [s]", "|e_xy| [m]", "position error"),
            ("t [s]", "e_θ [rad]", "heading error"),
        ],
    ):
        a.set_xlabel(xl)
        a.set_ylabel(yl)
        a.set_title(title, fontsize=10)
        a.grid(alpha=0.3)
    ax[0, 0].set_aspect("equal", adjustable="datalim")
    ax[0, 0].legend(fontsize=8)
    figure.suptitle(comparison.title, fontsize=11)
    figure.tight_layout()
    return figure
