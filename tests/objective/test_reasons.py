"""Why a placement fails, point by point, and the elbow rule on a real placement."""

import math

import numpy as np
import pytest

from weldplace.cell.placement import placement_pose
from weldplace.objective.codes import Failure
from weldplace.objective.problem import Problem
from weldplace.objective.report import point_failures
from weldplace.robot.ik import wrist_centre
from weldplace.seams.builtin import curved_panel

#: the placement of issue #9: its wrist centre passes over joint 2 along the seam
CROSSING = np.array([1.758, 0.0, 0.771, -28.987, -33.607, 19.857])


@pytest.fixture(scope="module")
def problem(robot):
    return Problem(robot, curved_panel())


def test_wrist_over_joint_2_stays_feasible(problem, robot):
    ev = problem.evaluate(CROSSING)
    assert ev.feasible[0] and ev.ik_violations[0] == 0 and ev.jumps[0] == 0
    # the wrist centre does cross over joint 2 (radial distance a1 = 0.5 m from joint 1)
    w = wrist_centre(robot, placement_pose(CROSSING) @ problem.seam.poses)
    radial = np.hypot(w[:, 0], w[:, 1]) - robot.a[1]
    assert radial.min() < 0.0 < radial.max()
    # and the elbow angle beta keeps its sign: the arm never stretches or folds
    psi = math.atan2(-robot.d[3], robot.a[3])
    beta = ev.q[0, :, 2] + robot.offset[2] + psi
    assert np.all(np.sin(beta) < 0)


def test_unreachable_points_say_by_how_much(problem, robot):
    P = np.array([5.0, 0.0, 0.5, 0.0, -40.0, 0.0])
    ev = problem.evaluate(P)
    assert np.all(ev.reason[0] == Failure.UNREACHABLE) and ev.ik_violations[0] == problem.n_points
    failures = point_failures(problem, P, ev)
    # independent: distance from joint 2 to the wrist centre minus the arm's full reach
    w = wrist_centre(robot, placement_pose(P) @ problem.seam.poses)
    th1 = np.arctan2(w[:, 1], w[:, 0])
    j2 = np.stack([robot.a[1] * np.cos(th1), robot.a[1] * np.sin(th1), 0 * th1 + robot.d[0]], 1)
    reach = robot.a[2] + math.hypot(robot.a[3], robot.d[3])
    expected = 1e3 * (np.linalg.norm(w - j2, axis=1) - reach)
    got = [f["by_mm"] for f in failures]
    np.testing.assert_allclose(got, expected, rtol=1e-9)
    assert all(f["reason"] == "unreachable" and "mm" in f["text"] for f in failures)


def test_limit_and_jump_reasons_name_the_joint(problem, robot):
    rng = np.random.default_rng(5)
    X = np.array([1.5, 0.0, 0.5, 0.0, -40.0, 0.0]) + rng.normal(
        0, [0.3, 0, 0.3, 60, 40, 40], (400, 6)
    )
    ev = problem.evaluate(X)
    seen = set()
    for k in range(len(X)):
        failures = point_failures(problem, X[k], ev, k)
        for i, f in enumerate(failures):
            code = ev.reason[k, i]
            if f is None:
                assert code == Failure.OK
                continue
            seen.add(f["reason"])
            if code == Failure.LIMIT:
                j = f["joint"] - 1
                q = ev.q[k, i, j]  # the followed joint value, past its limit by by_deg
                lo, hi = robot.qlim[j]
                assert f["by_deg"] == pytest.approx(math.degrees(max(lo - q, q - hi)), rel=1e-9)
            elif code == Failure.JUMP:
                j = f["joint"] - 1
                prev = max(p for p in range(i) if ev.reason[k, p] != Failure.UNREACHABLE)
                step = abs(ev.q[k, i, j] - ev.q[k, prev, j])
                assert f["step_deg"] == pytest.approx(math.degrees(step), rel=1e-9)
                assert f["step_deg"] > problem.max_step_deg
    assert {"joint limit", "jump", "unreachable"} <= seen
    # a jump is never counted as an IK violation
    np.testing.assert_array_equal(ev.jumps, np.sum(ev.reason == Failure.JUMP, axis=1))
    np.testing.assert_array_equal(
        ev.ik_violations,
        np.sum((ev.reason == Failure.UNREACHABLE) | (ev.reason == Failure.LIMIT), axis=1),
    )


def test_cell_reason_gives_depth(robot):
    problem = Problem(robot, curved_panel())
    P = np.array([1.6, 0.0, -0.5, 0.0, 0.0, 0.0])  # the whole seam sits below the floor
    ev = problem.evaluate(P)
    failures = point_failures(problem, P, ev)
    for i, f in enumerate(failures):
        if f is not None and f["reason"] == "cell":
            assert f["depth_mm"] == pytest.approx(1e3 * (0.5 - problem.seam.points[i, 2]))
    assert sum(f is not None and f["reason"] == "cell" for f in failures) > 10
