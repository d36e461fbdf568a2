"""Every method on functions with known optima, the budget, seeds and fixed variables."""

import numpy as np
import pytest

from weldplace.optimize import METHODS

SHIFT = np.array([0.3, -0.2, 0.1, 0.25, -0.15])


def sphere(X):
    return np.sum((X - SHIFT) ** 2, axis=1)


def rastrigin(X):
    Z = X - SHIFT[: X.shape[1]]
    return 10 * Z.shape[1] + np.sum(Z**2 - 10 * np.cos(2 * np.pi * Z), axis=1)


def constrained(X):
    """min (x−1)² + (y−1)² subject to x + y ≤ 1, Deb-scalarised like the placement problem:
    optimum (0.5, 0.5) with value 0.5 on the boundary."""
    f = (X[:, 0] - 1) ** 2 + (X[:, 1] - 1) ** 2
    g = X[:, 0] + X[:, 1] - 1.0
    return np.where(g <= 0, f, 10.0 + g)


ALL = list(METHODS)


@pytest.mark.parametrize("method", ALL)
def test_sphere(method):
    lo, hi = -np.ones(5), np.ones(5)
    res = METHODS[method]().minimize(sphere, lo, hi, 6000, seed=1)
    tol = 0.2 if method == "random" else 1e-3
    assert res.fun < tol
    assert res.nfev <= 6000
    assert sphere(res.x[None])[0] == pytest.approx(res.fun)


@pytest.mark.parametrize("method", ["multistart", "ddpso", "spso2011", "cmaes", "de"])
def test_shifted_rastrigin_2d(method):
    lo, hi = -5.12 * np.ones(2), 5.12 * np.ones(2)
    best = min(METHODS[method]().minimize(rastrigin, lo, hi, 8000, seed=s).fun for s in range(3))
    assert best < 1e-2  # the global minimum 0 at SHIFT, among ~100 local minima


@pytest.mark.parametrize("method", ALL)
def test_constrained_toy(method):
    lo, hi = np.zeros(2), 2 * np.ones(2)
    res = METHODS[method]().minimize(constrained, lo, hi, 5000, seed=2)
    assert res.x[0] + res.x[1] <= 1.0 + 1e-12  # feasible
    assert res.fun == pytest.approx(0.5, abs=0.05 if method == "random" else 5e-3)


@pytest.mark.parametrize("method", ALL)
@pytest.mark.parametrize("budget", [1, 37, 999])
def test_never_exceeds_budget(method, budget):
    calls = []

    def f(X):
        calls.append(len(X))
        return sphere(X)

    res = METHODS[method]().minimize(f, -np.ones(5), np.ones(5), budget, seed=0)
    assert sum(calls) == res.nfev <= budget
    assert res.history.nfev[-1] == res.nfev


@pytest.mark.parametrize("method", ALL)
def test_seed_reproduces_exactly(method):
    a = METHODS[method]().minimize(rastrigin, -5 * np.ones(3), 5 * np.ones(3), 2000, seed=7)
    b = METHODS[method]().minimize(rastrigin, -5 * np.ones(3), 5 * np.ones(3), 2000, seed=7)
    c = METHODS[method]().minimize(rastrigin, -5 * np.ones(3), 5 * np.ones(3), 2000, seed=8)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.fun == b.fun and a.history.best == b.history.best
    assert not np.array_equal(a.x, c.x)


@pytest.mark.parametrize("method", ALL)
def test_fixed_variables_stay_fixed(method):
    lo = np.array([-1.0, 0.25, -1.0, -1.0, 0.0])
    hi = np.array([1.0, 0.25, 1.0, 1.0, 0.0])
    seen = []

    def f(X):
        seen.append(X.copy())
        return sphere(X)

    res = METHODS[method]().minimize(f, lo, hi, 500, seed=0)
    X = np.concatenate(seen)
    assert np.all(X[:, 1] == 0.25) and np.all(X[:, 4] == 0.0)
    assert np.all((X >= lo) & (X <= hi))
    assert res.x[1] == 0.25


def test_history_is_monotone():
    res = METHODS["ddpso"]().minimize(rastrigin, -5 * np.ones(3), 5 * np.ones(3), 3000, seed=0)
    assert np.all(np.diff(res.history.best) <= 0)
    assert len(res.history.extra["exploit_size"]) == len(res.history.nfev)
