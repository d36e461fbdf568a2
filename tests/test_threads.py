"""The one thread rule for kernel calls (`weldplace.threads`)."""

import numba
import numpy as np
import pytest

from weldplace.objective.spec import ProblemSpec
from weldplace.threads import SMALL_WORK, kernel_threads, threads_for


def test_rule_small_calls_get_one_thread_large_ones_all():
    assert threads_for(0, 2) == threads_for(SMALL_WORK - 1, 2) == 1
    assert threads_for(SMALL_WORK, 2) == 2 and threads_for(10**9, 3) == 3
    assert threads_for(10**9, 1) == 1  # never more than the caller allows
    with pytest.raises(ValueError):
        threads_for(-1)


def test_context_manager_sets_and_restores():
    before = numba.get_num_threads()
    with kernel_threads(SMALL_WORK - 1) as n:
        assert n == numba.get_num_threads() == 1
    assert numba.get_num_threads() == before
    with pytest.raises(ValueError), kernel_threads(1):
        raise ValueError
    assert numba.get_num_threads() == before


def test_results_do_not_depend_on_the_threads(monkeypatch):
    """The rule changes only speed: a batch on one thread equals it on all, bit for bit."""
    problem = ProblemSpec(spacing_mm=40.0).build()
    rng = np.random.default_rng(3)
    P = problem.bounds.lo + (problem.bounds.hi - problem.bounds.lo) * rng.random((1000, 6))
    all_threads = problem.evaluate(P)
    monkeypatch.setattr("weldplace.threads.SMALL_WORK", 10**12)  # every call on one thread
    one = problem.evaluate(P)
    for name in ("S_P", "violation", "q", "reason", "reason_amount"):
        a, b = getattr(all_threads, name), getattr(one, name)
        assert np.array_equal(a, b, equal_nan=True), name


def test_the_tolerance_box_check_follows_the_rule(monkeypatch):
    """The box's check (`robust.robust_violation`, compiled and parallel) runs on the
    threads the rule gives its placements × seam points: one for a single placement, all
    for a large batch; and the fitness does not depend on them."""
    import weldplace.objective.problem as problem_module

    problem = ProblemSpec(spacing_mm=40.0).build()
    rng = np.random.default_rng(4)
    P = problem.bounds.lo + (problem.bounds.hi - problem.bounds.lo) * rng.random((400, 6))
    feasible = P[problem.evaluate(P).feasible]
    assert problem.robust and len(feasible) >= 2
    big = np.repeat(feasible, SMALL_WORK // (len(feasible) * problem.seam.n) + 1, axis=0)
    seen = []
    check = problem_module.robust_violation

    def spy(prob, placements, ev):
        seen.append(numba.get_num_threads())
        return check(prob, placements, ev)

    monkeypatch.setattr(problem_module, "robust_violation", spy)
    problem.fitness(feasible[:1])
    all_threads = problem.fitness(big)
    assert seen == [1, numba.get_num_threads()]
    monkeypatch.setattr("weldplace.threads.SMALL_WORK", 10**12)  # every call on one thread
    assert np.array_equal(problem.fitness(big), all_threads)


def _blas_threads() -> set[int]:
    from threadpoolctl import threadpool_info

    return {p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"}


def test_searches_run_with_numpys_blas_on_one_thread():
    """`one_blas_thread` holds BLAS to one thread inside a search (every objective call of
    `Optimizer.minimize` sees it) and gives the setting back after."""
    from threadpoolctl import threadpool_limits

    from weldplace.optimize import make
    from weldplace.threads import one_blas_thread

    seen = []

    def fn(X):
        seen.append(_blas_threads())
        return np.sum((X - 0.3) ** 2, axis=1)

    with threadpool_limits(limits=2, user_api="blas"):  # as on a 2-core machine
        assert _blas_threads() == {2}
        with one_blas_thread():
            assert _blas_threads() == {1}
        assert _blas_threads() == {2}
        make("de").minimize(fn, np.zeros(3), np.ones(3), 200, 0)
        assert _blas_threads() == {2}
    assert seen and all(s == {1} for s in seen)
