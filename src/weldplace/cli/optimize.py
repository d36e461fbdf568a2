"""``weldplace optimize``: the best placement of the weldment for the robot."""

from __future__ import annotations

import sys

import click

from weldplace.case.file import Case
from weldplace.cell.placement import UNITS, VARIABLES, shown
from weldplace.cli.common import (
    compile_notice,
    emit_json,
)
from weldplace.cli.cost import announce_cost, yes_option
from weldplace.cli.options import (
    ON_REQUEST,
    case_command,
    case_from_context,
    field_option,
)
from weldplace.objective.part import SUM, PartProblem, leg_text, part_lines
from weldplace.objective.robust import tolerance_lines
from weldplace.optimize.settings import coerce
from weldplace.results import compensate as comp_files
from weldplace.results import run as run_files
from weldplace.results.common import printed
from weldplace.study.cost import duration, estimate_run
from weldplace.study.run import make_optimizer, optimize_placement

#: keys of the JSON that result.json carries too (issues #28, #22)
COST_KEYS = ("estimated_s", "collision_checked", "collision_checked_note")


def parse_settings(items: tuple[str, ...]) -> dict[str, str]:
    """``KEY=VALUE`` pairs → dict of text values (typed by `optimize.settings.coerce`)."""
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise click.BadParameter(f"expected KEY=VALUE, got {item!r}", param_hint="--set")
        out[key.strip()] = value.strip()
    return out


set_option = click.option(
    "--set",
    "settings",
    multiple=True,
    metavar="KEY=VALUE",
    help="Optimizer setting, e.g. --set T_s=20 for ddpso or --set popsize=20 for de. Repeatable.",
)


@click.command(short_help="Best placement of the weldment (default method multistart).")
@field_option("method")
@field_option("seed")
@field_option("budget", note="Multistart stops when its restarts finish: about 5-8 s (2 cores).")
@set_option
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
@case_command(
    extra=ON_REQUEST, out="Write result.json (placement, settings, seed, version) and points.csv."
)
@yes_option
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
    long_ok,
    as_json,
    spec,
    problem,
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
    show = sys.stderr.isatty() and not as_json
    with compile_notice():
        problem.evaluate(problem.bounds.lo)
    if budget is None:
        budget = make_optimizer(method, opts).default_budget
    cost = estimate_run(problem, method, budget, opts)  # issue #28: say what it will cost
    announce_cost(cost, "--budget, --spacing", long_ok)
    if show:
        label = f"{method}, seed {seed}, estimated {duration(cost.seconds)}"
        with click.progressbar(length=budget, label=label, file=sys.stderr, show_eta=True) as bar:
            state = {"done": 0}

            def progress(nfev, _best):
                bar.update(nfev - state["done"])
                state["done"] = nfev

            run = optimize_placement(problem, method, seed, budget, opts, progress)
    else:
        run = optimize_placement(problem, method, seed, budget, opts)
    extra = {"estimated_s": cost.seconds, **problem.collision_record()}
    if min_frequency_margin is not None:
        extra |= {"min_frequency_margin_pct": min_frequency_margin, "rpm": rpm}
    record = run_files.run_record(run, spec, problem, budget, extra)
    cp = None
    if out_dir is not None and with_compensation and record["feasible"]:
        # before anything is written: a compensation that fails leaves no folder behind
        from weldplace.objective.compensate import compensate_part, compensate_placement
        from weldplace.stability.compensation import MAX_ITERATIONS

        how = compensate_part if isinstance(problem, PartProblem) else compensate_placement
        cp = how(problem, run.result.x, compensate_max_iter or MAX_ITERATIONS)
    if out_dir is not None:
        if cp is not None:
            comp = comp_files.write_compensation(out_dir, cp, spec)
            record["compensation"] = {k: comp[k] for k in run_files.COMPENSATION_KEYS}
        record = run_files.write_run(
            out_dir, record, run, problem, Case(spec, method, seed, budget, opts)
        )
    doc = printed(record, out_dir, run_files.PATH_KEYS)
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
        + ", ".join(
            f"{v} = {shown(val, u)} {u}" for v, val, u in zip(VARIABLES, x, UNITS, strict=True)
        )
    )
    if isinstance(problem, PartProblem):
        echo_part(record, objective)
    elif record["feasible"]:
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
    if len(record.get("legs", ())) > 1:
        for leg in record["legs"]:
            click.echo(f"legs       {leg_text(leg)}")
    if "tolerance" in record:
        for line in tolerance_lines(record["tolerance"]):
            click.echo(line)
    if problem.collision_note:
        click.echo(f"collision  not checked: {problem.collision_note}")
    ag = record["agreement"]
    if ag is not None:
        click.echo(
            f"agreement  {ag['agreeing']} of {ag['restarts']} independent restarts reach this "
            f"S_P within {100 * ag['within']:g} %"
        )
    if out_dir is not None:
        click.echo(
            f"written    {out_dir / run_files.RESULT_FILE}, {out_dir / run_files.POINTS_FILE}, "
            f"{out_dir / record['case']} (replay: weldplace optimize --case "
            f"{out_dir / record['case']})"
        )
    if "compensation" in doc:
        c = doc["compensation"]
        click.echo(
            f"compensated residual {c['residual_before_mm']:.3f} mm → "
            f"{c['residual_after_mm']:.1e} mm in {c['iterations']} iteration(s): {c['points_file']}"
        )


def echo_part(record: dict, objective: str) -> None:
    """The text of a part's run (issue #26): the combined objective, one line per seam
    (the weakest marked) and per leg where a seam has corners."""
    n = record["n_seams"]
    if record["feasible"]:
        value = (
            f"sum of S_P {record['S_P_sum']:.2f}"
            if record["combine"] == SUM
            else f"weakest mean S {record['weakest_mean_S']:.4f}"
        )
        click.echo(
            f"part       {n} seams, {record['n_points']} points, feasible for all; objective "
            f"{objective}, combine {record['combine']}: {value}"
        )
        click.echo(
            f"S_P        sum {record['S_P_sum']:.2f}; weakest seam {record['weakest_seam']} "
            f"(mean S {record['weakest_mean_S']:.4f})"
        )
        click.echo(
            f"deviation  largest |lateral| {record['max_lateral_deviation_mm']:.4f} mm over all "
            "seams under the welding wrench"
        )
    else:
        bad = sum(not s["feasible"] for s in record["seams"])
        click.echo(
            f"INFEASIBLE: no placement feasible for all {n} seams found within the budget "
            f"({bad} of {n} seams infeasible at the best found)"
        )
    for line in part_lines(record):
        click.echo(line)
