"""Placement vector ``P_w = [x, y, z, A, B, C]`` and its bounds (docs/model.md §6)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from weldplace.errors import InputError
from weldplace.geometry import pose_xyzabc

VARIABLES = ("x", "y", "z", "A", "B", "C")
UNITS = ("m", "m", "m", "°", "°", "°")
#: Largest |value| of each placement variable (m, m, m, °, °, °): beyond, a unit mistake
#: and an overflow of the cell intrusion.
LIMITS = (1e3, 1e3, 1e3, 1e4, 1e4, 1e4)
#: decimals a placement value is shown to, by unit: 0.1 mm, 0.01°
SHOWN_DECIMALS = {"m": 4, "°": 2}


def shown(value: float, unit: str) -> str:
    """A placement value as text: 4 significant digits, no finer than `SHOWN_DECIMALS`
    (a z of 1.783e-11 m at the floor shows as 0, never as -0)."""
    return f"{round(float(value), SHOWN_DECIMALS[unit]) + 0.0:.4g}"


#: Narrowest search range of a variable (m or °): below it, fix the variable.
MIN_RANGE = 1e-9


def check_placement(P, where: str = "placement") -> None:
    """Refuse a placement vector (or bounds) that is not finite or lies beyond `LIMITS`."""
    for name, v, lim, unit in zip(VARIABLES, np.asarray(P, float), LIMITS, UNITS, strict=True):
        if not (math.isfinite(v) and abs(v) <= lim):
            raise InputError(f"{where}: {name} = {v:g} {unit} is not within ±{lim:g} {unit}")


def placement_pose(P: np.ndarray) -> np.ndarray:
    """``T_w = Trans(x, y, z) · Rz(A) · Ry(B) · Rx(C)``.

    ``P : (..., 6)`` as x, y, z [m] and A, B, C [°] → ``(..., 4, 4)``.
    """
    P = np.asarray(P, dtype=float)
    return pose_xyzabc(np.concatenate([P[..., :3], np.deg2rad(P[..., 3:])], axis=-1))


@dataclass(frozen=True)
class Bounds:
    """Box bounds on ``P_w`` [m, m, m, °, °, °]; a variable with lower == upper is fixed."""

    lower: tuple[float, ...]
    upper: tuple[float, ...]

    def __post_init__(self) -> None:
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != (6,) or hi.shape != (6,):
            raise InputError("bounds need 6 lower and 6 upper values (x y z A B C)")
        for name, a, b in zip(VARIABLES, lo, hi, strict=True):
            if not (math.isfinite(a) and math.isfinite(b)):
                raise InputError(f"bounds of {name}: must be finite, got [{a}, {b}]")
            if a > b:
                raise InputError(f"bounds of {name}: lower {a} is above upper {b}")
            if 0 < b - a < MIN_RANGE:
                raise InputError(
                    f"bounds of {name}: [{a:g}, {b:g}] is narrower than {MIN_RANGE:g}",
                    f"hold {name} at one value instead (--fix {name} VALUE)",
                )
        check_placement(lo, "bounds (lower)")
        check_placement(hi, "bounds (upper)")
        object.__setattr__(self, "lower", tuple(float(v) for v in lo))
        object.__setattr__(self, "upper", tuple(float(v) for v in hi))

    @property
    def lo(self) -> np.ndarray:
        return np.array(self.lower)

    @property
    def hi(self) -> np.ndarray:
        return np.array(self.upper)

    @property
    def fixed(self) -> np.ndarray:
        """``(6,)`` bool: variables held at one value."""
        return self.lo == self.hi

    def with_fixed(self, name: str, value: float) -> Bounds:
        """These bounds with variable ``name`` fixed at ``value``."""
        i = VARIABLES.index(name)
        lo, hi = list(self.lower), list(self.upper)
        lo[i] = hi[i] = float(value)
        return Bounds(tuple(lo), tuple(hi))

    def with_range(self, name: str, low: float, high: float) -> Bounds:
        """These bounds with variable ``name`` in ``[low, high]``."""
        i = VARIABLES.index(name)
        lo, hi = list(self.lower), list(self.upper)
        lo[i], hi[i] = float(low), float(high)
        return Bounds(tuple(lo), tuple(hi))

    def contains(self, P: np.ndarray) -> np.ndarray:
        P = np.asarray(P, dtype=float)
        return np.all((P >= self.lo - 1e-12) & (P <= self.hi + 1e-12), axis=-1)


#: The paper's bounds: x ∈ [0, 3], y = 0, z ∈ [0, 2] m; A ∈ [−180, 180], B, C ∈ [−90, 90]°.
PAPER_BOUNDS = Bounds((0.0, 0.0, 0.0, -180.0, -90.0, -90.0), (3.0, 0.0, 2.0, 180.0, 90.0, 90.0))
