"""Swerve modules in robot files (``{type: swerve, x, y, radius, steering_rate_limit?}``) →
:class:`~omnikin.kinematics.swerve.SwerveRobot`.

A robot file's wheels are either all swerve modules or all omni/mecanum wheels.  Mixing them is
refused: with steered modules the robot's wheel map depends on the steering angles (no fixed G
exists), and the omni/mecanum machinery (G_b and G_b†, the polytope of feasible twists, the
controllers' and the batch engine's linear algebra) would be silently wrong for it.
"""

from __future__ import annotations

from collections.abc import Mapping

from ..errors import GeometryError
from ..kinematics.swerve import COINCIDENT_TOLERANCE, SwerveModule, SwerveRobot
from .plausibility import check_wheel_lengths, check_wheel_radius
from .schema import Field

__all__ = ["SWERVE_KEYS", "is_swerve_entry", "swerve_from_entries", "wheel_type"]

#: The keys of one swerve module entry.
SWERVE_KEYS = ("type", "x", "y", "radius", "steering_rate_limit")
#: The values ``type`` may take (omni and mecanum wheels have no ``type``: beta decides).
WHEEL_TYPES = ("swerve",)


def wheel_type(field: Field, entry) -> str | None:
    """The entry's ``type`` (checked), or None when it has none (or is not a mapping)."""
    if not isinstance(entry, Mapping) or "type" not in entry:
        return None
    return (field / "type").string(entry["type"], choices=WHEEL_TYPES)


def is_swerve_entry(field: Field, entry) -> bool:
    return wheel_type(field, entry) == "swerve"


def swerve_from_entries(fw: Field, f: Field, entries: list, name: str | None) -> SwerveRobot:
    """The swerve robot of the ``wheels`` entries (``fw`` their field, ``f`` the file's)."""
    kinds = [is_swerve_entry(fw / i, e) for i, e in enumerate(entries)]
    if not all(kinds):
        j = kinds.index(False)
        k = kinds.index(True)
        raise (fw / j).fail(
            f"an omni/mecanum wheel on a robot of swerve modules (wheels[{k}] is type: swerve): "
            f"mixing them is not supported — with steered modules the wheel map depends on the "
            f"steering angles, and the omni/mecanum kinematics (a fixed G) would be wrong; give "
            f"every wheel type: swerve, or none"
        )
    if len(entries) < 2:
        raise fw.fail(f"a swerve robot needs at least 2 modules; has {len(entries)}")
    modules = []
    for i, entry in enumerate(entries):
        fi = fw / i
        w = fi.mapping(entry, required=("type", "x", "y", "radius"), optional=SWERVE_KEYS)
        x = (fi / "x").number(w["x"], limit=1e3)
        y = (fi / "y").number(w["y"], limit=1e3)
        radius = check_wheel_radius(
            fi / "radius", (fi / "radius").number(w["radius"], positive=True, limit=1e3)
        )
        rate = None
        if "steering_rate_limit" in w:
            rate = (fi / "steering_rate_limit").number(
                w["steering_rate_limit"], positive=True, limit=1e6
            )
        try:
            modules.append(SwerveModule(x, y, radius, rate))
        except GeometryError as exc:
            raise GeometryError(fi.fail(str(exc)).args[0]) from None
    for j, mj in enumerate(modules):
        for i, mi in enumerate(modules[:j]):
            if abs(mi.x - mj.x) < COINCIDENT_TOLERANCE and abs(mi.y - mj.y) < COINCIDENT_TOLERANCE:
                raise (fw / j).fail(
                    f"at ({mj.x:g}, {mj.y:g}) m, the place of wheels[{i}]: two "
                    f"modules cannot occupy one place"
                )
    check_wheel_lengths(fw, [m.radius for m in modules], [(m.x, m.y) for m in modules])
    try:
        return SwerveRobot(modules, name=name)
    except GeometryError as exc:
        raise GeometryError(f.fail(str(exc)).args[0]) from None
