"""``weldplace modes``: natural frequencies along the seam and safe spindle speeds."""

from __future__ import annotations

from pathlib import Path

import click
import numpy as np

from weldplace.cell.placement import check_placement
from weldplace.cli.common import (
    POSITIVE,
    Finite,
    compile_notice,
    emit_json,
    placement_option,
)
from weldplace.cli.options import case_command
from weldplace.files import dump_json
from weldplace.io import write_csv_atomic, write_text_atomic
from weldplace.objective.modes import joined_modes, modes_doc, part_modes, seam_modes, spindle_note
from weldplace.objective.part import PartProblem
from weldplace.robot.modes import HARMONICS, N_MODES, RPM_RANGE
from weldplace.version import __version__

#: default margin between every mode and every spindle harmonic [%]
DEFAULT_MARGIN_PCT = 10.0


@click.command(short_help="Natural frequencies along the seam, safe spindle speeds.")
@placement_option
@click.option(
    "--margin",
    "margin_pct",
    type=Finite(0.0, 100.0),
    default=DEFAULT_MARGIN_PCT,
    show_default=True,
    metavar="PCT",
    help="Safe speeds keep every harmonic this far from every mode [% of the mode].",
)
@click.option(
    "--rpm-range",
    type=(POSITIVE, POSITIVE),
    default=RPM_RANGE,
    show_default=True,
    metavar="LO HI",
    help="Spindle speeds searched for safe bands and drawn in the Campbell chart [rpm].",
)
@case_command(
    bounds=False,
    search=False,
    extra=("spindle_rpm",),
    out="Write modes.json, modes.csv and the figures (PNG and SVG) here.",
)
def modes(placement, rpm, margin_pct, rpm_range, out_dir, as_json, spec):
    """Lowest three natural frequencies of the flexible-joint robot at every seam point.

    Solves K v = ω² M(θ) v (joint stiffness K, mass matrix M from the robot file's link
    masses, centres of mass and inertias; motor inertias neglected), and the margin
    |k·rpm/60 − f| / f of every mode to the spindle harmonics k = 1…5. fsw-heavy's
    masses are estimates (see its file).
    """
    if not rpm_range[0] < rpm_range[1]:
        raise click.BadParameter(
            f"LO {rpm_range[0]:g} must be below HI {rpm_range[1]:g}", param_hint="--rpm-range"
        )
    check_placement(placement, "--placement")
    problem = spec.build()
    part = isinstance(problem, PartProblem)
    with compile_notice():
        if part:
            sms = part_modes(problem, np.array(placement))
            sm = joined_modes(sms)
        else:
            sm = seam_modes(problem, np.array(placement))
    doc = modes_doc(sm, rpm, margin_pct, tuple(rpm_range), HARMONICS)
    if part:
        doc = _part_doc(problem, sms, doc, rpm, margin_pct, tuple(rpm_range))
    else:
        doc = {"seam": problem.seam.name, **doc}
    note = spindle_note(problem.robot)
    doc = {
        "placement": list(placement),
        "robot": problem.robot.name,
        **doc,
        "notes": [] if note is None else [note],
        **problem.collision_record(),  # issue #22: say when a check is off
        "problem": spec.to_dict(),
        "inputs": spec.inputs(),
        "version": __version__,
    }
    if out_dir is not None:
        out_dir.mkdir(parents=True, exist_ok=True)
        doc["figures"] = _figures(sms if part else (sm,), sm, doc, out_dir)
        first = ("seam",) if part else ()
        write_csv_atomic(out_dir / "modes.csv", _rows(doc), (*first, *_COLUMNS))
        write_text_atomic(out_dir / "modes.json", dump_json(doc) + "\n")
        doc["out"] = str(out_dir)
    if as_json:
        emit_json(doc)
        return
    click.echo(_part_table(doc) if part else _table(doc))
    if doc.get("collision_checked_note"):  # issue #22: say when a check is off
        click.echo(f"collision  not checked: {doc['collision_checked_note']}")


