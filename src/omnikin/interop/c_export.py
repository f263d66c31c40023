"""A robot's kinematics, odometry and the paper's two laws as C99 for the robot itself.

:func:`to_c` writes a header and a source for one robot: G_b's and G_b†'s entries as literals,
no heap, no libc beyond ``math.h``, no state beyond ``const`` tables (there are none: every
number is a literal), usable from an Arduino, ESP32, STM32 or RP2040 sketch as from a roboRIO or a
Raspberry Pi.  ``T`` is ``double`` or ``float`` and ``P`` the prefix (default ``omnikin``):

=====================================================  ===============================================
function                                               what it computes
=====================================================  ===============================================
``void P_ik_body(const T twist[3], T u[N])``           u = G_b·(v_x, v_y, ω)   (body twist → rad/s)
``void P_ik_world(const T v[3], T theta, T u[N])``     u = G(θ)·(ẋ, ẏ, θ̇)   (Eq.27)
``void P_fk_body(const T u[N], T twist[3])``           twist = G_b†·u   (least squares, Eq.28)
``void P_fk_world(const T u[N], T theta, T v[3])``     (ẋ, ẏ, θ̇) = R(θ)·G_b†·u
``T P_residual(const T u[N])``                         ‖u − G_b·G_b†·u‖ [rad/s]: the slip signal
``T P_desaturate(T u[N], T limit)``                    scales u so max |u_i| ≤ limit; returns the scale
``void P_odometry_step(T pose[3], const T dphi[N])``   exact SE(2) step from wheel angle increments
``void P_odometry_step_gyro(T pose[3], const T dphi[N], T heading)``  the same, heading from a gyro
``void P_exponential(...)``, ``void P_pi(...)``        the paper's laws (Eq.36, Eq.38)
=====================================================  ===============================================

The arithmetic is the Python library's, term for term (the tests compile it and compare 1000
random inputs per function: 1e-12 relative in double, 1e-5 in float).

Examples
--------
>>> from omnikin import presets
>>> code = to_c(presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05))
>>> "#define OMNIKIN_N_WHEELS 4" in code.header
True
>>> sorted(code.files)
['arduino/omnikin_drive/omnikin.c', 'arduino/omnikin_drive/omnikin.h', 'arduino/omnikin_drive/omnikin_drive.ino', 'main.c', 'omnikin.c', 'omnikin.h']
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ConfigError
from ..formats.escaping import c_comment
from ..kinematics.robot import Robot
from .._checks import show

if TYPE_CHECKING:
    from ..kinematics.swerve import SwerveRobot

__all__ = ["CCode", "to_c", "write_c", "check_prefix", "c_literal", "c_math", "C_TYPES"]

#: The float types the code can be generated for.
C_TYPES = ("double", "float")

_KEYWORDS = frozenset(
    """auto break case char const continue default do double else enum extern
