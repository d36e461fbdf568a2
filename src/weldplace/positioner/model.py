"""Positioner description: 1–3 revolute axes as MDH rows, limits and speeds (docs/model.md §10).

A positioner is data, read from a TOML file like a robot's (the built-in ``tilt-rotate``
is such a file inside the package) and held in SI units and radians. Its place in the
cell (``T_base``) and the fixture's pose on its last frame (``T_mount``) are settings of
a run, not of the device; `weldplace.positioner.kinematics` composes the three.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.errors import PositionerFileError
from weldplace.files import load_description, parse_description
from weldplace.robot.model import MAX_LENGTH_M, MAX_LIMIT_DEG, _number, _pose, limits_deg

BUILTIN_POSITIONERS = ("tilt-rotate",)
DEFAULT_POSITIONER = "tilt-rotate"
MAX_AXES = 3
#: Fastest axis a file may declare [°/s]: beyond it a unit mistake (rad/s, rpm).
MAX_SPEED_DEG_S = 3600.0

_TOP_KEYS = {"name", "description", "length_unit", "frame0", "axis"}
_AXIS_KEYS = {"name", "alpha", "a", "d", "offset", "limits", "max_speed"}
_AXIS_REQUIRED = {"alpha", "a", "d", "limits", "max_speed"}


def _frozen(value) -> np.ndarray:
    arr = np.array(value, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class Positioner:
    """A chain of revolute axes, SI units.

    Attributes
    ----------
    name : str
    axis_names : tuple of str
    mdh : (k, 4)
        Per axis ``alpha, a, d, offset`` [rad, m, m, rad] (Eq. 1 form).
    limits : (k, 2) [rad]
    max_speed : (k,) [rad/s]
    frame0 : (4, 4)
        Pose of the first axis' reference frame in the positioner base frame [m].
    source : str
    """

    name: str
    axis_names: tuple[str, ...]
    mdh: np.ndarray
    limits: np.ndarray
    max_speed: np.ndarray
    frame0: np.ndarray
    source: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        for key in ("mdh", "limits", "max_speed", "frame0"):
            object.__setattr__(self, key, _frozen(getattr(self, key)))
        object.__setattr__(self, "axis_names", tuple(self.axis_names))

    @property
    def n_axes(self) -> int:
        return len(self.mdh)

    def to_dict(self) -> dict:
        """The device in file units (mm, °), for results files."""
        return {
            "name": self.name,
            "source": self.source,
            "axes": [
                {
                    "name": nm,
                    "alpha_deg": math.degrees(r[0]),
                    "a_mm": 1e3 * r[1],
                    "d_mm": 1e3 * r[2],
                    "offset_deg": math.degrees(r[3]),
                    "limits_deg": np.rad2deg(lim).tolist(),
                    "max_speed_deg_s": math.degrees(v),
                }
                for nm, r, lim, v in zip(
                    self.axis_names, self.mdh, self.limits, self.max_speed, strict=True
                )
            ],
            "frame0": self.frame0.tolist(),
        }

    @classmethod
    def from_dict(cls, doc: dict) -> Positioner:
        """The device from `to_dict` (a results file's record)."""
        axes = doc["axes"]
        return cls(
            name=doc["name"],
            axis_names=[a["name"] for a in axes],
            mdh=[
                [
                    math.radians(a["alpha_deg"]),
                    1e-3 * a["a_mm"],
                    1e-3 * a["d_mm"],
                    math.radians(a["offset_deg"]),
                ]
                for a in axes
            ],
            limits=np.radians([a["limits_deg"] for a in axes]),
            max_speed=np.radians([a["max_speed_deg_s"] for a in axes]),
            frame0=doc["frame0"],
            source=doc.get("source", ""),
        )


def load_positioner(spec: str | Path = DEFAULT_POSITIONER) -> Positioner:
    """Load a built-in positioner by name or a positioner TOML file by path.

    Raises
    ------
    PositionerFileError
        If the file is missing, not TOML, or any field is wrong; the message names the
        file and the field.
    """
    return load_description(
        spec,
        BUILTIN_POSITIONERS,
        "weldplace.positioner",
        parse_positioner,
        PositionerFileError,
        "positioner",
    )


def parse_positioner(text: str, source: str = "<string>") -> Positioner:
    """Parse and validate the TOML text of a positioner description."""

    def fail(where: str, what: str) -> PositionerFileError:
        return PositionerFileError(f"{source}: {where}: {what}")

    doc, name, scale = parse_description(text, source, PositionerFileError, _TOP_KEYS)
    axes = doc.get("axis")
    if not isinstance(axes, list) or not 1 <= len(axes) <= MAX_AXES:
        n = len(axes) if isinstance(axes, list) else 0
        raise fail("axis", f"need 1 to {MAX_AXES} [[axis]] tables, found {n}")
    deg = math.pi / 180.0
    names, rows, limits, speeds = [], [], [], []
    for i, axis in enumerate(axes, start=1):
        where = f"axis {i}"
        if not isinstance(axis, dict):
            raise fail(where, "must be a table")
        unknown = set(axis) - _AXIS_KEYS
        if unknown:
            raise fail(
                f"{where}.{sorted(unknown)[0]}", f"unknown key (allowed: {sorted(_AXIS_KEYS)})"
            )
        missing = _AXIS_REQUIRED - set(axis)
        if missing:
            raise fail(f"{where}.{sorted(missing)[0]}", "missing")
        label = axis.get("name", f"axis{i}")
        if not isinstance(label, str) or not label:
            raise fail(f"{where}.name", "must be a non-empty string")
        al, a, d, off = (
            _number(axis.get(k, 0.0), fail, f"{where}.{k}") for k in ("alpha", "a", "d", "offset")
        )
        for key, v in (("a", a), ("d", d)):
            if abs(v * scale) > MAX_LENGTH_M:
                raise fail(f"{where}.{key}", f"longer than {MAX_LENGTH_M:g} m: check length_unit")
        for key, v in (("alpha", al), ("offset", off)):
            if abs(v) > MAX_LIMIT_DEG:
                raise fail(f"{where}.{key}", f"must lie within ±{MAX_LIMIT_DEG:g}° (degrees)")
        lo, hi = limits_deg(axis["limits"], fail, where)
        v = _number(axis["max_speed"], fail, f"{where}.max_speed")
        if not 0.0 < v <= MAX_SPEED_DEG_S:
            raise fail(
                f"{where}.max_speed",
                f"must be > 0 and at most {MAX_SPEED_DEG_S:g} °/s, got {v:g}",
            )
        names.append(label)
        rows.append((al * deg, a * scale, d * scale, off * deg))
        limits.append((lo * deg, hi * deg))
        speeds.append(v * deg)
    if len(set(names)) != len(names):
        raise fail("axis.name", f"axis names must differ, got {names}")
    return Positioner(
        name=name,
        axis_names=tuple(names),
        mdh=np.array(rows),
        limits=np.array(limits),
        max_speed=np.array(speeds),
        frame0=_pose(doc, "frame0", scale, fail),
        source=source,
        description=str(doc.get("description", "")),
    )
