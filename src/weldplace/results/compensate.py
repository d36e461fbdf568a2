"""The compensated path of one placement (``weldplace compensate --out``, or beside a run
with ``optimize --compensate``): ``compensated_points.csv`` (the commanded path per seam
point) and ``compensation.json`` (`objective.compensate.CompensatedPath.summary`, the
placement, the case). Of a part (issue #26): every seam's rows with a ``seam`` column
first, and the record's keys over the whole part plus ``n_seams`` and ``seams``
(`objective.compensate.PartCompensation.summary`).

Read back, the points file must agree with the record: its largest lateral deviations and
residual are those ``compensation.json`` states (`CROSS_CHECK`), so an edited file is
refused rather than reported.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.errors import StudyError
from weldplace.files import dump_json, load_json
from weldplace.io import write_csv_atomic, write_text_atomic
from weldplace.objective.compensate import EXTRA_COLUMNS, CompensatedPath, PartCompensation
from weldplace.objective.part import PartProblem
from weldplace.objective.report import POINT_COLUMNS
from weldplace.objective.spec import ProblemSpec
from weldplace.results.common import build_problem, case_fields, finite, record_spec
from weldplace.stability.deflection import lateral_uncertainty

POINTS_FILE = "compensated_points.csv"
RESULT_FILE = "compensation.json"
HINT = "rerun weldplace compensate (or optimize --compensate) into the folder"
KEYS = (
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
#: record key → (points-file column, its largest |value| must equal the key's value)
CROSS_CHECK = {
    "max_lateral_before_mm": "nominal_dev_lateral_mm",
    "max_lateral_after_mm": "predicted_dev_lateral_mm",
    "residual_after_mm": "residual_mm",
}
#: the points file holds 9 significant digits: its largest |value| may differ from the
#: record's by this much (relative), plus `CROSS_ATOL` [mm]
CROSS_RTOL = 1e-6
CROSS_ATOL = 1e-9
#: the columns the report draws
DEVIATION_COLUMNS = (
    "s_mm",
    *(f"nominal_dev_{c}_mm" for c in ("feed", "lateral", "plunge")),
    *(f"predicted_dev_{c}_mm" for c in ("feed", "lateral", "plunge")),
)


def _uncertainty(cp: CompensatedPath) -> dict:
    """± of the nominal path from the robot file's stiffness uncertainty (where it has one)."""
    pr = cp.problem
    lat = 1e3 * cp.result.deviation_before[:, 1]
    unc = lateral_uncertainty(pr.robot, cp.nominal.q[0], lat, pr.force, pr.torque)
    return {k.replace("deviation", "before"): v for k, v in unc.items()}


def compensation_record(cp: CompensatedPath | PartCompensation, spec: ProblemSpec) -> dict:
    """What ``compensation.json`` holds and ``compensate --json`` prints (there with
    ``points_file`` as the path under the folder)."""
    summary = cp.summary()
    if isinstance(cp, PartCompensation):
        for s, path in zip(summary["seams"], cp.paths, strict=True):
            s.update(_uncertainty(path))
        problem, unc = cp.part, {}
    else:
        problem, unc = cp.problem, _uncertainty(cp)
    return {
        **summary,
        **unc,
        "placement": cp.placement.tolist(),
        "points_file": POINTS_FILE,
        **case_fields(spec),
        **problem.collision_record(),  # issue #22: say when a check is off
    }


def write_compensation(
    folder: Path, cp: CompensatedPath | PartCompensation, spec: ProblemSpec
) -> dict:
    """Write `POINTS_FILE`, then `RESULT_FILE`, into ``folder``; return the record."""
    folder = Path(folder)
    record = compensation_record(cp, spec)
    folder.mkdir(parents=True, exist_ok=True)
    first = ("seam",) if isinstance(cp, PartCompensation) else ()
    write_csv_atomic(folder / POINTS_FILE, cp.rows(), (*first, *POINT_COLUMNS, *EXTRA_COLUMNS))
    write_text_atomic(folder / RESULT_FILE, dump_json(record) + "\n")
    return record


def load_compensation(folder: Path) -> dict | None:
    """``compensation.json`` of ``folder`` checked (None when the folder has neither it nor
    the points file): a one-line `StudyError` when it is damaged or either file is missing."""
    folder = Path(folder)
    js, pts = folder / RESULT_FILE, folder / POINTS_FILE
    if not js.is_file() and not pts.is_file():
        return None
    if not js.is_file() or not pts.is_file():
        have, missing = (js, pts) if js.is_file() else (pts, js)
        raise StudyError(f"{folder}: {have.name} without {missing.name}", HINT)
    doc = load_json(js, StudyError, RESULT_FILE, HINT)
    missing = [k for k in KEYS if not isinstance(doc, dict) or k not in doc]
    if missing:
        raise StudyError(f"{js}: damaged {RESULT_FILE}: no {', '.join(missing)}", HINT)
    P = doc["placement"]
    ok = isinstance(P, list) and len(P) == 6 and all(map(finite, P))
    ok = ok and all(finite(doc[k]) for k in KEYS[1:-1]) and isinstance(doc["feasible"], bool)
    if not ok:
        raise StudyError(f"{js}: damaged {RESULT_FILE}: malformed values", HINT)
    if "seams" in doc:  # a part's (issue #26): every seam's record holds the same keys
        seams = doc["seams"]
        ok = isinstance(seams, list) and len(seams) >= 1 and doc.get("n_seams") == len(seams)
        ok = ok and all(
            isinstance(s, dict)
            and all(k in s for k in KEYS[1:])
            and all(finite(s[k]) for k in KEYS[1:-1])
            and isinstance(s.get("n_points"), int)
            for s in seams
        )
        if not ok:
            raise StudyError(f"{js}: damaged {RESULT_FILE}: malformed seams", HINT)
    return doc


