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


def step_pose(pose, body_twist, dt: float, integrator: str) -> np.ndarray:
    """Pose after one step of ``dt`` with the body twist (v_x, v_y, ω) held constant."""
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