float for goto if inline int long register restrict return short signed sizeof static struct
switch typedef union unsigned void volatile while _Bool _Complex _Imaginary main""".split()
)

_IDENT = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,39}")


@dataclass(frozen=True)
class CCode:
    """The generated files: ``files`` maps a relative path to its text."""

    prefix: str
    c_type: str
    files: dict

    @property
    def header(self) -> str:
        """The header, ``P.h``."""
        return self.files[f"{self.prefix}.h"]

    @property
    def source(self) -> str:
        """The source, ``P.c``."""
        return self.files[f"{self.prefix}.c"]


def check_prefix(prefix) -> str:
    """A prefix that is a C identifier (letters, digits, ``_``; a letter first; at most 40
    characters; not a C keyword).

    Raises
    ------
    ConfigError
        Anything else.

    Examples
    --------
    >>> check_prefix("kiwi")
    'kiwi'
    >>> check_prefix("2fast")
    Traceback (most recent call last):
    ...
    omnikin.errors.ConfigError: --prefix '2fast': must be a C identifier (a letter, then letters, digits or _; at most 40 characters) that is not a C keyword
    """
    if not isinstance(prefix, str) or not _IDENT.fullmatch(prefix) or prefix in _KEYWORDS:
        shown = (
            repr(prefix)
            if isinstance(prefix, str) and len(prefix) <= 60
            else f"of type {type(prefix).__name__}"
        )
        raise ConfigError(
            f"--prefix {shown}: must be a C identifier (a letter, then letters, "
            f"digits or _; at most 40 characters) that is not a C keyword"
        )
    return prefix


def c_literal(x: float, c_type: str) -> str:
    """``x`` as a C literal of ``c_type`` that reads back exactly (``repr``; ``f`` for float;
    negative numbers in parentheses).

    Parameters
    ----------
    x : float
        A finite number.
    c_type : {"double", "float"}

    Returns
    -------
    str

    Raises
    ------
    ConfigError
        A number that is not finite.

    Examples
    --------
    >>> c_literal(-0.25, "float"), c_literal(2, "double")
    ('(-0.25f)', '2.0')
    """
    v = float(x)
    if not math.isfinite(v):
        raise ConfigError(f"a matrix entry is {v!r}: cannot be written as C")
    if v == 0.0:
        v = 0.0  # no "-0.0" literals
    text = repr(v)
    if "e" not in text and "." not in text:
        text += ".0"
    if c_type == "float":
        text += "f"
    return f"({text})" if v < 0 else text


def to_c(
    robot: Robot | SwerveRobot,
    *,
    c_type: str = "double",
    prefix: str = "omnikin",
    source_name: str | None = None,
) -> CCode:
    """C99 code of ``robot``'s kinematics, odometry and laws.

    Parameters
    ----------
    robot : Robot or SwerveRobot
        Any omnikin robot (full rank: every robot omnikin builds is); a swerve robot gets its
        module states, forward kinematics and odometry (:mod:`omnikin.interop.swerve_c_export`).
    c_type : {"double", "float"}
        The float type ``T`` of every argument and computation.
    prefix : str
        Prefix of every name (a C identifier; :func:`check_prefix`).
    source_name : str, optional
        The robot file's name, quoted (sanitised) in the header.

    Returns
    -------
    CCode
        The header, source, a ``main.c`` example and an Arduino sketch.

    Raises
    ------
    ConfigError
        A bad ``prefix`` or ``c_type``.

    Examples
    --------
    >>> from omnikin import presets
    >>> code = to_c(presets.three_omni(), c_type="float", prefix="kiwi")
    >>> "void kiwi_ik_body(const float twist[3], float u[KIWI_N_WHEELS]);" in code.header
    True
    """
    from ..kinematics.swerve import SwerveRobot

    if isinstance(robot, SwerveRobot):  # module states, FK, odometry: interop/swerve_c_export.py
        from .swerve_c_export import swerve_to_c

        return swerve_to_c(robot, c_type=c_type, prefix=prefix, source_name=source_name)
    if not isinstance(robot, Robot):
        raise ConfigError(f"robot of type {type(robot).__name__}: must be an omnikin.Robot")
    if c_type not in C_TYPES:
        raise ConfigError(f"c_type = {show(c_type)}: expected one of {', '.join(C_TYPES)}")
    p = check_prefix(prefix)
    files = {
        f"{p}.h": _header(robot, c_type, p, source_name),
        f"{p}.c": _source(robot, c_type, p),
        "main.c": _main(robot, c_type, p),
    }
    sketch = f"arduino/{p}_drive"
    files[f"{sketch}/{p}_drive.ino"] = _sketch(robot, c_type, p)
    files[f"{sketch}/{p}.h"] = files[f"{p}.h"]
    files[f"{sketch}/{p}.c"] = files[f"{p}.c"]
    return CCode(p, c_type, files)


def write_c(code: CCode, out_dir) -> list[Path]:
    """Write ``code`` into ``out_dir``, which must not exist or be empty.

    Every file is written into a fresh folder beside ``out_dir`` first, which is then renamed
    into place: a failure leaves nothing behind.

    Raises
    ------
    ConfigError
        ``out_dir`` exists and holds files, or is not a folder.
    """
    import os
    import shutil
    import tempfile

    out = Path(out_dir)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ConfigError(
            f"--out {out}: exists and is not an empty folder (the C files are "
            f"written into a new or empty folder only)"
        )
    parent = out.absolute().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
    try:
        for rel, text in code.files.items():
            path = tmp / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="ascii")
        if out.exists():
            out.rmdir()  # empty (checked above)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [out / rel for rel in code.files]


_lit = c_literal


# ------------------------------------------------------------------------------ the code


def c_math(c_type: str) -> dict:
    """The ``<math.h>`` names for ``c_type``: ``{"cos": "cosf", ...}`` for float.

    Parameters
    ----------
    c_type : {"double", "float"}

    Returns
    -------
    dict

    Examples
    --------
    >>> c_math("float")["sqrt"]
    'sqrtf'
    """
    f = "f" if c_type == "float" else ""
    return {
        "cos": f"cos{f}",
        "sin": f"sin{f}",
        "sqrt": f"sqrt{f}",
        "fabs": f"fabs{f}",
        "fmod": f"fmod{f}",
        "atan2": f"atan2{f}",
        "hypot": f"hypot{f}",
    }


_math = c_math


def _header(robot: Robot, t: str, p: str, source_name: str | None) -> str:
    n = robot.n_wheels
    N = f"{p.upper()}_N_WHEELS"
    guard = f"{p.upper()}_H"
    wheels = "\n".join(
        f" *   W{i + 1}: x = {w.x:.6g} m, y = {w.y:.6g} m, alpha = {w.alpha_deg:.6g} deg, "
        f"beta = {w.beta_deg:.6g} deg, r = {w.radius:.6g} m ({w.kind})"
        for i, w in enumerate(robot.wheels)
    )
    src = f" (from {c_comment(source_name)})" if source_name else ""
    return f"""\
