"""The folder of one optimisation (``weldplace optimize --out``): ``result.json`` (the run
record: `study.run.PlacementRun.record` with the case, budget, pose matrix and angle
convention), ``points.csv`` (per seam point at the optimum) and ``case.toml`` (the replay).

The record schema (`RECORD_KEYS`, `malformed_fields`) is also that of a study's run files.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.case.file import Case, write_case_folder
from weldplace.cell.placement import check_placement, placement_pose
from weldplace.errors import InputError, StudyError
from weldplace.files import dump_json
from weldplace.io import write_csv_atomic, write_text_atomic
from weldplace.objective.margins import placement_margins, spacing_record
from weldplace.objective.part import PartProblem, leg_records, part_record
from weldplace.objective.report import POINT_COLUMNS, point_rows
from weldplace.objective.robust import sample_box
from weldplace.objective.spec import ProblemSpec
from weldplace.results.common import HINT, case_fields, finite, load_record, record_problem
from weldplace.robot.controller import convention_doc
from weldplace.stability.deflection import lateral_uncertainty

RESULT_FILE = "result.json"
POINTS_FILE = "points.csv"
CASE_FILE = "case.toml"
#: keys every run record holds, with the types `malformed_fields` checks
RECORD_KEYS = ("method", "seed", "placement", "S_P", "feasible", "history")
#: how the record's max_lateral_deviation_mm is computed (Δx = J K⁻¹ Jᵀ W); the
#: compensated path's are "fk_deflected"
LATERAL_MODEL = "linear"
#: the compensation summary a run record carries (`optimize --compensate`)
COMPENSATION_KEYS = (
    "residual_before_mm",
    "residual_after_mm",
    "max_lateral_before_mm",
    "max_lateral_after_mm",
    "lateral_model",
    "iterations",
    "feasible",
    "points_file",
)
#: keys of the record that name a file of the folder (`results.common.printed`)
PATH_KEYS = ("compensation.points_file",)


def malformed_fields(rec: dict) -> list[str]:
    """The fields of a run record (`PlacementRun.record`) that are missing or do not have
    the type that studies and reports read: a damaged file, to be re-run or refused."""
    missing = [k for k in RECORD_KEYS if k not in rec]
    if missing:
        return missing
    h = rec["history"]
    checks = {
        "method": isinstance(rec["method"], str),
        "seed": isinstance(rec["seed"], int) and not isinstance(rec["seed"], bool),
        "placement": isinstance(rec["placement"], list)
        and len(rec["placement"]) == 6
        and all(map(finite, rec["placement"])),
        "S_P": rec["S_P"] is None or finite(rec["S_P"]),
        "feasible": isinstance(rec["feasible"], bool),
        "history": isinstance(h, dict)
        and isinstance(h.get("nfev"), list)
        and isinstance(h.get("S_P"), list)
        and len(h["nfev"]) == len(h["S_P"])
        and all(map(finite, h["nfev"]))
        and all(v is None or finite(v) for v in h["S_P"]),
        "nfev": isinstance(rec.get("nfev", 0), int) and not isinstance(rec.get("nfev"), bool),
        "elapsed_s": finite(rec.get("elapsed_s", 0.0)),
    }
    return [k for k, ok in checks.items() if not ok]


def check_run_record(path: Path, doc: dict, hint: str = HINT) -> dict:
    """``doc`` if it is a well-formed run record, else a `StudyError` naming ``path``."""
    bad = malformed_fields(doc)
    if bad:
        raise StudyError(f"{path}: damaged {path.name}: {', '.join(bad)} malformed", hint)
    try:
        check_placement(doc["placement"], "placement")
    except InputError as exc:
        raise StudyError(f"{path}: damaged {path.name}: {exc}", hint) from None
    return doc


def load_run_record(path: Path, keys=RECORD_KEYS, hint: str = HINT) -> dict:
    """A run record file read back and checked (`check_run_record`)."""
    return check_run_record(path, load_record(path, keys, hint), hint)


def run_record(
    run,
    spec: ProblemSpec,
    problem,
    budget: int,
    extra: dict | None = None,
) -> dict:
    """The record of an optimisation ``run`` (`study.run.PlacementRun`) of ``spec``: what
    ``result.json`` holds and ``optimize --json`` prints. ``extra``: keys of the command
    (the resonance constraint, say) added as given."""
    rec = run.record()
    if isinstance(problem, PartProblem):
        return {
            **rec,
            "lateral_model": LATERAL_MODEL,
            **(extra or {}),
            "budget": budget,
            **case_fields(spec),
            "pose_matrix": placement_pose(np.array(rec["placement"])).tolist(),
            "angle_convention": convention_doc(problem.robot),
            **part_summary(problem, run.evaluation),
        }
    ev = run.evaluation  # ± from the robot file's stiffness uncertainty, where it has one
    unc = {}
    if rec["feasible"] and ev.q is not None:
        lat = ev.deviation_mm[0, :, 1]
        unc = lateral_uncertainty(problem.robot, ev.q[0], lat, problem.force, problem.torque)
    # issue #22: how robust the optimum is, sampled in its tolerance box (a robust case)
    box = {"tolerance": sample_box(problem, run.result.x)} if problem.robust else {}
    return {
        **rec,
        **unc,
        "lateral_model": LATERAL_MODEL,
        **box,
        **(extra or {}),
        "budget": budget,
        **case_fields(spec),
        "pose_matrix": placement_pose(np.array(rec["placement"])).tolist(),
        "angle_convention": convention_doc(problem.robot),  # of points.csv
        **own_margins(run, problem, rec),
        **({} if ev.q is None else {"legs": leg_records(problem, ev)}),  # issue #26
    }


def part_summary(part: PartProblem, ev, row: int = 0) -> dict:
    """A part's keys of a record (issue #26): ``combine``, ``n_seams``, ``n_points`` (all
    seams), ``S_P_sum``, ``weakest_seam``, ``weakest_mean_S``, ``seams`` (per seam, with
    its legs; `objective.part.part_record`)."""
    rec = part_record(part, ev, row)
    del rec["feasible"], rec["max_lateral_deviation_mm"], rec["value"]
    return {**rec, "n_points": part.n_points}


def part_point_rows(part: PartProblem, x, ev) -> list[dict]:
    """points.csv of a part: every seam's rows (`point_rows`), ``seam`` (1-based) first."""
    return [
        {"seam": k, **row}
        for k, (p, e) in enumerate(zip(part.problems, ev.seams, strict=True), start=1)
        for row in point_rows(p, x, e)
    ]


