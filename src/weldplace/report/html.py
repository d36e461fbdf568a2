"""One self-contained HTML report (figures embedded, no external resources) for the
folder of a run (`weldplace optimize --out`) or of a study (`weldplace study --out`)."""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

import numpy as np

from weldplace import __version__
from weldplace.cell.placement import UNITS, VARIABLES, placement_pose
from weldplace.errors import InputError
from weldplace.io import check_targets, write_bytes_atomic, write_text_atomic
from weldplace.objective.report import (
    ellipsoid_at,
    obstacle_shapes,
    placed_geometry,
    point_rows,
    robot_chains,
)
from weldplace.objective.spec import ProblemSpec
from weldplace.report.deflection import (
    COMPENSATION,
    PARETO,
    compensation_title,
    deviation_section,
    pareto_section,
    regenerate_pareto_files,
)
from weldplace.report.folders import (
    COMP_HINT,
    PARETO_HINT,
    RUN_KEYS,
    folder_kind,
    load_record,
    pareto_best,
    read_study,
    record_problem,
)
from weldplace.study.stats import PAPER_FIGURES

CSS = """
body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222;line-height:1.4}
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse;margin:.6em 0}td,th{border:1px solid #ccc;padding:.25em .6em;
text-align:right}th{background:#f3f3f3}td.l,th.l{text-align:left}img{max-width:100%}
.note{color:#555;font-size:.9em}code{background:#f3f3f3;padding:0 .2em}
"""