/* {p}.h: kinematics, odometry and control laws of the robot '{c_comment(robot.name)}'{src},
 * generated by omnikin (https://pypi.org/project/omnikin/).  C99, no heap, only <math.h>.
 *
 * Frames (REP-103): x forward, y left, angles counter-clockwise positive.  World pose
 * (x, y, theta) [m, m, rad]; world velocity (xdot, ydot, thetadot) [m/s, m/s, rad/s]; body
 * twist (v_x, v_y, omega) [m/s, m/s, rad/s] in the robot's frame.  Wheel speeds u are wheel
 * spin [rad/s], positive when it drives the wheel centre along +alpha_i.  Wheel angles [rad].
 *
 * Wheel order (W1 first; every array of {N} values is in this order):
{wheels}
 */
#ifndef {guard}
#define {guard}

#ifdef __cplusplus
extern "C" {{
#endif

#define {N} {n}

/* u = G_b * twist: wheel speeds [rad/s] for a body twist (v_x, v_y, omega). */
void {p}_ik_body(const {t} twist[3], {t} u[{N}]);

/* u = G(theta) * v (Eq.27): wheel speeds [rad/s] for a world velocity (xdot, ydot, thetadot)
 * at heading theta [rad]. */
void {p}_ik_world(const {t} v[3], {t} theta, {t} u[{N}]);

/* twist = pinv(G_b) * u (least squares, Eq.28): the body twist (v_x, v_y, omega) that best
 * explains the wheel speeds u [rad/s]. */
void {p}_fk_body(const {t} u[{N}], {t} twist[3]);

/* v = R(theta) * pinv(G_b) * u: the world velocity (xdot, ydot, thetadot) at heading theta. */
void {p}_fk_world(const {t} u[{N}], {t} theta, {t} v[3]);

/* |u - G_b * pinv(G_b) * u| [rad/s]: the part of the wheel speeds no rigid motion explains
 * (zero for consistent wheels; it grows when a wheel slips).  Identically zero for 3 wheels. */
{t} {p}_residual(const {t} u[{N}]);

/* Scales u in place so that max_i |u_i| <= limit [rad/s], keeping the direction of the motion;
 * returns the scale applied (1 when u was within the limit).  A limit that is not > 0 (or NaN)
 * stops every wheel (u = 0) and returns 0. */
{t} {p}_desaturate({t} u[{N}], {t} limit);

/* One exact SE(2) odometry step: pose (x, y, theta) [m, m, rad] is advanced by the wheel angle
 * increments dphi [rad] since the last step (the body increment pinv(G_b)*dphi, integrated as
 * a constant twist).  theta is not wrapped. */
void {p}_odometry_step({t} pose[3], const {t} dphi[{N}]);

/* The same, with the heading measured at the end of the step (a gyro, plus its offset) [rad]:
 * the wheels' rotation is replaced by wrap(heading - theta). */
void {p}_odometry_step_gyro({t} pose[3], const {t} dphi[{N}], {t} heading);

/* Angle wrapped to (-pi, pi]. */
{t} {p}_wrap({t} angle);

/* The paper's model-based law (Eq.36): u = G(theta) * (ref_vel - gain * e), e = pose - ref
 * (heading error wrapped), gain lambda [1/s].  pose, ref: (x, y, theta); ref_vel: the reference's
 * (xdot, ydot, thetadot). */
void {p}_exponential(const {t} pose[3], const {t} ref[3], const {t} ref_vel[3], {t} gain,
                     {t} u[{N}]);

/* The paper's P-I law (Eq.38): u = G(theta) * (ref_vel - kp * e + ki * integral); then, unless
 * the command exceeds limit (anti-windup; limit <= 0: no limit), integral -= dt * e.
 * integral[3] is the law's memory: zero it at the start.  kp [1/s], ki [1/s^2], dt [s]. */
void {p}_pi(const {t} pose[3], const {t} ref[3], const {t} ref_vel[3], {t} kp, {t} ki,
            {t} dt, {t} limit, {t} integral[3], {t} u[{N}]);

#ifdef __cplusplus
}}
#endif

