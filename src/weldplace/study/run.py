"""One optimisation of one placement problem, recorded with everything needed to repeat it."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from weldplace import __version__
from weldplace.errors import InputError
from weldplace.objective.problem import Evaluation, Problem
from weldplace.optimize import METHODS
from weldplace.optimize.base import OptimizeResult
from weldplace.optimize.settings import coerce
from weldplace.robot.ik import CONFIGURATIONS

DEFAULT_METHOD = "de"
PAPER_BUDGET = 25_000  # N · G_k = 50 × 500


def make_optimizer(method: str, settings: dict | None = None):
    """An optimizer by name with explicit settings; unknown names or keys are errors."""
    if method not in METHODS:
        raise InputError(f"unknown method {method!r}; choose one of {', '.join(METHODS)}")
    settings = coerce(method, settings)
    try:
        return METHODS[method](**settings)
    except TypeError as exc:
        raise InputError(f"method {method}: {exc}") from None


def s_p_of(fitness) -> float | None:
    """S_P of a Deb fitness value: ``−f`` where feasible (f ≤ 0), else None."""
    f = float(fitness)
    return -f if f <= 0.0 else None


@dataclass
class PlacementRun:
    result: OptimizeResult
    evaluation: Evaluation  #: the best placement, evaluated (batch of one)
    elapsed_s: float
    settings: dict

    @property
    def feasible(self) -> bool:
        return bool(self.evaluation.feasible[0])

    @property
    def S_P(self) -> float | None:
        return float(self.evaluation.S_P[0]) if self.feasible else None

    def record(self) -> dict:
        """JSON-ready summary: placement, S_P, feasibility, nfev, history, settings."""
        r, ev = self.result, self.evaluation
        hist = {
            "nfev": [int(n) for n in r.history.nfev],
            "S_P": [s_p_of(f) for f in r.history.best],
        }
        for key, values in r.history.extra.items():
            hist[key] = [(s_p_of(v) if key.endswith("_best") else int(v)) for v in values]
        return {
            "method": r.method,
            "seed": r.seed,
            "placement": [float(v) for v in r.x],
            "S_P": self.S_P,
            "feasible": self.feasible,
            "fitness": float(r.fun),
            "nfev": int(r.nfev),
            "nit": int(r.nit),
            "message": r.message,
            "configuration": CONFIGURATIONS[int(ev.configuration[0])],
            "ik_violations": int(ev.ik_violations[0]),
            "cell_violation": float(ev.cell_violation[0]),
            "elapsed_s": self.elapsed_s,
            "settings": self.settings,
            "version": __version__,
            "history": hist,
        }


def optimize_placement(
    problem: Problem,
    method: str = DEFAULT_METHOD,
    seed: int = 0,
    budget: int = PAPER_BUDGET,
    settings: dict | None = None,
    callback=None,
) -> PlacementRun:
    """Search the placement that maximises S_P under Deb's rules, within ``budget`` evaluations."""
    opt = make_optimizer(method, settings)
    t0 = time.perf_counter()
    res = opt.minimize(
        problem.fitness,
        problem.bounds.lo,
        problem.bounds.hi,
        budget,
        seed,
        callback,
    )
    elapsed = time.perf_counter() - t0
    return PlacementRun(res, problem.evaluate(res.x), elapsed, opt.settings())


#: keys every run record holds, with the types `malformed_fields` checks
RECORD_KEYS = ("method", "seed", "placement", "S_P", "feasible", "history")


def malformed_fields(rec: dict) -> list[str]:
    """The fields of a run record (`PlacementRun.record`) that are missing or do not have
    the type that studies and reports read: a damaged file, to be re-run or refused."""
    missing = [k for k in RECORD_KEYS if k not in rec]
    if missing:
        return missing

    def num(v) -> bool:
        return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)

    h = rec["history"]
    checks = {
        "method": isinstance(rec["method"], str),
        "seed": isinstance(rec["seed"], int) and not isinstance(rec["seed"], bool),
        "placement": isinstance(rec["placement"], list)
        and len(rec["placement"]) == 6
        and all(map(num, rec["placement"])),
        "S_P": rec["S_P"] is None or num(rec["S_P"]),
        "feasible": isinstance(rec["feasible"], bool),
        "history": isinstance(h, dict)
        and isinstance(h.get("nfev"), list)
        and isinstance(h.get("S_P"), list)
        and len(h["nfev"]) == len(h["S_P"])
        and all(map(num, h["nfev"]))
        and all(v is None or num(v) for v in h["S_P"]),
        "nfev": isinstance(rec.get("nfev", 0), int) and not isinstance(rec.get("nfev"), bool),
        "elapsed_s": num(rec.get("elapsed_s", 0.0)),
    }
    return [k for k, ok in checks.items() if not ok]


def rebuild_x(record: dict) -> np.ndarray:
    return np.array(record["placement"], dtype=float)
