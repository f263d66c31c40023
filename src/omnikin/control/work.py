"""What one closed-loop step of a controller costs, estimated from its settings alone.

A run's work is bounded before it starts (docs/hardening.md, "Budgets"); steps × wheels is the
cost of the paper's laws, but not of a law that solves a problem at every step: an MPC step is
OSQP's iterations over a QP of ``horizon × (wheels + 3)`` variables, a decoupled step averages
the target's heading over a window of ``heading_window / dt`` samples.  :func:`step_work`
counts one step in **work units** — about the cost of one OSQP iteration over one variable,
50–100 ns of one core on the machine the numbers below were measured on (``docs/web.md``) — as
an upper bound: an MPC step is counted at ``max_iter`` iterations, whatever its tolerance.

========================  ===================================================================
law                        units per step (n wheels)
========================  ===================================================================
exponential, P-I           ``STEP_OVERHEAD + 10·(n + 3)`` (the loop's own per-step cost)
decoupled                  the above + ``2·round(W / (2·dt)) + 1`` window samples + ``n²``
MPC                        the above + ``max_iter · (horizon·(n + 3) + ITERATION_OVERHEAD)``
limited (twist limiter)    its inner law's + ``10·(n + 3)`` (twist in, limit, wheels out)
a law of your own          its ``work_per_step(n_wheels, dt)`` method, if it has one; else
                           None (unknown: a caller that must bound the run refuses it)
========================  ===================================================================

>>> from omnikin.control.mpc import MPCController
>>> step_work(MPCController(horizon=500, max_iter=1_000_000), 4, 0.01)
4000000370
>>> from omnikin.control import ExponentialController
>>> step_work(ExponentialController(0.8), 4, 0.01)
370
"""

from __future__ import annotations

__all__ = ["step_work", "STEP_OVERHEAD", "ITERATION_OVERHEAD"]

#: The closed loop's own cost of one step (Python-level bookkeeping: ~20 µs measured, in units).
STEP_OVERHEAD = 300
#: OSQP's per-iteration cost beyond its variables (residuals, ρ updates), in units.
ITERATION_OVERHEAD = 500


def step_work(controller, n_wheels: int, dt: float) -> int | None:
    """Work units of one closed-loop step of ``controller`` on ``n_wheels`` wheels at sample
    time ``dt`` [s] (module table), or None for a law that does not say.

    Parameters
    ----------
    controller : Controller
    n_wheels : int
    dt : float
        Sample time [s], > 0.

    Returns
    -------
    int or None
    """
    from .decoupled import DecoupledController
    from .laws import ExponentialController, PIController
    from .mpc import MPCController
    from .twist_limiter import LimitedController

    n = int(n_wheels)
    base = STEP_OVERHEAD + 10 * (n + 3)
    if isinstance(controller, (ExponentialController, PIController)):
        return base
    if isinstance(controller, DecoupledController):
        window = 2 * round(0.5 * controller.heading_window / dt) + 1
        return base + window + n * n
    if isinstance(controller, LimitedController):
        inner = step_work(controller.inner, n, dt)
        return None if inner is None else inner + 10 * (n + 3)
    if isinstance(controller, MPCController):
        return base + controller.max_iter * (controller.horizon * (n + 3) + ITERATION_OVERHEAD)
    own = getattr(controller, "work_per_step", None)
    if callable(own):
        value = own(n, dt)
        if isinstance(value, (int, float)) and not isinstance(value, bool) and value >= 0:
            return int(value)
    return None
