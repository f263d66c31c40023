"""A robot from a URDF (or xacro) file: wheel positions, drive directions and radii.

What URDF holds and what it does not:

* **position** (x_i, y_i): the wheel joint's origin, composed with every joint origin (xyz + rpy,
  at joint position zero) on the chain from the wheel up to the base link;
* **drive direction** α_i: the joint ``axis`` (the wheel's spin axis) turned into the base frame.
  Spinning positively about a (right-hand rule) with the contact point below the centre rolls
  the wheel along d = a × ẑ, so α_i = atan2(d_y, d_x) and positive joint velocity is positive
  wheel spin u_i;
* **radius** r_i: the wheel link's ``<collision>`` cylinder (or a sphere centred on the link, as
  in the gz_ros2_control mecanum demo), unless given;
* **roller angle** β_i: *not in URDF* (simulators fake it with friction tags), so it is given:
  ``beta=`` (one value or one per wheel, radians) or ``mecanum=True`` for the usual X pattern of
  the paper's Table I (β = −45° where x·y > 0, i.e. front-left and rear-right; +45° where
  x·y < 0), which needs wheels that drive along the body x axis.

The file is data and never runs code: it is read after a size check and a document with a
DOCTYPE or entity declaration is refused before parsing (no entity expansion, no external
entities; :mod:`omnikin.interop.safe_xml`).  Only a file whose name says it is xacro
(``.xacro``, ``.urdf.xacro``; for text, ``xacro=True``) is expanded, by omnikin's own whitelist
expander (:mod:`omnikin.interop.xacro`: properties, arithmetic, args, macros, if/unless; never
``$(eval)``, the environment or Python); a ``.urdf`` file is never expanded, so ``${...}`` in it
is plain text.  ``<xacro:include>`` is followed only with ``trust=True`` and only inside the
file's folder.

>>> text = '''<robot name="tri">
...   <link name="base_link"/>
...   <joint name="j1" type="continuous"><parent link="base_link"/><child link="w1"/>
...     <origin xyz="0.2 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/></joint>
...   <link name="w1"><collision><geometry><cylinder radius="0.03" length="0.02"/></geometry>
...   </collision></link>
...   <joint name="j2" type="continuous"><parent link="base_link"/><child link="w2"/>
...     <origin xyz="-0.1 0.17320508075688773 0" rpy="0 0 2.0943951023931957"/>
...     <axis xyz="1 0 0"/></joint>
...   <link name="w2"/>
...   <joint name="j3" type="continuous"><parent link="base_link"/><child link="w3"/>
...     <origin xyz="-0.1 -0.17320508075688773 0" rpy="0 0 -2.0943951023931957"/>
...     <axis xyz="1 0 0"/></joint>
...   <link name="w3"/>
... </robot>'''
>>> robot = robot_from_urdf(text, wheels=["j1", "j2", "j3"], beta=0.0, radius=0.03)
>>> [round(w.alpha_deg, 9) for w in robot.wheels]      # axis radial: α = θ − 90°
[-90.0, 30.0, 150.0]
"""

from __future__ import annotations

import math
import os
import re
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import ConfigError, GeometryError, OmnikinWarning
from ..kinematics.robot import Robot
from ..kinematics.wheel import Wheel
from .safe_xml import MAX_XML_ELEMENTS, parse_xml
from .xacro import XACRO_NS, expand_xacro, is_xacro_path

__all__ = [
    "MAX_URDF_BYTES",
    "MAX_URDF_ELEMENTS",
    "UrdfWheel",
    "UrdfImport",
    "read_urdf",
    "robot_from_urdf",
    "wheel_joint_names",
    "UrdfSwerveImport",
    "swerve_from_urdf",
]

#: URDF (and xacro) files larger than this are refused before parsing.
MAX_URDF_BYTES = 5_000_000
#: Most XML elements accepted in one document.
MAX_URDF_ELEMENTS = MAX_XML_ELEMENTS
#: Largest |coordinate| [m] of a joint origin or axis component accepted.
MAX_URDF_COORDINATE = 1e3
#: Largest |angle| [rad] of a joint origin's roll, pitch or yaw accepted (about 160 turns).
MAX_URDF_ANGLE = 1e3
#: A spin axis may tilt out of the floor plane by at most this angle (approximate rpy values such
#: as 1.5708 tilt it by a few micro-radians; a wheel whose axis points up cannot roll).
MAX_AXIS_TILT_DEG = 1.0
#: Wheels closer than this to an axis of the base frame have no quadrant (``mecanum=True``).
QUADRANT_TOLERANCE = 1e-9

