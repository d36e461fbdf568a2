"""Every field of the kernel's named output against the plain per-pose reference.

A new field of `layout.KernelOutput` fails `test_every_field_has_a_check` until it gets a
comparison here.
"""

import numpy as np
import pytest

from tests.objective.test_kernel import placements
from weldplace.geometry import wrap_angle
from weldplace.objective import kernel, layout
from weldplace.objective.problem import AUTO, Problem
from weldplace.objective.reference import reference_evaluate
from weldplace.seams.builtin import curved_panel

M = 16
#: 8 of the 16 placements (the reference costs seconds each): between them every failure
#: code, collisions, a partly and a wholly unreachable seam, configuration 6, cell violations
KEEP = [0, 2, 4, 6, 8, 12, 13, 15]


@pytest.fixture(scope="module")
def case(robot):
    # a spindle torque, so that the wrench's moment part is checked too (SPEC §9)
    problem = Problem(robot, curved_panel(spacing=0.04), configuration=AUTO, torque=150.0)
    X = np.ascontiguousarray(placements(problem, M, seed=3)[KEEP])
    out = layout.allocate(len(X), problem.seam.n, len(X))
    kernel.evaluate_batch(X, problem._input, out)
    # the rows kept still hold a collision, unreachable points and another configuration
    assert out.n_collide.any() and (out.code == 1).any() and (out.configuration != 0).any()
    return out, [reference_evaluate(problem, P) for P in X]


def close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-12)


def reach(r):
    return np.all(np.isfinite(r.q), axis=1)


CHECKS = {
    "S_P": lambda v, r: close(v, r.S_P),
    "n_fail": lambda v, r: v == r.ik_violations + r.jumps + r.collisions,
    "n_jump": lambda v, r: v == r.jumps,
    "n_collide": lambda v, r: v == r.collisions,
    "excess": lambda v, r: close(v, r.excess),
    "cell_violation": lambda v, r: close(v, r.cell_violation),
    "min_theta5": lambda v, r: close(np.rad2deg(v), r.min_theta5_deg),
    "configuration": lambda v, r: v == r.configuration,
    "max_lateral": lambda v, r: close(v, r.max_lateral),
    # equal up to whole turns (at q4 = ±180° either turn is the nearest to 0)
    "q": lambda v, r: close(wrap_angle(v[reach(r)] - r.q[reach(r)]), 0.0),
    "indices": lambda v, r: close(v[reach(r)], r.indices[reach(r)]),
    "code": lambda v, r: np.testing.assert_array_equal(v, r.reason),
    "joint": lambda v, r: np.testing.assert_array_equal(v, r.reason_joint),
    "amount": lambda v, r: close(v, r.reason_amount),
    "deviation": lambda v, r: close(v[reach(r)], r.deviation[reach(r)]),
}


def test_every_field_has_a_check():
    assert set(CHECKS) == set(layout.KernelOutput._fields)
    assert layout.INDEX_ROWS == ("L_e", "L_a2", "L_a3", "S", "theta5")


@pytest.mark.parametrize("field", layout.KernelOutput._fields)
def test_field_matches_reference(case, field):
    out, refs = case
    values = getattr(out, field)
    for i, ref in enumerate(refs):
        ok = CHECKS[field](values[i], ref)
        assert ok is None or ok, (field, i)


def test_pack_names_every_input(robot):
    problem = Problem(robot, curved_panel(spacing=0.04))
    inp = problem._input
    assert inp.seam.shape == (12, problem.seam.n)
    assert inp.L3 == pytest.approx(np.hypot(robot.a[3], robot.d[3]))
    np.testing.assert_array_equal(inp.inv_k, 1.0 / robot.stiffness)
    assert inp.cell_on and inp.has_box and not inp.has_base
    assert inp.deflect and inp.torque == 0.0


def test_deflection_switch_off_leaves_the_rest(robot):
    problem = Problem(robot, curved_panel(spacing=0.04))
    X = np.ascontiguousarray(placements(problem, 4, seed=5))
    on, off = layout.allocate(4, problem.seam.n, 4), layout.allocate(4, problem.seam.n, 4)
    kernel.evaluate_batch(X, problem._input, on)
    kernel.evaluate_batch(X, problem._input._replace(deflect=False), off)
    for name in layout.KernelOutput._fields:
        if name == "deviation":  # left unwritten
            continue
        if name == "max_lateral":
            assert np.all(np.isnan(off.max_lateral))
            continue
        np.testing.assert_array_equal(getattr(on, name), getattr(off, name), err_msg=name)
    assert np.isfinite(on.max_lateral).any()


def test_evaluate_without_deflection_gives_nan_deviations_and_the_rest_unchanged(robot):
    """`Problem.evaluate(deflection=False)`: the deviation fields NaN (the kernel leaves
    them unwritten; reading whatever memory held overflowed in NumPy), the rest equal."""
    problem = Problem(robot, curved_panel(spacing=0.04))
    X = placements(problem, 6, seed=7)
    on, off = problem.evaluate(X), problem.evaluate(X, deflection=False)
    for name in ("deviation_mm", "deviation_norm_mm", "tilt_error_deg"):
        assert np.all(np.isnan(getattr(off, name))), name
    np.testing.assert_array_equal(on.S_P, off.S_P)
    np.testing.assert_array_equal(on.S, off.S)
    assert np.isfinite(on.deviation_mm).any()
