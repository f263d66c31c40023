"""Which parameters a set of logs can identify: the singular values of the Jacobian.

The Jacobian J of the residuals with respect to the parameters, each column divided by its norm
(so that a radius in relative units and a tracker offset in metres compare), has singular values
σ_1 ≥ … ≥ σ_p.  A column of zero norm is a parameter the logs do not see at all; a singular
value σ_k ≤ :data:`UNIDENTIFIABLE` · σ_1 is a combination of parameters (its right singular
vector) that moves no residual — the logs cannot separate those parameters, whatever the noise.
σ_k ≤ :data:`POORLY_SEPARATED` · σ_1 is separated, but with large, correlated standard errors.

What separates them is the motion that makes their effects differ (:func:`motion_hint`): a
wheel-distance scale and the tracker's offset act only when the robot turns; the tracker's
rotation only when it translates; a common shift of every wheel position is the tracker's offset
itself, a wheel's position along its own drive direction changes no wheel speed, and a wheel's
radius, drive direction and roller angle reach its speed through two numbers (no motion
separates those: fit fewer).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "Identifiability",
    "identifiability",
    "motion_hint",
    "UNIDENTIFIABLE",
    "POORLY_SEPARATED",
]

#: Relative singular value at or below which a combination is not identified.
UNIDENTIFIABLE = 1e-6
#: ... below which it is poorly separated (reported, not refused).
POORLY_SEPARATED = 1e-2


@dataclass(frozen=True)
class Identifiability:
    """Singular values of the column-normalised Jacobian and the combinations they name.

    Attributes
    ----------
    singular_values : ndarray
        σ_k / σ_1, largest first.
    unidentifiable : list of list of (name, weight)
        Parameter combinations the logs cannot separate (each the entries of its singular
        vector above 0.2 in size).
    poorly_separated : list of list of (name, weight)
    """

    singular_values: np.ndarray
    unidentifiable: list
    poorly_separated: list

    def message(self) -> str:
        """One line: which parameters cannot be separated and what motion would do it."""
        parts = []
        for combo in self.unidentifiable:
            names = [n for n, _ in combo]
            what = names[0] if len(names) == 1 else " and ".join([", ".join(names[:-1]), names[-1]])
            verb = "is not seen by" if len(names) == 1 else "cannot be separated by"
            parts.append(f"{what} {verb} these logs ({motion_hint(names)})")
        return "; ".join(parts) + "; leave them out of --fit or add such runs"

    def describe(self) -> list[str]:
        """Lines for a report: the poorly separated combinations."""
        return [
            " + ".join(f"{w:+.2f}·{n}" for n, w in combo)
            + f" ({motion_hint([n for n, _ in combo])})"
            for combo in self.poorly_separated
        ]


def motion_hint(names) -> str:
    """What motion separates the named parameters (see the module docstring)."""
    kinds = {n.split()[0] for n in names}
    if {"radius", "alpha"} <= kinds or {"radius", "beta"} <= kinds and "alpha" in kinds:
        return (
            "a wheel's radius, drive direction and roller angle act on its wheel speed "
            "through two numbers only (its sensitive direction and 1/r): with all three "
            "fitted no motion separates them; fit two of them"
        )
    has_tracker_xy = any(n in ("tracker x", "tracker y") for n in names)
    if ({"x", "y"} & kinds) and has_tracker_xy:
        return "a common shift of every wheel is the tracker's offset: no motion separates them"
    if "steer" in kinds and "tracker theta" in names:
        return (
            "a common offset of every module's steering encoder turns every translation like "
            "the tracker's rotation: runs that spin in place separate them (or fit one)"
        )
    if "alpha" in kinds and "tracker theta" in names:
        return (
            "a common turn of every drive direction is the tracker's rotation: no motion "
            "separates them"
        )
    if ({"x", "y"} & kinds) and any(n.split()[-1].startswith("M") for n in names):
        return (
            "a common shift of every module is the tracker's offset, and a common scale of "
            "the layout is the scale: fit the module positions without scale and tracker, "
            "with runs that turn while they translate"
        )
    if {"x", "y"} & kinds:
        return (
            "a wheel's position along its own drive direction changes no wheel speed, and a "
            "common shift of every wheel is the tracker's offset: no motion separates them "
            "(fit the positions alone, without scale and tracker, and expect these)"
        )
    if "scale" in kinds and ({"x", "y"} & kinds):
        return "the size scale is a common factor of the wheel positions: fit one of the two"
    if "scale" in kinds or has_tracker_xy:
        return "runs where the robot turns (spins in place, curves) separate them"
    if "tracker theta" in names:
        return "runs that translate in several directions separate it"
    if "radius" in kinds:
        return "runs that translate in several directions and turn separate the wheels' radii"
    return "runs with more varied motion (translations in several directions, turns)"


def identifiability(model, jac: np.ndarray) -> Identifiability:
    """The :class:`Identifiability` of ``model``'s parameters for the Jacobian ``jac``."""
    names = model.names
    norms = np.linalg.norm(jac, axis=0)
    top = float(norms.max()) if norms.size else 0.0
    unseen = [[(names[k], 1.0)] for k in range(len(names)) if norms[k] <= UNIDENTIFIABLE * top]
    seen = norms > UNIDENTIFIABLE * top
    if top == 0.0 or not seen.any():
        return Identifiability(np.zeros(len(names)), [[(n, 1.0)] for n in names], [])
    jn = jac[:, seen] / norms[seen]
    _, sv, vt = np.linalg.svd(jn, full_matrices=False)
    rel = sv / sv[0]
    idx = np.flatnonzero(seen)
    bad, poor = list(unseen), []
    for k in range(rel.size):
        if rel[k] > POORLY_SEPARATED:
            continue
        v = vt[k]
        combo = [(names[idx[j]], float(v[j])) for j in np.argsort(-np.abs(v)) if abs(v[j]) > 0.2]
        (bad if rel[k] <= UNIDENTIFIABLE else poor).append(combo)
    full = np.zeros(len(names))
    full[: rel.size] = rel
    return Identifiability(full, bad, poor)
