"""The parameters a calibration fits, and the robot they describe.

A parameter vector p holds, for the kinds chosen (``FIT_KINDS``):

``radius``    k_i per wheel: r_i = r_i⁰·(1 + k_i) (relative change of the radius)
``scale``     s: every wheel position is multiplied by (1 + s) (the robot's size)
``tracker``   (x_t, y_t, θ_t): the tracked frame's pose in the body frame [m, m, rad]
``position``  (Δx_i, Δy_i) per wheel [m], added before the scale
``alpha``     Δα_i per wheel [rad]
``beta``      Δβ_i per wheel [rad]

Everything the path depends on is the forward-kinematics matrix G_b(p)† (3 × n) and the
tracker pose, so an evaluation of the model is one small pseudo-inverse and one pass over the
logs (:mod:`omnikin.calibration.fit`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..kinematics.robot import Robot
from ..kinematics.swerve import SwerveModule, SwerveRobot
from ..kinematics.wheel import Wheel

__all__ = [
    "FIT_KINDS",
    "DEFAULT_FIT",
    "ParameterModel",
    "parse_fit",
    "SWERVE_FIT_KINDS",
    "SwerveParameterModel",
]

#: What ``--fit`` may name.
FIT_KINDS = ("radius", "scale", "tracker", "position", "alpha", "beta")
#: What the logs of a robot driving and turning identify (docs/real-data.md).
DEFAULT_FIT = ("radius", "scale", "tracker")


def parse_fit(text_or_kinds, allowed=None) -> tuple[str, ...]:
    """``"radius,scale"`` or a sequence of kinds → a tuple of kinds in :data:`FIT_KINDS` order
    (``allowed``: another list of kinds, e.g. :data:`SWERVE_FIT_KINDS`)."""
    allowed = FIT_KINDS if allowed is None else tuple(allowed)
    kinds = (
        [k.strip() for k in text_or_kinds.split(",")]
        if isinstance(text_or_kinds, str)
        else [str(k) for k in text_or_kinds]
    )
    bad = [k for k in kinds if k not in allowed]
    if bad or not kinds:
        raise ConfigError(
            f"--fit {','.join(kinds)}: expected a comma-separated list of {', '.join(allowed)}"
        )
    return tuple(k for k in allowed if k in kinds)


def _names(kinds, n: int, tag: str) -> list[str]:
    """One name per entry of p: ``radius W1``, ``scale``, ``tracker x`` … (``tag``: W for
    wheels, M for swerve modules)."""
    out: list[str] = []
    for kind in kinds:
        if kind == "scale":
            out.append("scale")
        elif kind == "tracker":
            out += ["tracker x", "tracker y", "tracker theta"]
        elif kind == "position":
            out += [f"{c} {tag}{i + 1}" for i in range(n) for c in ("x", "y")]
        else:  # radius and the per-wheel angles
            out += [f"{kind} {tag}{i + 1}" for i in range(n)]
    return out


def _walk(kinds, p: np.ndarray, x, y, r, tracker, angles: dict):
    """Apply the parameter vector p: (x·scale, y·scale, r, tracker, angles) with ``angles``
    {kind: per-wheel nominal angles [rad]} each increased by its entries of p."""
    x, y, r = np.array(x, dtype=float), np.array(y, dtype=float), np.array(r, dtype=float)
    tracker = np.array(tracker, dtype=float)
    angles = {key: np.array(v, dtype=float) for key, v in angles.items()}
    n, k, scale = r.size, 0, 1.0
    for kind in kinds:
        if kind == "radius":
            r = r * (1.0 + p[k : k + n])
            k += n
        elif kind == "scale":
            scale = 1.0 + p[k]
            k += 1
        elif kind == "tracker":
            tracker = tracker + p[k : k + 3]
            k += 3
        elif kind == "position":
            x = x + p[k : k + 2 * n : 2]
            y = y + p[k + 1 : k + 2 * n : 2]
            k += 2 * n
        else:
            angles[kind] = angles[kind] + p[k : k + n]
            k += n
    return x * scale, y * scale, r, tracker, angles


def _physical(kinds, p: np.ndarray, tag: str, walked, r0) -> list[tuple[str, float, str, float]]:
    """Per parameter (name, value in its unit, unit, factor from p to that unit) of
    :func:`_walk`'s result ``walked``; ``r0`` the nominal radii."""
    x, y, r, tracker, angles = walked
    n, k, out = r.size, 0, []
    for kind in kinds:
        if kind == "radius":
            out += [(f"radius {tag}{i + 1}", float(r[i]), "m", float(r0[i])) for i in range(n)]
            k += n
        elif kind == "scale":
            out.append(("scale", 1.0 + float(p[k]), "", 1.0))
            k += 1
        elif kind == "tracker":
            out += [
                ("tracker x", float(tracker[0]), "m", 1.0),
                ("tracker y", float(tracker[1]), "m", 1.0),
                ("tracker theta", math.degrees(tracker[2]), "deg", math.degrees(1.0)),
            ]
            k += 3
        elif kind == "position":
            for i in range(n):
                out += [
                    (f"x {tag}{i + 1}", float(x[i]), "m", 1.0),
                    (f"y {tag}{i + 1}", float(y[i]), "m", 1.0),
                ]
            k += 2 * n
        else:
            out += [
                (f"{kind} {tag}{i + 1}", math.degrees(angles[kind][i]), "deg", math.degrees(1.0))
                for i in range(n)
            ]
            k += n
    return out


