"""A swerve robot's module states, forward kinematics and odometry as C99 (``omnikin export c``
on a swerve robot file; issue 26's "module states, once swerve lands").

:func:`swerve_to_c` writes, for one :class:`~omnikin.kinematics.swerve.SwerveRobot`, a header and
a source in the form of :func:`omnikin.interop.c_export.to_c` (module positions, radii and A†'s
entries as literals; no heap, only ``<math.h>``, no state).  ``T`` is the float type, ``P`` the
prefix, ``N`` = ``P_N_MODULES``:

============================================================================  =====================================
function                                                                      what it computes
============================================================================  =====================================
``void P_module_states(const T twist[3], const T previous[N], T speed[N], T angle[N])``  spin |w_i|/r_i [rad/s] ≥ 0, angle atan2 (body twist)
``void P_module_states_world(const T v[3], T theta, const T previous[N], ...)``  the same for world rates at heading θ
``void P_optimise_module(T speed[N], T angle[N], const T current[N], int cosine)``  WPILib's per-module flip (``optimize``)
``void P_optimise_robot(T speed[N], T angle[N], const T current[N], int cosine)``  omnikin's whole-robot flips (ties within 1e-12 rad; 1e-5 in float)
``T P_desaturate(T speed[N], T limit)``                                       max |speed_i| ≤ limit, one scale for all
``void P_fk_body(const T speed[N], const T angle[N], T twist[3])``             least squares A†·w (2 equations per module)
``void P_fk_world(const T speed[N], const T angle[N], T theta, T v[3])``       the same in world rates
``T P_residual(const T speed[N], const T angle[N])``                          ‖w − A·A†·w‖ [m/s]: the slip signal
``void P_odometry_step(T pose[3], const T dphi[N], const T angle[N])``          exact SE(2) step (wheel angle increments)
``void P_odometry_step_gyro(T pose[3], const T dphi[N], const T angle[N], T heading)``  the heading from a gyro
``void P_exponential(pose, ref, ref_vel, gain, previous, speed, angle)``       the paper's law (Eq.36) as module states
``void P_pi(pose, ref, ref_vel, kp, ki, dt, limit, integral, previous, ...)``  the P-I law (Eq.38), anti-windup on the spins
``void P_module_states_about(twist, centre, previous, speed, angle)``         module states about a centre of rotation
``void P_steer_limit(T angle[N], const T current[N], T dt)``                  each module turned at most its rate·dt
============================================================================  =====================================

Module states follow :meth:`~omnikin.kinematics.swerve.SwerveRobot.module_states`: a module whose
contact moves slower than 1e-6 m/s keeps its ``previous`` angle (``NULL``: 0) with speed 0
(allwpilib #7175).  The flips follow :func:`~omnikin.kinematics.swerve_optimise.optimise_modules`
(``method="module"`` and ``"robot"``), cosine compensation optional.  The tests compile the code
with ``-Wall -Wextra -Werror -pedantic`` and compare every function with the library on 1000
random inputs (1e-12 relative in double).

Examples
--------
>>> from omnikin.kinematics.swerve import SwerveRobot
>>> code = swerve_to_c(SwerveRobot.square(0.3, radius=0.05), prefix="sw")
>>> "#define SW_N_MODULES 4" in code.header, sorted(code.files)
(True, ['main.c', 'sw.c', 'sw.h'])
"""

from __future__ import annotations

import math

import numpy as np

from .._checks import show
from ..errors import ConfigError
from ..formats.escaping import c_comment
from ..kinematics.swerve import REST_SPEED, SwerveRobot
from .c_export import C_TYPES, CCode, c_literal, c_math, check_prefix

__all__ = ["swerve_to_c"]