#endif /* {guard} */
"""


def _source(robot: Robot, t: str, p: str) -> str:
    m = _math(t)
    gb = np.asarray(robot.body_jacobian, dtype=float)
    gp = np.asarray(robot.body_pseudo_inverse, dtype=float)  # the library's own G_b†
    n = robot.n_wheels
    N = f"{p.upper()}_N_WHEELS"
    L = lambda x: _lit(x, t)
    ik = "\n".join(
        f"    u[{i}] = {L(a)} * vx + {L(b)} * vy + {L(c)} * w;" for i, (a, b, c) in enumerate(gb)
    )
    fk = "\n".join(
        f"    twist[{r}] = " + " + ".join(f"{L(gp[r, i])} * u[{i}]" for i in range(n)) + ";"
        for r in range(3)
    )
    rows = "\n".join(
        f"    d = u[{i}] - ({L(a)} * tw[0] + {L(b)} * tw[1] + {L(c)} * tw[2]);\n    acc += d * d;"
        for i, (a, b, c) in enumerate(gb)
    )
    pi_ = L(math.pi)
    two_pi = L(2.0 * math.pi)
    zero, one, half = L(0.0), L(1.0), L(0.5)
    return f"""\
/* {p}.c: generated by omnikin for the robot '{c_comment(robot.name)}'; see {p}.h. */
#include "{p}.h"
#include <math.h>

void {p}_ik_body(const {t} twist[3], {t} u[{N}])
{{
    const {t} vx = twist[0], vy = twist[1], w = twist[2];
{ik}
}}

void {p}_ik_world(const {t} v[3], {t} theta, {t} u[{N}])
{{
    const {t} c = {m['cos']}(theta), s = {m['sin']}(theta);
    {t} twist[3];
    twist[0] = c * v[0] + s * v[1];
    twist[1] = c * v[1] - s * v[0];
    twist[2] = v[2];
    {p}_ik_body(twist, u);
}}

