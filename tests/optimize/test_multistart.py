"""The default method's parts: batched CMA-ES, distinct starts, agreement, coarse budget."""

import numpy as np
import pytest

from weldplace.optimize.base import Objective
from weldplace.optimize.cmaes_batch import BatchCMA, mirror
from weldplace.optimize.multistart import Multistart, agreement, meeting_root, pick_distinct

A = np.array([0.6, -0.5, 0.4, -0.6, 0.5])
B = np.array([-0.7, 0.6, -0.5, 0.55, -0.6])


def two_basins(X):
    """A broad basin at A (value 1) and a small one at B (value 0, radius ~0.3 where it
    wins): a single population tends to settle at A."""
    return np.minimum(1.0 + 0.5 * np.sum((X - A) ** 2, 1), 11.0 * np.sum((X - B) ** 2, 1))


def test_mirror_stays_in_the_box():
    X = np.random.default_rng(0).normal(0.5, 3.0, (1000, 4))
    Y = mirror(X)
    assert np.all((Y >= 0) & (Y <= 1))
    inside = np.all((X >= 0) & (X <= 1), axis=1)
    np.testing.assert_array_equal(Y[inside], X[inside])
    np.testing.assert_allclose(mirror(np.array([[1.2, -0.3, 2.5]])), [[0.8, 0.3, 0.5]])


def test_batch_cma_converges_on_rotated_ellipsoids():
    rng = np.random.default_rng(1)
    d = 5
    Q, _ = np.linalg.qr(rng.normal(size=(d, d)))
    H = Q @ np.diag(10.0 ** np.linspace(0, 3, d)) @ Q.T
    targets = np.array([[0.3] * d, [0.7] * d, [0.5, 0.2, 0.8, 0.4, 0.6]])

    es = BatchCMA(np.full((3, d), 0.5), 0.2, popsize=10, tolx=1e-10, tolfun=0.0)
    for _ in range(600):
        if not es.active.any():
            break
        X = es.ask(rng)
        diff = X - targets[es.active][:, None, :]
        es.tell(X, np.einsum("kli,ij,klj->kl", diff, H, diff))
    np.testing.assert_allclose(es.best_x, targets, atol=1e-5)
    assert es.evals == 10 * 3 * es.nit or not es.active.all()


def test_pick_distinct_keeps_distance_and_order():
    U = np.random.default_rng(2).random((500, 3))
    f = np.sum(U**2, axis=1)
    P = U[pick_distinct(U, f, 10, 0.2)]
    assert len(P) == 10
    np.testing.assert_array_equal(P[0], U[np.argmin(f)])
    dist = np.linalg.norm(P[:, None] - P[None], axis=-1)[np.triu_indices(10, 1)] / np.sqrt(3)
    assert dist.min() >= 0.2
    assert len(pick_distinct(U[:3], f[:3], 10, 0.2)) == 3  # topped up, never more than exist


def test_agreement_counts_restarts_within_a_tenth_of_a_percent():
    assert agreement([-100.0, -99.95, -99.0, -100.0]) == (3, 4)
    assert agreement([-100.0]) == (1, 1)
    assert agreement([2.0, 3.0]) == (1, 2)  # infeasible bests compare by violation


def test_finds_the_small_basin_and_says_how_sure():
    lo, hi = -np.ones(5), np.ones(5)
    hits = 0
    for seed in range(5):
        res = Multistart(restarts=4).minimize(two_basins, lo, hi, 60_000, seed)
        hits += res.fun < 1e-6
        assert len(res.history.extra["restart_best"]) == 4
    assert hits == 5


def test_coarse_evaluations_count_but_never_become_the_best():
    calls = {"fine": 0, "coarse": 0}

    def fine(X):
        calls["fine"] += len(X)
        return np.sum(X**2, 1)

    def coarse(X):  # a biased approximation: its minimum is elsewhere
        calls["coarse"] += len(X)
        return np.sum((X - 0.1) ** 2, 1) - 1.0

    res = Multistart(restarts=4).minimize(fine, -np.ones(3), np.ones(3), 20_000, 0, coarse=coarse)
    assert calls["coarse"] > 0 and calls["fine"] > 0
    assert res.nfev == calls["fine"] + calls["coarse"] <= 20_000
    assert res.fun == pytest.approx(float(fine(res.x[None])[0]))
    assert res.fun < 1e-8  # the polish on the fine function corrects the coarse bias


def test_objective_coarse_respects_the_budget():
    obj = Objective(lambda X: np.zeros(len(X)), [0, 0], [1, 1], 5, coarse=lambda X: np.ones(len(X)))
    assert len(obj.coarse(np.zeros((8, 2)))) == 5 and obj.nfev == 5 and obj.best_x is None


def test_niching_stops_the_worse_of_two_searches_in_one_basin_of_one_group():
    """Two instances started close together on one bowl meet; with ``niche`` the worse one
    stops, its twin in another group (another restart) does not; without, none stops."""
    rng = np.random.default_rng(3)
    starts = np.array([[0.50, 0.50], [0.52, 0.50], [0.50, 0.50], [0.52, 0.50]])
    groups = np.array([0, 0, 1, 2])

    def bowl(X):
        return np.sum((X - 0.3) ** 2, axis=-1)

    def run(niche):
        es = BatchCMA(starts, 0.05, popsize=6, tolx=0.0, tolfun=0.0, niche=niche, groups=groups)
        for _ in range(3):
            X = es.ask(rng)
            es.tell(X, bowl(X))
        return es

    es = run(0.05)
    worse = int(np.argmax(es.best_f[:2]))
    assert es.active.tolist() == [worse != 0, worse != 1, True, True]
    assert es.spent.tolist()[2:] == [18, 18] and es.spent[worse] < 18
    assert es.met[worse] == 1 - worse and (es.met[[1 - worse, 2, 3]] == -1).all()
    assert run(0.0).active.all()


def test_meeting_root_follows_the_chain():
    # 3 met 1, 1 met 0; 2 met none
    np.testing.assert_array_equal(meeting_root(np.array([-1, 0, -1, 1])), [0, 0, 2, 0])
