"""The paper's two control laws (Sec IV), as frozen value types.

Both implement the :class:`~omnikin.control.controller.Controller` interface (``start`` and
``step``, which every plant's closed loop calls) and declare a
:class:`~omnikin.control.controller.KernelLaw`, so that the batch engine runs them on its
compiled kernels.  Underneath, both compute a world-frame velocity command v = (ẋ, ẏ, θ̇); the
wheel command is u = G(θ)·v (Eq.27), see :meth:`command`.  Errors follow Eq.31, e = x − x*, with the heading
component wrapped to (−π, π] unless ``wrap_heading=False`` (the paper's literal behaviour: θ* is
atan2's principal value (Eq.48) and e_θ is not wrapped, which makes the 2π "spikes" of Sec V.B).

All methods are vectorised over leading axes, so the batch engine and the reference simulator use
the same arithmetic.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from .._checks import flag, number
from ..errors import OmnikinWarning, SimulationError
from ..geometry import wrap_angle
from .controller import ControlOutput, ControlStep, KernelLaw

__all__ = ["tracking_error", "ExponentialController", "PIController"]


def tracking_error(pose, reference, wrap_heading: bool = True) -> np.ndarray:
    """e = x − x* (Eq.31), shape (..., 3); e_θ wrapped to (−π, π] when ``wrap_heading``."""
    e = np.asarray(pose, dtype=float) - np.asarray(reference, dtype=float)
    if wrap_heading:
        e[..., 2] = wrap_angle(e[..., 2])
    return e


def _gain(name: str, value, allow_zero: bool = False) -> float:
    return number(name, value, low=0.0, low_open=not allow_zero)


class _Law:
    """Shared behaviour of the two laws."""

    wrap_heading: bool

    if TYPE_CHECKING:  # what each law defines (declared here for the shared methods)

        def velocity(self, error, reference_velocity, state) -> np.ndarray: ...
        def update_state(self, state, error, dt: float, saturated=False) -> np.ndarray: ...
        def discrete_loop(self, dt: float) -> np.ndarray: ...

    # ------------------------------------------------------------ the Controller interface
    def start(self, robot, dt: float) -> np.ndarray:
        """Memory at t = 0 (the error integral, zeros); refuses a ``dt`` for which the sampled
        loop of the ideal plant does not contract (:meth:`check_sample_time`)."""
        self.check_sample_time(dt)
        return self.initial_state()

    def step(self, s: ControlStep, state) -> ControlOutput:
        """u_k = G(θ_k)·v_k (Eq.27 with Eq.35 / Eq.37); the memory is updated with the error,
        held while the wheel-speed limit scales the command down (anti-windup)."""
        v = self.velocity(s.error, s.reference_velocity, state)
        th = float(s.pose[2])
        c, sn = math.cos(th), math.sin(th)
        u = s.robot.body_jacobian @ np.array([c * v[0] + sn * v[1], -sn * v[0] + c * v[1], v[2]])
        limit = s.wheel_speed_limit
        peak = getattr(s.robot, "command_peak", None)  # a swerve command: per module |u_i|
        saturated = (
            limit is not None and (float(np.max(np.abs(u))) if peak is None else peak(u)) > limit
        )
        return ControlOutput(u, self.update_state(state, s.error, s.dt, saturated))

    def check_sample_time(self, dt: float) -> None:
        """Raise :class:`~omnikin.errors.SimulationError` unless the discrete closed loop with
        step ``dt`` contracts (:meth:`spectral_radius` < 1)."""
        rho = self.spectral_radius(dt)
        if rho < 1.0:
            self._warn_alternating(dt)
            return
        m = self.discrete_loop(dt)
        rule = (
            "lambda*dt must be < 2"
            if m.shape == (1, 1)
            else "the eigenvalues of [[1 - kp*dt, -ki*dt], [dt, 1]] must lie inside the unit circle"
        )
        if np.all(np.abs(np.linalg.eigvals(m) - 1.0) < 1e-9):
            raise SimulationError(
                f"the discrete closed loop of {type(self).__name__} with dt = {dt:g} s does "
                f"not contract (spectral radius {rho:.4g}): the gains are negligible for this dt"
            )
        raise SimulationError(
            f"the discrete closed loop of {type(self).__name__} with dt = {dt:g} s diverges "
            f"(spectral radius {rho:.4g} >= 1; {rule}): reduce the gains or dt"
        )

    def _warn_alternating(self, dt: float) -> None:
        """Warn when the sampled loop converges but flips the error's sign every step (an
        eigenvalue of the per-axis loop below 0: λ·dt > 1, or k_p·dt > 1 for P-I)."""
        m = self.discrete_loop(dt)
        if not np.any(np.real(np.linalg.eigvals(m)) < 0.0):
            return
        name = "lambda" if isinstance(self, ExponentialController) else "kp"
        gain = (1.0 - float(m[0, 0])) / dt
        if m.shape == (1, 1):
            what = (
                f"{name}*dt = {gain * dt:.4g} > 1: the sampled error changes sign every step "
                f"(e[k+1] = (1 - {name}*dt)*e[k] = {1 - gain * dt:.4g}*e[k]) instead of "
                f"decaying like exp(-{name}*t); {name} [1/s] is the rate at which the error "
                f"decays, so with dt = {dt:g} s choose {name} <= 1/dt = {1 / dt:.4g} 1/s"
            )
        else:
            what = (
                f"with dt = {dt:g} s the sampled error changes sign every step (the loop "
                f"[[1 - kp*dt, -ki*dt], [dt, 1]] has a negative eigenvalue; kp*dt = "
                f"{gain * dt:.4g}); kp [1/s] is the error's decay rate: keep kp*dt <= 1"
            )
        warnings.warn(f"{type(self).__name__}: {what}", OmnikinWarning, stacklevel=4)

    # ------------------------------------------------------------------ the array layer

    def initial_state(self, shape=()) -> np.ndarray:
        """Controller memory at t = 0: the error integral (zeros, shape (*shape, 3))."""
        return np.zeros(tuple(shape) + (3,))

    def reset(self, state: np.ndarray) -> np.ndarray:
        """A cleared controller memory of the same shape (the integral set to zero)."""
        return np.zeros_like(state)

    def command(self, robot, pose, reference, reference_velocity, state=None) -> np.ndarray:
        """Wheel command u = G(θ)·v [rad/s] (Eq.36 / Eq.38) for the pose's heading θ."""
        p = np.asarray(pose, dtype=float)
        e = tracking_error(p, reference, self.wrap_heading)
        st = self.initial_state(p.shape[:-1]) if state is None else state
        return robot.wheel_speeds(self.velocity(e, reference_velocity, st), p[..., 2])

    def spectral_radius(self, dt: float) -> float:
        """Largest |eigenvalue| of the discrete closed loop per axis with step ``dt`` (ideal plant,
        no saturation).  The loop converges only if it is < 1."""
        m = self.discrete_loop(dt)
        if m.shape == (1, 1):
            return float(abs(m[0, 0]))
        # 2×2: roots of z² − tr·z + det, in closed form — exact at a double root, where a
        # numerical eigensolver is off by ~√eps (the Jordan block of critical damping)
        tr, det = float(m[0, 0] + m[1, 1]), float(m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0])
        disc = tr * tr - 4.0 * det
        if disc < 0.0:
            return math.sqrt(det)
        root = math.sqrt(disc)
        return max(abs(tr + root), abs(tr - root)) / 2.0


