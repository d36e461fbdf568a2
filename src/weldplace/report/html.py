"""One self-contained HTML report (figures embedded, no external resources) for any
results folder `weldplace.results.open` reads: a run, a study, a Pareto front, a
compensated path, a positioner or a workspace map. One table (`PAGES`) gives each folder
kind its page; the view of the same folder is embedded."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from weldplace import results
from weldplace.cell.placement import UNITS, VARIABLES, placement_pose, shown
from weldplace.io import check_targets, write_text_atomic
from weldplace.objective.margins import margins_lines, placement_margins, spacing_record
from weldplace.objective.modes import seam_modes
from weldplace.objective.part import PartProblem, part_record
from weldplace.objective.report import (
    ellipsoid_at,
    obstacle_shapes,
    placed_geometry,
    point_rows,
    robot_chains,
)
from weldplace.objective.robust import tolerance_lines
from weldplace.report.deflection import deviation_section, pareto_figure_bytes, pareto_section
from weldplace.report.modes import modes_section
from weldplace.report.page import Figures, fmt, page, png_figure, table
from weldplace.report.positioner import NOTE as POSITIONER_NOTE
from weldplace.report.positioner import positioner_body
from weldplace.report.programs import program_triads, programs_section
from weldplace.report.sources import scene_of
from weldplace.report.view import view_html
from weldplace.results import pareto as pareto_files
from weldplace.results.common import load_record
from weldplace.study.stats import PAPER_FIGURES

REPORT_FILE = "report.html"
FIGURES_DIR = "figures"


def _setup(spec, problem) -> str:
    f = problem.force.tool_vector
    bounds = ", ".join(
        f"{v} = {lo:g}" if lo == hi else f"{v} ∈ [{lo:g}, {hi:g}]"
        for v, lo, hi in zip(VARIABLES, spec.lower, spec.upper, strict=True)
    )
    rows = [
        ["robot", f"{problem.robot.name} ({problem.robot.source})"],
        [
            "seam",
            f"{problem.seam.name}: {problem.n_points} points, "
            f"{1e3 * problem.seam.length:.0f} mm, tilt {spec.tilt_deg:g}°",
        ],
        ["welding force (tool frame)", f"F_t = [{f[0]:.2f}, {f[1]:.2f}, {f[2]:.2f}] N"],
        ["configuration", spec.configuration],
        ["bounds (m, °)", bounds],
        [
            "cell",
            "off (the paper's bare problem)"
            if not spec.cell
            else f"floor z ≥ 0; keep-out cylinder r = {spec.keepout_radius:g} m, "
            f"h = {spec.keepout_height:g} m",
        ],
        ["arm and tool collision", problem.collision_note or "checked"],  # issue #22
    ]
    return "<h2>Setup</h2>" + table(["", ""], rows, left=2)


def _margins_part(problem, P, ev, record: dict) -> str:
    """Mean S with the point count and spacing, and the placement's own margins (the
    record's where it has them, else computed: `objective.margins`)."""
    feasible = bool(ev.feasible[0])
    sp = spacing_record(problem, float(ev.S_P[0]) if feasible else None)
    mean = "" if sp["mean_S"] is None else f"Mean S = {sp['mean_S']:.4f} over "
    head = (
        f"<p>{mean}{sp['n_points']} points at {sp['spacing_mm']:.3g} mm spacing (S_P "
        "compares only at equal spacing, the mean S across).</p>"
    )
    m = record.get("margins") or placement_margins(problem, P, ev)
    lines = margins_lines(m, [f"q{j}" for j in range(1, 7)])
    if not lines:
        return head
    rows = [[x] for x in lines]
    return head + "<p>Margins of this placement:</p>" + table([""], rows, left=1)