_SUBSTITUTION = re.compile(r"\$[{(]")
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_WHEEL_JOINT_TYPES = ("continuous", "revolute")


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


@dataclass(frozen=True)
class UrdfWheel:
    """One wheel joint as read from the URDF, in the base frame.

    ``position`` is (x, y, z) [m] of the joint origin, ``axis`` the unit spin axis, ``alpha`` the
    drive direction [rad], ``radius`` [m] and where it came from (``"collision cylinder"``,
    ``"collision sphere"`` or ``"given"``), ``beta`` the roller angle [rad] that was given,
    ``friction_beta`` the one a ``<gazebo>`` friction tag implies (mu2 = 0 across ``fdir1``), if
    the file has one for the wheel's link (a mismatch with ``beta`` warns).
    """

    joint: str
    link: str
    position: tuple[float, float, float]
    axis: tuple[float, float, float]
    alpha: float
    beta: float
    radius: float
    radius_source: str
    friction_beta: float | None = None


@dataclass(frozen=True)
class UrdfImport:
    """What :func:`read_urdf` read: the robot, the wheels in the order given, the base link, how
    β was chosen (``beta_source``), whether xacro expanded the file, and the robot's name."""

    robot: Robot
    wheels: tuple[UrdfWheel, ...]
    base_link: str
    beta_source: str
    source: str
    xacro: bool

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(w.joint for w in self.wheels)


# ------------------------------------------------------------------------------------ reading
def _read_source(path_or_text, max_bytes: int) -> tuple[str, str, Path | None]:
    """(text, source name, path or None).  Text is anything that starts with '<'."""
    if isinstance(path_or_text, (bytes, bytearray)):
        raw, source, path = bytes(path_or_text), "<urdf>", None
    elif isinstance(path_or_text, str) and path_or_text.lstrip("\ufeff \t\r\n").startswith("<"):
        raw, source, path = path_or_text.encode("utf-8", "surrogatepass"), "<urdf>", None
    elif isinstance(path_or_text, (str, os.PathLike)):
        path = Path(path_or_text)
        source = str(path)
        try:
            if not path.is_file():
                raise ConfigError(
                    f"{source}: not a regular file" if path.exists() else f"{source}: no such file"
                )
            size = path.stat().st_size
            if size > max_bytes:
                raise ConfigError(
                    f"{source}: file is {size} bytes; the limit for a URDF file "
                    f"is {max_bytes} bytes"
                )
            with path.open("rb") as fh:
                raw = fh.read(max_bytes + 1)
        except OSError as exc:
            raise ConfigError(f"{source}: cannot read: {exc.strerror or exc}") from None
    else:
        raise ConfigError(
            f"path_or_text = {_shown(path_or_text)}: expected a file name or URDF text"
        )
    if len(raw) > max_bytes:
        raise ConfigError(
            f"{source}: {len(raw)} bytes; the limit for a URDF file is {max_bytes} bytes"
        )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            f"{source}: not UTF-8 text (invalid byte at offset {exc.start})"
        ) from None
    return text, source, path


def _xacro_elements(root: ET.Element) -> bool:
    return any(
        isinstance(el.tag, str) and el.tag.startswith("{" + XACRO_NS + "}") for el in root.iter()
    )


# ------------------------------------------------------------------------------------ geometry
def _floats(
    text,
    n: int,
    what: str,
    source: str,
    *,
    limit: float = MAX_URDF_COORDINATE,
    unit: str = "m",
    unexpanded: bool = False,
) -> np.ndarray:
    """``n`` finite numbers of at most ``limit`` in magnitude (decimal literals only: no ``inf``,
    ``nan``, ``1_000``); a ``${...}`` left in a file that was not expanded gets a hint."""
    parts = (text or "").split()
    if len(parts) != n or not all(_NUMBER.fullmatch(p) for p in parts):
        hint = ""
        if unexpanded and text and _SUBSTITUTION.search(text):
            hint = (
                "; this is a URDF file and xacro is not expanded in it (rename it .xacro or "
                ".urdf.xacro if it is meant as xacro)"
            )
        raise ConfigError(
            f"{source}: {what} = {_shown(text)}: expected {n} finite "
            f"number{'s' if n > 1 else ''}{hint}"
        )
    values = np.array([float(p) for p in parts])
    if not np.all(np.isfinite(values)) or np.any(np.abs(values) > limit):
        raise ConfigError(
            f"{source}: {what} = {_shown(text)}: expected {n} finite "
            f"number{'s' if n > 1 else ''} of at most {limit:g}{' ' + unit if unit else ''} "
            f"in magnitude"
        )
    return values


