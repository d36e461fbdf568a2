"""Forward kinematics (Eq. 1–2) and the geometric Jacobian (Eq. 3), batched."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # a type only: model.py imports this module for Robot's methods
    from weldplace.robot.model import Robot


def link_transforms(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Link transforms ``T(i-1 → i)``: MDH (Eq. 1) where the joints have that form, else
    each joint's origin times its rotation about its axis.

    ``q : (..., n)`` [rad] → ``(..., n, 4, 4)``.
    """
    q = np.asarray(q, dtype=float)
    if not robot.has_mdh:
        return _joint_transforms(robot, q)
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


def _joint_transforms(robot: Robot, q: np.ndarray) -> np.ndarray:
    """``origin_i · Rot(axis_i, q_i)`` (Rodrigues) for general joint records."""
    out = np.empty((*q.shape, 4, 4))
    for i, j in enumerate(robot.joints):
        k = j.axis / np.linalg.norm(j.axis)
        K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
        c, s = np.cos(q[..., i])[..., None, None], np.sin(q[..., i])[..., None, None]
        R = np.eye(3) + s * K + (1.0 - c) * (K @ K)
        A = np.zeros((*q.shape[:-1], 4, 4))
        A[..., :3, :3], A[..., 3, 3] = R, 1.0
        out[..., i, :, :] = j.origin @ A
    return out


def fkine_all(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Poses of joint frames 1–6 and the TCP in the robot base frame (base transform
    included).

    ``q : (..., 6)`` [rad] → ``(..., 7, 4, 4)``; index 6 is the TCP.
    """
    A = link_transforms(robot, q)
    out = np.empty((*A.shape[:-3], 7, 4, 4))
    T = A[..., 0, :, :] if _is_identity(robot.base) else robot.base @ A[..., 0, :, :]
    out[..., 0, :, :] = T
    for i in range(1, 6):
        T = T @ A[..., i, :, :]
        out[..., i, :, :] = T
    out[..., 6, :, :] = T @ robot.tool
    return out


def _is_identity(T: np.ndarray) -> bool:
    return bool(np.array_equal(T, np.eye(4)))


def fkine(robot: Robot, q: np.ndarray) -> np.ndarray:
    """TCP pose in the base frame (Eq. 2). ``q : (..., 6)`` [rad] → ``(..., 4, 4)``."""
    return fkine_all(robot, q)[..., 6, :, :]


def jacob0_from_frames(frames: np.ndarray, axes: np.ndarray | None = None) -> np.ndarray:
    """Geometric Jacobian from `fkine_all` frames ``(..., 7, 4, 4)`` → ``(..., 6, 6)``.

    Column i is ``[z_i × (p_tcp − o_i); z_i]`` (Eq. 3); rows 0–2 [m/rad], 3–5 [1]. ``z_i``
    is the frame's z axis, or ``axes (6, 3)`` (each joint's axis in its frame) turned
    into the base frame.
    """
    if axes is None:
        z = frames[..., :6, :3, 2]
    else:
        z = np.einsum("...ij,...j->...i", frames[..., :6, :3, :3], axes)
    o = frames[..., :6, :3, 3]
    p = frames[..., 6:7, :3, 3]
    J = np.empty((*frames.shape[:-3], 6, 6))
    J[..., :3, :] = np.swapaxes(np.cross(z, p - o), -1, -2)
    J[..., 3:, :] = np.swapaxes(z, -1, -2)
    return J


def jacob0(robot: Robot, q: np.ndarray) -> np.ndarray:
    """Geometric Jacobian at the TCP in the base frame. ``q : (..., 6)`` → ``(..., 6, 6)``."""
    axes = None if robot.has_mdh else np.array([j.axis for j in robot.joints])
    return jacob0_from_frames(fkine_all(robot, q), axes)
