"""The compiled natural frequencies (`robot.eigen`) against scipy and the numpy path."""

import dataclasses

import numpy as np
import pytest
import scipy.linalg

from weldplace.robot import eigen
from weldplace.robot.dynamics import link_inertials, mass_matrix
from weldplace.robot.model import load_robot
from weldplace.robot.modes import frequency_margins, margin, natural_frequencies, natural_modes


def _spd(rng, n, spread):
    """A random SPD matrix with eigenvalues over ``spread`` decades."""
    Q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return (Q * 10.0 ** rng.uniform(0, spread, n)) @ Q.T


def test_generalized_eigenvalues_match_scipy_on_random_spd_pairs():
    rng = np.random.default_rng(0)
    K = np.array([_spd(rng, 6, 4) for _ in range(200)])
    M = np.array([_spd(rng, 6, 3) for _ in range(200)])
    w = eigen.generalized_eigvalsh(K, M)
    for i in range(len(K)):
        ref = scipy.linalg.eigh(K[i], M[i], eigvals_only=True)
        np.testing.assert_allclose(w[i], ref, rtol=1e-9, atol=0)


def test_not_positive_definite_gives_nan():
    M = np.eye(6)[None].copy()
    M[0, 5, 5] = -1.0
    assert np.isnan(eigen.generalized_eigvalsh(np.eye(6)[None], M)).all()


def _args(robot):
    mass, com, inertia = link_inertials(robot)
    return (
        np.ascontiguousarray(robot.base, dtype=float),
        np.ascontiguousarray([j.origin for j in robot.joints], dtype=float),
        np.ascontiguousarray([j.axis for j in robot.joints], dtype=float),
        mass,
        com,
        np.linalg.cholesky(inertia),
    )


def _tilted(robot, rng):
    """The robot with joint axes off z (not MDH): the general-axis path."""
    joints = []
    for j in robot.joints:
        axis = np.array([0.0, 0.0, 1.0]) + rng.normal(0, 0.3, 3)
        joints.append(dataclasses.replace(j, axis=axis / np.linalg.norm(axis)))
    return dataclasses.replace(robot, joints=tuple(joints))


@pytest.mark.parametrize("tilt", [False, True], ids=["mdh", "general-axes"])
def test_mass_matrix_matches_numpy(tilt):
    rng = np.random.default_rng(1)
    robot = load_robot()
    robot = _tilted(robot, rng) if tilt else robot
    assert robot.has_mdh != tilt
    q = rng.uniform(-np.pi, np.pi, (50, 6))
    M = eigen.mass_matrices(q, *_args(robot))
    ref = mass_matrix(robot, q)
    scale = np.abs(ref).max(axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(M / scale, ref / scale, rtol=0, atol=1e-12)


def test_frequencies_at_real_poses_match_scipy_and_numpy():
    robot = load_robot()
    rng = np.random.default_rng(2)
    lim = np.array([j.limits for j in robot.joints])
    q = lim[:, 0] + (lim[:, 1] - lim[:, 0]) * rng.random((300, 6))
    f = natural_frequencies(robot, q.reshape(30, 10, 6)).reshape(300, 3)
    f_np, _ = natural_modes(robot, q)
    np.testing.assert_allclose(f, f_np, rtol=1e-9, atol=0)
    M = mass_matrix(robot, q)
    for i in range(0, 300, 10):
        w2 = scipy.linalg.eigh(np.diag(robot.stiffness), M[i], eigvals_only=True)[:3]
        np.testing.assert_allclose(f[i], np.sqrt(w2) / (2 * np.pi), rtol=1e-9, atol=0)
    q[5, 2] = np.nan
    assert np.isnan(natural_frequencies(robot, q)[5]).all()
    assert np.isfinite(natural_frequencies(robot, q)[6]).all()


def test_tridiagonal_sturm_counts_match_scipy():
    """The certificate's pieces: the Householder tridiagonal keeps the eigenvalues (to
    1e-12 of the largest), and the Sturm count below σ is the number of them below σ."""
    rng = np.random.default_rng(5)
    for _ in range(100):
        A = _spd(rng, 6, 4)
        ref = np.linalg.eigvalsh(A)
        d, e = np.empty(6), np.empty(5)
        eigen._tridiagonalize(A.copy(), d, e, np.empty(6), np.empty(6))
        T = np.diag(d) + np.diag(e, 1) + np.diag(e, -1)
        np.testing.assert_allclose(np.linalg.eigvalsh(T), ref, rtol=0, atol=1e-12 * ref[-1])
        for sigma in np.concatenate([ref * (1 - 1e-6), ref * (1 + 1e-6), [0.0, 2 * ref[-1]]]):
            assert eigen._count_below(d, e, sigma, 1e-290) == np.sum(ref < sigma)


@pytest.mark.parametrize("rpm, least", [(2200, 40.0), (2200, 10.0), (800, 25.0), (3000, 150.0)])
def test_certified_margins_are_the_plain_ones(rpm, least):
    """`modes.frequency_margins` against `margin` of `natural_frequencies`: the same value
    bit for bit where it solves, +inf only where the plain margin is at least ``least``,
    and the same points below any ``least`` taken at (and next to) a point's own margin,
    where the certificate must not decide. Both paths taken."""
    robot = load_robot()
    q = np.random.default_rng(6).uniform(-2.0, 2.0, (3000, 6))
    q[7] = np.nan
    ref = margin(natural_frequencies(robot, q), rpm)[0]
    got = frequency_margins(robot, q, rpm, least)
    certified = np.isinf(got)
    assert 0 < certified.sum() < len(q) - 10
    assert np.array_equal(got[~certified], ref[~certified], equal_nan=True)
    assert np.all(ref[certified] >= least) and np.isnan(got[7])
    for edge in ref[np.isfinite(ref)][:10]:
        for at in (edge, np.nextafter(edge, 0.0), np.nextafter(edge, np.inf)):
            assert np.array_equal(frequency_margins(robot, q, rpm, at) < at, ref < at), at


def test_the_resonance_constraint_is_unchanged_by_the_certificate():
    """`frequency_violation` (count and graded shortfall per placement) equals the plain
    computation from `natural_frequencies` and `margin`, bit for bit."""
    from weldplace.objective.resonance import frequency_violation

    robot = load_robot()
    q = np.random.default_rng(7).uniform(-2.0, 2.0, (40, 30, 6))
    check = np.arange(40) % 3 != 0
    count, short = frequency_violation(robot, q, check, 2200.0, 40.0)
    pct = margin(natural_frequencies(robot, q), 2200.0)[0]
    bad = (pct < 40.0) & check[:, None]
    assert 0 < bad.sum() < 30 * check.sum()  # points below the margin and above it
    np.testing.assert_array_equal(count, bad.sum(axis=1))
    np.testing.assert_array_equal(short, np.where(bad, (40.0 - pct) / 40.0, 0.0).sum(axis=1))