class _Figures:
    """Embeds figures in the page and keeps each as PNG and SVG for ``folder``; `write`
    saves them once the whole page is built, so a failure leaves nothing behind."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.saved: list[str] = []
        self._pending: list[tuple[Path, bytes]] = []

    def __call__(self, fig, alt: str, name: str) -> str:
        for ext in ("png", "svg"):
            buf = io.BytesIO()
            fig.savefig(buf, format=ext, dpi=110)
            self._pending.append((self.folder / f"{name}.{ext}", buf.getvalue()))
        return _img(fig, alt)

    def write(self) -> None:
        if not self._pending:
            return
        self.folder.mkdir(parents=True, exist_ok=True)
        for path, data in self._pending:
            write_bytes_atomic(path, lambda fh, data=data: fh.write(data))
            self.saved.append(str(path))
        self._pending.clear()


def _img(fig, alt: str) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    data = base64.b64encode(buf.getvalue()).decode()
    return f'<figure><img alt="{html.escape(alt)}" src="data:image/png;base64,{data}"></figure>'


def _table(head: list[str], rows: list[list], left: int = 1) -> str:
    def cell(tag, v, i):
        cls = ' class="l"' if i < left else ""
        return f"<{tag}{cls}>{html.escape(str(v))}</{tag}>"

    out = ["<table>"]
    if any(head):
        out.append("<tr>" + "".join(cell("th", h, i) for i, h in enumerate(head)) + "</tr>")
    for r in rows:
        out.append("<tr>" + "".join(cell("td", v, i) for i, v in enumerate(r)) + "</tr>")
    return "\n".join(out) + "</table>"


def _f(v, fmt=".2f"):
    return "–" if v is None else format(v, fmt)


def _setup(spec: ProblemSpec, problem) -> str:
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
    return "<h2>Setup</h2>" + _table(["", ""], rows, left=2)


def _placement_section(problem, record: dict, heading: str, img) -> str:
    """Best placement, its matrix, per-point summary and the per-placement figures."""
    from weldplace.plots.placement import cell_figure, ellipsoid_figure, seam_profile_figure

    P = np.array(record["placement"])
    ev = problem.evaluate(P)
    T = placement_pose(P)
    parts = [f"<h2>{html.escape(heading)}</h2>"]
    parts.append(
        _table(
            ["", *VARIABLES], [["P_w", *(f"{v:.4g} {u}" for v, u in zip(P, UNITS, strict=True))]]
        )
    )
    parts.append(
        '<p class="note">T_w = Trans(x, y, z) · Rz(A) · Ry(B) · Rx(C); the workpiece '
        "frame in the robot base frame (translation in m):</p>"
    )
    parts.append(_table(["T_w", "", "", ""], [[f"{v:.6f}" for v in row] for row in T], left=0))
    feasible = bool(ev.feasible[0])
    S = ev.S[0]
    parts.append(
        f"<p><b>S_P = {ev.S_P[0]:.2f}</b> over {problem.n_points} seam points "
        f"({'feasible' if feasible else 'INFEASIBLE'}), configuration "
        f"{record.get('configuration', '')}, min |θ5| = {ev.min_theta5_deg[0]:.1f}°.</p>"
    )
    ag = record.get("agreement")
    if ag:
        parts.append(
            f"<p>Agreement: {ag['agreeing']} of {ag['restarts']} independent restarts reach "
            f"this S_P within {100 * ag['within']:g} %.</p>"
        )
    rows = point_rows(problem, P, ev)
    s_mm = np.array([r["s_mm"] for r in rows])
    order = np.argsort(np.where(np.isfinite(S), S, np.inf))[:5]
    parts.append(
        "<p>Weakest seam points:</p>"
        + _table(
            ["point", "s [mm]", "S", "L_e [N/µm]", "L_a2 [m]", "L_a3 [m]", "q1..q6 [°]"],
            [
                [
                    rows[i]["point"],
                    f"{s_mm[i]:.0f}",
                    _f(rows[i]["S"], ".4f"),
                    _f(rows[i]["L_e_N_per_um"], ".4f"),
                    _f(rows[i]["L_a2_m"], ".4f"),
                    _f(rows[i]["L_a3_m"], ".4f"),
                    " ".join(_f(rows[i][f"q{j}_deg"], ".1f") for j in range(1, 7)),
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
                obstacles=obstacle_shapes(problem),
            ),
            "cell view",
            "cell",
        )
    )
    if problem.robot.has_inertia and ev.point_ok[0].any():  # natural frequencies (issue #13)
        from weldplace.modes.seam import seam_modes

        parts.append(modes_section(seam_modes(problem, P), problem.spindle_rpm, img))
    return "\n".join(parts)


def modes_section(sm, rpm: float, img) -> str:
    """Natural frequencies along the seam (`modes.seam.SeamModes`), the margin to the
    spindle at ``rpm`` and the safe speeds."""
    from weldplace.modes.seam import modes_doc
    from weldplace.plots.modes import campbell_figure, frequencies_figure

    d = modes_doc(sm, rpm, 10.0)
    bands = ", ".join(f"{a:.0f}–{b:.0f}" for a, b in d["safe_rpm"]) or "none"
    rows = [
        [f"f{m + 1}", f"{d['f_min_hz'][m]:.2f}", f"{d['f_max_hz'][m]:.2f}"]
        for m in range(len(d["f_min_hz"]))
    ]
    return "\n".join(
        [
            "<h3>Natural frequencies</h3>",
            _table(["mode", "min [Hz]", "max [Hz]"], rows),
            f"<p>At {d['rpm']:g} rpm the smallest margin of a mode to a spindle harmonic "
            f"(k = 1…5) is {d['margin_pct_min']:.1f} % (point {d['worst_point']}). Spindle "
            f"speeds keeping 10 % from every mode in {d['rpm_range'][0]:g}–"
            f"{d['rpm_range'][1]:g} rpm: {bands}.</p>",
            '<p class="note">Flexible joints, rigid links, from the masses in the robot file '
            "(fsw-heavy's are estimates).</p>",
            img(
                frequencies_figure(sm.s_mm, sm.f, d["rpm"], d["harmonics"]),
                "natural frequencies along the seam",
                "modes_along_seam",
            ),
            img(
                campbell_figure(sm.f, d["rpm"], d["harmonics"], d["rpm_range"], d["safe_rpm"]),
                "Campbell chart",
                "modes_campbell",
            ),
        ]
    )


def _study_section(stats: dict, by_method: dict, free: np.ndarray, img) -> str:
    from weldplace.plots.study import convergence_figure, ddpso_swarms_figure, solutions_figure

    ref = stats["reference_method"]
    rows = []
    for m, s in stats["methods"].items():
        v = stats["versus_reference"].get(m, {})
        rows.append(
            [
                m,
                s["runs"],
                _f(s["max"]),
                _f(s["mean"]),
                _f(s["median"]),
                _f(s["std"]),
                f"{100 * s['within_1pct']:.0f} %",
                _f(v.get("max_change_pct"), "+.1f"),
                _f(v.get("mean_change_pct"), "+.1f"),
                _f(v.get("concentration_S_P")),
                _f(v.get("mann_whitney_p"), ".2g"),
                _f(s["mean_elapsed_s"]),
            ]
        )
    for m, p in PAPER_FIGURES.items():
        if m in stats["methods"]:
            rows.append(
                [
                    f"paper {m} (its weldment)",
                    20,
                    _f(p["max"]),
                    _f(p["mean"]),
                    "–",
                    _f(p["std"]),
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
        _table(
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
        + _table(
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


def _deflection(folder: Path, problem, P, img) -> list[str]:
    """Deviation along the seam (compensated where the folder has it), the Pareto front."""
    out = [deviation_section(folder, problem, P, img)]
    if (folder / PARETO).is_file():
        out.append(pareto_section(folder, img))
    return out


def interactive_section(folder: Path) -> str:
    """The interactive 3D cell view of the folder (`report.view`), plotly.js inline."""
    from weldplace.report.sources import scene_of
    from weldplace.report.view import view_html

    return "<h2>Interactive cell view</h2>" + view_html(scene_of(folder))


def build_report(folder: str | Path) -> Path:
    """Write ``folder/report.html`` (and each figure as PNG and SVG in ``folder/figures``)
    for a results folder (`KINDS`); return the report's path. Everything is read and
    checked first: a failure writes nothing."""
    folder = Path(folder)
    kind = folder_kind(folder)
    if kind is None:
        raise InputError(
            f"{folder}: neither a run folder (result.json), a study folder (study.json and "
            "stats.json), a pareto folder (pareto.json), a positioner folder (positioner.json), "
            "a compensate folder (compensation.json) nor a map folder (map.json)"
        )
    if kind == "positioner":  # its own page
        from weldplace.report.positioner import build_positioner_report

        return build_positioner_report(folder)
    out = folder / "report.html"
    check_targets([out, folder / "figures"], dirs=(folder / "figures",))
    view = interactive_section(folder)  # reads and checks the folder's files
    img = _Figures(folder / "figures")
    if kind == "study":
        stats, spec, problem, by_method, best = read_study(folder)
        plan = stats["plan"]
        title = f"Study: {', '.join(plan['methods'])} on {spec.seam}"
        body = [
            _setup(spec, problem),
            _study_section(stats, by_method, np.array(spec.lower) < np.array(spec.upper), img),
            _placement_section(
                problem,
                best,
                f"Best placement of the study ({best['method']}, seed {best['seed']})",
                img,
            ),
            deviation_section(folder, problem, best["placement"], img),
        ]
    elif kind == "run":
        record = load_record(folder / "result.json", ("problem", *RUN_KEYS))
        spec, problem = record_problem(folder / "result.json", record)
        title = f"Placement of {spec.seam} ({record['method']}, seed {record['seed']})"
        body = [_setup(spec, problem), _placement_section(problem, record, "Best placement", img)]
        body += _deflection(folder, problem, record["placement"], img)
    elif kind == "pareto":  # weldplace pareto --out
        pdoc = load_record(folder / PARETO, ("problem", "front"), PARETO_HINT)
        pareto_best(folder / PARETO, pdoc)
        spec, problem = record_problem(folder / PARETO, pdoc, PARETO_HINT)
        title = f"Stability against deviation on {spec.seam}"
        body = [_setup(spec, problem), pareto_section(folder, img)]
        redone = regenerate_pareto_files(folder, pdoc)
        if redone:
            body.append(
                f'<p class="note">{html.escape(", ".join(redone))} missing from the folder: '
                f"written again from {PARETO}.</p>"
            )
    elif kind == "compensate":  # weldplace compensate --out
        comp, problem_doc = compensation_title(folder)
        spec, problem = record_problem(folder / COMPENSATION, {"problem": problem_doc}, COMP_HINT)
        title = f"Compensated path of {spec.seam}"
        P = np.array(comp["placement"], dtype=float)
        body = [
            _setup(spec, problem),
            "<h2>Placement</h2><p>"
            + html.escape(", ".join(f"{v:.6g}" for v in P))
            + " (x, y, z [m], A, B, C [°])</p>",
            deviation_section(folder, problem, P, img),
        ]
    else:  # a workspace map (weldplace map --out): its heat map and the view
        title = "Workspace stability map"
        body = []
        png = folder / "map.png"
        if png.is_file():
            data = base64.b64encode(png.read_bytes()).decode()
            body.append(
                f'<figure><img alt="workspace map" src="data:image/png;base64,{data}"></figure>'
            )
    body.append(view)
    doc = (
        f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>'
        f"{html.escape(title)}</title><style>{CSS}</style></head><body>"
        f'<h1>{html.escape(title)}</h1><p class="note">weldplace {__version__}. Method of '
        "Zong, Kang, Chen and Jiang, Processes 2024, 12, 536: S = L_e / (1 + L_a), S_P = Σ S_i."
        "</p>" + "\n".join(body) + "</body></html>\n"
    )
    img.write()
    write_text_atomic(out, doc)
    return out
