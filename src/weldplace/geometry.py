"""Rigid-body helpers shared by every layer: rotations, homogeneous poses, tool frames.

All functions broadcast over leading dimensions. Angles are in radians, lengths in metres.
"""

from __future__ import annotations

import numpy as np


def rotx(t: np.ndarray | float) -> np.ndarray:
    """Rotation about x. ``t : (...)`` [rad] → ``(..., 3, 3)``."""
    t = np.asarray(t, dtype=float)
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([o, z, z, z, c, -s, z, s, c], axis=-1).reshape(*t.shape, 3, 3)


def roty(t: np.ndarray | float) -> np.ndarray:
    """Rotation about y. ``t : (...)`` [rad] → ``(..., 3, 3)``."""
    t = np.asarray(t, dtype=float)
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([c, z, s, z, o, z, -s, z, c], axis=-1).reshape(*t.shape, 3, 3)


def rotz(t: np.ndarray | float) -> np.ndarray:
    """Rotation about z. ``t : (...)`` [rad] → ``(..., 3, 3)``."""
    t = np.asarray(t, dtype=float)
    c, s = np.cos(t), np.sin(t)
    o, z = np.ones_like(t), np.zeros_like(t)
    return np.stack([c, -s, z, s, c, z, z, z, o], axis=-1).reshape(*t.shape, 3, 3)


def homogeneous(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Pose ``[[R, p], [0, 1]]`` from ``R : (..., 3, 3)`` and ``p : (..., 3)`` → ``(..., 4, 4)``."""
    R = np.asarray(R, dtype=float)
    p = np.asarray(p, dtype=float)
    shape = np.broadcast_shapes(R.shape[:-2], p.shape[:-1])
    T = np.zeros((*shape, 4, 4))
    T[..., :3, :3] = R
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def rot_abc(abc: np.ndarray) -> np.ndarray:
    """KUKA A-B-C rotation ``Rz(A) · Ry(B) · Rx(C)``. ``abc : (..., 3)`` [rad] → ``(..., 3, 3)``."""
    abc = np.asarray(abc, dtype=float)
    return rotz(abc[..., 0]) @ roty(abc[..., 1]) @ rotx(abc[..., 2])


def pose_xyzabc(v: np.ndarray) -> np.ndarray:
    """Pose ``Trans(x, y, z) · Rz(A) · Ry(B) · Rx(C)``.

    ``v : (..., 6)`` as [x, y, z] [m] and [A, B, C] [rad] → ``(..., 4, 4)``.
    """
    v = np.asarray(v, dtype=float)
    return homogeneous(rot_abc(v[..., 3:6]), v[..., 0:3])


def inv_pose(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid poses ``T : (..., 4, 4)``."""
    R = T[..., :3, :3]
    Rt = np.swapaxes(R, -1, -2)
    return homogeneous(Rt, -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3]))


def tool_rotation(
    feed: np.ndarray, normal: np.ndarray, tilt: np.ndarray | float = 0.0
) -> np.ndarray:
    """Tool frame from the feed tangent and the outward surface normal (docs/model.md §5).

    ``z = -n`` (into the workpiece), ``x`` = feed made orthogonal to z, ``y = z × x``.
    A positive ``tilt`` turns the tool about its y axis so that the spindle top leans
    toward the feed direction: ``z' = cos·z − sin·x``, ``x' = cos·x + sin·z``.

    Parameters
    ----------
    feed, normal : (..., 3)
        Feed tangent and outward surface normal (any length, not parallel).
    tilt : (...) [rad]

    Returns
    -------
    (..., 3, 3) rotation whose columns are the tool x, y, z axes.
    """
    t = np.asarray(feed, dtype=float)
    n = np.asarray(normal, dtype=float)
    z = -n / np.linalg.norm(n, axis=-1, keepdims=True)
    x = t - np.sum(t * z, axis=-1, keepdims=True) * z
    x = x / np.linalg.norm(x, axis=-1, keepdims=True)
    tilt = np.asarray(tilt, dtype=float)[..., None]
    c, s = np.cos(tilt), np.sin(tilt)
    z, x = c * z - s * x, c * x + s * z
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=-1)


def wrap_angle(q: np.ndarray) -> np.ndarray:
    """Wrap angles [rad] into (−π, π]."""
    q = np.asarray(q, dtype=float)
    w = np.mod(q + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)
