"""Figures and the HTML page of a positioner results folder (`weldplace positioner --out`)."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from weldplace import __version__
from weldplace.errors import StudyError, WeldplaceError
from weldplace.io import check_targets, write_text_atomic
from weldplace.objective.spec import ProblemSpec
from weldplace.plots.positioner import axes_figure, cell_point_figures, compare_figure
from weldplace.positioner.export import PLACEMENT_COLUMNS, cell_views, pick_points
from weldplace.robot.controller import model_angles


def positioner_figures(doc: dict, cols: dict, problem) -> list[tuple[str, str, object]]:
    """``(name, caption, figure)`` of a results folder's data (no physics beyond drawing
    the arm by forward kinematics)."""
    k = sum(c.startswith("qp") for c in cols)
    qp = np.stack([cols[f"qp{j}_deg"] for j in range(1, k + 1)], axis=1)
    shown = np.radians(np.stack([cols[f"q{j}_deg"] for j in range(1, 7)], axis=1))
    q = model_angles(problem.robot, shown)  # the file's angles are the controller's
    P = np.stack([cols[c] for c in PLACEMENT_COLUMNS], axis=1)
    P[:, :3] *= 1e-3
    names = [a["name"] for a in doc["settings"]["positioner"]["axes"]]
    static = doc["static"]["q_p_deg"] if doc["static"]["feasible"] else None
    S_static = cols["S_static"] if np.all(np.isfinite(cols["S_static"])) else None
    out = [
        ("positioner_axes", "Positioner axes along the seam",
         axes_figure(cols["s_mm"], qp, names, static)),
        ("S_static_vs_coordinated", "S along the seam, static against coordinated",
         compare_figure(cols["s_mm"], cols["S"], S_static)),
    ]  # fmt: skip
    views = cell_views(problem, P, q, pick_points(len(q)))
    c = problem.cell
    for v, fig in zip(views, cell_point_figures(views, qp, c.keepout_radius, c.keepout_height),
                      strict=True):  # fmt: skip
        out.append((f"cell_point{v['point']:03d}", f"The cell at seam point {v['point']}", fig))
    return out


def save_figures(folder: Path, figures) -> list[str]:
    """Each figure as PNG and SVG in ``folder``; return the paths."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, _caption, fig in figures:
        for ext in ("png", "svg"):
            p = folder / f"{name}.{ext}"
            fig.savefig(p, dpi=110)
            paths.append(str(p))
    return paths


def problem_of(path: Path, doc: dict):
    from weldplace.report.folders import check_inputs

    check_inputs(path, doc.get("inputs"), "rerun the weldplace positioner command")
    try:
        return ProblemSpec.from_dict(doc["problem"]).build()
    except WeldplaceError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise StudyError(f"{path}: damaged problem: {exc}") from None


def _coordinated_modes(doc: dict, cols: dict, problem):
    """Natural frequencies along the coordinated weld, from the points file's joints."""
    from weldplace.modes.seam import path_modes

    shown = np.radians(np.stack([cols[f"q{j}_deg"] for j in range(1, 7)], axis=1))
    q = model_angles(problem.robot, shown)
    return path_modes(problem, q, True, doc["configuration"])


def build_positioner_report(folder: Path) -> Path:
    """``folder/report.html`` for a positioner results folder; figures in ``figures/``."""
    from weldplace.positioner.files import RESULT_FILE, read_results
    from weldplace.report.html import CSS, _f, _img, _table, interactive_section, modes_section

    doc, cols = read_results(folder)
    problem = problem_of(folder / RESULT_FILE, doc)
    out = folder / "report.html"
    check_targets([out, folder / "figures"], dirs=(folder / "figures",))
    view = interactive_section(folder)  # reads and checks the folder's files first
    figures = positioner_figures(doc, cols, problem)
    st, co, gain = doc["static"], doc["coordinated"], doc["gain_pct"]
    rows = [
        ["static (axes held)", _f(st["S_P"]), _f(st["S_min"], ".4f")],
        ["coordinated", _f(co["S_P"]), _f(co["S_min"], ".4f")],
        ["gain [%]", _f(gain["S_P"], ".1f"), _f(gain["S_min"], ".1f")],
    ]
    grid = doc["grid"]
    T = "; ".join(" ".join(f"{v:.6g}" for v in r) for r in doc["T_base"])
    M = "; ".join(" ".join(f"{v:.6g}" for v in r) for r in doc["mount"])
    body = [
        "<h2>Setup</h2>",
        _table(
            ["", ""],
            [
                ["robot", problem.robot.name],
                ["seam", f"{problem.seam.name}, {problem.n_points} points"],
                ["positioner", doc["positioner"]],
                ["base x, y, z [m], A [°]", ", ".join(f"{v:.4g}" for v in doc["base"])],
                ["T_base", T],
                ["T_mount", M],
                ["feed rate [mm/s]", _f(doc["settings"]["feed_rate_mm_s"], "g")],
                ["grid", f"{' × '.join(map(str, grid['shape']))} at {grid['step_deg']}°, "
                 f"{grid['distinct_states']} distinct states"],
                ["seed, version", f"{doc['seed']}, weldplace {doc['version']}"],
            ],
        ),
        "<h2>Static against coordinated</h2>",
        _table(["", "S_P", "S_min"], rows),
        *(f"<h3>{html.escape(cap)}</h3>{_img(fig, cap)}" for _n, cap, fig in figures),
    ]  # fmt: skip
    if problem.robot.has_inertia:  # natural frequencies of the coordinated weld (docs/model.md §11)
        body.append(modes_section(_coordinated_modes(doc, cols, problem), problem.spindle_rpm,
                                  lambda fig, cap, _name: _img(fig, cap)))  # fmt: skip
    body.append(view)
    title = f"Positioner linkage: {problem.seam.name} on {doc['positioner']}"
    page = (
        f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}'
        f"</title><style>{CSS}</style></head><body><h1>{html.escape(title)}</h1>"
        f'<p class="note">weldplace {__version__}. Coordinated weld (model.md §10): positioner '
        "axes per seam point maximising S_P = Σ S_i.</p>" + "\n".join(body) + "</body></html>\n"
    )
    save_figures(folder / "figures", figures)
    write_text_atomic(out, page)
    return out
