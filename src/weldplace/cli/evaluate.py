"""``weldplace evaluate``: S_P and feasibility of one placement."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import click
import numpy as np

from weldplace.cell.placement import UNITS, VARIABLES, check_placement
from weldplace.cli.common import check_writable, compile_notice, emit_json, placement_option
from weldplace.cli.options import case_command
from weldplace.io import write_csv_atomic
from weldplace.objective.margins import margins_lines, placement_margins, spacing_record
from weldplace.objective.part import (
    PartProblem,
    leg_records,
    leg_text,
    part_lines,
    part_record,
)
from weldplace.objective.report import POINT_COLUMNS, point_failures, point_rows
from weldplace.objective.robust import (
    RECOMMENDED_TOLERANCE,
    SAMPLES,
    SEED,
    sample_box,
    tolerance_lines,
)
from weldplace.robot.controller import convention_doc
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.stability.deflection import Z95, lateral_uncertainty

#: the box `--tolerance` samples where the case has none: ±2 mm [m], ±0.2° [°]
RECOMMENDED_BOX = (1e-3 * RECOMMENDED_TOLERANCE[0], RECOMMENDED_TOLERANCE[1])


@click.command(short_help="S_P and feasibility of one placement.")
@placement_option
@case_command(bounds=False, search=False, extra=("combine",))
@click.option(
    "--points",
    "points_file",
    type=click.Path(dir_okay=False, writable=True, path_type=Path),
    callback=lambda _ctx, _param, value: check_writable(value, "--points", False) or value,
    default=None,
    metavar="FILE.csv",
    help="Write the per-point table (joint angles, L_e, L_a2, L_a3, S, the deviation under "
    "the welding wrench in mm and the tilt error in °) to this CSV.",
)
@click.option(
    "--tolerance",
    "tolerance_check",
    is_flag=True,
    help="Also sample the placement's tolerance box (--tolerance-position, --tolerance-angle; "
    "where both are 0, the default, the recommended ±2 mm and ±0.2°): the share of "
    "--samples seeded placements in it that are feasible, S_P and mean S at "
    "p5/median/p95 and the binding constraints ranked.",
)
@click.option(
    "--samples",
    type=click.IntRange(1, 100_000),
    default=SAMPLES,
    show_default=True,
    help="Placements sampled in the tolerance box (with --tolerance).",
)
@click.option(
    "--sample-seed",
    type=click.IntRange(0),
    default=SEED,
    show_default=True,
    help="Seed of the tolerance sampling (with --tolerance).",
)
def evaluate(placement, points_file, tolerance_check, samples, sample_seed, as_json, spec, problem):
    """Stability S_P = Σ S_i (Eq. 21) and feasibility of one placement of the seam.

    Feasible means: every seam point reachable in the configuration, all joints inside
    their limits when followed continuously along the seam, and (unless --no-cell) the
    fixture and seam above the floor, outside the robot base keep-out cylinder and the
    obstacles, and the arm and tool clear of fixture, obstacles and floor.
    """
    if not all(math.isfinite(v) for v in placement):
        raise click.BadParameter("must be finite numbers", param_hint="--placement")
    check_placement(placement, "--placement")
    P = np.array(placement)
    if isinstance(problem, PartProblem):
        if tolerance_check:
            raise click.BadParameter("takes a case of one seam", param_hint="--tolerance")
        return evaluate_part(problem, spec, P, points_file, as_json)
    with compile_notice():
        ev = problem.evaluate(P)
    failures = [f for f in point_failures(problem, P, ev) if f is not None]
    counts = {}
    for f in failures:
        counts[f["reason"]] = counts.get(f["reason"], 0) + 1
    if points_file is not None:
        write_csv_atomic(points_file, point_rows(problem, P, ev), POINT_COLUMNS)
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
        "jumps": int(ev.jumps[0]),
        "collisions": int(ev.collisions[0]),
        "failure_counts": counts,
        "failures": failures,
        "cell_violation": float(ev.cell_violation[0]),
        "violation": float(ev.violation[0]),
        "configuration": CONFIGURATIONS[int(ev.configuration[0])],
        "min_theta5_deg": th5 if math.isfinite(th5) else None,
        "weakest_point": weakest,
        "S_min": float(np.nanmin(S)) if weakest else None,
        "max_lateral_deviation_mm": float(ev.max_lateral_deviation_mm[0]) if feasible else None,
        "lateral_model": "linear",  # Δx = J K⁻¹ Jᵀ W (docs/model.md §9); compensate: fk_deflected
        "torque_Nm": spec.torque_Nm,
        "placement": list(placement),
        "robot": problem.robot.name,
        "seam": problem.seam.name,
        "cell": spec.cell,
        "angle_convention": convention_doc(problem.robot),
        "points_file": None if points_file is None else str(points_file),
        **problem.collision_record(),  # issue #22: say when a check is off
    }
    if feasible:  # ± from the robot file's stiffness uncertainty, where it gives one
        lat = ev.deviation_mm[0, :, 1]
        doc.update(lateral_uncertainty(problem.robot, ev.q[0], lat, problem.force, problem.torque))
    doc |= own_margins(problem, P, ev, doc["S_P"])  # issue #22: mean S, spacing, margins
    doc["legs"] = leg_records(problem, ev)  # issue #26: a bad leg cannot hide in a sum
    if tolerance_check:  # issue #22: how robust the placement is
        box = problem if problem.robust else replace(problem, tolerance=RECOMMENDED_BOX)
        with compile_notice():
            doc["tolerance"] = sample_box(box, P, samples, sample_seed)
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
        click.echo(
            f"deviation  largest |lateral| {doc['max_lateral_deviation_mm']:.2f} mm under the "
            "welding wrench (docs/model.md §9)"
        )
        if "max_lateral_deviation_std_mm" in doc:
            click.echo(
                f"           ± {Z95 * doc['max_lateral_deviation_std_mm']:.2f} mm (95 %, the robot "
                "file's stiffness uncertainty)"
            )
    else:
        click.echo("INFEASIBLE")
        for reason, count in counts.items():
            click.echo(f"  {reason}: {count} of {problem.n_points} seam points")
        for f in failures[:5]:
            click.echo(f"    point {f['point']}: {f['text']}")
        if len(failures) > 5:
            click.echo(f"    ... {len(failures) - 5} more (--points FILE.csv lists every point)")
        if doc["cell_violation"] > 0:
            click.echo(
                f"  cell intrusion of fixture or seam (floor, robot keep-out, obstacles): "
                f"{1e3 * doc['cell_violation']:.1f} mm"
            )
    if len(doc["legs"]) > 1:
        for leg in doc["legs"]:
            click.echo(f"legs       {leg_text(leg)}")
    echo_margins(doc)
    if tolerance_check:
        for line in tolerance_lines(doc["tolerance"]):
            click.echo(line)
    if problem.collision_note:
        click.echo(f"collision  not checked: {problem.collision_note}")
    if points_file is not None:
        click.echo(f"per-point table: {points_file}")


def own_margins(problem, P: np.ndarray, ev, S_P: float | None) -> dict:
    """The JSON keys of issue #22 (deliverables 4 and 6): ``mean_S``, ``spacing_mm`` (with
    ``n_points``) and ``margins`` (`objective.margins.placement_margins`)."""
    return {**spacing_record(problem, S_P), "margins": placement_margins(problem, P, ev)}


def echo_margins(doc: dict) -> None:
    """The text lines of `own_margins`."""
    mean = "" if doc["mean_S"] is None else f"mean S {doc['mean_S']:.4f} over "
    click.echo(f"spacing    {mean}{doc['n_points']} points at {doc['spacing_mm']:.3g} mm")
    for line in margins_lines(doc["margins"], [f"q{j}" for j in range(1, 7)]):
        click.echo(f"margins    {line}")


def evaluate_part(part: PartProblem, spec, P: np.ndarray, points_file, as_json: bool) -> None:
    """``evaluate`` of a case of several seams (issue #26): the part feasible only where
    every seam is; per seam its record (`objective.part.seam_record`: S_P, mean S, legs),
    its failures and margins; ``--points``: every seam's rows with a ``seam`` column."""
    with compile_notice():
        ev = part.evaluate(P)
    rec = part_record(part, ev)
    for s, p, e in zip(rec["seams"], part.problems, ev.seams, strict=True):
        failures = [f for f in point_failures(p, P, e) if f is not None]
        counts = {}
        for f in failures:
            counts[f["reason"]] = counts.get(f["reason"], 0) + 1
        s |= {"failure_counts": counts, "failures": failures}
        s["margins"] = placement_margins(p, P, e)
    if points_file is not None:
        rows = [
            {"seam": k, **row}
            for k, (p, e) in enumerate(zip(part.problems, ev.seams, strict=True), start=1)
            for row in point_rows(p, P, e)
        ]
        write_csv_atomic(points_file, rows, ("seam", *POINT_COLUMNS))
    feasible = rec["feasible"]
    doc = {
        "feasible": feasible,
        "S_P": rec["S_P_sum"],
        "S_P_reachable": float(ev.S_P_sum[0]),
        "n_points": part.n_points,
        "ik_violations": int(ev.ik_violations[0]),
        "jumps": int(ev.jumps[0]),
        "collisions": int(ev.collisions[0]),
        "cell_violation": float(ev.cell_violation[0]),
        "violation": float(ev.violation[0]),
        "configuration": ev.configuration_names()[0],
        **rec,
        "lateral_model": "linear",
        "placement": [float(v) for v in P],
        "robot": part.robot.name,
        "cell": spec.cell,
        "angle_convention": convention_doc(part.robot),
        "points_file": None if points_file is None else str(points_file),
        **part.collision_record(),
    }
    if as_json:
        emit_json(doc)
        return
    text = ", ".join(f"{v}={x:g} {u}" for v, x, u in zip(VARIABLES, P, UNITS, strict=True))
    click.echo(f"placement  {text}")
    click.echo(f"robot      {part.robot.name}")
    n = part.n_seams
    if feasible:
        click.echo(
            f"part       {n} seams, {part.n_points} points, feasible for all: S_P sum "
            f"{rec['S_P_sum']:.4f}, weakest seam {rec['weakest_seam']} (mean S "
            f"{rec['weakest_mean_S']:.4f}); combine {rec['combine']}: {rec['value']:.4f}"
        )
        click.echo(
            f"deviation  largest |lateral| {rec['max_lateral_deviation_mm']:.2f} mm over all "
            "seams under the welding wrench (docs/model.md §9)"
        )
    else:
        bad = [k for k, s in enumerate(rec["seams"], start=1) if not s["feasible"]]
        click.echo(
            f"INFEASIBLE   {len(bad)} of {n} seams infeasible (seam {', '.join(map(str, bad))})"
        )
    for line in part_lines(rec):
        click.echo(line)
    for k, s in enumerate(rec["seams"], start=1):
        for reason, count in s["failure_counts"].items():
            click.echo(f"  seam {k} {reason}: {count} of {s['n_points']} seam points")
        for f in s["failures"][:3]:
            click.echo(f"    seam {k} point {f['point']}: {f['text']}")
    if part.collision_note:
        click.echo(f"collision  not checked: {part.collision_note}")
    if points_file is not None:
        click.echo(f"per-point table: {points_file}")
