"""Gain design for the paper's two laws — the paper chose λ, k_p, k_i "by trial and error"
(Sec V.A) and names LQR as future work (Sec VI).

With the ideal plant each axis of the error obeys a scalar linear system, the same for every robot
(the wheels cancel: u = G(θ)v and ẋ = G†u = v):

* model-based law (Eq.36): ė = −λe, discretised (the simulator's ``integrator="euler"`` loop;
  the exact integrator matches it while the heading does not turn) e_{k+1} = (1 − λ·dt)e_k;
* P-I law (Eq.38): with J = ∫e dt, ë + k_p ė + k_i e = 0, discretised with the controller's forward
  rectangle (e, J)_{k+1} = [[1 − k_p·dt, −k_i·dt], [dt, 1]](e, J)_k.

The functions below pick gains from specifications (settling time, damping) or from a quadratic
cost with python-control's ``lqr`` / ``dlqr`` on exactly these models, and return controllers.
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import number, show
from ..errors import SimulationError
from .laws import ExponentialController, PIController

__all__ = [
    "exponential_for_settling_time",
    "pi_for_damping",
    "lqr_exponential",
    "lqr_pi",
    "error_model",
]


def exponential_for_settling_time(
    settling_time: float, tolerance: float = 0.02, dt: float | None = None, **kwargs
) -> ExponentialController:
    """λ such that every error component falls to ``tolerance``·|e(0)| at ``settling_time``.

    Continuous time (Eq.32): λ = ln(1/tol)/t_s.  With ``dt`` the sampled Euler loop
    (1 − λ·dt)^k is matched exactly: λ = (1 − tol^(dt/t_s))/dt.  Extra keyword arguments go to
    the controller.
    """
    ts = number("settling_time", settling_time, low=0.0)
    tol = number("tolerance", tolerance, low=0.0)
    if tol >= 1:
        raise SimulationError(f"tolerance = {show(tolerance)}: must be < 1 (a fraction of e(0))")
    if dt is None:
        return ExponentialController(math.log(1.0 / tol) / ts, **kwargs)
    h = number("dt", dt, low=0.0)
    if h >= ts:
        raise SimulationError(f"dt = {show(dt)}: must be shorter than settling_time = {ts!r}")
    return ExponentialController(-math.expm1(math.log(tol) * h / ts) / h, **kwargs)


def pi_for_damping(damping: float, natural_frequency: float, **kwargs) -> PIController:
    """k_p = 2ζω_n, k_i = ω_n²: the per-axis loop ë + k_p ė + k_i e = 0 with damping ratio ζ and
    natural frequency ω_n [rad/s].  (The paper's k_p = 0.8, k_i = 0.4 is ζ ≈ 0.632, ω_n ≈ 0.632.)
    """
    z = number("damping", damping, low=0.0)
    wn = number("natural_frequency", natural_frequency, low=0.0)
    return PIController(2.0 * z * wn, wn * wn, **kwargs)


def error_model(integral: bool, dt: float | None = None):
    """(A, B) of one error axis driven by the feedback part w = v − ẋ* of the command.

    Without integral: state e, ė = w.  With integral: state (e, J = ∫e), ė = w, J̇ = e.  With
    ``dt`` the forward-Euler/forward-rectangle discretisation the simulator uses.
    """
    if not integral:
        a, b = np.zeros((1, 1)), np.ones((1, 1))
    else:
        a, b = np.array([[0.0, 0.0], [1.0, 0.0]]), np.array([[1.0], [0.0]])
    if dt is None:
        return a, b
    h = number("dt", dt, low=0.0)
    return np.eye(a.shape[0]) + h * a, h * b


def _lqr(a, b, q, r, dt):
    import control  # python-control (imports scipy): only when a design is asked for

    # the ignores: a pyright run outside the venv (python-control not found) takes this import
    # for the package omnikin.control, which has no lqr
    if dt is None:
        k, _, _ = control.lqr(a, b, q, r)  # pyright: ignore[reportAttributeAccessIssue]
    else:
        k, _, _ = control.dlqr(a, b, q * dt, r * dt)  # pyright: ignore[reportAttributeAccessIssue]
    return np.asarray(k, dtype=float).ravel()


def lqr_exponential(
    q: float, r: float = 1.0, dt: float | None = None, **kwargs
) -> ExponentialController:
    """λ minimising ∫(q·e² + r·w²)dt per axis (python-control ``lqr``; ``dlqr`` with ``dt`` on
    the sampled loop, cost weights scaled by dt).  Continuous: λ = √(q/r)."""
    a, b = error_model(False, dt)
    k = _lqr(a, b, np.array([[number("q", q, low=0.0)]]), np.array([[number("r", r, low=0.0)]]), dt)
    return ExponentialController(float(k[0]), **kwargs)


def lqr_pi(
    q_error: float, q_integral: float, r: float = 1.0, dt: float | None = None, **kwargs
) -> PIController:
    """(k_p, k_i) minimising ∫(q_e·e² + q_J·J² + r·w²)dt per axis with J = ∫e dt.

    The LQR state feedback w = −K(e, J) is the P-I law with k_p = K₀, k_i = K₁ (Eq.37, since
    ∫(x* − x) = −J).  ``dt`` designs for the sampled loop the simulator runs (``dlqr``).
    """
    a, b = error_model(True, dt)
    q = np.diag([number("q_error", q_error, low=0.0), number("q_integral", q_integral, low=0.0)])
    k = _lqr(a, b, q, np.array([[number("r", r, low=0.0)]]), dt)
    return PIController(float(k[0]), float(k[1]), **kwargs)