@dataclass(frozen=True)
class ParameterModel:
    """The nominal robot and tracker, and which parameters vary (see the module docstring)."""

    robot: Robot
    tracker: tuple[float, float, float]
    kinds: tuple[str, ...]

    @property
    def names(self) -> list[str]:
        """One name per entry of p: ``radius W1``, ``scale``, ``tracker x`` …"""
        return _names(self.kinds, self.robot.n_wheels, "W")

    @property
    def size(self) -> int:
        return len(self.names)

    def _walked(self, p: np.ndarray):
        w = self.robot.wheels
        return _walk(
            self.kinds,
            p,
            [v.x for v in w],
            [v.y for v in w],
            [v.radius for v in w],
            self.tracker,
            {"alpha": [v.alpha for v in w], "beta": [v.beta for v in w]},
        )

    def unpack(self, p: np.ndarray):
        """(x, y, α, β, r per wheel, tracker (3,)) for the parameter vector p."""
        x, y, r, tracker, angles = self._walked(p)
        return x, y, angles["alpha"], angles["beta"], r, tracker

    def pseudo_inverse(self, p: np.ndarray) -> np.ndarray:
        """G_b(p)† (3 × n): the least-squares forward kinematics of the robot p describes."""
        x, y, alpha, beta, r, _ = self.unpack(p)
        t = np.tan(beta)
        a = np.cos(alpha) - t * np.sin(alpha)
        b = np.sin(alpha) + t * np.cos(alpha)
        gb = np.stack([a, b, x * b - y * a], axis=1) / r[:, None]
        return np.linalg.pinv(gb)

    def robot_of(self, p: np.ndarray, name: str | None = None) -> Robot:
        """The robot p describes (a normal :class:`~omnikin.Robot`)."""
        x, y, alpha, beta, r, _ = self.unpack(p)
        wheels = [
            Wheel(float(x[i]), float(y[i]), float(alpha[i]), float(beta[i]), float(r[i]))
            for i in range(len(r))
        ]
        return Robot(wheels, name=name if name is not None else self.robot.name)

    def tracker_of(self, p: np.ndarray) -> tuple[float, float, float]:
        t = self.unpack(p)[5]
        return (float(t[0]), float(t[1]), float(t[2]))

    def physical(self, p: np.ndarray) -> list[tuple[str, float, str, float]]:
        """Per parameter: (name, value in its unit, unit, factor from p to that unit) — radii
        in m, the scale as a factor, lengths in m, angles in degrees."""
        return _physical(self.kinds, p, "W", self._walked(p), self.robot.radii)


#: What ``--fit`` may name for a swerve robot: ``steer`` is each module's steering encoder
#: offset δ_i [rad] (the module points at a_i + δ_i when its encoder reads a_i).
SWERVE_FIT_KINDS = ("radius", "scale", "tracker", "position", "steer")


