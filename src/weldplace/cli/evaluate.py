"""``weldplace evaluate``: S_P and feasibility of one placement."""

from __future__ import annotations

import math
from pathlib import Path

import click
import numpy as np

from weldplace.cell.cell import Cell
from weldplace.cell.placement import UNITS, VARIABLES
from weldplace.cli.common import (
    compile_notice,
    emit_json,
    force_options,
    get_robot,
    json_option,
    make_force,
    robot_option,
    tilt_option,
)
from weldplace.objective.problem import AUTO, Problem
from weldplace.objective.report import point_rows, write_csv_atomic
from weldplace.robot.ik import CONFIGURATIONS, DEFAULT_CONFIGURATION
from weldplace.seams.builtin import DEFAULT_SEAM
from weldplace.seams.csvfile import load_seam


def seam_options(f):
    """--seam, --spacing, --seam-unit."""
    f = click.option(
        "--seam-unit",
        type=click.Choice(["mm", "m"]),
        default=None,
        help="Length unit of a seam CSV that does not declare '# unit:'.",
    )(f)
    f = click.option(
        "--spacing",
        type=float,
        default=None,
        metavar="MM",
        help="Resample the seam to this point spacing [mm] (built-in seams: 5 mm).",
    )(f)
    return click.option(
        "--seam",
        "seam_spec",
        default=DEFAULT_SEAM,
        show_default=True,
        metavar="NAME|FILE",
        help="Built-in seam (curved-panel, straight, saddle) or a seam CSV file.",
    )(f)


def cell_options(f):
    """--no-cell, --keepout-radius, --keepout-height."""
    f = click.option(
        "--keepout-height",
        type=float,
        default=Cell.keepout_height,
        show_default=True,
        metavar="M",
        help="Height of the robot base keep-out cylinder above the floor [m].",
    )(f)
    f = click.option(
        "--keepout-radius",
        type=float,
        default=Cell.keepout_radius,
        show_default=True,
        metavar="M",
        help="Radius of the robot base keep-out cylinder [m].",
    )(f)
    return click.option(
        "--no-cell",
        is_flag=True,
        help="Drop the floor and keep-out checks (the paper's bare problem).",
    )(f)


config_auto_option = click.option(
    "--config",
    "configuration",
    type=click.Choice([*CONFIGURATIONS, AUTO]),
    default=DEFAULT_CONFIGURATION,
    show_default=True,
    help="Robot configuration shoulder/elbow/wrist, or 'auto': the best feasible of all 8.",
)


def build_problem(
    robot_spec,
    seam_spec,
    spacing,
    seam_unit,
    tilt,
    configuration,
    no_cell,
    keepout_radius,
    keepout_height,
    F_d,
    F_r,
    F_l,
    bounds=None,
) -> Problem:
    """The `Problem` the CLI options describe (units converted to SI)."""
    if spacing is not None and not (math.isfinite(spacing) and spacing > 0):
        raise click.BadParameter(f"must be > 0 mm, got {spacing}", param_hint="--spacing")
    if not math.isfinite(tilt):
        raise click.BadParameter("must be finite", param_hint="--tilt")
    seam = load_seam(
        seam_spec,
        spacing=None if spacing is None else spacing * 1e-3,
        tilt=math.radians(tilt),
        unit=seam_unit,
    )
    cell = Cell(enabled=not no_cell, keepout_radius=keepout_radius, keepout_height=keepout_height)
    kwargs = {} if bounds is None else {"bounds": bounds}
    return Problem(
        get_robot(robot_spec), seam, make_force(F_d, F_r, F_l), cell, configuration, **kwargs
    )


