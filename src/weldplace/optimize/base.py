"""One protocol for every optimizer: ask/tell on a small state, one loop, one result type.

As in pycma's ``OOOptimizer`` and pymoo's ``Algorithm``, a method is a state object that
``ask`` s for a batch of points, is ``tell`` ed their values and says when and why it
would ``stop``; `Optimizer.minimize` is the one loop that runs every method under the
budget. Optimizers minimise a scalar over the free variables of box bounds; the placement
objective hands them Deb's scalar (`objective.problem.Evaluation.fitness`), so every
method sees the same constraint handling. Budget = objective evaluations (one placement =
one evaluation); no method ever exceeds it.

Bounds belong to the methods: each keeps its points inside the box by its own rule (the
PSO family's absorbing walls, DE's and CMA-ES's own), and the `Objective` rejects a point
outside the box as a programming error rather than silently moving it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from weldplace.errors import InputError
from weldplace.threads import one_blas_thread

BatchFunction = Callable[[np.ndarray], np.ndarray]

#: stop reasons a run can report, in `OptimizeResult.stop`
BUDGET, TOLERANCE, STAGNATION, DONE = "budget", "tolerance", "stagnation", "done"
#: the `History.extra` series of a method that restarts: each restart's best value
RESTART_BEST = "restart_best"


class Box(Protocol):
    """Box bounds: ``lo``, ``hi`` of every variable; a variable with ``lo == hi`` is fixed."""

    @property
    def lo(self) -> np.ndarray: ...

    @property
    def hi(self) -> np.ndarray: ...


class BatchProblem(Protocol):
    """What `Optimizer.solve` minimises (pymoo's ``Problem`` with ``elementwise=False``).

    ``bounds``
        The box (`Box`) of the variables, ``(d,)`` each.
    ``fitness(X)``
        Deb's scalar of a batch ``X (k, d) → (k,)``: ≤ 0 exactly where feasible (there the
        objective to minimise), else 1 + the violation (`deb_feasible`).
    ``coarse(count)``
        A cheaper approximation of the same problem on ``count`` points (of the seam), for
        the methods that search one first (`Optimizer.coarse_points`); a problem without
        one returns itself.

    The placement problem (`objective.problem.Problem`) is one; the positioner's static
    baseline adapts to it (`positioner.static.StaticProblem`).
    """

    @property
    def bounds(self) -> Box: ...

    def fitness(self, X: np.ndarray) -> np.ndarray: ...

    def coarse(self, count: int) -> BatchProblem: ...


def deb_feasible(fun: float) -> bool:
    """Whether a value of Deb's scalar (`BatchProblem.fitness`) belongs to a feasible point."""
    return float(fun) <= 0.0


@dataclass
class History:
    """Anytime record: best value after each batch, against evaluations used."""

    nfev: list[int] = field(default_factory=list)
    best: list[float] = field(default_factory=list)
    #: per-iteration extras of a method (DDPSO: each swarm's best and size; multistart:
    #: `RESTART_BEST`)
    extra: dict[str, list] = field(default_factory=dict)

    def log(self, key: str, value) -> None:
        self.extra.setdefault(key, []).append(value)

    @property
    def restart_best(self) -> list[float]:
        """Each independent restart's best value (methods that restart), else empty."""
        return self.extra.get(RESTART_BEST, [])


@dataclass(frozen=True, eq=False)
class OptimizeResult:
    """Result of one run, named as in `scipy.optimize.OptimizeResult`.

    ``x`` is the full variable vector (fixed variables included), ``fun`` its value;
    ``nit`` counts the method's own iterations (generations, swarm moves, CMA-ES
    iterations over all instances, random batches); ``stop`` holds the reasons that ended
    the run (`BUDGET`, `TOLERANCE`, `STAGNATION`, `DONE`) with what fired; ``feasible``
    says whether ``x`` satisfies the problem's constraints, and ``success`` that a run
    ended with a feasible point.
    """

    x: np.ndarray
    fun: float
    nfev: int
    nit: int
    seed: int
    message: str
    method: str
    history: History
    feasible: bool
    stop: dict
    settings: dict

    @property
    def success(self) -> bool:
        return self.feasible

    def __eq__(self, other) -> bool:
        if not isinstance(other, OptimizeResult):
            return NotImplemented
        same = np.array_equal(self.x, other.x) and self.history == other.history
        keys = ("fun", "nfev", "nit", "seed", "message", "method", "feasible", "stop")
        return (
            same
            and all(getattr(self, k) == getattr(other, k) for k in keys)
            and (self.settings == other.settings)
        )

    __hash__ = None


