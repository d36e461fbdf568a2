"""Figures and the page body of a positioner results folder (`weldplace positioner --out`),
read through `results.positioner`."""

from __future__ import annotations

import html

import numpy as np

from weldplace.objective.modes import path_modes
from weldplace.positioner.export import PLACEMENT_COLUMNS, cell_views, pick_points
from weldplace.report.modes import modes_section
from weldplace.report.page import fmt, table
from weldplace.results.positioner import PositionerFolder

#: what a positioner page says under its title
NOTE = "Coordinated weld (model.md §10): positioner axes per seam point maximising S_P = Σ S_i."


def positioner_figures(res: PositionerFolder) -> list[tuple[str, str, object]]:
    """``(name, caption, figure)`` of a positioner folder's data (no physics beyond drawing
    the arm by forward kinematics)."""
    from weldplace.plots.positioner import axes_figure, cell_point_figures, compare_figure

    doc, cols, problem = res.record, res.cols, res.problem
    k = sum(c.startswith("qp") for c in cols)
    qp = np.stack([cols[f"qp{j}_deg"] for j in range(1, k + 1)], axis=1)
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
    views = cell_views(problem, P, res.q, pick_points(len(res.q)))
    c = problem.cell
    for v, fig in zip(views, cell_point_figures(views, qp, c.keepout_radius, c.keepout_height),
                      strict=True):  # fmt: skip
        out.append((f"cell_point{v['point']:03d}", f"The cell at seam point {v['point']}", fig))
    return out


def write_figures(res: PositionerFolder, img) -> list[str]:
    """Each figure through ``img(fig, caption, name)`` (`report.page.Figures`); return the
    HTML of each under its caption. Of a part: every seam's, named ``seamK_…``."""
    if res.n_seams > 1:
        return [h for k in range(1, res.n_seams + 1) for h in _seam_figures(res, img, k)]
    return [
        f"<h3>{html.escape(cap)}</h3>{img(fig, cap, name)}"
        for name, cap, fig in positioner_figures(res)
    ]


def _seam_img(img, k: int):
    def seam_img(fig, alt, name):
        return img(fig, f"seam {k}: {alt}", f"seam{k}_{name}")

    return seam_img


def _seam_figures(res: PositionerFolder, img, k: int) -> list[str]:
    return write_figures(res.seam_folder(k), _seam_img(img, k))


def _part_body(res: PositionerFolder, img) -> tuple[str, list[str]]:
    """A part's page: the setup, the seams' sums, the moves between seams, then each seam
    as the page of one seam (its figures ``seamK_…``)."""
    doc = res.record
    st, co, gain = doc["static"], doc["coordinated"], doc["gain_pct"]
    ps = doc.get("part_static")
    base = ", ".join(f"{v:.4g}" for v in doc["base"])
    rows = [
        ["every seam held still at its own axes", fmt(st["S_P"]), fmt(st["S_min"], ".4f")],
        ["coordinated, seam by seam", fmt(co["S_P"]), fmt(co["S_min"], ".4f")],
        ["gain [%]", fmt(gain["S_P"], ".1f"), fmt(gain["S_min"], ".1f")],
    ]
    if ps is not None:
        rows.insert(0, ["one held pose for all seams (the base search)", fmt(ps["S_P"]),
                        fmt(ps["S_min"], ".4f")])  # fmt: skip
    moves = [
        [f"{t['from_seam']} → {t['to_seam']}",
         ", ".join(f"{v:.2f}" for v in t["qp_from_deg"]),
         ", ".join(f"{v:.2f}" for v in t["qp_to_deg"]), fmt(t["duration_s"], ".1f")]
        for t in doc["transitions"]
    ]  # fmt: skip
    body = [
        "<h2>Part</h2>",
        table(
            ["", ""],
            [
                ["robot", res.problem.robot.name],
                [
                    "seams",
                    ", ".join(f"{s['label']} ({s['n_points']} points)" for s in doc["seams"]),
                ],
                ["positioner", doc["positioner"]],
                ["base x, y, z [m], A [°]", base + (" (given)" if ps is None else " (searched)")],
            ],
        ),
        "<h2>Sums over the seams</h2>",
        table(["", "S_P", "S_min"], rows),
        "<h2>Between seams</h2><p>The robot retracts and moves (joint move) to the next "
        "seam's approach while the positioner turns (at its maximum speeds; not checked "
        "for collisions).</p>",
        table(["seams", "axes from [°]", "axes to [°]", "time [s]"], moves),
    ]
    for k in range(1, res.n_seams + 1):
        title, sections = positioner_body(res.seam_folder(k), _seam_img(img, k))
        label = doc["seams"][k - 1]["label"]
        body += [f"<h2>Seam {k}: {html.escape(label)}</h2>", *sections[1:]]
    title = f"Positioner linkage: a part of {res.n_seams} seams on {doc['positioner']}"
    return title, body


def positioner_body(res: PositionerFolder, img) -> tuple[str, list[str]]:
    """The title and page sections of a positioner folder (of a part: `_part_body`)."""
    if res.n_seams > 1:
        return _part_body(res, img)
    doc, problem = res.record, res.problem
    st, co, gain = doc["static"], doc["coordinated"], doc["gain_pct"]
    rows = [
        ["static (axes held)", fmt(st["S_P"]), fmt(st["S_min"], ".4f")],
        ["coordinated", fmt(co["S_P"]), fmt(co["S_min"], ".4f")],
        ["gain [%]", fmt(gain["S_P"], ".1f"), fmt(gain["S_min"], ".1f")],
    ]
    grid = doc["grid"]
    T = "; ".join(" ".join(f"{v:.6g}" for v in r) for r in doc["T_base"])
    M = "; ".join(" ".join(f"{v:.6g}" for v in r) for r in doc["mount"])
    body = [
        "<h2>Setup</h2>",
        table(
            ["", ""],
            [
                ["robot", problem.robot.name],
                ["seam", f"{problem.seam.name}, {problem.n_points} points"],
                ["positioner", doc["positioner"]],
                ["base x, y, z [m], A [°]", ", ".join(f"{v:.4g}" for v in doc["base"])],
                ["T_base", T],
                ["T_mount", M],
                ["feed rate [mm/s]", fmt(doc["settings"]["feed_rate_mm_s"], "g")],
                ["grid", f"{' × '.join(map(str, grid['shape']))} at {grid['step_deg']}°, "
                 f"{grid['distinct_states']} distinct states"],
                ["seed, version", f"{doc['seed']}, weldplace {doc['version']}"],
            ],
        ),
        "<h2>Static against coordinated</h2>",
        table(["", "S_P", "S_min"], rows),
        *write_figures(res, img),
    ]  # fmt: skip
    if problem.robot.has_inertia:  # natural frequencies of the coordinated weld (docs/model.md §11)
        sm = path_modes(problem, res.q, True, doc["configuration"])
        body.append(modes_section(sm, problem.spindle_rpm, img, problem.robot))
    title = f"Positioner linkage: {problem.seam.name} on {doc['positioner']}"
    return title, body
