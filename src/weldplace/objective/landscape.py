"""S_P over two placement variables with the others fixed, and why placements fail.

The grids here feed the landscape and feasibility figures (the paper's Figure 10).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from weldplace.cell.placement import VARIABLES
from weldplace.errors import InputError
from weldplace.objective.codes import PLACEMENT_ORDER, Failure
from weldplace.objective.problem import Problem
from weldplace.tolerances import CELL_TOL

#: the label of each `Failure` code, indexed by the code
REASONS = tuple(code.label for code in Failure)


@dataclass
class Landscape:
    var_x: str
    var_y: str
    x: np.ndarray  #: (nx,) values of var_x [m or °]
    y: np.ndarray  #: (ny,)
    base: np.ndarray  #: (6,) the fixed placement
    S_P: np.ndarray  #: (ny, nx), NaN where infeasible
    reason: np.ndarray  #: (ny, nx) `Failure` code (index into `REASONS`)


def failure_reasons(ev) -> np.ndarray:
    """``(m,)`` int8 `Failure` code for every placement of an `Evaluation` (with per-point
    arrays): the first of `PLACEMENT_ORDER` that applies, `Failure.OK` where feasible."""
    out = np.zeros(len(ev.feasible), dtype=np.int8)
    for code in reversed(PLACEMENT_ORDER):  # the first that applies wins: write it last
        if code == Failure.CELL:
            applies = ev.cell_violation > CELL_TOL
        else:
            applies = (ev.reason == code).any(axis=1)
        out[applies] = code
    out[ev.feasible] = Failure.OK
    return out


def failure_reason(ev, k: int) -> int:
    """The `Failure` code of placement ``k`` of an `Evaluation`."""
    return int(failure_reasons(ev)[k])


def landscape(
    problem: Problem,
    var_x: str,
    var_y: str,
    base: np.ndarray,
    range_x: tuple[float, float] | None = None,
    range_y: tuple[float, float] | None = None,
    n: int = 61,
    progress=None,
) -> Landscape:
    """Evaluate an ``n × n`` grid over two variables; the rest stay at ``base`` [m, °].

    Ranges default to the problem's bounds of each variable.
    """
    if var_x == var_y or var_x not in VARIABLES or var_y not in VARIABLES:
        raise InputError(f"--vars needs two different variables of {', '.join(VARIABLES)}")
    ix, iy = VARIABLES.index(var_x), VARIABLES.index(var_y)
    rx = range_x or (problem.bounds.lo[ix], problem.bounds.hi[ix])
    ry = range_y or (problem.bounds.lo[iy], problem.bounds.hi[iy])
    for name, (a, b) in ((var_x, rx), (var_y, ry)):
        if not a < b:
            raise InputError(f"range of {name} is empty ([{a}, {b}]); give --range {name} LO HI")
    xs, ys = np.linspace(*rx, n), np.linspace(*ry, n)
    S = np.full((n, n), np.nan)
    reason = np.zeros((n, n), dtype=int)
    for j, yv in enumerate(ys):  # one row per batch
        P = np.tile(np.asarray(base, dtype=float), (n, 1))
        P[:, ix], P[:, iy] = xs, yv
        ev = problem.evaluate(P)
        S[j] = np.where(ev.feasible, ev.S_P, np.nan)
        reason[j] = failure_reasons(ev)
        if progress is not None:
            progress(j + 1, n)
    return Landscape(var_x, var_y, xs, ys, np.asarray(base, dtype=float), S, reason)
