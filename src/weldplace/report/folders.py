"""Results folders read back for the report and the view: which kind a folder is, its
records checked field by field, and the case rebuilt only while its robot and seam files
are those it was computed with. A damaged file is a one-line `StudyError` naming it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from weldplace.cell.placement import check_placement
from weldplace.errors import InputError, StudyError, WeldplaceError
from weldplace.files import load_json, sha256_file
from weldplace.objective.problem import Problem
from weldplace.objective.spec import ProblemSpec
from weldplace.report.deflection import COMPENSATION, PARETO
from weldplace.study.run import malformed_fields

RUN_KEYS = ("method", "seed", "placement", "S_P", "feasible", "history")
HINT = "rerun the optimize or study command that wrote the folder"


PARETO_HINT = "rerun the weldplace pareto command that wrote the folder"
COMP_HINT = "rerun the weldplace compensate command that wrote the folder"


def load_record(path: Path, keys, hint: str = HINT) -> dict:
    doc = load_json(path, StudyError, path.name, hint)
    missing = [k for k in keys if not isinstance(doc, dict) or k not in doc]
    if missing:
        raise StudyError(f"{path}: damaged {path.name}: no {', '.join(missing)}", hint)
    bad = malformed_fields(doc) if "placement" in keys else []
    if bad:
        raise StudyError(f"{path}: damaged {path.name}: {', '.join(bad)} malformed", hint)
    if "placement" in keys:
        try:
            check_placement(doc["placement"], "placement")
        except InputError as exc:
            raise StudyError(f"{path}: damaged {path.name}: {exc}", hint) from None
    return doc


def record_problem(path: Path, doc: dict, hint: str = HINT) -> tuple[ProblemSpec, Problem]:
    """The case a results file records, and its problem built (robot and seam read)."""
    try:
        spec = ProblemSpec.from_dict(doc["problem"])
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise StudyError(f"{path}: damaged problem: {exc}", hint) from None
    check_inputs(path, doc.get("inputs"), hint)
    try:
        return spec, spec.build()
    except WeldplaceError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise StudyError(f"{path}: damaged problem: {exc}", hint) from None


def check_inputs(path: Path, inputs, hint: str = HINT) -> None:
    """Refuse to redraw a result whose robot or seam file is gone or changed since it was
    written (``inputs``: `ProblemSpec.inputs`): the numbers would be another robot's."""
    if not isinstance(inputs, dict):
        return
    for what, rec in inputs.items():
        if not isinstance(rec, dict) or rec.get("sha256") is None or "path" not in rec:
            continue
        f = Path(str(rec["path"]))
        if not f.is_file():
            raise StudyError(
                f"{path}: the {what} file {f} it was computed with is gone",
                f"restore {f}, or {hint}",
            )
        if sha256_file(f) != rec["sha256"]:
            raise StudyError(
                f"{path}: the {what} file {f} has changed since the result was written "
                "(sha256 differs): it would be redrawn with another " + what,
                f"restore the file, or {hint}",
            )


def read_study(folder: Path):
    """A study folder read back: stats, the case, its problem, the runs by method and the
    best run."""
    stats = load_record(folder / "stats.json", ("plan", "methods"))
    if stats.get("best_known") is None:  # no feasible run: strict JSON holds null
        stats["best_known"] = float("nan")
    plan = stats["plan"]
    if not (
        isinstance(plan, dict)
        and isinstance(plan.get("runs"), int)
        and 0 < plan["runs"] <= 10_000
        and isinstance(plan.get("methods"), list)
        and all(isinstance(m, str) for m in plan["methods"])
    ):
        raise StudyError(f"{folder / 'stats.json'}: damaged plan", HINT)
    spec, problem = record_problem(folder / "stats.json", plan)
    by_method = {
        m: [
            load_record(folder / "runs" / f"{m}-{k:03d}.json", RUN_KEYS)
            for k in range(plan["runs"])
        ]
        for m in plan["methods"]
    }
    best = max(
        (r for runs in by_method.values() for r in runs),
        key=lambda r: -np.inf if r["S_P"] is None else r["S_P"],
    )
    return stats, spec, problem, by_method, best


def study_best(folder: Path):
    """The problem of a study folder, its best placement and a title for it."""
    _stats, spec, problem, _by, best = read_study(folder)
    return (
        problem,
        best["placement"],
        (f"{spec.seam}: best placement of the study ({best['method']}, seed {best['seed']})"),
    )


#: results folder kinds by the file that marks them, in the order a folder is recognised
KINDS = (
    ("positioner", ("positioner.json",)),
    ("study", ("stats.json", "study.json")),
    ("run", ("result.json",)),
    ("pareto", (PARETO,)),
    ("compensate", (COMPENSATION,)),
    ("map", ("map.json",)),
)


def folder_kind(folder: Path) -> str | None:
    """Which results folder ``folder`` is (`KINDS`; the first that matches), or None."""
    for kind, marks in KINDS:
        if all((folder / m).is_file() for m in marks):
            return kind
    return None


def finite(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and bool(np.isfinite(v))


def pareto_best(path: Path, doc: dict) -> dict:
    """The front member with the largest S_P; a damaged front names the file and entry."""
    front = doc.get("front")
    if not isinstance(front, list) or not front:
        raise StudyError(f"{path}: damaged {path.name}: front is empty or not a list", PARETO_HINT)
    for k, e in enumerate(front, start=1):
        P = e.get("placement") if isinstance(e, dict) else None
        nums = isinstance(P, list) and len(P) == 6 and all(finite(v) for v in P)
        if not (nums and finite(e.get("S_P"))):
            raise StudyError(
                f"{path}: damaged {path.name}: front entry {k} needs a finite S_P and a "
                "placement of 6 finite numbers",
                PARETO_HINT,
            )
    return max(front, key=lambda e: e["S_P"])
