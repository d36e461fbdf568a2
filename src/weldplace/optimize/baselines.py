"""Baselines a reviewer expects, under the same budget and constraint scalarisation:
CMA-ES with restarts (the ``cma`` package), differential evolution (SciPy) and random search."""

from __future__ import annotations

import warnings

import numpy as np

from weldplace.optimize.base import BudgetExhausted, Objective, Optimizer


class RandomSearch(Optimizer):
    """Uniform random placements in the box, in batches."""

    name = "random"

    def __init__(self, batch: int = 50):
        self.batch = batch

    def _run(self, obj: Objective, rng: np.random.Generator) -> int:
        nit = 0
        while True:
            obj(obj.uniform(rng, self.batch))
            nit += 1


class CMAES(Optimizer):
    """CMA-ES (``cma``) with IPOP restarts: each restart doubles the population.

    Variables are scaled to [0, 1]; ``sigma0`` is in those units. Restarts start from a
    uniform random point and run until cma's own stop criteria fire or the budget ends.
    """

    name = "cmaes"

    def __init__(self, sigma0: float = 0.3, popsize: int = 0, incpopsize: float = 2.0):
        self.sigma0 = sigma0
        self.popsize = popsize
        self.incpopsize = incpopsize

    def _run(self, obj: Objective, rng: np.random.Generator) -> int:
        import cma

        span = obj.hi - obj.lo
        lam = self.popsize or 4 + int(3 * np.log(obj.dim))
        nit = 0
        while True:
            x0 = rng.random(obj.dim)
            opts = {
                "bounds": [0.0, 1.0],
                "popsize": lam,
                "seed": int(rng.integers(1, 2**31 - 1)),
                "verbose": -9,
                "maxfevals": obj.left,
            }
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                es = cma.CMAEvolutionStrategy(x0, self.sigma0, opts)
                while not es.stop():
                    Z = np.array(es.ask())
                    f = obj(obj.lo + span * Z)
                    if len(f) < len(Z):
                        raise BudgetExhausted
                    es.tell(list(Z), f.tolist())
                    nit += 1
            lam = round(lam * self.incpopsize)


class DifferentialEvolution(Optimizer):
    """SciPy's differential evolution (best1bin, vectorised, no polishing).

    ``popsize`` multiplies the number of free variables (SciPy's convention): 30 gives
    150 individuals for the paper's 5 free variables. On curved-panel at 25,000
    evaluations, 30 reached within 1 % of the best S_P known in 99 of 100 seeds, 20 in 97
    and 40 in 98.
    """

    name = "de"

    def __init__(
        self,
        popsize: int = 30,
        mutation: tuple[float, float] = (0.5, 1.0),
        recombination: float = 0.7,
        strategy: str = "best1bin",
    ):
        self.popsize = popsize
        self.mutation = mutation
        self.recombination = recombination
        self.strategy = strategy

    def _run(self, obj: Objective, rng: np.random.Generator) -> int:
        from scipy.optimize import differential_evolution

        npop = self.popsize * obj.dim
        maxiter = max(obj.left // npop, 1) + 1

        def batch(Zt: np.ndarray) -> np.ndarray:  # scipy passes (dim, k)
            Z = Zt.T
            f = obj(Z)
            if len(f) < len(Z):  # budget ends mid-population: pad and stop next time
                f = np.concatenate([f, np.full(len(Z) - len(f), np.inf)])
            return f

        def stop(*_args, **_kw) -> bool:
            return obj.left <= 0

        res = differential_evolution(
            batch,
            list(zip(obj.lo, obj.hi, strict=True)),
            strategy=self.strategy,
            maxiter=maxiter,
            popsize=self.popsize,
            mutation=self.mutation,
            recombination=self.recombination,
            rng=np.random.default_rng(rng.integers(2**63)),
            polish=False,
            vectorized=True,
            updating="deferred",
            callback=stop,
            tol=0.0,
            atol=0.0,
        )
        return int(res.nit)
