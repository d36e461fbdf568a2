"""A whole part (issue #26): one placement for every seam, checked against the seams alone."""

import numpy as np
import pytest

from weldplace.objective.part import SUM, WEAKEST, PartProblem, combine_fitness, legs
from weldplace.objective.problem import DEVIATION, Problem
from weldplace.seams.builtin import straight
from weldplace.seams.seam import make_seam

#: placements around the straight seam's good region, feasible and not
RNG = np.random.default_rng(7)
P = np.array([1.6, 0.0, 0.3, 0.0, 0.0, 0.0]) + RNG.normal(0, [0.3, 0, 0.2, 20, 15, 15], (40, 6))


def _moved(seam, dx=0.0, dy=0.0, yaw_deg=0.0, name="moved"):
    """``seam`` rotated about z by ``yaw_deg`` and moved by (dx, dy): another panel edge."""
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    pts = seam.points @ R.T + [dx, dy, 0.0]
    return make_seam(name, pts, seam.normals @ R.T, seam.tangents @ R.T, 0.0, seam.fixture)


@pytest.fixture(scope="module")
def seams():
    a = straight(spacing=0.05, length=0.4)
    b = _moved(straight(spacing=0.05, length=0.2), dx=0.2, yaw_deg=90.0, name="side")
    c = _moved(a, dy=0.1, yaw_deg=180.0, name="back")
    return a, b, c


@pytest.fixture(scope="module")
def part(robot, seams):
    return PartProblem(tuple(Problem(robot, s) for s in seams), SUM, ("front", "side", "back"))


def test_one_seam_part_is_the_problem(robot, seams):
    p = Problem(robot, seams[0])
    np.testing.assert_array_equal(PartProblem((p,)).fitness(P), p.fitness(P))


def test_sum_and_feasibility_from_the_seams_alone(robot, part, seams):
    alone = [Problem(robot, s).evaluate(P, keep_points=False) for s in seams]
    f = part.fitness(P)
    every = np.all([e.feasible for e in alone], axis=0)
    assert every.any() and (~every).any()  # the batch holds both kinds
    np.testing.assert_array_equal(f <= 0, every)
    total = sum(e.S_P for e in alone)
    np.testing.assert_allclose(f[every], -total[every], rtol=1e-12)
    viol = sum(np.where(e.feasible, 0.0, e.violation) for e in alone)
    np.testing.assert_allclose(f[~every], 1.0 + viol[~every], rtol=1e-12)
    assert f[every].max() < f[~every].min()  # Deb: any feasible beats any infeasible
    ev = part.evaluate(P)
    np.testing.assert_array_equal(ev.feasible, every)
    np.testing.assert_allclose(ev.S_P_sum, total, rtol=1e-12)


def test_weakest_is_the_least_mean_S(robot, part, seams):
    alone = [Problem(robot, s).evaluate(P, keep_points=False) for s in seams]
    weak = PartProblem(part.problems, WEAKEST)
    f = weak.fitness(P)
    every = np.all([e.feasible for e in alone], axis=0)
    mean = np.array([e.S_P / s.n for e, s in zip(alone, seams, strict=True)])
    np.testing.assert_allclose(f[every], -mean.min(axis=0)[every], rtol=1e-12)
    ev = weak.evaluate(P)
    np.testing.assert_array_equal(ev.weakest[every], mean.argmin(axis=0)[every])


def test_deviation_is_the_largest_over_the_seams(robot, seams):
    probs = tuple(Problem(robot, s, objective=DEVIATION) for s in seams)
    alone = [p.evaluate(P, keep_points=False) for p in probs]
    f = PartProblem(probs).fitness(P)
    every = np.all([e.feasible for e in alone], axis=0)
    worst = np.max([e.max_lateral_deviation_mm for e in alone], axis=0)
    np.testing.assert_allclose(f[every], -1.0 / (1e-3 * worst[every]), rtol=1e-12)


def test_a_seam_infeasible_alone_makes_the_part_infeasible(robot, seams):
    far = _moved(seams[0], dx=3.0, name="far")  # 3 m further out: nowhere reachable
    part = PartProblem((Problem(robot, seams[0]), Problem(robot, far)))
    ok = Problem(robot, seams[0]).evaluate(P, keep_points=False).feasible
    assert ok.any()
    f = part.fitness(P)
    assert np.all(f > 1.0)
    v_far = Problem(robot, far).evaluate(P, keep_points=False).violation
    np.testing.assert_allclose(f[ok], 1.0 + v_far[ok], rtol=1e-12)


def test_combine_rule_by_hand():
    F = np.array([[-2.0, -2.0, 3.0], [-6.0, 1.5, 2.0]])  # two seams, three placements
    n = np.array([2, 3])
    np.testing.assert_allclose(combine_fitness(F, n, "stability", SUM), [-8.0, 1.5, 4.0])
    np.testing.assert_allclose(combine_fitness(F, n, "stability", WEAKEST), [-1.0, 1.5, 4.0])
    np.testing.assert_allclose(combine_fitness(F, n, DEVIATION, SUM), [-2.0, 1.5, 4.0])


def test_legs_split_at_corners():
    # an L: 5 points along x, then 4 along y (a 90° corner at point 5), then a 20° bend
    pts = [(x, 0, 0) for x in range(5)] + [(4, y, 0) for y in range(1, 5)]
    pts += [(4 + k * np.sin(np.radians(20)), 4 + k * np.cos(np.radians(20)), 0) for k in (1, 2)]
    n = len(pts)
    seam = make_seam("L", np.array(pts, float), np.tile([0, 0, 1.0], (n, 1)))
    assert legs(seam) == [(0, 4), (5, n - 1)]
    assert legs(seam, corner_deg=10.0) == [(0, 4), (5, 8), (9, n - 1)]
    assert legs(straight(spacing=0.05)) == [(0, 10)]