def swerve_to_c(
    robot: SwerveRobot,
    *,
    c_type: str = "double",
    prefix: str = "omnikin",
    source_name: str | None = None,
) -> CCode:
    """C99 code of a swerve robot's module states, flips, forward kinematics and odometry.

    Parameters
    ----------
    robot : SwerveRobot
    c_type : {"double", "float"}
        The float type ``T`` of every argument and computation.
    prefix : str
        Prefix of every name (a C identifier; :func:`~omnikin.interop.c_export.check_prefix`).
    source_name : str, optional
        The robot file's name, quoted (sanitised) in the header.

    Returns
    -------
    CCode
        ``P.h``, ``P.c`` and a ``main.c`` example.

    Raises
    ------
    ConfigError
        A bad ``prefix`` or ``c_type``, or a robot that is not a swerve robot.

    Examples
    --------
    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> code = swerve_to_c(SwerveRobot.square(0.3, radius=0.05), c_type="float")
    >>> "void omnikin_fk_body(const float speed[OMNIKIN_N_MODULES]," in code.header
    True
    """
    if not isinstance(robot, SwerveRobot):
        raise ConfigError(f"robot of type {type(robot).__name__}: must be a SwerveRobot")
    if c_type not in C_TYPES:
        raise ConfigError(f"c_type = {show(c_type)}: expected one of {', '.join(C_TYPES)}")
    p = check_prefix(prefix)
    return CCode(
        p,
        c_type,
        {
            f"{p}.h": _header(robot, c_type, p, source_name),
            f"{p}.c": _source(robot, c_type, p),
            "main.c": _main(c_type, p),
        },
    )


