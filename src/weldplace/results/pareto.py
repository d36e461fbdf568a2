"""The folder of ``weldplace pareto --out``: ``pareto.json`` (the front, the optima of each
objective, the rank correlation over random placements and those samples, the case),
``pareto_front.csv`` (one row per non-dominated placement) and the figure
``pareto.png``/``pareto.svg`` (drawn by the report layer, `report.deflection`, and handed
in as bytes)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.errors import StudyError
from weldplace.files import dump_json
from weldplace.io import write_bytes_atomic, write_csv_atomic, write_text_atomic
from weldplace.objective.spec import ProblemSpec
from weldplace.results.common import case_fields, finite, load_record, record_problem

RESULT_FILE = "pareto.json"
FRONT_FILE = "pareto_front.csv"
FIGURE_FILES = ("pareto.png", "pareto.svg")
#: the figure and table of a pareto folder, written again from pareto.json when missing
DERIVED_FILES = (*FIGURE_FILES, FRONT_FILE)
FRONT_COLUMNS = ("x_m", "y_m", "z_m", "A_deg", "B_deg", "C_deg", "S_P", "max_lateral_deviation_mm")
HINT = "rerun the weldplace pareto command that wrote the folder"


def _entry(P, S_P, dev) -> dict:
    return {
        "placement": [float(v) for v in P],
        "S_P": float(S_P),
        "max_lateral_deviation_mm": float(dev),
    }


def pareto_record(res, spec: ProblemSpec, seed: int, settings: dict, elapsed_s: float) -> dict:
    """What ``pareto.json`` holds and ``pareto --json`` prints, from a
    `study.pareto.ParetoResult`."""
    front = [_entry(*a) for a in zip(res.placements, res.S_P, res.max_lateral_mm, strict=True)]
    i_s, i_d = int(np.argmax(res.S_P)), int(np.argmin(res.max_lateral_mm))
    note = (
        {"spearman_note": res.spearman_note, "spearman_p_note": res.spearman_note}
        if res.spearman_note
        else {}
    )
    return {
        "front": front,
        "n_front": len(front),
        "stability_optimal": front[i_s],
        "deviation_optimal": front[i_d],
        "spearman": res.spearman,
        "spearman_p": res.spearman_p,
        **note,
        "samples": res.samples,
        "samples_feasible": res.samples_feasible,
        "nfev": res.nfev,
        "seed": seed,
        "settings": settings,
        "elapsed_s": elapsed_s,
        "files": [RESULT_FILE, FRONT_FILE, *FIGURE_FILES],
        "sample_S_P": res.sample_S_P.tolist(),
        "sample_max_lateral_deviation_mm": res.sample_max_lateral_mm.tolist(),
        **case_fields(spec),
    }


def front_rows(front) -> list[dict]:
    return [
        dict(
            zip(
                FRONT_COLUMNS,
                (*e["placement"], e["S_P"], e["max_lateral_deviation_mm"]),
                strict=True,
            )
        )
        for e in front
    ]


def write_pareto(folder: Path, record: dict, figure: dict[str, bytes]) -> None:
    """The figure (``{"png": bytes, "svg": bytes}``), the front table, then the JSON that
    says the folder is complete."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    write_figure(folder, figure)
    write_csv_atomic(folder / FRONT_FILE, front_rows(record["front"]), FRONT_COLUMNS)
    write_text_atomic(folder / RESULT_FILE, dump_json(record) + "\n")


def write_figure(folder: Path, figure: dict[str, bytes]) -> None:
    for ext, data in figure.items():
        write_bytes_atomic(folder / f"pareto.{ext}", lambda fh, data=data: fh.write(data))


def write_missing(folder: Path, record: dict, figure) -> list[str]:
    """Write again those of `DERIVED_FILES` that are missing; ``figure()`` renders the
    figure bytes (called only when one is missing). Returns the names written."""
    folder = Path(folder)
    missing = [f for f in DERIVED_FILES if not (folder / f).is_file()]
    try:
        if any(f in FIGURE_FILES for f in missing):
            write_figure(folder, figure())
        if FRONT_FILE in missing:
            write_csv_atomic(folder / FRONT_FILE, front_rows(record["front"]), FRONT_COLUMNS)
    except (KeyError, TypeError, ValueError) as exc:
        raise StudyError(f"{folder / RESULT_FILE}: damaged {RESULT_FILE}: {exc}", HINT) from None
    return missing


def pareto_best(path: Path, doc: dict) -> dict:
    """The front member with the largest S_P; a damaged front names the file and entry."""
    front = doc.get("front")
    if not isinstance(front, list) or not front:
        raise StudyError(f"{path}: damaged {path.name}: front is empty or not a list", HINT)
    for k, e in enumerate(front, start=1):
        P = e.get("placement") if isinstance(e, dict) else None
        nums = isinstance(P, list) and len(P) == 6 and all(finite(v) for v in P)
        if not (nums and finite(e.get("S_P"))):
            raise StudyError(
                f"{path}: damaged {path.name}: front entry {k} needs a finite S_P and a "
                "placement of 6 finite numbers",
                HINT,
            )
    return max(front, key=lambda e: e["S_P"])


@dataclass
class ParetoFolder:
    """A pareto folder read back: the record, its case and the front's most stable member."""

    folder: Path
    record: dict
    spec: ProblemSpec
    problem: object
    best: dict
    kind: str = "pareto"

    @property
    def placement(self) -> list[float]:
        return self.best["placement"]

    @property
    def title(self) -> str:
        return f"{self.problem.seam.name}: the most stable placement of the Pareto front"


def read_pareto(folder: Path) -> ParetoFolder:
    folder = Path(folder)
    path = folder / RESULT_FILE
    doc = load_record(path, ("problem", "front"), HINT)
    best = pareto_best(path, doc)
    spec, problem = record_problem(path, doc, HINT)
    return ParetoFolder(folder, doc, spec, problem, best)