def _placement_section(problem, record: dict, heading: str, img) -> str:
    """Best placement, its matrix, per-point summary and the per-placement figures."""
    from weldplace.plots.placement import (  # matplotlib
        cell_figure,
        ellipsoid_figure,
        seam_profile_figure,
    )

    P = np.array(record["placement"])
    ev = problem.evaluate(P)
    T = placement_pose(P)
    parts = [f"<h2>{html.escape(heading)}</h2>"]
    parts.append(
        table(
            ["", *VARIABLES],
            [["P_w", *(f"{shown(v, u)} {u}" for v, u in zip(P, UNITS, strict=True))]],
        )
    )
    parts.append(
        '<p class="note">T_w = Trans(x, y, z) · Rz(A) · Ry(B) · Rx(C); the workpiece '
        "frame in the robot base frame (translation in m):</p>"
    )
    parts.append(table(["T_w", "", "", ""], [[f"{v:.6f}" for v in row] for row in T], left=0))
    feasible = bool(ev.feasible[0])
    S = ev.S[0]
    parts.append(
        f"<p><b>S_P = {ev.S_P[0]:.2f}</b> over {problem.n_points} seam points "
        f"({'feasible' if feasible else 'INFEASIBLE'}), configuration "
        f"{record.get('configuration', '')}, min |θ5| = {ev.min_theta5_deg[0]:.1f}°.</p>"
    )
    parts.append(_margins_part(problem, P, ev, record))  # issue #22
    ag = record.get("agreement")
    if ag:
        parts.append(
            f"<p>Agreement: {ag['agreeing']} of {ag['restarts']} independent restarts reach "
            f"this S_P within {100 * ag['within']:g} %.</p>"
        )
    if record.get("tolerance"):  # issue #22: the tolerance box sampled
        parts.append("<p>" + "<br>".join(html.escape(t) for t in tolerance_lines(
            record["tolerance"])) + "</p>")  # fmt: skip
    rows = point_rows(problem, P, ev)
    s_mm = np.array([r["s_mm"] for r in rows])
    order = np.argsort(np.where(np.isfinite(S), S, np.inf))[:5]
    parts.append(
        "<p>Weakest seam points:</p>"
        + table(
            ["point", "s [mm]", "S", "L_e [N/µm]", "L_a2 [m]", "L_a3 [m]", "q1..q6 [°]"],
            [
                [
                    rows[i]["point"],
                    f"{s_mm[i]:.0f}",
                    fmt(rows[i]["S"], ".4f"),
                    fmt(rows[i]["L_e_N_per_um"], ".4f"),
                    fmt(rows[i]["L_a2_m"], ".4f"),
                    fmt(rows[i]["L_a3_m"], ".4f"),
                    " ".join(fmt(rows[i][f"q{j}_deg"], ".1f") for j in range(1, 7)),
                ]
                for i in order
            ],
        )
    )
    parts.append(
        img(
            seam_profile_figure(s_mm, S, ev.L_e[0], ev.L_a2[0], ev.L_a3[0]),
            "S, L_e, L_a2, L_a3 along the seam",
            "seam_profile",
        )
    )
    if np.isfinite(S).any():
        weakest = int(order[0])
        parts.append(
            img(
                ellipsoid_figure(
                    ellipsoid_at(problem, ev, weakest),
                    title=f"Stiffness ellipsoid at the weakest point ({weakest + 1})",
                ),
                "stiffness ellipsoid",
                "ellipsoid",
            )
        )
    geo = placed_geometry(problem, P)
    picks = np.linspace(0, problem.n_points - 1, 4).astype(int)
    parts.append(
        img(
            cell_figure(
                robot_chains(problem, ev, picks),
                geo["seam"],
                geo["box"],
                problem.cell.keepout_radius,
                problem.cell.keepout_height,
                obstacles=obstacle_shapes(problem, P),
            ),
            "cell view",
            "cell",
        )
    )
    if problem.robot.has_inertia and ev.point_ok[0].any():  # natural frequencies (issue #13)
        sm = seam_modes(problem, P)
        parts.append(modes_section(sm, problem.spindle_rpm, img, problem.robot))
    return "\n".join(parts)


