"""Repeated runs × methods: deterministic seeds, parallel processes or Dask, resumable.

Layout of a study folder::

    study.json          what was asked (problem, methods, runs, budget, seed, settings)
    runs/M-007.json     one finished run each, written atomically when it ends
    stats.json          statistics (`study.stats`), rewritten at the end
    runs.csv            one row per run
    anytime.csv         best S_P against evaluations, median and quartiles per method

A study killed and restarted with the same arguments reuses the runs already on disk.
"""

from __future__ import annotations

import csv
import io
import json
import multiprocessing
import os
import zlib
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from weldplace import __version__
from weldplace.cell.placement import VARIABLES
from weldplace.errors import InputError
from weldplace.objective.best_known import best_known_for
from weldplace.objective.report import write_text_atomic
from weldplace.objective.spec import ProblemSpec
from weldplace.study.run import PAPER_BUDGET, make_optimizer, optimize_placement
from weldplace.study.stats import study_stats


def run_seed(base_seed: int, method: str, run: int) -> int:
    """Seed of run ``run`` of ``method``: independent of which other methods are studied."""
    ss = np.random.SeedSequence([base_seed, zlib.crc32(method.encode()), run])
    return int(ss.generate_state(1, dtype=np.uint32)[0])


@dataclass(frozen=True)
class StudyPlan:
    problem: ProblemSpec
    methods: tuple[str, ...]
    runs: int
    budget: int = PAPER_BUDGET
    seed: int = 0
    settings: dict = field(default_factory=dict)  #: method → its settings

    def header(self) -> dict:
        return {
            "problem": self.problem.to_dict(),
            "methods": list(self.methods),
            "runs": self.runs,
            "budget": self.budget,
            "seed": self.seed,
            "settings": {m: self.settings.get(m, {}) for m in self.methods},
        }

    def tasks(self) -> list[tuple[str, int, int]]:
        return [(m, k, run_seed(self.seed, m, k)) for m in self.methods for k in range(self.runs)]


_PROBLEMS: dict[str, object] = {}


def _run_task(problem: dict, method: str, seed: int, budget: int, settings: dict) -> dict:
    """One run in a worker (process or Dask); the problem is built once per worker."""
    key = json.dumps(problem, sort_keys=True)
    if key not in _PROBLEMS:
        _PROBLEMS[key] = ProblemSpec.from_dict(problem).build()
    return optimize_placement(_PROBLEMS[key], method, seed, budget, settings).record()


def _worker_init() -> None:
    import numba

    numba.set_num_threads(1)  # one run per core; the batch kernel would oversubscribe


def run_path(out: Path, method: str, k: int) -> Path:
    return out / "runs" / f"{method}-{k:03d}.json"


def run_study(
    plan: StudyPlan,
    out: Path,
    jobs: int = 1,
    scheduler: str | None = None,
    reference: float | None = None,
    on_run=None,
) -> dict:
    """Run what is missing of ``plan`` into ``out`` and return the statistics.

    ``on_run(done, total, record)`` is called after each finished run.
    """
    for m in plan.methods:
        make_optimizer(m, plan.settings.get(m))  # bad names and settings fail before work
    out = Path(out)
    (out / "runs").mkdir(parents=True, exist_ok=True)
    header = plan.header()
    head_path = out / "study.json"
    if head_path.exists():
        old = json.loads(head_path.read_text())
        old.pop("version", None)
        if old != header:
            raise InputError(
                f"{out} holds a different study (other problem, methods, runs, budget, seed "
                "or settings); choose another --out or remove it"
            )
    else:
        write_text_atomic(head_path, json.dumps({**header, "version": __version__}, indent=2))

    tasks = plan.tasks()
    pending = [t for t in tasks if not run_path(out, t[0], t[1]).exists()]
    done = len(tasks) - len(pending)
    problem = plan.problem.to_dict()

    def finish(method, k, record):
        nonlocal done
        record["run"] = k
        write_text_atomic(run_path(out, method, k), json.dumps(record) + "\n")
        done += 1
        if on_run is not None:
            on_run(done, len(tasks), record)

    def args(t):
        return (problem, t[0], t[2], plan.budget, plan.settings.get(t[0], {}))

    if pending and scheduler:
        from dask.distributed import Client

        with Client(scheduler) as client:
            futures = {client.submit(_run_task, *args(t), pure=False): t for t in pending}
            from dask.distributed import as_completed as dask_completed

            for fut in dask_completed(futures):
                t = futures[fut]
                finish(t[0], t[1], fut.result())
    elif pending and jobs > 1:
        ctx = multiprocessing.get_context("spawn")  # numba's OpenMP layer forbids fork
        with ProcessPoolExecutor(
            min(jobs, len(pending)), mp_context=ctx, initializer=_worker_init
        ) as pool:
            futures = {pool.submit(_run_task, *args(t)): t for t in pending}
            for fut in as_completed(futures):
                t = futures[fut]
                finish(t[0], t[1], fut.result())
    else:
        for t in pending:
            finish(t[0], t[1], _run_task(*args(t)))

    return write_results(plan, out, reference)


def load_runs(plan: StudyPlan, out: Path) -> dict[str, list[dict]]:
    return {
        m: [json.loads(run_path(out, m, k).read_text()) for k in range(plan.runs)]
        for m in plan.methods
    }


def write_results(plan: StudyPlan, out: Path, reference: float | None = None) -> dict:
    """stats.json, runs.csv and anytime.csv from the runs on disk."""
    by_method = load_runs(plan, out)
    free = np.array(plan.problem.lower) < np.array(plan.problem.upper)
    source = "given"
    if reference is None:
        reference, source = best_known_for(plan.problem), "best known (docs/best-known.md)"
    stats = study_stats(by_method, free, plan.budget, reference, reference_source=source)
    stats["plan"] = plan.header()
    stats["version"] = __version__
    write_text_atomic(out / "stats.json", json.dumps(stats, indent=2) + "\n")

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
    write_text_atomic(out / "runs.csv", buf.getvalue())

    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["method", "nfev", "S_P_q25", "S_P_median", "S_P_q75"])
    for m, curve in stats["anytime"].items():
        for row in zip(curve["nfev"], curve["q25"], curve["median"], curve["q75"], strict=True):
            w.writerow([m, row[0], *("" if v is None else f"{v:.6f}" for v in row[1:])])
    write_text_atomic(out / "anytime.csv", buf.getvalue())
    return stats


def default_jobs() -> int:
    return max(1, min(2, os.cpu_count() or 1))
