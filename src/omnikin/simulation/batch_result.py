"""``BatchResult``: the per-run metrics of :func:`~omnikin.simulation.batch.simulate_batch`, and
:func:`collect`, which turns the engines' output columns into one."""

from __future__ import annotations

import dataclasses
import io
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from .._arrays import readonly
from ..files import atomic_write_text
from ..kinematics.robot import Robot
from .kernel_layout import out_columns

__all__ = ["BatchResult", "collect"]


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Per-run metrics of N closed loops (definitions of :mod:`omnikin.simulation.metrics`).

    Attributes
    ----------
    final_error : (N, 3) e = x − x* at the last sample [m, m, rad]
    settling_time : (N,) first sample time after which every component stays in its band
        max(rel_tol·|e_c(0)|, abs_tol) [s]; ``inf`` if the last sample is outside
    settling_time_components : (N, 3) the same per component (x, y, θ)
    overshoot : (N,) largest fraction by which a component crosses to the other side of zero
    iae : (N,) ∫‖e‖dt (rectangle rule over the samples)
    peak_wheel_speed : (N,) max over samples and wheels of |u_i| [rad/s] (after the limit)
    gains : mapping of gain name (``"gain"``, or ``"kp"`` and ``"ki"``) to its (N,) values
    initial_poses : (N, 3)
    targets : (N, 3) the static target poses, or None for a shared moving ``target``
    target : the target object, if one was given (else None)
    t : (K_s,) times of the stored samples, or None (``store_every`` not given)
    pose, error : (N, K_s, 3) stored samples, or None
    wheel_speeds : (N, K_s, n) stored wheel commands [rad/s], or None
    saturation : (N, K_s) stored wheel-speed limit factors (1 = not limited), or None
    n_steps : samples per run (K); ``t`` holds every ``store_every``-th of them
    backend : ``"numba"`` or ``"numpy"``, the engine that ran

    All arrays are read-only.

    Examples
    --------
    >>> import omnikin
    >>> b = omnikin.simulate_batch(omnikin.presets.three_omni(), omnikin.ExponentialController(1.0),
    ...                            targets=[[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],
    ...                            initial_poses=[0.0, 0.0, 0.0],
    ...                            settings=omnikin.RunSettings(8.0, 0.01), backend="numpy")
    >>> b.n_runs, b.settling_time.round(2).tolist()
    (2, [3.9, 3.9])
    """

    final_error: np.ndarray
    settling_time: np.ndarray
    settling_time_components: np.ndarray
    overshoot: np.ndarray
    iae: np.ndarray
    peak_wheel_speed: np.ndarray
    gains: Mapping
    initial_poses: np.ndarray
    targets: np.ndarray | None
    t: np.ndarray | None
    pose: np.ndarray | None
    error: np.ndarray | None
    wheel_speeds: np.ndarray | None
    saturation: np.ndarray | None
    duration: float
    dt: float
    n_steps: int
    integrator: str
    wheel_speed_limit: float | None
    motor_time_constant: float | None
    rel_tol: float
    abs_tol: float
    backend: str
    robot: Robot = field(repr=False)
    controller: object = field(repr=False)
    target: object = field(default=None, repr=False)
    wheel_acceleration_limit: float | None = None

    @property
    def settings(self):
        """The :class:`~omnikin.RunSettings` the runs had."""
        from .settings import RunSettings

        return RunSettings(
            self.duration,
            self.dt,
            self.integrator,
            self.wheel_speed_limit,
            self.wheel_acceleration_limit,
            self.motor_time_constant,
        )

    @property
    def n_runs(self) -> int:
        return self.final_error.shape[0]

    def __len__(self) -> int:
        return self.n_runs

    def controller_for(self, run: int):
        """The controller of run ``run`` (the batch's controller with that run's gains)."""
        c = self.controller
        if not dataclasses.is_dataclass(c) or isinstance(c, type):  # what replace() raises
            raise TypeError(f"controller_for: {type(c).__name__} is not a dataclass instance")
        return dataclasses.replace(c, **{k: float(v[run]) for k, v in self.gains.items()})

    def columns(self) -> dict[str, np.ndarray]:
        """Per-run columns, in CSV order: ``run``, the gains, the metrics (SI units)."""
        cols = {"run": np.arange(self.n_runs)}
        cols.update(self.gains)
        cols.update(
            {
                "settling_time": self.settling_time,
                "overshoot": self.overshoot,
                "iae": self.iae,
                "peak_wheel_speed": self.peak_wheel_speed,
                "final_error_x": self.final_error[:, 0],
                "final_error_y": self.final_error[:, 1],
                "final_error_theta": self.final_error[:, 2],
                "settling_time_x": self.settling_time_components[:, 0],
                "settling_time_y": self.settling_time_components[:, 1],
                "settling_time_theta": self.settling_time_components[:, 2],
            }
        )
        return cols

    def to_csv_text(self) -> str:
        cols = self.columns()
        buf = io.StringIO()
        table = np.column_stack([np.asarray(v, dtype=float) for v in cols.values()])
        fmt = ["%d"] + ["%.17g"] * (len(cols) - 1)
        np.savetxt(buf, table, delimiter=",", fmt=fmt, header=",".join(cols), comments="")
        return buf.getvalue()

    def to_csv(self, path) -> None:
        """One row per run (:meth:`columns`), written atomically; ``inf`` for never settled."""
        atomic_write_text(path, self.to_csv_text())

    def __repr__(self) -> str:
        from .reprs import batch_repr

        return batch_repr(self)

    def _repr_html_(self) -> str:
        from .reprs import batch_html

        return batch_html(self)


def collect(plan, out: np.ndarray, robot, controller) -> BatchResult:
    """The :class:`BatchResult` of ``plan`` from its engine's output columns ``out``: settling
    times from the last sample outside the band, overshoot relative to |e(0)|, IAE = Σ‖e‖·dt."""
    settings, t = plan.settings, plan.t
    dt, k_steps = settings.dt, t.size
    e0 = out_columns(out, "e0")
    last = out_columns(out, "last_out")
    ts = np.where(last < 0, t[0], np.where(last == k_steps - 1, np.inf, (last + 1.0) * dt))
    moving_c = np.abs(e0) > plan.abs_tol
    crossing = out_columns(out, "cross") / np.where(moving_c, np.abs(e0), 1.0)
    overshoot = np.max(np.where(moving_c, np.maximum(crossing, 0.0), 0.0), axis=1)
    iae = out_columns(out, "iae_sum") * (dt if k_steps > 1 else 0.0)
    every = plan.store_every
    stored = every > 0
    store = plan.store
    return BatchResult(
        final_error=readonly(out_columns(out, "e_final")),
        settling_time=readonly(np.max(ts, axis=1)),
        settling_time_components=readonly(ts),
        overshoot=readonly(overshoot),
        iae=readonly(iae),
        peak_wheel_speed=readonly(out_columns(out, "peak_wheel_speed")),
        gains={name: readonly(plan.gain_table[:, i]) for i, name in enumerate(plan.gain_names)},
        initial_poses=readonly(plan.x0),
        targets=None if plan.moving else readonly(plan.tgt),
        t=readonly(t[::every]) if stored else None,
        pose=readonly(store[0]) if stored else None,
        error=readonly(store[1]) if stored else None,
        wheel_speeds=readonly(store[2]) if stored else None,
        saturation=readonly(store[3]) if stored else None,
        duration=settings.duration,
        dt=dt,
        n_steps=k_steps,
        integrator=settings.integrator,
        wheel_speed_limit=settings.wheel_speed_limit,
        motor_time_constant=settings.motor_time_constant,
        wheel_acceleration_limit=settings.wheel_acceleration_limit,
        rel_tol=plan.rel_tol,
        abs_tol=plan.abs_tol,
        backend=plan.backend,
        robot=robot,
        controller=controller,
        target=plan.target,
    )