void {p}_fk_body(const {t} u[{N}], {t} twist[3])
{{
{fk}
}}

void {p}_fk_world(const {t} u[{N}], {t} theta, {t} v[3])
{{
    {t} tw[3];
    const {t} c = {m['cos']}(theta), s = {m['sin']}(theta);
    {p}_fk_body(u, tw);
    v[0] = c * tw[0] - s * tw[1];
    v[1] = s * tw[0] + c * tw[1];
    v[2] = tw[2];
}}

{t} {p}_residual(const {t} u[{N}])
{{
    {t} tw[3], d, acc = {zero};
    {p}_fk_body(u, tw);
{rows}
    return {m['sqrt']}(acc);
}}

{t} {p}_desaturate({t} u[{N}], {t} limit)
{{
    {t} peak = {zero}, s;
    int i;
    if (!(limit > {zero})) {{
        for (i = 0; i < {N}; ++i) u[i] = {zero};
        return {zero};
    }}
    for (i = 0; i < {N}; ++i) {{
        const {t} a = {m['fabs']}(u[i]);
        if (a > peak) peak = a;
    }}
    if (!(peak > limit)) return {one};
    s = limit / peak;
    for (i = 0; i < {N}; ++i) u[i] = u[i] * s;
    return s;
}}

{t} {p}_wrap({t} angle)
{{
    {t} m = {m['fmod']}({pi_} - angle, {two_pi}), w;
    if (m < {zero}) m += {two_pi};
    w = {pi_} - m;
    return (w <= -{pi_}) ? {pi_} : w;
}}

/* pose += R(theta) * exp(twist), the SE(2) exponential, in the form
 * R(theta) [a -b; b a] = (sin h / h) R(theta + h) with h = phi / 2 (3 trigonometric calls);
 * sin h / h by its series near h = 0. */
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

void {p}_odometry_step({t} pose[3], const {t} dphi[{N}])
{{
    {t} tw[3];
    {p}_fk_body(dphi, tw);
    {p}_integrate(pose, tw);
}}

void {p}_odometry_step_gyro({t} pose[3], const {t} dphi[{N}], {t} heading)
{{
    {t} tw[3];
    {p}_fk_body(dphi, tw);
    tw[2] = {p}_wrap(heading - pose[2]);
    {p}_integrate(pose, tw);
}}

void {p}_exponential(const {t} pose[3], const {t} ref[3], const {t} ref_vel[3], {t} gain,
                     {t} u[{N}])
{{
    {t} v[3];
    v[0] = ref_vel[0] - gain * (pose[0] - ref[0]);
    v[1] = ref_vel[1] - gain * (pose[1] - ref[1]);
    v[2] = ref_vel[2] - gain * {p}_wrap(pose[2] - ref[2]);
    {p}_ik_world(v, pose[2], u);
}}

void {p}_pi(const {t} pose[3], const {t} ref[3], const {t} ref_vel[3], {t} kp, {t} ki,
            {t} dt, {t} limit, {t} integral[3], {t} u[{N}])
{{
    {t} e[3], v[3], peak = {zero};
    int i;
    e[0] = pose[0] - ref[0];
    e[1] = pose[1] - ref[1];
    e[2] = {p}_wrap(pose[2] - ref[2]);
    for (i = 0; i < 3; ++i) v[i] = ref_vel[i] - kp * e[i] + ki * integral[i];
    {p}_ik_world(v, pose[2], u);
    for (i = 0; i < {N}; ++i) {{
        const {t} a = {m['fabs']}(u[i]);
        if (a > peak) peak = a;
    }}
    if (!(limit > {zero} && peak > limit)) {{
        for (i = 0; i < 3; ++i) integral[i] = integral[i] - dt * e[i];
    }}
}}
"""


def _main(robot: Robot, t: str, p: str) -> str:
    N = f"{p.upper()}_N_WHEELS"
    fmt = "%.6f"
    return f"""\