@click.command()
@click.option(
    "--placement",
    type=float,
    nargs=6,
    required=True,
    metavar="X Y Z A B C",
    help="Workpiece origin in the base frame [m] and rotations A, B, C about z, y, x [°]: "
    "T_w = Trans(x, y, z) · Rz(A) · Ry(B) · Rx(C).",
)
@seam_options
@robot_option
@config_auto_option
@cell_options
@tilt_option
@force_options
@click.option(
    "--points",
    "points_file",
    type=click.Path(dir_okay=False, writable=True, path_type=Path),
    default=None,
    metavar="FILE.csv",
    help="Write the per-point table (joint angles, L_e, L_a2, L_a3, S) to this CSV.",
)
@json_option
def evaluate(
    placement,
    seam_spec,
    spacing,
    seam_unit,
    robot_spec,
    configuration,
    no_cell,
    keepout_radius,
    keepout_height,
    tilt,
    F_d,
    F_r,
    F_l,
    points_file,
    as_json,
):
    """Stability S_P = Σ S_i (Eq. 21) and feasibility of one placement of the seam.

    Feasible means: every seam point reachable in the configuration, all joints inside
    their limits when followed continuously along the seam, and (unless --no-cell) the
    fixture and seam above the floor and outside the robot base keep-out cylinder.
    """
    if not all(math.isfinite(v) for v in placement):
        raise click.BadParameter("must be finite numbers", param_hint="--placement")
    problem = build_problem(
        robot_spec,
        seam_spec,
        spacing,
        seam_unit,
        tilt,
        configuration,
        no_cell,
        keepout_radius,
        keepout_height,
        F_d,
        F_r,
        F_l,
    )
    P = np.array(placement)
    with compile_notice():
        ev = problem.evaluate(P)
    rows = point_rows(problem, P, ev)
    if points_file is not None:
        write_csv_atomic(points_file, rows)
    feasible = bool(ev.feasible[0])
    S = ev.S[0]
    weakest = int(np.nanargmin(S)) + 1 if np.isfinite(S).any() else None
    th5 = float(ev.min_theta5_deg[0])
    doc = {
        "feasible": feasible,
        "S_P": float(ev.S_P[0]) if feasible else None,
        "S_P_reachable": float(ev.S_P[0]),
        "n_points": problem.n_points,
        "ik_violations": int(ev.ik_violations[0]),
        "cell_violation": float(ev.cell_violation[0]),
        "violation": float(ev.violation[0]),
        "configuration": CONFIGURATIONS[int(ev.configuration[0])],
        "min_theta5_deg": th5 if math.isfinite(th5) else None,
        "weakest_point": weakest,
        "S_min": float(np.nanmin(S)) if weakest else None,
        "placement": list(placement),
        "robot": problem.robot.name,
        "seam": problem.seam.name,
        "cell": not no_cell,
        "points_file": None if points_file is None else str(points_file),
    }
    if as_json:
        emit_json(doc)
        return
    text = ", ".join(f"{v}={x:g} {u}" for v, x, u in zip(VARIABLES, placement, UNITS, strict=True))
    click.echo(f"placement  {text}")
    click.echo(f"robot      {problem.robot.name}, {doc['configuration']}")
    click.echo(
        f"seam       {problem.seam.name}, {problem.n_points} points, "
        f"{1e3 * problem.seam.length:.0f} mm"
    )
    if feasible:
        click.echo(f"S_P        {doc['S_P']:.4f}  (mean S {doc['S_P'] / problem.n_points:.4f})")
        click.echo(f"weakest    point {weakest}: S = {doc['S_min']:.4f}")
        click.echo(f"wrist      min |theta5| = {th5:.1f}°")
    else:
        click.echo("INFEASIBLE")
        click.echo(
            f"  seam points failing IK, joint limits or continuity: "
            f"{doc['ik_violations']} of {problem.n_points}"
        )
        if doc["cell_violation"] > 0:
            click.echo(
                f"  cell intrusion (floor or robot keep-out): {1e3 * doc['cell_violation']:.1f} mm"
            )
    if points_file is not None:
        click.echo(f"per-point table: {points_file}")
