"""The paper's ideal plant (Sec IV: the internal robot controller realises the wheel speeds, and
the body moves with the least-squares twist ẋ = G†u of Eq.28) and its integrators."""

from __future__ import annotations

import math

import numpy as np

from ..errors import SimulationError
from ..geometry import body_to_world, integrate_body_twist

__all__ = ["INTEGRATORS", "step_pose", "MotorLag"]

#: ``"euler"``: x_{k+1} = x_k + dt·G(θ_k)†u_k (the paper's).  ``"exact"``: zero-order hold — the
#: wheel speeds, hence the body twist G_b†u, are constant over the step, and the pose follows the
#: SE(2) exponential exactly.
INTEGRATORS = ("exact", "euler")


def _step_one(pose: np.ndarray, twist: np.ndarray, dt: float, exact: bool) -> np.ndarray:
    """:func:`step_pose` for a single pose, in scalar arithmetic (the same formulas as
    :func:`omnikin.geometry.se2_exp`, without the array overhead of one-element calls)."""
    x, y, th = float(pose[0]), float(pose[1]), float(pose[2])
    vx, vy, w = float(twist[0]) * dt, float(twist[1]) * dt, float(twist[2])
    phi = w * dt
    if exact:
        if abs(phi) < 1e-4:
            p2 = phi * phi
            a = 1.0 - p2 / 6.0 + p2 * p2 / 120.0
            b = phi / 2.0 - phi * p2 / 24.0 + phi * p2 * p2 / 720.0
        else:
            a = math.sin(phi) / phi
            b = 2.0 * math.sin(0.5 * phi) ** 2 / phi
        vx, vy = a * vx - b * vy, b * vx + a * vy
    c, s = math.cos(th), math.sin(th)
    return np.array([x + (c * vx - s * vy), y + (s * vx + c * vy), th + phi])


def step_pose(pose, body_twist, dt: float, integrator: str) -> np.ndarray:
    """Pose after one step of ``dt`` with the body twist (v_x, v_y, ω) held constant."""
    if integrator in INTEGRATORS and np.ndim(pose) == 1 and np.ndim(body_twist) == 1:
        return _step_one(pose, body_twist, dt, integrator == "exact")
    if integrator == "exact":
        return integrate_body_twist(pose, body_twist, dt)
    if integrator == "euler":
        p = np.asarray(pose, dtype=float)
        return p + dt * body_to_world(body_twist, p[..., 2])
    raise SimulationError(f"integrator = {integrator!r}: must be one of {', '.join(INTEGRATORS)}")


class MotorLag:
    """First-order wheel-motor response τ·u̇_a = u − u_a, discretised exactly for a command held
    over each step: u_a ← u_a + (1 − e^{−dt/τ})(u − u_a).  The plant then uses u_a over the step."""

    __slots__ = ("blend",)

    def __init__(self, time_constant: float, dt: float) -> None:
        if not (math.isfinite(time_constant) and time_constant > 0):
            raise SimulationError(f"motor_time_constant = {time_constant!r}: must be a finite "
                                  f"number > 0 [s] (or None for an ideal motor)")
        self.blend = -math.expm1(-dt / time_constant)

    def __call__(self, actual: np.ndarray, command: np.ndarray) -> np.ndarray:
        return actual + self.blend * (command - actual)
