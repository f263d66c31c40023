"""A robot of n omni/mecanum wheels: its inverse Jacobian G(θ) (Eq.24–27), least-squares forward
kinematics (Eq.28, erratum 2) and the omnidirectionality / controllability checks (Eq.29–30)."""

from __future__ import annotations

import math
import warnings
from collections.abc import Iterable

import numpy as np

from .._arrays import readonly
from .._checks import finite_angles as _finite_angles, show
from .._checks import finite_array as _finite_array
from ..errors import GeometryError, IllConditionedWarning, RollerPatternWarning
from ..geometry import body_to_world, world_to_body
from .wheel import Wheel

__all__ = [
    "Robot",
    "RANK_TOLERANCE",
    "CONDITION_WARNING_THRESHOLD",
    "COINCIDENT_TOLERANCE",
    "MAX_ROBOT_WHEELS",
    "ROLLER_MIRROR_RATIO",
    "mirrored_rollers_condition",
]

#: A singular value of G below this fraction of the largest counts as zero (lost motion).
RANK_TOLERANCE = 1e-9
#: Construction warns (:class:`~omnikin.errors.IllConditionedWarning`) above this condition number.
CONDITION_WARNING_THRESHOLD = 1e6
#: Two wheel centres closer than this [m] are the same place: a :class:`GeometryError`.
COINCIDENT_TOLERANCE = 1e-6
#: The most wheels a robot may have (robot files allow fewer, see ``config.MAX_WHEELS``).
MAX_ROBOT_WHEELS = 1024
#: Construction warns (:class:`~omnikin.errors.RollerPatternWarning`) when, on a robot of the
#: usual mecanum build (45° rollers, parallel drive directions), mirroring every roller
#: (β → −β) would divide the size-independent condition number (of the twist (v_x, v_y, L·ω))
#: by at least this.  For a rectangular four-mecanum robot the O pattern's
#: ratio to the X is (l1² + l2²)/|l1² − l2²|: 1.38 at 0.25 m × 0.1 m, 1.67 at 2:1, 20 at
#: l1/l2 = 1.05 (a square O robot cannot rotate at all), but only 1.08 at 5:1, where the O
#: still rotates with 2/3 of the X's lever and is left alone.
ROLLER_MIRROR_RATIO = 1.25


def _wheel_list(indices) -> str:
    return ", ".join(f"W{i + 1}" for i in indices)


def _headings(theta) -> np.ndarray:
    return _finite_angles("theta", theta)


def _normalised_condition(rows: np.ndarray, length: float) -> float:
    sv = np.linalg.svd(rows * np.array([1.0, 1.0, 1.0 / length]), compute_uv=False)
    return float(sv[0] / sv[-1]) if sv[-1] > RANK_TOLERANCE * sv[0] else math.inf


def mirrored_rollers_condition(wheels) -> tuple[float, float]:
    """(as built, every roller mirrored β → −β): condition numbers of G_b acting on the twist
    (v_x, v_y, L·ω), L the RMS wheel distance — independent of the robot's size, unlike the SI
    condition number, which favours whichever pattern rotates less once L > 1 m.  ``inf`` for
    a degenerate layout.

    >>> from omnikin import presets
    >>> [round(c, 3) for c in mirrored_rollers_condition(presets.four_mecanum().wheels)]
    [1.3, 1.795]
    """
    pos = np.array([(w.x, w.y) for w in wheels])
    length = float(np.sqrt(np.mean(np.sum(pos**2, axis=1)))) or 1.0
    own = np.stack([w.body_row() for w in wheels])
    mirrored = np.stack([Wheel(w.x, w.y, w.alpha, -w.beta, w.radius).body_row() for w in wheels])
    return _normalised_condition(own, length), _normalised_condition(mirrored, length)


def _usual_mecanum_build(wheels) -> bool:
    """Two or more mecanum wheels, all with 45° rollers (±1°) and parallel drive directions
    (±1°): the usual build, where an O pattern instead of the X is a mistake rather than a
    design.  Irregular layouts (any α, any β) are left alone."""
    mec = [w for w in wheels if w.kind == "mecanum"]
    tol = math.radians(1.0)
    return (
        len(mec) >= 2
        and all(abs(abs(w.beta) - math.pi / 4) <= tol for w in mec)
        and all(abs(math.sin(w.alpha - mec[0].alpha)) <= math.sin(tol) for w in mec)
    )


