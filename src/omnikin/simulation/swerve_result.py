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

import inspect
from dataclasses import dataclass, field

import numpy as np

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


@dataclass(frozen=True, eq=False)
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

    def table(self) -> np.ndarray:
        """All columns of :func:`swerve_csv_header` as one array."""
        return self._table_rows(0, self.t.size)

    def _table_rows(self, start: int, stop: int) -> np.ndarray:
        return np.column_stack(
            [super()._table_rows(start, stop), self.module_angles[slice(start, stop)]]
        )

    def write_csv(self, fh) -> None:
        """Write the CSV (header of :func:`swerve_csv_header`) to the open text file ``fh``."""
        sensing = self.estimate is not None
        header = swerve_csv_header(self.n_wheels, sensing)
        fh.write(",".join(header) + "\n")
        rows = max(1, CSV_CHUNK_VALUES // len(header))
        for start in range(0, self.t.size, rows):
            fh.write(format_rows(self._table_rows(start, start + rows)))


class _Recorder:
    """A pass-through controller: records the command and flag of every step, and reports
    progress (``simulate_swerve`` keeps neither)."""

    def __init__(self, controller, steps: int, progress) -> None:
        self.controller = controller
        self.raw: list = []
        self.flags: list[int] = []
        self._progress = progress
        self._steps = steps
        self._every = max(1, steps // 100)
        self.wrap_heading = bool(getattr(controller, "wrap_heading", True))

    def start(self, robot, dt):
        return self.controller.start(robot, dt)

    def step(self, step, state):
        if self._progress is not None and step.k % self._every == 0:
            self._progress(step.k, self._steps)
        out = self.controller.step(step, state)
        try:
            u, _, *rest = out
            self.raw.append(np.array(u, dtype=float))
            self.flags.append(int(rest[0]) if rest else 0)
        except (TypeError, ValueError):
            pass  # the loop refuses it, naming the step
        return out


_NOT_ON_SWERVE = (
    "wheel_acceleration_limit",
    "motor_time_constant",
    "imperfections",
    "drivetrain",
)
_SENSING = ("sensors", "estimator", "slip_detector")


def simulate_swerve_result(
    robot,
    controller,
    target,
    initial_pose,
    duration: float,
    dt: float,
    *,
    integrator: str = "exact",
    wheel_speed_limit: float | None = None,
    progress=None,
    module_angles=None,
    optimise: str = "robot",
    **options,
) -> SwerveSimulationResult:
    """Run ``controller`` on the ideal swerve plant
    (:func:`~omnikin.simulation.swerve_plant.simulate_swerve`) and return the run as a
    :class:`SwerveSimulationResult`; what :func:`omnikin.simulate` does for a swerve robot.

    Parameters
    ----------
    robot : SwerveRobot
    controller, target, initial_pose, duration, dt, integrator, wheel_speed_limit, progress
        As :func:`omnikin.simulate`; ``wheel_speed_limit`` [rad/s] bounds each module's spin.
    module_angles : array_like, optional
        The modules' angles at the start [rad] (default 0).
    optimise : {"robot", "module"}
        omnikin's whole-robot flips or WPILib's per-module ``optimize``.
    **options
        :func:`omnikin.simulate`'s other keywords: ``None`` is accepted for each; a value for
        one the swerve plant does not model (``wheel_acceleration_limit``,
        ``motor_time_constant``, ``imperfections``, ``drivetrain``; the sensing keywords unless
        ``simulate_swerve`` takes them) is refused.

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
    from .simulate import time_grid, check_settings
    from .swerve_plant import simulate_swerve

    accepted = inspect.signature(simulate_swerve).parameters
    passed = {}
    for name, value in options.items():
        if name not in _NOT_ON_SWERVE + _SENSING:
            raise SimulationError(f"{name}: not a keyword of omnikin.simulate")
        if value is None:
            continue
        if name in accepted:
            passed[name] = value
            continue
        raise SimulationError(
            f"{name} = {type(value).__name__} object: the ideal swerve plant does not model it "
            f"(a swerve robot is simulated with its steering and a wheel-speed limit only)"
        )
    duration, dt, limit, _ = check_settings(duration, dt, integrator, wheel_speed_limit)
    if progress is not None and not callable(progress):
        raise SimulationError("progress: must be a callable progress(k, K)")
    steps = time_grid(duration, dt).size
    recorder = _Recorder(controller, steps, progress)
    from ..control.controller import check_controller

    check_controller(controller)  # named as the user's object, not the recorder
    run = simulate_swerve(
        robot,
        recorder,
        target,
        initial_pose,
        duration,
        dt,
        wheel_speed_limit=limit,
        integrator=integrator,
        module_angles=module_angles,
        optimise=optimise,
        **passed,
    )
    if progress is not None:
        progress(steps, steps)
    from ..kinematics.swerve_command import SwerveCommandModel
    from ..targets import StaticTarget
    from .simulate import check_pose

    model = SwerveCommandModel(robot)
    pairs = run.command.reshape(run.t.size, -1, 2)
    spins = np.hypot(pairs[..., 0], pairs[..., 1])
    saturation = np.ones(run.t.size)
    if limit is not None:
        for k, u in enumerate(recorder.raw):
            peak = model.command_peak(u)
            if peak > limit:
                saturation[k] = limit / peak
    if not callable(getattr(target, "evaluate", None)):
        target = StaticTarget(tuple(check_pose(target, "target")))
    _, ref_vel = target.evaluate(run.t)
    return SwerveSimulationResult(
        t=run.t,
        pose=run.pose,
        reference=run.reference,
        reference_velocity=np.array(ref_vel, dtype=float),
        error=run.error,
        wheel_speeds=spins,
        saturation=saturation,
        dt=dt,
        integrator=integrator,
        robot=robot,
        controller=controller,
        target=target,
        controller_flags=np.array(recorder.flags, dtype=np.int64),
        estimate=getattr(run, "estimate", None),
        estimate_covariance=getattr(run, "estimate_covariance", None),
        slip=getattr(run, "slip", None),
        module_angles=run.module_angles,
        command=run.command,
    )
