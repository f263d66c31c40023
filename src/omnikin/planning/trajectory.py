"""A timed trajectory along a path: s(t) piecewise quadratic (constant s̈ between grid points).

A :class:`Trajectory` is a target for :func:`omnikin.simulate` (``evaluate(t)`` → world pose and
world velocity); before t = 0 it holds the first pose and after ``duration`` the last, at rest.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from ..targets.base import as_times
from .path import PosePath
from .solver import path_twists

__all__ = ["Trajectory"]


class _Drive(Protocol):
    """What a trajectory needs of its robot: a :class:`~omnikin.Robot` or a swerve robot's
    command model (:class:`~omnikin.kinematics.swerve_command.SwerveCommandModel`)."""

    @property
    def n_wheels(self) -> int: ...

    @property
    def body_jacobian(self) -> np.ndarray: ...


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A time-optimal (or any s(t)-timed) trajectory along a :class:`~.path.PosePath`.

    Sampled every ``dt`` (and at ``duration``): ``t`` (K,) [s], ``pose`` (K, 3) world (x, y, θ),
    ``velocity`` (K, 3) world (ẋ, ẏ, θ̇), ``wheel_speeds`` (K, n) [rad/s] and
    ``wheel_accelerations`` (K, n) [rad/s²].  ``grid`` (N+1,) are the path positions [m] of the
    parametrisation, ``grid_times`` their times and ``path_speed`` ṡ there; between grid points
    s̈ is constant.  Build with :func:`omnikin.time_optimal_trajectory`.

    Attributes
    ----------
    t, pose, velocity, wheel_speeds, wheel_accelerations : ndarray
        The samples described above.
    duration : float
        Time to the end of the path [s].

    Examples
    --------
    >>> import omnikin
    >>> traj = omnikin.time_optimal_trajectory(omnikin.presets.four_mecanum(l1=0.25, l2=0.1,
    ...                                        radius=0.05), [[0, 0, 0], [3, 0, 0]],
    ...                                        wheel_speed_limit=60)
    >>> round(traj.duration, 3)
    1.0
    """

    robot: _Drive
    path: PosePath
    grid: np.ndarray
    grid_times: np.ndarray
    path_speed: np.ndarray
    wheel_speed_limit: np.ndarray
    wheel_acceleration_limit: np.ndarray | None
    dt: float
    t: np.ndarray
    pose: np.ndarray
    velocity: np.ndarray
    wheel_speeds: np.ndarray
    wheel_accelerations: np.ndarray
    is_static: bool = False

    @classmethod
    def from_profile(
        cls, robot, path, grid, path_speed, grid_times, limits, acc_limits, dt: float
    ) -> Trajectory:
        duration = float(grid_times[-1])
        k = int(np.floor(duration / dt + 1e-9))
        t = np.arange(k + 1) * dt
        if duration - t[-1] > 1e-9 * dt:
            t = np.append(t, duration)
        for a in (grid, path_speed, grid_times, limits, acc_limits):
            if a is not None:
                a.setflags(write=False)
        traj = cls(
            robot,
            path,
            grid,
            grid_times,
            path_speed,
            limits,
            acc_limits,
            float(dt),
            t,
            np.empty((0, 3)),
            np.empty((0, 3)),
            np.empty((0, robot.n_wheels)),
            np.empty((0, robot.n_wheels)),
        )
        pose, vel, u, du = traj._state(t)
        for a in (t, pose, vel, u, du):
            a.setflags(write=False)
        object.__setattr__(traj, "pose", pose)
        object.__setattr__(traj, "velocity", vel)
        object.__setattr__(traj, "wheel_speeds", u)
        object.__setattr__(traj, "wheel_accelerations", du)
        return traj

    @property
    def duration(self) -> float:
        """Time to the end of the path [s]."""
        return float(self.grid_times[-1])

    def _facts(self) -> list[tuple[str, str]]:
        lim = np.asarray(self.wheel_speed_limit)
        acc = self.wheel_acceleration_limit
        u = np.abs(np.asarray(self.wheel_speeds))
        start, end = self.pose[0], self.pose[-1]
        return [
            ("robot", f"{self.robot.n_wheels}-wheel robot {getattr(self.robot, 'name', '')!r}"),
            ("duration", f"{self.duration:.4g} s, {self.t.size} samples at dt = {self.dt:g} s"),
            (
                "path",
                f"{float(self.grid[-1]):.4g} m from ({start[0]:.4g}, {start[1]:.4g}) to "
                f"({end[0]:.4g}, {end[1]:.4g}) m",
            ),
            ("top speed", f"{float(self.speed.max()):.4g} m/s"),
            (
                "wheel limits",
                f"|u| ≤ {lim.min():.4g} rad/s"
                + ("" if acc is None else f", |u̇| ≤ {np.asarray(acc).min():.4g} rad/s²"),
            ),
            ("peak |u|", f"{float(u.max()):.4g} rad/s"),
        ]

    def __repr__(self) -> str:
        f = dict(self._facts())
        return (
            f"Trajectory({f['robot']}, {f['duration']}; {f['path']}; top speed "
            f"{f['top speed']}, peak |u| {f['peak |u|']} within {f['wheel limits']})"
        )

    def _repr_html_(self) -> str:
        from .._display import facts_table

        return facts_table("Trajectory", self._facts())

    @property
    def speed(self) -> np.ndarray:
        """Translational speed √(ẋ² + ẏ²) at the samples [m/s], shape (K,)."""
        return np.hypot(self.velocity[:, 0], self.velocity[:, 1])

    def _profile(self, t):
        """(s, ṡ, s̈) at times t (clipped to [0, duration])."""
        tg, sg, sd = self.grid_times, self.grid, self.path_speed
        tc = np.clip(t, 0.0, tg[-1])
        k = np.clip(np.searchsorted(tg, tc, side="right") - 1, 0, tg.size - 2)
        tau = tc - tg[k]
        sdd = (sd[k + 1] ** 2 - sd[k] ** 2) / (2.0 * (sg[k + 1] - sg[k]))
        s = np.clip(sg[k] + sd[k] * tau + 0.5 * sdd * tau * tau, sg[k], sg[k + 1])
        v = np.clip(sd[k] + sdd * tau, 0.0, None)
        outside = (t < 0.0) | (t > tg[-1])
        return s, np.where(outside, 0.0, v), np.where(outside, 0.0, sdd)

    def _state(self, t):
        s, sd, sdd = self._profile(t)
        q, d1, _ = self.path.evaluate(s)
        _, xi, dxi = path_twists(self.path, s)
        gb = self.robot.body_jacobian
        u = (xi @ gb.T) * sd[:, None]
        du = (xi @ gb.T) * sdd[:, None] + (dxi @ gb.T) * (sd * sd)[:, None]
        return q, d1 * sd[:, None], u, du

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray]:
        """t (K,) [s] → (pose (K, 3), world velocity (K, 3)): the :class:`omnikin.Target` protocol."""
        q, v, _, _ = self._state(as_times(t))
        return q, v

    def wheel_state(self, t) -> tuple[np.ndarray, np.ndarray]:
        """(wheel speeds (K, n) [rad/s], wheel accelerations (K, n) [rad/s²]) at times t."""
        _, _, u, du = self._state(as_times(t))
        return u, du