def _study_section(stats: dict, by_method: dict, free: np.ndarray, img) -> str:
    from weldplace.plots.study import (  # matplotlib
        convergence_figure,
        ddpso_swarms_figure,
        solutions_figure,
    )

    ref = stats["reference_method"]
    rows = []
    for m, s in stats["methods"].items():
        v = stats["versus_reference"].get(m, {})
        rows.append(
            [
                m,
                s["runs"],
                fmt(s["max"]),
                fmt(s["mean"]),
                fmt(s["median"]),
                fmt(s["std"]),
                f"{100 * s['within_1pct']:.0f} %",
                fmt(v.get("max_change_pct"), "+.1f"),
                fmt(v.get("mean_change_pct"), "+.1f"),
                fmt(v.get("concentration_S_P")),
                fmt(v.get("mann_whitney_p"), ".2g"),
                fmt(s["mean_elapsed_s"]),
            ]
        )
    for m, p in PAPER_FIGURES.items():
        if m in stats["methods"]:
            rows.append(
                [
                    f"paper {m} (its weldment)",
                    20,
                    fmt(p["max"]),
                    fmt(p["mean"]),
                    "–",
                    fmt(p["std"]),
                    "–",
                    "–",
                    "–",
                    "–",
                    "–",
                    "–",
                ]
            )
    plan = stats["plan"]
    parts = [
        "<h2>Study</h2>",
        f"<p>{len(plan['methods'])} methods × {plan['runs']} runs × {plan['budget']} "
        f"evaluations, base seed {plan['seed']}. Best S_P known {stats['best_known']:.2f} "
        f"({stats['best_known_source']}); changes against {ref}. Standard deviations are "
        "sample (ddof = 1); concentration = 1 − σ/σ_ref as in the paper.</p>",
        table(
            [
                "method",
                "runs",
                "max",
                "mean",
                "median",
                "std",
                "≤ 1 % of best",
                "Δmax %",
                "Δmean %",
                "concentration",
                "Mann–Whitney p",
                "s per run",
            ],
            rows,
        ),
    ]
    var_rows = [
        [
            m,
            *(
                f"{s['variables'][v]['mean']:.3g} ± {s['variables'][v]['std']:.2g}"
                if v in s["variables"]
                else "fixed"
                for v in VARIABLES
            ),
        ]
        for m, s in stats["methods"].items()
    ]
    parts.append(
        "<p>Solutions, mean ± std:</p>"
        + table(
            ["method", *(f"{v} [{u}]" for v, u in zip(VARIABLES, UNITS, strict=True))], var_rows
        )
    )
    parts.append(
        img(convergence_figure(by_method, stats["best_known"]), "convergence", "convergence")
    )
    if "ddpso" in by_method:
        parts.append(
            img(ddpso_swarms_figure(by_method["ddpso"][0]), "DDPSO swarms", "ddpso_swarms")
        )
    parts.append(img(solutions_figure(by_method, free), "solution sets", "solutions"))
    return "\n".join(parts)


def _pareto_of_run(folder: Path, img) -> list[str]:
    """The Pareto front a run folder may hold beside its run."""
    path = folder / pareto_files.RESULT_FILE
    if not path.is_file():
        return []
    doc = load_record(path, ("front",), pareto_files.HINT)
    pareto_files.pareto_best(path, doc)
    return [pareto_section(folder, doc, img)]


def _part_setup(part, spec, combine: str) -> str:
    """The setup table of a part (issue #26)."""
    bounds = ", ".join(
        f"{v} = {lo:g}" if lo == hi else f"{v} ∈ [{lo:g}, {hi:g}]"
        for v, lo, hi in zip(VARIABLES, spec.lower, spec.upper, strict=True)
    )
    setup = [
        ["robot", f"{part.robot.name} ({part.robot.source})"],
        ["seams", f"{part.n_seams}, {part.n_points} points, welded in this order"],
        ["combine", combine],
        ["bounds (m, °)", bounds],
        ["cell", "off (the paper's bare problem)" if not spec.cell else "on"],
        ["arm and tool collision", part.collision_note or "checked"],
    ]
    return "<h2>Setup</h2>" + table(["", ""], setup, left=2)


