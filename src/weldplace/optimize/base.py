"""One protocol for every optimizer: a batch objective under a budget, one result type.

Optimizers minimise a scalar over the free variables of box bounds; the placement
objective hands them Deb's scalar (`objective.problem.Evaluation.fitness`), so every
method sees the same constraint handling. Budget = objective evaluations (one placement
= one evaluation); no method ever exceeds it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from weldplace.errors import InputError

BatchFunction = Callable[[np.ndarray], np.ndarray]


class BudgetExhausted(Exception):
    """Raised inside an optimizer when the evaluation budget is spent."""


@dataclass
class History:
    """Anytime record: best value after each batch, against evaluations used."""

    nfev: list[int] = field(default_factory=list)
    best: list[float] = field(default_factory=list)
    #: per-iteration extras of a method (DDPSO: each swarm's best and size)
    extra: dict[str, list] = field(default_factory=dict)

    def log(self, key: str, value) -> None:
        self.extra.setdefault(key, []).append(value)


@dataclass
class OptimizeResult:
    """Result of one run, named as in `scipy.optimize.OptimizeResult`.

    ``x`` is the full variable vector (fixed variables included), ``fun`` its value.
    """

    x: np.ndarray
    fun: float
    nfev: int
    nit: int
    seed: int
    message: str
    method: str
    history: History
    success: bool = True


class Objective:
    """Counts evaluations, enforces the budget and records the best point.

    Works in the free variables only; ``full(z)`` maps them back to all variables.
    """

    def __init__(self, fn: BatchFunction, lower, upper, budget: int, callback=None, coarse=None):
        lower, upper = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
        if lower.shape != upper.shape or np.any(lower > upper):
            raise InputError("bounds: lower must not exceed upper")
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

    def __call__(self, Z: np.ndarray) -> np.ndarray:
        """Evaluate free-variable points ``Z (k, dim)``; only as many as the budget allows.

        Returns values for the points evaluated (possibly fewer than k) and raises
        `BudgetExhausted` when nothing is left.
        """
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        if self.left <= 0:
            raise BudgetExhausted
        Z = np.clip(Z[: self.left], self.lo, self.hi)
        f = np.asarray(self.fn(self.full(Z)), dtype=float)
        self.nfev += len(Z)
        i = int(np.argmin(f))
        if f[i] < self.best_f:
            self.best_f, self.best_x = float(f[i]), Z[i].copy()
        self.history.nfev.append(self.nfev)
        self.history.best.append(self.best_f)
        if self.callback is not None:
            self.callback(self.nfev, self.best_f)
        return f

    def coarse(self, Z: np.ndarray) -> np.ndarray:
        """Values of a cheaper approximation of the objective (the coarse seam) at
        free-variable points ``Z (k, dim)``; each counts one evaluation, none becomes the
        best point. Without a coarse function this is the objective itself."""
        if self.coarse_fn is None:
            return self(Z)
        Z = np.atleast_2d(np.asarray(Z, dtype=float))
        if self.left <= 0:
            raise BudgetExhausted
        Z = np.clip(Z[: self.left], self.lo, self.hi)
        f = np.asarray(self.coarse_fn(self.full(Z)), dtype=float)
        self.nfev += len(Z)
        self.history.nfev.append(self.nfev)
        self.history.best.append(self.best_f)
        if self.callback is not None:
            self.callback(self.nfev, self.best_f)
        return f

    def uniform(self, rng: np.random.Generator, k: int) -> np.ndarray:
        """``k`` points uniform in the free box."""
        return self.lo + (self.hi - self.lo) * rng.random((k, self.dim))

    def result(self, method: str, seed: int, nit: int, message: str) -> OptimizeResult:
        x = self.full(self.best_x)[0] if self.best_x is not None else self.lower_all.copy()
        return OptimizeResult(
            x=x,
            fun=self.best_f,
            nfev=self.nfev,
            nit=nit,
            seed=seed,
            message=message,
            method=method,
            history=self.history,
            success=self.best_x is not None,
        )


class Optimizer:
    """Base class: hyper-parameters are explicit keywords stored unchanged."""

    name = "optimizer"

    #: evaluations a run gets when the user names no budget
    default_budget = 25_000

    def minimize(
        self,
        fn: BatchFunction,
        lower,
        upper,
        budget: int,
        seed: int,
        callback=None,
        coarse: BatchFunction | None = None,
    ) -> OptimizeResult:
        """Minimise ``fn`` (a batch function ``(k, d) → (k,)``) over the box ``[lower, upper]``.

        ``coarse``, if given, is a cheaper approximation of ``fn`` that methods may use
        to search before they evaluate ``fn`` (the placement problem on a few seam points).
        """
        obj = Objective(fn, lower, upper, budget, callback, coarse)
        rng = np.random.default_rng(seed)
        nit = 0
        message = "budget exhausted"
        try:
            nit = self._run(obj, rng)
            message = "converged"
        except BudgetExhausted:
            nit = len(obj.history.nfev)
        return obj.result(self.name, seed, nit, message)

    def _run(self, obj: Objective, rng: np.random.Generator) -> int:
        raise NotImplementedError

    def settings(self) -> dict:
        return {k: v for k, v in vars(self).items() if not k.startswith("_")}
