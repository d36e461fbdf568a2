"""``weldplace optimize``: the best placement of the weldment for the robot."""

from __future__ import annotations

import sys
from dataclasses import replace

import click
import numpy as np

from weldplace import __version__
from weldplace.case.file import Case, write_case_folder
from weldplace.cell.placement import UNITS, VARIABLES, placement_pose
from weldplace.cli.common import (
    POSITIVE,
    SEED,
    Finite,
    compile_notice,
    emit_json,
    json_option,
    out_option,
)
from weldplace.cli.options import case_from_context, problem_options, spec_from_options
from weldplace.files import dump_json
from weldplace.io import write_csv_atomic, write_text_atomic
from weldplace.objective.problem import OBJECTIVES, STABILITY
from weldplace.objective.report import POINT_COLUMNS, point_rows
from weldplace.optimize import METHODS
from weldplace.optimize.settings import coerce
from weldplace.robot.controller import convention_doc
from weldplace.study.run import DEFAULT_METHOD, PAPER_BUDGET, make_optimizer, optimize_placement


def parse_settings(items: tuple[str, ...]) -> dict[str, str]:
    """``KEY=VALUE`` pairs → dict of text values (typed by `optimize.settings.coerce`)."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise click.BadParameter(f"expected KEY=VALUE, got {item!r}", param_hint="--set")
        out[key.strip()] = value.strip()
    return out


method_option = click.option(
    "--method",
    type=click.Choice(list(METHODS)),
    default=DEFAULT_METHOD,
    show_default=True,
    help="Optimizer. multistart (default) reaches within 1 % of the best known S_P in at "
    "least 95 % of seeds on every built-in seam and a suite of 12 others; pso and ddpso "
    "are the paper's methods.",
)
set_option = click.option(
    "--set",
    "settings",
    multiple=True,
    metavar="KEY=VALUE",
    help="Optimizer setting, e.g. --set T_s=20 for ddpso or --set popsize=20 for de. Repeatable.",
)
budget_option = click.option(
    "--budget",
    type=click.IntRange(1, 10**9),
    default=PAPER_BUDGET,
    show_default=True,
    metavar="EVALS",
    help="Objective evaluations (placements) per run; the paper uses 50 × 500.",
)


@click.command(short_help="Best placement of the weldment (default method multistart).")
@method_option
@click.option("--seed", type=SEED, default=0, show_default=True, help="Random seed of the run.")
@click.option(
    "--budget",
    type=click.IntRange(min=1),
    default=None,
    metavar="EVALS",
    help="Objective evaluations (placements) of the run. Default: the method's own, "
    "750,000 for multistart (about 2-4 s), 25,000 (the paper's 50 × 500) for the others.",
)
@set_option
@click.option(
    "--objective",
    type=click.Choice(OBJECTIVES),
    default=STABILITY,
    show_default=True,
    help="stability: maximise S_P (the paper's); deviation: minimise the largest lateral "
    "deviation of the tool from the seam under the welding wrench [mm] (docs/model.md §9).",
)
@click.option(
    "--compensate",
    "with_compensation",
    is_flag=True,
    help="Also write the compensated path of the optimum into --out (weldplace compensate).",
)
@click.option(
    "--max-iter",
    "compensate_max_iter",
    type=click.IntRange(1, 1000),
    default=None,
    metavar="N",
    help="Most compensation iterations with --compensate (default: weldplace compensate's).",
)
@problem_options()
@click.option(
    "--min-frequency-margin",
    "min_frequency_margin",
    type=Finite(0.0, 100.0, min_open=True),
    default=None,
    metavar="PCT",
    help="Resonance constraint: every one of the lowest three natural frequencies at least "
    "PCT % away from every harmonic k = 1…5 of --rpm, at every seam point (needs link "
    "inertias in the robot file; fsw-heavy's are estimates).",
)
@click.option(
    "--rpm",
    type=POSITIVE,
    default=2200.0,
    show_default=True,
    help="Spindle speed [rpm] for --min-frequency-margin.",
)
@out_option("Write result.json (placement, settings, seed, version) and points.csv.")
@json_option
def optimize(
    method,
    seed,
    budget,
    settings,
    objective,
    with_compensation,
    compensate_max_iter,
    min_frequency_margin,
    rpm,
    out_dir,
    as_json,
    **case,
):
    """Search the placement P_w = [x, y, z, A, B, C] that maximises S_P (Eq. 21).

    Infeasible placements (IK, joint limits, continuity, cell) rank below every feasible
    one (Deb's rules). Runs are reproducible: the same seed gives the same result.
    """
    from_file = case_from_context()
    base = from_file.settings if from_file is not None and from_file.method == method else {}
    opts = coerce(method, {**base, **parse_settings(settings)}, "--set")
    if with_compensation and out_dir is None:
        raise click.BadParameter(
            "needs --out DIR for the compensated path", param_hint="--compensate"
        )
    if compensate_max_iter is not None and not with_compensation:
        raise click.BadParameter("applies to --compensate only", param_hint="--max-iter")
    spec = replace(spec_from_options(case), objective=objective)
    if min_frequency_margin is not None:  # resonance constraint (issue #13)
        spec = replace(spec, min_frequency_margin_pct=min_frequency_margin, spindle_rpm=rpm)
    problem = spec.build()
    show = sys.stderr.isatty() and not as_json
    with compile_notice():
        problem.evaluate(problem.bounds.lo)
    if budget is None:
        budget = make_optimizer(method, opts).default_budget
    if show:
        with click.progressbar(
            length=budget, label=f"{method}, seed {seed}", file=sys.stderr, show_eta=True
        ) as bar:
            state = {"done": 0}

            def progress(nfev, _best):
                bar.update(nfev - state["done"])
                state["done"] = nfev

            run = optimize_placement(problem, method, seed, budget, opts, progress)
    else:
        run = optimize_placement(problem, method, seed, budget, opts)
    record = run.record()
    doc = {
        "method": method,
        "seed": seed,
        "placement": record["placement"],
        "S_P": record["S_P"],
        "nfev": record["nfev"],
        "feasible": record["feasible"],
        "objective": objective,
        "max_lateral_deviation_mm": record["max_lateral_deviation_mm"],
        "lateral_model": "linear",  # Δx = J K⁻¹ Jᵀ W (docs/model.md §9); compensate: fk_deflected
        "configuration": record["configuration"],
        "agreement": record["agreement"],
        "elapsed_s": record["elapsed_s"],
    }
    if min_frequency_margin is not None:
        doc["min_frequency_margin_pct"], doc["rpm"] = min_frequency_margin, rpm
    cp = None
    if out_dir is not None and with_compensation and record["feasible"]:
        # before anything is written: a compensation that fails leaves no folder behind
        from weldplace.objective.compensate import compensate_placement
        from weldplace.stability.compensation import MAX_ITERATIONS

        cp = compensate_placement(problem, run.result.x, compensate_max_iter or MAX_ITERATIONS)
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        full = {
            **record,
            "budget": budget,
            "problem": spec.to_dict(),
            "inputs": spec.inputs(),
            "version": __version__,
            "pose_matrix": placement_pose(np.array(record["placement"])).tolist(),
            "angle_convention": convention_doc(problem.robot),  # of points.csv
        }
        full["case"] = write_case_folder(out_dir, Case(spec, method, seed, budget, opts)).name
        write_text_atomic(out_dir / "result.json", dump_json(full) + "\n")
        write_csv_atomic(
            out_dir / "points.csv", point_rows(problem, run.result.x, run.evaluation), POINT_COLUMNS
        )
        doc["out"] = str(out_dir)
        if cp is not None:
            from weldplace.cli.compensate import write_compensation

            comp = write_compensation(out_dir, cp, spec)
            doc["compensation"] = {
                k: comp[k]
                for k in (
                    "residual_before_mm",
                    "residual_after_mm",
                    "max_lateral_before_mm",
                    "max_lateral_after_mm",
                    "lateral_model",
                    "iterations",
                    "feasible",
                    "points_file",
                )
            }
    if as_json:
        emit_json(doc)
        return
    x = record["placement"]
    click.echo(
        f"method     {method} (seed {seed}), {record['nfev']} evaluations, "
        f"{record['elapsed_s']:.1f} s"
    )
    click.echo(
        "placement  "
        + ", ".join(f"{v} = {val:.4g} {u}" for v, val, u in zip(VARIABLES, x, UNITS, strict=True))
    )
    if record["feasible"]:
        click.echo(
            f"S_P        {record['S_P']:.2f} over {problem.n_points} seam points "
            f"(mean S {record['S_P'] / problem.n_points:.4f}), {record['configuration']}"
        )
        click.echo(
            f"deviation  largest |lateral| {record['max_lateral_deviation_mm']:.4f} mm under "
            f"the welding wrench (objective: {objective})"
        )
    else:
        click.echo(
            "INFEASIBLE: no feasible placement found within the budget "
            f"({record['ik_violations']} seam points fail, cell intrusion "
            f"{1e3 * record['cell_violation']:.0f} mm)"
        )
    ag = record["agreement"]
    if ag is not None:
        click.echo(
            f"agreement  {ag['agreeing']} of {ag['restarts']} independent restarts reach this "
            f"S_P within {100 * ag['within']:g} %"
        )
    if out_dir is not None:
        click.echo(
            f"written    {out_dir / 'result.json'}, {out_dir / 'points.csv'}, "
            f"{out_dir / 'case.toml'} (replay: weldplace optimize --case {out_dir / 'case.toml'})"
        )
    if "compensation" in doc:
        c = doc["compensation"]
        click.echo(
            f"compensated residual {c['residual_before_mm']:.3f} mm → "
            f"{c['residual_after_mm']:.1e} mm in {c['iterations']} iteration(s): {c['points_file']}"
        )
