"""An independent straight-line reference: a DC-motor drivetrain driving a mass, in closed form.

The model of the drive calculators (ReCalc's drive calculator, ``tervay/recalc``
``src/web/calculators/drive/math.ts``, whose ``iliteSim`` follows FRC team 1885 ILITE's drivetrain
spreadsheet; the JVN design calculator): n_w driven wheels of radius r, each by k motors through a
reduction G of efficiency η, on a robot of mass m.  A motor at shaft speed ω and voltage V draws
I = (V − ω/k_v)/R, capped by a stator current limit, and gives k_t·(I − I_free).  The thrust is
capped by traction: F_t = μ·m·g for conventional wheels, μ·m·g/√2 for 45° mecanum rollers.

From rest: phase 1 at constant thrust F_c = min(F_t, current-limited thrust) until the
voltage-limited thrust F_v(v) falls to F_c at v₁; then phase 2, m·v̇ = F_v(v), linear in v, an
exponential approach to v_∞ = r·k_v(V − R·I_free)/G with time constant T.  No wheel inertia, no
battery sag, no rolling resistance.  Written from these equations alone: it imports nothing of
omnikin but the motor catalogue's numbers.
"""

from __future__ import annotations

import math

__all__ = ["straight_line"]


def straight_line(
    motor,
    *,
    gearing,
    radius,
    mass,
    mu,
    wheels=4,
    motors_per_wheel=1,
    efficiency=1.0,
    voltage=12.0,
    current_limit=None,
    mecanum=True,
    distance=5.0,
    g=9.80665,
):
    """``{"top_speed", "time_to_distance", "acceleration", "time_constant", "v1"}`` (SI)."""
    r_w, kv, kt, i_f = motor.R, motor.k_v, motor.k_t, motor.free_current
    gain = wheels * motors_per_wheel * efficiency * gearing * kt / radius  # N per A
    v_inf = radius * kv * (voltage - r_w * i_f) / gearing
    slope = gain * gearing / (radius * kv * r_w)  # N per (m/s)
    f_v0 = gain * (voltage / r_w - i_f)  # F_v(0)
    f_t = mu * mass * g / (math.sqrt(2.0) if mecanum else 1.0)
    f_c = f_t if current_limit is None else min(f_t, gain * (current_limit - i_f))
    f_c = min(f_c, f_v0)
    v1 = max((f_v0 - f_c) / slope, 0.0)  # F_v(v1) = F_c
    a1 = f_c / mass
    t1 = v1 / a1
    x1 = v1 * v1 / (2.0 * a1)
    tc = mass / slope

    if distance <= x1:
        t_goal = math.sqrt(2.0 * distance / a1)
    else:

        def x(t):
            s = t - t1
            return x1 + v_inf * s - (v_inf - v1) * tc * (1.0 - math.exp(-s / tc)) - distance

        lo, hi = t1, t1 + distance / v_inf + 50 * tc
        for _ in range(200):  # bisection: x rises monotonically
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if x(mid) < 0 else (lo, mid)
        t_goal = 0.5 * (lo + hi)
    return {
        "top_speed": v_inf,
        "time_to_distance": t_goal,
        "acceleration": a1,
        "time_constant": tc,
        "v1": v1,
    }