_COLUMNS = (
    "point",
    "s_mm",
    *(f"f{m + 1}_hz" for m in range(N_MODES)),
    "margin_pct",
    *(f"joints_f{m + 1}" for m in range(N_MODES)),
)


#: the keys of a part's summary (`_part_doc`) that each seam's record holds too
_SEAM_KEYS = (
    *("feasible", "configuration", "n_points", "n_without_modes", "n_below_margin"),
    *("f_min_hz", "f_max_hz", "margin_pct_min", "worst_point", "rpm_safe", "safe_rpm"),
)


def _part_doc(part: PartProblem, sms, whole: dict, rpm, margin_pct, rpm_range) -> dict:
    """``modes --json`` of a part (issue #26): the summary over every seam's points
    (``whole``: `modes_doc` of all of them; safe speeds safe for every seam), each point
    with its ``seam`` (1-based) and its ``point`` within it; ``worst_seam`` and
    ``worst_point`` (within that seam); ``lowest_seam``, the seam of the lowest natural
    frequency, and ``lowest_f1_hz``; ``seams``, one record per seam (`_SEAM_KEYS`, its own
    safe speeds, ``lowest``)."""
    seams, k = [], 0
    for i, (sm, label, p) in enumerate(zip(sms, part.labels, part.problems, strict=True), 1):
        own = modes_doc(sm, rpm, margin_pct, rpm_range, HARMONICS)
        for j, point in enumerate(whole["points"][k : k + len(sm.f)], start=1):
            point["seam"], point["point"] = i, j
        k += len(sm.f)
        seams.append({"seam_number": i, "label": label, "seam": p.seam.name,
                      **{key: own[key] for key in _SEAM_KEYS}, "lowest": False})  # fmt: skip
    lowest = int(np.argmin([s["f_min_hz"][0] for s in seams]))
    seams[lowest]["lowest"] = True
    worst = whole["points"][whole["worst_point"] - 1]
    return {
        "n_seams": part.n_seams,
        **whole,
        "worst_seam": worst["seam"],
        "worst_point": worst["point"],
        "lowest_seam": lowest + 1,
        "lowest_f1_hz": seams[lowest]["f_min_hz"][0],
        "seams": seams,
    }


def _part_table(doc: dict) -> str:
    """The text of a part: the lowest mode and the safe speeds over the part, then one
    block per seam (its modes' ranges, its smallest margin, its own safe speeds)."""
    bands = ", ".join(f"{a:.0f}–{b:.0f}" for a, b in doc["safe_rpm"]) or "none"
    low = doc["seams"][doc["lowest_seam"] - 1]
    lines = [
        f"robot {doc['robot']}, a part of {doc['n_seams']} seams ({doc['n_points']} points)"
        + ("" if doc["feasible"] else "  (placement INFEASIBLE)"),
        f"lowest natural frequency over the part: f1 {doc['lowest_f1_hz']:.2f} Hz on seam "
        f"{doc['lowest_seam']} ({low['label']})",
        f"at {doc['rpm']:g} rpm ({doc['spindle_hz']:.2f} Hz): smallest margin "
        f"{doc['margin_pct_min']:.1f} % (seam {doc['worst_seam']}, point {doc['worst_point']}) — "
        + ("safe" if doc["rpm_safe"] else f"inside the ±{doc['required_margin_pct']:g} % band"),
        f"safe spindle speeds for every seam in {doc['rpm_range'][0]:g}–"
        f"{doc['rpm_range'][1]:g} rpm (every harmonic ≥ {doc['required_margin_pct']:g} % from "
        f"every mode): {bands}",
    ]
    for s in doc["seams"]:
        mark = "  <- lowest" if s["lowest"] else ""
        lines.append(
            f"seam {s['seam_number']}     {s['label']} ({s['seam']}): {s['n_points']} points, "
            f"{s['configuration']}" + ("" if s["feasible"] else " (INFEASIBLE)") + mark
        )
        for m in range(len(s["f_min_hz"])):
            lines.append(
                f"  f{m + 1:<5}{s['f_min_hz'][m]:>10.2f}{s['f_max_hz'][m]:>10.2f}  Hz (min, max)"
            )
        own = ", ".join(f"{a:.0f}–{b:.0f}" for a, b in s["safe_rpm"]) or "none"
        lines.append(
            f"  smallest margin {s['margin_pct_min']:.1f} % (point {s['worst_point']}); "
            f"safe speeds for this seam: {own}"
        )
    if "figures" in doc:
        lines.append("figures: " + ", ".join(doc["figures"]))
    lines += [f"note: {n}" for n in doc["notes"]]
    return "\n".join(lines)


