"""``weldplace compensate``: the offline-compensated path of one placement (docs/model.md §9)."""

from __future__ import annotations

import click
import numpy as np

from weldplace.cell.placement import check_placement
from weldplace.cli.common import (
    compile_notice,
    emit_json,
    placement_option,
)
from weldplace.cli.options import case_command
from weldplace.objective.compensate import compensate_part, compensate_placement
from weldplace.objective.part import PartProblem
from weldplace.results import compensate as files
from weldplace.results.common import printed
from weldplace.stability.compensation import MAX_ITERATIONS
from weldplace.stability.deflection import Z95

POINTS_FILE, RESULT_FILE = files.POINTS_FILE, files.RESULT_FILE


@click.command(short_help="Commanded path that lands on the seam under the welding force.")
@placement_option
@click.option(
    "--max-iter",
    type=click.IntRange(1, 1000),
    default=MAX_ITERATIONS,
    show_default=True,
    help="Most compensation iterations.",
)
@case_command(
    bounds=False,
    search=False,
    out=f"Write {POINTS_FILE} and {RESULT_FILE} here (required).",
    out_required=True,
)
def compensate(placement, max_iter, out_dir, as_json, spec, problem):
    """Offline feed-forward compensation of the deflection along the seam (docs/model.md §9).

    Commanded poses T_c such that the deflected robot reaches the nominal seam pose T:
    T_c ← T_c ⊕ (T ⊖ fk(ik(T_c) + Δθ)), Δθ = K⁻¹ Jᵀ W recomputed at each iterate, until
    the residual is below 0.001 mm and 1e-4° at every point. The commanded path is checked
    like a nominal one (configuration, joint limits, continuity, cell). The points file
    has the layout of points.csv (x/y/z_mm: commanded TCP, q: commanded joints) plus the
    target TCP, the commanded orientation A, B, C [°], the nominal and predicted deviation
    in the tool frame [mm] and the residual [mm, °]. Its deviations (and the JSON's
    max_lateral_before_mm, max_lateral_after_mm; "lateral_model": "fk_deflected") are the
    deflected pose through full forward kinematics, where evaluate and optimize report
    max_lateral_deviation_mm from the linear model J·Δθ: the two can differ by ~10 %.
    In compensation.json points_file is the file name (relative to the folder); with
    --json it is the path under --out.

    A case of several seams (docs/multiseam.md) compensates every seam at the one
    placement, each as its own case: the points file has a seam column first, the JSON
    the keys over the whole part and seams, one record per seam.
    """
    check_placement(placement, "--placement")
    part = isinstance(problem, PartProblem)
    with compile_notice():
        cp = (compensate_part if part else compensate_placement)(
            problem, np.array(placement), max_iter
        )
    doc = printed(files.write_compensation(out_dir, cp, spec), out_dir, ("points_file",))
    if as_json:
        emit_json(doc)
        return
    if part:
        _echo_part(doc)
        click.echo(f"written    {doc['points_file']}, {out_dir / RESULT_FILE}")
        return
    click.echo(
        f"compensated in {doc['iterations']} iteration(s), {problem.n_points} seam points, "
        f"{doc['configuration']}"
    )
    click.echo(
        f"residual   before {doc['residual_before_mm']:.3f} mm / {doc['residual_before_deg']:.4f}°"
        f", after {doc['residual_after_mm']:.2e} mm / {doc['residual_after_deg']:.1e}°"
    )
    click.echo(
        f"lateral    largest {doc['max_lateral_before_mm']:.3f} mm before, "
        f"{doc['max_lateral_after_mm']:.2e} mm after (deflected pose, full FK)"
    )
    if "max_lateral_before_std_mm" in doc:
        click.echo(
            f"           before ± {Z95 * doc['max_lateral_before_std_mm']:.3f} mm (95 %, the robot "
            "file's stiffness uncertainty; the compensation removes the predicted part only)"
        )
    if not doc["feasible"]:
        click.echo(f"INFEASIBLE commanded path: {len(doc['failures'])} seam points fail")
        for f in doc["failures"][:5]:
            click.echo(f"    point {f['point']}: {f['text']}")
    if doc.get("collision_checked_note"):  # issue #22: say when a check is off
        click.echo(f"collision  not checked: {doc['collision_checked_note']}")
    click.echo(f"written    {doc['points_file']}, {out_dir / RESULT_FILE}")


def _echo_part(doc: dict) -> None:
    """The text of a part's compensation: the part's largest residual and lateral
    deviation, then one block per seam."""
    click.echo(
        f"part       {doc['n_seams']} seams, {doc['n_points']} points, compensated at one "
        f"placement; largest over all seams: residual {doc['residual_before_mm']:.3f} mm "
        f"before, {doc['residual_after_mm']:.2e} mm after; lateral "
        f"{doc['max_lateral_before_mm']:.3f} mm before, {doc['max_lateral_after_mm']:.2e} mm "
        "after (deflected pose, full FK)"
    )
    for k, s in enumerate(doc["seams"], start=1):
        click.echo(
            f"seam {k}     {s['label']} ({s['seam']}): {s['n_points']} points, "
            f"{s['iterations']} iteration(s), {s['configuration']}"
            + ("" if s["feasible"] else ", INFEASIBLE commanded path")
        )
        click.echo(
            f"  residual before {s['residual_before_mm']:.3f} mm / "
            f"{s['residual_before_deg']:.4f}°, after {s['residual_after_mm']:.2e} mm / "
            f"{s['residual_after_deg']:.1e}°"
        )
        click.echo(
            f"  lateral  largest {s['max_lateral_before_mm']:.3f} mm before, "
            f"{s['max_lateral_after_mm']:.2e} mm after"
        )
        if "max_lateral_before_std_mm" in s:
            click.echo(
                f"           before ± {Z95 * s['max_lateral_before_std_mm']:.3f} mm (95 %, the "
                "robot file's stiffness uncertainty)"
            )
        for f in s["failures"][:5]:
            click.echo(f"    point {f['point']}: {f['text']}")
    if doc.get("collision_checked_note"):
        click.echo(f"collision  not checked: {doc['collision_checked_note']}")
