"""Arm and tool collision in the kernel, tied to the plain reference, and its reasons."""

import numpy as np
import pytest

from weldplace.cell.collision import FIXTURE, TARGET_STRIDE
from weldplace.cell.obstacles import Box, Cylinder
from weldplace.objective.codes import Failure
from weldplace.objective.reference import reference_evaluate
from weldplace.objective.report import point_failures
from weldplace.objective.spec import ProblemSpec

#: the best known placement of curved-panel (docs/best-known.md), rounded
BEST = np.array([1.519, 0.0, 0.5876, 6.643, -40.34, -23.41])
#: feasible under the old checks (IK, limits, continuity, floor, keep-out); its upper arm
#: (link 2) passes 25.6 mm into the fixture (found by random search, 200,000 placements)
REJECTED = np.array([1.6533, 0.0, 1.0471, 140.0293, -8.3902, 14.0715])
#: obstacles in the arm's way at the best placement: over the folded forearm, by the tool
OBSTACLES = (
    Cylinder("hook", 0.1, 0.3, (0.0, 0.0), 2.2),
    Box("lamp", (0.2, 0.3, 0.2), (1.3, 0.6, 1.7), 30.0),
)


def test_new_checks_reject_a_placement_the_old_ones_accepted():
    old = ProblemSpec(collision=False).build().evaluate(REJECTED)
    new = ProblemSpec().build().evaluate(REJECTED)
    assert old.feasible[0] and not new.feasible[0]
    assert new.collisions[0] > 0 and new.ik_violations[0] == 0 and new.jumps[0] == 0
    fails = [f for f in point_failures(ProblemSpec().build(), REJECTED, new) if f]
    assert {f["reason"] for f in fails} == {"collision"}
    worst = min(fails, key=lambda f: f["clearance_mm"])
    assert (worst["link"], worst["with"]) == (2, "fixture")
    assert worst["clearance_mm"] == pytest.approx(-25.63, abs=0.01)
    assert worst["text"].startswith("collision: link 2 with fixture, −25.6 mm")
    assert not ProblemSpec(cell=False).build().evaluate(REJECTED).collisions[0]  # --no-cell


@pytest.mark.parametrize(
    "P, obstacles",
    [(REJECTED, ()), (BEST, OBSTACLES), (np.array([1.25, 0, 1.62, 43.141, -3.724, -9.675]), ())],
)
def test_kernel_matches_reference(P, obstacles):
    """Codes, capsule/target and clearance (to 1e-9 m) per point, violation, feasibility."""
    problem = ProblemSpec(spacing_mm=40.0, obstacles=obstacles).build()
    ev = problem.evaluate(P)
    ref = reference_evaluate(problem, P)
    hit = ref.reason == Failure.COLLISION
    assert hit.any()
    np.testing.assert_array_equal(ev.reason[0], ref.reason)
    np.testing.assert_array_equal(ev.reason_joint[0][hit], ref.reason_joint[hit])
    np.testing.assert_allclose(ev.reason_amount[0][hit], ref.reason_amount[hit], rtol=0, atol=1e-9)
    assert ev.collisions[0] == ref.collisions == hit.sum()
    assert ev.violation[0] == pytest.approx(ref.violation, rel=1e-9)
    assert bool(ev.feasible[0]) == ref.feasible
    if obstacles:
        targets = set(ref.reason_joint[hit] // TARGET_STRIDE)
        assert targets - {FIXTURE, 1}  # an obstacle is among the targets


def test_margin_is_a_setting():
    """The rejected placement clears everything by −25.6 mm at worst: with a margin of
    0 mm it still collides, and no point that is fine at 10 mm fails at 0 mm."""
    at10 = ProblemSpec().build().evaluate(REJECTED)
    at0 = ProblemSpec(collision_margin_mm=0.0).build().evaluate(REJECTED)
    big = ProblemSpec(collision_margin_mm=200.0).build().evaluate(REJECTED)
    assert 0 < at0.collisions[0] <= at10.collisions[0] < big.collisions[0]
    assert np.all((at0.reason[0] == Failure.OK) | (at10.reason[0] != Failure.OK))


def test_the_broad_phase_leaves_out_only_targets_out_of_reach():
    """`collision.near_targets` (once per placement, from the box that holds a capsule's
    ends along the seam): every capsule and target it calls not near clears by the cut at
    every point checked, by the plain reference (its own kinematics and distances); near
    and far pairs both occur, among them the fixture, an obstacle and the floor."""
    from weldplace.cell import collision
    from weldplace.objective.collision_reference import capsule_ends, segment_clearances
    from weldplace.objective.kernel import placement_rotation

    problem = ProblemSpec(spacing_mm=60.0, obstacles=OBSTACLES).build()
    inp = problem.kernel_input
    rng = np.random.default_rng(5)
    X = BEST + rng.normal(0.0, [0.15, 0.15, 0.15, 15.0, 15.0, 15.0], (12, 6))
    ev = problem.evaluate(X)
    boxes = [o.name for o in OBSTACLES if isinstance(o, Box)]  # the kernel's order
    names = ["fixture", *boxes, *[o.name for o in OBSTACLES if o.name not in boxes], "floor"]
    seen = set()
    for t in np.flatnonzero(~np.isnan(ev.q).any(axis=(1, 2))):
        R, tw = placement_rotation(X[t])
        q = np.ascontiguousarray(ev.q[t].T)
        ends, spheres, half, centre = collision.capsules_at(
            q, R, tw, inp.box, inp.spheres, inp.origins, inp.tool, inp.n_frames, inp.base,
            inp.caps,
        )  # fmt: skip
        ok = rng.random(q.shape[1]) < 0.8
        cut = rng.uniform(0.0, 0.3, inp.caps.shape[0])
        near = collision.near_targets(
            ends, ok, inp.caps, R, tw, half, centre, inp.has_box, inp.boxes, inp.cyls,
            spheres, cut,
        )  # fmt: skip
        assert np.array_equal(near[:, -1], near[:, :-1].any(axis=1))
        Tw = np.eye(4)
        Tw[:3, :3], Tw[:3, 3] = R, tw
        for i in np.flatnonzero(ok):
            for m, (_f, a, b, r) in enumerate(capsule_ends(problem.robot, ev.q[t, i])):
                cl = segment_clearances(a, b, r, Tw, problem.seam.fixture, OBSTACLES)
                for j, name in enumerate(names):
                    seen.add((name, bool(near[m, j])))
                    if not near[m, j]:
                        assert cl[name] >= cut[m] - 1e-9, (t, i, m, name)
    assert seen == {(name, v) for name in names for v in (True, False)}
