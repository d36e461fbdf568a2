"""``weldplace compensate``: the offline-compensated path of one placement (docs/model.md §9)."""

from __future__ import annotations

import click
import numpy as np

from weldplace import __version__
from weldplace.cell.placement import check_placement
from weldplace.cli.common import (
    compile_notice,
    emit_json,
    json_option,
    out_option,
    placement_option,
)
from weldplace.cli.options import problem_options, spec_from_options
from weldplace.files import dump_json
from weldplace.io import write_csv_atomic, write_text_atomic
from weldplace.objective.compensate import EXTRA_COLUMNS, CompensatedPath, compensate_placement
from weldplace.objective.report import POINT_COLUMNS
from weldplace.stability.compensation import MAX_ITERATIONS

POINTS_FILE = "compensated_points.csv"
RESULT_FILE = "compensation.json"


def write_compensation(out_dir, cp: CompensatedPath, spec) -> dict:
    """Write the commanded path (`POINTS_FILE`) and its summary (`RESULT_FILE`) into
    ``out_dir``; return the summary with ``points_file``.

    In `RESULT_FILE` ``points_file`` is the file name, relative to the folder (the folder
    can move); in the returned summary (``--json``) it is ``out_dir / POINTS_FILE``, a path
    usable from the working directory (absolute where ``--out`` was)."""
    doc = cp.summary()
    doc["placement"] = cp.placement.tolist()
    out_dir.mkdir(parents=True, exist_ok=True)
    rows = cp.rows()
    full = {
        **doc,
        "points_file": POINTS_FILE,
        "problem": spec.to_dict(),
        "inputs": spec.inputs(),
        "version": __version__,
    }
    write_csv_atomic(out_dir / POINTS_FILE, rows, (*POINT_COLUMNS, *EXTRA_COLUMNS))
    write_text_atomic(out_dir / RESULT_FILE, dump_json(full) + "\n")
    doc["points_file"] = str(out_dir / POINTS_FILE)
    return doc


@click.command(short_help="Commanded path that lands on the seam under the welding force.")
@placement_option
@click.option(
    "--max-iter",
    type=click.IntRange(1, 1000),
    default=MAX_ITERATIONS,
    show_default=True,
    help="Most compensation iterations.",
)
@problem_options(with_bounds=False)
@out_option(f"Write {POINTS_FILE} and {RESULT_FILE} here (required).", default=None)
@json_option
def compensate(placement, max_iter, out_dir, as_json, **case):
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
    """
    if out_dir is None:
        raise click.BadParameter("is required", param_hint="--out")
    check_placement(placement, "--placement")
    spec = spec_from_options(case)
    problem = spec.build()
    with compile_notice():
        cp = compensate_placement(problem, np.array(placement), max_iter)
    doc = write_compensation(out_dir, cp, spec)
    if as_json:
        emit_json(doc)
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
    if not doc["feasible"]:
        click.echo(f"INFEASIBLE commanded path: {len(doc['failures'])} seam points fail")
        for f in doc["failures"][:5]:
            click.echo(f"    point {f['point']}: {f['text']}")
    click.echo(f"written    {doc['points_file']}, {out_dir / RESULT_FILE}")
