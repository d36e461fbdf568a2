import math

import numpy as np
import pytest

from tests.helpers import random_q
from weldplace.geometry import inv_pose
from weldplace.stability.directions import BENCH_S, BENCH_TCP, PAPER_S, PAPER_TCP, feed_directions
from weldplace.stability.indices import (
    N_PER_UM,
    WeldForce,
    compliance,
    frame_indices,
    pose_indices,
    stiffness_ellipsoid,
)


@pytest.mark.parametrize("tcp, expected", [(PAPER_TCP, PAPER_S), (BENCH_TCP, BENCH_S)])
def test_direction_table_within_half_percent(robot, tcp, expected):
    results = feed_directions(robot, tcp)
    assert [r.feed for r in results] == ["+x", "-x", "+y", "-y"]
    for r in results:
        assert r.within_limits
        assert float(r.indices.S) == pytest.approx(expected[r.feed], rel=5e-3)


def test_paper_ordering_of_directions(robot):
    S = {r.feed: float(r.indices.S) for r in feed_directions(robot)}
    assert S["-x"] > S["-y"] > S["+y"] > S["+x"]  # Section 3.3 and the experiments


def test_directional_stiffness_from_fk_deflection(robot):
    """L_e = |F| / |Δp| where Δp comes from deflecting the joints and re-running FK."""
    force = WeldForce()
    for q in random_q(robot, 20, seed=20):
        F_b = robot.fkine(q)[:3, :3] @ force.tool_vector
        F_b *= 1e-3  # keep joint deflections tiny so FK is linear
        dq = (robot.jacob0(q)[:3].T @ F_b) / robot.stiffness  # Eq. 5-6
        dp = robot.fkine(q + dq)[:3, 3] - robot.fkine(q)[:3, 3]
        expected = np.linalg.norm(F_b) / np.linalg.norm(dp) / N_PER_UM
        assert float(pose_indices(robot, q, force).L_e) == pytest.approx(expected, rel=1e-5)


def test_force_arms_in_joint_frames(robot):
    """Eq. 15 literally: P and F expressed in joint frame i, |(P × F)_z| / |F_xy|."""
    q = random_q(robot, 30, seed=21)
    ind = pose_indices(robot, q)
    frames = robot.fkine_all(q)
    for n in range(len(q)):
        for i, got in ((1, ind.L_a2[n]), (2, ind.L_a3[n])):
            Ti = inv_pose(frames[n, i])
            P = (Ti @ frames[n, 6])[:3, 3]
            F = Ti[:3, :3] @ ind.F_b[n]
            assert got == pytest.approx(abs(np.cross(P, F)[2]) / math.hypot(F[0], F[1]), rel=1e-10)


def test_ellipsoid_bounds_directional_stiffness(robot):
    q = random_q(robot, 50, seed=22)
    ind = pose_indices(robot, q)
    C = compliance(robot.jacob0(q), robot.stiffness)
    axes, dirs = stiffness_ellipsoid(C)
    assert np.all(np.diff(axes, axis=-1) >= 0)  # ascending: weakest direction first
    assert np.all(ind.L_e >= axes[:, 0] * (1 - 1e-12))
    assert np.all(ind.L_e <= axes[:, 2] * (1 + 1e-12))
    # along each principal direction the directional stiffness is that semi-axis
    for k in range(3):
        F = dirs[..., k] * 1000.0
        Le = np.linalg.norm(F, axis=-1) / np.linalg.norm(np.einsum("nij,nj->ni", C, F), axis=-1)
        np.testing.assert_allclose(Le / N_PER_UM, axes[:, k], rtol=1e-9)


def test_joint6_leaves_indices_unchanged_for_a_fixed_base_force(robot):
    # The TCP lies on the joint-6 axis, so q6 changes neither C_e nor the lever arms;
    # it only turns the tool-frame force (which is how the four feed directions differ).
    q = random_q(robot, 20, seed=23)
    F_b = np.array([300.0, -1200.0, -4800.0])
    q2 = q.copy()
    q2[:, 5] += 1.234
    a = frame_indices(robot.fkine_all(q), robot.stiffness, F_b)
    b = frame_indices(robot.fkine_all(q2), robot.stiffness, F_b)
    np.testing.assert_allclose(b.S, a.S, rtol=1e-12)
    np.testing.assert_allclose(b.L_a, a.L_a, rtol=1e-12)
    # while with the force fixed in the tool frame S does change
    assert not np.allclose(pose_indices(robot, q).S, pose_indices(robot, q2).S, rtol=1e-3)


def test_wrist_flip_leaves_indices_unchanged(robot):
    T = robot.fkine(random_q(robot, 100, seed=24))
    sol = robot.ikine_a(T)
    ok = sol.reachable[:, 0]
    noflip = pose_indices(robot, sol.q[ok, 0])
    flip = pose_indices(robot, sol.q[ok, 1])
    np.testing.assert_allclose(flip.S, noflip.S, rtol=1e-10)
    np.testing.assert_allclose(flip.L_e, noflip.L_e, rtol=1e-10)


def test_stiffness_scaling(robot):
    q = random_q(robot, 20, seed=25)
    base = pose_indices(robot, q)
    stiff = pose_indices(robot.with_stiffness(robot.stiffness * 3.0), q)
    np.testing.assert_allclose(stiff.L_e, 3.0 * base.L_e, rtol=1e-12)
    np.testing.assert_allclose(stiff.L_a, base.L_a, rtol=1e-12)
    np.testing.assert_allclose(stiff.S, 3.0 * base.S, rtol=1e-12)


def test_force_magnitude_does_not_matter(robot):
    q = random_q(robot, 20, seed=26)
    a = pose_indices(robot, q, WeldForce(4842.58, 899.80, 1350.87))
    b = pose_indices(robot, q, WeldForce(2 * 4842.58, 2 * 899.80, 2 * 1350.87))
    np.testing.assert_allclose(b.S, a.S, rtol=1e-12)


def test_tilt_changes_the_pose(robot):
    flat = feed_directions(robot, tilt=0.0)[0]
    tilted = feed_directions(robot, tilt=math.radians(2.0))[0]
    assert float(tilted.indices.S) != pytest.approx(float(flat.indices.S), rel=1e-4)
    T = robot.fkine(tilted.q)
    # spindle top leans toward the feed (+x): the tool axis z gets a -x component
    assert T[0, 2] == pytest.approx(-math.sin(math.radians(2.0)), abs=1e-12)
