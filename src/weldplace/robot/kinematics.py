"""Forward kinematics (Eq. 1–2) and the geometric Jacobian (Eq. 3), batched."""

from __future__ import annotations

import numpy as np

from weldplace.robot.model import Robot


def link_transforms(robot: Robot, q: np.ndarray) -> np.ndarray:
    """MDH link transforms ``T(i-1 → i)`` (Eq. 1).

    ``q : (..., 6)`` [rad] → ``(..., 6, 4, 4)``.
    """
    q = np.asarray(q, dtype=float)
    th = q + robot.offset
    ct, st = np.cos(th), np.sin(th)
    ca, sa = np.cos(robot.alpha), np.sin(robot.alpha)
    T = np.zeros((*q.shape, 4, 4))
    T[..., 0, 0] = ct
    T[..., 0, 1] = -st
    T[..., 0, 3] = robot.a
    T[..., 1, 0] = st * ca
    T[..., 1, 1] = ct * ca
    T[..., 1, 2] = -sa
    T[..., 1, 3] = -sa * robot.d
    T[..., 2, 0] = st * sa
    T[..., 2, 1] = ct * sa
    T[..., 2, 2] = ca
    T[..., 2, 3] = ca * robot.d
    T[..., 3, 3] = 1.0
    return T


def fkine_all(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Poses of joint frames 1–6 and the TCP in the base frame.

    ``q : (..., 6)`` [rad] → ``(..., 7, 4, 4)``; index 6 is the TCP.
    """
    A = link_transforms(robot, q)
    out = np.empty((*A.shape[:-3], 7, 4, 4))
    T = A[..., 0, :, :]
    out[..., 0, :, :] = T
    for i in range(1, 6):
        T = T @ A[..., i, :, :]
        out[..., i, :, :] = T
    out[..., 6, :, :] = T @ robot.tool
    return out


def fkine(robot: Robot, q: np.ndarray) -> np.ndarray:
    """TCP pose in the base frame (Eq. 2). ``q : (..., 6)`` [rad] → ``(..., 4, 4)``."""
    return fkine_all(robot, q)[..., 6, :, :]


def jacob0_from_frames(frames: np.ndarray) -> np.ndarray:
    """Geometric Jacobian from `fkine_all` frames ``(..., 7, 4, 4)`` → ``(..., 6, 6)``.

    Column i is ``[z_i × (p_tcp − o_i); z_i]`` (Eq. 3); rows 0–2 [m/rad], 3–5 [1].
    """
    z = frames[..., :6, :3, 2]
    o = frames[..., :6, :3, 3]
    p = frames[..., 6:7, :3, 3]
    J = np.empty((*frames.shape[:-3], 6, 6))
    J[..., :3, :] = np.swapaxes(np.cross(z, p - o), -1, -2)
    J[..., 3:, :] = np.swapaxes(z, -1, -2)
    return J


def jacob0(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Geometric Jacobian at the TCP in the base frame. ``q : (..., 6)`` → ``(..., 6, 6)``."""
    return jacob0_from_frames(fkine_all(robot, q))
