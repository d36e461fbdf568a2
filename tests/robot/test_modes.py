"""Natural frequencies against SciPy's generalised eigensolver; margins and safe bands."""

import numpy as np
import pytest
import scipy.linalg

from tests.helpers import random_q
from weldplace.robot.dynamics import mass_matrix
from weldplace.robot.modes import (
    margin,
    moving_joints,
    natural_modes,
    safe_rpm_bands,
)


def test_frequencies_and_shapes_solve_the_eigenproblem(robot):
    q = random_q(robot, 20, seed=11)
    f, shapes = natural_modes(robot, q)
    K = np.diag(robot.stiffness)
    for k in range(len(q)):
        M = mass_matrix(robot, q[k])
        w2 = scipy.linalg.eigh(K, M, eigvals_only=True)
        np.testing.assert_allclose(f[k], np.sqrt(w2[:3]) / (2 * np.pi), rtol=1e-9)
        for m in range(3):
            v = shapes[k, :, m]
            np.testing.assert_allclose(K @ v, (2 * np.pi * f[k, m]) ** 2 * M @ v, rtol=1e-7,
                                       atol=1e-7 * np.abs(K @ v).max())  # fmt: skip
            assert np.abs(v).max() == pytest.approx(1.0) and v[np.abs(v).argmax()] > 0
    assert np.all(np.diff(f, axis=-1) >= 0)


def test_unreachable_points_give_nan(robot):
    q = random_q(robot, 3, seed=2)
    q[1, 2] = np.nan
    f, shapes = natural_modes(robot, q)
    assert np.isnan(f[1]).all() and np.isfinite(f[[0, 2]]).all()
    assert np.isnan(shapes[1]).all()


def test_one_joint_mode_moves_that_joint():
    assert moving_joints(np.array([0.0, 0.1, 1.0, 0.5, 0.0, -0.2])) == [3, 4]


def test_margin_picks_the_nearest_harmonic():
    f = np.array([[10.0, 30.0, 80.0]])
    pct, mode, k = margin(f, rpm=900.0)  # 15 Hz: harmonic 2 is 30 Hz → margin 0
    assert pct[0] == pytest.approx(0.0) and mode[0] == 1 and k[0] == 2
    pct, mode, k = margin(np.array([10.0, 100.0, 200.0]), rpm=660.0)  # 11, 22, ... Hz
    assert pct == pytest.approx(10.0) and mode == 0 and k == 1


def test_safe_bands_by_hand():
    bands = safe_rpm_bands(np.array([10.0, 30.0]), 10.0, (500.0, 3000.0))
    # 10 Hz forbids (540, 660)/k; 30 Hz forbids (1620, 1980)/k
    expected = [[500, 540], [660, 810], [990, 1620], [1980, 3000]]
    np.testing.assert_allclose(bands, expected)
    for lo, hi in bands:  # every speed inside a band keeps the margin
        for rpm in np.linspace(lo, hi, 7):
            assert margin(np.array([10.0, 30.0]), rpm)[0] >= 10.0 - 1e-9
    assert safe_rpm_bands(np.array([np.nan, 0.2]), 10.0) == [[500.0, 3000.0]]
    assert safe_rpm_bands(np.linspace(1, 60, 400), 10.0) == []