def _bounds(lower, upper) -> tuple[np.ndarray, np.ndarray]:
    lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    if lower.shape != upper.shape or lower.ndim != 1 or np.any(~(lower <= upper)):
        raise InputError("bounds: lower must not exceed upper")
    return lower, upper


class Objective:
    """Counts evaluations, enforces the budget and records the best point.

    Works in the free variables only (``lo``, ``hi``, ``dim``); ``full(z)`` maps them back
    to all variables. Only as many points as the budget allows are evaluated.
    """

    def __init__(self, fn: BatchFunction, lower, upper, budget: int, callback=None, coarse=None):
        lower, upper = _bounds(lower, upper)
        if budget < 1:
            raise InputError(f"budget must be at least 1 evaluation, got {budget}")
        self.fn = fn
        self.coarse_fn = coarse
        self.lower_all, self.upper_all = lower, upper
        self.free = lower < upper
        self.lo, self.hi = lower[self.free], upper[self.free]
        self.dim = int(self.free.sum())
        self.budget = int(budget)
        self.nfev = 0
        self.best_x = None
        self.best_f = np.inf
        self.history = History()
        self.callback = callback

    @property
    def left(self) -> int:
        return self.budget - self.nfev

    def full(self, z: np.ndarray) -> np.ndarray:
        z = np.atleast_2d(z)
        X = np.broadcast_to(self.lower_all, (len(z), len(self.lower_all))).copy()
        X[:, self.free] = z
        return X

    def uniform(self, rng: np.random.Generator, k: int) -> np.ndarray:
        """``k`` points uniform in the free box."""
        return self.lo + (self.hi - self.lo) * rng.random((k, self.dim))

    def from_unit(self, U: np.ndarray) -> np.ndarray:
        """Points of the unit box ``U (..., dim)`` in the free box; the map's round-off (an
        ulp past a wall) is clipped, so a point on the unit wall lands on the wall."""
        return np.clip(self.lo + (self.hi - self.lo) * U, self.lo, self.hi)

    def _take(self, Z: np.ndarray) -> np.ndarray:
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        if Z.ndim != 2 or Z.shape[1] != self.dim:
            raise ValueError(f"points must have shape (k, {self.dim}), got {Z.shape}")
        if self.left <= 0:
            raise RuntimeError("the evaluation budget is spent: the loop must stop first")
        outside = ~np.all((Z >= self.lo) & (Z <= self.hi), axis=1)
        if outside.any():
            i = int(np.argmax(outside))
            raise ValueError(
                f"point {i} of the batch lies outside the bounds: {Z[i].tolist()} "
                "(each method keeps its points in the box by its own rule)"
            )
        return Z[: self.left]

    def _count(self, k: int) -> None:
        self.nfev += k
        self.history.nfev.append(self.nfev)
        self.history.best.append(self.best_f)
        if self.callback is not None:
            self.callback(self.nfev, self.best_f)

    def __call__(self, Z: np.ndarray) -> np.ndarray:
        """Values at free-variable points ``Z (k, dim)`` inside the box; only as many as the
        budget allows (possibly fewer than k)."""
        Z = self._take(Z)
        f = np.asarray(self.fn(self.full(Z)), dtype=float)
        i = int(np.argmin(f))
        if f[i] < self.best_f:
            self.best_f, self.best_x = float(f[i]), Z[i].copy()
        self._count(len(Z))
        return f

    def coarse(self, Z: np.ndarray) -> np.ndarray:
        """Values of a cheaper approximation of the objective (the coarse seam) at
        free-variable points ``Z (k, dim)``; each counts one evaluation, none becomes the
        best point. Without a coarse function this is the objective itself."""
        if self.coarse_fn is None:
            return self(Z)
        Z = self._take(Z)
        f = np.asarray(self.coarse_fn(self.full(Z)), dtype=float)
        self._count(len(Z))
        return f


class State:
    """One run of a method: ``ask`` → evaluate → ``tell``, until ``stop`` says why not.

    ``coarse`` says whether the batch just asked for is to be evaluated on the coarse
    approximation (`Objective.coarse`). ``nit`` counts the method's iterations.
    """

    coarse = False

    def __init__(self, obj: Objective, rng: np.random.Generator):
        self.obj, self.rng = obj, rng
        self.nit = 0

    def ask(self) -> np.ndarray:
        """The next batch of free-variable points ``(k, dim)``, inside the box."""
        raise NotImplementedError

    def tell(self, X: np.ndarray, f: np.ndarray) -> None:
        """Values ``f`` of the first ``len(f)`` points of the batch ``X`` just asked for
        (fewer than asked only when the budget ran out)."""
        raise NotImplementedError

    def stop(self) -> dict:
        """The method's own reasons to stop that fired (empty: go on)."""
        return {}


