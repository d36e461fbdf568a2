"""The options that describe a placement case, shared by evaluate, optimize and study.

``--case FILE`` (black's pattern): the case file's values become the defaults of these
options, so options given on the command line override the file; what has no option
(obstacles, the joint-step rule) and the file's bounds, fixes and method settings (which
the command line's ``--bound``, ``--fix`` and ``--set`` amend) travel in ``ctx.meta``.
"""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from weldplace.cell.cell import Cell
from weldplace.cell.placement import PAPER_BOUNDS, VARIABLES, Bounds
from weldplace.cli.common import (
    FINITE,
    Finite,
    force_options,
    make_force,
    robot_option,
    tilt_option,
    torque_option,
)
from weldplace.objective.problem import AUTO
from weldplace.objective.spec import ProblemSpec
from weldplace.robot.ik import CONFIGURATIONS, DEFAULT_CONFIGURATION
from weldplace.seams.builtin import DEFAULT_SEAM

#: seam point spacings [mm]: below 0.01 mm a unit mistake (and millions of points)
SPACING = Finite(0.01, 1e4)
#: keep-out cylinder sizes [m]: beyond 100 m a unit mistake (and the intrusion overflows)
KEEPOUT = Finite(0.0, 100.0)

#: where `case_option` leaves the case file it read
CASE_META = "weldplace.case"

_CASE_KEYS = (
    "robot_spec",
    "seam_spec",
    "spacing",
    "seam_unit",
    "tilt",
    "F_d",
    "F_r",
    "F_l",
    "configuration",
    "no_cell",
    "keepout_radius",
    "keepout_height",
    "no_collision",
    "collision_margin",
    "fix",
    "bound",
    "torque",
)


def _case_defaults(case) -> dict:
    """Click parameter name → value from a case file (`case.file.Case`)."""
    s = case.problem
    out = {
        "robot_spec": s.robot,
        "seam_spec": s.seam,
        "spacing": s.spacing_mm,
        "seam_unit": s.seam_unit,
        "tilt": s.tilt_deg,
        "F_d": s.F_d,
        "F_r": s.F_r,
        "F_l": s.F_l,
        "configuration": s.configuration,
        "no_cell": not s.cell,
        "keepout_radius": s.keepout_radius,
        "keepout_height": s.keepout_height,
        "no_collision": not s.collision,
        "collision_margin": s.collision_margin_mm,
        "torque": s.torque_Nm,
        "objective": s.objective,
        "min_frequency_margin": s.min_frequency_margin_pct,
        "rpm": s.spindle_rpm,
        "method": case.method,
        "seed": case.seed,
        "budget": case.budget,
    }
    return {k: v for k, v in out.items() if v is not None}


def _read_case_option(ctx: click.Context, _param, value):
    if value is None:
        return None
    from weldplace.case.file import read_case

    case = read_case(value)
    names = {p.name for p in ctx.command.params}
    defaults = {k: v for k, v in _case_defaults(case).items() if k in names}
    ctx.default_map = {**(ctx.default_map or {}), **defaults}
    ctx.meta[CASE_META] = case
    return value


case_option = click.option(
    "--case",
    "case_file",
    type=click.Path(dir_okay=False, path_type=Path),
    is_eager=True,
    expose_value=False,
    callback=_read_case_option,
    metavar="FILE.toml",
    help="Case file (weldplace case init writes one); options given here override it.",
)


def case_from_context():
    """The `case.file.Case` read by ``--case``, or None."""
    ctx = click.get_current_context(silent=True)
    return None if ctx is None else ctx.meta.get(CASE_META)