def _header(robot: SwerveRobot, t: str, p: str, source_name: str | None) -> str:
    N = f"{p.upper()}_N_MODULES"
    modules = "\n".join(
        f" *   M{i + 1}: x = {m.x:.6g} m, y = {m.y:.6g} m, r = {m.radius:.6g} m"
        + (
            ""
            if m.steering_rate_limit is None
            else f", steering rate limit {m.steering_rate_limit:.6g} rad/s"
        )
        for i, m in enumerate(robot.modules)
    )
    src = f" (from {c_comment(source_name)})" if source_name else ""
    return f"""\
/* {p}.h: module states, forward kinematics and odometry of the swerve robot
 * '{c_comment(robot.name)}'{src}, generated by omnikin (https://pypi.org/project/omnikin/).
 * C99, no heap, only <math.h>.
 *
 * Frames (REP-103): x forward, y left, angles counter-clockwise positive.  World pose
 * (x, y, theta) [m, m, rad]; world velocity (xdot, ydot, thetadot) [m/s, m/s, rad/s]; body
 * twist (v_x, v_y, omega) [m/s, m/s, rad/s] in the robot's frame.  A module state is the wheel
 * spin speed [rad/s] (negative after a flip) and the module angle [rad] in (-pi, pi],
 * counter-clockwise from the body x axis.  Surface speed = r * speed [m/s].
 *
 * Module order (M1 first; every array of {N} values is in this order):
{modules}
 */
#ifndef {p.upper()}_H
#define {p.upper()}_H

#ifdef __cplusplus
extern "C" {{
#endif

#define {N} {robot.n_modules}
#define {p.upper()}_N_WHEELS {N}

/* Each module's steering rate limit [rad/s] (-1: none), M1 first. */
extern const {t} {p}_STEERING_RATE[{N}];

/* Module states for a body twist (v_x, v_y, omega): speed = |w_i| / r_i >= 0 [rad/s] and
 * angle = atan2 of the contact velocity w_i = (v_x - omega y_i, v_y + omega x_i) [rad].  A
 * module whose contact moves slower than 1e-6 m/s gets speed 0 and keeps previous[i] [rad]
 * (previous may be NULL: angle 0). */
void {p}_module_states(const {t} twist[3], const {t} previous[{N}], {t} speed[{N}],
                       {t} angle[{N}]);

/* The same for a world velocity (xdot, ydot, thetadot) at heading theta [rad]. */
void {p}_module_states_world(const {t} v[3], {t} theta, const {t} previous[{N}],
                             {t} speed[{N}], {t} angle[{N}]);

/* WPILib's SwerveModuleState.optimize for every module alone, in place: from the angle
 * current[i] [rad] the module turns the short way; when the turn exceeds 90 degrees it points
 * the other way (angle + pi) and spins backwards.  A module at rest (|speed| r < 1e-6 m/s) keeps
 * current[i], speed 0.  cosine != 0: each speed times cos(remaining turn) (cosineScale). */
void {p}_optimise_module({t} speed[{N}], {t} angle[{N}], const {t} current[{N}], int cosine);

/* omnikin's whole-robot choice of flips, in place (no module turns the opposite way from the
 * others when all need about 90 degrees, allwpilib #5313): of the N + 1 assignments "the k
 * modules needing the smallest counter-clockwise turn go counter-clockwise, the others
 * clockwise", the one of least max|turn| + (max turn - min turn) / 2, ties to the smaller total
 * turn, then WPILib's choice.  Rest and cosine as {p}_optimise_module. */
void {p}_optimise_robot({t} speed[{N}], {t} angle[{N}], const {t} current[{N}], int cosine);

/* Scales every speed in place so that max_i |speed_i| <= limit [rad/s] (the twist's direction
 * is kept); returns the scale (1 when within).  A limit that is not > 0 stops every module. */
{t} {p}_desaturate({t} speed[{N}], {t} limit);

/* The least-squares body twist (v_x, v_y, omega) of module states (2 equations per module). */
void {p}_fk_body(const {t} speed[{N}], const {t} angle[{N}], {t} twist[3]);

/* The same as world rates (xdot, ydot, thetadot) at heading theta [rad]. */
void {p}_fk_world(const {t} speed[{N}], const {t} angle[{N}], {t} theta, {t} v[3]);

/* |w - A pinv(A) w| [m/s] over all modules' contact velocities w: what no rigid motion explains
 * (zero for consistent states; a slipping or misaligned module). */
{t} {p}_residual(const {t} speed[{N}], const {t} angle[{N}]);

/* One exact SE(2) odometry step: pose (x, y, theta) advanced by the modules' wheel angle
 * increments dphi [rad] (each rolled r_i dphi_i metres) at the module angles angle [rad] (at the
 * end of the interval, as WPILib's odometry takes them).  theta is not wrapped. */
void {p}_odometry_step({t} pose[3], const {t} dphi[{N}], const {t} angle[{N}]);

/* The same, with the heading measured at the end of the step (a gyro) [rad]. */
void {p}_odometry_step_gyro({t} pose[3], const {t} dphi[{N}], const {t} angle[{N}],
                            {t} heading);

/* Angle wrapped to (-pi, pi] (angles already inside are returned unchanged). */
{t} {p}_wrap({t} angle);

/* The paper's model-based law (Eq.36) as module states: the world velocity
 * ref_vel - gain * (pose - ref) (heading error wrapped), gain lambda [1/s], through
 * {p}_module_states_world (previous as there; flip with {p}_optimise_robot). */
void {p}_exponential(const {t} pose[3], const {t} ref[3], const {t} ref_vel[3], {t} gain,
                     const {t} previous[{N}], {t} speed[{N}], {t} angle[{N}]);

/* The paper's P-I law (Eq.38) as module states: the world velocity
 * ref_vel - kp * e + ki * integral (e = pose - ref, heading error wrapped) through
 * {p}_module_states_world (previous as there); then, unless a module's spin exceeds limit
 * (anti-windup; limit <= 0: no limit), integral -= dt * e.  integral[3] is the law's memory:
 * zero it at the start.  kp [1/s], ki [1/s^2], dt [s]. */
void {p}_pi(const {t} pose[3], const {t} ref[3], const {t} ref_vel[3], {t} kp, {t} ki,
            {t} dt, {t} limit, {t} integral[3], const {t} previous[{N}], {t} speed[{N}],
            {t} angle[{N}]);

/* Module states for a body twist about a centre of rotation centre = (c_x, c_y) [m] in the
 * body frame (WPILib's centerOfRotation): (v_x, v_y) is that point's velocity and omega turns
 * the robot about it, w_i = (v_x - omega (y_i - c_y), v_y + omega (x_i - c_x)).  Rest and
 * previous as {p}_module_states. */
void {p}_module_states_about(const {t} twist[3], const {t} centre[2], const {t} previous[{N}],
                             {t} speed[{N}], {t} angle[{N}]);

/* Each module's steering over one step of dt [s], in place: from current[i] it turns the short
 * way towards angle[i] by at most its steering rate limit * dt ({p}_STEERING_RATE; a module
 * without a limit gets there at once); angle in (-pi, pi]. */
void {p}_steer_limit({t} angle[{N}], const {t} current[{N}], {t} dt);

#ifdef __cplusplus
}}
#endif

#endif /* {p.upper()}_H */
"""


