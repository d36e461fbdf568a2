"""S_P against the largest lateral deviation (docs/model.md §9): NSGA-II front and rank correlation.

The front comes from pymoo's NSGA-II on a vectorised problem (``elementwise=False``): each
generation's whole population is one batched kernel call, the lean path of
`Problem.evaluate`. Feasibility enters as one inequality constraint, the graded violation
of Deb's rules, which NSGA-II's constrained domination uses the same way. Each objective's
own optimum (multistart, `study.run.optimize_placement`) can join the candidates, so that
the ends of the front are the single-objective optima.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.config import Config
from pymoo.core.problem import Problem as MooProblem
from pymoo.optimize import minimize

from weldplace.errors import RunError
from weldplace.objective.problem import DEVIATION, STABILITY, Problem
from weldplace.study.run import optimize_placement
from weldplace.threads import one_blas_thread

DEFAULT_POP = 100
DEFAULT_GENERATIONS = 200
#: random placements drawn (uniform in the bounds) for the rank correlation
DEFAULT_SAMPLES = 20_000


class _Placement(MooProblem):
    """Minimise ``(−S_P, max |lateral| [mm])`` over the free placement variables."""

    def __init__(self, problem: Problem):
        lo, hi = problem.bounds.lo, problem.bounds.hi
        self.free = lo < hi
        self.base = lo.copy()
        self.problem = problem
        self.evaluations = 0
        super().__init__(
            n_var=int(self.free.sum()), n_obj=2, n_ieq_constr=1, xl=lo[self.free], xu=hi[self.free]
        )

    def full(self, Z: np.ndarray) -> np.ndarray:
        X = np.tile(self.base, (len(Z), 1))
        X[:, self.free] = Z
        return X

    def _evaluate(self, Z, out, *args, **kwargs):
        ev = self.problem.evaluate(self.full(Z), keep_points=False)
        self.evaluations += len(Z)
        dev = np.where(ev.feasible, ev.max_lateral_deviation_mm, 1e9)
        out["F"] = np.column_stack([np.where(ev.feasible, -ev.S_P, 1e9), dev])
        out["G"] = np.where(ev.feasible, -1.0, ev.violation)[:, None]


@dataclass(frozen=True)
class ParetoResult:
    placements: np.ndarray  #: (k, 6) the non-dominated feasible placements [m, °], by S_P
    S_P: np.ndarray  #: (k,)
    max_lateral_mm: np.ndarray  #: (k,)
    nfev: int
    spearman: float  #: rank correlation of S_P and the largest lateral deviation
    spearman_p: float
    samples_feasible: int  #: random feasible placements behind the correlation
    samples: int
    sample_S_P: np.ndarray  #: their S_P (for the figure)
    sample_max_lateral_mm: np.ndarray
    spearman_note: str | None = None  #: why ``spearman`` is not finite (else None)


def non_dominated(F: np.ndarray) -> np.ndarray:
    """Mask of the rows of ``F (k, 2)`` (both minimised) that no other row dominates."""
    le = np.all(F[:, None, :] <= F[None, :, :], axis=2)
    lt = np.any(F[:, None, :] < F[None, :, :], axis=2)
    return ~np.any(le & lt, axis=0)


def pareto_front(
    problem: Problem,
    seed: int = 0,
    pop_size: int = DEFAULT_POP,
    generations: int = DEFAULT_GENERATIONS,
    samples: int = DEFAULT_SAMPLES,
    extremes: bool = False,
    progress=None,
) -> ParetoResult:
    """The front of S_P (max) against the largest lateral deviation (min), and Spearman's
    rank correlation of the two over ``samples`` uniform random placements (the feasible
    ones). The front is taken over NSGA-II's final population, the feasible samples and,
    with ``extremes``, each objective's multistart optimum (seed ``seed``, its default
    budget). ``progress(text)`` hears of each stage. Raises `RunError` when no feasible
    placement is found."""
    say = progress or (lambda _text: None)
    extra = []
    if extremes:
        for objective in (STABILITY, DEVIATION):
            say(f"optimising {objective} alone (multistart)")
            run = optimize_placement(
                replace(problem, objective=objective), "multistart", seed, None
            )
            if run.feasible:
                extra.append(run.result.x)
    say(f"random placements ({samples}), then NSGA-II ({pop_size} × {generations} generations)")
    rng = np.random.default_rng(seed)
    lo, hi = problem.bounds.lo, problem.bounds.hi
    X = lo + (hi - lo) * rng.random((samples, 6))
    ev = problem.evaluate(X, keep_points=False)
    feas = ev.feasible
    s_S, s_dev = ev.S_P[feas], ev.max_lateral_deviation_mm[feas]
    moo = _Placement(problem)
    # without its compiled modules pymoo prints a notice on stdout, which --json keeps clean
    Config.warnings["not_compiled"] = False
    with one_blas_thread():  # as the optimizers (weldplace.threads)
        res = minimize(moo, NSGA2(pop_size=pop_size), ("n_gen", generations), seed=seed,
                       verbose=False)  # fmt: skip
    pop = res.pop
    G = pop.get("G")[:, 0]
    ok = G <= 0.0
    if not ok.any() and not feas.any():
        raise RunError(
            f"no feasible placement found ({moo.evaluations} by NSGA-II, {samples} at random): "
            "no front to draw",
            "widen --bound, check the seam and the cell (weldplace evaluate)",
        )
    # the front among NSGA-II's final population and the feasible random samples
    Fp = pop.get("F")[ok]
    Xp = moo.full(pop.get("X")[ok])
    F = np.vstack([Fp, np.column_stack([-s_S, s_dev])])
    P = np.vstack([Xp, X[feas]])
    if extra:
        ee = problem.evaluate(np.array(extra), keep_points=False)
        fe = ee.feasible
        F = np.vstack([F, np.column_stack([-ee.S_P[fe], ee.max_lateral_deviation_mm[fe]])])
        P = np.vstack([P, np.array(extra)[fe]])
    nd = non_dominated(F)
    F, P = F[nd], P[nd]
    _, keep = np.unique(np.round(F, 12), axis=0, return_index=True)
    order = keep[np.argsort(F[keep, 0])]
    from scipy.stats import spearmanr  # here: scipy.stats takes ~1 s to import

    rho, p = spearmanr(s_S, s_dev) if len(s_S) > 2 else (np.nan, np.nan)
    note = None
    if len(s_S) <= 2:
        note = f"too few feasible samples ({len(s_S)} of {samples}): at least 3 needed"
    elif not np.isfinite(rho):
        note = "not defined: S_P or the deviation is constant over the feasible samples"
    return ParetoResult(
        placements=P[order],
        S_P=-F[order, 0],
        max_lateral_mm=F[order, 1],
        nfev=moo.evaluations + samples,
        spearman=float(rho),
        spearman_p=float(p),
        samples_feasible=int(feas.sum()),
        samples=samples,
        sample_S_P=s_S,
        sample_max_lateral_mm=s_dev,
        spearman_note=note,
    )