@dataclass(frozen=True)
class ExponentialController(_Law):
    """Model-based law of Eq.35–36: v = ẋ* + λ(x* − x), so that ė = −λe (Eq.32).

    Parameters
    ----------
    gain : float
        λ > 0 [1/s], the rate of the exponential decrease of the error (the paper's Sec V.A
        calls it "α = 0.8"; erratum 5).
    wrap_heading : bool
        Wrap the heading error to (−π, π] (default).  ``False`` reproduces the paper literally.

    Examples
    --------
    >>> import numpy as np
    >>> c = ExponentialController(gain=0.8)
    >>> c.velocity(np.array([1.0, -2.0, 0.5]), np.zeros(3), c.initial_state())
    array([-0.8,  1.6, -0.4])
    """

    gain: float
    wrap_heading: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "gain", _gain("gain", self.gain))
        object.__setattr__(self, "wrap_heading", flag("wrap_heading", self.wrap_heading))

    @property
    def name(self) -> str:
        return "model-based"

    @property
    def kernel_law(self) -> KernelLaw:
        """The batch engine's compiled kernels implement this law (g₁ = λ)."""
        return KernelLaw("exponential", ("gain",), (self.gain, 0.0), False, self.wrap_heading)

    def velocity(self, error, reference_velocity, state) -> np.ndarray:
        """v = ẋ* − λ·e (Eq.35 with e = x − x*)."""
        return np.asarray(reference_velocity, dtype=float) - self.gain * np.asarray(error)

    def update_state(self, state, error, dt: float, saturated=False) -> np.ndarray:
        """The law has no memory: returns ``state`` unchanged."""
        return state

    def discrete_loop(self, dt: float) -> np.ndarray:
        """e_{k+1} = (1 − λ·dt)·e_k per axis (Euler step of the ideal plant)."""
        return np.array([[1.0 - self.gain * dt]])


