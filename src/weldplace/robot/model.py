"""Robot description: modified DH parameters, joint stiffness and limits, tool transform.

A robot is data. It is read from a TOML file (the built-in ``fsw-heavy`` is such a file
inside the package) and held in SI units and radians.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from weldplace.errors import RobotFileError
from weldplace.files import read_text
from weldplace.geometry import homogeneous, rot_abc

BUILTIN_ROBOTS = ("fsw-heavy",)
DEFAULT_ROBOT = "fsw-heavy"

_LENGTH_UNITS = {"mm": 1e-3, "m": 1.0}
_TOP_KEYS = {"name", "description", "length_unit", "joint", "tool"}
_JOINT_KEYS = {"alpha", "a", "d", "offset", "stiffness", "limits"}
_JOINT_REQUIRED = {"alpha", "a", "d", "stiffness", "limits"}
_TOOL_KEYS = {"translation", "rotation"}
#: Joint stiffness a file may declare [N·m/rad]: beyond it L_e under- or overflows.
STIFFNESS_RANGE = (1e2, 1e12)
#: Longest link or tool offset a file may declare [m].
MAX_LENGTH_M = 100.0
#: Joint limits beyond two turns either way mean a unit mistake [°].
MAX_LIMIT_DEG = 720.0


@dataclass(frozen=True, eq=False)
class Robot:
    """A six-joint revolute serial robot in modified DH form (Eq. 1), SI units.

    Attributes
    ----------
    name : str
    alpha, a : (6,) [rad], [m]
        Twist ``alpha_{i-1}`` and length ``a_{i-1}`` of the link before joint i.
    d, offset : (6,) [m], [rad]
        Link offset and joint-angle offset of joint i (``theta_i = q_i + offset_i``).
    stiffness : (6,) [N·m/rad]
        Joint stiffness ``K_theta`` (Eq. 4).
    qlim : (6, 2) [rad]
        Lower and upper joint limits.
    tool : (4, 4)
        Tool (TCP) pose in frame 6 [m].
    source : str
        Where the description came from (file path or built-in name).
    """

    name: str
    alpha: np.ndarray
    a: np.ndarray
    d: np.ndarray
    offset: np.ndarray
    stiffness: np.ndarray
    qlim: np.ndarray
    tool: np.ndarray
    source: str = ""
    description: str = field(default="")

    def __post_init__(self) -> None:
        for name in ("alpha", "a", "d", "offset", "stiffness", "qlim", "tool"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def with_stiffness(self, stiffness: np.ndarray) -> Robot:
        """A copy of this robot with other joint stiffnesses [N·m/rad]."""
        return Robot(
            self.name,
            self.alpha,
            self.a,
            self.d,
            self.offset,
            np.asarray(stiffness),
            self.qlim,
            self.tool,
            self.source,
            self.description,
        )

    def fkine(self, q: np.ndarray) -> np.ndarray:
        """TCP pose ``(..., 4, 4)`` for joint angles ``q : (..., 6)`` [rad] (Eq. 2)."""
        from weldplace.robot.kinematics import fkine

        return fkine(self, q)

    def jacob0(self, q: np.ndarray) -> np.ndarray:
        """Geometric Jacobian ``(..., 6, 6)`` at the TCP in the base frame (Eq. 3)."""
        from weldplace.robot.kinematics import jacob0

        return jacob0(self, q)

    def ikine_a(self, T: np.ndarray):
        """All analytic IK solutions of TCP poses ``T : (..., 4, 4)``; see `ik.ikine_a`."""
        from weldplace.robot.ik import ikine_a

        return ikine_a(self, T)


def load_robot(spec: str | Path = DEFAULT_ROBOT) -> Robot:
    """Load a built-in robot by name or a robot TOML file by path.

    Raises
    ------
    RobotFileError
        If the file is missing, not TOML, or any field is wrong; the message names
        the file and the field.
    """
    text_spec = str(spec)
    if text_spec in BUILTIN_ROBOTS:
        res = resources.files("weldplace.robot") / "data" / f"{text_spec}.toml"
        return parse_robot(res.read_text(encoding="utf-8"), source=f"built-in:{text_spec}")
    path = Path(spec)
    if not path.is_file():
        raise RobotFileError(
            f"{path}: no such robot file (built-in robots: {', '.join(BUILTIN_ROBOTS)})",
            "give a built-in name or the path of a robot TOML file",
        )
    return parse_robot(read_text(path, RobotFileError, "robot file"), source=str(path))


def parse_robot(text: str, source: str = "<string>") -> Robot:
    """Parse and validate the TOML text of a robot description."""

    def fail(where: str, what: str) -> RobotFileError:
        return RobotFileError(f"{source}: {where}: {what}")

    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise RobotFileError(f"{source}: not valid TOML: {exc}") from None

    unknown = set(doc) - _TOP_KEYS
    if unknown:
        raise fail(", ".join(sorted(unknown)), f"unknown key (allowed: {sorted(_TOP_KEYS)})")
    name = doc.get("name")
    if not isinstance(name, str) or not name:
        raise fail("name", "missing or not a string")
    unit = doc.get("length_unit", "mm")
    if not isinstance(unit, str) or unit.strip().lower() not in _LENGTH_UNITS:
        raise fail("length_unit", f"{unit!r} is not one of {sorted(_LENGTH_UNITS)}")
    scale = _LENGTH_UNITS[unit.strip().lower()]

    joints = doc.get("joint")
    if not isinstance(joints, list) or len(joints) != 6:
        n = len(joints) if isinstance(joints, list) else 0
        raise fail("joint", f"need exactly 6 [[joint]] tables, found {n}")

    cols = {k: [] for k in ("alpha", "a", "d", "offset", "stiffness")}
    qlim = []
    for i, joint in enumerate(joints, start=1):
        where = f"joint {i}"
        unknown = set(joint) - _JOINT_KEYS
        if unknown:
            raise fail(
                f"{where}.{sorted(unknown)[0]}", f"unknown key (allowed: {sorted(_JOINT_KEYS)})"
            )
        missing = _JOINT_REQUIRED - set(joint)
        if missing:
            raise fail(f"{where}.{sorted(missing)[0]}", "missing")
        for key in cols:
            cols[key].append(_number(joint.get(key, 0.0), fail, f"{where}.{key}"))
        k = cols["stiffness"][-1]
        if k <= 0.0:
            raise fail(f"{where}.stiffness", f"must be > 0 N·m/rad, got {k}")
        if not STIFFNESS_RANGE[0] <= k <= STIFFNESS_RANGE[1]:
            raise fail(
                f"{where}.stiffness",
                f"must be in [{STIFFNESS_RANGE[0]:g}, {STIFFNESS_RANGE[1]:g}] N·m/rad, got {k:g} "
                "(industrial joints: about 1e4 to 1e9)",
            )
        for key in ("a", "d"):
            if abs(cols[key][-1] * scale) > MAX_LENGTH_M:
                raise fail(f"{where}.{key}", f"longer than {MAX_LENGTH_M:g} m: check length_unit")
        for key in ("alpha", "offset"):
            if abs(cols[key][-1]) > MAX_LIMIT_DEG:
                raise fail(f"{where}.{key}", f"must lie within ±{MAX_LIMIT_DEG:g}° (degrees)")
        lim = joint["limits"]
        if not isinstance(lim, list) or len(lim) != 2:
            raise fail(f"{where}.limits", "must be [lower, upper] in degrees")
        lo = _number(lim[0], fail, f"{where}.limits[0]")
        hi = _number(lim[1], fail, f"{where}.limits[1]")
        if not lo < hi:
            raise fail(f"{where}.limits", f"lower limit {lo}° must be below upper limit {hi}°")
        if max(abs(lo), abs(hi)) > MAX_LIMIT_DEG:
            raise fail(f"{where}.limits", f"must lie within ±{MAX_LIMIT_DEG:g}°, got [{lo}, {hi}]")
        qlim.append((lo, hi))

    tool = doc.get("tool", {})
    if not isinstance(tool, dict):
        raise fail("tool", "must be a table with translation and rotation")
    unknown = set(tool) - _TOOL_KEYS
    if unknown:
        raise fail(f"tool.{sorted(unknown)[0]}", f"unknown key (allowed: {sorted(_TOOL_KEYS)})")
    trans = _vector3(tool.get("translation", [0.0, 0.0, 0.0]), fail, "tool.translation")
    if max(abs(v) for v in trans) * scale > MAX_LENGTH_M:
        raise fail("tool.translation", f"longer than {MAX_LENGTH_M:g} m: check length_unit")
    rot = _vector3(tool.get("rotation", [0.0, 0.0, 0.0]), fail, "tool.rotation")
    if max(abs(v) for v in rot) > MAX_LIMIT_DEG:
        raise fail("tool.rotation", f"must lie within ±{MAX_LIMIT_DEG:g}° (degrees)")

    deg = math.pi / 180.0
    return Robot(
        name=name,
        alpha=np.array(cols["alpha"]) * deg,
        a=np.array(cols["a"]) * scale,
        d=np.array(cols["d"]) * scale,
        offset=np.array(cols["offset"]) * deg,
        stiffness=np.array(cols["stiffness"]),
        qlim=np.array(qlim) * deg,
        tool=homogeneous(rot_abc(np.array(rot) * deg), np.array(trans) * scale),
        source=source,
        description=str(doc.get("description", "")),
    )


def _number(value, fail, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise fail(where, f"must be a number, got {value!r}")
    if not math.isfinite(value):
        raise fail(where, f"must be finite, got {value}")
    return float(value)


def _vector3(value, fail, where: str) -> list[float]:
    if not isinstance(value, list) or len(value) != 3:
        raise fail(where, "must be a list of 3 numbers")
    return [_number(v, fail, f"{where}[{k}]") for k, v in enumerate(value)]
