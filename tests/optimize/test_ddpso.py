"""DDPSO bookkeeping step by step on scripted objectives (Section 4.2.2, Figure 12)."""

import numpy as np
import pytest

from weldplace.errors import InputError
from weldplace.optimize.base import Objective
from weldplace.optimize.ddpso import DDPSO, DualSwarmState

N, DN, NMIN, TS = 20, 4, 8, 3


def step(state):
    """One ask → evaluate → tell, as `optimize.base.run` does it."""
    X = state.ask()
    state.tell(X, state.obj(X))


def make(fn_factory):
    opt = DDPSO(n_particles=N, T_s=TS, delta_n=DN, n_min=NMIN)
    holder = {}
    obj = Objective(lambda X: fn_factory(holder["state"], X), np.zeros(2), np.ones(2), 10**6)
    state = opt.start(obj, np.random.default_rng(0))
    assert isinstance(state, DualSwarmState)
    fn0 = obj.fn
    obj.fn = lambda X: np.zeros(len(X))  # the initial batch: give it a constant
    step(state)
    obj.fn = fn0
    holder["state"] = state
    return state


def sizes(state):
    return state.exploit.size, state.explore.size


def test_activation_reinit_and_n_min_with_a_flat_objective():
    state = make(lambda s, X: np.zeros(len(X)))  # nothing ever improves
    assert sizes(state) == (N, 0)
    for _ in range(TS - 1):
        step(state)
    assert sizes(state) == (N, 0)  # not yet stagnated for T_s
    step(state)
    assert sizes(state) == (N - DN, DN)  # P2 activated with ΔN taken from P1
    assert state.events[-1][1] == "activate"
    expected = DN
    for _ in range(6):
        for _ in range(TS + 1):  # the fresh explorer's first evaluation is its improvement
            step(state)
        # explorer not better (equal): re-initialised with ΔN more, P1 never below N_min
        expected = min(expected + DN, N - NMIN)
        assert sizes(state) == (N - expected, expected)
        assert state.events[-1][1] == f"reinit {expected}"
        assert sum(sizes(state)) == N
    assert state.exploit.size == NMIN


def test_explorer_particles_are_fresh_and_spread():
    state = make(lambda s, X: np.zeros(len(X)))
    for _ in range(TS):
        step(state)
    X = state.explore.X
    assert np.all(np.isinf(state.explore.Pf)) or state.explore.size == DN
    assert X.min(axis=0).max() < 0.5 and X.max(axis=0).min() > 0.5  # spread over the box


def test_swap_when_the_explorer_wins():
    def fn(state, X):
        k = state.exploit.size
        f = np.zeros(len(X))
        f[k:] = -1.0  # every explorer particle is better than anything P1 has
        return f

    state = make(fn)
    for _ in range(TS):
        step(state)
    assert sizes(state) == (N - DN, DN)
    old_explorer_best = None
    for _ in range(TS + 2):
        step(state)
        if state.events[-1][1] == "swap":
            break
        old_explorer_best = state.explore.best_f
    assert state.events[-1][1] == "swap"
    assert old_explorer_best == -1.0
    assert sizes(state) == (N, 0)  # P2 is the exploiter with all N particles, P1 empty
    assert state.exploit.best_f == -1.0


def test_worst_particles_leave_the_exploiter():
    state = make(lambda s, X: np.full(len(X), 1000.0))  # never better than a personal best
    state.exploit.Pf = np.arange(N, dtype=float)  # particle i has personal best i
    for _ in range(TS):
        step(state)
    assert sorted(state.exploit.Pf.tolist()) == list(range(N - DN))


@pytest.mark.parametrize("kw", [{"delta_n": 0}, {"delta_n": 50}, {"n_min": 45}, {"T_s": 0}])
def test_bad_settings(kw):
    with pytest.raises(InputError):
        DDPSO(**kw)
