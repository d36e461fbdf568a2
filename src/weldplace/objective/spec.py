"""A placement case as the user states it (names, files, user units), rebuilt anywhere.

`FIELDS` is the one declaration of every setting of the problem: its attribute, the
case-file table and key, type and range, unit, default, help and the command-line option
that sets it. `ProblemSpec` is generated from it, and so are the click options
(`cli.options`), the case file's reader, writer and checks (`case.file`) and
docs/case.md (`case.schema`). A new setting is one `Field` here plus the line that uses
it (in `ProblemSpec.build`).

`ProblemSpec` is small, picklable and JSON-friendly: a study ships it to worker processes
or a Dask cluster and records it in every results file.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, make_dataclass, replace
from pathlib import Path

import numpy as np

from weldplace.cell.cell import Cell
from weldplace.cell.meshes import MeshObstacle
from weldplace.cell.obstacles import obstacle_from_dict, obstacle_to_dict
from weldplace.cell.placement import PAPER_BOUNDS, Bounds
from weldplace.errors import InputError
from weldplace.files import sha256_file
from weldplace.objective.part import COMBINES, SUM, PartProblem
from weldplace.objective.problem import AUTO, DEFAULT_MAX_STEP_DEG, OBJECTIVES, STABILITY, Problem
from weldplace.objective.robust import (
    DEFAULT_JOINT_MARGIN_DEG,
    DEFAULT_TOLERANCE_DEG,
    DEFAULT_TOLERANCE_MM,
)
from weldplace.robot.ik import CONFIGURATIONS, DEFAULT_CONFIGURATION
from weldplace.robot.model import BUILTIN_ROBOTS, DEFAULT_ROBOT, Robot, load_robot
from weldplace.robot.modes import PAPER_RPM
from weldplace.seams.builtin import BUILTIN_SEAMS, DEFAULT_SEAM
from weldplace.seams.csvfile import load_seam
from weldplace.stability.indices import PAPER_FORCE, TORQUE_LIMIT, WeldForce

#: the Python type of each `Field.kind`
KINDS = {"str": str, "float": float, "int": int, "bool": bool}


@dataclass(frozen=True)
class Field:
    """One setting: where it lives, what it may be, what it means.

    ``section`` and ``key`` place it in the case file (``[section] key``); ``attr`` is the
    attribute it sets (`ProblemSpec`, or `case.file.Case` for the optimizer's). ``kind``
    is ``str``, ``float``, ``int`` or ``bool``; numbers lie in ``[lo, hi]`` (an end None:
    open; ``lo_open``/``hi_open``: that end excluded), strings in ``choices`` when given.
    ``optional``: None is allowed (the key may be absent). ``option`` is the CLI option
    that sets it (``--no-x`` for a ``bool`` that the flag turns off), ``param`` its click
    parameter name when not ``attr``, ``metavar`` its placeholder in ``--help``;
    ``example`` the value ``case init`` shows, commented, for an optional field.
    ``help`` says what it means and ``unit`` its unit (shown as ``[unit]``).
    """

    section: str
    key: str
    attr: str | None
    kind: str
    default: object
    help: str
    unit: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] | None = None
    optional: bool = False
    option: str = ""
    param: str = ""
    metavar: str = ""
    example: object = None

    @property
    def where(self) -> str:
        """``[section] key``: how an error names it in a case file."""
        return f"[{self.section}] {self.key}"

    @property
    def negated(self) -> bool:
        """Whether the option is a ``--no-…`` flag that sets the attribute to False."""
        return self.kind == "bool" and self.option.startswith("--no-")

    @property
    def param_name(self) -> str:
        """The click parameter name of ``option``."""
        if self.param:
            return self.param
        return self.option.lstrip("-").replace("-", "_") if self.negated else self.attr

    def _number(self, x) -> str:
        return str(int(x)) if self.kind == "int" else f"{x:g}"

    def range_text(self, with_unit: bool = True) -> str:
        """The allowed numbers, e.g. ``in [0.01, 10000] mm`` or ``> 0 rpm`` ('' if any)."""
        unit = f" {self.unit}" if self.unit and with_unit else ""
        num = self._number
        if self.lo is not None and self.hi is not None:
            left, right = "(" if self.lo_open else "[", ")" if self.hi_open else "]"
            return f"in {left}{num(self.lo)}, {num(self.hi)}{right}{unit}"
        if self.lo is not None:
            return f"{'>' if self.lo_open else '>='} {num(self.lo)}{unit}"
        if self.hi is not None:
            return f"{'<' if self.hi_open else '<='} {num(self.hi)}{unit}"
        return ""

    def canonical(self, value):
        """``value`` as spelled in ``choices`` when it matches one but for case ("MM")."""
        if self.choices is not None and isinstance(value, str):
            return next((c for c in self.choices if c.lower() == value.lower()), value)
        return value

    def problem(self, value) -> str | None:
        """What is wrong with ``value`` (already of ``kind``), or None: the one check that
        a case-file value and an option value both pass."""
        if value is None:
            return None if self.optional else "must be given"
        if self.choices is not None and value not in self.choices:
            return f"{value!r} is not one of {', '.join(self.choices)}"
        if self.kind not in ("float", "int"):
            return None
        if not math.isfinite(value):
            return f"must be a finite number, got {value!r}"
        lo, hi = self.lo, self.hi
        if (
            (lo is not None and (value <= lo if self.lo_open else value < lo))
            or (hi is not None and (value >= hi if self.hi_open else value > hi))
        ):  # fmt: skip
            return f"must be {self.range_text()}, got {self._number(value)}"
        return None


#: every setting of the problem, in case-file order (`case.schema` adds the file checksums,
#: the bounds table, obstacles and the optimizer's settings)
FIELDS: tuple[Field, ...] = (
    Field("robot", "name", "robot", "str", DEFAULT_ROBOT,
          "built-in robot (fsw-heavy) or a robot TOML file (in a case file: relative to it)",
          option="--robot", param="robot_spec", metavar="NAME|FILE"),
    Field("seam", "name", "seam", "str", DEFAULT_SEAM,
          "built-in seam (curved-panel, straight, saddle) or a seam CSV (in a case file: "
          "relative to it), or a STEP/IGES part (.step, .stp, .iges, .igs: give --edge)",
          option="--seam", param="seam_spec", metavar="NAME|FILE"),
    # the seam from a CAD part (seams/cad.py): which edge(s), which face, which way
    Field("seam", "edge", "seam_edge", "str", None,
          "the seam's edge(s) of a STEP/IGES part: edge number(s) as `seam show` lists them, "
          "a name the file carries, or 'near X Y Z' [mm]; comma-separated: a chain",
          optional=True, option="--edge", metavar="SELECTOR", example="near 100 0 30"),
    Field("seam", "face", "seam_face", "str", None,
          "the face whose normal is the tool axis (−n) where faces meet at the edge: up (none: "
          "the most upward-facing), other, or face number(s) as `seam show` lists them",
          optional=True, option="--face", metavar="up|other|N", example="other"),
    Field("seam", "reverse", "seam_reverse", "bool", False,
          "feed the other way along the edge(s) of a STEP/IGES part", option="--seam-reverse"),
    Field("seam", "unit", "seam_unit", "str", None,
          'length unit of a seam CSV without a "# unit:" line', choices=("mm", "m"),
          optional=True, option="--seam-unit", example="mm"),
    Field("seam", "spacing_mm", "spacing_mm", "float", None,
          "resample the seam to this point spacing (none: the seam's own; built-in seams: 5 mm)",
          "mm", 0.01, 1e4, optional=True, option="--spacing", param="spacing", metavar="MM",
          example=5.0),
    Field("seam", "tilt_deg", "tilt_deg", "float", 0.0,
          "tool tilt: the spindle top leans toward the feed", "°", -45.0, 45.0,
          option="--tilt", param="tilt", metavar="DEG"),
    Field("force", "F_d", "F_d", "float", PAPER_FORCE.F_d, "axial force along the tool axis",
          "N", option="--fd", metavar="N"),
    Field("force", "F_r", "F_r", "float", PAPER_FORCE.F_r,
          "forward resistance, against the feed", "N", option="--fr", metavar="N"),
    Field("force", "F_l", "F_l", "float", PAPER_FORCE.F_l, "lateral force", "N",
          option="--fl", metavar="N"),
    Field("force", "torque_Nm", "torque_Nm", "float", 0.0,
          "spindle reaction torque about the tool axis (+ about the axis into the workpiece), "
          "for the deflection", "N·m", -TORQUE_LIMIT, TORQUE_LIMIT,
          option="--torque", param="torque", metavar="N·m"),
    Field("placement", "configuration", "configuration", "str", DEFAULT_CONFIGURATION,
          "robot configuration shoulder/elbow/wrist (front|back, up|down, noflip|flip), or "
          "auto: the best feasible of 8", choices=(*CONFIGURATIONS, AUTO), option="--config"),
    Field("placement", "max_step_deg", "max_step_deg", "float", DEFAULT_MAX_STEP_DEG,
          "largest joint step between neighbouring seam points; more is a jump", "°",
          0.0, 180.0, lo_open=True),
    Field("placement", "tolerance_mm", "tolerance_mm", "float", DEFAULT_TOLERANCE_MM,
          "placement tolerance, position: a placement counts as feasible only if every "
          "placement within ± this of its x, y, z (the fixed ones included) is (0 with "
          "--tolerance-angle 0 and --joint-margin 0: the paper's knife edge)", "mm", 0.0,
          100.0, option="--tolerance-position", param="tolerance_position", metavar="MM"),
    Field("placement", "tolerance_deg", "tolerance_deg", "float", DEFAULT_TOLERANCE_DEG,
          "placement tolerance, angle: the same within ± this of A, B, C", "°", 0.0, 10.0,
          option="--tolerance-angle", param="tolerance_angle", metavar="DEG"),
    Field("cell", "enabled", "cell", "bool", True,
          "false (--no-cell): the paper's bare problem, no floor, keep-out, obstacles or "
          "arm/tool collision", option="--no-cell"),
    Field("cell", "keepout_radius", "keepout_radius", "float", Cell.keepout_radius,
          "robot base keep-out cylinder around joint 1, radius", "m", 0.0, 100.0,
          option="--keepout-radius", metavar="M"),
    Field("cell", "keepout_height", "keepout_height", "float", Cell.keepout_height,
          "height of the robot base keep-out cylinder above the floor", "m", 0.0, 100.0,
          option="--keepout-height", metavar="M"),
    Field("cell", "collision", "collision", "bool", True,
          "check the robot's arm and tool capsules against fixture, obstacles and floor "
          "(--no-collision drops it; floor, keep-out, obstacles stay)", option="--no-collision"),
    Field("cell", "collision_margin_mm", "collision_margin_mm", "float", 10.0,
          "smallest clearance allowed between the arm or tool and the fixture, obstacles or "
          "floor", "mm", 0.0, 1000.0, option="--collision-margin", param="collision_margin",
          metavar="MM"),
    Field("cell", "joint_margin_deg", "joint_margin_deg", "float", DEFAULT_JOINT_MARGIN_DEG,
          "joint-limit margin: every joint stays this far inside each of its limits", "°",
          0.0, 30.0, option="--joint-margin", metavar="DEG"),
    Field("cell", "reach_margin_mm", "reach_margin_mm", "float", 0.0,
          "reach margin: the wrist centre stays this far inside the arm's reachable annulus "
          "about joint 2 (a band on joint 3; not with --config auto)", "mm", 0.0, 1000.0,
          option="--reach-margin", param="reach_margin", metavar="MM"),
    Field("objective", "kind", "objective", "str", STABILITY,
          "stability: maximise S_P (the paper's); deviation: minimise the largest lateral "
          "deviation of the tool from the seam under the welding wrench [mm]",
          choices=OBJECTIVES, option="--objective"),
    Field("objective", "combine", "combine", "str", SUM,
          "several seams ([[seam]], --seam twice): sum maximises the sum of the seams' S_P; "
          "weakest the smallest of the seams' mean S (docs/multiseam.md)",
          choices=COMBINES, option="--combine"),
    Field("objective", "min_frequency_margin_pct", "min_frequency_margin_pct", "float", None,
          "resonance constraint: every one of the lowest three natural frequencies at least "
          "this far from every spindle harmonic k = 1…5, at every seam point (needs link "
          "inertias in the robot file; fsw-heavy's are estimates; none: off)", "%",
          0.0, 100.0, lo_open=True, optional=True, option="--min-frequency-margin",
          param="min_frequency_margin", metavar="PCT", example=10.0),
    Field("objective", "spindle_rpm", "spindle_rpm", "float", PAPER_RPM,
          "spindle speed: it excites rpm/60 Hz and its harmonics k = 1…5 (modes, and the "
          "resonance constraint)", "rpm", 0.0, lo_open=True, option="--rpm", param="rpm"),
    # --- [process]: the moves around the weld in an exported robot program (export/) ---
    Field("process", "feed_rate_mm_s", "feed_rate_mm_s", "float", 2.0,
          "welding feed rate along the seam (the programs' weld speed)", "mm/s", 0.01, 1000.0,
          option="--feed-rate", param="feed_rate", metavar="MM/S"),
    Field("process", "plunge_speed_mm_s", "plunge_speed_mm_s", "float", 1.0,
          "speed of the plunge into the start and of the retract", "mm/s", 0.01, 1000.0,
          option="--plunge-speed", param="plunge_speed", metavar="MM/S"),
    Field("process", "plunge_depth_mm", "plunge_depth_mm", "float", 5.0,
          "depth of the seam points (the weld TCP) below the surface the tool enters at",
          "mm", 0.0, 100.0, option="--plunge-depth", param="plunge_depth", metavar="MM"),
    Field("process", "dwell_s", "dwell_s", "float", 2.0,
          "dwell at the plunged start before the weld moves", "s", 0.0, 600.0,
          option="--dwell", param="dwell", metavar="S"),
    Field("process", "approach_mm", "approach_mm", "float", 50.0,
          "approach point above the surface at the start, along the tool axis (joint move)",
          "mm", 0.0, 2000.0, option="--approach", param="approach", metavar="MM"),
    Field("process", "retract_mm", "retract_mm", "float", 50.0,
          "retract point above the surface at the end, along the tool axis", "mm", 0.0,
          2000.0, option="--retract", param="retract", metavar="MM"),
    # --- end [process] ---
)  # fmt: skip

#: the [process] fields (their options only on commands that ask: `export`)
PROCESS_FIELDS = tuple(f.attr for f in FIELDS if f.section == "process")

#: `FIELDS` by attribute
FIELD = {f.attr: f for f in FIELDS}

#: the fields one seam of several (``[[seam]]``) may set for itself: the [seam] table's,
#: its force and its configuration; what it leaves out is the case's (docs/multiseam.md)
SEAM_ATTRS = tuple(f.attr for f in FIELDS if f.section == "seam")
PER_SEAM_ATTRS = (*SEAM_ATTRS, "F_d", "F_r", "F_l", "torque_Nm", "configuration")
#: the key of a seam's own name in ``[[seam]]`` (a label for the outputs; default: its file)
LABEL = "label"


def _attributes() -> list:
    """`ProblemSpec`'s attributes: `FIELDS` in order, the bounds after the placement
    section and the obstacles after the cell's (they have tables of their own)."""
    out = []
    for f in FIELDS:
        kind = KINDS[f.kind] | None if f.optional else KINDS[f.kind]
        out.append((f.attr, kind, field(default=f.default)))
        if f.attr == "max_step_deg":
            out += [
                ("lower", tuple, field(default=PAPER_BOUNDS.lower)),
                ("upper", tuple, field(default=PAPER_BOUNDS.upper)),
            ]
        if f.attr == "collision_margin_mm":
            out.append(("obstacles", tuple, field(default=())))
        if f.attr == "tilt_deg":  # several seams: each a dict of its `PER_SEAM_ATTRS`
            out.append(("seams", tuple, field(default=())))
    return out


def with_joint_margin(robot: Robot, margin_deg: float) -> Robot:
    """``robot`` with every joint's limits moved inward by ``margin_deg`` [°] on each
    side (the joint-limit margin: no kernel change, the problem sees narrower limits)."""
    if margin_deg == 0.0:
        return robot
    m = math.radians(margin_deg)
    joints = []
    for k, j in enumerate(robot.joints, start=1):
        lo, hi = j.limits[0] + m, j.limits[1] - m
        if not lo < hi:
            raise InputError(
                f"joint margin {margin_deg:g}° leaves no range of joint {k} of {robot.name} "
                f"(limits {np.degrees(j.limits[0]):g}° to {np.degrees(j.limits[1]):g}°)"
            )
        joints.append(replace(j, limits=np.array([lo, hi])))
    return replace(robot, joints=tuple(joints))


def _is_file(name) -> bool:
    return isinstance(name, str) and name not in BUILTIN_SEAMS and Path(name).is_file()


class _Spec:
    """The methods of `ProblemSpec` (its attributes come from `FIELDS`)."""

    def build(self) -> Problem | PartProblem:
        """The `Problem` this spec describes (files read, units converted to SI); with
        several seams (``seams``) the `PartProblem` of one `Problem` per seam."""
        if self.seams:
            parts = tuple(s.build() for s in self.seam_specs())
            return PartProblem(parts, self.combine, tuple(self.seam_labels()))
        seam = load_seam(
            self.seam,
            spacing=None if self.spacing_mm is None else self.spacing_mm * 1e-3,
            tilt=math.radians(self.tilt_deg),
            unit=self.seam_unit,
            edge=self.seam_edge,
            face=self.seam_face,
            reverse=self.seam_reverse,
        )
        return Problem(
            robot=with_joint_margin(load_robot(self.robot), self.joint_margin_deg),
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
            tolerance=(self.tolerance_mm * 1e-3, self.tolerance_deg),
            reach_margin=self.reach_margin_mm * 1e-3,
        )

    def seam_specs(self) -> list:
        """One single-seam `ProblemSpec` per seam of ``seams`` (its own fields over the
        case's); ``[self]`` for a single-seam case."""
        if not self.seams:
            return [self]
        return [
            replace(self, seams=(), **{k: v for k, v in s.items() if k != LABEL})
            for s in self.seams
        ]

    def seam_labels(self) -> list[str]:
        """Each seam's label: its own ``label``, else ``seam K`` (1-based, weld order)."""
        if not self.seams:
            return [Path(self.seam).stem if Path(self.seam).suffix else self.seam]
        return [s.get(LABEL) or f"seam {k}" for k, s in enumerate(self.seams, start=1)]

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
        if self.seams:
            paths["seams"] = tuple(
                s | ({"seam": str(Path(s["seam"]).resolve())} if _is_file(s.get("seam")) else {})
                for s in self.seams
            )
        return replace(self, **paths)

    def inputs(self) -> dict:
        """The files this case reads, each as ``{"path", "sha256"}`` (built-ins:
        ``{"builtin": name}``): robot, seam (``seam K`` for each of several) and each mesh
        obstacle (``mesh NAME``): what a study or run checks has not changed."""
        out = {}
        for key, builtin in (("robot", BUILTIN_ROBOTS), ("seam", BUILTIN_SEAMS)):
            name = getattr(self, key)
            if name in builtin:
                out[key] = {"builtin": name}
            elif Path(name).is_file():
                out[key] = {"path": str(Path(name).resolve()), "sha256": sha256_file(name)}
            else:
                out[key] = {"path": str(Path(name).resolve()), "sha256": None}
        for k, s in enumerate(self.seams, start=1):
            if _is_file(s.get("seam")):
                path = Path(s["seam"])
                out[f"seam {k}"] = {"path": str(path.resolve()), "sha256": sha256_file(path)}
        for o in self.obstacles:  # mesh obstacles: their files, by the mesh's (unique) name
            if isinstance(o, MeshObstacle):
                path = Path(o.file)
                sha = sha256_file(path) if path.is_file() else None
                out[f"mesh {o.name}"] = {"path": str(path.resolve()), "sha256": sha}
        return out

    def to_dict(self) -> dict:
        d = asdict(self)
        d["lower"], d["upper"] = list(self.lower), list(self.upper)
        d["obstacles"] = [obstacle_to_dict(o) for o in self.obstacles]
        d["seams"] = [dict(s) for s in self.seams]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> ProblemSpec:
        d = dict(d)
        d["lower"], d["upper"] = tuple(d["lower"]), tuple(d["upper"])
        d["obstacles"] = tuple(obstacle_from_dict(o) for o in d.get("obstacles", ()))
        d["seams"] = tuple(dict(s) for s in d.get("seams", ()))
        return cls(**d)


ProblemSpec = make_dataclass(
    "ProblemSpec",
    _attributes(),
    bases=(_Spec,),
    frozen=True,
    namespace={
        "__module__": __name__,
        "__doc__": "Robot, seam, force, cell, configuration and bounds, in user units.\n\n"
        "Attributes: one per `FIELDS` entry (its ``attr``, default and unit), and ``lower``, "
        "``upper`` (bounds [m, m, m, °, °, °]) and ``obstacles`` (`cell.obstacles.Box`/"
        "`Cylinder`, base frame, m). ``spacing_mm`` None keeps the seam's own spacing.",
    },
)
