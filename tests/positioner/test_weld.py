"""The coordinated weld on a small real case: the grid programme's optimum equals an
enumeration of every path over states evaluated by the plain reference; the refined path
keeps every rule."""

import itertools
import math
from dataclasses import replace

import numpy as np
import pytest

from weldplace.errors import RunError
from weldplace.objective.reference import reference_evaluate
from weldplace.objective.spec import ProblemSpec
from weldplace.positioner import ladder
from weldplace.positioner.model import load_positioner, parse_positioner
from weldplace.positioner.weld import Linkage, coordinated_weld, make_grid

#: near the static optimum of curved-panel on tilt-rotate, a little inside the cell
BASE = (1.6, 0.0, 0.7, -117.1)


@pytest.fixture(scope="module")
def small():
    problem = ProblemSpec().build()
    problem = replace(problem, seam=problem.seam.subsample(4))
    pos = load_positioner()
    pos = replace(pos, limits=np.radians([[30.0, 60.0], [100.0, 130.0]]))
    # feed fast enough that the speed window is one 15° grid step per axis between points
    return Linkage(problem, pos, BASE, feed_rate=0.15)


def test_grid_optimum_equals_enumeration_on_reference(small):
    grid = make_grid(small.positioner, 15.0, np.radians([45.0, 115.0]))
    assert grid.shape == (3, 3)
    states = grid.states
    windows = np.floor(small.step_limits / grid.step + 1e-9).astype(int)
    assert np.all(windows == 1)
    # the reference, state by state and point by point
    P = small.placements(states)
    n, G = small.n, len(states)
    S = np.full((n, G), -np.inf)
    Q = np.zeros((n, G, 6))
    for i, prob in enumerate(small.point_problems):
        for g in range(G):
            r = reference_evaluate(prob, P[g])
            Q[i, g] = r.q[0]
            if r.feasible:
                S[i, g] = r.S[0]
    assert np.isfinite(S).sum() > G  # the case is not empty
    step = math.radians(small.problem.max_step_deg)
    coords = np.array(list(np.ndindex(*grid.shape)))
    best, jump_cut = -np.inf, 0
    for path in itertools.product(range(G), repeat=n):
        total = sum(S[i, g] for i, g in enumerate(path))
        if not total > best:
            continue
        ok = True
        for i in range(1, n):
            a, b = path[i - 1], path[i]
            if np.any(np.abs(coords[b] - coords[a]) > 1):
                ok = False
                break
            d = np.abs((Q[i, b] - Q[i - 1, a] + np.pi) % (2 * np.pi) - np.pi)
            if np.any(d > step):
                ok, jump_cut = False, jump_cut + 1
                break
        if ok:
            best = total
    assert jump_cut > 0  # the joint-step rule binds on this case
    U, rep = grid.distinct()
    ev = small.evaluate_points(U)
    res = ladder.grid_dp(ev["S"], ev["q"], rep, grid.shape, windows, step)
    assert res.total == pytest.approx(best, rel=1e-9)


def test_refined_path_keeps_every_rule(small):
    c = coordinated_weld(small, 15.0, np.radians([45.0, 115.0]))
    assert c.S_P >= c.grid_S_P - 1e-9
    lo, hi = small.positioner.limits.T
    assert np.all(c.qp >= lo - 1e-12) and np.all(c.qp <= hi + 1e-12)
    assert np.all(np.abs(np.diff(c.qp, axis=0)) <= small.step_limits + 1e-9)
    assert np.all(np.abs(np.diff(c.q, axis=0)) <= math.radians(30.0) + 1e-12)
    P = small.placements(c.qp)
    for i, prob in enumerate(small.point_problems):
        r = reference_evaluate(prob, P[i])
        assert r.feasible
        assert r.S[0] == pytest.approx(c.S[i], rel=1e-9)


def test_unreachable_base_says_why_per_point(small):
    far = replace(small, base=(6.0, 0.0, 0.5, 0.0))
    with pytest.raises(RunError, match=r"no feasible coordinated weld: point 1: .*out of reach"):
        coordinated_weld(far, 15.0)


def test_speed_cut_path_names_the_point():
    """A positioner too slow to follow: the part can only be held, and holding fails."""
    problem = ProblemSpec().build()
    problem = replace(problem, seam=problem.seam.subsample(3))
    text = """
name = "slow"
[[axis]]
alpha = 0.0
a = 0.0
d = 0.0
limits = [-180.0, 180.0]
max_speed = 0.001
"""
    pos = parse_positioner(text)
    link = Linkage(problem, pos, (1.4, 0.0, 0.0, 0.0))
    with pytest.raises(RunError, match="no feasible coordinated weld: point"):
        coordinated_weld(link, 5.0)


def test_grid_merges_states_a_turn_apart(small):
    pos = load_positioner()
    grid = make_grid(pos, 90.0, np.zeros(2))
    assert grid.shape == (3, 9)
    U, rep = grid.distinct()
    assert len(U) == 3 * 4
    link = replace(small, positioner=pos)
    assert np.allclose(link.placements(grid.states), link.placements(U[rep]), atol=1e-9)


def test_linkage_needs_one_configuration(small):
    from weldplace.errors import InputError

    with pytest.raises(InputError, match="one configuration"):
        Linkage(replace(small.problem, configuration="auto"), small.positioner, BASE)


def test_cell_and_collision_read_apart():
    """A collision and a cell failure must not read alike in the no-path message."""
    from weldplace.objective.codes import Failure

    assert Failure.CELL != Failure.COLLISION
    assert "collision" in Failure.COLLISION.label and "cell" in Failure.CELL.label


def test_follow_path_is_the_kernels_check_in_its_dtypes():
    from weldplace.objective.codes import Failure
    from weldplace.objective.kernel import follow_path

    q = np.zeros((6, 6))
    q[:, 0] = np.linspace(0.0, 0.05, 6)
    q[3:, 1] = 1.0  # joint 2 jumps 1 rad at point 4
    q[:, 2] = 2 * np.pi + 0.01  # a whole turn off: followed back inside ±π
    qlim = np.tile([-3.0, 3.0], (6, 1))
    qlim[0] = [-1.0, 0.025]  # joint 1 leaves its limit from point 4
    path = follow_path(q, qlim, 0.1)
    assert path.code.dtype == np.int8 and path.joint.dtype == np.int16
    assert np.allclose(path.q[:, 2], 0.01)
    assert path.code.tolist() == [0, 0, 0, Failure.LIMIT, Failure.LIMIT, Failure.LIMIT]
    assert path.joint.tolist() == [-1, -1, -1, 0, 0, 0]
    q[:, 0] = 0.0
    path = follow_path(q, qlim, 0.1)
    assert path.code[3] == Failure.JUMP and path.joint[3] == 1
    assert path.amount[3] == pytest.approx(1.0)
