"""The cell: floor, the robot base's keep-out cylinder (docs/model.md §6), obstacles and the
arm/tool collision check."""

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
    obstacles : tuple of `cell.obstacles.Box` / `cell.obstacles.Cylinder`
        In the robot base frame; fixture, seam and the arm stay out of them.
    collision : bool
        Check the robot's capsules (`cell.collision`) against fixture, obstacles, floor.
    collision_margin : float [m]
        Smallest clearance allowed between a capsule and anything it may hit.
    """

    enabled: bool = True
    keepout_radius: float = 1.0
    keepout_height: float = 1.5
    obstacles: tuple = ()
    collision: bool = True
    collision_margin: float = 0.010

    def __post_init__(self) -> None:
        if not self.keepout_radius >= 0.0:
            raise InputError(f"keep-out radius must be >= 0 m, got {self.keepout_radius}")
        if not self.keepout_height >= 0.0:
            raise InputError(f"keep-out height must be >= 0 m, got {self.keepout_height}")
        if not 0.0 <= self.collision_margin <= 10.0:
            raise InputError(f"collision margin must be in [0, 10] m, got {self.collision_margin}")
        object.__setattr__(self, "obstacles", tuple(self.obstacles))
        names = [o.name for o in self.obstacles]
        if len(set(names)) != len(names):
            raise InputError(f"obstacle names must be unique, got {names}")


DEFAULT_CELL = Cell()
NO_CELL = Cell(enabled=False)
