"""The drivetrain dynamics checked against the MuJoCo roller-level model (omnikin.physics).

The MuJoCo model's hub actuators are turned into pure torque sources (gain 1, no bias), the
robot is set down and left to settle, then each wheel gets a constant torque τ for a short
time; the measured body acceleration is compared with M⁻¹·G_bᵀ·τ of
:mod:`omnikin.motors.dynamics`, with M built from the MuJoCo model's own mass matrix (body
block about the body origin, hub inertias including the armature).  The torques are those of
:func:`~omnikin.motors.dynamics.acceleration_limit` for a drivetrain whose μ is a fraction of the
model's friction, so that no roller slips.

mujoco is imported only when a check runs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .dc_motor import DCMotor
from .drivetrain import Drivetrain
from .dynamics import acceleration_limit, forward_dynamics

__all__ = ["TorqueCheck", "check_accelerations", "mujoco_drivetrain"]


@dataclass(frozen=True)
class TorqueCheck:
    """Predicted and measured body accelerations (v̇_x, v̇_y, ω̇) per direction, shape (D, 3)."""

    directions_deg: np.ndarray
    torques: np.ndarray
    predicted: np.ndarray
    measured: np.ndarray

    @property
    def relative_error(self) -> np.ndarray:
        """|measured − predicted| / |predicted| of the translational acceleration, (D,)."""
        err = np.linalg.norm(self.measured[:, :2] - self.predicted[:, :2], axis=1)
        return err / np.linalg.norm(self.predicted[:, :2], axis=1)


def mujoco_drivetrain(pm, motor: DCMotor, *, gearing: float = 1.0, mu: float = 1.0):
    """A :class:`Drivetrain` with the mass, inertia, centre of mass and hub inertias of the
    compiled MuJoCo model ``pm`` (a :class:`omnikin.physics.PhysicsModel`)."""
    import mujoco  # installed: ``pm`` was compiled by it

    data = pm.make_data()
    full = np.zeros((pm.model.nv, pm.model.nv))
    mujoco.mj_fullM(pm.model, data, full)
    planar = full[np.ix_([0, 1, 5], [0, 1, 5])]
    m = float(planar[0, 0])
    cx, cy = float(planar[1, 2]) / m, -float(planar[0, 2]) / m
    inertia = float(planar[2, 2]) - m * (cx * cx + cy * cy)
    hubs = np.array([full[k, k] for k in pm.hub_dof])
    return Drivetrain(
        pm.robot,
        motor,
        mass=m,
        gearing=gearing,
        mu=mu,
        moment_of_inertia=inertia,
        wheel_inertia=hubs,
        com_offset=(cx, cy),
    )


def check_accelerations(
    robot,
    directions_deg=tuple(range(0, 360, 30)),
    *,
    motor: str = "gobilda-5203-312",
    friction: float = 1.0,
    mu_fraction: float = 0.5,
    settle: float = 0.3,
    hold: float = 0.1,
    rollers: int = 12,
    **settings,
) -> TorqueCheck:
    """Drive the MuJoCo model of ``robot`` from rest with the wheel torques of the largest
    acceleration (at μ = ``mu_fraction``·``friction``) in each body direction, and measure."""
    from ..physics.model import load_model

    pm = load_model(robot, rollers, friction=friction, **settings)
    mdl = pm.model
    mdl.actuator_gainprm[:, 0] = 1.0  # ctrl is the hub torque [N·m]
    mdl.actuator_biasprm[:, :3] = 0.0
    dt = mujoco_drivetrain(pm, DCMotor.from_name(motor), mu=mu_fraction * friction)
    ang = np.radians(np.asarray(directions_deg, dtype=float))
    lim = acceleration_limit(dt, ang, 0.0, sag=False)
    predicted = forward_dynamics(dt, np.zeros((len(ang), 3)), lim.wheel_torques)
    measured = np.empty_like(predicted)
    n_settle = round(settle / pm.timestep)
    n_hold = round(hold / pm.timestep)
    for j, tau in enumerate(lim.wheel_torques):
        data = pm.make_data()
        data.ctrl[:] = 0.0
        pm.step(data, n_settle)
        v0 = pm.body_twist(data)
        data.ctrl[:] = tau
        pm.step(data, n_hold)
        measured[j] = (pm.body_twist(data) - v0) / (n_hold * pm.timestep)
    return TorqueCheck(
        np.asarray(directions_deg, dtype=float), lim.wheel_torques, predicted, measured
    )
