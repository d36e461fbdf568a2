"""The problem protocol (`optimize.base.BatchProblem`) and its one glue, `Optimizer.solve`:
bounds, a batch fitness (Deb's scalar) and a coarse problem only for the methods that
declare `Optimizer.coarse_points`."""

from dataclasses import dataclass, field

import numpy as np
import pytest

from weldplace.optimize import METHODS
from weldplace.optimize.base import RESTART_BEST, BatchProblem, deb_feasible

SMALL = {"multistart": {"restarts": 2, "samples": 64, "starts": 4, "coarse_points": 5}}


@dataclass(frozen=True)
class Bounds:
    lo: np.ndarray
    hi: np.ndarray


@dataclass
class Ring:
    """Deb's scalar of a shifted sphere, feasible inside radius 0.5; its coarse problem is
    the same one shifted a little (an approximation), and records each ``count`` asked."""

    shift: float = 0.2
    bounds: Bounds = field(default_factory=lambda: Bounds(-np.ones(3), np.array([1.0, 0.3, 1.0])))
    asked: list = field(default_factory=list)

    def fitness(self, X: np.ndarray) -> np.ndarray:
        r2 = np.sum((X - self.shift) ** 2, axis=1)
        return np.where(r2 < 0.25, r2 - 0.25, 1.0 + r2)

    def coarse(self, count: int) -> BatchProblem:
        self.asked.append(count)
        return Ring(self.shift + 0.05)


@pytest.mark.parametrize("method", list(METHODS))
def test_solve_is_minimize_on_the_problem(method):
    opt = METHODS[method](**SMALL.get(method, {}))
    problem = Ring()
    got = opt.solve(problem, 600, seed=3)
    coarse = Ring(0.25).fitness if opt.coarse_points else None
    lo, hi = problem.bounds.lo, problem.bounds.hi
    want = opt.minimize(Ring().fitness, lo, hi, 600, 3, coarse=coarse, feasible=deb_feasible)
    assert got == want
    # only a method that declares coarse points is handed a coarse problem, of that size
    assert problem.asked == ([5] if method == "multistart" else [])
    assert got.feasible == (got.fun <= 0.0)


def test_solve_uses_the_method_default_budget():
    opt = METHODS["random"]()
    assert opt.solve(Ring(), None, seed=0).nfev == opt.default_budget


def test_restart_best_is_declared():
    ms = METHODS["multistart"](**SMALL["multistart"]).solve(Ring(), 2000, seed=0)
    assert ms.history.restart_best == ms.history.extra[RESTART_BEST]
    assert len(ms.history.restart_best) == 2
    assert METHODS["de"]().solve(Ring(), 300, seed=0).history.restart_best == []
