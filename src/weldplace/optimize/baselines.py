"""Baselines a reviewer expects, under the same budget and constraint scalarisation:
CMA-ES with restarts (the ``cma`` package), differential evolution (SciPy) and random search."""

from __future__ import annotations

import warnings

import numpy as np

from weldplace.optimize.base import TOLERANCE, Objective, Optimizer, State


class RandomSearch(Optimizer):
    """Uniform random placements in the box, in batches."""

    name = "random"

    def __init__(self, batch: int = 50):
        self.batch = batch

    def start(self, obj: Objective, rng: np.random.Generator) -> State:
        return RandomState(self.batch, obj, rng)


class RandomState(State):
    def __init__(self, batch: int, obj: Objective, rng: np.random.Generator):
        super().__init__(obj, rng)
        self.batch = batch

    def ask(self) -> np.ndarray:
        return self.obj.uniform(self.rng, self.batch)

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        self.nit += 1


class CMAES(Optimizer):
    """CMA-ES (``cma``) with IPOP restarts: each restart doubles the population.

    Variables are scaled to [0, 1]; ``sigma0`` is in those units. Restarts start from a
    uniform random point and run until cma's own stop criteria fire or the budget ends.
    Bounds: cma's own (``bounds=[0, 1]``, its default boundary transformation).
    """

    name = "cmaes"

    def __init__(self, sigma0: float = 0.3, popsize: int = 0, incpopsize: float = 2.0):
        self.sigma0 = sigma0
        self.popsize = popsize
        self.incpopsize = incpopsize

    def start(self, obj: Objective, rng: np.random.Generator) -> State:
        return CMAState(self, obj, rng)


class CMAState(State):
    """IPOP restarts of pycma's own ask/tell; ``nit`` counts iterations over all restarts
    and ``restarts`` the restarts begun."""

    def __init__(self, opt: CMAES, obj: Objective, rng: np.random.Generator):
        super().__init__(obj, rng)
        self.opt = opt
        self.lam = opt.popsize or 4 + int(3 * np.log(obj.dim))
        self.es = None
        self.restarts = 0
        self._Z = None

    def _restart(self) -> None:
        import cma

        if self.es is not None:
            self.lam = round(self.lam * self.opt.incpopsize)
        x0 = self.rng.random(self.obj.dim)
        opts = {
            "bounds": [0.0, 1.0],
            "popsize": self.lam,
            "seed": int(self.rng.integers(1, 2**31 - 1)),
            "verbose": -9,
            "maxfevals": self.obj.left,
        }
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es = cma.CMAEvolutionStrategy(x0, self.opt.sigma0, opts)
        self.restarts += 1

    def ask(self) -> np.ndarray:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            while self.es is None or self.es.stop():
                self._restart()
            self._Z = np.array(self.es.ask())
        return self.obj.from_unit(self._Z)

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        if len(f) < len(self._Z):
            return  # the budget ended mid-population: nothing for cma to learn from
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            self.es.tell(list(self._Z), f.tolist())
        self.nit += 1


class DifferentialEvolution(Optimizer):
    """SciPy's differential evolution (best1bin, deferred updating, no polishing), stepped
    one generation per ask/tell.

    ``popsize`` multiplies the number of free variables (SciPy's convention): 30 gives
    150 individuals for the paper's 5 free variables. On curved-panel at 25,000
    evaluations, 30 reached within 1 % of the best S_P known in 99 of 100 seeds, 20 in 97
    and 40 in 98. Bounds: SciPy's own (a trial outside the unit box is re-drawn uniformly
    in it). Stops by `TOLERANCE` when the population's values are all equal (SciPy's
    convergence test at ``tol = atol = 0``).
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

    def start(self, obj: Objective, rng: np.random.Generator) -> State:
        return DEState(self, obj, rng)


class DEState(State):
    """SciPy's ``DifferentialEvolutionSolver.__next__`` (deferred updating) split at its
    one objective call: ``ask`` draws the trial population with the solver's own mutation,
    crossover and bound repair, ``tell`` selects and promotes the best. The random stream
    is SciPy's, so seeded runs equal those of ``differential_evolution`` itself."""

    def __init__(self, opt: DifferentialEvolution, obj: Objective, rng: np.random.Generator):
        from scipy.optimize._differentialevolution import DifferentialEvolutionSolver

        super().__init__(obj, rng)
        self.solver = DifferentialEvolutionSolver(
            _never_called,
            list(zip(obj.lo, obj.hi, strict=True)),
            strategy=opt.strategy,
            popsize=opt.popsize,
            mutation=opt.mutation,
            recombination=opt.recombination,
            rng=np.random.default_rng(rng.integers(2**63)),
            polish=False,
            vectorized=True,
            updating="deferred",
            tol=0.0,
            atol=0.0,
        )
        self._trial = None

    def ask(self) -> np.ndarray:
        s = self.solver
        if self._trial is None and np.all(np.isinf(s.population_energies)):
            U = s.population  # the initial population, evaluated first
        else:
            if s.dither is not None:
                s.scale = s.random_number_generator.uniform(s.dither[0], s.dither[1])
            U = s._mutate_many(np.arange(s.num_population_members))
            s._ensure_constraint(U)
        self._trial = U
        return np.clip(s._scale_parameters(U), self.obj.lo, self.obj.hi)

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        s, U = self.solver, self._trial
        energies = np.full(s.num_population_members, np.inf)
        energies[: len(f)] = f
        s._nfev += len(f)
        if np.all(np.isinf(s.population_energies)):
            s.population_energies = energies
            s._promote_lowest_energy()
            return
        ok = np.ones(len(U), dtype=bool)
        cv = np.zeros((len(U), 1))
        old = (s.population_energies, s.feasible, s.constraint_violation)
        loc = np.array([s._accept_trial(*val) for val in zip(energies, ok, cv, *old, strict=True)])
        s.population = np.where(loc[:, None], U, s.population)
        s.population_energies = np.where(loc, energies, s.population_energies)
        s._promote_lowest_energy()
        self.nit += 1

    def stop(self) -> dict:
        s = self.solver
        if self.nit > 0 and s.converged():
            return {TOLERANCE: float(np.std(s.population_energies))}
        return {}


def _never_called(x):  # the solver's function: ask/tell evaluates instead
    raise AssertionError("DEState evaluates through ask/tell")