def read_columns(path: Path, names, n: int | None = None) -> np.ndarray:
    """Columns ``names`` of a points CSV as floats ``(rows, len(names))``; with ``n``,
    exactly that many rows (one per seam point)."""
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            rows = list(csv.DictReader(fh))
        data = np.array([[float(r[c]) for c in names] for r in rows], dtype=float)
    except (OSError, KeyError, ValueError, TypeError, UnicodeDecodeError) as exc:
        raise StudyError(f"{path}: damaged {path.name}: {exc}", HINT) from None
    if n is not None and len(rows) != n:
        raise StudyError(f"{path}: damaged {path.name}: {len(rows)} rows for {n} seam points", HINT)
    if not np.isfinite(data).all():
        raise StudyError(f"{path}: damaged {path.name}: values not finite", HINT)
    return data.reshape(len(rows), len(names))


def compensated_points(
    folder: Path, doc: dict, n: int, seam: int | None = None
) -> dict[str, np.ndarray]:
    """The points file of a checked `load_compensation` record as columns
    (`DEVIATION_COLUMNS` and those of `CROSS_CHECK`), refused where its largest lateral
    deviations or residual are not the record's: the file was edited, or is another run's.

    Of a part's record (with ``seams``) every seam's rows are checked against its own
    record too, and with ``seam`` (1-based) only that seam's rows are returned."""
    path = Path(folder) / POINTS_FILE
    names = list(dict.fromkeys((*DEVIATION_COLUMNS, *CROSS_CHECK.values())))
    seams = doc.get("seams")
    data = read_columns(path, [*(["seam"] if seams else []), *names], n)
    which = data[:, 0].astype(int) if seams else np.ones(len(data), dtype=int)
    if seams:
        data = data[:, 1:]
        counts = [int(np.sum(which == k)) for k in range(1, len(seams) + 1)]
        if counts != [s["n_points"] for s in seams]:
            raise StudyError(
                f"{path}: damaged {POINTS_FILE}: rows per seam {counts}, but {RESULT_FILE} "
                f"says {[s['n_points'] for s in seams]}",
                HINT,
            )
    cols = {c: data[:, i] for i, c in enumerate(names)}
    records = [("", doc, np.ones(len(data), bool))]
    if seams:
        records += [(f"seam {k}: ", s, which == k) for k, s in enumerate(seams, start=1)]
    for where, rec, rows in records:
        for key, col in CROSS_CHECK.items():
            have, want = float(np.abs(cols[col][rows]).max()), float(rec[key])
            if not abs(have - want) <= CROSS_RTOL * abs(want) + CROSS_ATOL:
                raise StudyError(
                    f"{path}: {where}largest |{col}| {have:.6g} mm, but {RESULT_FILE} says "
                    f"{key} = {want:.6g} mm: the file was edited or belongs to another run",
                    HINT,
                )
    if seam is not None:
        cols = {c: v[which == seam] for c, v in cols.items()}
    return cols


@dataclass
class CompensateFolder:
    """A compensate folder read back: the record, its case and the checked points."""

    folder: Path
    record: dict
    spec: ProblemSpec
    problem: object
    kind: str = "compensate"

    @property
    def placement(self) -> list[float]:
        return [float(v) for v in self.record["placement"]]

    @property
    def title(self) -> str:
        if isinstance(self.problem, PartProblem):
            return f"a part of {self.problem.n_seams} seams: compensated placement"
        return f"{self.problem.seam.name}: compensated placement"


def read_compensate(folder: Path) -> CompensateFolder:
    """A compensate folder: `load_compensation`, the case rebuilt, the points cross-checked."""
    folder = Path(folder)
    doc = load_compensation(folder)
    path = folder / RESULT_FILE
    if doc is None or not isinstance(doc.get("problem"), dict):
        raise StudyError(f"{path}: damaged {RESULT_FILE}: no problem", HINT)
    spec = record_spec(path, doc, HINT)
    problem = build_problem(path, spec, HINT)
    compensated_points(folder, doc, problem.n_points)
    return CompensateFolder(folder, doc, spec, problem)
