"""The folder of ``weldplace study --out``::

study.json          what was asked (`study.study.StudyPlan.header`)
runs/M-007.json     one finished run each (`results.run` record schema)
stats.json          statistics (`study.stats`), with the plan
runs.csv            one row per run
anytime.csv         best S_P against evaluations, median and quartiles per method
case.toml           the replay
"""

from __future__ import annotations

import csv
import io
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.cell.placement import VARIABLES
from weldplace.errors import StudyError
from weldplace.files import dump_json, load_json
from weldplace.io import write_text_atomic
from weldplace.objective.spec import ProblemSpec
from weldplace.results.common import HINT, load_record, record_problem
from weldplace.results.run import RECORD_KEYS, load_run_record, malformed_fields
from weldplace.version import __version__

PLAN_FILE = "study.json"
STATS_FILE = "stats.json"
RUNS_DIR = "runs"
RUNS_TABLE = "runs.csv"
ANYTIME_TABLE = "anytime.csv"
#: keys a finished run file must hold to be kept on resume
RUN_FILE_KEYS = {"method", "seed", "placement", "S_P", "feasible", "nfev", "history", "elapsed_s"}
RESUME_HINT = "rerun the study command to re-run it"


def run_path(out: Path, method: str, k: int) -> Path:
    return Path(out) / RUNS_DIR / f"{method}-{k:03d}.json"


def run_state(out: Path, method: str, k: int, seed: int) -> str:
    """ "ok", "missing" or "damaged" (unreadable, truncated, or of another run)."""
    path = run_path(out, method, k)
    if not path.exists():
        return "missing"
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return "damaged"
    if not isinstance(rec, dict) or not RUN_FILE_KEYS <= set(rec) or malformed_fields(rec):
        return "damaged"
    if rec["method"] != method or rec["seed"] != seed or rec.get("run") != k:
        return "damaged"
    return "ok"


def write_run_file(out: Path, method: str, k: int, record: dict) -> None:
    """One finished run, atomically, with its number."""
    record["run"] = k
    write_text_atomic(run_path(out, method, k), dump_json(record, indent=None) + "\n")


def load_runs(out: Path, methods, runs: int) -> dict[str, list[dict]]:
    return {
        m: [
            load_json(run_path(out, m, k), StudyError, "run file", RESUME_HINT) for k in range(runs)
        ]
        for m in methods
    }


def write_study_files(out: Path, stats: dict, by_method: dict[str, list[dict]]) -> None:
    """stats.json (``stats`` with ``version``), runs.csv and anytime.csv."""
    out = Path(out)
    stats["version"] = __version__
    write_text_atomic(out / STATS_FILE, dump_json(stats) + "\n")
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["method", "run", "seed", "S_P", "feasible", "nfev", *VARIABLES, "elapsed_s"])
    for m, recs in by_method.items():
        for r in recs:
            w.writerow(
                [
                    m,
                    r["run"],
                    r["seed"],
                    "" if r["S_P"] is None else f"{r['S_P']:.6f}",
                    int(r["feasible"]),
                    r["nfev"],
                    *(f"{v:.6f}" for v in r["placement"]),
                    f"{r['elapsed_s']:.3f}",
                ]
            )
    write_text_atomic(out / RUNS_TABLE, buf.getvalue())
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["method", "nfev", "S_P_q25", "S_P_median", "S_P_q75"])
    for m, curve in stats["anytime"].items():
        for row in zip(curve["nfev"], curve["q25"], curve["median"], curve["q75"], strict=True):
            w.writerow([m, row[0], *("" if v is None else f"{v:.6f}" for v in row[1:])])
    write_text_atomic(out / ANYTIME_TABLE, buf.getvalue())


@dataclass
class StudyFolder:
    """A study folder read back: stats, the case, its problem, the runs by method and the
    best run."""

    folder: Path
    stats: dict
    spec: ProblemSpec
    problem: object
    by_method: dict[str, list[dict]]
    best: dict
    kind: str = "study"

    @property
    def record(self) -> dict:
        return self.stats

    @property
    def placement(self) -> list[float]:
        return self.best["placement"]

    @property
    def title(self) -> str:
        b, seam = self.best, self.problem.seam.name
        return f"{seam}: best placement of the study ({b['method']}, seed {b['seed']})"


def read_study(folder: Path) -> StudyFolder:
    """``stats.json`` and every run file checked, the case rebuilt."""
    folder = Path(folder)
    path = folder / STATS_FILE
    stats = load_record(path, ("plan", "methods"))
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
        raise StudyError(f"{path}: damaged plan", HINT)
    spec, problem = record_problem(path, plan)
    by_method = {
        m: [load_run_record(run_path(folder, m, k), RECORD_KEYS) for k in range(plan["runs"])]
        for m in plan["methods"]
    }
    best = max(
        (r for runs in by_method.values() for r in runs),
        key=lambda r: -np.inf if r["S_P"] is None else r["S_P"],
    )
    return StudyFolder(folder, stats, spec, problem, by_method, best)