def _source(robot: SwerveRobot, t: str, p: str) -> str:
    m = c_math(t)
    n = robot.n_modules
    N = f"{p.upper()}_N_MODULES"

    def L(x):
        return c_literal(x, t)

    pos, radii = robot.positions, robot.radii
    ap = np.asarray(robot.velocity_pseudo_inverse, dtype=float)  # (3, 2n), the library's A†
    a = np.asarray(robot.velocity_matrix, dtype=float)  # (2n, 3)
    xs = ", ".join(L(v) for v in pos[:, 0])
    ys = ", ".join(L(v) for v in pos[:, 1])
    rs = ", ".join(L(v) for v in radii)
    rates = ", ".join(
        L(-1.0 if m.steering_rate_limit is None else m.steering_rate_limit) for m in robot.modules
    )
    fk = "\n".join(
        f"    twist[{r}] = " + " + ".join(f"{L(ap[r, j])} * w[{j}]" for j in range(2 * n)) + ";"
        for r in range(3)
    )
    res = "\n".join(
        f"    d = w[{j}] - ({L(a[j, 0])} * tw[0] + {L(a[j, 1])} * tw[1] + {L(a[j, 2])} * tw[2]);"
        f"\n    acc += d * d;"
        for j in range(2 * n)
    )
    pi_, two_pi, half_pi = L(math.pi), L(2.0 * math.pi), L(math.pi / 2.0)
    zero, one, half = L(0.0), L(1.0), L(0.5)
    rest = L(REST_SPEED)
    # equal to rounding: the library's 1e-12 rad in double; in float (rounding ~1e-7 rad) 1e-5
    tie = L(1e-12 if t == "double" else 1e-5)
    return f"""\
/* {p}.c: generated by omnikin for the swerve robot '{c_comment(robot.name)}'; see {p}.h. */
#include "{p}.h"
#include <math.h>

static const {t} {p}_X[{N}] = {{{xs}}};
static const {t} {p}_Y[{N}] = {{{ys}}};
static const {t} {p}_R[{N}] = {{{rs}}};
const {t} {p}_STEERING_RATE[{N}] = {{{rates}}};

{t} {p}_wrap({t} angle)
{{
    {t} r, w;
    if (angle > -{pi_} && angle <= {pi_}) return angle;
    r = {m['fmod']}({pi_} - angle, {two_pi});
    if (r < {zero}) r += {two_pi};
    w = {pi_} - r;
    return (w <= -{pi_}) ? {pi_} : w;
}}

void {p}_module_states_about(const {t} twist[3], const {t} centre[2], const {t} previous[{N}],
                             {t} speed[{N}], {t} angle[{N}])
{{
    int i;
    for (i = 0; i < {N}; ++i) {{
        const {t} wx = twist[0] - twist[2] * ({p}_Y[i] - centre[1]);
        const {t} wy = twist[1] + twist[2] * ({p}_X[i] - centre[0]);
        const {t} v = {m['hypot']}(wx, wy);
        if (v > {rest}) {{
            angle[i] = {p}_wrap({m['atan2']}(wy, wx));
        }} else {{
            angle[i] = previous ? {p}_wrap(previous[i]) : {zero};
        }}
        speed[i] = v / {p}_R[i];
    }}
}}

void {p}_module_states(const {t} twist[3], const {t} previous[{N}], {t} speed[{N}],
                       {t} angle[{N}])
{{
    static const {t} origin[2] = {{{zero}, {zero}}};
    {p}_module_states_about(twist, origin, previous, speed, angle);
}}

void {p}_module_states_world(const {t} v[3], {t} theta, const {t} previous[{N}],
                             {t} speed[{N}], {t} angle[{N}])
{{
    const {t} c = {m['cos']}(theta), s = {m['sin']}(theta);
    {t} twist[3];
    twist[0] = c * v[0] + s * v[1];
    twist[1] = -s * v[0] + c * v[1];
    twist[2] = v[2];
    {p}_module_states(twist, previous, speed, angle);
}}

/* speed >= 0 and its angle (a negative speed turned round), whether it moves, and the short
 * turn d from the wrapped current angle cur (0 at rest) */
static int {p}_prepare(int i, {t} *speed, {t} *angle, {t} current, {t} *cur, {t} *d)
{{
    int moving;
    *cur = {p}_wrap(current);
    if (*speed < {zero}) {{
        *speed = -*speed;
        *angle = *angle + {pi_};
    }}
    moving = *speed * {p}_R[i] > {rest};
    *d = moving ? {p}_wrap(*angle - *cur) : {zero};
    return moving;
}}

static void {p}_finish({t} *speed, {t} *angle, {t} cur, {t} d, int moving, int flip,
                       int cosine)
{{
    const {t} turn = flip ? {p}_wrap(d + {pi_}) : d;
    {t} s = flip ? -*speed : *speed;
    if (!moving) s = {zero};
    *angle = {p}_wrap(cur + turn);
    *speed = cosine ? s * {m['cos']}(turn) : s;
}}

void {p}_optimise_module({t} speed[{N}], {t} angle[{N}], const {t} current[{N}], int cosine)
{{
    int i;
    for (i = 0; i < {N}; ++i) {{
        {t} cur, d;
        const int moving = {p}_prepare(i, &speed[i], &angle[i], current[i], &cur, &d);
        {p}_finish(&speed[i], &angle[i], cur, d, moving,
                   moving && {m['fabs']}(d) > {half_pi}, cosine);
    }}
}}

/* max|t| + (max t - min t) / 2 and sum |t| of m turns */
static void {p}_cost(const {t} *turns, int m, {t} *cost, {t} *total)
{{
    {t} hi = turns[0], lo = turns[0], big = {m['fabs']}(turns[0]), sum = big;
    int j;
    for (j = 1; j < m; ++j) {{
        const {t} a = {m['fabs']}(turns[j]);
        if (turns[j] > hi) hi = turns[j];
        if (turns[j] < lo) lo = turns[j];
        if (a > big) big = a;
        sum += a;
    }}
    *cost = big + {half} * (hi - lo);
    *total = sum;
}}

void {p}_optimise_robot({t} speed[{N}], {t} angle[{N}], const {t} current[{N}], int cosine)
{{
    {t} cur[{N}], d[{N}], ccw[{N}], turns[{N}], best[{N}];
    {t} best_cost, best_total, cost, total;
    int moving[{N}], idx[{N}], order[{N}], go[{N}], flip[{N}];
    int i, j, k, m = 0, best_tag = 0;
    for (i = 0; i < {N}; ++i) {{
        moving[i] = {p}_prepare(i, &speed[i], &angle[i], current[i], &cur[i], &d[i]);
        flip[i] = 0;
        if (moving[i]) idx[m++] = i;
    }}
    if (m > 0) {{
        for (j = 0; j < m; ++j) {{
            const {t} dm = d[idx[j]];
            ccw[j] = dm > {zero} ? dm : dm + {pi_};
            best[j] = {m['fabs']}(dm) > {half_pi} ? {p}_wrap(dm + {pi_}) : dm;
            order[j] = j;
        }}
        for (j = 1; j < m; ++j) {{ /* stable insertion sort of order by ccw */
            const int o = order[j];
            int q = j - 1;
            while (q >= 0 && ccw[order[q]] > ccw[o]) {{
                order[q + 1] = order[q];
                --q;
            }}
            order[q + 1] = o;
        }}
        {p}_cost(best, m, &best_cost, &best_total);
        for (k = 0; k <= m; ++k) {{
            for (j = 0; j < m; ++j) go[j] = 0;
            for (j = 0; j < k; ++j) go[order[j]] = 1;
            for (j = 0; j < m; ++j) turns[j] = go[j] ? ccw[j] : ccw[j] - {pi_};
            {p}_cost(turns, m, &cost, &total);
            if ((cost < best_cost
                 || (cost == best_cost && (total < best_total
                                           || (total == best_total && 1 < best_tag))))
                && !({m['fabs']}(cost - best_cost) <= {tie}
                     && {m['fabs']}(total - best_total) <= {tie})) {{
                for (j = 0; j < m; ++j) best[j] = turns[j];
                best_cost = cost;
                best_total = total;
                best_tag = 1;
            }}
        }}
        for (j = 0; j < m; ++j) flip[idx[j]] = !({m['fabs']}(best[j] - d[idx[j]]) <= {tie});
    }}
    for (i = 0; i < {N}; ++i) {{
        {p}_finish(&speed[i], &angle[i], cur[i], d[i], moving[i], flip[i], cosine);
    }}
}}

{t} {p}_desaturate({t} speed[{N}], {t} limit)
{{
    {t} peak = {zero}, s;
    int i;
    if (!(limit > {zero})) {{
        for (i = 0; i < {N}; ++i) speed[i] = {zero};
        return {zero};
    }}
    for (i = 0; i < {N}; ++i) {{
        const {t} a = {m['fabs']}(speed[i]);
        if (a > peak) peak = a;
    }}
    if (!(peak > limit)) return {one};
    s = limit / peak;
    for (i = 0; i < {N}; ++i) speed[i] = speed[i] * s;
    return s;
}}

/* the stacked contact velocities (w_1x, w_1y, ...) = r_i * speed_i * (cos a_i, sin a_i) */
static void {p}_contact(const {t} speed[{N}], const {t} angle[{N}], {t} w[2 * {N}])
{{
    int i;
    for (i = 0; i < {N}; ++i) {{
        const {t} v = speed[i] * {p}_R[i];
        w[2 * i] = v * {m['cos']}(angle[i]);
        w[2 * i + 1] = v * {m['sin']}(angle[i]);
    }}
}}

static void {p}_pinv(const {t} w[2 * {N}], {t} twist[3])
{{
{fk}
}}

void {p}_fk_body(const {t} speed[{N}], const {t} angle[{N}], {t} twist[3])
{{
    {t} w[2 * {N}];
    {p}_contact(speed, angle, w);
    {p}_pinv(w, twist);
}}

void {p}_fk_world(const {t} speed[{N}], const {t} angle[{N}], {t} theta, {t} v[3])
{{
    {t} tw[3];
    const {t} c = {m['cos']}(theta), s = {m['sin']}(theta);
    {p}_fk_body(speed, angle, tw);
    v[0] = c * tw[0] - s * tw[1];
    v[1] = s * tw[0] + c * tw[1];
    v[2] = tw[2];
}}

{t} {p}_residual(const {t} speed[{N}], const {t} angle[{N}])
{{
    {t} w[2 * {N}], tw[3], d, acc = {zero};
    {p}_contact(speed, angle, w);
    {p}_pinv(w, tw);
{res}
    return {m['sqrt']}(acc);
}}

/* pose += R(theta) * exp(twist) as (sin h / h) R(theta + h) (h = omega / 2) */
static void {p}_integrate({t} pose[3], const {t} tw[3])
{{
    const {t} h = {half} * tw[2], h2 = h * h;
    const {t} k = ({m['fabs']}(h) < {L(5e-5)}) ? ({one} - h2 / {L(6.0)} + h2 * h2 / {L(120.0)})
                                             : {m['sin']}(h) / h;
    const {t} c = {m['cos']}(pose[2] + h), s = {m['sin']}(pose[2] + h);
    pose[0] = pose[0] + k * (c * tw[0] - s * tw[1]);
    pose[1] = pose[1] + k * (s * tw[0] + c * tw[1]);
    pose[2] = pose[2] + tw[2];
}}

static void {p}_increment(const {t} dphi[{N}], const {t} angle[{N}], {t} tw[3])
{{
    {t} w[2 * {N}];
    int i;
    for (i = 0; i < {N}; ++i) {{
        const {t} dd = {p}_R[i] * dphi[i];
        w[2 * i] = dd * {m['cos']}(angle[i]);
        w[2 * i + 1] = dd * {m['sin']}(angle[i]);
    }}
    {p}_pinv(w, tw);
}}

void {p}_odometry_step({t} pose[3], const {t} dphi[{N}], const {t} angle[{N}])
{{
    {t} tw[3];
    {p}_increment(dphi, angle, tw);
    {p}_integrate(pose, tw);
}}

void {p}_odometry_step_gyro({t} pose[3], const {t} dphi[{N}], const {t} angle[{N}],
                            {t} heading)
{{
    {t} tw[3];
    {p}_increment(dphi, angle, tw);
    tw[2] = {p}_wrap(heading - pose[2]);
    {p}_integrate(pose, tw);
}}

void {p}_exponential(const {t} pose[3], const {t} ref[3], const {t} ref_vel[3], {t} gain,
                     const {t} previous[{N}], {t} speed[{N}], {t} angle[{N}])
{{
    {t} v[3];
    v[0] = ref_vel[0] - gain * (pose[0] - ref[0]);
    v[1] = ref_vel[1] - gain * (pose[1] - ref[1]);
    v[2] = ref_vel[2] - gain * {p}_wrap(pose[2] - ref[2]);
    {p}_module_states_world(v, pose[2], previous, speed, angle);
}}

void {p}_pi(const {t} pose[3], const {t} ref[3], const {t} ref_vel[3], {t} kp, {t} ki,
            {t} dt, {t} limit, {t} integral[3], const {t} previous[{N}], {t} speed[{N}],
            {t} angle[{N}])
{{
    {t} e[3], v[3], peak = {zero};
    int i;
    e[0] = pose[0] - ref[0];
    e[1] = pose[1] - ref[1];
    e[2] = {p}_wrap(pose[2] - ref[2]);
    for (i = 0; i < 3; ++i) v[i] = ref_vel[i] - kp * e[i] + ki * integral[i];
    {p}_module_states_world(v, pose[2], previous, speed, angle);
    for (i = 0; i < {N}; ++i) {{
        if (speed[i] > peak) peak = speed[i];
    }}
    if (!(limit > {zero} && peak > limit)) {{
        for (i = 0; i < 3; ++i) integral[i] = integral[i] - dt * e[i];
    }}
}}

void {p}_steer_limit({t} angle[{N}], const {t} current[{N}], {t} dt)
{{
    int i;
    for (i = 0; i < {N}; ++i) {{
        const {t} cur = {p}_wrap(current[i]);
        {t} d = {p}_wrap(angle[i] - cur);
        if ({p}_STEERING_RATE[i] >= {zero}) {{
            const {t} most = {p}_STEERING_RATE[i] * dt;
            if (d > most) d = most;
            if (d < -most) d = -most;
        }}
        angle[i] = {p}_wrap(cur + d);
    }}
}}
"""


