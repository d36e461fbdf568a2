"""Offline feed-forward compensation of the deflection (docs/model.md §9), batched over poses.

Commanded poses ``T_c`` such that the deflected robot reaches the nominal ``T``: iterate
``T_c ← T_c ⊕ (T ⊖ fk(ik(T_c) + Δθ))``, ``Δθ = K⁻¹ Jᵀ W`` recomputed at every iterate
(`deflection.pose_deflection`), in one IK configuration, every pose at once. ``⊖`` is the
base-frame twist between two poses (position difference; rotation vector of ``R_a R_bᵀ``),
``⊕`` applies it (``p + Δp``, ``exp(Δφ) R``), so ``T_b ⊕ (T_a ⊖ T_b) = T_a``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from weldplace.robot.model import Robot
from weldplace.stability.deflection import pose_deflection
from weldplace.stability.indices import PAPER_FORCE, WeldForce

#: convergence: residual position [m] and rotation [rad] at every pose (docs/model.md §9)
POSITION_TOL = 1e-6
ANGLE_TOL_RAD = np.deg2rad(1e-4)
MAX_ITERATIONS = 10
#: per-pose outcome codes of `Compensation.status`
CONVERGED, UNREACHABLE, NOT_CONVERGED = 0, 1, 2


@dataclass(frozen=True)
class Compensation:
    """Result for ``n`` nominal poses (arrays ``(n, ...)``)."""

    commanded: np.ndarray  #: (n, 4, 4) commanded TCP poses (the nominal where not converged)
    q: np.ndarray  #: (n, 6) their IK joint angles [rad] in (−π, π] (NaN: unreachable)
    before: np.ndarray  #: (n, 2) residual of the uncompensated path: position [m], angle [rad]
    after: np.ndarray  #: (n, 2) the same of the commanded path
    deviation_before: np.ndarray  #: (n, 3) uncompensated deviation, tool frame [m]
    deviation_after: np.ndarray  #: (n, 3) predicted deviation after compensation [m]
    status: np.ndarray  #: (n,) int8 `CONVERGED`, `UNREACHABLE` or `NOT_CONVERGED`
    iterations: int  #: updates made (0: the nominal path already met the tolerance)
    rate: np.ndarray  #: (n,) last position residual over the one before (< 1: shrinking)

    @property
    def converged(self) -> bool:
        return bool(np.all(self.status == CONVERGED))


def twist(Ta: np.ndarray, Tb: np.ndarray) -> np.ndarray:
    """``Ta ⊖ Tb`` ``(..., 6)``: ``[p_a − p_b; rotvec(R_a R_bᵀ)]`` [m, rad], base frame."""
    from scipy.spatial.transform import Rotation  # here: ~0.3 s to import, every command

    dR = Ta[..., :3, :3] @ np.swapaxes(Tb[..., :3, :3], -1, -2)
    rv = Rotation.from_matrix(dR.reshape(-1, 3, 3)).as_rotvec().reshape(*dR.shape[:-2], 3)
    return np.concatenate([Ta[..., :3, 3] - Tb[..., :3, 3], rv], axis=-1)


def apply_twist(T: np.ndarray, e: np.ndarray) -> np.ndarray:
    """``T ⊕ e`` for poses ``(..., 4, 4)`` and twists ``(..., 6)``."""
    from scipy.spatial.transform import Rotation  # here: ~0.3 s to import, every command

    out = np.array(T, dtype=float, copy=True)
    R = Rotation.from_rotvec(e[..., 3:].reshape(-1, 3)).as_matrix().reshape(*e.shape[:-1], 3, 3)
    out[..., :3, :3] = R @ T[..., :3, :3]
    out[..., :3, 3] = T[..., :3, 3] + e[..., :3]
    return out


def _deflected(robot, T_c, k, force, torque):
    """IK of ``T_c`` in configuration ``k``, and the pose the deflected robot reaches."""
    sol = robot.ikine_a(T_c)
    q = sol.q[:, k, :]
    ok = sol.reachable[:, k]
    qs = np.where(ok[:, None], q, 0.0)
    d = pose_deflection(robot, qs, force, torque)
    return q, ok, robot.fkine(qs + d.dtheta)


def _residual(T, reached):
    e = twist(T, reached)
    R = T[:, :3, :3]
    # the deviation is where the tool lands relative to the target, in the tool frame
    dev = -np.einsum("nji,nj->ni", R, e[:, :3])
    return e, np.stack([np.linalg.norm(e[:, :3], axis=1), np.linalg.norm(e[:, 3:], axis=1)], 1), dev


def compensate(
    robot: Robot,
    T: np.ndarray,
    configuration: int,
    force: WeldForce = PAPER_FORCE,
    torque: float = 0.0,
    max_iterations: int = MAX_ITERATIONS,
) -> Compensation:
    """Commanded poses for nominal TCP poses ``T (n, 4, 4)`` [m] in the robot base frame, in
    IK ``configuration`` (index into `robot.ik.CONFIGURATIONS`), under ``force`` and the
    spindle ``torque`` [N·m], in at most ``max_iterations`` updates of all poses at once."""
    T = np.asarray(T, dtype=float)
    T_c = T.copy()
    status = np.zeros(len(T), dtype=np.int8)
    before = dev_before = None
    prev = np.full(len(T), np.nan)
    rate = np.full(len(T), np.nan)
    it = 0
    while True:
        q, ok, reached = _deflected(robot, T_c, configuration, force, torque)
        e, res, dev = _residual(T, reached)
        res[~ok], dev[~ok] = np.nan, np.nan
        if before is None:
            before, dev_before = res, dev
        else:
            with np.errstate(divide="ignore", invalid="ignore"):
                rate = res[:, 0] / prev
        prev = res[:, 0]
        done = ok & (res[:, 0] <= POSITION_TOL) & (res[:, 1] <= ANGLE_TOL_RAD)
        status = np.where(ok, np.where(done, CONVERGED, NOT_CONVERGED), UNREACHABLE)
        if np.all(done | ~ok) or it == max_iterations:
            break
        upd = ok & ~done  # converged poses keep their command; unreachable ones stop
        T_c[upd] = apply_twist(T_c[upd], e[upd])
        it += 1
    return Compensation(
        commanded=T_c,
        q=q,
        before=before,
        after=res,
        deviation_before=dev_before,
        deviation_after=dev,
        status=status.astype(np.int8),
        iterations=it,
        rate=rate,
    )
