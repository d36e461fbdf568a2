"""Joint-space mass matrix ``M(q)`` of a rigid-link serial robot, batched over poses.

``M = Σ_i m_i Jv_iᵀ Jv_i + Jω_iᵀ (R_i I_i R_iᵀ) Jω_i`` (the Jacobian sum over links): ``Jv_i``
is the Jacobian of link i's centre of mass, ``Jω_i`` its angular-velocity Jacobian (the
axes of joints 1…i), ``I_i`` its inertia about the centre of mass in its joint frame. Motor
and gear inertias are neglected. The tests tie it to RTB-Python's ``inertia()``.
"""

from __future__ import annotations

import numpy as np

from weldplace.errors import RobotFileError
from weldplace.robot.model import Robot


def link_inertials(robot: Robot) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(mass (6,) [kg], com (6, 3) [m], inertia (6, 3, 3) [kg·m²])`` of the links.

    Raises
    ------
    RobotFileError
        Naming the first joint whose link lacks a mass, centre of mass or inertia.
    """
    for i, j in enumerate(robot.joints, start=1):
        for key in ("mass", "com", "inertia"):
            if getattr(j, key) is None:
                raise RobotFileError(
                    f"{robot.source or robot.name}: joint {i}.{key} (link {i}): missing; "
                    "natural frequencies need mass (kg), com and inertia for every link",
                    "add them to the robot file (format: the built-in fsw-heavy.toml)",
                )
    mass = np.array([j.mass for j in robot.joints])
    com = np.array([j.com for j in robot.joints])
    inertia = np.array([j.inertia for j in robot.joints])
    return mass, com, inertia


def mass_matrix(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Joint-space mass matrix ``(..., 6, 6)`` [kg·m²] at joint angles ``q : (..., 6)`` [rad]."""
    mass, com, inertia = link_inertials(robot)
    frames = robot.fkine_all(q)[..., :6, :, :]
    R, o = frames[..., :3, :3], frames[..., :3, 3]
    if robot.has_mdh:
        z = R[..., :, 2]
    else:
        z = np.einsum("...ij,...j->...i", R, np.array([j.axis for j in robot.joints]))
    c = o + np.einsum("...ij,...j->...i", R, com)  # centres of mass in the base frame
    below = np.tril(np.ones((6, 6)))[..., None]  # joint j (column) moves link i (row): j ≤ i
    Jv = np.cross(z[..., None, :, :], c[..., :, None, :] - o[..., None, :, :]) * below
    # rotation: Jω_iᵀ R I Rᵀ Jω_i = Bᵀ B with B = (R G)ᵀ Jω_i, I = G Gᵀ (Cholesky)
    Bw = (z[..., None, :, :] @ (R @ np.linalg.cholesky(inertia))) * below
    A = np.concatenate([np.sqrt(mass)[:, None, None] * Jv, Bw], axis=-1)  # (..., i, j, 6)
    A = np.swapaxes(A, -3, -2).reshape(*A.shape[:-3], 6, -1)  # (..., j, i·6)
    M = A @ np.swapaxes(A, -1, -2)
    return 0.5 * (M + np.swapaxes(M, -1, -2))