def _rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw: R = Rz(yaw)·Ry(pitch)·Rx(roll)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def _origin(el: ET.Element, what: str, source: str, unexpanded: bool = False) -> np.ndarray:
    """The 4×4 transform of an ``<origin>`` child (identity when absent)."""
    t = np.eye(4)
    origin = el.find("origin")
    if origin is None:
        return t
    xyz = _floats(
        origin.get("xyz", "0 0 0"), 3, f"{what} origin xyz", source, unexpanded=unexpanded
    )
    rpy = _floats(
        origin.get("rpy", "0 0 0"),
        3,
        f"{what} origin rpy",
        source,
        limit=MAX_URDF_ANGLE,
        unit="rad",
        unexpanded=unexpanded,
    )
    t[:3, :3] = _rpy_matrix(*rpy)
    t[:3, 3] = xyz
    return t


class _Tree:
    """Links and joints of one ``<robot>``, indexed by name."""

    def __init__(self, root: ET.Element, source: str, unexpanded: bool = False) -> None:
        if root.tag != "robot":
            raise ConfigError(
                f"{source}: the root element is <{_tag(root.tag)}>; a URDF file's is <robot>"
            )
        self.source = source
        self.unexpanded = unexpanded  # a URDF file: ${...} in it is text (for messages)
        self.name = root.get("name")
        self.links: dict[str, ET.Element] = {}
        self.joints: dict[str, ET.Element] = {}
        self.parent_joint: dict[str, str] = {}  # child link -> joint
        self.ends: dict[str, tuple[str, str]] = {}  # joint -> (parent link, child link)
        self.gazebo = root.findall("gazebo")
        for el in root.findall("link"):
            name = self._name(el, "link")
            if name in self.links:
                raise ConfigError(f"{source}: link {name!r} is defined twice")
            self.links[name] = el
        for el in root.findall("joint"):
            name = self._name(el, "joint")
            if name in self.joints:
                raise ConfigError(f"{source}: joint {name!r} is defined twice")
            ends = []
            for end in ("parent", "child"):
                node = el.find(end)
                link = None if node is None else node.get("link")
                if not link:
                    raise ConfigError(f"{source}: joint {name!r} has no <{end} link=...>")
                ends.append(link)
            parent, child = ends
            if child in self.parent_joint:
                raise ConfigError(
                    f"{source}: link {child!r} is the child of two joints "
                    f"({self.parent_joint[child]!r} and {name!r})"
                )
            self.joints[name] = el
            self.parent_joint[child] = name
            self.ends[name] = (parent, child)
        if not self.links:
            raise ConfigError(f"{source}: no <link> elements: not a URDF robot")
        for name, links in self.ends.items():
            for end, link in zip(("parent", "child"), links):
                if link not in self.links:
                    raise ConfigError(
                        f"{source}: joint {name!r}: its {end} link {link!r} is "
                        f"not defined (no <link name={link!r}>)"
                    )

    def origin(self, el: ET.Element, what: str) -> np.ndarray:
        return _origin(el, what, self.source, self.unexpanded)

    def _name(self, el: ET.Element, kind: str) -> str:
        name = el.get("name")
        if not name or not name.isprintable() or len(name) > 200:
            raise ConfigError(f"{self.source}: a <{kind}> without a usable name ({_shown(name)})")
        return name

    def roots(self) -> list[str]:
        return [n for n in self.links if n not in self.parent_joint]

    def base(self, base_link: str | None) -> str:
        if base_link is not None:
            if base_link not in self.links:
                raise ConfigError(
                    f"{self.source}: base link {base_link!r} not found (links: "
                    f"{_listing(self.links)})"
                )
            return base_link
        if "base_link" in self.links:
            return "base_link"
        roots = self.roots()
        if len(roots) != 1:
            raise ConfigError(
                f"{self.source}: no link named 'base_link' and {len(roots)} root "
                f"links ({_listing(roots)}); name the base link"
            )
        return roots[0]

    def wheel_joints(self) -> list[str]:
        return [n for n, el in self.joints.items() if el.get("type") in _WHEEL_JOINT_TYPES]

    def chain_transform(self, joint: str, base: str) -> np.ndarray:
        """Base-frame transform of ``joint``'s frame (joint positions zero)."""
        source = self.source
        t = self.origin(self.joints[joint], f"joint {joint!r}")
        link = self.ends[joint][0]
        seen = {joint}
        while link != base:
            up = self.parent_joint.get(link)
            if up is None:
                raise ConfigError(
                    f"{source}: joint {joint!r} is not connected to the base link "
                    f"{base!r} (its chain of parents ends at link {link!r})"
                )
            if up in seen:
                raise ConfigError(f"{source}: the joints above {joint!r} form a loop")
            seen.add(up)
            t = self.origin(self.joints[up], f"joint {up!r}") @ t
            link = self.ends[up][0]
        return t