def _roller_hint(wheels) -> str:
    """For a degenerate layout: what the rollers have to do with it, if anything."""
    betas = {w.beta for w in wheels if w.kind == "mecanum"}
    if len(betas) == 1 and all(w.kind == "mecanum" for w in wheels):
        return (
            f"; every roller is at {math.degrees(betas.pop()):g} deg: a mecanum robot needs "
            f"mirrored rollers (β = -45 deg on one diagonal, +45 deg on the other, the X "
            f"pattern)"
        )
    if betas and math.isfinite(mirrored_rollers_condition(wheels)[1]):
        return (
            "; with every roller mirrored (beta -> -beta) it would be omnidirectional (an O "
            "pattern where the X was meant?)"
        )
    return ""


def describe_lost_motion(twist: np.ndarray) -> str:
    """Words for a body twist (v_x, v_y, ω) that a degenerate robot cannot produce."""
    v = np.asarray(twist, dtype=float)
    v = v / np.linalg.norm(v)
    vx, vy, w = (float(c) for c in v)
    if abs(vx) < 1e-9 and abs(vy) < 1e-9:
        return "cannot rotate in place (body twist (0, 0, ω))"
    if abs(w) < 1e-9:
        heading = math.degrees(math.atan2(vy, vx))
        return f"cannot translate along the body direction ({vx:.4g}, {vy:.4g}) [{heading:.4g} deg]"
    px, py = -vy / w, vx / w
    return (
        f"cannot rotate about the body point ({px:.4g}, {py:.4g}) m "
        f"(body twist (v_x, v_y, ω) ∝ ({vx:.4g}, {vy:.4g}, {w:.4g}))"
    )


#: Robot slots that hold generated single-command code (rebuilt after unpickling).
_KERNELS = frozenset({"_ik1", "_fk1", "_ikt", "_fkt"})


