"""The predicted natural frequencies of a placement read from a results file, for
``weldplace vibration --modes``: ``modes.json`` of ``weldplace modes --out`` (the
frequency ranges it holds) or ``result.json`` of ``weldplace optimize --out`` (recomputed
from its placement and case; of a part, over every seam's points). Either way the file's
robot and seam files must be those it was computed with (`results.common.check_inputs`,
as the report checks), and the frequencies must be those of a robot
(`FREQUENCY_RANGE_HZ`)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from weldplace.errors import InputError, StudyError
from weldplace.files import load_json
from weldplace.objective.modes import joined_modes, part_modes, seam_modes
from weldplace.objective.part import PartProblem
from weldplace.results.common import build_problem, check_inputs, finite, record_spec

RESULT_FILE = "modes.json"
HINT = "give modes.json of 'weldplace modes --out' or result.json of 'weldplace optimize'"
_RERUN = "rerun the weldplace modes or optimize command that wrote it"
#: natural frequencies a results file may state [Hz]: above 0, at most 10 kHz (a robot's
#: lowest three modes lie between a few and a few hundred Hz)
FREQUENCY_RANGE_HZ = (0.0, 1e4)


def _check_frequencies(path: Path, f_min, f_max) -> None:
    ok = (
        isinstance(f_min, list)
        and isinstance(f_max, list)
        and len(f_min) == len(f_max) >= 1
        and all(finite(v) for v in [*f_min, *f_max])
    )
    if not ok:
        raise InputError(f"{path}: f_min_hz / f_max_hz: must be lists of numbers", HINT)
    lo, hi = FREQUENCY_RANGE_HZ
    for m, (a, b) in enumerate(zip(f_min, f_max, strict=True), start=1):
        if not (lo < a <= b <= hi):
            raise InputError(
                f"{path}: f_min_hz / f_max_hz: mode {m}: {a:g}–{b:g} Hz is not a natural "
                f"frequency range (needs {lo:g} < f_min ≤ f_max ≤ {hi:g} Hz)",
                _RERUN,
            )


def predicted_modes(path) -> dict:
    """``{"f_min_hz", "f_max_hz", "placement", "source"}`` of a results file."""
    path = Path(path)
    doc = load_json(path, InputError, "results file")
    if not isinstance(doc, dict) or "placement" not in doc:
        raise InputError(f"{path}: not a weldplace results file (no placement)", HINT)
    P = doc["placement"]
    if not (isinstance(P, list) and len(P) == 6 and all(map(finite, P))):
        raise InputError(f"{path}: placement: must be 6 finite numbers [m, °], got {P!r}")
    check_inputs(path, doc.get("inputs"), _RERUN)
    if "f_min_hz" in doc and "f_max_hz" in doc:
        f_min, f_max = doc["f_min_hz"], doc["f_max_hz"]
    else:
        if not isinstance(doc.get("problem"), dict):
            raise InputError(f"{path}: problem: missing or damaged", HINT)
        try:
            spec = record_spec(path, doc, _RERUN)
        except StudyError as exc:
            raise InputError(f"{path}: problem: missing or damaged ({exc})") from None
        problem = build_problem(path, spec, _RERUN)
        x, where = np.asarray(P, dtype=float), f"{path}: placement"
        if isinstance(problem, PartProblem):  # every seam's points (docs/multiseam.md)
            sm = joined_modes(part_modes(problem, x, where=where))
        else:
            sm = seam_modes(problem, x, where=where)
        f_min, f_max = np.nanmin(sm.f, axis=0).tolist(), np.nanmax(sm.f, axis=0).tolist()
    _check_frequencies(path, f_min, f_max)
    return {"f_min_hz": f_min, "f_max_hz": f_max, "placement": P, "source": str(path)}
