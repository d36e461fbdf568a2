"""``weldplace pareto``: S_P against the largest lateral deviation (docs/model.md §9)."""

from __future__ import annotations

import sys
import time

import click
import numpy as np

from weldplace.cli.common import compile_notice, emit_json
from weldplace.cli.cost import announce_cost, yes_option
from weldplace.cli.options import case_command, field_option
from weldplace.report.deflection import pareto_figure_bytes
from weldplace.results import pareto as files
from weldplace.results.common import printed
from weldplace.study.cost import duration, estimate_pareto
from weldplace.study.pareto import (
    DEFAULT_GENERATIONS,
    DEFAULT_POP,
    DEFAULT_SAMPLES,
    pareto_front,
)

RESULT_FILE, FRONT_FILE = files.RESULT_FILE, files.FRONT_FILE


@click.command(short_help="Front of S_P against the largest lateral deviation (NSGA-II).")
@field_option("seed", note="Of NSGA-II, the random placements and the extremes' searches.")
@click.option(
    "--pop",
    "pop_size",
    type=click.IntRange(4, 10_000),
    default=DEFAULT_POP,
    show_default=True,
    help="NSGA-II population size.",
)
@click.option(
    "--generations",
    type=click.IntRange(1, 100_000),
    default=DEFAULT_GENERATIONS,
    show_default=True,
    help="NSGA-II generations.",
)
@click.option(
    "--samples",
    type=click.IntRange(10, 10**6),
    default=DEFAULT_SAMPLES,
    show_default=True,
    help="Uniform random placements for the rank correlation (the feasible ones count).",
)
@click.option(
    "--extremes/--no-extremes",
    default=True,
    show_default=True,
    help="Also optimise each objective alone (multistart) and add both optima.",
)
@case_command(
    out=f"Write {RESULT_FILE}, {FRONT_FILE} and pareto.png/svg here (required).",
    out_required=True,
)
@yes_option
def pareto(seed, pop_size, generations, samples, extremes, out_dir, long_ok, as_json, spec):
    """Placements that trade the paper's S_P against the largest lateral deviation of the
    tool from the seam [mm] (docs/model.md §9): the non-dominated front (pymoo NSGA-II, the
    population evaluated in one batched call per generation), and Spearman's rank
    correlation of the two over random feasible placements — does the paper's index pick
    placements that also deviate least? (A negative coefficient: higher S_P, smaller
    deviation.)
    """
    problem = spec.build()
    t0 = time.perf_counter()
    with compile_notice():
        problem.evaluate(problem.bounds.lo)
    cost = estimate_pareto(problem, pop_size, generations, samples, extremes)  # issue #28
    announce_cost(cost, "--pop, --generations, --samples, --spacing", long_ok)
    show = sys.stderr.isatty() and not as_json

    def say(text):
        click.echo(f"{text}... (estimated {duration(cost.seconds)} in all)", err=True)

    res = pareto_front(
        problem, seed, pop_size, generations, samples, extremes, say if show else None
    )
    elapsed = time.perf_counter() - t0
    settings = {"pop": pop_size, "generations": generations, "samples": samples}
    record = files.pareto_record(res, spec, seed, settings | {"extremes": extremes}, elapsed)
    record |= {"estimated_s": cost.seconds, **problem.collision_record()}
    files.write_pareto(out_dir, record, pareto_figure_bytes(record))
    doc = printed(record, out_dir, ("files",))
    front = doc["front"]
    if as_json:
        emit_json(doc)
        return
    click.echo(
        f"front      {len(front)} non-dominated placements ({res.nfev} evaluations, "
        f"{elapsed:.1f} s)"
    )
    for name in ("stability", "deviation"):
        e = doc[f"{name}_optimal"]
        click.echo(
            f"{name:<10} S_P {e['S_P']:.2f}, largest lateral deviation "
            f"{e['max_lateral_deviation_mm']:.4f} mm at {np.round(e['placement'], 4).tolist()}"
        )
    if res.spearman_note:
        click.echo(f"spearman   {res.spearman_note}")
    else:
        click.echo(
            f"spearman   {res.spearman:+.3f} (p = {res.spearman_p:.2g}) over "
            f"{res.samples_feasible} random feasible placements of {res.samples}"
        )
    if problem.collision_note:
        click.echo(f"collision  not checked: {problem.collision_note}")
    click.echo(f"written    {', '.join(doc['files'])}")