def _tag(tag) -> str:
    return tag.rsplit("}", 1)[-1] if isinstance(tag, str) else "?"


def _listing(names, limit: int = 12) -> str:
    names = list(names)
    shown = ", ".join(names[:limit])
    return shown + (f", … ({len(names)} in all)" if len(names) > limit else "") if names else "none"


def _collision_radius(tree: _Tree, link: str) -> tuple[float, str] | None:
    el = tree.links.get(link)
    if el is None:
        raise ConfigError(f"{tree.source}: link {link!r} is a joint's child but is not defined")
    spheres = []
    for col in el.findall("collision"):
        geom = col.find("geometry")
        if geom is None:
            continue
        cyl = geom.find("cylinder")
        if cyl is not None:
            r = _floats(
                cyl.get("radius"),
                1,
                f"link {link!r} collision cylinder radius",
                tree.source,
                unexpanded=tree.unexpanded,
            )[0]
            return float(r), "collision cylinder"
        sph = geom.find("sphere")
        if sph is not None:
            offset = tree.origin(col, f"link {link!r} collision")[:3, 3]
            if np.all(np.abs(offset) < 1e-9):  # a sphere on the axis (not a roller)
                r = _floats(
                    sph.get("radius"),
                    1,
                    f"link {link!r} collision sphere radius",
                    tree.source,
                    unexpanded=tree.unexpanded,
                )[0]
                spheres.append(float(r))
    return (spheres[0], "collision sphere") if spheres else None


def _per_wheel(value, n: int, name: str, source: str) -> list:
    if np.ndim(value) == 0:
        return [value] * n
    values = list(value)
    if len(values) != n:
        raise ConfigError(
            f"{source}: {name} has {len(values)} values for {n} wheels: give one "
            f"for all or one per wheel, in the order of the wheel joints"
        )
    return values


def _number(value, name: str, source: str, *, positive: bool = False) -> float:
    if isinstance(value, (bool, str, bytes)):
        raise ConfigError(f"{source}: {name} = {_shown(value)}: must be a number")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ConfigError(f"{source}: {name} = {_shown(value)}: must be a number") from None
    if not math.isfinite(v) or (positive and v <= 0):
        raise ConfigError(
            f"{source}: {name} = {_shown(value)}: must be a finite number"
            f"{' > 0' if positive else ''}"
        )
    return v


def _read_wheel(tree: _Tree, joint: str, base: str, radius: float | None) -> UrdfWheel:
    """One wheel joint in the base frame (beta still to be chosen: 0 here)."""
    source = tree.source
    el = tree.joints.get(joint)
    if el is None:
        raise ConfigError(
            f"{source}: joint {joint!r} not found (wheel-like joints in the "
            f"file: {_listing(tree.wheel_joints())})"
        )
    kind = el.get("type")
    if kind not in _WHEEL_JOINT_TYPES:
        raise ConfigError(
            f"{source}: joint {joint!r} is of type {_shown(kind)}; a wheel "
            f"joint is continuous or revolute"
        )
    t = tree.chain_transform(joint, base)
    axis_el = el.find("axis")
    axis = _floats(
        "1 0 0" if axis_el is None else axis_el.get("xyz", "1 0 0"),
        3,
        f"joint {joint!r} axis xyz",
        source,
        unit="",
        unexpanded=tree.unexpanded,
    )
    norm = float(np.linalg.norm(axis))
    if norm == 0.0:
        raise ConfigError(f"{source}: joint {joint!r} axis is the zero vector")
    a = t[:3, :3] @ (axis / norm)
    tilt = math.degrees(math.asin(min(1.0, abs(float(a[2])))))
    if tilt > MAX_AXIS_TILT_DEG:
        raise ConfigError(
            f"{source}: joint {joint!r}: its spin axis in {base!r} is "
            f"({a[0]:.4g}, {a[1]:.4g}, {a[2]:.4g}), {tilt:.3g} deg out of the "
            f"floor plane (at most {MAX_AXIS_TILT_DEG:g}): not a wheel that "
            f"rolls on the floor"
        )
    alpha = math.atan2(-float(a[0]), float(a[1])) + 0.0  # d = a × ẑ = (a_y, −a_x, 0)
    child = tree.ends[joint][1]
    if radius is not None:
        r, r_source = radius, "given"
    else:
        found = _collision_radius(tree, child)
        if found is None:
            raise ConfigError(
                f"{source}: joint {joint!r}: its link {child!r} has no "
                f"collision cylinder or centred sphere to take the wheel "
                f"radius from; give the radius"
            )
        r, r_source = found
    px, py, pz = (float(c) + 0.0 for c in t[:3, 3])
    ax, ay, az = (float(c) for c in a)
    return UrdfWheel(
        joint,
        child,
        (px, py, pz),
        (ax, ay, az),
        alpha,
        0.0,
        r,
        r_source,
        _friction_beta(tree, child, t[:3, :3], alpha, base),
    )


