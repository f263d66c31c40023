"""The paper's closed loop with the MuJoCo swerve model as the plant (the one loop of
:func:`omnikin.simulation.loop.run_closed_loop`, a plant that steers and drives real hinges).

Every control period the controller's command (the modules' (u_x, u_y) pairs of
:class:`~omnikin.kinematics.swerve_command.SwerveCommandModel`) becomes module states, flipped for
the whole robot from the steering angles the hinges have
(:func:`~omnikin.kinematics.swerve_optimise.optimise_modules`, cosine-compensated: a module still
turning drives only the part of its command along where it points); the steering servos get the
angles (the short way round from where each hinge is) and the drive servos the spins, held for
the period.
"""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError
from ..geometry import wrap_angle
from ..kinematics.swerve_command import SwerveCommandModel
from ..kinematics.swerve_optimise import optimise_modules
from .swerve_model import SwervePhysicsModel

__all__ = ["SwerveMujocoPlant", "swerve_closed_loop"]


class SwerveMujocoPlant:
    """``pose()`` (θ unwrapped) and ``apply(command)`` for :func:`run_closed_loop`."""

    def __init__(self, model: SwervePhysicsModel, pose, substeps: int) -> None:
        self.model = model
        self.robot = model.robot
        self.command_model = SwerveCommandModel(model.robot)
        self.data = model.make_data(pose=pose)
        self.substeps = int(substeps)
        self.theta = float(pose[2])

    def pose(self) -> np.ndarray:
        d = self.data
        w, qx, qy, qz = d.qpos[3:7]
        yaw = float(np.arctan2(2.0 * (w * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz)))
        self.theta += wrap_angle(yaw - self.theta)
        return np.array([d.qpos[0], d.qpos[1], self.theta])

    def module_angles(self) -> np.ndarray:
        """The steering hinges' angles, wrapped to (−π, π] [rad]."""
        return np.asarray(wrap_angle(self.data.qpos[self.model.steer_qpos]))  # (n,) stays (n,)

    def apply(self, command) -> None:
        joint = self.data.qpos[self.model.steer_qpos].copy()
        now = wrap_angle(joint)
        wanted = self.command_model.module_states(command, now)
        target = optimise_modules(self.robot, wanted, now, cosine_compensation=True)
        goal = joint + wrap_angle(target.angles - now)  # the short way from the hinge
        self.model.command(self.data, goal, target.speeds)
        self.model.step(self.data, self.substeps)


def swerve_closed_loop(
    model: SwervePhysicsModel,
    controller,
    target,
    initial_pose,
    duration: float,
    dt: float = 0.01,
    *,
    wheel_speed_limit: float | None = None,
):
    """Run ``controller`` on the MuJoCo swerve model; returns a
    :class:`~omnikin.simulation.swerve_plant.SwerveRun` (module angles from the hinges)."""
    from ..control.controller import wraps_heading
    from ..simulation.loop import run_closed_loop
    from ..simulation.simulate import (
        check_parts,
        check_pose,
        check_settings,
        reference_samples,
        time_grid,
    )
    from ..simulation.swerve_plant import SwerveRun
    from ..targets import StaticTarget

    if not isinstance(model, SwervePhysicsModel):
        raise SimulationError("model: must be a SwervePhysicsModel (load_swerve_model)")
    if not callable(getattr(target, "evaluate", None)):
        target = StaticTarget(tuple(check_pose(target, "target")))
    check_parts(controller, target)
    duration, dt, limit, _ = check_settings(duration, dt, "exact", wheel_speed_limit)
    ratio = dt / model.timestep
    substeps = round(ratio)
    if substeps < 1 or abs(ratio - substeps) > 1e-9 * max(1.0, ratio):
        raise SimulationError(
            f"dt = {dt!r} s: must be a whole multiple of the physics timestep {model.timestep:g} s"
        )
    x0 = check_pose(initial_pose)
    plant = SwerveMujocoPlant(model, x0, substeps)
    cmd_model = plant.command_model
    state = controller.start(cmd_model, dt)
    t = time_grid(duration, dt)
    ref, ref_vel = reference_samples(target, t, wraps_heading(controller))
    angles = []

    class _Recording:
        def pose(self):
            return plant.pose()

        def module_angles(self):
            return plant.module_angles()

        def apply(self, u):
            angles.append(plant.module_angles())
            plant.apply(u)

    rec = run_closed_loop(
        cmd_model,
        controller,
        target,
        _Recording(),
        t,
        ref,
        ref_vel,
        dt=dt,
        wheel_speed_limit=limit,
        state=state,
    )
    return SwerveRun(
        t=t,
        pose=rec.pose,
        reference=ref,
        error=rec.error,
        command=rec.wheel_speeds,
        module_angles=np.array(angles),
    )
