"""``weldplace report`` and ``weldplace landscape``: pictures an engineer can show."""

from __future__ import annotations

import sys
from pathlib import Path

import click
import numpy as np

from weldplace.cell.placement import VARIABLES
from weldplace.cli.common import FINITE, compile_notice, emit_json, json_option
from weldplace.cli.options import case_command


@click.command(short_help="Self-contained HTML report of a results folder.")
@click.argument("folder", type=click.Path(exists=True, file_okay=False, path_type=Path))
@json_option
def report(folder, as_json):
    """Write FOLDER/report.html for a run (optimize --out), a study (study --out), a
    Pareto front (pareto --out), a positioner (positioner --out), a compensated path
    (compensate --out) or a workspace map (map --out) folder.

    One self-contained file: setup, best placement (P_w and the 4×4 matrix), weakest seam
    points, statistics beside the paper's, the figures embedded and the interactive 3D
    cell view (as `weldplace view`; plotly.js inside, so the file is about 5 MB larger).
    """
    from weldplace.objective.spec import ProblemSpec
    from weldplace.report.html import build_report

    with compile_notice():  # load (or, the first time, compile) the objective
        ProblemSpec().build().evaluate(np.zeros(6))
    out = build_report(folder)
    figures = out.parent / "figures"
    if as_json:
        emit_json({"report": str(out), "figures": str(figures) if figures.is_dir() else None})
        return
    click.echo(f"report: {out}")
    if figures.is_dir():
        click.echo(f"figures (PNG, SVG): {figures}/")


@click.command(short_help="Interactive 3D view of a results folder (FOLDER/view.html).")
@click.argument("folder", type=click.Path(exists=True, file_okay=False, path_type=Path))
@json_option
def view(folder, as_json):
    """Write FOLDER/view.html: the cell in 3D that you can turn, zoom and scrub along
    the weld, offline (plotly.js is inside the file, about 5 MB).

    The robot is drawn with its links as solids (the robot file's collision capsules,
    on a thin skeleton between joint origins) at the seam point the slider picks; the
    fixture, floor, keep-out cylinder and obstacles; the seam coloured by S, by the
    lateral deviation under the welding wrench [mm] or by the frequency margin [%];
    hover a seam point for its index, S, L_e [N/µm], L_a2, L_a3 [m], deviation and
    joint angles [°]. FOLDER: a run, study, pareto, compensate or positioner folder
    (the positioner and the moving workpiece are drawn too), or a workspace map
    (weldplace map --out); a map.json in a results folder is shown as a translucent
    layer. `weldplace report FOLDER` embeds the same view.
    """
    import os

    from weldplace.report.view import build_view

    with compile_notice():
        out = build_view(folder)
    size = os.path.getsize(out)
    if as_json:
        emit_json({"view": str(out), "bytes": size})
        return
    click.echo(f"view: {out} ({size / 1e6:.1f} MB, opens offline in a browser)")


@click.command(short_help="S_P and feasibility over two placement variables.")
@click.option(
    "--vars",
    "vars_",
    type=(click.Choice(VARIABLES), click.Choice(VARIABLES)),
    default=("x", "z"),
    show_default=True,
    metavar="VX VY",
    help="The two placement variables of the slice.",
)
@click.option(
    "--at",
    "base",
    type=FINITE,
    nargs=6,
    default=(1.54, 0.0, 0.56, 0.0, -35.7, -18.2),
    show_default=True,
    metavar="X Y Z A B C",
    help="The placement the other variables are fixed at [m, °].",
)
@click.option(
    "--range",
    "ranges",
    type=(click.Choice(VARIABLES), FINITE, FINITE),
    multiple=True,
    metavar="VAR LO HI",
    help="Range of a slice variable (default: its bounds).",
)
@click.option(
    "--grid",
    type=click.IntRange(5, 400),
    default=61,
    show_default=True,
    help="Grid points per axis.",
)
@case_command(
    out="Folder for the figures (PNG, SVG) and landscape.csv.", out_default=Path("landscape")
)
def landscape(vars_, base, ranges, grid, out_dir, as_json, problem):
    """S_P over two placement variables, the others fixed; infeasible regions and why.

    Writes landscape_VX_VY.png/svg (S_P, the paper's Figure 10) and feasibility_VX_VY.png/svg
    (feasible, out of reach, joint limit, joint jump, cell).
    """
    from weldplace.io import write_text_atomic
    from weldplace.objective.landscape import REASONS
    from weldplace.objective.landscape import landscape as compute
    from weldplace.plots.landscape import feasibility_figure, landscape_figure

    vx, vy = vars_
    rng = {}
    for v, lo, hi in ranges:
        if v not in vars_:
            raise click.BadParameter(
                f"{v} is not a variable of the slice ({vx}, {vy}): give --range {vx} LO HI "
                f"or --range {vy} LO HI, or --vars with {v}",
                param_hint="--range",
            )
        if v in rng:
            raise click.BadParameter(f"{v} given twice", param_hint="--range")
        rng[v] = (lo, hi)
    show = sys.stderr.isatty() and not as_json
    bar = click.progressbar(length=grid, label="landscape", file=sys.stderr) if show else None

    def progress(done, _total):
        if bar is not None:
            bar.update(1)

    with compile_notice():
        ls = compute(problem, vx, vy, np.array(base), rng.get(vx), rng.get(vy), grid, progress)
    if bar is not None:
        bar.render_finish()
    out_dir.mkdir(parents=True, exist_ok=True)
    files = []
    for name, fig in (("landscape", landscape_figure(ls)), ("feasibility", feasibility_figure(ls))):
        for ext in ("png", "svg"):
            p = out_dir / f"{name}_{vx}_{vy}.{ext}"
            fig.savefig(p, dpi=110)
            files.append(str(p))
    lines = [f"{vx},{vy},S_P,reason"]
    for j, yv in enumerate(ls.y):
        for i, xv in enumerate(ls.x):
            s = "" if np.isnan(ls.S_P[j, i]) else f"{ls.S_P[j, i]:.6f}"
            lines.append(f"{xv:.6g},{yv:.6g},{s},{REASONS[ls.reason[j, i]]}")
    write_text_atomic(out_dir / f"landscape_{vx}_{vy}.csv", "\n".join(lines) + "\n")
    files.append(str(out_dir / f"landscape_{vx}_{vy}.csv"))
    feasible = int(np.isfinite(ls.S_P).sum())
    best = float(np.nanmax(ls.S_P)) if feasible else None
    if as_json:
        emit_json(
            {
                "vars": [vx, vy],
                "grid": grid,
                "feasible": feasible,
                "best_S_P": best,
                "counts": {r: int(np.sum(ls.reason == k)) for k, r in enumerate(REASONS)},
                "files": files,
            }
        )
        return
    click.echo(
        f"{feasible} of {grid * grid} placements feasible"
        + ("" if best is None else f", best S_P in the slice {best:.2f}")
    )
    click.echo("written: " + ", ".join(files))
