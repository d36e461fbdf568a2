"""One optimisation of one placement problem, recorded with everything needed to repeat it."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from weldplace.objective.problem import STABILITY, Evaluation, Problem
from weldplace.optimize import make as make_optimizer
from weldplace.optimize.base import OptimizeResult, deb_feasible
from weldplace.optimize.multistart import AGREEMENT_TOL, agreement
from weldplace.version import __version__

DEFAULT_METHOD = "multistart"
PAPER_BUDGET = 25_000  # N · G_k = 50 × 500


def s_p_of(fitness) -> float | None:
    """S_P of a Deb fitness value: ``−f`` where feasible (f ≤ 0), else None."""
    f = float(fitness)
    return -f if deb_feasible(f) else None


def deviation_of(fitness) -> float | None:
    """Largest lateral deviation [mm] of a deviation-objective fitness ``−1/dev [1/m]``
    (`Evaluation.objective_fitness`) where feasible, else None."""
    f = float(fitness)
    return -1e3 / f if deb_feasible(f) and f < 0.0 else None


@dataclass
class PlacementRun:
    result: OptimizeResult
    #: the best placement, evaluated (batch of one; a part's: `objective.part.PartEvaluation`)
    evaluation: Evaluation
    elapsed_s: float
    settings: dict
    objective: str = STABILITY  #: what the run optimised (`objective.problem.OBJECTIVES`)

    @property
    def feasible(self) -> bool:
        return bool(self.evaluation.feasible[0])

    @property
    def S_P(self) -> float | None:
        return float(self.evaluation.S_P[0]) if self.feasible else None

    @property
    def agreement(self) -> dict | None:
        """How many independent restarts reached the best value within 0.1 % (methods
        that restart, e.g. multistart), else None."""
        bests = self.result.history.restart_best
        if not bests:
            return None
        agreeing, total = agreement(bests)
        return {"agreeing": agreeing, "restarts": total, "within": AGREEMENT_TOL}

    def record(self) -> dict:
        """JSON-ready summary: placement, S_P, feasibility, nfev, history, settings."""
        r, ev = self.result, self.evaluation
        # the history holds the objective's value: S_P, or the deviation [mm] (then S_P: None)
        value = s_p_of if self.objective == STABILITY else deviation_of
        hist = {
            "nfev": [int(n) for n in r.history.nfev],
            "S_P": [value(f) if self.objective == STABILITY else None for f in r.history.best],
        }
        if self.objective != STABILITY:
            hist["max_lateral_deviation_mm"] = [value(f) for f in r.history.best]
        for key, values in r.history.extra.items():
            hist[key] = [(value(v) if key.endswith("_best") else int(v)) for v in values]
        dev = float(ev.max_lateral_deviation_mm[0])
        return {
            "method": r.method,
            "seed": r.seed,
            "placement": [float(v) for v in r.x],
            "S_P": self.S_P,
            "feasible": self.feasible,
            "objective": self.objective,
            "max_lateral_deviation_mm": dev if self.feasible else None,
            "fitness": float(r.fun),
            "nfev": int(r.nfev),
            "nit": int(r.nit),
            "message": r.message,
            "stop": r.stop,
            "agreement": self.agreement,
            "configuration": ev.configuration_names()[0],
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
    budget: int | None = PAPER_BUDGET,
    settings: dict | None = None,
    callback=None,
) -> PlacementRun:
    """Search the placement that maximises S_P (or minimises the deviation: the problem's
    ``objective``) under Deb's rules, within ``budget`` evaluations (None: the method's own
    default)."""
    opt = make_optimizer(method, settings)
    t0 = time.perf_counter()
    res = opt.solve(problem, budget, seed, callback)
    elapsed = time.perf_counter() - t0
    return PlacementRun(res, problem.evaluate(res.x), elapsed, res.settings, problem.objective)


def rebuild_x(record: dict) -> np.ndarray:
    return np.array(record["placement"], dtype=float)
