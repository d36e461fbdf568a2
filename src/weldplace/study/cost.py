"""What a run will cost, said before it starts: an estimate from a short timing.

The objective's cost is nearly proportional to the placements evaluated times the seam
points (`Problem.fitness` evaluates a batch in one compiled call), so a run's time is
estimated as ``evaluations × seconds per evaluation``, the latter measured on the real
problem with random placements inside its bounds, in batches of the optimizer's size
(`time_evaluation`, ~0.1 s at most; with a tolerance box, feasible placements weigh half:
their box is checked), plus the
optimizer's own time per evaluation, from a pilot run on a function of no cost
(`method_seconds`, ~0.1 s). What the estimate leaves out: NSGA-II's bookkeeping (its
sorting grows with the square of a large population), the start of worker processes,
and a run that stops before its budget (multistart ends when every restart has
finished).

A run estimated past `CAP_S` is refused unless asked for explicitly (`check_cost`):
one rule for every command.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from weldplace.errors import InputError
from weldplace.objective.problem import Problem
from weldplace.optimize import make as make_optimizer
from weldplace.optimize.multistart import MIN_COARSE_BUDGET

#: runs estimated past this [s] are refused unless asked for explicitly (24 h)
CAP_S = 24 * 3600.0
#: runs estimated past this [s] are announced even where no one watches (stderr)
LONG_S = 60.0
#: share of a coarse-to-fine method's budget spent on the coarse seam (multistart: the
#: Sobol sample and the coarse CMA-ES phase take at most three quarters)
COARSE_SHARE = 0.75
#: seconds of timing per problem measured, and of the optimizer's pilot run, at most
TIMING_S = 0.1
#: batches timed, at least one and at most this many within `TIMING_S` (their median is
#: the rate: a few are enough for a pause of the process not to count)
TIMED_BATCHES = 12
#: share of a run's evaluations taken to lie where the placement is feasible (a search
#: converges there); with a tolerance box those cost more than random placements, which
#: are mostly infeasible and skip the box's check (pso on the default case at 20 mm: 48
#: against 22 µs a placement; estimated from random placements alone, its run took 2.1×
#: the estimate, quiet, and 4.6-7.6× under the test suite's load)
FEASIBLE_SHARE = 0.5
#: timings of the feasible batch, the median taken (a pause of the process is not its cost)
FEASIBLE_REPEATS = 3
#: most evaluations of the optimizer's pilot run (`method_seconds`)
PILOT_EVALS = 20_000


@dataclass(frozen=True)
class CostEstimate:
    """An estimated run: ``seconds`` in all, for ``evaluations`` placements at
    ``per_evaluation_s`` each on ``n_points`` seam points (the full seam), over ``jobs``
    parallel workers."""

    seconds: float
    evaluations: int
    per_evaluation_s: float
    n_points: int
    jobs: int = 1

    @property
    def long(self) -> bool:
        """Whether the run is long enough to announce wherever it runs (`LONG_S`)."""
        return self.seconds > LONG_S

    def text(self) -> str:
        """One line: ``about 3.2 h (1.2e+07 evaluations × 0.95 ms on 159 seam points)``."""
        jobs = f" over {self.jobs} workers" if self.jobs > 1 else ""
        return (
            f"about {duration(self.seconds)} ({self.evaluations:.3g} evaluations × "
            f"{1e3 * self.per_evaluation_s:.2g} ms on {self.n_points} seam points{jobs})"
        )


def duration(seconds: float) -> str:
    """``12 s``, ``4.5 min``, ``3.2 h``, ``12 days``, ``3.1e+04 years``."""
    s = float(seconds)
    units = (("years", 365.25 * 86400, 2), ("days", 86400, 2), ("h", 3600, 1), ("min", 60, 1))
    for unit, size, least in units:
        if s >= least * size:
            return f"{s / size:.2g} {unit}"
    return f"{s:.2g} s" if s < 10 else f"{s:.0f} s"


def time_evaluation(
    problem: Problem, seconds: float = TIMING_S, seed: int = 0, batch: int | None = None
) -> float:
    """Seconds per placement of ``problem.fitness``, measured on random placements inside
    the problem's bounds: one call to warm up, then batches of ``batch`` placements (the
    optimizer's own batch: small kernel calls cost more per placement), or of 8, 32, 128
    and 512 (the last repeated) where none is given, until ``seconds`` have passed or
    `TIMED_BATCHES` have been timed (one at least); the median over the batches (of 32 or
    more without ``batch``; of all, where the problem is so slow that none was reached),
    so that a pause of the process on a busy machine does not count as the kernel's. The
    warm-up's own time never counts: in a fresh process its call may load the compiled
    kernel (~0.5 s). With a tolerance box (``problem.robust``) the feasible placements met
    on the way are timed too, in a batch of the same size (the median of
    `FEASIBLE_REPEATS`), and weigh `FEASIBLE_SHARE`."""
    rng = np.random.default_rng(seed)
    lo, hi = problem.bounds.lo, problem.bounds.hi
    t0 = time.perf_counter()
    problem.fitness(lo + (hi - lo) * rng.random((1, 6)))
    rates = [(1, time.perf_counter() - t0)]
    sizes = iter((batch,) if batch else (8, 32, 128))
    last = batch or 512
    least = 1 if batch else 32
    feasible, counted = [], 0
    while len(rates) < 2 or (time.perf_counter() - t0 < seconds and counted < TIMED_BATCHES):
        m = next(sizes, last)
        P = lo + (hi - lo) * rng.random((m, 6))
        t = time.perf_counter()
        f = problem.fitness(P)
        rates.append((m, (time.perf_counter() - t) / m))
        feasible.append(P[np.asarray(f) <= 0.0])
        counted += m >= least
    timed = rates[1:]
    big = [r for m, r in timed if m >= least] or [r for _m, r in timed]
    rate = float(np.median(big))
    good = np.concatenate(feasible) if feasible else np.zeros((0, 6))
    if not getattr(problem, "robust", False) or len(good) == 0:
        return rate
    m = batch or 128
    P = good[np.arange(m) % len(good)]
    times = []
    for _ in range(FEASIBLE_REPEATS):
        t = time.perf_counter()
        problem.fitness(P)
        times.append((time.perf_counter() - t) / m)
    at_feasible = float(np.median(times))
    return (1.0 - FEASIBLE_SHARE) * rate + FEASIBLE_SHARE * max(at_feasible, rate)


class _Enough(Exception):
    """Ends a pilot run (`method_seconds`)."""


def method_seconds(
    method: str, settings: dict, budget: int, lo, hi, seconds: float = TIMING_S
) -> tuple[float, int]:
    """The optimizer's own seconds per evaluation (its bookkeeping, the kernel aside) and
    its typical batch (evaluations per objective call, the median): a pilot run of
    ``method`` on a smooth function of next to no cost over ``[lo, hi]``, at most
    `PILOT_EVALS` evaluations or ``seconds``. Small budgets cost the most per evaluation
    (a method's setup is spread over fewer), so the pilot errs high."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    span = np.where(hi > lo, hi - lo, 1.0)

    def smooth(X):
        return -np.exp(-np.sum(((X - lo) / span - 0.3) ** 2, axis=1))

    opt = make_optimizer(method, settings)
    marks: list[tuple[float, int]] = []  # (time, nfev) after each batch

    def enough(nfev, _best):
        marks.append((time.perf_counter(), nfev))
        if marks[-1][0] - marks[0][0] > seconds:
            raise _Enough

    coarse = smooth if getattr(opt, "coarse_points", None) else None
    t0 = time.perf_counter()
    try:
        opt.minimize(smooth, lo, hi, min(int(budget), PILOT_EVALS), 0, enough, coarse, _le0)
    except _Enough:
        pass
    if len(marks) < 2:  # one batch: its time, imports and set-up included
        n = max(marks[-1][1] if marks else 1, 1)
        return (time.perf_counter() - t0) / n, n
    # per batch from the first on (the imports and set-up before it are not the run's),
    # the median: a pause of the process on a busy machine is not the method's
    steps = [(tb - ta, nb - na) for (ta, na), (tb, nb) in pairwise(marks) if nb > na]
    if not steps:
        return 0.0, marks[-1][1]
    return float(np.median([t / n for t, n in steps])), int(np.median([n for _t, n in steps]))


def _le0(f: float) -> bool:
    return f <= 0.0


def evaluation_seconds(problem: Problem, method: str, budget: int, settings: dict) -> float:
    """Mean seconds per evaluation of ``method`` on ``problem``: the kernel's on the full
    seam at the method's own batch size, or for a coarse-to-fine method
    (``coarse_points``) `COARSE_SHARE` of them on the coarse seam, plus the optimizer's
    own (`method_seconds`)."""
    lo, hi = problem.bounds.lo, problem.bounds.hi
    own, batch = method_seconds(method, settings, budget, lo, hi)
    full = time_evaluation(problem, batch=batch)
    points = getattr(make_optimizer(method, settings), "coarse_points", None)
    if not points or points >= problem.n_points or budget < MIN_COARSE_BUDGET:
        return own + full
    coarse = time_evaluation(problem.coarse(points), batch=batch)
    return own + COARSE_SHARE * coarse + (1.0 - COARSE_SHARE) * full


def estimate_run(
    problem: Problem, method: str, budget: int | None, settings: dict | None = None
) -> CostEstimate:
    """One optimisation (`study.run.optimize_placement`) of ``budget`` evaluations (None:
    the method's default)."""
    settings = settings or {}
    if budget is None:
        budget = make_optimizer(method, settings).default_budget
    per = evaluation_seconds(problem, method, budget, settings)
    return CostEstimate(budget * per, int(budget), per, problem.n_points)


def estimate_study(
    problem: Problem,
    methods,
    runs: int,
    budget: int,
    jobs: int = 1,
    settings: dict | None = None,
) -> CostEstimate:
    """``runs`` runs of each of ``methods`` at ``budget`` evaluations, shared by ``jobs``
    workers (`study.study.run_study`; runs already done in a resumed study count too)."""
    settings = settings or {}
    total, evals = 0.0, 0
    for m in methods:
        total += runs * budget * evaluation_seconds(problem, m, budget, settings.get(m, {}))
        evals += runs * budget
    workers = max(1, min(int(jobs), runs * len(methods)))
    per = total / evals
    return CostEstimate(total / workers, evals, per, problem.n_points, workers)


def estimate_pareto(
    problem: Problem, pop_size: int, generations: int, samples: int, extremes: bool
) -> CostEstimate:
    """`study.pareto.pareto_front`: the random samples, NSGA-II's ``pop_size`` ×
    ``generations`` (and its first population), with ``extremes`` two multistart runs."""
    per = time_evaluation(problem)
    evals = samples + pop_size * (generations + 1)
    seconds = evals * per
    if extremes:
        run = estimate_run(problem, "multistart", None)
        seconds += 2 * run.seconds
        evals += 2 * run.evaluations
    return CostEstimate(seconds, evals, seconds / evals, problem.n_points)


def check_cost(
    estimate: CostEstimate, options: str, override: str, allowed: bool, cap_s: float | None = None
) -> None:
    """Refuse a run estimated past ``cap_s`` (None: `CAP_S`) unless ``allowed``: an
    `InputError` naming ``options`` (what sets the run's size) and ``override`` (what
    allows it)."""
    cap_s = CAP_S if cap_s is None else cap_s
    if allowed or not estimate.seconds > cap_s or not math.isfinite(cap_s):
        return
    raise InputError(
        f"{options}: the run is estimated at {estimate.text()}, past the {duration(cap_s)} "
        "limit; nothing was run",
        f"ask for less, or pass {override} to run it anyway",
    )
