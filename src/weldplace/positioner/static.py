"""The static baseline (docs/model.md §10): the best placement with the positioner held still.

The variables are the positioner's base ``(x, y, z, A)`` [m, °] and its axes ``q_p`` [°],
constant along the weld; the workpiece placement they give is evaluated by the ordinary
placement problem (`Problem.fitness`, Deb's rules), so every static rule holds.
`StaticProblem` adapts this to the optimizers' problem protocol
(`optimize.base.BatchProblem`), which the project's optimizers search
(`Optimizer.solve`); with a given base only the axes are free. Bounds: the base within the
problem's bounds on x, y, z, A; the axes within their limits.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from weldplace.objective.problem import Evaluation, Problem
from weldplace.optimize import make
from weldplace.positioner.kinematics import base_pose, placement_of, workpiece_poses
from weldplace.positioner.model import Positioner
from weldplace.positioner.serial import serial_below

DEFAULT_METHOD = "multistart"


@dataclass
class Static:
    """The static baseline: base, held axes and the placement's evaluation."""

    base: tuple[float, float, float, float]  #: [m, m, m, °]
    qp: np.ndarray  #: (k,) held axes [rad]
    placement: np.ndarray  #: (6,) the workpiece placement [m, °]
    evaluation: Evaluation  #: of the placement (batch of one; a part's `PartEvaluation`)
    nfev: int
    elapsed_s: float
    method: str
    settings: dict

    @property
    def feasible(self) -> bool:
        return bool(self.evaluation.feasible[0])

    @property
    def S_P(self) -> float | None:
        return float(self.evaluation.S_P[0]) if self.feasible else None

    @property
    def S_min(self) -> float | None:
        """The least S along the weld (of a part: over every seam's points)."""
        if not self.feasible:
            return None
        seams = getattr(self.evaluation, "seams", (self.evaluation,))  # a part's, or one
        return float(min(np.min(e.S[0]) for e in seams))


def static_placements(pos: Positioner, mount: np.ndarray, X: np.ndarray) -> np.ndarray:
    """Placements ``(m, 6)`` [m, °] for variables ``X (m, 4 + k)``: base x, y, z [m], A [°],
    then the held axes [°]."""
    X = np.atleast_2d(X)
    T_base = base_pose(X[:, :4])
    return placement_of(workpiece_poses(pos, T_base, mount, np.deg2rad(X[:, 4:])))


@dataclass(frozen=True, eq=False)
class StaticBounds:
    """Bounds ``lo``, ``hi`` ``(4 + k,)`` of the static variables [m, °] (`optimize.base.Box`)."""

    lo: np.ndarray
    hi: np.ndarray


@dataclass(frozen=True, eq=False)
class StaticProblem:
    """The static baseline as a `BatchProblem` of the optimizers: variables ``(4 + k,)``
    (`static_placements`), fitness the placement problem's at the placements they give."""

    problem: Problem
    pos: Positioner
    mount: np.ndarray
    bounds: StaticBounds

    @classmethod
    def of(cls, problem: Problem, pos: Positioner, mount: np.ndarray, base=None):
        """Bounds of the module text; a given ``base (4,)`` [m, °] is held fixed."""
        lo = np.concatenate([problem.bounds.lo[:4], np.rad2deg(pos.limits[:, 0])])
        hi = np.concatenate([problem.bounds.hi[:4], np.rad2deg(pos.limits[:, 1])])
        if base is not None:
            lo[:4] = hi[:4] = np.asarray(base, float)
        return cls(problem, pos, mount, StaticBounds(lo, hi))

    def placements(self, X: np.ndarray) -> np.ndarray:
        return static_placements(self.pos, self.mount, X)

    def fitness(self, X: np.ndarray) -> np.ndarray:
        with serial_below(len(X) * self.problem.n_points):
            return self.problem.fitness(self.placements(X))

    def coarse(self, count: int) -> StaticProblem:
        return replace(self, problem=self.problem.coarse(count))


def static_baseline(
    problem: Problem,
    pos: Positioner,
    mount: np.ndarray,
    base=None,
    seed: int = 0,
    budget: int | None = None,
    method: str = DEFAULT_METHOD,
    settings: dict | None = None,
    callback=None,
) -> Static:
    """Search the static baseline (module text); ``base`` None searches it too. ``problem``
    may be a `PartProblem` (every seam at one held pose: `positioner.part`)."""
    static = StaticProblem.of(problem, pos, mount, base)
    opt = make(method, settings)
    t0 = time.perf_counter()
    res = opt.solve(static, budget, seed, callback)
    elapsed = time.perf_counter() - t0
    P = static.placements(res.x)[0]
    return Static(
        base=tuple(float(v) for v in res.x[:4]),
        qp=np.deg2rad(res.x[4:]),
        placement=P,
        evaluation=problem.evaluate(P),
        nfev=int(res.nfev),
        elapsed_s=elapsed,
        method=method,
        settings=res.settings,
    )
