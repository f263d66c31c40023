"""``simulate_batch`` on a swerve robot: the parts the batch engine's general path uses.

A batch of a :class:`~omnikin.kinematics.swerve.SwerveRobot` runs run by run on the general path
(:func:`omnikin.simulation.batch.simulate_batch`, ``backend="general"``): each run is the closed
loop of :func:`~omnikin.simulation.loop.run_closed_loop` on the ideal swerve plant
(:class:`~omnikin.simulation.swerve_plant.SwervePlant`), exactly the run
:func:`omnikin.simulate` does for that run's gains, start and target (so it equals it to the last
bit).  There is no vectorised swerve plant: each step's whole-robot flips
(:func:`~omnikin.kinematics.swerve_optimise.optimise_modules`) are chosen per run.  The batch's
``peak_wheel_speed`` and stored ``wheel_speeds`` are module spins |u_i| [rad/s], as in
:class:`~omnikin.simulation.swerve_result.SwerveSimulationResult`.
"""

from __future__ import annotations

import numpy as np

from ..errors import SimulationError

__all__ = ["check_swerve_batch", "swerve_loop_parts", "module_spins"]


def check_swerve_batch(backend: str, motor_time_constant) -> None:
    """Refuse what a swerve batch cannot do: a fast backend, a motor lag.

    Parameters
    ----------
    backend : str
        ``"auto"`` or ``"general"`` run (the general path); ``"numba"``/``"numpy"`` are refused.
    motor_time_constant : float or None
        Must be None (the ideal swerve plant does not model a motor lag).

    Raises
    ------
    SimulationError
        Naming the keyword.

    Examples
    --------
    >>> check_swerve_batch("auto", None)
    >>> check_swerve_batch("numba", None)
    Traceback (most recent call last):
    ...
    omnikin.errors.SimulationError: backend = 'numba': a swerve robot's batch runs on the general path (its plant steers each run's modules); use backend='auto' or 'general'
    """
    if backend in ("numba", "numpy"):
        raise SimulationError(
            f"backend = {backend!r}: a swerve robot's batch runs on the general path (its "
            f"plant steers each run's modules); use backend='auto' or 'general'"
        )
    if motor_time_constant is not None:
        raise SimulationError(
            f"motor_time_constant = {motor_time_constant!r}: the ideal swerve plant does not "
            f"model a motor lag (a swerve robot is simulated with its steering, wheel-speed and "
            f"acceleration limits)"
        )


def swerve_loop_parts(robot, pose, dt: float, integrator: str):
    """The controller's robot and the plant of one swerve run: (SwerveCommandModel,
    SwervePlant) from ``pose`` with unsteered modules and the whole-robot flips (what
    :func:`~omnikin.simulation.swerve_plant.simulate_swerve` builds).

    Parameters
    ----------
    robot : SwerveRobot
    pose : (x, y, θ)
    dt : float
        [s].
    integrator : {"exact", "euler"}

    Returns
    -------
    (SwerveCommandModel, SwervePlant)

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> model, plant = swerve_loop_parts(SwerveRobot.square(0.3, radius=0.05), (0, 0, 0),
    ...                                  0.01, "exact")
    >>> model.n_wheels, plant.module_angles().tolist()
    (8, [0.0, 0.0, 0.0, 0.0])
    """
    from ..kinematics.swerve_command import SwerveCommandModel
    from .swerve_plant import SwervePlant

    return SwerveCommandModel(robot), SwervePlant(robot, pose, dt=dt, integrator=integrator)


def module_spins(command) -> np.ndarray:
    """Each module's spin |(u_ix, u_iy)| [rad/s] of commands of shape (..., 2n): (..., n).

    Parameters
    ----------
    command : array_like, shape (..., 2n)

    Returns
    -------
    ndarray, shape (..., n)

    Examples
    --------
    >>> module_spins([3.0, 4.0, 0.0, -2.0]).tolist()
    [5.0, 2.0]
    """
    u = np.asarray(command, dtype=float)
    pairs = u.reshape(u.shape[:-1] + (-1, 2))
    return np.hypot(pairs[..., 0], pairs[..., 1])
