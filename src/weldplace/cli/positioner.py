"""``weldplace positioner``: move the part during the weld (docs/model.md §10)."""

from __future__ import annotations

import math
import sys
import time
from dataclasses import replace

import click
import numpy as np

from weldplace import __version__
from weldplace.cli.common import (
    FINITE,
    SEED,
    Finite,
    compile_notice,
    emit_json,
    json_option,
    out_option,
)
from weldplace.cli.options import problem_options, spec_from_options
from weldplace.objective.problem import AUTO
from weldplace.positioner.model import DEFAULT_POSITIONER
from weldplace.robot.controller import convention_doc
from weldplace.robot.ik import CONFIGURATIONS, DEFAULT_CONFIGURATION


class _Stages:
    """A progress bar per stage on stderr (only on a terminal, never with --json)."""

    def __init__(self, show: bool):
        self.show, self.bar, self.label, self.done = show, None, None, 0

    def __call__(self, label: str, done: int, total: int) -> None:
        if not self.show:
            return
        if label != self.label:
            self.close()
            self.bar = click.progressbar(length=total, label=label, file=sys.stderr)
            self.bar.render_progress()
            self.label, self.done = label, 0
        self.bar.update(done - self.done)
        self.done = done

    def close(self) -> None:
        if self.bar is not None:
            self.bar.render_finish()
            self.bar = None


def _gain(new, old) -> float | None:
    if new is None or old is None or old == 0:
        return None
    return 100.0 * (new - old) / old


