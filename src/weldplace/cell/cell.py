"""The cell: floor and the robot base's keep-out cylinder (SPEC §5)."""

from __future__ import annotations

from dataclasses import dataclass

from weldplace.errors import InputError


@dataclass(frozen=True)
class Cell:
    """Cell constraints, in the robot base frame.

    Attributes
    ----------
    enabled : bool
        False studies the paper's bare problem (IK and joint limits only).
    keepout_radius, keepout_height : float [m]
        The robot base's keep-out cylinder around the joint-1 axis, from the floor up.
    """

    enabled: bool = True
    keepout_radius: float = 1.0
    keepout_height: float = 1.5

    def __post_init__(self) -> None:
        if not self.keepout_radius >= 0.0:
            raise InputError(f"keep-out radius must be >= 0 m, got {self.keepout_radius}")
        if not self.keepout_height >= 0.0:
            raise InputError(f"keep-out height must be >= 0 m, got {self.keepout_height}")


DEFAULT_CELL = Cell()
NO_CELL = Cell(enabled=False)
