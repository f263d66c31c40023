"""``simulate`` for a swerve robot: the ideal swerve plant's run as a :class:`SimulationResult`.

:func:`omnikin.simulate` hands a :class:`~omnikin.kinematics.swerve.SwerveRobot` to
:func:`simulate_swerve_result`, which runs :func:`~omnikin.simulation.swerve_plant.simulate_swerve`
and converts its :class:`~omnikin.simulation.swerve_plant.SwerveRun` into a
:class:`SwerveSimulationResult`: the same samples as any run (pose, reference, error, metrics,
CSV, plots, logs), with

* ``wheel_speeds`` (K, n): each module's commanded spin |u_i| = |(u_ix, u_iy)| [rad/s] (≥ 0;
  after the wheel-speed limit, which bounds it);
* ``module_angles`` (K, n): where each module pointed before the step [rad], in (−π, π];
* ``command`` (K, 2n): the controller's command, the stacked contact velocities (u_ix, u_iy) per
  module [rad/s] (:mod:`omnikin.kinematics.swerve_command`).

``saturation`` and ``controller_flags`` are recorded on the way (the controller is wrapped in a
pass-through recorder; the wheel-speed limit's factor is the loop's own, limit/peak of the
controller's command), and so is ``progress``.  The CSV gains the columns ``a_1 … a_n`` (module
angles [rad]) after those of every run.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .._checks import describe
from ..errors import SimulationError
from .result import SimulationResult, csv_header, format_rows, CSV_CHUNK_VALUES

__all__ = ["SwerveSimulationResult", "simulate_swerve_result", "swerve_csv_header"]


def swerve_csv_header(n_modules: int, sensing: bool = False) -> list[str]:
    """The CSV header of a swerve run: :func:`~omnikin.simulation.result.csv_header` for the
    n module spins ``u_1 … u_n``, then the module angles ``a_1 … a_n`` [rad].

    Parameters
    ----------
    n_modules : int
    sensing : bool
        With the estimator's columns (``x_est, y_est, theta_est, slip``) before the angles.

    Returns
    -------
    list of str

    Examples
    --------
    >>> swerve_csv_header(2)[10:]
    ['u_1', 'u_2', 'a_1', 'a_2']
    """
    return csv_header(n_modules, sensing) + [f"a_{i + 1}" for i in range(n_modules)]


@dataclass(frozen=True, eq=False, repr=False)  # SimulationResult's one-line repr
class SwerveSimulationResult(SimulationResult):
    """A :class:`~omnikin.simulation.result.SimulationResult` of a swerve robot (module
    documentation): ``wheel_speeds`` are the module spins |u_i| [rad/s], ``robot`` the
    :class:`~omnikin.kinematics.swerve.SwerveRobot`.

    Attributes
    ----------
    module_angles : (K, n) ndarray
        Each module's angle before the step [rad], in (−π, π].
    command : (K, 2n) ndarray
        The command sent, (u_ix, u_iy) per module [rad/s].

    Examples
    --------
    >>> import omnikin
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> robot = SwerveRobot.square(0.3, radius=0.05, steering_rate_limit=10.0)
    >>> res = omnikin.simulate(robot, omnikin.ExponentialController(1.0), (0.0, 1.0, 0.0),
    ...                        (0.0, 0.0, 0.0), 1.0, 0.01)
    >>> res.wheel_speeds.shape, res.module_angles.shape, res.command.shape
    ((100, 4), (100, 4), (100, 8))
    >>> np.degrees(res.module_angles[-1]).round(1).tolist()  # left, and back a little (the
    [93.0, 93.0, 93.0, 93.0]
    >>> bool(res.pose[0, 0] == 0.0 and res.pose[-1, 0] < 0.1)   # turn pushed it forward)
    True
    """

    module_angles: np.ndarray | None = field(default=None, repr=False)
    command: np.ndarray | None = field(default=None, repr=False)

    @property
    def module_speeds(self) -> np.ndarray:
        """Each module's commanded spin |u_i| [rad/s], (K, n): ``wheel_speeds``."""
        return self.wheel_speeds

    def table(self) -> np.ndarray:
        """All columns of :func:`swerve_csv_header` as one array."""
        return self._table_rows(0, self.t.size)

    def _table_rows(self, start: int, stop: int) -> np.ndarray:
        angles = self.module_angles
        assert angles is not None  # every swerve run and swerve CSV has them
        return np.column_stack([super()._table_rows(start, stop), angles[slice(start, stop)]])

    def write_csv(self, fh) -> None:
        """Write the CSV (header of :func:`swerve_csv_header`) to the open text file ``fh``."""
        sensing = self.estimate is not None
        header = swerve_csv_header(self.n_wheels, sensing)
        fh.write(",".join(header) + "\n")
        rows = max(1, CSV_CHUNK_VALUES // len(header))
        for start in range(0, self.t.size, rows):
            fh.write(format_rows(self._table_rows(start, start + rows)))


_NOT_ON_SWERVE = ("motor_time_constant", "imperfections", "drivetrain")
_SENSING = ("sensors", "estimator", "slip_detector")


def simulate_swerve_result(
    robot,
    controller,
    target,
    initial_pose,
    duration: float | None = None,
    dt: float | None = None,
    *,
    settings=None,
    integrator: str = "exact",
    wheel_speed_limit: float | None = None,
    wheel_acceleration_limit: float | None = None,
    progress=None,
    module_angles=None,
    optimise: str = "robot",
    **options,
) -> SwerveSimulationResult:
    """Run ``controller`` on the ideal swerve plant
    (:func:`~omnikin.simulation.swerve_plant.simulate_swerve`); what :func:`omnikin.simulate`
    does for a swerve robot.

    Parameters
    ----------
    robot : SwerveRobot
    controller, target, initial_pose, duration, dt, settings, integrator, wheel_speed_limit, \
wheel_acceleration_limit, progress
        As :func:`omnikin.simulate`; ``wheel_speed_limit`` [rad/s] bounds each module's spin,
        ``wheel_acceleration_limit`` [rad/s²] each module's change of command per step.
    module_angles : array_like, optional
        The modules' angles at the start [rad] (default 0).
    optimise : {"robot", "module"}
        omnikin's whole-robot flips or WPILib's per-module ``optimize``.
    **options
        :func:`omnikin.simulate`'s other keywords: ``sensors``, ``estimator``,
        ``slip_detector`` and ``imperfections`` (slip events) pass through; ``None`` is
        accepted for ``motor_time_constant`` and ``drivetrain``, a value refused (the swerve
        plant does not model them).

    Returns
    -------
    SwerveSimulationResult

    Raises
    ------
    SimulationError
        What :func:`~omnikin.simulation.swerve_plant.simulate_swerve` refuses, and an option
        the swerve plant does not model.

    Examples
    --------
    >>> import omnikin
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> robot = SwerveRobot.square(0.3, radius=0.05)
    >>> res = simulate_swerve_result(robot, omnikin.ExponentialController(1.0),
    ...                              (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), 2.0, 0.01,
    ...                              wheel_speed_limit=10.0)
    >>> float(res.wheel_speeds.max()), bool(res.saturation.min() < 1.0)
    (10.0, True)
    """
    from .settings import run_settings
    from .swerve_plant import simulate_swerve

    passed = {}
    for name, value in options.items():
        if name not in _NOT_ON_SWERVE + _SENSING:
            raise SimulationError(f"{name}: not a keyword of omnikin.simulate")
        if value is None:
            continue
        if name in _SENSING or name == "imperfections":
            passed[name] = value
            continue
        raise SimulationError(
            f"{name} = {describe(value)}: the ideal swerve plant does not model it "
            f"(a swerve robot is simulated with its steering, wheel-speed and acceleration "
            f"limits)"
        )
    run = run_settings(
        settings,
        duration,
        dt,
        integrator=integrator,
        wheel_speed_limit=wheel_speed_limit,
        wheel_acceleration_limit=wheel_acceleration_limit,
        motor_time_constant=None,
    )
    if run.motor_time_constant is not None:  # from settings=
        raise SimulationError(
            "motor_time_constant: the ideal swerve plant does not model a motor lag (a swerve "
            "robot is simulated with its steering, wheel-speed and acceleration limits)"
        )
    return simulate_swerve(
        robot,
        controller,
        target,
        initial_pose,
        run.duration,
        run.dt,
        wheel_speed_limit=run.wheel_speed_limit,
        wheel_acceleration_limit=run.wheel_acceleration_limit,
        integrator=run.integrator,
        module_angles=module_angles,
        optimise=optimise,
        progress=progress,
        **passed,
    )