class Optimizer:
    """Base class: hyper-parameters are explicit keywords stored unchanged."""

    name = "optimizer"

    #: evaluations a run gets when the user names no budget
    default_budget = 25_000
    #: points of the coarse problem (`BatchProblem.coarse`) the method searches before the
    #: full one; None: it evaluates the full problem only
    coarse_points: int | None = None

    def start(self, obj: Objective, rng: np.random.Generator) -> State:
        """A fresh run of this method on ``obj``, its randomness from ``rng``."""
        raise NotImplementedError

    def minimize(
        self,
        fn: BatchFunction,
        lower,
        upper,
        budget: int,
        seed: int,
        callback=None,
        coarse: BatchFunction | None = None,
        feasible: Callable[[float], bool] | None = None,
        stall: int | None = None,
    ) -> OptimizeResult:
        """Minimise ``fn`` (a batch function ``(k, d) → (k,)``) over the box ``[lower, upper]``
        within ``budget`` evaluations.

        ``coarse``, if given, is a cheaper approximation of ``fn`` that methods may use
        to search before they evaluate ``fn`` (the placement problem on a few seam points).
        ``feasible(fun)`` says whether a value belongs to a feasible point (default: finite;
        for Deb's scalar, ``fun ≤ 0``). ``stall``: also stop when the best value has not
        improved for that many batches (`STAGNATION`; default never).
        """
        obj = Objective(fn, lower, upper, budget, callback, coarse)
        with one_blas_thread():  # the kernel's threads need the cores (weldplace.threads)
            state = self.start(obj, np.random.default_rng(seed))
            reasons = run(state, obj, stall)
        ok = obj.best_x is not None and (
            feasible(obj.best_f) if feasible else bool(np.isfinite(obj.best_f))
        )
        x = obj.full(obj.best_x)[0] if obj.best_x is not None else obj.lower_all.copy()
        return OptimizeResult(
            x=x,
            fun=obj.best_f,
            nfev=obj.nfev,
            nit=state.nit,
            seed=seed,
            message=message(reasons, ok, obj.best_x is not None),
            method=self.name,
            history=obj.history,
            feasible=bool(ok),
            stop=reasons,
            settings=self.settings(),
        )

    def solve(
        self,
        problem: BatchProblem,
        budget: int | None = None,
        seed: int = 0,
        callback=None,
        stall: int | None = None,
    ) -> OptimizeResult:
        """Minimise a `BatchProblem` within ``budget`` evaluations (None: the method's
        `default_budget`): `minimize` on its fitness over its bounds, with its coarse
        problem where the method uses one (`coarse_points`) and Deb's feasibility. The one
        glue from a problem to an optimizer."""
        budget = self.default_budget if budget is None else budget
        coarse = problem.coarse(self.coarse_points).fitness if self.coarse_points else None
        return self.minimize(
            problem.fitness,
            problem.bounds.lo,
            problem.bounds.hi,
            budget,
            seed,
            callback,
            coarse=coarse,
            feasible=deb_feasible,
            stall=stall,
        )

    def settings(self) -> dict:
        return {k: v for k, v in vars(self).items() if not k.startswith("_")}


def run(state: State, obj: Objective, stall: int | None = None) -> dict:
    """The loop: ask, evaluate, tell until the budget, the method or stagnation stops it.
    Returns the reasons that fired."""
    since, best = 0, np.inf
    while True:
        reasons = dict(state.stop())
        if obj.left <= 0:
            reasons[BUDGET] = obj.nfev
        if stall is not None and since >= stall:
            reasons[STAGNATION] = since
        if reasons:
            return reasons
        X = state.ask()
        f = obj.coarse(X) if state.coarse else obj(X)
        state.tell(X, f)
        since = 0 if obj.best_f < best else since + 1
        best = obj.best_f


def message(reasons: dict, feasible: bool, evaluated: bool) -> str:
    """What ended the run and what it found, in words."""
    words = {
        BUDGET: "evaluation budget spent",
        TOLERANCE: "converged within tolerance",
        STAGNATION: "no improvement for {} batches",
        DONE: "{}",
    }
    why = "; ".join(words[k].format(v) for k, v in reasons.items())
    found = "feasible point found" if feasible else "no feasible point found"
    return f"{why}; {found if evaluated else 'nothing evaluated'}"
