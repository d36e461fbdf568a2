"""``multistart``: the default method — coarse-to-fine multistart CMA-ES with restarts.

Why (docs/optimizers.md has the measurements): the placement landscape has several
basins, split by the part's orientation, and the best one is often small — a strongly
tilted part, bounded by the keep-out and a joint limit at once. A single population
(PSO, DE, CMA-ES) settles in the basin it finds first, whatever its budget. Here every
restart

1. samples the whole box (scrambled Sobol) on a coarse seam of a few points — one
   evaluation costs about a tenth of a full one;
2. starts ``starts`` local CMA-ES searches from the best mutually distant samples and
   steps them together (`optimize.cmaes_batch`), still on the coarse seam; a search stops
   when it stagnates (``coarse_tolfun``) or comes within ``niche`` of a better one of its
   restart (the same basin searched twice);
3. polishes the ``polish`` best distinct ends on the full seam (a search that stopped on
   meeting a better one is represented by that one, `meeting_root`: a stale copy of one
   basin takes no polish from another), each with its own small CMA-ES, which also repairs
   points that only the full seam shows to fail; a polish stops when it comes within
   ``polish_niche`` of a better one of its restart (one optimum polished twice).

``restarts`` independent restarts (seeded apart, each with its share of the budget) each
return their best; how many of them agree with the overall best within 0.1 % is the run's
agreement, a measure of how sure the answer is. The restarts are stepped together, so one
objective call serves all of them. Every evaluation, coarse or full, counts one against
the budget.
"""

from __future__ import annotations

import numpy as np

from weldplace.optimize.base import DONE, RESTART_BEST, Objective, Optimizer, State
from weldplace.optimize.cmaes_batch import BatchCMA

#: a restart with fewer evaluations than this evaluates the full seam only
MIN_COARSE_BUDGET = 200
#: two restarts agree when their best values differ by at most this, relative
AGREEMENT_TOL = 1e-3


def pick_distinct(U: np.ndarray, f: np.ndarray, k: int, radius: float) -> np.ndarray:
    """The indices of up to ``k`` rows of ``U`` (unit box), best ``f`` first, each at least
    ``radius`` (Euclidean, over √d) from those picked before; topped up with the next best
    rows."""
    order = np.argsort(f, kind="stable")
    r2 = radius**2 * U.shape[1]
    chosen: list[int] = []
    for i in order:
        if len(chosen) == k:
            break
        if not chosen or np.min(np.sum((U[chosen] - U[i]) ** 2, axis=1)) >= r2:
            chosen.append(int(i))
    rest = [int(i) for i in order if int(i) not in chosen]
    chosen += rest[: k - len(chosen)]
    return np.array(chosen, dtype=np.int64)


def meeting_root(met: np.ndarray) -> np.ndarray:
    """For every search, the search at the end of the chain it met (`BatchCMA.met`): the
    one still searching when the others had stopped; itself where it met none."""
    root = np.arange(len(met))
    while (met[root] >= 0).any():
        root = np.where(met[root] >= 0, met[root], root)
    return root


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
        coarse_tolfun: float = 1e-4,
        niche: float = 0.02,
        polish_tolfun: float = 1e-5,
        polish_niche: float = 0.005,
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
        self.coarse_tolfun = coarse_tolfun
        self.niche = niche
        self.polish_tolfun = polish_tolfun
        self.polish_niche = polish_niche

    def start(self, obj: Objective, rng: np.random.Generator) -> State:
        return MultistartState(self, obj, rng)


class MultistartState(State):
    """A multistart run as ask/tell: the procedure of the module text written once, as a
    generator that yields each batch it needs evaluated (coarse or full) and receives the
    values; ``ask`` advances it to the next batch, ``tell`` hands the values in.

    ``nit`` counts CMA-ES iterations (coarse and polish; one serves every restart). Stops
    `DONE` when every restart has finished; the budget may end it first.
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
        """The restarts stepped together: each batch holds every restart's points (one
        kernel call serves all), each restart keeps its own share of the budget, its own
        samples, starts, niches and polish. Logs each restart's best full-seam value."""
        obj, opt = self.obj, self.opt
        R, lam = opt.restarts, opt.popsize
        budget = obj.left // R  # each restart's share
        n_samples = 2 ** int(np.log2(max(min(opt.samples, budget // 10), lam)))  # Sobol: 2^m
        coarse_cap = max(int(0.75 * budget) - n_samples, lam)
        n_starts = max(min(opt.starts, coarse_cap // (20 * lam)), 1)
        coarse = budget >= MIN_COARSE_BUDGET  # else too small to spend on approximations
        from scipy.stats import qmc  # here: scipy.stats takes ~1 s to import, every command

        U = [qmc.Sobol(obj.dim, scramble=True, seed=r).random(n_samples) for r in self.rng.spawn(R)]
        fU = (yield coarse, np.concatenate(U)).reshape(R, n_samples)
        starts = [U[r][pick_distinct(U[r], fU[r], n_starts, opt.spread)] for r in range(R)]
        es = BatchCMA(
            np.concatenate(starts), opt.sigma0, lam, tolfun=opt.coarse_tolfun, niche=opt.niche,
            groups=np.repeat(np.arange(R), [len(x) for x in starts]),
        )  # fmt: skip
        yield from self._run_batch(es, coarse, opt.coarse_iters, coarse_cap)
        # a search that stopped on meeting a better one of its restart stands for that
        # one: the polish candidates are the ends of those chains, once each, so that a
        # stale copy of one basin does not take the place of another basin
        root = meeting_root(es.met)
        origin = np.concatenate([
            (cand := np.unique(root[es.groups == r]))[
                pick_distinct(es.best_x[cand], es.best_f[cand], opt.polish, 0.2 * opt.spread)
            ]
            for r in range(R)
        ])  # fmt: skip
        group = es.groups[origin]
        f_ends = yield False, es.best_x[origin]
        spent = np.bincount(es.groups, es.spent, R) + np.bincount(group, minlength=R)
        es2 = BatchCMA(
            es.best_x[origin], opt.polish_sigma, lam, tolfun=opt.polish_tolfun,
            niche=opt.polish_niche, groups=group,
        )  # fmt: skip
        yield from self._run_batch(es2, False, opt.polish_iters, budget - n_samples - spent)
        for r in range(R):
            mine = group == r
            obj.history.log(RESTART_BEST, float(min(f_ends[mine].min(), es2.best_f[mine].min())))

    def _run_batch(self, es: BatchCMA, coarse: bool, iters: int, cap):
        """Step the active instances of ``es`` until all stop or ``iters`` iterations pass;
        a restart's instances stop where its next iteration would take its evaluations in
        ``es`` past ``cap`` (per restart: `BatchCMA.groups`)."""
        R = self.opt.restarts
        for _ in range(iters):
            spent = np.bincount(es.groups, es.spent, R)
            step = np.bincount(es.groups, es.active * es.lam, R)
            es.active &= ~(spent + step > cap)[es.groups]
            if not es.active.any():
                break
            X = es.ask(self.rng)
            K, lam, d = X.shape
            f = yield coarse, X.reshape(K * lam, d)
            es.tell(X, f.reshape(K, lam))
            self.nit += 1
