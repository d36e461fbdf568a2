"""``weldplace pareto``: S_P against the largest lateral deviation (docs/model.md §9)."""

from __future__ import annotations

import sys
import time

import click
import numpy as np

from weldplace import __version__
from weldplace.cli.common import SEED, compile_notice, emit_json, json_option, out_option
from weldplace.cli.options import problem_options, spec_from_options
from weldplace.files import dump_json
from weldplace.io import write_csv_atomic, write_text_atomic
from weldplace.study.pareto import (
    DEFAULT_GENERATIONS,
    DEFAULT_POP,
    DEFAULT_SAMPLES,
    pareto_front,
)

RESULT_FILE = "pareto.json"
FRONT_FILE = "pareto_front.csv"
FRONT_COLUMNS = ("x_m", "y_m", "z_m", "A_deg", "B_deg", "C_deg", "S_P", "max_lateral_deviation_mm")


def _entry(P, S_P, dev) -> dict:
    return {
        "placement": [float(v) for v in P],
        "S_P": float(S_P),
        "max_lateral_deviation_mm": float(dev),
    }


@click.command(short_help="Front of S_P against the largest lateral deviation (NSGA-II).")
@click.option("--seed", type=SEED, default=0, show_default=True, help="Random seed.")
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
@problem_options()
@out_option(f"Write {RESULT_FILE}, {FRONT_FILE} and pareto.png/svg here (required).")
@json_option
def pareto(seed, pop_size, generations, samples, extremes, out_dir, as_json, **case):
    """Placements that trade the paper's S_P against the largest lateral deviation of the
    tool from the seam [mm] (docs/model.md §9): the non-dominated front (pymoo NSGA-II, the
    population evaluated in one batched call per generation), and Spearman's rank
    correlation of the two over random feasible placements — does the paper's index pick
    placements that also deviate least? (A negative coefficient: higher S_P, smaller
    deviation.)
    """
    if out_dir is None:
        raise click.BadParameter("is required", param_hint="--out")
    spec = spec_from_options(case)
    problem = spec.build()
    t0 = time.perf_counter()
    with compile_notice():
        problem.evaluate(problem.bounds.lo)
    show = sys.stderr.isatty() and not as_json
    say = (lambda text: click.echo(text + "...", err=True)) if show else None
    res = pareto_front(problem, seed, pop_size, generations, samples, extremes, say)
    elapsed = time.perf_counter() - t0
    front = [_entry(*a) for a in zip(res.placements, res.S_P, res.max_lateral_mm, strict=True)]
    i_s, i_d = int(np.argmax(res.S_P)), int(np.argmin(res.max_lateral_mm))
    doc = {
        "front": front,
        "n_front": len(front),
        "stability_optimal": front[i_s],
        "deviation_optimal": front[i_d],
        "spearman": res.spearman,
        "spearman_p": res.spearman_p,
        **(
            {"spearman_note": res.spearman_note, "spearman_p_note": res.spearman_note}
            if res.spearman_note
            else {}
        ),
        "samples": res.samples,
        "samples_feasible": res.samples_feasible,
        "nfev": res.nfev,
        "seed": seed,
        "settings": {
            "pop": pop_size,
            "generations": generations,
            "samples": samples,
            "extremes": extremes,
        },
        "elapsed_s": elapsed,
    }
    _write(out_dir, doc, res, spec)
    doc["files"] = [str(out_dir / f) for f in (RESULT_FILE, FRONT_FILE, "pareto.png", "pareto.svg")]
    if as_json:
        emit_json(doc)
        return
    click.echo(
        f"front      {len(front)} non-dominated placements ({res.nfev} evaluations, "
        f"{elapsed:.1f} s)"
    )
    for name, e in (("stability", front[i_s]), ("deviation", front[i_d])):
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
    click.echo(f"written    {', '.join(doc['files'])}")


def _write(out_dir, doc, res, spec) -> None:
    """The figure, the front table, then the JSON that says the run is complete."""
    out_dir.mkdir(parents=True, exist_ok=True)
    write_figure(out_dir, doc, res.sample_S_P, res.sample_max_lateral_mm)
    write_front(out_dir, doc["front"])
    full = {
        **doc,
        "sample_S_P": res.sample_S_P.tolist(),
        "sample_max_lateral_deviation_mm": res.sample_max_lateral_mm.tolist(),
        "problem": spec.to_dict(),
        "inputs": spec.inputs(),
        "version": __version__,
    }
    write_text_atomic(out_dir / RESULT_FILE, dump_json(full) + "\n")


def write_figure(out_dir, doc, sample_S_P, sample_dev) -> list[str]:
    """pareto.png and pareto.svg of the front in ``doc`` and the random samples."""
    from weldplace.io import write_bytes_atomic
    from weldplace.plots.deflection import pareto_figure

    s, d = doc["stability_optimal"], doc["deviation_optimal"]
    front = doc["front"]
    fig = pareto_figure(
        np.array([e["S_P"] for e in front], dtype=float),
        np.array([e["max_lateral_deviation_mm"] for e in front], dtype=float),
        np.asarray(sample_S_P, dtype=float),
        np.asarray(sample_dev, dtype=float),
        (s["S_P"], s["max_lateral_deviation_mm"]),
        (d["S_P"], d["max_lateral_deviation_mm"]),
    )
    names = []
    for ext in ("png", "svg"):
        write_bytes_atomic(
            out_dir / f"pareto.{ext}", lambda fh, ext=ext: fig.savefig(fh, format=ext, dpi=110)
        )
        names.append(f"pareto.{ext}")
    return names


def write_front(out_dir, front) -> list[str]:
    """`FRONT_FILE`: one row per non-dominated placement."""
    rows = [
        dict(
            zip(
                FRONT_COLUMNS,
                (*e["placement"], e["S_P"], e["max_lateral_deviation_mm"]),
                strict=True,
            )
        )
        for e in front
    ]
    write_csv_atomic(out_dir / FRONT_FILE, rows, FRONT_COLUMNS)
    return [FRONT_FILE]
