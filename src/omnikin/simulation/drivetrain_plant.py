"""A dynamic plant for the closed loop: the controller's wheel-speed command goes to per-wheel
velocity loops (feedforward k_S, k_V, k_A from the motor model, plus P) whose voltages drive the
motors, and the motors' torques drive the rigid body (:mod:`omnikin.motors.dynamics`).

Per wheel i and control step, with the command u*_i held over the step and u_i the wheel's
present speed:

    V_i = k_S·sgn(u*_i) + k_V·u*_i + k_A·(u*_i − u*_i,prev)/dt + k_P·(u*_i − u_i),

clipped to the bus voltage.  From the motor model at the wheel (k motors, reduction G,
efficiency η): k_S = R·I_free, k_V = G/k_v, k_A = R·J_i/(η·G·k·k_t) with J_i the inertia wheel i
sees, the i-th diagonal entry of (G_b†)ᵀ·M·G_b† (M the drivetrain's mass matrix).  The motors
then give τ_i = η·G·k·k_t·(I_i − I_free·sgn u_i), I_i = (V_i − G·u_i/k_v)/R within the current
limit, the bus voltage sags with the battery current of the previous substep, and the body
twist follows (M_b + G_bᵀJG_b)·ξ̇ + c(ξ) = G_bᵀ(τ − τ_rr), integrated with RK4 over
``substeps`` substeps, the pose with the SE(2) exponential of each substep's mean twist.

The wheels roll without slipping (u = G_b·ξ); contact forces above μ·N are not limited but
counted in :attr:`DrivetrainPlant.traction_exceeded` (steps where some wheel would slip).
"""

from __future__ import annotations

import numpy as np

from .._checks import number
from ..errors import SimulationError
from .plant import step_pose

__all__ = ["DrivetrainPlant", "feedforward_gains"]


def feedforward_gains(dt) -> tuple[float, float, np.ndarray]:
    """(k_S [V], k_V [V per rad/s], k_A [V per rad/s², one per wheel]) of the drivetrain ``dt``'s
    motor model at the wheel (module docstring)."""
    from ..motors.dynamics import mass_matrix

    m = dt.motor
    gain = dt.efficiency * dt.gearing * dt.motors_per_wheel * m.k_t
    pinv = dt.robot.body_pseudo_inverse
    j = np.diag(pinv.T @ mass_matrix(dt) @ pinv)
    return m.R * m.free_current, dt.gearing / m.k_v, m.R * j / gain


