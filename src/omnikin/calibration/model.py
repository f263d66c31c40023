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
from ..kinematics.wheel import Wheel

__all__ = ["FIT_KINDS", "DEFAULT_FIT", "ParameterModel", "parse_fit"]

#: What ``--fit`` may name.
FIT_KINDS = ("radius", "scale", "tracker", "position", "alpha", "beta")
#: What the logs of a robot driving and turning identify (docs/real-data.md).
DEFAULT_FIT = ("radius", "scale", "tracker")


def parse_fit(text_or_kinds) -> tuple[str, ...]:
    """``"radius,scale"`` or a sequence of kinds → a tuple of kinds in :data:`FIT_KINDS` order."""
    kinds = (
        [k.strip() for k in text_or_kinds.split(",")]
        if isinstance(text_or_kinds, str)
        else [str(k) for k in text_or_kinds]
    )
    bad = [k for k in kinds if k not in FIT_KINDS]
    if bad or not kinds:
        raise ConfigError(
            f"--fit {','.join(kinds)}: expected a comma-separated list of {', '.join(FIT_KINDS)}"
        )
    return tuple(k for k in FIT_KINDS if k in kinds)


@dataclass(frozen=True)
class ParameterModel:
    """The nominal robot and tracker, and which parameters vary (see the module docstring)."""

    robot: Robot
    tracker: tuple[float, float, float]
    kinds: tuple[str, ...]

    @property
    def names(self) -> list[str]:
        """One name per entry of p: ``radius W1``, ``scale``, ``tracker x`` …"""
        n = self.robot.n_wheels
        out: list[str] = []
        for kind in self.kinds:
            if kind == "radius":
                out += [f"radius W{i + 1}" for i in range(n)]
            elif kind == "scale":
                out.append("scale")
            elif kind == "tracker":
                out += ["tracker x", "tracker y", "tracker theta"]
            elif kind == "position":
                out += [f"{c} W{i + 1}" for i in range(n) for c in ("x", "y")]
            else:
                out += [f"{kind} W{i + 1}" for i in range(n)]
        return out

    @property
    def size(self) -> int:
        return len(self.names)

    def unpack(self, p: np.ndarray):
        """(x, y, α, β, r per wheel, tracker (3,)) for the parameter vector p."""
        w = self.robot.wheels
        x = np.array([v.x for v in w])
        y = np.array([v.y for v in w])
        alpha = np.array([v.alpha for v in w])
        beta = np.array([v.beta for v in w])
        r = np.array([v.radius for v in w])
        tracker = np.array(self.tracker, dtype=float)
        n, k = len(w), 0
        scale = 1.0
        for kind in self.kinds:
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
            elif kind == "alpha":
                alpha = alpha + p[k : k + n]
                k += n
            else:
                beta = beta + p[k : k + n]
                k += n
        return x * scale, y * scale, alpha, beta, r, tracker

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
        x, y, alpha, beta, r, tracker = self.unpack(p)
        w = self.robot.wheels
        n = len(w)
        out = []
        k = 0
        for kind in self.kinds:
            if kind == "radius":
                out += [(f"radius W{i + 1}", float(r[i]), "m", w[i].radius) for i in range(n)]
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
                        (f"x W{i + 1}", float(x[i]), "m", 1.0),
                        (f"y W{i + 1}", float(y[i]), "m", 1.0),
                    ]
                k += 2 * n
            else:
                vals = alpha if kind == "alpha" else beta
                out += [
                    (f"{kind} W{i + 1}", math.degrees(vals[i]), "deg", math.degrees(1.0))
                    for i in range(n)
                ]
                k += n
        return out