def _part_page(res, img) -> tuple[str, list[str]]:
    """A part's run (issue #26): the part's setup, one row per seam (the weakest marked),
    then one section per seam: its placement section, its legs and its deviation (the
    compensated path where the folder holds one)."""
    part, r, spec = res.problem, res.record, res.spec
    P = np.array(r["placement"], dtype=float)
    ev = part.evaluate(P)
    rec = part_record(part, ev)
    body = [_part_setup(part, spec, rec["combine"])]
    rows = []
    for k, s in enumerate(rec["seams"], start=1):
        rows.append([
            k, html.escape(s["label"]), html.escape(s["seam"]), s["n_points"],
            fmt(s["S_P"], ".2f"), fmt(s["mean_S"], ".4f"), fmt(s["S_min"], ".4f"),
            "yes" if s["feasible"] else "NO", s["configuration"],
            fmt(s["max_lateral_deviation_mm"], ".3f"), "weakest" if s["weakest"] else "",
        ])  # fmt: skip
    head = ["seam", "label", "file", "points", "S_P", "mean S", "min S", "feasible",
            "configuration", "max |lateral| [mm]", ""]  # fmt: skip
    total = (
        f"<p><b>Σ S_P = {rec['S_P_sum']:.2f}</b>, weakest seam {rec['weakest_seam']} "
        f"(mean S {rec['weakest_mean_S']:.4f}); feasible for every seam.</p>"
        if rec["feasible"]
        else "<p><b>INFEASIBLE</b> for at least one seam.</p>"
    )
    body.append("<h2>Seams</h2>" + total + table(head, rows))
    for k, (p, s) in enumerate(zip(part.problems, rec["seams"], strict=True), start=1):
        mark = " — the weakest seam" if s["weakest"] else ""
        legs = table(
            ["leg", "points", "length [mm]", "mean S", "min S", "max |lateral| [mm]"],
            [[g["leg"], f"{g['first_point']}-{g['last_point']}", f"{g['length_mm']:.0f}",
              fmt(g["mean_S"], ".4f"), fmt(g["S_min"], ".4f"),
              fmt(g["max_lateral_deviation_mm"], ".3f")] for g in s["legs"]],
        )  # fmt: skip

        def seam_img(fig, alt, name, k=k):
            return img(fig, f"seam {k}: {alt}", f"seam{k}_{name}")

        one = {"placement": r["placement"], "configuration": s["configuration"]}
        section = _placement_section(p, one, f"Seam {k}: {s['label']}{mark}", seam_img)
        body.append(section + "<p>Legs (split at corners sharper than 30°):</p>" + legs)
        if s["feasible"]:
            body.append(_seam_deviation(res.folder, part, k, P, seam_img))
    title = f"Placement of a part of {part.n_seams} seams ({r['method']}, seed {r['seed']})"
    return title, body


def _run_page(res, img) -> tuple[str, list[str]]:
    if isinstance(res.problem, PartProblem):
        return _part_page(res, img)
    r = res.record
    title = f"Placement of {res.problem.seam.name} ({r['method']}, seed {r['seed']})"
    body = [
        _setup(res.spec, res.problem),
        _placement_section(res.problem, r, "Best placement", img),
        deviation_section(res.folder, res.problem, res.placement, img),
        *_pareto_of_run(res.folder, img),
    ]
    return title, body


def _study_page(res, img) -> tuple[str, list[str]]:
    plan, best = res.stats["plan"], res.best
    free = np.array(res.spec.lower) < np.array(res.spec.upper)
    title = f"Study: {', '.join(plan['methods'])} on {res.problem.seam.name}"
    body = [
        _setup(res.spec, res.problem),
        _study_section(res.stats, res.by_method, free, img),
        _placement_section(
            res.problem,
            best,
            f"Best placement of the study ({best['method']}, seed {best['seed']})",
            img,
        ),
        deviation_section(res.folder, res.problem, best["placement"], img),
    ]
    return title, body


