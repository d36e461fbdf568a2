"""Positioner forward kinematics and the workpiece placement it produces (docs/model.md §10).

``T_w(q) = T_base · frame0 · Π_i MDH_i(q_i) · T_mount``, each MDH row (Eq. 1 form)
``Rx(alpha) · Tx(a) · Rz(q + offset) · Tz(d)``. `workpiece_poses` is batched over any
leading shape; `workpiece_pose_reference` is the plain one-pose version the tests hold
it to. `placement_of` turns a pose into the placement vector ``[x, y, z, A, B, C]`` that
the objective (`weldplace.objective.problem`) evaluates.
"""

from __future__ import annotations

import math

import numpy as np

from weldplace.errors import InputError
from weldplace.geometry import homogeneous, rotx, rotz
from weldplace.positioner.model import Positioner
from weldplace.robot.model import mdh_origin


def base_pose(base) -> np.ndarray:
    """``T_base = Trans(x, y, z) · Rz(A)`` from ``base : (..., 4)`` as x, y, z [m], A [°]
    → ``(..., 4, 4)``."""
    base = np.asarray(base, dtype=float)
    return homogeneous(rotz(np.deg2rad(base[..., 3])), base[..., :3])


def _link(row: np.ndarray, q: np.ndarray) -> np.ndarray:
    """MDH link transforms ``(..., 4, 4)`` of one axis ``row = (alpha, a, d, offset)`` at
    ``q : (...)`` [rad], batched."""
    alpha, a, d, offset = row
    R = rotx(alpha) @ rotz(q + offset)
    p = rotx(alpha) @ np.array([a, 0.0, 0.0]) + R[..., :, 2] * d
    return homogeneous(R, p)


def workpiece_poses(pos: Positioner, T_base, T_mount, q) -> np.ndarray:
    """Workpiece frame in the robot base frame for axis values ``q : (..., k)`` [rad].

    ``T_base``, ``T_mount`` : (4, 4) [m]. Returns ``(..., 4, 4)``.
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1] != pos.n_axes:
        raise InputError(f"positioner {pos.name}: need {pos.n_axes} axis values, got {q.shape}")
    T = np.asarray(T_base, float) @ pos.frame0
    T = np.broadcast_to(T, (*q.shape[:-1], 4, 4))
    for i, row in enumerate(pos.mdh):
        T = T @ _link(row, q[..., i])
    return T @ np.asarray(T_mount, float)


def workpiece_pose_reference(pos: Positioner, T_base, T_mount, q) -> np.ndarray:
    """One pose, the obvious way: the product of the 4×4 factors for ``q : (k,)`` [rad]."""
    T = np.array(T_base, dtype=float) @ pos.frame0
    for (alpha, a, d, offset), qi in zip(pos.mdh, q, strict=True):
        Rz = np.eye(4)
        c, s = math.cos(qi), math.sin(qi)
        Rz[:2, :2] = [[c, -s], [s, c]]
        # MDH: Rx(alpha)·Tx(a)·Rz(offset)·Tz(d), then the joint Rz(q) (commutes with Tz(d))
        T = T @ mdh_origin(alpha, a, d, offset) @ Rz
    return T @ np.array(T_mount, dtype=float)


def placement_of(T: np.ndarray) -> np.ndarray:
    """The placement ``[x, y, z, A, B, C]`` [m, °] of poses ``T : (..., 4, 4)`` such that
    ``Trans(x, y, z) · Rz(A) · Ry(B) · Rx(C) = T`` (inverse of `placement_pose`).

    B lies in [−90°, 90°]; at B = ±90° (gimbal lock) C is 0 and A carries the rotation.
    """
    T = np.asarray(T, dtype=float)
    R = T[..., :3, :3]
    cb = np.hypot(R[..., 0, 0], R[..., 1, 0])
    B = np.arctan2(-R[..., 2, 0], cb)
    lock = cb < 1e-12
    A = np.where(
        lock, np.arctan2(-R[..., 0, 1], R[..., 1, 1]), np.arctan2(R[..., 1, 0], R[..., 0, 0])
    )
    C = np.where(lock, 0.0, np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    return np.concatenate([T[..., :3, 3], np.rad2deg(np.stack([A, B, C], axis=-1))], axis=-1)
