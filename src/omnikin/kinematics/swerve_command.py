"""A swerve robot's command as a linear map, so that every control law drives it unchanged.

The contact velocity w_i of module i is linear in the body twist (w = A·ξ); its module state
(spin, angle) is not.  The command vector of a swerve robot is therefore the stacked contact
velocities in wheel-spin units, u = (w_1x/r_1, w_1y/r_1, w_2x/r_2, …) [rad/s], length 2n:
u = G_b·ξ with G_b = diag(1/r)·A, exactly the shape a law of the paper computes
(u = G(θ)·v, Eq.27).  The plant (:class:`omnikin.simulation.swerve_plant.SwervePlant`) turns each
pair (u_ix, u_iy) into a module state — spin |u_i|, angle atan2(u_iy, u_ix) — and steers to it.

A wheel-speed limit applies to each module's |u_i| (:meth:`SwerveCommandModel.command_peak`), not
to the components.

>>> from omnikin.kinematics.swerve import SwerveRobot
>>> model = SwerveCommandModel(SwerveRobot.square(0.3, radius=0.05))
>>> model.n_wheels, model.body_jacobian.shape
(8, (8, 3))
>>> model.module_states(model.wheel_speeds([0.0, 1.0, 0.0], 0.0)).angles_deg.tolist()
[90.0, 90.0, 90.0, 90.0]
"""

from __future__ import annotations

import math

import numpy as np

from .._arrays import readonly
from .._checks import finite_angles, finite_array, show
from ..errors import GeometryError
from ..geometry import world_to_body
from .swerve import REST_SPEED, ModuleStates, SwerveRobot, _wrap

__all__ = ["SwerveCommandModel"]


class SwerveCommandModel:
    """The linear command form of a :class:`SwerveRobot` (module documentation)."""

    __slots__ = ("__weakref__", "_gb", "_pinv", "_robot")

    def __init__(self, robot: SwerveRobot) -> None:
        if not isinstance(robot, SwerveRobot):
            raise GeometryError(f"robot = {show(robot)}: must be an omnikin SwerveRobot")
        self._robot = robot
        self._gb = readonly(robot.velocity_matrix / np.repeat(robot.radii, 2)[:, None])
        self._pinv = readonly(np.linalg.pinv(self._gb))

    @property
    def swerve(self) -> SwerveRobot:
        return self._robot

    @property
    def name(self) -> str | None:
        return self._robot.name

    @property
    def n_wheels(self) -> int:
        """The command's length, 2n (two components per module)."""
        return 2 * self._robot.n_modules

    @property
    def body_jacobian(self) -> np.ndarray:
        """G_b = diag(1/r)·A, shape (2n, 3)."""
        return self._gb

    @property
    def body_pseudo_inverse(self) -> np.ndarray:
        return self._pinv

    def wheel_speeds(self, velocity, theta) -> np.ndarray:
        """u = G_b·R(θ)ᵀ·(ẋ, ẏ, θ̇): the command for world-frame rates at heading θ."""
        v = finite_array("velocity", velocity, 3, "world rate (ẋ, ẏ, θ̇)")
        return world_to_body(v, finite_angles("theta", theta)) @ self._gb.T

    def body_wheel_speeds(self, twist) -> np.ndarray:
        return finite_array("twist", twist, 3, "body twist component") @ self._gb.T

    def body_twist(self, command) -> np.ndarray:
        """The least-squares body twist G_b†·u of a command (what the modules push for once
        aligned), as :meth:`omnikin.Robot.body_twist` of a wheel command."""
        return finite_array("command", command, self.n_wheels, "command component") @ self._pinv.T

    def command_peak(self, command) -> float:
        """max_i |u_i| over modules [rad/s]: the module spin the command asks for at most."""
        u = np.asarray(command, dtype=float).reshape(-1, 2)
        return float(np.max(np.hypot(u[:, 0], u[:, 1])))

    def rate_limited(self, command, previous, max_change: float):
        """The command after a module acceleration limit: every module's |u_i − previous_i| ≤
        ``max_change`` [rad/s] (a disc about its previous command), with the largest common
        scale u = s·command, s ∈ [0, 1] (the twist's direction kept); when no scale fits,
        u = previous + r·(command − previous) with the largest r.  Returns ``(u, s or r)``, as
        :func:`omnikin.control.limits.rate_limited` does for wheels.

        >>> model = SwerveCommandModel(SwerveRobot.square(0.3, radius=0.05))
        >>> u, s = model.rate_limited(np.array([3.0, 4.0] * 4), np.zeros(8), 1.0)
        >>> round(s, 12), round(float(np.hypot(u[0], u[1])), 12)
        (0.2, 1.0)
        """
        c = np.asarray(command, dtype=float).reshape(-1, 2)
        p = np.asarray(previous, dtype=float).reshape(-1, 2)
        m = float(max_change)
        # |s·c − p|² ≤ m²:  |c|²·s² − 2(c·p)·s + |p|² − m² ≤ 0, per module
        aa = np.sum(c * c, axis=1)
        bb = np.sum(c * p, axis=1)
        cc = np.sum(p * p, axis=1) - m * m
        lo, hi = 0.0, 1.0
        for a2, b2, c2 in zip(aa.tolist(), bb.tolist(), cc.tolist()):
            if a2 == 0.0:
                if c2 > 0.0:
                    lo, hi = 1.0, 0.0
                continue
            disc = b2 * b2 - a2 * c2
            if disc < 0.0:
                lo, hi = 1.0, 0.0
                break
            root = math.sqrt(disc)
            lo, hi = max(lo, (b2 - root) / a2), min(hi, (b2 + root) / a2)
        if lo <= hi:
            s, step = min(hi, 1.0), 4e-16 * max(hi, 1e-300)
            for _ in range(24):  # rounding only: step s down until the discs hold in floats
                if s <= lo or not np.any(np.sum((s * c - p) ** 2, axis=1) > m * m):
                    break
                s, step = max(lo, s - step), 2.0 * step
            return (c * s).reshape(-1), s
        change = c - p
        r = m / float(np.max(np.hypot(change[:, 0], change[:, 1])))
        return (p + r * change).reshape(-1), r

    def module_states(self, command, previous_angles=None) -> ModuleStates:
        """Module states (spin ≥ 0 [rad/s], angle) of a command; modules at rest keep
        ``previous_angles`` (default 0)."""
        u = finite_array("command", command, self.n_wheels, "command component")
        pairs = u.reshape(u.shape[:-1] + (-1, 2))
        spin = np.hypot(pairs[..., 0], pairs[..., 1])
        prev = (
            np.zeros(self._robot.n_modules)
            if previous_angles is None
            else np.asarray(previous_angles, dtype=float)
        )
        angle = np.where(
            spin * self._robot.radii > REST_SPEED, np.arctan2(pairs[..., 1], pairs[..., 0]), prev
        )
        return ModuleStates(spin, _wrap(angle))
