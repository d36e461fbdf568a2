"""Plain helpers for the tests."""

import numpy as np


def random_q(robot, n, seed):
    """``n`` joint vectors drawn uniformly inside the joint limits [rad]."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
    return lo + (hi - lo) * rng.random((n, 6))


def rotation_error(Ra, Rb):
    """Frobenius norm of ``Ra − Rb`` (≈ √2 × the angle between them [rad] when small)."""
    return np.linalg.norm(np.asarray(Ra) - np.asarray(Rb), axis=(-2, -1))