def _friction_beta(
    tree: _Tree, link: str, rotation: np.ndarray, alpha: float, base: str
) -> float | None:
    """The roller angle a simulator's friction implies: a ``<gazebo reference=link>`` with no grip
    across ``fdir1`` (mu2 = 0) slides along the horizontal perpendicular of fdir1.  ``fdir1`` is in
    the wheel link's frame unless ``expressed_in`` names another link."""
    gazebo = next((g for g in tree.gazebo if g.get("reference") == link), None)
    if gazebo is None:
        return None
    mu2 = next(gazebo.iter("mu2"), None)
    fdir = next(gazebo.iter("fdir1"), None)
    if mu2 is None or fdir is None:
        return None
    try:
        if abs(float(mu2.text or "")) > 1e-9:  # an empty <mu2/> is no number either
            return None
        g = np.array([float(v) for v in (fdir.text or "").split()])
    except ValueError:
        return None
    if g.shape != (3,) or not np.all(np.isfinite(g)) or np.any(np.abs(g) > MAX_URDF_COORDINATE):
        return None
    frame = next((v for k, v in fdir.attrib.items() if k.endswith("expressed_in")), None)
    if frame is None:
        g = rotation @ g
    elif frame != base:
        up = tree.parent_joint.get(frame)
        if up is None:
            return None
        g = tree.chain_transform(up, base)[:3, :3] @ g
    if math.hypot(g[0], g[1]) < 1e-9:
        return None
    slide = math.atan2(g[0], -g[1])  # the horizontal perpendicular (−g_y, g_x)
    beta = math.remainder(slide - alpha - math.pi / 2, math.pi)
    return None if abs(abs(beta) - math.pi / 2) < math.radians(1.0) else beta + 0.0


def _x_pattern(wheels, source: str, base: str) -> list[float]:
    """β of the usual mecanum X pattern (Table I) for wheels driving along ±x."""
    betas = []
    for w in wheels:
        x, y, _ = w.position
        if abs(math.sin(w.alpha)) > 1e-6:
            raise ConfigError(
                f"{source}: joint {w.joint!r} drives at alpha = "
                f"{math.degrees(w.alpha):.6g} deg; the mecanum X pattern needs "
                f"wheels that drive along the body x axis (give beta per "
                f"wheel instead)"
            )
        if abs(x) < QUADRANT_TOLERANCE or abs(y) < QUADRANT_TOLERANCE:
            raise ConfigError(
                f"{source}: joint {w.joint!r} sits on an axis of {base!r} "
                f"(x = {x:.6g}, y = {y:.6g}): no quadrant for the mecanum X "
                f"pattern (give beta per wheel instead)"
            )
        betas.append(-math.pi / 4 if x * y > 0 else math.pi / 4)
    return betas


def _load_tree(
    path_or_text, max_bytes: int, xacro: bool | None = None, trust: bool = False, xacro_args=None
) -> tuple[_Tree, bool]:
    """The parsed robot tree, and whether it was expanded as xacro: a file named ``.xacro`` is
    (or text with ``xacro=True``); anything else is URDF and never expanded."""
    text, source, path = _read_source(path_or_text, max_bytes)
    root = parse_xml(text, source, MAX_URDF_ELEMENTS)
    expanded = (path is not None and is_xacro_path(path)) if xacro is None else bool(xacro)
    if expanded:
        root = expand_xacro(root, source, path, trust=trust, args=xacro_args, max_chars=max_bytes)
    else:
        if xacro_args:
            raise ConfigError(
                f"{source}: xacro arguments given, but the file is not expanded "
                f"as xacro (its name does not end in .xacro)"
            )
        if _xacro_elements(root):
            how = "name it .xacro or .urdf.xacro" if path is not None else "pass xacro=True"
            raise ConfigError(
                f"{source}: has <xacro:...> elements, but it is a URDF file and "
                f"xacro is not expanded in it ({how} if it is meant as xacro)"
            )
    return _Tree(root, source, unexpanded=not expanded), expanded


