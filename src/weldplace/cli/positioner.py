"""``weldplace positioner``: move the part during the weld (docs/model.md §10)."""

from __future__ import annotations

import math
import sys
import time

import click
import numpy as np

from weldplace.cell.placement import shown
from weldplace.cli.common import (
    FINITE,
    compile_notice,
    emit_json,
)
from weldplace.cli.options import case_command, field_option
from weldplace.objective.part import PartProblem
from weldplace.positioner.model import DEFAULT_POSITIONER
from weldplace.report.page import Figures
from weldplace.report.positioner import write_figures
from weldplace.results import positioner as files
from weldplace.results.common import printed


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
@field_option(
    "feed_rate_mm_s",
    note="Here: an axis moves at most v_max · spacing / feed rate between neighbouring points.",
)
@click.option(
    "--grid-step",
    type=click.FloatRange(0.1, 90.0),
    default=5.0,
    show_default=True,
    metavar="DEG",
    help="Step of the positioner-state grid of the global search, every axis [°].",
)
@field_option("seed", note="Here: of the static search.")
@field_option("budget", note="Here: of the static search (multistart).")
@case_command(
    search=False,
    out="Write points.csv, positioner.json (base, mount, settings, seed, version) and figures/.",
)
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
    spec,
):
    """Positioner axes at every seam point maximising S_P = Σ S_i (coordinated weld),
    against the best static placement with the axes held still.

    T_w(q) = T_base · (positioner axes) · T_mount; every point keeps every rule of a static
    placement (one configuration, joints continuous with no step over 30°, limits, floor
    and keep-out) and the positioner its limits and speeds. Global dynamic programme over
    a grid of positioner states, then refined to 0.01°.

    A case of several seams is welded on one base (--base, or searched for the part), the
    seams in order, each by the above at that base (docs/positioner.md §Parts).
    """
    from weldplace.geometry import pose_xyzabc
    from weldplace.optimize import make
    from weldplace.positioner.model import load_positioner
    from weldplace.positioner.part import part_weld, seam_weld
    from weldplace.positioner.weld import check_grid_size, make_grid

    t0 = time.perf_counter()
    problem = spec.build()
    pos = load_positioner(positioner_spec)
    T_mount = pose_xyzabc(np.concatenate([mount[:3], np.radians(mount[3:])]))
    for p in getattr(problem, "problems", (problem,)):  # a part: each seam's grid
        check_grid_size(make_grid(pos, grid_step), p.n_points, grid_step)
    if base is not None:
        _check_base(base, problem)
    stages = _Stages(sys.stderr.isatty() and not as_json)
    with compile_notice():
        problem.evaluate(problem.bounds.lo)
    static_budget = budget or make("multistart").default_budget
    static_progress = lambda nfev, _best: stages("static baseline", nfev, static_budget)  # noqa: E731
    if isinstance(problem, PartProblem):
        try:
            pw = part_weld(
                problem, pos, T_mount, base, seed, static_budget, feed_rate * 1e-3, grid_step,
                static_progress, stages,
            )  # fmt: skip
        finally:
            stages.close()
        settings = {
            **_settings(feed_rate, grid_step, base, mount),
            "static_method": pw.seams[0].static.method,
            "static_budget": static_budget,  # of each search: the base, then each seam's
            "static_nfev": sum(sw.static.nfev for sw in pw.seams)
            + (0 if pw.part_static is None else pw.part_static.nfev),
            "static_settings": pw.seams[0].static.settings,
            "max_step_deg": problem.problems[0].max_step_deg,
        }
        elapsed = time.perf_counter() - t0
        doc = files.part_positioner_record(spec, pw, settings, seed, elapsed, out_dir)
        if out_dir is not None:
            files.write_part_positioner(out_dir, doc, pw)
            _write_figures(out_dir)
        if as_json:
            emit_json(printed(doc, out_dir))
            return
        _print_part(doc, pos, base, problem, out_dir)
        return
    try:
        sw = seam_weld(
            problem, pos, T_mount, base, seed, static_budget, feed_rate * 1e-3, grid_step,
            static_progress, stages,
        )  # fmt: skip
    finally:
        stages.close()
    static, weld_problem, link, coord = sw.static, sw.weld_problem, sw.link, sw.coord
    elapsed = time.perf_counter() - t0
    settings = {
        **_settings(feed_rate, grid_step, base, mount),
        "static_method": static.method,
        "static_budget": static_budget,
        "static_nfev": static.nfev,
        "static_settings": static.settings,
        "max_step_deg": problem.max_step_deg,
    }
    doc = files.positioner_record(
        spec, problem, weld_problem, link, coord, static, settings, seed, elapsed, out_dir
    )
    if out_dir is not None:
        files.write_positioner(out_dir, doc, link, coord, static)
        _write_figures(out_dir)
    if as_json:
        emit_json(printed(doc, out_dir))
        return
    click.echo(
        f"positioner {pos.name}, base x = {shown(static.base[0], 'm')} m, "
        f"y = {shown(static.base[1], 'm')} m, z = {shown(static.base[2], 'm')} m, "
        f"A = {shown(static.base[3], '°')}°"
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
    if doc.get("collision_checked_note"):  # issue #22: say when a check is off
        click.echo(f"collision  not checked: {doc['collision_checked_note']}")
    if out_dir is not None:
        click.echo(
            f"written    {out_dir / files.POINTS_FILE}, {files.RESULT_FILE}, {files.FIGURES_DIR}/"
        )


def _settings(feed_rate, grid_step, base, mount) -> dict:
    """The record's ``settings`` the command's options give (the search's follow)."""
    return {
        "feed_rate_mm_s": feed_rate,
        "grid_step_deg": grid_step,
        "base_given": base is not None,
        "mount_xyzabc": list(mount),
    }


def _write_figures(out_dir) -> None:
    """The figures of the folder just written, as report and view read it."""
    written = files.read_positioner(out_dir)
    figures = Figures(out_dir / files.FIGURES_DIR)
    write_figures(written, figures)
    figures.write()


def _table(st: dict, co: dict, gain: dict, indent: str = "") -> None:
    """The static / coordinated / gain lines of one weld (a record's or a seam's)."""
    click.echo(f"{indent}{'':12}{'S_P':>10}{'S_min':>10}")
    if st["feasible"]:
        held = st["q_p_deg"]
        held = ", ".join(f"{v:.2f}°" for v in held) if not isinstance(held[0], list) else ""
        tail = f"   axes held at {held}" if held else "   each seam's axes held"
        click.echo(f"{indent}{'static':12}{st['S_P']:10.2f}{st['S_min']:10.4f}{tail}")
    else:
        click.echo(f"{indent}{'static':12}{'infeasible':>10}")
    click.echo(f"{indent}{'coordinated':12}{co['S_P']:10.2f}{co['S_min']:10.4f}")
    if gain["S_P"] is not None:
        click.echo(f"{indent}{'gain':12}{gain['S_P']:9.1f}%{gain['S_min']:9.1f}%")


def _print_part(doc: dict, pos, base, part, out_dir) -> None:
    """The text of a part: the base, a block per seam in weld order, the moves between
    seams and the part's sums."""
    b = doc["base"]
    how = " (given)"
    if base is None:
        ps = doc["part_static"]
        how = " (searched: one held pose for all seams" + (
            f", S_P {ps['S_P']:.2f})" if ps["feasible"] else ", infeasible)"
        )
    click.echo(
        f"positioner {pos.name}, base x = {shown(b[0], 'm')} m, y = {shown(b[1], 'm')} m, "
        f"z = {shown(b[2], 'm')} m, A = {shown(b[3], '°')}°{how}"
    )
    click.echo(
        f"part       {doc['n_seams']} seams, {doc['n_points']} points, welded in order; "
        "each seam's own static baseline and coordinated weld at this base"
    )
    moves = {t["to_seam"]: t for t in doc["transitions"]}
    for k, s in enumerate(doc["seams"], start=1):
        if k in moves:
            t = moves[k]
            a = ", ".join(f"{v:.2f}°" for v in t["qp_from_deg"])
            z = ", ".join(f"{v:.2f}°" for v in t["qp_to_deg"])
            click.echo(
                f"between    seam {k - 1} → {k}: robot retracts, joint move to seam {k}'s "
                f"approach; positioner ({a}) → ({z}), {t['duration_s']:.1f} s at full speed"
            )
        g = s["grid"]
        click.echo(
            f"seam {k}     {s['label']} ({s['seam']}): {s['n_points']} points, "
            f"{s['configuration']}; grid {' × '.join(map(str, g['shape']))} states "
            f"({g['distinct_states']} distinct)"
        )
        _table(s["static"], s["coordinated"], s["gain_pct"], "  ")
    click.echo(f"part       {part.robot.name}; sums over the seams (S_min: the least):")
    _table(doc["static"], doc["coordinated"], doc["gain_pct"], "  ")
    click.echo(f"time       {doc['elapsed_s']:.1f} s")
    if doc.get("collision_checked_note"):
        click.echo(f"collision  not checked: {doc['collision_checked_note']}")
    if out_dir is not None:
        click.echo(
            f"written    {out_dir / files.POINTS_FILE}, {files.RESULT_FILE}, {files.FIGURES_DIR}/"
        )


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