def _pareto_page(res, img) -> tuple[str, list[str]]:
    title = f"Stability against deviation on {res.problem.seam.name}"
    body = [_setup(res.spec, res.problem), pareto_section(res.folder, res.record, img)]
    redone = pareto_files.write_missing(
        res.folder, res.record, lambda: pareto_figure_bytes(res.record)
    )
    if redone:
        body.append(
            f'<p class="note">{html.escape(", ".join(redone))} missing from the folder: '
            f"written again from {pareto_files.RESULT_FILE}.</p>"
        )
    return title, body


def _seam_deviation(folder: Path, part, k: int, P, img) -> str:
    """Seam ``k``'s (1-based) deviation section of a part, its heading demoted."""
    text = deviation_section(folder, part.problems[k - 1], P, img, part, k)
    return text.replace("<h2>Deviation", f"<h3>Seam {k}: deviation", 1).replace(
        "wrench</h2>", "wrench</h3>", 1
    )


def _compensate_page(res, img) -> tuple[str, list[str]]:
    P = np.array(res.placement, dtype=float)
    where = (
        "<h2>Placement</h2><p>"
        + html.escape(", ".join(f"{v:.6g}" for v in P))
        + " (x, y, z [m], A, B, C [°])</p>"
    )
    part = res.problem
    if isinstance(part, PartProblem):  # issue #26: one section per seam
        title = f"Compensated path of a part of {part.n_seams} seams"
        body = [_part_setup(part, res.spec, part.combine), where]
        for k, label in enumerate(part.labels, start=1):

            def seam_img(fig, alt, name, k=k):
                return img(fig, f"seam {k}: {alt}", f"seam{k}_{name}")

            body.append(f"<h2>Seam {k}: {html.escape(label)}</h2>")
            body.append(_seam_deviation(res.folder, part, k, P, seam_img))
        return title, body
    title = f"Compensated path of {res.problem.seam.name}"
    body = [
        _setup(res.spec, res.problem),
        where,
        deviation_section(res.folder, res.problem, P, img),
    ]
    return title, body


def _map_page(res, _img) -> tuple[str, list[str]]:
    png = res.folder / "map.png"
    body = [png_figure(png.read_bytes(), "workspace map")] if png.is_file() else []
    return "Workspace stability map", body


#: folder kind (`results.KINDS`) → its page: ``(title, sections)`` of the opened folder
PAGES = {
    "positioner": positioner_body,
    "study": _study_page,
    "run": _run_page,
    "pareto": _pareto_page,
    "compensate": _compensate_page,
    "map": _map_page,
}


#: in place of the 3D view on the report of a part's positioner folder
PART_POSITIONER_VIEW = "The 3D view of a part on a positioner is not drawn in this version."


def build_report(folder: str | Path) -> Path:
    """Write ``folder/report.html`` (and each figure as PNG and SVG in ``folder/figures``)
    for a results folder (`results.KINDS`); return the report's path. Everything is read
    and checked first: a failure writes nothing."""
    folder = Path(folder)
    res = results.open(folder)
    out = folder / REPORT_FILE
    check_targets([out, folder / FIGURES_DIR], dirs=(folder / FIGURES_DIR,))
    if res.kind == "positioner" and getattr(res, "n_seams", 1) > 1:
        view = f'<p class="note">{PART_POSITIONER_VIEW}</p>'
    else:
        scene = scene_of(res)
        scene.triads += program_triads(folder)
        view = "<h2>Interactive cell view</h2>" + view_html(scene)
    img = Figures(folder / FIGURES_DIR)
    title, body = PAGES[res.kind](res, img)
    body = [*body, *programs_section(folder)]
    note = POSITIONER_NOTE if res.kind == "positioner" else None
    text = page(title, "\n".join([*body, view]), *([note] if note else []))
    img.write()
    write_text_atomic(out, text)
    return out