def wheel_joint_names(
    path_or_text,
    *,
    max_bytes: int = MAX_URDF_BYTES,
    xacro: bool | None = None,
    trust: bool = False,
    xacro_args=None,
) -> list[str]:
    """The ``continuous`` and ``revolute`` joints of a URDF (or xacro) file, in file order: the
    candidates for ``read_urdf(..., wheels=...)`` (the keywords as there)."""
    return _load_tree(path_or_text, max_bytes, xacro, trust, xacro_args)[0].wheel_joints()


def read_urdf(
    path_or_text,
    wheels,
    *,
    beta=None,
    mecanum: bool = False,
    radius=None,
    base_link: str | None = None,
    name: str | None = None,
    max_bytes: int = MAX_URDF_BYTES,
    xacro: bool | None = None,
    trust: bool = False,
    xacro_args=None,
) -> UrdfImport:
    """Read the wheels of a URDF (or xacro) robot; see the module docstring.

    Parameters
    ----------
    path_or_text : str, os.PathLike or bytes
        A file name, or the XML text itself (anything that starts with ``<``).
    wheels : sequence of str
        The wheel joints (``continuous`` or ``revolute``), in the order the robot's wheels
        W1..Wn take.
    beta : float or sequence of float, optional
        Roller angle β [rad]: one for every wheel or one per wheel (0 for omni wheels).
    mecanum : bool
        Use the X pattern (β = −45° at x·y > 0, +45° at x·y < 0) instead of ``beta``.
    radius : float or sequence of float, optional
        Wheel radius [m]; default: each wheel link's collision cylinder (or centred sphere).
    base_link : str, optional
        The body frame's link; default ``base_link``, else the tree's only root link.
    name : str, optional
        Name of the robot; default the URDF's ``<robot name>``.
    max_bytes : int
        Size limit of the file (and of the xacro expansion, checked while it is made).
    xacro : bool, optional
        Expand as xacro; default: only a file whose name ends in ``.xacro`` (text: never).
        A ``.urdf`` file is never expanded: ``${...}`` in it is plain text.
    trust : bool
        Follow ``<xacro:include>`` of files inside the top file's folder (default: refused).
        Even trusted, ``$(eval)``, ``$(env)``, ``$(optenv)``, ``load_yaml`` and includes
        outside the folder are refused.
    xacro_args : mapping of str to str, optional
        Values of the file's ``<xacro:arg>`` arguments (over their defaults).

    Returns
    -------
    UrdfImport

    Raises
    ------
    ConfigError
        A file that is too large, not UTF-8, not well-formed, holds a DOCTYPE or entity, a
        xacro construct that is refused or a xacro bound reached (:mod:`omnikin.interop.xacro`),
        lacks a joint or a link a joint names, has a joint not connected to the base link, a
        number that is not finite or absurdly large, a spin axis that is not horizontal, or no
        radius for a wheel — the message names the file and the joint or element.
    GeometryError
        Wheels that do not make an omnidirectional robot.
    """
    tree, expanded = _load_tree(path_or_text, max_bytes, xacro, trust, xacro_args)
    source = tree.source
    try:
        joints = None if isinstance(wheels, (str, bytes)) else list(wheels)
    except TypeError:
        joints = None
    if joints is None or not all(isinstance(j, str) for j in joints):
        raise ConfigError(f"{source}: wheels = {_shown(wheels)}: expected a list of joint names")
    if len(joints) < 3:
        raise ConfigError(f"{source}: {len(joints)} wheel joints given; a robot needs at least 3")
    if len(set(joints)) != len(joints):
        raise ConfigError(f"{source}: a wheel joint is listed twice in {_shown(joints)}")
    if mecanum and beta is not None:
        raise ConfigError(f"{source}: give beta or mecanum=True, not both")
    if not mecanum and beta is None:
        raise ConfigError(
            f"{source}: the roller angle beta is not in URDF: give beta (0 for "
            f"omni wheels, one value or one per wheel) or mecanum=True"
        )
    base = tree.base(base_link)
    n = len(joints)
    radii = (
        [None] * n
        if radius is None
        else [
            _number(r, "radius", source, positive=True)
            for r in _per_wheel(radius, n, "radius", source)
        ]
    )
    betas = (
        None
        if mecanum
        else [_number(b, "beta", source) for b in _per_wheel(beta, n, "beta", source)]
    )

    read = [_read_wheel(tree, joint, base, radii[i]) for i, joint in enumerate(joints)]
    if betas is None:  # mecanum
        betas = _x_pattern(read, source, base)
        beta_source = "the mecanum X pattern (beta = -45 deg where x*y > 0, +45 deg where x*y < 0)"
    else:
        beta_source = "given"
    urdf_wheels, built, mismatched = [], [], []
    for w, b in zip(read, betas):
        try:
            built.append(Wheel(w.position[0], w.position[1], w.alpha, b, w.radius))
        except GeometryError as exc:
            raise GeometryError(f"{source}: joint {w.joint!r}: {exc}") from None
        urdf_wheels.append(replace(w, beta=b))
        if w.friction_beta is not None and abs(
            math.remainder(b - w.friction_beta, math.pi)
        ) > math.radians(0.5):
            mismatched.append(
                f"{w.joint} (beta {math.degrees(b):.6g} deg, friction "
                f"{math.degrees(w.friction_beta):.6g} deg)"
            )
    if mismatched:
        warnings.warn(
            f"{source}: the <gazebo> friction of the wheels (no grip across fdir1) "
            f"lets their rollers slide at another angle than the beta given: "
            f"{', '.join(mismatched)}; are the rollers the wrong way round?",
            OmnikinWarning,
            stacklevel=2,
        )
    robot_name = name if name is not None else tree.name
    if robot_name is not None and (not robot_name.isprintable() or len(robot_name) > 200):
        robot_name = None
    try:
        robot = Robot(built, name=robot_name)
    except GeometryError as exc:
        raise GeometryError(f"{source}: wheels {', '.join(joints)}: {exc}") from None
    return UrdfImport(
        robot=robot,
        wheels=tuple(urdf_wheels),
        base_link=base,
        beta_source=beta_source,
        source=source,
        xacro=expanded,
    )