class DrivetrainPlant:
    """The robot with its motors, battery and mass (see the module docstring); drive it with
    :func:`omnikin.simulation.loop.run_closed_loop` or ``simulate(..., drivetrain=...)``.

    Parameters
    ----------
    drivetrain : omnikin.motors.Drivetrain
    pose : (x, y, θ)
        Initial pose [m, m, rad]; the robot starts at rest.
    dt : float
        Control period [s].
    kp : float or None
        P gain of each wheel's velocity loop [V per rad/s]; None: 2·k_V.
    substeps : int
        RK4 substeps per control period (default 20).

    Examples
    --------
    >>> from omnikin import presets
    >>> from omnikin.motors import DCMotor, Drivetrain
    >>> dt = Drivetrain(presets.four_mecanum(), DCMotor.from_name("gobilda-5203-312"), mass=8.0)
    >>> plant = DrivetrainPlant(dt, (0.0, 0.0, 0.0), dt=0.01)
    >>> for _ in range(100):
    ...     plant.apply(dt.robot.body_wheel_speeds([0.5, 0.0, 0.0]))
    >>> plant.twist().round(3).tolist()       # one second later: at the commanded 0.5 m/s
    [0.5, 0.0, 0.0]
    """

    __slots__ = (
        "_current",
        "_dt",
        "_ff",
        "_gb",
        "_kp",
        "_minv",
        "_n",
        "_phi",
        "_prev",
        "_vbus",
        "_x",
        "_xi",
        "drivetrain",
        "dt",
        "torques",
        "traction_exceeded",
        "voltages",
    )

    def __init__(
        self, drivetrain, pose, *, dt: float, kp: float | None = None, substeps: int = 20
    ) -> None:
        from ..motors.drivetrain import Drivetrain
        from ..motors.dynamics import mass_matrix

        if not isinstance(drivetrain, Drivetrain):
            raise SimulationError(
                f"drivetrain = {type(drivetrain).__name__}: must be an omnikin.motors.Drivetrain"
            )
        self.drivetrain = drivetrain
        self._dt = number("dt", dt, low=0.0)
        if isinstance(substeps, bool) or not isinstance(substeps, int) or not 1 <= substeps <= 1000:
            raise SimulationError(f"substeps = {substeps!r}: must be a whole number from 1 to 1000")
        self._n = substeps
        self._ff = feedforward_gains(drivetrain)
        self._kp = 2.0 * self._ff[1] if kp is None else number("kp", kp, low=0.0, low_open=False)
        self._x = np.array(pose, dtype=float)
        self._xi = np.zeros(3)
        nw = drivetrain.robot.n_wheels
        self._phi = np.zeros(nw)
        self._prev = np.zeros(nw)
        self._gb = drivetrain.robot.body_jacobian
        self._minv = np.linalg.inv(mass_matrix(drivetrain))
        self._vbus = drivetrain.battery.voltage
        self._current = 0.0
        self.traction_exceeded = 0
        self.voltages = np.zeros(nw)
        self.torques = np.zeros(nw)

    # --------------------------------------------------------------------- the Plant protocol
    def pose(self) -> np.ndarray:
        """The pose (x, y, θ) [m, m, rad], θ continuous."""
        return self._x

    def wheel_angles(self) -> np.ndarray:
        """Hub angles φ_i [rad] turned since the start (what an encoder counts)."""
        return self._phi.copy()

    def twist(self) -> np.ndarray:
        """The body twist (v_x, v_y, ω) now."""
        return self._xi.copy()

    def wheel_speeds(self) -> np.ndarray:
        """The wheels' spin u = G_b·ξ [rad/s] now."""
        return self._gb @ self._xi

    def apply(self, wheel_speeds) -> None:
        """Hold the wheel-speed command u* [rad/s] over one control period."""
        from ..motors.dynamics import coriolis

        dt_ = self.drivetrain
        cmd = np.asarray(wheel_speeds, dtype=float)
        ks, kv, ka = self._ff
        ff = ks * np.sign(cmd) + kv * cmd + ka * (cmd - self._prev) / self._dt
        self._prev = cmd
        h = self._dt / self._n
        gb, minv = self._gb, self._minv
        rr = dt_.rolling_torque

        def torques(xi, vbus):
            u = gb @ xi
            volts = np.clip(ff + self._kp * (cmd - u), -vbus, vbus)
            lo, hi = dt_.current_range(u, vbus)  # the current limit bounds |I|
            m = dt_.motor
            i = np.clip((volts - dt_.gearing * u / m.k_v) / m.R, lo, hi)
            sgn = np.where(u != 0.0, np.sign(u), np.sign(i))
            fr = np.where((u == 0.0) & (np.abs(i) <= m.free_current), i, m.free_current * sgn)
            gain = dt_.efficiency * dt_.gearing * dt_.motors_per_wheel * m.k_t
            return gain * (i - fr), volts, i, u

        def rhs(xi, vbus):
            tau, *_ = torques(xi, vbus)
            u = gb @ xi
            return minv @ ((tau - rr * np.sign(u)) @ gb - coriolis(dt_, xi)), tau

        exceeded = False
        for _ in range(self._n):
            vbus = self._vbus
            xi0 = self._xi
            k1, tau = rhs(xi0, vbus)
            k2, _ = rhs(xi0 + 0.5 * h * k1, vbus)
            k3, _ = rhs(xi0 + 0.5 * h * k2, vbus)
            k4, _ = rhs(xi0 + h * k3, vbus)
            acc = (k1 + 2 * k2 + 2 * k3 + k4) / 6.0
            xi1 = xi0 + h * acc
            # traction: would any wheel need more than μN at this acceleration?
            w = tau - rr * np.sign(gb @ xi0) - dt_.wheel_inertia * (gb @ acc)
            exceeded |= bool(np.any(np.abs(w) > dt_.traction_torque * (1 + 1e-9)))
            mean = 0.5 * (xi0 + xi1)
            self._x = step_pose(self._x, mean, h, "exact")
            self._phi = self._phi + h * (gb @ mean)
            self._xi = xi1
            # the bus voltage for the next substep, from this one's battery current
            t_now, volts, i, _ = torques(xi1, vbus)
            supply = dt_.motors_per_wheel * float(np.sum(volts / vbus * i))
            self._current = supply
            self._vbus = max(float(dt_.battery.bus_voltage(supply)), 0.05 * dt_.battery.voltage)
            self.voltages, self.torques = volts, t_now
        self.traction_exceeded += int(exceeded)

    @property
    def bus_voltage(self) -> float:
        """The bus voltage [V] now."""
        return self._vbus

    @property
    def battery_current(self) -> float:
        """The battery current [A] now."""
        return self._current