def own_margins(run, problem, rec: dict) -> dict:
    """Issue #22 (deliverables 4 and 6): ``mean_S``, ``n_points``, ``spacing_mm`` and the
    placement's ``margins`` (`objective.margins`), from the run's own evaluation."""
    x = np.array(rec["placement"], dtype=float)
    return {
        **spacing_record(problem, rec["S_P"]),
        "margins": placement_margins(problem, x, run.evaluation),
    }


def write_run(folder: Path, record: dict, run, problem, case: Case) -> dict:
    """Write ``case.toml`` (with copies of its robot and seam files), ``points.csv`` and,
    last, ``result.json`` (``record`` with ``case``: the case file's name) into ``folder``;
    return the record written."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    record = {**record, "case": write_case_folder(folder, case).name}
    if isinstance(problem, PartProblem):
        rows = part_point_rows(problem, run.result.x, run.evaluation)
        write_csv_atomic(folder / POINTS_FILE, rows, ("seam", *POINT_COLUMNS))
    else:
        rows = point_rows(problem, run.result.x, run.evaluation)
        write_csv_atomic(folder / POINTS_FILE, rows, POINT_COLUMNS)
    write_text_atomic(folder / RESULT_FILE, dump_json(record) + "\n")
    return record


@dataclass
class RunFolder:
    """A run folder read back: its record checked and its case rebuilt."""

    folder: Path
    record: dict
    spec: ProblemSpec
    problem: object
    kind: str = "run"

    @property
    def placement(self) -> list[float]:
        return self.record["placement"]

    @property
    def title(self) -> str:
        r = self.record
        what = (
            f"a part of {self.problem.n_seams} seams"
            if isinstance(self.problem, PartProblem)
            else self.problem.seam.name
        )
        return f"{what}: placement by {r['method']}, seed {r['seed']}"


def refuse_part(res, what: str) -> None:
    """One line for a command that takes one seam, given a part's results folder."""
    problem = getattr(res, "problem", None)
    if isinstance(problem, PartProblem):
        raise InputError(
            f"{res.folder}: a run of a part of {problem.n_seams} seams: {what} takes a run of "
            "one seam in this version",
            "weldplace report FOLDER gives every seam; result.json and points.csv hold them "
            "(docs/multiseam.md)",
        )


def read_run(folder: Path) -> RunFolder:
    """``folder/result.json`` checked, its case rebuilt (input files unchanged)."""
    folder = Path(folder)
    path = folder / RESULT_FILE
    record = load_run_record(path, ("problem", *RECORD_KEYS))
    spec, problem = record_problem(path, record)
    return RunFolder(folder, record, spec, problem)