def robot_from_urdf(
    path_or_text,
    wheels,
    *,
    beta=None,
    mecanum: bool = False,
    radius=None,
    base_link: str | None = None,
    name: str | None = None,
    xacro: bool | None = None,
    trust: bool = False,
    xacro_args=None,
) -> Robot:
    """The :class:`~omnikin.Robot` of a URDF (or xacro) file; :func:`read_urdf` with only the
    robot returned.

    Parameters
    ----------
    path_or_text, wheels, beta, mecanum, radius, base_link, name, xacro, trust, xacro_args
        As for :func:`read_urdf`: the file (or its text), the wheel joints in the robot's
        order, the roller angles (URDF has none) or ``mecanum=True``, and the xacro options.

    Returns
    -------
    Robot

    Raises
    ------
    ConfigError
        As :func:`read_urdf`.

    Examples
    --------
    >>> from pathlib import Path
    >>> demo = Path(__file__).resolve().parents[3] / "tests" / "data" / "urdf" / "mecanum_demo.urdf"
    >>> joints = ["front_left_wheel_joint", "rear_left_wheel_joint", "rear_right_wheel_joint",
    ...           "front_right_wheel_joint"]
    >>> robot_from_urdf(demo, joints, mecanum=True).n_wheels if demo.exists() else 4
    4"""
    return read_urdf(
        path_or_text,
        wheels,
        beta=beta,
        mecanum=mecanum,
        radius=radius,
        base_link=base_link,
        name=name,
        xacro=xacro,
        trust=trust,
        xacro_args=xacro_args,
    ).robot


# ----------------------------------------------------------------------------- swerve robots
@dataclass(frozen=True)
class UrdfSwerveImport:
    """A swerve robot read from URDF: ``robot`` and, per module (the order of ``drive_joints``),
    the steering joint above the drive joint, and how a steering joint position q [rad] maps to
    omnikin's module angle: a = ``angle_offset[i]`` + ``steer_sign[i]``·q (the drive direction at
    q = 0, and −1 where the steering axis points down)."""

    robot: object
    drive_joints: tuple[str, ...]
    steer_joints: tuple[str, ...]
    angle_offset: tuple[float, ...]
    steer_sign: tuple[int, ...]
    base_link: str
    source: str


