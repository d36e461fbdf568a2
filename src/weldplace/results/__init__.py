"""Results folders: one module per folder kind, each owning its file names and record,
written from the library's result objects and read back with checks.

`open` reads any results folder: the kinds are recognised by the files that mark them, in
the order of `KINDS` (a run folder may also hold a compensated path and a map; a study
folder is not a run folder). `report` and `view` read only through it.
"""

from __future__ import annotations

from pathlib import Path

from weldplace.errors import InputError
from weldplace.results import compensate, map, pareto, positioner, run, study

#: folder kind → (the files that mark it, the reader), in the order a folder is recognised
KINDS = {
    "positioner": ((positioner.RESULT_FILE,), positioner.read_positioner),
    "study": ((study.STATS_FILE, study.PLAN_FILE), study.read_study),
    "run": ((run.RESULT_FILE,), run.read_run),
    "pareto": ((pareto.RESULT_FILE,), pareto.read_pareto),
    "compensate": ((compensate.RESULT_FILE,), compensate.read_compensate),
    "map": ((map.RESULT_FILE,), map.read_map_folder),
}


def folder_kind(folder: str | Path) -> str | None:
    """Which results folder ``folder`` is (`KINDS`; the first that matches), or None."""
    folder = Path(folder)
    for kind, (marks, _read) in KINDS.items():
        if all((folder / m).is_file() for m in marks):
            return kind
    return None


def not_a_results_folder(folder: Path) -> InputError:
    """The one message for a folder of no kind (`report` and `view` alike)."""
    kinds = [f"a {kind} folder ({' and '.join(marks)})" for kind, (marks, _read) in KINDS.items()]
    text = ", ".join(kinds[:-1]) + " nor " + kinds[-1]
    return InputError(f"{folder}: no results to view or report: neither {text}")


def open(folder: str | Path):
    """The results folder ``folder`` read back and checked: a `run.RunFolder`,
    `study.StudyFolder`, `pareto.ParetoFolder`, `compensate.CompensateFolder`,
    `positioner.PositionerFolder` or `map.MapFolder` (each with ``kind``, ``folder``,
    ``record``; the placement kinds with ``spec``, ``problem``, ``placement``, ``title``).
    A folder of no kind is an `InputError`; a damaged one a `StudyError` naming the file."""
    folder = Path(folder)
    kind = folder_kind(folder)
    if kind is None:
        raise not_a_results_folder(folder)
    return KINDS[kind][1](folder)


__all__ = [
    "KINDS",
    "compensate",
    "folder_kind",
    "map",
    "open",
    "pareto",
    "positioner",
    "run",
    "study",
]
