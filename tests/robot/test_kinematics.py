import numpy as np
import pytest

from tests.helpers import random_q, rotation_error


def test_home_pose_closed_form(robot):
    # q = 0: upper arm vertical (offset 90°), forearm and tool horizontal along +x.
    T = robot.fkine(np.zeros(6))
    np.testing.assert_allclose(T[:3, 3], [0.5 + 1.2 + 1.11, 0.0, 1.05 + 1.3 + 0.15], atol=1e-12)
    np.testing.assert_allclose(T[:3, 2], [1.0, 0.0, 0.0], atol=1e-12)
    frames = robot.fkine_all(np.zeros(6))
    np.testing.assert_allclose(frames[1, :3, 3], [0.5, 0, 1.05], atol=1e-12)  # joint 2
    np.testing.assert_allclose(frames[2, :3, 3], [0.5, 0, 2.35], atol=1e-12)  # elbow
    np.testing.assert_allclose(frames[3, :3, 3], [1.7, 0, 2.5], atol=1e-12)  # wrist centre


def test_joint1_turns_the_arm_about_z(robot):
    T = robot.fkine(np.array([np.pi / 2, 0, 0, 0, 0, 0]))
    np.testing.assert_allclose(T[:3, 3], [0.0, 2.81, 2.5], atol=1e-12)


def test_fk_matches_robotics_toolbox(robot):
    rtb = pytest.importorskip("roboticstoolbox")
    from spatialmath import SE3

    links = [
        rtb.RevoluteMDH(d=robot.d[i], a=robot.a[i], alpha=robot.alpha[i], offset=robot.offset[i])
        for i in range(6)
    ]
    ref = rtb.DHRobot(links, tool=SE3(robot.tool, check=False))
    q = random_q(robot, 200, seed=1)
    ours = robot.fkine(q)
    for qi, Ti in zip(q, ours, strict=True):
        np.testing.assert_allclose(Ti, ref.fkine(qi).A, atol=1e-12)
        np.testing.assert_allclose(robot.jacob0(qi), ref.jacob0(qi), atol=1e-12)


def test_batched_shapes(robot):
    q = random_q(robot, 12, seed=2).reshape(3, 4, 6)
    assert robot.fkine(q).shape == (3, 4, 4, 4)
    assert robot.jacob0(q).shape == (3, 4, 6, 6)
    np.testing.assert_allclose(robot.fkine(q)[1, 2], robot.fkine(q[1, 2]), atol=0)


def test_jacobian_matches_central_differences(robot):
    h = 1e-6
    for q in random_q(robot, 50, seed=3):
        J = robot.jacob0(q)
        T = robot.fkine(q)
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            Tp, Tm = robot.fkine(q + dq), robot.fkine(q - dq)
            dp = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
            dR = (Tp[:3, :3] - Tm[:3, :3]) / (2 * h) @ T[:3, :3].T  # = skew(omega)
            omega = np.array([dR[2, 1], dR[0, 2], dR[1, 0]])
            np.testing.assert_allclose(J[:3, i], dp, atol=1e-8)
            np.testing.assert_allclose(J[3:, i], omega, atol=1e-8)


def test_rotations_are_orthonormal(robot):
    R = robot.fkine(random_q(robot, 100, seed=4))[:, :3, :3]
    np.testing.assert_allclose(
        R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    assert np.all(rotation_error(R, R) < 1e-7)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
