"""Feasibility rules and Deb's scalarisation."""

from dataclasses import replace

import numpy as np
import pytest

from weldplace.cell.cell import NO_CELL
from weldplace.errors import InputError
from weldplace.objective.problem import AUTO, Problem
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.seams.builtin import curved_panel
from weldplace.seams.seam import make_seam

GOOD = np.array([1.8, 0.0, 0.3, 0.0, 0.0, 0.0])


@pytest.fixture(scope="module")
def problem(robot):
    return Problem(robot, curved_panel())


def test_known_placements(problem):
    ev = problem.evaluate(np.array([GOOD, [0.2, 0, 0, 0, 0, 0], [5.0, 0, 0.5, 0, 0, 0]]))
    assert ev.feasible.tolist() == [True, False, False]
    assert ev.S_P[0] == pytest.approx(76.894, abs=1e-3)
    # the fixture sits on the joint-1 axis (1.0), the seam segments add their own intrusion
    assert 1.0 < ev.cell_violation[1] == pytest.approx(1.0, abs=1e-3)
    assert ev.ik_violations[2] == problem.n_points  # 5 m away: nothing reachable


def test_deb_rules(problem, robot):
    rng = np.random.default_rng(3)
    X = GOOD + rng.normal(0, [0.4, 0.0, 0.3, 40, 30, 30], (300, 6))
    ev = problem.evaluate(X)
    f = ev.fitness
    assert ev.feasible.any() and (~ev.feasible).any()
    assert f[ev.feasible].max() < f[~ev.feasible].min()  # any feasible beats any infeasible
    np.testing.assert_allclose(f[ev.feasible], -ev.S_P[ev.feasible])
    np.testing.assert_allclose(f[~ev.feasible], 1.0 + ev.violation[~ev.feasible])
    assert np.all(ev.violation[~ev.feasible] > 0)
    np.testing.assert_array_equal(problem.fitness(X), f)


def test_bare_problem_puts_part_into_the_robot(robot):
    """SPEC §5: without the cell, near-base placements are 'feasible' and score high."""
    P = np.array([0.36, 0.0, 0.0, 0.0, 0.0, 0.0])
    assert not Problem(robot, curved_panel()).evaluate(P).feasible[0]
    assert Problem(robot, curved_panel(), cell=NO_CELL).evaluate(P).cell_violation[0] == 0.0


def test_auto_picks_the_best_feasible_configuration(robot):
    seam = curved_panel(spacing=0.02)
    X = GOOD + np.random.default_rng(4).normal(0, [0.3, 0.2, 0.2, 60, 20, 20], (40, 6))
    auto = Problem(robot, seam, configuration=AUTO).evaluate(X)
    each = [Problem(robot, seam, configuration=c).evaluate(X) for c in CONFIGURATIONS]
    for i in range(len(X)):
        feasible = [e.S_P[i] for e in each if e.feasible[i]]
        assert auto.feasible[i] == bool(feasible)
        if feasible:
            assert auto.S_P[i] == pytest.approx(max(feasible), rel=1e-12)
            assert each[auto.configuration[i]].feasible[i]


def test_wrist_flip_changes_nothing_for_this_robot(robot):
    X = GOOD + np.random.default_rng(5).normal(0, [0.3, 0.1, 0.2, 30, 20, 20], (60, 6))
    a = Problem(robot, curved_panel(spacing=0.02), configuration="front/up/noflip").evaluate(X)
    b = Problem(robot, curved_panel(spacing=0.02), configuration="front/up/flip").evaluate(X)
    np.testing.assert_array_equal(a.feasible, b.feasible)
    np.testing.assert_allclose(a.S_P, b.S_P, rtol=1e-12)


def circle_seam(radius=0.1, n=73):
    t = np.linspace(0.0, 2.0 * np.pi, n)
    pts = np.stack([radius * np.cos(t), radius * np.sin(t), np.full_like(t, 0.25)], axis=1)
    tang = np.stack([-np.sin(t), np.cos(t), np.zeros_like(t)], axis=1)
    return make_seam("circle", pts, np.tile([0.0, 0.0, 1.0], (n, 1)), tang)


def test_joint6_followed_through_a_full_turn(robot):
    """A circular seam turns the tool once about its axis: q6 runs continuously over 360°,
    which the ±360° limit allows and a ±170° limit forbids."""
    P = np.array([1.8, 0.0, 0.3, 0.0, 0.0, 0.0])
    ev = Problem(robot, circle_seam()).evaluate(P)
    assert ev.feasible[0]
    q6 = ev.q[0, :, 5]
    assert np.max(np.abs(np.diff(q6))) < np.deg2rad(10)  # no 360° jump
    assert np.ptp(q6) == pytest.approx(2 * np.pi, abs=0.2)
    assert np.all(np.abs(q6) <= 2 * np.pi)
    qlim = robot.qlim.copy()
    qlim[5] = np.deg2rad([-170.0, 170.0])
    narrow = robot.from_mdh(
        robot.name, robot.alpha, robot.a, robot.d, robot.offset, robot.stiffness, qlim, robot.tool
    )
    ev2 = Problem(narrow, circle_seam()).evaluate(P)
    assert not ev2.feasible[0] and ev2.ik_violations[0] > 0


def test_bad_placement_input(problem):
    with pytest.raises(InputError, match="shape"):
        problem.evaluate(np.zeros((3, 5)))
    with pytest.raises(InputError, match="finite"):
        problem.evaluate([1.0, 0, np.nan, 0, 0, 0])


def test_the_coarse_problem_is_the_seam_thinned_without_the_neighbourhood_checks(problem):
    """`Problem.coarse`: ``count`` of the points, ends kept, the joint-step limit grown with
    the gap (capped at 120°), the check between the points and the tolerance box off; the
    same problem otherwise, so a coarse evaluation at the seam's own points is the full
    one's; a seam of ``count`` points or fewer is kept whole, its checks off as well."""
    assert problem.check_between
    c = problem.coarse(16)
    assert c.n_points == 16 and not c.check_between and not c.robust
    assert not replace(problem, tolerance=(2e-3, 0.2)).coarse(16).robust
    np.testing.assert_array_equal(c.seam.points[[0, -1]], problem.seam.points[[0, -1]])
    gap = (problem.n_points - 1) / 15
    assert c.max_step_deg == pytest.approx(min(problem.max_step_deg * gap, 120.0))
    whole = problem.coarse(problem.n_points)  # a short seam: whole, the checks off as well
    assert whole.seam is problem.seam and not whole.check_between and not whole.robust
    assert whole.max_step_deg == problem.max_step_deg
    full_no_between = type(problem)(problem.robot, c.seam, check_between=False,
                                    max_step_deg=c.max_step_deg)  # fmt: skip
    X = np.array([GOOD, [1.6, 0.0, 0.5, 5.0, -30.0, -20.0]])
    np.testing.assert_array_equal(c.fitness(X), full_no_between.fitness(X))