@dataclass(frozen=True)
class PIController(_Law):
    """P-I law of Eq.37–38: v = ẋ* + k_p(x* − x) + k_i∫₀ᵗ(x* − x)dτ.

    The integral is the controller's state, discretised as a forward rectangle: I₀ = 0 and
    I_{k+1} = I_k + dt·(x*_k − x_k), so the command at t_k uses the integral over [0, t_k)
    (the integral runs over [0, t], erratum 5).  Anti-windup by conditional integration: while
    the wheel-speed limit scales the command down (``saturated``), the integral is held.  Per
    axis the closed loop is e″ + k_p e′ + k_i e = 0.

    Parameters
    ----------
    kp : float
        Proportional gain k_p > 0 [1/s].
    ki : float
        Integral gain k_i ≥ 0 [1/s²] (the paper's text calls it "derivative"; erratum 5).
    wrap_heading : bool
        As for :class:`ExponentialController`.
    anti_windup : bool
        Hold the integral while saturated (default ``True``).

    Examples
    --------
    >>> import numpy as np
    >>> c = PIController(kp=0.8, ki=0.4)
    >>> c.velocity(np.array([1.0, 0.0, 0.0]), np.zeros(3), np.array([0.5, 0.0, 0.0]))
    array([-0.6,  0. ,  0. ])
    """

    kp: float
    ki: float
    wrap_heading: bool = True
    anti_windup: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "kp", _gain("kp", self.kp))
        object.__setattr__(self, "ki", _gain("ki", self.ki, allow_zero=True))
        object.__setattr__(self, "wrap_heading", flag("wrap_heading", self.wrap_heading))
        object.__setattr__(self, "anti_windup", flag("anti_windup", self.anti_windup))

    @property
    def name(self) -> str:
        return "P-I"

    @property
    def kernel_law(self) -> KernelLaw:
        """The batch engine's compiled kernels implement this law (g₁ = k_p, g₂ = k_i)."""
        return KernelLaw(
            "pi", ("kp", "ki"), (self.kp, self.ki), self.anti_windup, self.wrap_heading
        )

    def velocity(self, error, reference_velocity, state) -> np.ndarray:
        """v = ẋ* − k_p·e + k_i·I with I = ∫(x* − x)dt the state (Eq.37)."""
        return (
            np.asarray(reference_velocity, dtype=float)
            - self.kp * np.asarray(error)
            + self.ki * np.asarray(state)
        )

    def update_state(self, state, error, dt: float, saturated=False) -> np.ndarray:
        """I_{k+1} = I_k − dt·e_k, held where ``saturated`` and anti-windup is on."""
        new = np.asarray(state) - dt * np.asarray(error)
        if self.anti_windup:
            hold = np.asarray(saturated, dtype=bool)
            if hold.any():
                new = np.where(hold[..., None], state, new)
        return new

    def discrete_loop(self, dt: float) -> np.ndarray:
        """(e, J)_{k+1} = [[1 − k_p·dt, −k_i·dt], [dt, 1]]·(e, J)_k with J = Σ e·dt.

        With k_i = 0 the integral does not feed back (its mode at z = 1 never reaches e), so the
        loop is the proportional one, [[1 − k_p·dt]].
        """
        if self.ki == 0.0:
            return np.array([[1.0 - self.kp * dt]])
        return np.array([[1.0 - self.kp * dt, -self.ki * dt], [dt, 1.0]])