def problem_options(with_bounds: bool = True, with_seam: bool = True):
    """Decorator adding the case options; `spec_from_options` turns them into a ProblemSpec.
    Without ``with_seam`` (a command that places its own point, like ``map``) the seam
    options are left out and the spec keeps the default seam."""

    def deco(f):
        if with_bounds:
            f = click.option(
                "--bound",
                "bound",
                type=(click.Choice(VARIABLES), FINITE, FINITE),
                multiple=True,
                metavar="VAR LO HI",
                help="Search VAR in [LO, HI] (m or °). Repeatable.",
            )(f)
            f = click.option(
                "--fix",
                "fix",
                type=(click.Choice(VARIABLES), FINITE),
                multiple=True,
                metavar="VAR VALUE",
                help="Hold VAR (x y z A B C) at VALUE (m or °). Repeatable. The paper fixes y = 0.",
            )(f)
        f = click.option(
            "--keepout-height",
            type=KEEPOUT,
            default=Cell.keepout_height,
            show_default=True,
            metavar="M",
            help="Height of the robot base keep-out cylinder above the floor [m].",
        )(f)
        f = click.option(
            "--keepout-radius",
            type=KEEPOUT,
            default=Cell.keepout_radius,
            show_default=True,
            metavar="M",
            help="Radius of the robot base keep-out cylinder [m].",
        )(f)
        f = click.option(
            "--collision-margin",
            type=Finite(0.0, 1000.0),
            default=10.0,
            show_default=True,
            metavar="MM",
            help="Smallest clearance allowed between the arm or tool and the fixture, "
            "obstacles or floor [mm].",
        )(f)
        f = click.option(
            "--no-collision",
            is_flag=True,
            help="Drop the arm and tool collision check (floor, keep-out, obstacles stay).",
        )(f)
        f = click.option(
            "--no-cell",
            is_flag=True,
            help="Drop every cell check: floor, keep-out, obstacles and arm/tool collision "
            "(the paper's bare problem).",
        )(f)
        f = click.option(
            "--config",
            "configuration",
            type=click.Choice([*CONFIGURATIONS, AUTO]),
            default=DEFAULT_CONFIGURATION,
            show_default=True,
            help="Robot configuration shoulder/elbow/wrist, or 'auto': the best feasible of 8.",
        )(f)
        f = torque_option(force_options(f))
        f = tilt_option(f)
        if not with_seam:
            return case_option(robot_option(f))
        f = click.option(
            "--seam-unit",
            type=click.Choice(["mm", "m"], case_sensitive=False),
            default=None,
            help="Length unit of a seam CSV that does not declare '# unit:'.",
        )(f)
        f = click.option(
            "--spacing",
            type=SPACING,
            default=None,
            metavar="MM",
            help="Resample the seam to this point spacing [mm] (built-in seams: 5 mm).",
        )(f)
        f = click.option(
            "--seam",
            "seam_spec",
            default=DEFAULT_SEAM,
            show_default=True,
            metavar="NAME|FILE",
            help="Built-in seam (curved-panel, straight, saddle) or a seam CSV file.",
        )(f)
        return case_option(robot_option(f))

    return deco


def spec_from_options(opts: dict, with_free: bool = True) -> ProblemSpec:
    """Pop the case options from a command's keyword arguments and check them; with
    ``with_free``, at least one placement variable must be left to search."""
    o = {k: opts.pop(k) for k in _CASE_KEYS if k in opts}
    o.setdefault("seam_spec", DEFAULT_SEAM)  # commands without seam options
    o.setdefault("spacing", None)
    o.setdefault("seam_unit", None)
    if o["spacing"] is not None and not (math.isfinite(o["spacing"]) and o["spacing"] > 0):
        raise click.BadParameter(f"must be > 0 mm, got {o['spacing']}", param_hint="--spacing")
    if not math.isfinite(o["tilt"]):
        raise click.BadParameter("must be finite", param_hint="--tilt")
    force = make_force(o["F_d"], o["F_r"], o["F_l"])
    Cell(True, o["keepout_radius"], o["keepout_height"])  # validates
    case = case_from_context()
    bounds = PAPER_BOUNDS if case is None else Bounds(case.problem.lower, case.problem.upper)
    extra = {}
    if case is not None:
        keep = ("obstacles", "max_step_deg", "objective", "min_frequency_margin_pct", "spindle_rpm")
        extra = {k: getattr(case.problem, k) for k in keep}  # commands with an option replace them
    for var, lo, hi in o.get("bound", ()):
        bounds = bounds.with_range(var, lo, hi)
    for var, value in o.get("fix", ()):
        bounds = bounds.with_fixed(var, value)
    Bounds(bounds.lower, bounds.upper)  # validates
    if with_free and bool(np.all(bounds.fixed)):
        raise click.BadParameter(
            "every placement variable is fixed: nothing to search "
            "(use weldplace evaluate --placement for one placement)",
            param_hint="--fix",
        )
    return ProblemSpec(
        robot=o["robot_spec"],
        seam=o["seam_spec"],
        spacing_mm=o["spacing"],
        seam_unit=o["seam_unit"],
        tilt_deg=o["tilt"],
        F_d=force.F_d,
        F_r=force.F_r,
        F_l=force.F_l,
        cell=not o["no_cell"],
        keepout_radius=o["keepout_radius"],
        keepout_height=o["keepout_height"],
        configuration=o["configuration"],
        lower=bounds.lower,
        upper=bounds.upper,
        torque_Nm=o["torque"],
        collision=not o["no_collision"],
        collision_margin_mm=o["collision_margin"],
        **extra,
    ).absolute()
