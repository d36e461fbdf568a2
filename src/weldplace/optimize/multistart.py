"""``multistart``: the default method — coarse-to-fine multistart CMA-ES with restarts.

Why (docs/optimizers.md has the measurements): the placement landscape has several
basins, split by the part's orientation, and the best one is often small — a strongly
tilted part, bounded by the keep-out and a joint limit at once. A single population
(PSO, DE, CMA-ES) settles in the basin it finds first, whatever its budget. Here every
restart

1. samples the whole box (scrambled Sobol) on a coarse seam of a few points — one
   evaluation costs about a tenth of a full one;
2. starts ``starts`` local CMA-ES searches from the best mutually distant samples and
   steps them together (`optimize.cmaes_batch`), still on the coarse seam;
3. polishes the ``polish`` best distinct ends on the full seam, each with its own small
   CMA-ES, which also repairs points that only the full seam shows to fail.

``restarts`` independent restarts (seeded apart) each return their best; how many of them
agree with the overall best within 0.1 % is the run's agreement, a measure of how sure
the answer is. Every evaluation, coarse or full, counts one against the budget.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import qmc

from weldplace.optimize.base import DONE, RESTART_BEST, Objective, Optimizer, State
from weldplace.optimize.cmaes_batch import BatchCMA

#: a restart with fewer evaluations than this evaluates the full seam only
MIN_COARSE_BUDGET = 200
#: two restarts agree when their best values differ by at most this, relative
AGREEMENT_TOL = 1e-3


def pick_distinct(U: np.ndarray, f: np.ndarray, k: int, radius: float) -> np.ndarray:
    """Up to ``k`` rows of ``U`` (unit box), best ``f`` first, each at least ``radius``
    (Euclidean, over √d) from those picked before; topped up with the next best rows."""
    order = np.argsort(f, kind="stable")
    scale = np.sqrt(U.shape[1])
    chosen: list[int] = []
    for i in order:
        if len(chosen) == k:
            break
        if all(np.linalg.norm(U[i] - U[j]) / scale >= radius for j in chosen):
            chosen.append(int(i))
    rest = [int(i) for i in order if int(i) not in chosen]
    chosen += rest[: k - len(chosen)]
    return U[chosen]


def agreement(values, tol: float = AGREEMENT_TOL) -> tuple[int, int]:
    """``(agreeing, total)``: how many restart bests (minimised) lie within ``tol`` relative
    of the best of them."""
    v = np.asarray([x for x in values if np.isfinite(x)], dtype=float)
    if len(v) == 0:
        return 0, len(values)
    best = v.min()
    return int(np.sum(v - best <= tol * max(abs(best), 1e-12))), len(values)


class Multistart(Optimizer):
    """Coarse-to-fine multistart CMA-ES with independent restarts (see the module text)."""

    name = "multistart"
    #: enough for every restart to finish at the default settings (at most ~120,500 each)
    default_budget = 750_000

    def __init__(
        self,
        restarts: int = 6,
        samples: int = 2048,
        starts: int = 64,
        popsize: int = 8,
        sigma0: float = 0.15,
        coarse_iters: int = 200,
        polish: int = 4,
        polish_sigma: float = 0.02,
        polish_iters: int = 500,
        coarse_points: int = 16,
        spread: float = 0.1,
    ):
        self.restarts = restarts
        self.samples = samples
        self.starts = starts
        self.popsize = popsize
        self.sigma0 = sigma0
        self.coarse_iters = coarse_iters
        self.polish = polish
        self.polish_sigma = polish_sigma
        self.polish_iters = polish_iters
        self.coarse_points = coarse_points
        self.spread = spread

    def start(self, obj: Objective, rng: np.random.Generator) -> State:
        return MultistartState(self, obj, rng)


class MultistartState(State):
    """A multistart run as ask/tell: the procedure of the module text written once, as a
    generator that yields each batch it needs evaluated (coarse or full) and receives the
    values; ``ask`` advances it to the next batch, ``tell`` hands the values in.

    ``nit`` counts CMA-ES iterations (coarse and polish, all restarts). Stops `DONE` when
    every restart has finished; the budget may end it first.
    """

    def __init__(self, opt: Multistart, obj: Objective, rng: np.random.Generator):
        super().__init__(obj, rng)
        self.opt = opt
        self._steps = self._procedure()
        self._pending = next(self._steps, None)
        self._values = None

    def ask(self) -> np.ndarray:
        self.coarse, U = self._pending
        return self.obj.from_unit(U)

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        if len(f) < len(X):  # the budget ended mid-batch; the loop stops next
            return
        try:
            self._pending = self._steps.send(f)
        except StopIteration:
            self._pending = None

    def stop(self) -> dict:
        if self._pending is None:
            return {DONE: f"all {self.opt.restarts} restarts finished"}
        return {}

    def _procedure(self):
        obj, opt = self.obj, self.opt
        for r, sub in enumerate(self.rng.spawn(opt.restarts)):  # independent streams
            f = yield from self._restart(sub, obj.left // (opt.restarts - r))
            obj.history.log(RESTART_BEST, f)

    def _restart(self, rng: np.random.Generator, budget: int):
        """One restart within ``budget`` evaluations: a tenth at most for the sample,
        three quarters in all for the coarse phase, the rest for the polish. Yields
        ``(coarse, U)`` batches of unit-box points, receives their values; returns the
        restart's best full-seam value."""
        opt = self.opt
        lam = opt.popsize
        n_samples = 2 ** int(np.log2(max(min(opt.samples, budget // 10), lam)))  # Sobol: 2^m
        coarse_cap = max(int(0.75 * budget) - n_samples, lam)
        n_starts = max(min(opt.starts, coarse_cap // (20 * lam)), 1)
        coarse = budget >= MIN_COARSE_BUDGET  # else too small to spend on approximations
        U = qmc.Sobol(self.obj.dim, scramble=True, seed=rng).random(n_samples)
        fU = yield coarse, U
        es = BatchCMA(pick_distinct(U, fU, n_starts, opt.spread), opt.sigma0, lam)
        yield from self._run_batch(es, coarse, rng, opt.coarse_iters, coarse_cap)
        ends = pick_distinct(es.best_x, es.best_f, opt.polish, 0.2 * opt.spread)
        best = float(np.min((yield False, ends)))
        polish_cap = budget - n_samples - es.evals - len(ends)
        es2 = BatchCMA(ends, opt.polish_sigma, lam)
        yield from self._run_batch(es2, False, rng, opt.polish_iters, polish_cap)
        return min(best, float(es2.best_f.min()))

    def _run_batch(self, es: BatchCMA, coarse: bool, rng: np.random.Generator, iters, cap):
        """Step the active instances of ``es`` until all stop, ``iters`` iterations pass or
        the next iteration would take more than ``cap`` evaluations in all."""
        for _ in range(iters):
            if not es.active.any() or es.evals + es.active.sum() * es.lam > cap:
                break
            X = es.ask(rng)
            K, lam, d = X.shape
            f = yield coarse, X.reshape(K * lam, d)
            es.tell(X, f.reshape(K, lam))
            self.nit += 1
