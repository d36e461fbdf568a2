"""A placement case as the user states it (names, files, user units), rebuilt anywhere.

`ProblemSpec` is small, picklable and JSON-friendly: a study ships it to worker processes
or a Dask cluster and records it in every results file.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from weldplace.cell.cell import Cell
from weldplace.cell.obstacles import obstacle_from_dict, obstacle_to_dict
from weldplace.cell.placement import PAPER_BOUNDS, Bounds
from weldplace.files import sha256_file
from weldplace.objective.problem import DEFAULT_MAX_STEP_DEG, STABILITY, Problem
from weldplace.robot.ik import DEFAULT_CONFIGURATION
from weldplace.robot.model import BUILTIN_ROBOTS, DEFAULT_ROBOT, load_robot
from weldplace.seams.builtin import BUILTIN_SEAMS, DEFAULT_SEAM
from weldplace.seams.csvfile import load_seam
from weldplace.stability.indices import PAPER_FORCE, WeldForce


@dataclass(frozen=True)
class ProblemSpec:
    """Robot, seam, force, cell, configuration and bounds, in user units.

    ``spacing_mm`` None keeps the seam's own spacing; ``tilt_deg`` leans the spindle.
    Bounds are [m, m, m, °, °, °].
    """

    robot: str = DEFAULT_ROBOT
    seam: str = DEFAULT_SEAM
    spacing_mm: float | None = None
    seam_unit: str | None = None
    tilt_deg: float = 0.0
    F_d: float = PAPER_FORCE.F_d
    F_r: float = PAPER_FORCE.F_r
    F_l: float = PAPER_FORCE.F_l
    cell: bool = True
    keepout_radius: float = Cell.keepout_radius
    keepout_height: float = Cell.keepout_height
    configuration: str = DEFAULT_CONFIGURATION
    lower: tuple[float, ...] = PAPER_BOUNDS.lower
    upper: tuple[float, ...] = PAPER_BOUNDS.upper
    max_step_deg: float = DEFAULT_MAX_STEP_DEG
    # deflection (docs/model.md §9): spindle reaction torque about the tool axis [N·m] and the
    # placement objective ("stability": S_P, the paper's; "deviation": largest lateral
    # deviation along the seam, minimised)
    torque_Nm: float = 0.0
    objective: str = STABILITY
    # Resonance constraint (issue #13): margin [%] of every mode to every harmonic of the
    # spindle speed [rpm]; None: not checked.
    min_frequency_margin_pct: float | None = None
    spindle_rpm: float = 2200.0
    # obstacles (`cell.obstacles.Box`/`Cylinder`, base frame, m) and arm/tool collision
    obstacles: tuple = ()
    collision: bool = True
    collision_margin_mm: float = 10.0

    def build(self) -> Problem:
        """The `Problem` this spec describes (files read, units converted to SI)."""
        seam = load_seam(
            self.seam,
            spacing=None if self.spacing_mm is None else self.spacing_mm * 1e-3,
            tilt=math.radians(self.tilt_deg),
            unit=self.seam_unit,
        )
        return Problem(
            robot=load_robot(self.robot),
            seam=seam,
            force=WeldForce(self.F_d, self.F_r, self.F_l),
            cell=self.make_cell(),
            configuration=self.configuration,
            bounds=Bounds(self.lower, self.upper),
            max_step_deg=self.max_step_deg,
            torque=self.torque_Nm,
            objective=self.objective,
            min_frequency_margin_pct=self.min_frequency_margin_pct,
            spindle_rpm=self.spindle_rpm,
        )

    def make_cell(self) -> Cell:
        """The `Cell` this spec describes (SI units)."""
        return Cell(
            self.cell,
            self.keepout_radius,
            self.keepout_height,
            obstacles=self.obstacles,
            collision=self.collision,
            collision_margin=self.collision_margin_mm * 1e-3,
        )

    def absolute(self) -> ProblemSpec:
        """This spec with robot and seam files named by absolute path, so that a results
        folder works from any directory."""
        paths = {}
        for key, builtin in (("robot", BUILTIN_ROBOTS), ("seam", BUILTIN_SEAMS)):
            name = getattr(self, key)
            if name not in builtin and Path(name).is_file():
                paths[key] = str(Path(name).resolve())
        return replace(self, **paths)

    def inputs(self) -> dict:
        """The files this case reads, each as ``{"path", "sha256"}`` (built-ins:
        ``{"builtin": name}``): what a study or run checks has not changed."""
        out = {}
        for key, builtin in (("robot", BUILTIN_ROBOTS), ("seam", BUILTIN_SEAMS)):
            name = getattr(self, key)
            if name in builtin:
                out[key] = {"builtin": name}
            elif Path(name).is_file():
                out[key] = {"path": str(Path(name).resolve()), "sha256": sha256_file(name)}
            else:
                out[key] = {"path": str(Path(name).resolve()), "sha256": None}
        return out

    def to_dict(self) -> dict:
        d = asdict(self)
        d["lower"], d["upper"] = list(self.lower), list(self.upper)
        d["obstacles"] = [obstacle_to_dict(o) for o in self.obstacles]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> ProblemSpec:
        d = dict(d)
        d["lower"], d["upper"] = tuple(d["lower"]), tuple(d["upper"])
        d["obstacles"] = tuple(obstacle_from_dict(o) for o in d.get("obstacles", ()))
        return cls(**d)
