"""The batched mass matrix against RTB-Python's ``inertia()`` and a plain per-link sum."""

import numpy as np
import pytest
import roboticstoolbox as rtb

from tests.helpers import random_q
from weldplace.errors import RobotFileError
from weldplace.robot.dynamics import link_inertials, mass_matrix
from weldplace.robot.model import parse_robot


def rtb_robot(robot):
    """The same MDH rows and link parameters as an RTB ``DHRobot`` (no motor inertia)."""
    links = [
        rtb.RevoluteMDH(
            d=robot.d[i], a=robot.a[i], alpha=robot.alpha[i], offset=robot.offset[i],
            m=j.mass, r=j.com, I=j.inertia, Jm=0.0, G=1.0, B=0.0, Tc=[0.0, 0.0],
        )
        for i, j in enumerate(robot.joints)
    ]  # fmt: skip
    return rtb.DHRobot(links)


def test_mass_matrix_equals_rtb_inertia(robot):
    q = random_q(robot, 50, seed=3)
    ours = mass_matrix(robot, q)
    ref = rtb_robot(robot)
    theirs = np.array([ref.inertia(x) for x in q])
    assert np.abs(ours - theirs).max() <= 1e-9 * np.abs(theirs).max()
    np.testing.assert_allclose(ours, theirs, rtol=1e-9, atol=1e-9 * np.abs(theirs).max())


def kinetic_energy_by_links(robot, q, qd):
    """½ Σ m |v_c|² + ½ ωᵀ I ω from finite-difference velocities of each link (one pose)."""
    mass, com, inertia = link_inertials(robot)
    h = 1e-6
    F0, F1 = robot.fkine_all(q - h * qd), robot.fkine_all(q + h * qd)
    F = robot.fkine_all(q)
    T = 0.0
    for i in range(6):
        c0 = F0[i, :3, :3] @ com[i] + F0[i, :3, 3]
        c1 = F1[i, :3, :3] @ com[i] + F1[i, :3, 3]
        v = (c1 - c0) / (2 * h)
        W = (F1[i, :3, :3] - F0[i, :3, :3]) / (2 * h) @ F[i, :3, :3].T  # skew(ω)
        w = np.array([W[2, 1], W[0, 2], W[1, 0]])
        Ib = F[i, :3, :3] @ inertia[i] @ F[i, :3, :3].T
        T += 0.5 * mass[i] * v @ v + 0.5 * w @ Ib @ w
    return T


def test_mass_matrix_gives_the_kinetic_energy(robot):
    rng = np.random.default_rng(5)
    q = random_q(robot, 4, seed=7)
    M = mass_matrix(robot, q)
    for k in range(len(q)):
        qd = rng.normal(size=6)
        T = kinetic_energy_by_links(robot, q[k], qd)
        assert 0.5 * qd @ M[k] @ qd == pytest.approx(T, rel=1e-7)


def test_batch_shapes_and_symmetry(robot):
    q = random_q(robot, 6, seed=1).reshape(2, 3, 6)
    M = mass_matrix(robot, q)
    assert M.shape == (2, 3, 6, 6)
    np.testing.assert_array_equal(M, np.swapaxes(M, -1, -2))
    np.testing.assert_allclose(M[1, 2], mass_matrix(robot, q[1, 2]), rtol=1e-13, atol=1e-10)
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_missing_inertia_names_joint_and_field(robot):
    from tests.robot.test_model import robot_text

    with pytest.raises(RobotFileError, match=r"joint 1\.mass \(link 1\): missing"):
        mass_matrix(parse_robot(robot_text()), np.zeros(6))
    text = robot_text().replace("offset = 0.0\n", "offset = 0.0\nmass = 5.0\n")
    with pytest.raises(RobotFileError, match=r"joint 1\.com \(link 1\): missing"):
        link_inertials(parse_robot(text))