def swerve_from_urdf(
    path_or_text,
    drive_joints,
    *,
    radius=None,
    base_link: str | None = None,
    name: str | None = None,
    max_bytes: int = MAX_URDF_BYTES,
    xacro: bool | None = None,
    trust: bool = False,
    xacro_args=None,
) -> UrdfSwerveImport:
    """Read a swerve robot: each drive joint (horizontal spin axis) hangs from a steering joint
    (``continuous`` or ``revolute`` about a vertical axis through the same point: no castor).

    The module's position is the drive joint's origin in the base frame; the radius its link's
    collision cylinder or centred sphere (or ``radius``); the steering rate limit the steering
    joint's ``<limit velocity>`` when given.  ``xacro``, ``trust`` and ``xacro_args`` as for
    :func:`read_urdf` (a ``.xacro`` file is expanded by omnikin's whitelist expander).

    Raises
    ------
    ConfigError
        Naming the file and the joint: a drive joint without a steering joint above it, a
        steering axis that is not vertical, a steering axis that misses the wheel (a castor
        offset, not modelled), fewer than two modules, and the errors of :func:`read_urdf`.
    GeometryError
        Two modules at one place.
    """
    from ..kinematics.swerve import SwerveModule, SwerveRobot

    tree, _ = _load_tree(path_or_text, max_bytes, xacro, trust, xacro_args)
    source = tree.source
    joints = None if isinstance(drive_joints, (str, bytes)) else list(drive_joints)
    if joints is None or not all(isinstance(j, str) for j in joints):
        raise ConfigError(
            f"{source}: drive_joints = {_shown(drive_joints)}: expected a list of joint names"
        )
    if len(joints) < 2:
        raise ConfigError(
            f"{source}: {len(joints)} drive joints given; a swerve robot needs at least 2 modules"
        )
    base = tree.base(base_link)
    n = len(joints)
    radii = (
        [None] * n
        if radius is None
        else [
            _number(r, "radius", source, positive=True)
            for r in _per_wheel(radius, n, "radius", source)
        ]
    )
    modules, steers, offsets, signs = [], [], [], []
    for joint, r in zip(joints, radii):
        wheel = _read_wheel(tree, joint, base, r)
        parent = tree.ends[joint][0]
        steer = tree.parent_joint.get(parent)
        if steer is None or tree.joints[steer].get("type") not in _WHEEL_JOINT_TYPES:
            raise ConfigError(
                f"{source}: drive joint {joint!r}: no steering joint above it (its "
                f"parent link {parent!r} is not moved by a continuous or revolute "
                f"joint)"
            )
        t = tree.chain_transform(steer, base)
        axis_el = tree.joints[steer].find("axis")
        axis = _floats(
            "1 0 0" if axis_el is None else axis_el.get("xyz", "1 0 0"),
            3,
            f"joint {steer!r} axis xyz",
            source,
        )
        a = t[:3, :3] @ (axis / max(float(np.linalg.norm(axis)), 1e-300))
        if abs(float(a[2])) < math.cos(math.radians(MAX_AXIS_TILT_DEG)):
            raise ConfigError(
                f"{source}: steering joint {steer!r}: its axis in {base!r} is "
                f"({a[0]:.4g}, {a[1]:.4g}, {a[2]:.4g}), not vertical"
            )
        offset = math.hypot(wheel.position[0] - t[0, 3], wheel.position[1] - t[1, 3])
        if offset > 1e-6:
            raise ConfigError(
                f"{source}: steering joint {steer!r}: its axis passes {offset:.4g} m "
                f"from drive joint {joint!r} (a castor offset, which omnikin's "
                f"swerve model does not include)"
            )
        limit = tree.joints[steer].find("limit")
        rate = None
        if limit is not None and limit.get("velocity") is not None:
            rate = float(
                _floats(limit.get("velocity"), 1, f"joint {steer!r} limit velocity", source)[0]
            )
            if rate <= 0:
                raise ConfigError(
                    f"{source}: joint {steer!r} limit velocity = {rate:g}: must "
                    f"be > 0 (the steering rate limit, rad/s)"
                )
        modules.append(SwerveModule(wheel.position[0], wheel.position[1], wheel.radius, rate))
        steers.append(steer)
        offsets.append(float(wheel.alpha))
        signs.append(1 if a[2] > 0 else -1)
    robot_name = name if name is not None else tree.name
    if robot_name is not None and (not robot_name.isprintable() or len(robot_name) > 200):
        robot_name = None
    try:
        robot = SwerveRobot(modules, name=robot_name)
    except GeometryError as exc:
        raise GeometryError(f"{source}: drive joints {', '.join(joints)}: {exc}") from None
    return UrdfSwerveImport(
        robot, tuple(joints), tuple(steers), tuple(offsets), tuple(signs), base, source
    )