def _main(t: str, p: str) -> str:
    N = f"{p.upper()}_N_MODULES"
    fmt = "%.6f"
    return f"""\
/* main.c: a plain C example of {p}.h (build: cc -std=c99 -O2 main.c {p}.c -lm). */
#include <stdio.h>
#include "{p}.h"

int main(void)
{{
    const {t} twist[3] = {{0.5, 0.3, 0.8}};   /* body twist: m/s, m/s, rad/s */
    {t} speed[{N}], angle[{N}], now[{N}] = {{0}}, back[3], pose[3] = {{0.0, 0.0, 0.0}}, dphi[{N}];
    int i, k;

    {p}_module_states(twist, now, speed, angle);
    {p}_optimise_robot(speed, angle, now, 0);   /* from modules at angle 0 */
    for (i = 0; i < {N}; ++i) {{
        printf("module %d: %.6f rad/s at %.6f rad\\n", i + 1, (double)speed[i], (double)angle[i]);
    }}
    {p}_fk_body(speed, angle, back);
    printf("back: v_x = {fmt} m/s, v_y = {fmt} m/s, omega = {fmt} rad/s, residual {fmt}\\n",
           (double)back[0], (double)back[1], (double)back[2],
           (double){p}_residual(speed, angle));

    /* dead reckoning: 100 steps of 10 ms with these module states */
    for (k = 0; k < 100; ++k) {{
        for (i = 0; i < {N}; ++i) dphi[i] = speed[i] * ({t})0.01;
        {p}_odometry_step(pose, dphi, angle);
    }}
    printf("after 1 s: x = {fmt} m, y = {fmt} m, theta = {fmt} rad\\n",
           (double)pose[0], (double)pose[1], (double)pose[2]);
    return 0;
}}
"""
