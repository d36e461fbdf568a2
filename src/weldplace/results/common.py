"""What every results folder shares: a record read back and checked, the case it records
rebuilt only while its robot and seam files are those it was computed with, and the
``--json`` view of a record (its file names as paths under the folder).

A damaged file is a one-line `StudyError` naming it and the command that rewrites it.
"""

from __future__ import annotations

import math
from dataclasses import fields
from pathlib import Path

from weldplace.case.file import Case, check_case
from weldplace.case.schema import SECTIONS
from weldplace.cell.placement import Bounds
from weldplace.errors import StudyError, WeldplaceError
from weldplace.files import load_json, sha256_file
from weldplace.objective.problem import Problem
from weldplace.objective.spec import ProblemSpec
from weldplace.version import __version__

HINT = "rerun the optimize or study command that wrote the folder"


def finite(v) -> bool:
    """A JSON number (not a bool) that is finite."""
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def case_fields(spec: ProblemSpec) -> dict:
    """The case of a results record: ``problem`` (`ProblemSpec.to_dict`), ``inputs`` (its
    robot and seam files with their SHA-256) and the weldplace ``version``."""
    return {"problem": spec.to_dict(), "inputs": spec.inputs(), "version": __version__}


def load_record(path: Path, keys, hint: str = HINT) -> dict:
    """The JSON object of ``path`` holding every key of ``keys``."""
    doc = load_json(path, StudyError, path.name, hint)
    missing = [k for k in keys if not isinstance(doc, dict) or k not in doc]
    if missing:
        raise StudyError(f"{path}: damaged {path.name}: no {', '.join(missing)}", hint)
    return doc


def check_inputs(path: Path, inputs, hint: str = HINT) -> None:
    """Refuse a result whose robot, seam or mesh file is gone or changed since it was
    written (``inputs``: `ProblemSpec.inputs`): its numbers would be another robot's."""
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
        if sha256_file(f) != str(rec["sha256"]).lower():
            raise StudyError(
                f"{path}: the {what} file {f} has changed since the result was written "
                "(sha256 differs): it would be redrawn with another " + what,
                f"restore the file, or {hint}",
            )


def record_spec(path: Path, doc: dict, hint: str = HINT) -> ProblemSpec:
    """The case ``doc["problem"]`` of a results file, its input files checked unchanged."""
    try:
        spec = ProblemSpec.from_dict(doc["problem"])
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise StudyError(f"{path}: damaged problem: {exc}", hint) from None
    _check_recorded(path, spec, hint)
    check_inputs(path, doc.get("inputs"), hint)
    return spec


class _RecordFailure:
    """`case.file.check_case` reports through ``fail``: here naming the results file and
    the ``problem`` field an edit spoiled."""

    def __init__(self, path: Path, hint: str):
        self.path, self.hint = path, hint

    def fail(self, where: str, what: str) -> StudyError:
        key = where.rsplit(" ", 1)[-1].strip("[]")
        attr = {f"[{s}] {f.key}": f.attr for s, fl in SECTIONS.items() for f in fl}.get(where)
        return StudyError(f"{self.path}: damaged problem: {attr or key}: {what}", self.hint)


def _check_recorded(path: Path, spec: ProblemSpec, hint: str) -> None:
    """Refuse a recorded case whose values its command would have refused (an edited
    result.json: ``tilt_deg = 99``), naming the file and the field."""
    for f in fields(ProblemSpec):
        v = getattr(spec, f.name)
        if isinstance(f.default, float) and not finite(v):
            raise StudyError(f"{path}: damaged problem: {f.name}: must be a finite number, "
                             f"got {v!r}", hint)  # fmt: skip
    try:
        Bounds(tuple(spec.lower), tuple(spec.upper))
    except WeldplaceError as exc:
        raise StudyError(f"{path}: damaged problem: {exc}", hint) from None
    check_case(Case(problem=spec), _RecordFailure(path, hint))


def build_problem(path: Path, spec: ProblemSpec, hint: str = HINT) -> Problem:
    """``spec.build()``, a damaged case named as the results file's."""
    try:
        return spec.build()
    except WeldplaceError:
        raise
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise StudyError(f"{path}: damaged problem: {exc}", hint) from None


def record_problem(path: Path, doc: dict, hint: str = HINT) -> tuple[ProblemSpec, Problem]:
    """The case a results file records, and its problem built (robot and seam read)."""
    spec = record_spec(path, doc, hint)
    return spec, build_problem(path, spec, hint)


def printed(record: dict, folder: Path | None, paths=()) -> dict:
    """The ``--json`` view of a results record: the same keys and values, each key of
    ``paths`` (a file name, or a list of them, relative to the folder; ``"a.b"``: key
    ``b`` of ``record["a"]``) as the path under ``folder``, plus ``out`` (the folder)
    when there is one."""
    out = dict(record)
    if folder is None:
        return out
    for key in paths:
        head, _, rest = key.partition(".")
        if rest:
            if isinstance(out.get(head), dict):
                out[head] = printed(out[head], folder, (rest,))
                out[head].pop("out")
            continue
        v = out.get(key)
        if isinstance(v, str):
            out[key] = str(Path(folder) / v)
        elif isinstance(v, list):
            out[key] = [str(Path(folder) / f) for f in v]
    out["out"] = str(folder)
    return out