class Robot:
    """An omnidirectional robot: any number n ≥ 3 of omni and mecanum wheels in any layout.

    Everything that does not depend on the heading is computed once here: the body Jacobian
    G_b = G(0) (rows g_i(0) of Eq.25), its least-squares pseudo-inverse G_b† = (G_bᵀG_b)⁻¹G_bᵀ and
    its singular values.  Then G(θ) = G_b·diag(R(θ)ᵀ, 1) and G(θ)† = diag(R(θ), 1)·G_b†, so no
    call after construction computes a decomposition.

    Velocities are ordered (ẋ, ẏ, θ̇) in the world frame (what the paper calls ξ_B/S) or
    (v_x, v_y, ω) in the body frame; wheel speeds are wheel spin u_i in rad/s, positive along α_i.

    Raises
    ------
    GeometryError
        Fewer than three wheels, two wheels at one place, or a layout that cannot produce every
        planar motion (rank G < 3) — the message names the lost motion and the wheels.

    Examples
    --------
    >>> from omnikin import presets
    >>> robot = presets.three_omni(l=0.5, radius=0.05)
    >>> robot.wheel_speeds([0.0, 0.0, 1.0], theta=0.0).round(12)   # spin in place at 1 rad/s
    array([10., 10., 10.])

    Parameters
    ----------
    wheels : sequence of Wheel
        n ≥ 3 wheels, W1 first (the order of every wheel-speed vector).
    name : str, optional
        A name for messages and files.
    """

    __slots__ = (
        "_wheels",
        "_name",
        "_gb",
        "_gb_pinv",
        "_sv",
        "_ik1",
        "_fk1",
        "_ikt",
        "_fkt",
        "__weakref__",
    )

    def __init__(self, wheels: Iterable[Wheel], *, name: str | None = None) -> None:
        wheels = tuple(wheels)
        if len(wheels) > MAX_ROBOT_WHEELS:
            raise GeometryError(
                f"a robot of {len(wheels)} wheels: at most {MAX_ROBOT_WHEELS} are accepted"
            )
        for i, w in enumerate(wheels):
            if not isinstance(w, Wheel):
                raise GeometryError(f"wheels[{i}] = {show(w)}: must be an omnikin.Wheel")
        if len(wheels) < 3:
            raise GeometryError(
                f"a robot needs at least 3 wheels to move in the plane (x, y, θ); got {len(wheels)}"
            )
        pos = np.array([(w.x, w.y) for w in wheels])
        d = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=-1)
        i, j = np.nonzero(np.triu(d < COINCIDENT_TOLERANCE, k=1))
        if i.size:
            a, b = int(i[0]), int(j[0])
            raise GeometryError(
                f"wheels W{a + 1} and W{b + 1} are both at ({pos[a, 0]:.6g}, {pos[a, 1]:.6g}) m: "
                f"two wheels cannot occupy one place (model a double wheel as one wheel)"
            )
        gb = np.stack([w.body_row() for w in wheels])
        if not np.all(np.isfinite(gb)):  # e.g. a radius of 1e-320: 1/r overflows
            bad = int(np.argmax(~np.all(np.isfinite(gb), axis=1)))
            raise GeometryError(
                f"wheel W{bad + 1} gives non-finite wheel speeds (radius "
                f"{wheels[bad].radius!r} m): not a physical wheel"
            )
        u, sv, vt = np.linalg.svd(gb, full_matrices=False)
        # mobility is judged scale-free: each wheel's row normalised, so a tiny wheel beside a
        # huge one (1e-6 m and 1e3 m) is not mistaken for a lost motion
        sv_unit = np.linalg.svd(gb / np.linalg.norm(gb, axis=1, keepdims=True), compute_uv=False)
        lost = sv < RANK_TOLERANCE * sv[0]
        if lost.any() and sv_unit[-1] >= RANK_TOLERANCE * sv_unit[0]:
            raise GeometryError(
                f"G is ill-conditioned (condition number {sv[0] / sv[-1]:.3g} > "
                f"{1 / RANK_TOLERANCE:.0e}): the wheels can produce every planar motion, but "
                f"their radii and distances span too many orders of magnitude (radii "
                f"{min(w.radius for w in wheels):.3g} ... {max(w.radius for w in wheels):.3g} m) "
                f"for wheel speeds to be computed accurately"
            )
        if lost.any():
            null = vt[lost]
            what = "; ".join(describe_lost_motion(v) for v in null)
            raise GeometryError(
                f"robot is not omnidirectional (rank G = {int((~lost).sum())} < 3): it {what}; "
                f"no wheel senses that motion ({_wheel_list(range(len(wheels)))} all turn 0 rad/s "
                f"for it), so the wheels can neither drive nor resist it"
                f"{_roller_hint(wheels)}"
            )
        self._wheels = wheels
        if name is not None and not isinstance(name, str):
            raise GeometryError(f"name = {show(name)}: must be a string")
        self._name = name
        self._gb = readonly(gb)
        pinv = (vt.T / sv) @ u.T
        if not np.all(np.isfinite(pinv)):
            raise GeometryError(
                f"the wheel geometry is out of numerical range (singular values "
                f"{sv[0]:.3g} ... {sv[-1]:.3g}): check the radii and positions"
            )
        self._gb_pinv = readonly(pinv)
        self._sv = readonly(sv)
        self._ik1 = self._fk1 = None  # single-command kernels, built on first use (fast.py)
        self._ikt = self._fkt = None  # their tuple forms (wheel_speeds_tuple, world_velocity_tuple)
        if self.condition_number > CONDITION_WARNING_THRESHOLD:
            warnings.warn(
                f"robot{'' if name is None else ' ' + repr(name)} is nearly singular: condition "
                f"number of G is {self.condition_number:.3g} (> {CONDITION_WARNING_THRESHOLD:.0e}); "
                f"small wheel-speed errors become large motion errors",
                IllConditionedWarning,
                stacklevel=2,
            )
        if _usual_mecanum_build(wheels):
            own, mirrored = mirrored_rollers_condition(wheels)
            if own >= ROLLER_MIRROR_RATIO * mirrored:
                warnings.warn(
                    f"robot{'' if name is None else ' ' + repr(name)}: the mecanum rollers look "
                    f"the wrong way round: condition number {own:.3g} (of (v_x, v_y, L*omega)), "
                    f"with every roller mirrored (beta -> -beta) {mirrored:.3g} (an O pattern "
                    f"where the X was meant?); check each wheel's beta",
                    RollerPatternWarning,
                    stacklevel=2,
                )

    # ----------------------------------------------------------------------------- description
    @property
    def wheels(self) -> tuple[Wheel, ...]:
        return self._wheels

    @property
    def name(self) -> str | None:
        return self._name

    @property
    def n_wheels(self) -> int:
        return len(self._wheels)

    @property
    def radii(self) -> np.ndarray:
        """Wheel radii r_i [m], shape (n,)."""
        return np.array([w.radius for w in self._wheels])

    @property
    def positions(self) -> np.ndarray:
        """Wheel centres (x_i, y_i) in the body frame [m], shape (n, 2)."""
        return np.array([(w.x, w.y) for w in self._wheels])

    @property
    def characteristic_length(self) -> float:
        """L: root-mean-square distance of the wheel centres from the body origin [m].

        Converts a yaw rate into a speed (L·ω) wherever linear and angular motion are compared.
        """
        return float(np.sqrt(np.mean(np.sum(self.positions**2, axis=1))))

    @property
    def body_jacobian(self) -> np.ndarray:
        """G_b = G(0), shape (n, 3): u = G_b·(v_x, v_y, ω) for a body twist.  Read-only."""
        return self._gb

    @property
    def body_pseudo_inverse(self) -> np.ndarray:
        """G_b† = (G_bᵀG_b)⁻¹G_bᵀ, shape (3, n): least-squares body twist from wheel speeds."""
        return self._gb_pinv

    @property
    def singular_values(self) -> np.ndarray:
        """Singular values of G(θ) (the same for every θ), largest first."""
        return self._sv

    @property
    def rank(self) -> int:
        """Rank of G(θ); always 3 for a constructed robot."""
        return int(np.sum(self._sv >= RANK_TOLERANCE * self._sv[0]))

    @property
    def condition_number(self) -> float:
        """σ_max/σ_min of G(θ) in SI units (independent of θ)."""
        return float(self._sv[0] / self._sv[-1])

    # ------------------------------------------------------------------------------ kinematics
    def inverse_jacobian(self, theta) -> np.ndarray:
        """G(θ) of Eq.26, rows g_i(θ) of Eq.25: shape (n, 3), or (*θ.shape, n, 3) for an array.

        G(θ) = G_b·diag(R(θ)ᵀ, 1): maps world-frame rates (ẋ, ẏ, θ̇) to wheel spin [rad/s].
        """
        th = _headings(theta)
        c, s = np.cos(th)[..., None], np.sin(th)[..., None]
        gb = self._gb
        out = np.empty(th.shape + gb.shape)
        out[..., 0] = gb[:, 0] * c - gb[:, 1] * s
        out[..., 1] = gb[:, 0] * s + gb[:, 1] * c
        out[..., 2] = gb[:, 2]
        return out

    def forward_jacobian(self, theta) -> np.ndarray:
        """G(θ)† = diag(R(θ), 1)·G_b†, shape (3, n) (or (*θ.shape, 3, n)): Eq.28 as least squares."""
        th = _headings(theta)
        c, s = np.cos(th)[..., None], np.sin(th)[..., None]
        p = self._gb_pinv
        out = np.empty(th.shape + p.shape)
        out[..., 0, :] = c * p[0] - s * p[1]
        out[..., 1, :] = s * p[0] + c * p[1]
        out[..., 2, :] = p[2]
        return out

    def wheel_speeds(self, velocity, theta) -> np.ndarray:
        """u = G(θ)·(ẋ, ẏ, θ̇) (Eq.27): wheel spin [rad/s] for world-frame rates at heading θ.

        ``velocity`` has shape (3,) or (..., 3); ``theta`` broadcasts against ``velocity[..., 0]``.
        Returns shape (..., n).  One command (three numbers and a scalar θ) takes a fast path
        (:mod:`omnikin.kinematics.fast`) with the same arithmetic.
        """
        ik = self._ik1
        if ik is None:
            self._build_fast()
            ik = self._ik1
            assert ik is not None  # built just now
        u = ik(velocity, theta)
        if u is None:  # not one real command: the general path (which refuses complex)
            u = (
                world_to_body(
                    _finite_array("velocity", velocity, 3, "world rate (ẋ, ẏ, θ̇)"), _headings(theta)
                )
                @ self._gb.T
            )
        return u

    def __getstate__(self):
        # the single-command kernels are generated code (not picklable): rebuilt on first use
        return (
            None,
            {
                name: (None if name in _KERNELS else getattr(self, name))
                for name in self.__slots__
                if name != "__weakref__"
            },
        )

    def __setstate__(self, state):
        for name, value in state[1].items():
            object.__setattr__(self, name, value)

    def wheel_speeds_tuple(
        self, vx: float, vy: float, omega: float, theta: float
    ) -> tuple[float, ...]:
        """The control-loop form of :meth:`wheel_speeds`: one world-frame command as four numbers
        in, the n wheel speeds [rad/s] as a tuple of floats out, with no array made.

        Meant for a loop that runs 50–250 times a second (robotpy's ``robotPeriodic``, a ROS 2
        timer): about half the time of robotpy-wpimath's ``fromFieldRelativeSpeeds`` +
        ``toWheelSpeeds`` (``python benchmarks/run.py``).  The inputs are checked (real and
        finite; else the :meth:`wheel_speeds` error); the arithmetic is :meth:`wheel_speeds`'s.

        Parameters
        ----------
        vx, vy : float
            World-frame velocity (ẋ, ẏ) [m/s].
        omega : float
            Rotation rate θ̇ [rad/s].
        theta : float
            Heading θ [rad].

        Returns
        -------
        tuple of float
            u_1 … u_n [rad/s] in the robot's wheel order.

        Raises
        ------
        GeometryError
            An input that is not a finite real number.

        Examples
        --------
        >>> from omnikin import presets
        >>> robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
        >>> [round(u, 9) for u in robot.wheel_speeds_tuple(0.5, 0.0, 0.0, 0.0)]
        [10.0, 10.0, 10.0, 10.0]
        """
        f = self._ikt
        if f is None:
            from .fast import tuple_wheel_speeds

            f = self._ikt = tuple_wheel_speeds(self._gb)
        u = f(vx, vy, omega, theta)
        if u is None:
            return tuple(self.wheel_speeds([vx, vy, omega], theta).tolist())  # raises the error
        return u

    def world_velocity_tuple(self, wheel_speeds, theta: float) -> tuple[float, float, float]:
        """The control-loop form of :meth:`world_velocity`: n wheel speeds [rad/s] (a list, a
        tuple or a 1-D array; never a mapping or a set) and the heading θ [rad] in, (ẋ, ẏ, θ̇)
        as a tuple of floats out.

        Parameters
        ----------
        wheel_speeds : sequence of float
            u_1 … u_n [rad/s] in the robot's wheel order.
        theta : float
            Heading θ [rad].

        Returns
        -------
        tuple of float
            (ẋ, ẏ, θ̇) [m/s, m/s, rad/s], the least-squares solution (Eq.28).

        Raises
        ------
        GeometryError
            Wrong count, or a value that is not a finite real number.

        Examples
        --------
        >>> from omnikin import presets
        >>> robot = presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05)
        >>> [round(v, 9) + 0.0 for v in robot.world_velocity_tuple([10.0] * 4, 0.0)]
        [0.5, 0.0, 0.0]
        """
        f = self._fkt
        if f is None:
            from .fast import tuple_world_velocity

            f = self._fkt = tuple_world_velocity(self._gb_pinv)
        v = f(wheel_speeds, theta)
        if v is None:
            return tuple(self.world_velocity(wheel_speeds, theta).tolist())  # raises the error
        return v

    def body_wheel_speeds(self, twist) -> np.ndarray:
        """u = G_b·(v_x, v_y, ω): wheel spin [rad/s] for a body twist, shape (..., n)."""
        return _finite_array("twist", twist, 3, "body twist component (v_x, v_y, ω)") @ self._gb.T

    def body_twist(self, wheel_speeds) -> np.ndarray:
        """Least-squares body twist (v_x, v_y, ω) = G_b†·u that best explains the wheel speeds."""
        return _finite_array("wheel_speeds", wheel_speeds, self.n_wheels, "wheel") @ self._gb_pinv.T

    def world_velocity(self, wheel_speeds, theta) -> np.ndarray:
        """World-frame rates (ẋ, ẏ, θ̇) = G(θ)†·u, the least-squares solution of Eq.27.

        The printed Eq.28 uses Gᵀ(GGᵀ)⁻¹, which does not exist for n > 3 (erratum 2); this is
        (GᵀG)⁻¹Gᵀ.  Wheel speeds no rigid motion explains leave a :meth:`residual`.
        """
        fk = self._fk1
        if fk is None:
            self._build_fast()
            fk = self._fk1
            assert fk is not None  # built just now
        v = fk(wheel_speeds, theta)
        if v is None or v.dtype.kind != "f":
            v = body_to_world(self.body_twist(wheel_speeds), _headings(theta))
        return v

    def _build_fast(self) -> None:
        from .fast import single_wheel_speeds, single_world_velocity

        self._ik1 = single_wheel_speeds(self._gb)
        self._fk1 = single_world_velocity(self._gb_pinv)

    def residual(self, wheel_speeds) -> np.ndarray:
        """u − G·G†·u, shape (..., n): the part of the wheel speeds that no rigid motion explains.

        Zero (to rounding) for consistent wheel speeds; its size measures slip or a wheel at odds
        with the others.  It does not depend on θ.
        """
        u = _finite_array("wheel_speeds", wheel_speeds, self.n_wheels, "wheel")
        return u - self.body_twist(u) @ self._gb.T

    # ------------------------------------------------------------------------------ limits
    def max_speed(self, direction, wheel_speed_limit):
        """The largest s ≥ 0 such that the body twist s·``direction`` keeps every |u_i| ≤ L_i.

        ``direction`` is a body twist (v_x, v_y, ω) of any non-zero length, shape (3,) or
        (..., 3); ``wheel_speed_limit`` [rad/s] a scalar or one value per wheel.  Exact:
        s = min_i L_i / |g_i·d| (g_i the wheel's row of G_b).  The whole region is
        :func:`omnikin.feasible_region`.

        >>> from omnikin import presets
        >>> presets.four_mecanum(l1=0.25, l2=0.1, radius=0.05).max_speed([1, 1, 0], 60.0)
        1.5
        """
        from .feasibility import max_speed, wheel_limits

        return max_speed(self._gb, wheel_limits(wheel_speed_limit, self.n_wheels), direction)

    # ------------------------------------------------------------------------------ analysis
    def state_space(self, theta: float = 0.0):
        """The kinematic state-space model of Eq.29 at heading θ: A = 0 (3×3), B = G(θ)† (3×n).

        Returns the tuple ``(A, B)``; :meth:`state_space_model` gives the same model as a
        python-control ``StateSpace``.
        """
        return np.zeros((3, 3)), self.forward_jacobian(float(_headings(theta)))

    def state_space_model(self, theta: float = 0.0, dt: float | None = None):
        """Eq.29 as a python-control ``StateSpace``: ẋ = A x + B u, y = x, at heading θ.

        Parameters
        ----------
        theta : float
            Heading θ [rad] at which G(θ)† is taken.
        dt : float, optional
            Sample time [s]: the zero-order-hold discrete model x_{k+1} = x_k + dt·B·u_k
            (exact, A = 0); default the continuous model.

        Returns
        -------
        control.StateSpace
            Inputs the n wheel speeds [rad/s] (``u1`` … ``un``), states and outputs the pose
            (``x``, ``y``, ``theta``) [m, m, rad].

        Raises
        ------
        GeometryError
            A ``dt`` that is not a finite time > 0.

        Examples
        --------
        >>> from omnikin import presets
        >>> sys = presets.four_mecanum().state_space_model()
        >>> sys.ninputs, sys.nstates, sys.noutputs
        (4, 3, 3)
        >>> presets.four_mecanum().state_space_model(dt=0.01).dt
        0.01
        """
        import control  # a dependency of omnikin, imported only here (import omnikin stays fast)

        a, b = self.state_space(theta)
        names = dict(
            inputs=[f"u{i + 1}" for i in range(self.n_wheels)],
            states=["x", "y", "theta"],
            outputs=["x", "y", "theta"],
        )
        c, d = np.eye(3), np.zeros((3, self.n_wheels))
        if dt is None:
            return control.ss(a, b, c, d, **names)
        step = (
            float(dt)
            if isinstance(dt, (int, float, np.floating)) and not isinstance(dt, bool)
            else math.nan
        )
        if not (math.isfinite(step) and step > 0.0):
            raise GeometryError(f"dt = {show(dt)}: must be a finite sample time > 0 [s]")
        return control.ss(np.eye(3), step * b, c, d, step, **names)

    def controllability_matrix(self, theta: float = 0.0) -> np.ndarray:
        """𝒞 = [B, AB, A²B] of Eq.30 (A = 0, B = G(θ)†), shape (3, 3n).

        Built with numpy (the same blocks python-control's ``ctrb`` stacks; a test checks the
        two agree), so that checking a robot never imports python-control.
        """
        a, b = self.state_space(theta)
        blocks = [b]
        for _ in range(a.shape[0] - 1):
            blocks.append(a @ blocks[-1])
        return np.hstack(blocks)

    def is_controllable(self, theta: float = 0.0) -> bool:
        """rank 𝒞 = dim(x) = 3 (Eq.30 with erratum 3: the rank to reach is 3, not n).

        The rank of the 3 × 3n matrix 𝒞 from its singular values (``numpy.linalg.matrix_rank``).
        """
        return int(np.linalg.matrix_rank(self.controllability_matrix(theta))) == 3

    def shifted(self, center) -> Robot:
        """The same robot with its body origin moved to ``center`` (x, y) [m].

        Rotating about ``center`` (WPILib's ``centerOfRotation``) is rotating this robot about its
        origin: every wheel position shifts by −center; drive directions and rollers stay.
        """
        c = _finite_array("center", center, 2, "coordinate (x, y) [m]")
        if c.shape != (2,):
            raise GeometryError(f"center has shape {c.shape}: expected one (x, y) point [m]")
        cx, cy = float(c[0]), float(c[1])
        return Robot(
            [Wheel(w.x - cx, w.y - cy, w.alpha, w.beta, w.radius) for w in self._wheels],
            name=self._name,
        )

    # ------------------------------------------------------------------------------ dunder
    def __eq__(self, other: object) -> bool:
        return isinstance(other, Robot) and self._wheels == other._wheels

    def __hash__(self) -> int:
        return hash(self._wheels)

    def __repr__(self) -> str:
        kinds = {w.kind for w in self._wheels}
        label = "" if self._name is None else f"{self._name!r}, "
        return f"Robot({label}{self.n_wheels} wheels: {'/'.join(sorted(kinds))})"

    def _repr_html_(self) -> str:
        """Jupyter's rich display: the wheel table and the conditioning (no matrices)."""
        import html

        rows = "".join(
            f"<tr><td>W{i + 1}</td><td>{w.kind}</td><td>{w.x:.4g}</td><td>{w.y:.4g}</td>"
            f"<td>{w.alpha_deg:.4g}</td><td>{w.beta_deg:.4g}</td><td>{w.radius:.4g}</td></tr>"
            for i, w in enumerate(self._wheels)
        )
        head = "".join(
            f"<th>{h}</th>"
            for h in ("wheel", "kind", "x [m]", "y [m]", "α [deg]", "β [deg]", "r [m]")
        )
        return (
            f"<table><caption style='text-align:left'><b>{html.escape(repr(self))}</b>: "
            f"rank {self.rank}, condition number {self.condition_number:.4g}</caption>"
            f"<tr>{head}</tr>{rows}</table>"
        )