@dataclass(frozen=True)
class SwerveParameterModel:
    """The nominal swerve robot and tracker, and which parameters vary (:data:`SWERVE_FIT_KINDS`:
    ``radius``, ``scale``, ``tracker``, ``position`` as for :class:`ParameterModel`, per module,
    and ``steer``, each module's steering encoder offset δ_i [rad]).

    Over an interval module i rolls r_i·Δφ_i along a_i + δ_i, so its displacement is
    r_i·R(δ_i)·(Δφ_i cos a_i, Δφ_i sin a_i): linear in the log's two columns per module.  The
    forward kinematics is then one (3 × 2n) matrix E(p) = A(p)†·blockdiag(r_i R(δ_i)) on those
    columns (:meth:`pseudo_inverse`), and the calibration's fast path runs unchanged on them.
    The poses see the modules only through their least-squares twist, which averages away a
    pattern of radii or offsets that makes the modules disagree (on a square robot: the
    diagonals against each other); the calibration adds the disagreement itself, the
    displacements no rigid motion explains (:meth:`maps`), which the logs show without truth.

    >>> from omnikin.kinematics.swerve import SwerveRobot
    >>> m = SwerveParameterModel(SwerveRobot.square(0.3, radius=0.05), (0.0, 0.0, 0.0), ("steer",))
    >>> m.names
    ['steer M1', 'steer M2', 'steer M3', 'steer M4']
    >>> m.pseudo_inverse(np.zeros(4)).shape
    (3, 8)
    """

    robot: SwerveRobot
    tracker: tuple[float, float, float]
    kinds: tuple[str, ...]

    @property
    def names(self) -> list[str]:
        return _names(self.kinds, self.robot.n_modules, "M")

    @property
    def size(self) -> int:
        return len(self.names)

    def _walked(self, p: np.ndarray):
        pos = np.asarray(self.robot.positions, dtype=float)
        r = np.asarray(self.robot.radii, dtype=float)
        return _walk(
            self.kinds, p, pos[:, 0], pos[:, 1], r, self.tracker, {"steer": np.zeros(r.size)}
        )

    def unpack(self, p: np.ndarray):
        """(x, y, r, δ per module, tracker (3,)) for the parameter vector p."""
        x, y, r, tracker, angles = self._walked(p)
        return x, y, r, angles["steer"], tracker

    def maps(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(A(p), M(p)): the module velocity map (2n × 3) of the modules' places and the map
        (2n × 2n, block-diagonal r_i·R(δ_i)) from the log's columns to the module
        displacements [m]."""
        x, y, r, d, _ = self.unpack(p)
        n = r.size
        a = np.zeros((2 * n, 3))
        a[0::2, 0], a[1::2, 1] = 1.0, 1.0
        a[0::2, 2], a[1::2, 2] = -y, x
        m = np.zeros((2 * n, 2 * n))
        c, s = r * np.cos(d), r * np.sin(d)
        i = np.arange(n)
        m[2 * i, 2 * i], m[2 * i, 2 * i + 1] = c, -s
        m[2 * i + 1, 2 * i], m[2 * i + 1, 2 * i + 1] = s, c
        return a, m

    def pseudo_inverse(self, p: np.ndarray) -> np.ndarray:
        """E(p) (3 × 2n): the body twist increment of the log's columns (Δφ cos a, Δφ sin a)
        per module (class documentation)."""
        a, m = self.maps(p)
        return np.linalg.pinv(a) @ m

    def robot_of(self, p: np.ndarray, name: str | None = None):
        """The swerve robot p describes (its modules' places and radii; the steering offsets
        are the encoders', :meth:`offsets_of`)."""
        x, y, r, _, _ = self.unpack(p)
        modules = [
            SwerveModule(float(x[i]), float(y[i]), float(r[i]), m.steering_rate_limit)
            for i, m in enumerate(self.robot.modules)
        ]
        return SwerveRobot(modules, name=name if name is not None else self.robot.name)

    def offsets_of(self, p: np.ndarray) -> tuple[float, ...]:
        """Each module's steering encoder offset δ_i [rad]."""
        return tuple(float(v) for v in self.unpack(p)[3])

    def tracker_of(self, p: np.ndarray) -> tuple[float, float, float]:
        t = self.unpack(p)[4]
        return (float(t[0]), float(t[1]), float(t[2]))

    def physical(self, p: np.ndarray) -> list[tuple[str, float, str, float]]:
        """As :meth:`ParameterModel.physical`; steering offsets in degrees."""
        return _physical(self.kinds, p, "M", self._walked(p), self.robot.radii)
