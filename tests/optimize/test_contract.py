"""The optimizer contract, as properties over random problems, for every method × seeds.

Budget, fixed variables, bounds and reproducibility hold whatever the dimension, the fixed
mask and the budget (hypothesis); results say why they stopped and whether they are
feasible; ``make(method, result.settings)`` rebuilds the run exactly.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from weldplace.optimize import METHODS, make
from weldplace.optimize.base import BUDGET, DONE, STAGNATION, TOLERANCE, Objective
from weldplace.optimize.baselines import DEState
from weldplace.optimize.cmaes_batch import mirror
from weldplace.optimize.pso import Swarm

SEEDS = (0, 1, 2)


@st.composite
def problems(draw):
    """A shifted sphere over a random box with a random fixed mask (≥ 2 free variables:
    cma needs two) and a random budget."""
    d = draw(st.integers(2, 6))
    free = draw(st.lists(st.booleans(), min_size=d, max_size=d))
    assume_free = [True, True, *free[2:]]
    order = draw(st.permutations(range(d)))
    mask = np.array(assume_free)[list(order)]
    lo = np.array(draw(st.lists(st.floats(-10, 0), min_size=d, max_size=d)))
    width = np.array(draw(st.lists(st.floats(0.5, 10), min_size=d, max_size=d)))
    hi = np.where(mask, lo + width, lo)
    budget = draw(st.integers(1, 400))
    return lo, hi, budget


def shifted(lo, hi):
    centre = lo + 0.3 * (hi - lo)
    return lambda X: np.sum((X - centre) ** 2, axis=1)


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("method", list(METHODS))
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(case=problems())
def test_contract(method, seed, case):
    lo, hi, budget = case
    f0 = shifted(lo, hi)
    seen = []

    def f(X):
        seen.append(X.copy())
        return f0(X)

    res = METHODS[method]().minimize(f, lo, hi, budget, seed)
    X = np.concatenate(seen)
    fixed = lo == hi
    assert len(X) == res.nfev <= budget  # the budget, never exceeded
    assert res.history.nfev[-1] == res.nfev
    assert np.all((X >= lo) & (X <= hi))  # the bounds, by the method's own rule
    assert np.all(X[:, fixed] == lo[fixed]) and np.all(res.x[fixed] == lo[fixed])
    assert res.fun == pytest.approx(f0(res.x[None])[0], rel=1e-12, abs=1e-300)
    assert res.fun == pytest.approx(min(f0(X)), rel=1e-12, abs=1e-300)
    assert res.stop and set(res.stop) <= {BUDGET, DONE, TOLERANCE}
    assert (BUDGET in res.stop) == (res.nfev == budget) or DONE in res.stop
    again = METHODS[method]().minimize(f0, lo, hi, budget, seed)  # reproducible
    assert again == res


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("method", list(METHODS))
def test_settings_round_trip(method, seed):
    lo, hi = -np.ones(3), 2 * np.ones(3)
    res = METHODS[method]().minimize(shifted(lo, hi), lo, hi, 700, seed)
    assert res.settings == METHODS[method]().settings()
    assert make(method, res.settings).minimize(shifted(lo, hi), lo, hi, 700, seed) == res


def test_objective_rejects_points_outside_the_bounds():
    obj = Objective(lambda X: np.zeros(len(X)), [0.0, 0.0], [1.0, 1.0], 10)
    with pytest.raises(ValueError, match="outside the bounds"):
        obj(np.array([[0.5, 1.0 + 1e-12]]))
    assert obj.nfev == 0
    obj(np.full((10, 2), 0.5))
    with pytest.raises(RuntimeError, match="budget"):
        obj(np.full((1, 2), 0.5))


# --- how each method keeps its points in the box ------------------------------------------


def test_pso_walls_absorb():
    """The PSO family's rule: a particle leaving the box lands on the wall, and that velocity
    component is zeroed; velocities are clamped to ±vmax_frac of the range."""
    s = Swarm(np.array([[0.9, 0.5], [0.1, 0.5]]))
    s.Pf = np.array([0.0, 1.0])  # particle 0 is the best
    s.P = np.array([[0.9, 0.5], [0.1, 0.5]])
    s.V = np.array([[5.0, 0.0], [-5.0, 0.0]])
    s.move(np.random.default_rng(0), np.zeros(2), np.ones(2), 1.0, 0.0, 0.0, 0.2)
    np.testing.assert_allclose(s.X, [[1.0, 0.5], [0.0, 0.5]])  # clamped step 0.2, then walls
    np.testing.assert_array_equal(s.V, [[0.0, 0.0], [0.0, 0.0]])


def test_de_redraws_trials_outside_the_box(monkeypatch):
    """DE's rule (SciPy's): a trial outside the unit box is drawn again uniformly in it."""
    obj = Objective(lambda X: np.sum(X, 1), [0.0, 0.0], [1.0, 1.0], 10**4)
    state = METHODS["de"]().start(obj, np.random.default_rng(0))
    assert isinstance(state, DEState)
    X = state.ask()
    state.tell(X, obj(X))
    n = state.solver.num_population_members
    monkeypatch.setattr(state.solver, "_mutate_many", lambda idx: np.full((n, 2), 1.5))
    X = state.ask()
    assert np.all((X >= 0) & (X < 1)) and len(np.unique(X[:, 0])) == n  # fresh, not walls


def test_cmaes_and_multistart_reach_an_optimum_on_the_wall():
    """Their rules (cma's boundary transformation; BatchCMA's mirror) keep every point inside
    and still reach a minimum at the wall."""
    lo, hi = np.zeros(3), np.ones(3)
    for method in ("cmaes", "multistart"):
        res = METHODS[method]().minimize(lambda X: np.sum(X, 1), lo, hi, 4500, 0)
        assert res.fun < 1e-3, method
    np.testing.assert_allclose(mirror(np.array([-0.25, 1.25, 2.5, 0.5])), [0.25, 0.75, 0.5, 0.5])


# --- honest results -------------------------------------------------------------------------


def test_de_stopped_by_the_budget_says_so():
    lo, hi = -np.ones(2), np.ones(2)
    res = METHODS["de"]().minimize(shifted(lo, hi), lo, hi, 600, 0)
    assert res.stop == {BUDGET: 600} and "budget" in res.message and "converged" not in res.message
    assert res.nit == 600 // 60 - 1  # generations after the initial population of 60


def test_de_converged_stops_by_tolerance():
    res = METHODS["de"]().minimize(lambda X: np.ones(len(X)), -np.ones(2), np.ones(2), 6000, 0)
    assert TOLERANCE in res.stop and res.nfev == 120 and res.nit == 1


@pytest.mark.parametrize("method, nit", [("pso", 9), ("ddpso", 9), ("random", 10)])
def test_nit_counts_the_methods_iterations(method, nit):
    lo, hi = -np.ones(2), np.ones(2)
    assert METHODS[method]().minimize(shifted(lo, hi), lo, hi, 500, 0).nit == nit


def test_feasibility_is_reported_not_assumed():
    lo, hi = -np.ones(2), np.ones(2)
    res = METHODS["pso"]().minimize(lambda X: 1.0 + np.sum(X**2, 1), lo, hi, 200, 0,
                                    feasible=lambda f: f <= 0.0)  # fmt: skip
    assert not res.feasible and not res.success and "no feasible point" in res.message
    res = METHODS["pso"]().minimize(lambda X: np.sum(X**2, 1) - 1.0, lo, hi, 200, 0,
                                    feasible=lambda f: f <= 0.0)  # fmt: skip
    assert res.feasible and res.success


def test_stagnation_and_done():
    lo, hi = -np.ones(2), np.ones(2)
    res = METHODS["pso"]().minimize(lambda X: np.zeros(len(X)), lo, hi, 10**4, 0, stall=5)
    assert res.stop == {STAGNATION: 5} and res.nfev == 6 * 50
    small = {"samples": 64, "starts": 4, "coarse_iters": 5, "polish_iters": 5}
    res = make("multistart", small).minimize(shifted(lo, hi), lo, hi, 10**5, 0)
    assert set(res.stop) == {DONE} and res.nfev < 10**5
    assert len(res.history.extra["restart_best"]) == METHODS["multistart"]().restarts
