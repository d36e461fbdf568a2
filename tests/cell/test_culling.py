"""Obstacles out of reach are culled before the kernel (issue #28) and change nothing."""

import numpy as np
import pytest

from tests.helpers import random_q
from weldplace.cell.obstacles import Box, Cylinder, capsule_reach
from weldplace.objective.spec import ProblemSpec
from weldplace.robot.model import load_robot


def test_capsule_reach_holds_every_capsule():
    robot = load_robot("fsw-heavy")
    reach = capsule_reach(robot.base, [j.origin for j in robot.joints], robot.tool, robot.capsules)
    F = robot.fkine_all(random_q(robot, 2000, 5))  # (m, 7, 4, 4): frames 1-6, TCP
    far = 0.0
    for cap in robot.capsules:
        T = F[:, int(cap[0]) - 1]
        for p in (cap[1:4], cap[4:7]):
            far = max(far, float(np.max(np.linalg.norm(T[:, :3, :3] @ p + T[:, :3, 3], axis=1))))
    far += float(np.max(robot.capsules[:, 7]))
    assert far <= reach and far > 0.6 * reach  # a bound (the triangle inequality)


NEAR = (
    Box("column", (0.4, 0.6, 2.0), (1.6, 0.7, 1.0), 30.0),
    Box("shelf", (0.3, 0.3, 0.3), (0.2, -1.2, 1.8), 10.0),  # where the arm swings
    Cylinder("post", 0.2, 1.2, (1.9, -0.2), 0.1),
    Cylinder("pole", 0.1, 3.0, (-0.3, 1.4), 0.0),
)


def _far(n: int):
    """``n`` small boxes and cylinders on a ring 12-14 m out, beyond anything's reach."""
    rng = np.random.default_rng(1)
    out = []
    for i in range(n):
        a, r, z = rng.uniform(0, 2 * np.pi), rng.uniform(12.0, 14.0), rng.uniform(0, 2)
        c = (r * np.cos(a), r * np.sin(a))
        if i % 3:
            out.append(Box(f"far-{i}", (0.2, 0.3, 0.4), (*c, z), rng.uniform(-90, 90)))
        else:
            out.append(Cylinder(f"far-{i}", 0.1, 1.0, c, z))
    return tuple(out)


@pytest.fixture(scope="module")
def problems():
    spec = ProblemSpec(spacing_mm=40.0, obstacles=NEAR[:2] + _far(60) + NEAR[2:])
    culled, full = spec.build(), spec.build()
    object.__setattr__(full, "_culled", None)  # every obstacle to the kernel
    return culled, full


def test_far_obstacles_culled_near_kept(problems):
    culled, _ = problems
    assert culled._culled is not None
    kept = culled._culled[0]
    assert len(kept.boxes) + len(kept.cyls) == len(NEAR)
    names = [o.name for o in culled.cell.obstacles]
    assert sorted(names[i] for i in culled._culled[1]) == sorted(o.name for o in NEAR)
    assert len(culled.cell.obstacles) == 64  # the problem itself keeps them all


def test_culling_changes_no_feasibility_or_reason(problems):
    """Random placements in the bounds and beyond them (where the full set is used):
    feasibility, S_P, cell intrusion and every point's reason, joint/target and amount
    equal with and without culling; obstacle collisions occur and name the same one."""
    culled, full = problems
    rng = np.random.default_rng(7)
    lo, hi = culled.bounds.lo, culled.bounds.hi
    P = lo + (hi - lo) * rng.random((1500, 6))
    out = P[:100].copy()
    out[:, 0] += 3.5  # x beyond the bounds
    for X in (P, out):
        a, b = culled.evaluate(X), full.evaluate(X)
        for field in ("feasible", "S_P", "cell_violation", "violation", "reason", "reason_joint"):
            np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)
        np.testing.assert_array_equal(a.reason_amount, b.reason_amount)
    ev = culled.evaluate(P)
    hit = (ev.reason == 4) & (ev.reason_joint // 8 >= 2)  # COLLISION with an obstacle
    assert hit.sum() > 0
    assert (ev.cell_violation > 1e-6).sum() > 0  # fixture or seam in an obstacle


def test_no_culling_without_far_obstacles():
    assert ProblemSpec(spacing_mm=40.0, obstacles=NEAR).build()._culled is None
    assert ProblemSpec(spacing_mm=40.0).build()._culled is None
