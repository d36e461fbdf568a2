"""Report sections of the deflection (docs/model.md §9): deviation along the seam, nominal and
compensated (`weldplace compensate`, `optimize --compensate`), and the Pareto front
(`weldplace pareto`), for the folders that hold them. The files are read through
`results.compensate` and `results.pareto`."""

from __future__ import annotations

import html
from pathlib import Path

import numpy as np

from weldplace.errors import StudyError
from weldplace.report.page import figure_bytes
from weldplace.results import compensate as comp_files
from weldplace.results import pareto as pareto_files
from weldplace.stability.deflection import Z95, lateral_uncertainty


def same_placement(a, b) -> bool:
    return bool(np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=0, atol=1e-9))


def deviation_section(folder: Path, problem, P, img, part=None, seam: int | None = None) -> str:
    """Deviation along the seam at placement ``P``: the kernel's linear one, or, where the
    folder holds a compensated path of ``P``, its nominal and predicted (compensated)
    deviations and residuals (the points file cross-checked against compensation.json).
    A compensation of another placement is left out, with a note; a damaged or edited
    one is a `StudyError`. Of seam ``seam`` (1-based) of ``part`` (a `PartProblem`,
    ``problem`` its seam's): that seam's rows and record of a part's compensation."""
    from weldplace.plots.deflection import deviation_figure  # matplotlib

    ev = problem.evaluate(np.asarray(P, dtype=float))
    comp = comp_files.load_compensation(folder)
    if comp is not None and part is not None and comp.get("n_seams") != part.n_seams:
        raise StudyError(
            f"{folder / comp_files.RESULT_FILE}: a compensation of "
            f"{comp.get('n_seams') or 1} seam(s) beside a part of {part.n_seams}",
            comp_files.HINT,
        )
    other = ""
    if comp is not None and not same_placement(comp["placement"], P):
        other = (
            f" The folder's {comp_files.RESULT_FILE} is for placement "
            f"{np.round(comp['placement'], 6).tolist()}, not this one "
            f"({np.round(np.asarray(P, float), 6).tolist()}): its compensated path is left out "
            f"(rerun weldplace compensate --placement … for this placement)."
        )
        comp = None
    table = ""
    if comp is not None:
        n = problem.n_points if part is None else part.n_points
        cols = comp_files.compensated_points(folder, comp, n, seam)
        if part is not None:
            comp = comp["seams"][seam - 1]
        s_mm = cols["s_mm"]
        nominal = np.stack([cols[f"nominal_dev_{c}_mm"] for c in ("feed", "lateral", "plunge")], 1)
        after = np.stack([cols[f"predicted_dev_{c}_mm"] for c in ("feed", "lateral", "plunge")], 1)
        note = (
            f"Compensated path ({comp_files.POINTS_FILE}): largest lateral deviation "
            f"{comp['max_lateral_before_mm']:.3f} mm nominal, "
            f"{comp['max_lateral_after_mm']:.2e} mm predicted after compensation (deflected "
            "pose through full forward kinematics; the linear model, docs/model.md §9, gives "
            f"{float(ev.max_lateral_deviation_mm[0]):.3f} mm)."
        )
        table = compensation_table(comp)
    else:
        s = np.linalg.norm(np.diff(problem.seam.points, axis=0), axis=1)
        s_mm = 1e3 * np.concatenate([[0.0], np.cumsum(s)])
        nominal, after = ev.deviation_mm[0], None
        note = (
            f"Largest lateral deviation {float(ev.max_lateral_deviation_mm[0]):.3f} mm "
            "(linear model, model.md §9); weldplace compensate writes the compensated path." + other
        )
    lat = ev.deviation_mm[0, :, 1]
    unc = lateral_uncertainty(problem.robot, ev.q[0], lat, problem.force, problem.torque)
    if unc:  # the robot file carries stiffness uncertainties (weldplace robot identify)
        note += (
            f" From the robot file's stiffness uncertainty (linear propagation), the largest "
            f"linear lateral deviation is ± {Z95 * unc['max_lateral_deviation_std_mm']:.3f} mm "
            f"(95 %) at point {unc['max_lateral_deviation_point']}."
        )
    return (
        f"<h2>Deviation under the welding wrench</h2><p>{html.escape(note)}</p>"
        + img(deviation_figure(s_mm, nominal, after), "deviation along the seam", "deviation")
        + table
    )


