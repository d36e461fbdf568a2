"""The seeded runs recorded before the ask/tell refactor (issue #16).

``python -m tests.optimize.seeded_cases`` (from the repository root) rewrites
``tests/optimize/data/seeded_results.json``; `test_seeded.py` compares every method × seed ×
problem against that file bit for bit. Regenerate it only when an algorithm changes on
purpose, and say why in the commit.
"""

from __future__ import annotations

import json
from functools import cache
from pathlib import Path

import numpy as np

DATA = Path(__file__).parent / "data" / "seeded_results.json"
SEEDS = (0, 1, 2)
SHIFT = np.array([0.3, -0.2, 0.1, 0.25, -0.15])


def sphere(X):
    return np.sum((X - SHIFT[: X.shape[1]]) ** 2, axis=1)


def rastrigin(X):
    Z = X - SHIFT[: X.shape[1]]
    return 10 * Z.shape[1] + np.sum(Z**2 - 10 * np.cos(2 * np.pi * Z), axis=1)


@cache
def placement():
    from weldplace.cell.cell import Cell
    from weldplace.objective.problem import Problem
    from weldplace.robot.model import load_robot
    from weldplace.seams.builtin import curved_panel

    # the objective as recorded: before the arm/tool collision check (issue #15)
    return Problem(load_robot(), curved_panel(spacing=0.040), cell=Cell(collision=False))


def case(name: str):
    """``(fn, lower, upper, budget, coarse)`` of a recorded problem."""
    if name == "sphere":
        return sphere, -np.ones(4), np.ones(4), 1500, None
    if name == "rastrigin-fixed":  # variable 1 fixed
        lo, hi = -5.12 * np.ones(3), 5.12 * np.ones(3)
        lo[1] = hi[1] = 0.5
        return rastrigin, lo, hi, 1200, None
    if name == "placement":
        p = placement()
        return p.fitness, p.bounds.lo, p.bounds.hi, 3000, p.coarse(16).fitness
    raise KeyError(name)


CASES = ("sphere", "rastrigin-fixed", "placement")
#: defaults at the time of the record that have changed since (the algorithm has not)
RECORDED_SETTINGS = {"multistart": {"restarts": 4}}


def run(method: str, name: str, seed: int) -> dict:
    from weldplace.optimize import METHODS

    fn, lo, hi, budget, coarse = case(name)
    opt = METHODS[method](**RECORDED_SETTINGS.get(method, {}))
    coarse = coarse if opt.coarse_points else None
    res = opt.minimize(fn, lo, hi, budget, seed, coarse=coarse)
    return {"x": [float(v) for v in res.x], "fun": float(res.fun), "nfev": int(res.nfev)}


def record() -> dict:
    from weldplace.optimize import METHODS

    return {f"{m}/{c}/{s}": run(m, c, s) for m in METHODS for c in CASES for s in SEEDS}


if __name__ == "__main__":
    DATA.write_text(json.dumps(record(), indent=1) + "\n")
