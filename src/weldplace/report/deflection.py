"""Report sections of the deflection (docs/model.md §9): deviation along the seam, nominal and
compensated (`weldplace compensate`, `optimize --compensate`), and the Pareto front
(`weldplace pareto`), for the folders that hold them."""

from __future__ import annotations

import csv
import html
from pathlib import Path

import numpy as np

from weldplace.errors import StudyError
from weldplace.files import load_json

COMPENSATED = "compensated_points.csv"
COMPENSATION = "compensation.json"
PARETO = "pareto.json"
_HINT = "rerun the command that wrote the folder"
_COMP_HINT = "rerun weldplace compensate (or optimize --compensate) into the folder"
_PARETO_HINT = "rerun the weldplace pareto command that wrote the folder"
#: the figure and table of a pareto folder, regenerated from pareto.json when missing
PARETO_FILES = ("pareto.png", "pareto.svg", "pareto_front.csv")


def _columns(path: Path, names, n: int | None = None) -> np.ndarray:
    """Columns ``names`` of a points CSV as floats ``(n, len(names))``; with ``n``, exactly
    that many rows (one per seam point)."""
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
        data = np.array([[float(r[c]) for c in names] for r in rows], dtype=float)
    except (OSError, KeyError, ValueError, TypeError, UnicodeDecodeError) as exc:
        raise StudyError(f"{path}: damaged {path.name}: {exc}", _COMP_HINT) from None
    if n is not None and len(rows) != n:
        raise StudyError(
            f"{path}: damaged {path.name}: {len(rows)} rows for {n} seam points", _COMP_HINT
        )
    if not np.isfinite(data).all():
        raise StudyError(f"{path}: damaged {path.name}: values not finite", _COMP_HINT)
    return data


_COMP_KEYS = (
    "placement",
    "residual_before_mm",
    "residual_before_deg",
    "residual_after_mm",
    "residual_after_deg",
    "max_lateral_before_mm",
    "max_lateral_after_mm",
    "iterations",
    "feasible",
)


def load_compensation(folder: Path) -> dict | None:
    """``compensation.json`` of ``folder`` checked (None when the folder has neither it nor
    the compensated points file): a one-line `StudyError` when it is damaged or either
    file is missing."""
    js, pts = folder / COMPENSATION, folder / COMPENSATED
    if not js.is_file() and not pts.is_file():
        return None
    if not js.is_file() or not pts.is_file():
        have, missing = (js, pts) if js.is_file() else (pts, js)
        raise StudyError(f"{folder}: {have.name} without {missing.name}", _COMP_HINT)
    doc = load_json(js, StudyError, COMPENSATION, _COMP_HINT)
    missing = [k for k in _COMP_KEYS if not isinstance(doc, dict) or k not in doc]
    if missing:
        raise StudyError(f"{js}: damaged {COMPENSATION}: no {', '.join(missing)}", _COMP_HINT)
    try:
        P = np.array(doc["placement"], dtype=float)
        ok = P.shape == (6,) and np.isfinite(P).all()
        ok = ok and all(
            isinstance(doc[k], int | float) and np.isfinite(doc[k]) for k in _COMP_KEYS[1:-1]
        )
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise StudyError(f"{js}: damaged {COMPENSATION}: malformed values", _COMP_HINT)
    return doc


def same_placement(a, b) -> bool:
    return bool(np.allclose(np.asarray(a, float), np.asarray(b, float), rtol=0, atol=1e-9))


def deviation_section(folder: Path, problem, P, img) -> str:
    """Deviation along the seam at placement ``P``: the kernel's linear one, or, where the
    folder holds a compensated path of ``P``, its nominal and predicted (compensated)
    deviations and residuals. A compensation of another placement is left out, with a
    note; a damaged one is a `StudyError`."""
    from weldplace.plots.deflection import deviation_figure

    ev = problem.evaluate(np.asarray(P, dtype=float))
    comp = load_compensation(folder)
    other = ""
    if comp is not None and not same_placement(comp["placement"], P):
        other = (
            f" The folder's {COMPENSATION} is for placement "
            f"{np.round(comp['placement'], 6).tolist()}, not this one "
            f"({np.round(np.asarray(P, float), 6).tolist()}): its compensated path is left out "
            f"(rerun weldplace compensate --placement … for this placement)."
        )
        comp = None
    table = ""
    if comp is not None:
        cols = ("s_mm", *(f"nominal_dev_{c}_mm" for c in ("feed", "lateral", "plunge")))
        cols += tuple(f"predicted_dev_{c}_mm" for c in ("feed", "lateral", "plunge"))
        data = _columns(folder / COMPENSATED, cols, problem.n_points)
        s_mm, nominal, after = data[:, 0], data[:, 1:4], data[:, 4:7]
        note = (
            f"Compensated path ({COMPENSATED}): largest lateral deviation "
            f"{np.abs(nominal[:, 1]).max():.3f} mm nominal, {np.abs(after[:, 1]).max():.2e} mm "
            "predicted after compensation (deflected pose through full forward kinematics; "
            f"the linear model, model.md §9, gives {float(ev.max_lateral_deviation_mm[0]):.3f} mm)."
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


def compensation_title(folder: Path) -> tuple[dict, dict]:
    """``(compensation.json, its problem dict)`` of a compensate folder."""
    doc = load_compensation(folder)
    if doc is None or not isinstance(doc.get("problem"), dict):
        raise StudyError(f"{folder / COMPENSATION}: damaged {COMPENSATION}: no problem", _COMP_HINT)
    return doc, doc["problem"]


def regenerate_pareto_files(folder: Path, doc: dict) -> list[str]:
    """Write again those of `PARETO_FILES` that are missing, from pareto.json."""
    from weldplace.cli.pareto import write_figure, write_front

    missing = [f for f in PARETO_FILES if not (folder / f).is_file()]
    try:
        if any(f.endswith((".png", ".svg")) for f in missing):
            write_figure(folder, doc, doc["sample_S_P"], doc["sample_max_lateral_deviation_mm"])
        if "pareto_front.csv" in missing:
            write_front(folder, doc["front"])
    except (KeyError, TypeError, ValueError) as exc:
        raise StudyError(f"{folder / PARETO}: damaged {PARETO}: {exc}", _PARETO_HINT) from None
    return missing


def pareto_section(folder: Path, img) -> str:
    """The front of S_P against the largest lateral deviation and the rank correlation."""
    from weldplace.plots.deflection import pareto_figure

    doc = load_json(folder / PARETO, StudyError, PARETO, _PARETO_HINT)
    try:
        front = doc["front"]
        S = np.array([e["S_P"] for e in front], dtype=float)
        dev = np.array([e["max_lateral_deviation_mm"] for e in front], dtype=float)
        s, d = doc["stability_optimal"], doc["deviation_optimal"]
        fig = pareto_figure(
            S,
            dev,
            np.array(doc["sample_S_P"], dtype=float),
            np.array(doc["sample_max_lateral_deviation_mm"], dtype=float),
            (s["S_P"], s["max_lateral_deviation_mm"]),
            (d["S_P"], d["max_lateral_deviation_mm"]),
        )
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
        raise StudyError(f"{folder / PARETO}: damaged {PARETO}: {exc}", _PARETO_HINT) from None
    return f"<h2>Stability against deviation</h2><p>{html.escape(text)}</p>" + img(
        fig, "Pareto front of S_P and lateral deviation", "pareto"
    )