def compensation_table(comp: dict) -> str:
    """The residuals before and after compensation, the largest lateral deviation."""
    rows = [
        ("largest residual, position [mm]", comp["residual_before_mm"], comp["residual_after_mm"]),
        ("largest residual, angle [°]", comp["residual_before_deg"], comp["residual_after_deg"]),
        (
            "largest |lateral| deviation [mm] (full FK)",
            comp["max_lateral_before_mm"],
            comp["max_lateral_after_mm"],
        ),
    ]
    body = "".join(
        f"<tr><td>{html.escape(name)}</td><td>{b:.4g}</td><td>{a:.3g}</td></tr>"
        for name, b, a in rows
    )
    feas = "feasible" if comp["feasible"] else "INFEASIBLE"
    return (
        "<h3>Compensation residual</h3><table><tr><th>largest over the seam</th>"
        f"<th>before</th><th>after</th></tr>{body}</table>"
        f"<p>{int(comp['iterations'])} iteration(s); commanded path {feas}.</p>"
    )


def _pareto_figure(doc: dict):
    from weldplace.plots.deflection import pareto_figure  # matplotlib

    s, d = doc["stability_optimal"], doc["deviation_optimal"]
    front = doc["front"]
    return pareto_figure(
        np.array([e["S_P"] for e in front], dtype=float),
        np.array([e["max_lateral_deviation_mm"] for e in front], dtype=float),
        np.array(doc["sample_S_P"], dtype=float),
        np.array(doc["sample_max_lateral_deviation_mm"], dtype=float),
        (s["S_P"], s["max_lateral_deviation_mm"]),
        (d["S_P"], d["max_lateral_deviation_mm"]),
    )


def pareto_figure_bytes(doc: dict) -> dict[str, bytes]:
    """pareto.png and pareto.svg of a pareto record (`results.pareto.pareto_record`)."""
    try:
        return figure_bytes(_pareto_figure(doc))
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        path = pareto_files.RESULT_FILE
        raise StudyError(f"{path}: damaged {path}: {exc}", pareto_files.HINT) from None


def pareto_section(folder: Path, doc: dict, img) -> str:
    """The front of S_P against the largest lateral deviation and the rank correlation,
    from a pareto record ``doc`` read from ``folder``."""
    path = Path(folder) / pareto_files.RESULT_FILE
    try:
        front = doc["front"]
        s, d = doc["stability_optimal"], doc["deviation_optimal"]
        fig = _pareto_figure(doc)
        rho = doc["spearman"]
        rho = f"{rho:+.3f}" if rho is not None else str(doc.get("spearman_note", "not defined"))
        text = (
            f"{len(front)} non-dominated placements. Stability-optimal: S_P {s['S_P']:.2f}, "
            f"{s['max_lateral_deviation_mm']:.4f} mm; deviation-optimal: S_P {d['S_P']:.2f}, "
            f"{d['max_lateral_deviation_mm']:.4f} mm. Spearman's rank correlation of S_P and "
            f"the largest lateral deviation over {doc['samples_feasible']} random feasible "
            f"placements: {rho}."
        )
    except (KeyError, TypeError, ValueError, IndexError, AttributeError) as exc:
        raise StudyError(
            f"{path}: damaged {pareto_files.RESULT_FILE}: {exc}", pareto_files.HINT
        ) from None
    return f"<h2>Stability against deviation</h2><p>{html.escape(text)}</p>" + img(
        fig, "Pareto front of S_P and lateral deviation", "pareto"
    )
