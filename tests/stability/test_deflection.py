"""TCP deflection under the welding wrench (SPEC §9) against independent checks."""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from tests.helpers import random_q
from weldplace.objective.problem import Problem
from weldplace.seams.builtin import curved_panel
from weldplace.stability.deflection import pose_deflection
from weldplace.stability.directions import PAPER_TCP, feed_directions
from weldplace.stability.indices import PAPER_FORCE, WeldForce, pose_indices

#: a feasible placement of the default case near its optimum (S_P ≈ 530.7)
FEASIBLE = np.array([1.54, 0.0, 0.56, 0.0, -35.7, -18.2])


def test_norm_is_force_over_directional_stiffness(robot):
    """Without torque, |Δp| = |F| / L_e exactly (L_e in N/µm → N/m)."""
    q = random_q(robot, 200, seed=1)
    d = pose_deflection(robot, q, PAPER_FORCE)
    L_e = pose_indices(robot, q, PAPER_FORCE).L_e * 1e6
    F = np.linalg.norm(PAPER_FORCE.tool_vector)
    np.testing.assert_allclose(d.norm, F / L_e, rtol=1e-10)
    np.testing.assert_allclose(np.linalg.norm(d.tool, axis=-1), d.norm, rtol=1e-12)


def test_kernel_norm_is_force_over_its_own_L_e(robot):
    problem = Problem(robot, curved_panel())
    ev = problem.evaluate(FEASIBLE)
    assert ev.feasible[0]
    F = np.linalg.norm(PAPER_FORCE.tool_vector)
    np.testing.assert_allclose(ev.deviation_norm_mm[0], 1e3 * F / (1e6 * ev.L_e[0]), rtol=1e-10)
    lateral = np.abs(ev.deviation_mm[0, :, 1])
    assert ev.max_lateral_deviation_mm[0] == pytest.approx(lateral.max(), rel=1e-12)


def _twist(Ta, Tb):
    """``Ta ⊖ Tb``: position difference and rotation vector of ``Ra Rbᵀ`` (independent: scipy)."""
    dp = Ta[..., :3, 3] - Tb[..., :3, 3]
    dR = Ta[..., :3, :3] @ np.swapaxes(Tb[..., :3, :3], -1, -2)
    return dp, Rotation.from_matrix(dR.reshape(-1, 3, 3)).as_rotvec().reshape(dp.shape)


def test_linearisation_on_the_default_case(robot):
    """``fk(θ + Δθ)`` and ``T ⊕ Δx`` agree within 1 % of |Δp| at every seam point."""
    problem = Problem(robot, curved_panel())
    ev = problem.evaluate(FEASIBLE)
    q = ev.q[0]
    d = pose_deflection(robot, q, problem.force)
    dp, dphi = _twist(robot.fkine(q + d.dtheta), robot.fkine(q))
    err = np.linalg.norm(dp - d.dx[:, :3], axis=-1)
    assert np.all(err <= 0.01 * d.norm), (err / d.norm).max()
    np.testing.assert_allclose(dphi, d.dx[:, 3:], atol=0.01 * np.abs(d.dx[:, 3:]).max())
    # and the kernel's numbers are the reference's
    np.testing.assert_allclose(ev.deviation_mm[0], 1e3 * d.tool, rtol=1e-9)
    np.testing.assert_allclose(ev.tilt_error_deg[0], np.rad2deg(d.tilt), rtol=1e-9)


@pytest.mark.parametrize("torque", [0.0, 250.0])
def test_against_virtual_work_and_small_force_fk(robot, torque):
    """Joint torques τ_i = ∂(W · x)/∂θ_i by central differences of FK (virtual work), Δθ = τ/K,
    then the FK of the deflected joints under a small force: the linear deflection."""
    q = random_q(robot, 5, seed=7)
    force = WeldForce(F_d=3000.0, F_r=700.0, F_l=-900.0)
    d = pose_deflection(robot, q, force, torque)
    T0 = robot.fkine(q)
    F_b = T0[:, :3, :3] @ force.tool_vector
    M_b = torque * T0[:, :3, 2]
    h = 1e-6
    tau = np.empty((len(q), 6))
    for i in range(6):
        e = np.zeros(6)
        e[i] = h
        dp_p, dr_p = _twist(robot.fkine(q + e), T0)
        dp_m, dr_m = _twist(robot.fkine(q - e), T0)
        tau[:, i] = (np.sum(F_b * (dp_p - dp_m), -1) + np.sum(M_b * (dr_p - dr_m), -1)) / (2 * h)
    np.testing.assert_allclose(d.dtheta, tau / robot.stiffness, rtol=1e-6, atol=1e-14)
    eps = 1e-3  # the small force: ε W
    dp, dphi = _twist(robot.fkine(q + eps * d.dtheta), T0)
    np.testing.assert_allclose(dp / eps, d.dx[:, :3], rtol=1e-3, atol=1e-3 * d.norm.max())
    np.testing.assert_allclose(dphi / eps, d.dx[:, 3:], atol=1e-3 * np.abs(d.dx[:, 3:]).max())


def test_torque_only_turns_about_the_tool_axis_sign(robot):
    """A pure torque about the tool axis: the deflection reverses with its sign."""
    q = random_q(robot, 3, seed=11)
    zero = SimpleNamespace(tool_vector=np.zeros(3))  # WeldForce refuses a zero force
    a, b = pose_deflection(robot, q, zero, 100.0), pose_deflection(robot, q, zero, -100.0)
    np.testing.assert_allclose(a.dx, -b.dx, rtol=1e-12)
    assert np.all(a.norm > 0)


def test_bench_lateral_deviations_rank_as_the_paper_measured(robot):
    """The paper's Section 2 measured about 7 mm (+x), 2 mm (−x), 5 mm (±y) of lateral seam
    deviation on the §3 bench; the model ranks them the same way, within a factor 1.5."""
    lateral = {}
    for r in feed_directions(robot, PAPER_TCP):
        lateral[r.feed] = abs(1e3 * float(pose_deflection(robot, r.q, PAPER_FORCE).tool[1]))
    assert lateral["+x"] > lateral["+y"] > lateral["-x"]
    assert lateral["-y"] > lateral["-x"]
    for feed, measured in {"+x": 7.0, "-x": 2.0, "+y": 5.0, "-y": 5.0}.items():
        assert measured / 1.5 < lateral[feed] < 1.5 * measured, (feed, lateral[feed])