@click.command(short_help="Coordinated weld on a positioner against the static baseline.")
@click.option(
    "--positioner",
    "positioner_spec",
    default=DEFAULT_POSITIONER,
    show_default=True,
    metavar="NAME|FILE",
    help="Built-in positioner (tilt-rotate) or a positioner TOML file.",
)
@click.option(
    "--base",
    type=FINITE,
    nargs=4,
    default=None,
    metavar="X Y Z A",
    help="Positioner base in the robot base frame: T_base = Trans(x, y, z) · Rz(A) [m, °]. "
    "Default: searched with the static baseline (within the --bound/--fix of x y z A).",
)
@click.option(
    "--mount",
    type=FINITE,
    nargs=6,
    default=(0.0,) * 6,
    show_default=True,
    metavar="X Y Z A B C",
    help="Fixture on the positioner's last frame: Trans · Rz(A) · Ry(B) · Rx(C) [m, °].",
)
@click.option(
    "--feed-rate",
    type=Finite(0.01, 1000.0),
    default=2.0,
    show_default=True,
    metavar="MM/S",
    help="Welding feed rate [mm/s]; an axis moves at most v_max · spacing / feed rate "
    "between neighbouring points.",
)
@click.option(
    "--grid-step",
    type=click.FloatRange(0.1, 90.0),
    default=5.0,
    show_default=True,
    metavar="DEG",
    help="Step of the positioner-state grid of the global search, every axis [°].",
)
@click.option("--seed", type=SEED, default=0, show_default=True, help="Seed of the static search.")
@click.option(
    "--budget",
    type=click.IntRange(min=1),
    default=None,
    metavar="EVALS",
    help="Evaluations of the static search (multistart). Default: its own, 750,000.",
)
@problem_options()
@out_option(
    "Write points.csv, positioner.json (base, mount, settings, seed, version) and figures/."
)
@json_option
def positioner(
    positioner_spec,
    base,
    mount,
    feed_rate,
    grid_step,
    seed,
    budget,
    out_dir,
    as_json,
    **case,
):
    """Positioner axes at every seam point maximising S_P = Σ S_i (coordinated weld),
    against the best static placement with the axes held still.

    T_w(q) = T_base · (positioner axes) · T_mount; every point keeps every rule of a static
    placement (one configuration, joints continuous with no step over 30°, limits, floor
    and keep-out) and the positioner its limits and speeds. Global dynamic programme over
    a grid of positioner states, then refined to 0.01°.
    """
    from weldplace.geometry import pose_xyzabc
    from weldplace.optimize import make
    from weldplace.positioner.model import load_positioner
    from weldplace.positioner.static import static_baseline
    from weldplace.positioner.weld import Linkage, check_grid_size, coordinated_weld, make_grid

    t0 = time.perf_counter()
    spec = spec_from_options(case, with_free=False)
    problem = spec.build()
    pos = load_positioner(positioner_spec)
    T_mount = pose_xyzabc(np.concatenate([mount[:3], np.radians(mount[3:])]))
    check_grid_size(make_grid(pos, grid_step), problem.n_points, grid_step)
    if base is not None:
        _check_base(base, problem)
    stages = _Stages(sys.stderr.isatty() and not as_json)
    with compile_notice():
        problem.evaluate(problem.bounds.lo)
    static_budget = budget or make("multistart").default_budget
    static = static_baseline(
        problem,
        pos,
        T_mount,
        base,
        seed,
        static_budget,
        callback=lambda nfev, _best: stages("static baseline", nfev, static_budget),
    )
    weld_problem = problem
    if problem.configuration == AUTO:  # the weld keeps the static baseline's configuration
        kept = int(static.evaluation.configuration[0])
        weld_problem = replace(
            problem,
            configuration=CONFIGURATIONS[kept] if static.feasible else DEFAULT_CONFIGURATION,
        )
    link = Linkage(weld_problem, pos, static.base, T_mount, feed_rate * 1e-3)
    anchor = static.qp if static.feasible else None
    try:
        coord = coordinated_weld(link, grid_step, anchor, stages)
    finally:
        stages.close()
    elapsed = time.perf_counter() - t0
    S_static = static.evaluation.S[0] if static.feasible else None
    doc = {
        "base": list(static.base),
        "T_base": link.T_base.tolist(),
        "mount": T_mount.tolist(),
        "positioner": pos.name,
        "configuration": weld_problem.configuration,
        "static": {
            "S_P": static.S_P,
            "S_min": static.S_min,
            "q_p_deg": np.degrees(static.qp).tolist(),
            "placement": static.placement.tolist(),
            "feasible": static.feasible,
        },
        "coordinated": {
            "S_P": coord.S_P,
            "S_min": coord.S_min,
            "q_p_deg_range": [
                [float(np.degrees(coord.qp[:, j].min())), float(np.degrees(coord.qp[:, j].max()))]
                for j in range(pos.n_axes)
            ],
        },
        "gain_pct": {
            "S_P": _gain(coord.S_P, static.S_P),
            "S_min": _gain(coord.S_min, static.S_min),
        },
        "grid": {
            "shape": list(coord.grid_shape),
            "step_deg": coord.grid_step_deg,
            "states": int(np.prod(coord.grid_shape)),
            "distinct_states": coord.distinct_states,
            "kernel_evals": coord.timings["kernel_evals"],
            "window_fallbacks": coord.fallback,
            "S_P_grid": coord.grid_S_P,
            "refine_rounds": coord.refine_rounds,
        },
        "n_points": problem.n_points,
        "elapsed_s": elapsed,
        "points_file": None,
    }
    if out_dir is not None:
        from weldplace.positioner.files import write_results

        doc["points_file"] = str(out_dir / "points.csv")
        settings = {
            "positioner": pos.to_dict(),
            "feed_rate_mm_s": feed_rate,
            "grid_step_deg": grid_step,
            "base_given": base is not None,
            "mount_xyzabc": list(mount),
            "static_method": static.method,
            "static_budget": static_budget,
            "static_nfev": static.nfev,
            "static_settings": static.settings,
            "max_step_deg": problem.max_step_deg,
        }
        full = {
            **doc,
            "seed": seed,
            "version": __version__,
            "settings": settings,
            "problem": spec.to_dict(),
            "inputs": spec.inputs(),
            "angle_convention": convention_doc(problem.robot),  # of points.csv
            "timings": coord.timings | {"static_s": static.elapsed_s},
        }
        write_results(out_dir, full, link, coord, static, S_static)
        from weldplace.positioner.files import read_results
        from weldplace.report.positioner import positioner_figures, save_figures

        _, cols = read_results(out_dir)
        save_figures(out_dir / "figures", positioner_figures(full, cols, problem))
    if as_json:
        emit_json(doc)
        return
    click.echo(
        f"positioner {pos.name}, base x = {static.base[0]:.4g} m, y = {static.base[1]:.4g} m, "
        f"z = {static.base[2]:.4g} m, A = {static.base[3]:.4g}°"
        + (" (given)" if base is not None else " (searched with the static baseline)")
    )
    click.echo(f"robot      {problem.robot.name}, {weld_problem.configuration}")
    click.echo(f"{'':12}{'S_P':>10}{'S_min':>10}")
    if static.feasible:
        held = ", ".join(f"{v:.2f}°" for v in np.degrees(static.qp))
        click.echo(f"{'static':12}{static.S_P:10.2f}{static.S_min:10.4f}   axes held at {held}")
    else:
        click.echo(f"{'static':12}{'infeasible':>10}")
    click.echo(f"{'coordinated':12}{coord.S_P:10.2f}{coord.S_min:10.4f}")
    g = doc["gain_pct"]
    if g["S_P"] is not None:
        click.echo(f"{'gain':12}{g['S_P']:9.1f}%{g['S_min']:9.1f}%")
    click.echo(
        f"grid       {' × '.join(map(str, coord.grid_shape))} states "
        f"({coord.distinct_states} distinct) at {grid_step:g}°, refined to 0.01°; "
        f"{elapsed:.1f} s"
    )
    if out_dir is not None:
        click.echo(f"written    {out_dir}/points.csv, positioner.json, figures/")


def _check_base(base, problem) -> None:
    """Refuse a base on or below the floor's wrong side or inside the robot's keep-out."""
    x, y, z, _ = base
    cell = problem.cell
    if not cell.enabled:
        return
    if z < 0:
        raise click.BadParameter(f"z = {z:g} m is below the floor", param_hint="--base")
    r = math.hypot(x, y)
    if r < cell.keepout_radius and z <= cell.keepout_height:
        raise click.BadParameter(
            f"(x, y, z) = ({x:g}, {y:g}, {z:g}) m puts the part inside the robot: "
            f"{r:.3g} m from the joint-1 axis, inside the keep-out cylinder "
            f"(radius {cell.keepout_radius:g} m, height {cell.keepout_height:g} m)",
            param_hint="--base",
        )