/* main.c: a plain C example of {p}.h (build: cc -std=c99 -O2 main.c {p}.c -lm). */
#include <stdio.h>
#include "{p}.h"

int main(void)
{{
    const {t} v[3] = {{0.5, 0.0, 0.2}};        /* world velocity: 0.5 m/s along x, 0.2 rad/s */
    {t} u[{N}], twist[3], pose[3] = {{0.0, 0.0, 0.0}}, dphi[{N}];
    int i, k;

    {p}_ik_world(v, 0.0, u);
    for (i = 0; i < {N}; ++i) printf("u[%d] = {fmt} rad/s\\n", i, (double)u[i]);
    {p}_fk_body(u, twist);
    printf("back: v_x = {fmt} m/s, v_y = {fmt} m/s, omega = {fmt} rad/s, residual {fmt}\\n",
           (double)twist[0], (double)twist[1], (double)twist[2], (double){p}_residual(u));
    printf("desaturated to 10 rad/s by a factor {fmt}\\n", (double){p}_desaturate(u, 10.0));

    /* dead reckoning: 100 steps of 10 ms with these wheel speeds */
    {p}_ik_world(v, 0.0, u);
    for (k = 0; k < 100; ++k) {{
        {p}_ik_world(v, pose[2], u);
        for (i = 0; i < {N}; ++i) dphi[i] = u[i] * ({t})0.01;
        {p}_odometry_step(pose, dphi);
    }}
    printf("after 1 s: x = {fmt} m, y = {fmt} m, theta = {fmt} rad\\n",
           (double)pose[0], (double)pose[1], (double)pose[2]);
    return 0;
}}
"""


def _sketch(robot: Robot, t: str, p: str) -> str:
    N = f"{p.upper()}_N_WHEELS"
    return f"""\
// {p}_drive.ino: drive the robot '{c_comment(robot.name)}' to a pose with the paper's law,
// dead-reckoning from the wheel encoders.  {p}.h and {p}.c (generated by `omnikin export c`)
// sit beside this sketch.  Fill in the two hardware functions for your motor driver.
#include "{p}.h"

static const {t} GAIN = 0.8;                  // lambda [1/s]: the error decays like exp(-GAIN t)
static const {t} WHEEL_LIMIT = 20.0;          // [rad/s]: your motors' top speed at the wheel
static const unsigned long PERIOD_MS = 10;    // control period

static {t} pose[3] = {{0, 0, 0}};
static const {t} target[3] = {{1.0, 0.0, 0.0}};
static const {t} still[3] = {{0, 0, 0}};
static {t} last_angle[{N}];

// --- your hardware: wheel i's cumulative angle [rad] (encoder counts * 2*pi / counts per rev,
// positive when it drives the robot along the wheel's +alpha direction), and its speed command.
static {t} readWheelAngle(int i) {{ (void)i; return 0; }}
static void setWheelSpeed(int i, {t} rad_per_s) {{ (void)i; (void)rad_per_s; }}

void setup() {{
  for (int i = 0; i < {N}; ++i) last_angle[i] = readWheelAngle(i);
}}

void loop() {{
  static unsigned long next = 0;
  if (millis() < next) return;
  next = millis() + PERIOD_MS;

  {t} dphi[{N}], u[{N}];
  for (int i = 0; i < {N}; ++i) {{
    const {t} a = readWheelAngle(i);
    dphi[i] = a - last_angle[i];
    last_angle[i] = a;
  }}
  {p}_odometry_step(pose, dphi);                 // where the wheels say we are
  {p}_exponential(pose, target, still, GAIN, u);  // wheel speeds towards the target
  {p}_desaturate(u, WHEEL_LIMIT);                // within the motors, direction kept
  for (int i = 0; i < {N}; ++i) setWheelSpeed(i, u[i]);
}}
"""
