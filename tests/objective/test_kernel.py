"""The compiled objective against the plain per-pose reference (SPEC §5)."""

import math

import numpy as np
import pytest

from weldplace.cell.cell import NO_CELL, Cell
from weldplace.geometry import wrap_angle
from weldplace.objective.kernel import fast_atan2
from weldplace.objective.problem import AUTO, Problem
from weldplace.objective.reference import reference_evaluate
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.seams.builtin import curved_panel, saddle

NEAR = np.array([1.5, 0.0, 0.5, 0.0, -40.0, 0.0])


def placements(problem, n, seed):
    """Half near the feasible region, half anywhere in the paper's bounds (and beyond in y)."""
    rng = np.random.default_rng(seed)
    lo, hi = problem.bounds.lo, problem.bounds.hi
    X = lo + (hi - lo) * rng.random((n, 6))
    X[:, 1] = rng.uniform(-1.0, 1.0, n)
    X[: n // 2] = NEAR + rng.normal(0, [0.3, 0.2, 0.3, 40, 25, 25], (n // 2, 6))
    X[0] = NEAR
    return X


def assert_matches(problem, X):
    ev = problem.evaluate(X)
    for i, P in enumerate(X):
        ref = reference_evaluate(problem, P)
        assert ev.feasible[i] == ref.feasible, i
        assert ev.ik_violations[i] == ref.ik_violations, i
        assert ev.jumps[i] == ref.jumps, i
        assert ev.configuration[i] == ref.configuration, i
        assert ev.S_P[i] == pytest.approx(ref.S_P, rel=1e-9, abs=1e-12), i
        assert ev.cell_violation[i] == pytest.approx(ref.cell_violation, rel=1e-9, abs=1e-12)
        assert ev.violation[i] == pytest.approx(ref.violation, rel=1e-9, abs=1e-12), i
        np.testing.assert_array_equal(ev.point_ok[i], ref.point_ok)
        np.testing.assert_array_equal(ev.reason[i], ref.reason)
        np.testing.assert_array_equal(ev.reason_joint[i], ref.reason_joint)
        np.testing.assert_allclose(ev.reason_amount[i], ref.reason_amount, rtol=1e-9, atol=1e-12)
        ok = np.isfinite(ref.S)
        np.testing.assert_allclose(ev.S[i][ok], ref.S[ok], rtol=1e-9)
        reach = np.all(np.isfinite(ref.q), axis=1)
        # equal up to whole turns: at q4 = ±180° exactly either turn is the nearest to 0
        # (limit checks on the followed trajectory are compared through feasibility above)
        diff = wrap_angle(ev.q[i][reach] - ref.q[reach])
        np.testing.assert_allclose(diff, 0.0, rtol=0, atol=1e-9)
        if ref.feasible:  # the followed trajectory itself (no jumps, so no ±π ties)
            np.testing.assert_allclose(
                np.diff(ev.q[i][reach], axis=0), np.diff(ref.q[reach], axis=0), atol=1e-9
            )
        # deflection (SPEC §9): deviation [mm], tilt error [°], the largest lateral one
        dev = 1e3 * ref.deviation[reach]
        np.testing.assert_allclose(ev.deviation_mm[i][reach], dev[:, :3], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(ev.tilt_error_deg[i][reach], np.rad2deg(ref.deviation[reach, 4]),
                                   rtol=1e-9, atol=1e-12)  # fmt: skip
        if math.isfinite(ref.min_theta5_deg):
            assert ev.min_theta5_deg[i] == pytest.approx(ref.min_theta5_deg, abs=1e-9)
    return ev


@pytest.mark.parametrize("configuration", [*CONFIGURATIONS, AUTO])
@pytest.mark.parametrize("cell", [Cell(), NO_CELL], ids=["cell", "no-cell"])
def test_kernel_matches_reference(robot, configuration, cell):
    problem = Problem(robot, curved_panel(spacing=0.04), cell=cell, configuration=configuration)
    seed = CONFIGURATIONS.index(configuration) if configuration != AUTO else 8
    ev = assert_matches(problem, placements(problem, 16, seed))
    if configuration == "front/up/noflip":
        assert ev.feasible.any() and not ev.feasible.all()


def test_full_seam_and_a_non_planar_seam(robot):
    """The full 159-point seam at two of the six placements (one feasible, one not: the
    reference costs ~30 s of CPU a placement there), the 25-point saddle at all six."""
    for seam, rows in ((curved_panel(), [1, 2]), (saddle(spacing=0.02), slice(None))):
        problem = Problem(robot, seam, configuration=AUTO)
        ev = assert_matches(problem, placements(problem, 6, seed=42)[rows])
        assert ev.feasible.any() and not ev.feasible.all()


def test_fast_atan2_matches_libm():
    rng = np.random.default_rng(0)
    vals = np.concatenate(
        [
            rng.normal(size=20000) * 10.0 ** rng.integers(-8, 8, 20000),
            [0.0, -0.0, 1.0, -1.0, 2.41421356237309504880, 0.66, 1e300, -1e-300],
        ]
    )
    for y in vals[::97]:
        for x in vals[::89]:
            assert fast_atan2(y, x) == pytest.approx(math.atan2(y, x), rel=4e-16, abs=1e-300)