def _rows(doc: dict) -> list[dict]:
    rows = []
    for p in doc["points"]:
        row = {"point": p["point"], "s_mm": p["s_mm"], "margin_pct": p["margin_pct"]}
        if "seam" in p:
            row["seam"] = p["seam"]
        for m in range(N_MODES):
            row[f"f{m + 1}_hz"] = None if p["f_hz"] is None else p["f_hz"][m]
            row[f"joints_f{m + 1}"] = (
                None if p["joints"] is None else " ".join(map(str, p["joints"][m]))
            )
        rows.append(row)
    return rows


def _table(doc: dict) -> str:
    lines = [
        f"robot {doc['robot']}, seam {doc['seam']} ({doc['n_points']} points), "
        f"{doc['configuration']}" + ("" if doc["feasible"] else "  (placement INFEASIBLE)"),
        f"{'mode':<6}{'min [Hz]':>10}{'max [Hz]':>10}   joints that move (first point)",
    ]
    first = next(p for p in doc["points"] if p["f_hz"] is not None)
    for m in range(N_MODES):
        joints = ", ".join(f"q{j}" for j in first["joints"][m])
        lines.append(
            f"f{m + 1:<5}{doc['f_min_hz'][m]:>10.2f}{doc['f_max_hz'][m]:>10.2f}   {joints}"
        )
    worst = doc["points"][doc["worst_point"] - 1]["nearest"]
    lines.append(
        f"at {doc['rpm']:g} rpm ({doc['spindle_hz']:.2f} Hz): smallest margin "
        f"{doc['margin_pct_min']:.1f} % (point {doc['worst_point']}, f{worst['mode']} vs "
        f"harmonic {worst['harmonic']}) — "
        + ("safe" if doc["rpm_safe"] else f"inside the ±{doc['required_margin_pct']:g} % band")
    )
    bands = ", ".join(f"{a:.0f}–{b:.0f}" for a, b in doc["safe_rpm"]) or "none"
    lines.append(
        f"safe spindle speeds in {doc['rpm_range'][0]:g}–{doc['rpm_range'][1]:g} rpm "
        f"(every harmonic ≥ {doc['required_margin_pct']:g} % from every mode): {bands}"
    )
    if "figures" in doc:
        lines.append("figures: " + ", ".join(doc["figures"]))
    lines += [f"note: {n}" for n in doc["notes"]]
    return "\n".join(lines)


def _figures(sms, sm, doc: dict, out_dir: Path) -> list[str]:
    """The frequencies along each seam of ``sms`` (``seamK_`` in front of a part's) and
    the Campbell chart of all their points ``sm``."""
    from weldplace.plots.modes import campbell_figure, frequencies_figure

    figs = {}
    for k, one in enumerate(sms, start=1):
        name = "modes_along_seam" if len(sms) == 1 else f"seam{k}_modes_along_seam"
        title = (
            ""
            if len(sms) == 1
            else (
                f"Seam {k} ({doc['seams'][k - 1]['label']}): natural frequencies along the seam "
                f"(dashed: harmonics of {doc['rpm']:g} rpm)"
            )
        )
        figs[name] = frequencies_figure(one.s_mm, one.f, doc["rpm"], doc["harmonics"], title)
    figs["modes_campbell"] = campbell_figure(
        sm.f, doc["rpm"], doc["harmonics"], doc["rpm_range"], doc["safe_rpm"]
    )
    names = []
    for name, fig in figs.items():
        for ext in ("png", "svg"):
            path = out_dir / f"{name}.{ext}"
            fig.savefig(path, dpi=110)
            names.append(str(path))
    return names
