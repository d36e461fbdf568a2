"""Stiffness and vibration-stability indices of a robot pose under a welding force (model.md §4).

Every function broadcasts over leading dimensions. Internally SI; the two indices that
the paper reports are returned in its units: ``L_e`` in N/µm, ``L_a`` in m.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from weldplace.errors import InputError
from weldplace.robot.kinematics import jacob0_from_frames
from weldplace.robot.model import Robot

#: N/m → N/µm
N_PER_UM = 1e6


#: Welding force magnitudes the indices are computed for without under- or overflow [N].
FORCE_RANGE = (1e-3, 1e9)
#: Largest spindle reaction torque magnitude accepted for the deflection [N·m] (an FSW
#: spindle gives tens to hundreds; beyond this a unit mistake, and the deviation overflows).
TORQUE_LIMIT = 1e6


def check_force(F_d: float, F_r: float, F_l: float, names=("F_d", "F_r", "F_l")) -> None:
    """Refuse a welding force the indices cannot use: a component that is not finite, a
    zero force (it has no direction), or a magnitude outside `FORCE_RANGE`.

    Raises `InputError` naming the component (``names``: e.g. the CLI's ``--fd`` …).
    """
    for name, v in zip(names, (F_d, F_r, F_l), strict=True):
        if isinstance(v, bool) or not isinstance(v, int | float | np.number):
            raise InputError(f"{name}: must be a number [N], got {v!r}")
        if not math.isfinite(v):
            raise InputError(f"{name}: must be finite, got {v}")
    where = "/".join(names)
    norm = math.hypot(F_d, F_r, F_l)
    if norm == 0.0:
        raise InputError(
            f"{where}: the welding force must not be zero: the stability index needs its "
            "direction (a spindle torque alone does not give one)"
        )
    if not FORCE_RANGE[0] <= norm <= FORCE_RANGE[1]:
        raise InputError(
            f"{where}: |F| = {norm:g} N lies outside [{FORCE_RANGE[0]:g}, {FORCE_RANGE[1]:g}] N "
            "(FSW forces: about 1e3 to 1e5 N)"
        )


@dataclass(frozen=True)
class WeldForce:
    """Welding force on the tool, constant in the tool frame (Section 4.2.1).

    ``F_d`` axial (into the workpiece), ``F_r`` forward resistance, ``F_l`` lateral [N].
    Refused (`InputError`, by `check_force`): a component that is not a finite number, a
    zero force, a magnitude outside `FORCE_RANGE`.
    """

    F_d: float = 4842.58
    F_r: float = 899.80
    F_l: float = 1350.87

    def __post_init__(self) -> None:
        check_force(self.F_d, self.F_r, self.F_l)

    @property
    def tool_vector(self) -> np.ndarray:
        """``F_t = [−F_r, F_l, −F_d]`` [N] in the tool frame."""
        return np.array([-self.F_r, self.F_l, -self.F_d])


PAPER_FORCE = WeldForce()


@dataclass(frozen=True)
class PoseIndices:
    """Indices of a batch of poses (shapes ``(...)`` unless noted)."""

    L_e: np.ndarray  #: directional stiffness along the force [N/µm] (Eq. 14)
    L_a2: np.ndarray  #: force arm about joint 2 [m] (Eq. 15)
    L_a3: np.ndarray  #: force arm about joint 3 [m] (Eq. 15)
    L_a: np.ndarray  #: mean force arm [m] (Eq. 16)
    S: np.ndarray  #: comprehensive stability index (Eq. 17)
    F_b: np.ndarray  #: (..., 3) force in the base frame [N] (Eq. 13)


def compliance(J: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """Translational compliance ``C_e = J_P K⁻¹ J_Pᵀ`` [m/N] (Eq. 8–9).

    ``J : (..., 6, 6)`` geometric Jacobian, ``stiffness : (6,)`` [N·m/rad] → ``(..., 3, 3)``.
    """
    JP = J[..., :3, :]
    return (JP / stiffness) @ np.swapaxes(JP, -1, -2)


def stiffness_ellipsoid(C: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cartesian stiffness ellipsoid of ``C_e`` (Eq. 10–12).

    Returns semi-axes ``1/sqrt(λ_i)`` of ``C_eᵀ C_e`` in N/µm, ``(..., 3)`` ascending, and
    their unit directions as the columns of ``(..., 3, 3)``: the weakest direction first.
    """
    lam, vec = np.linalg.eigh(np.swapaxes(C, -1, -2) @ C)
    axes = 1.0 / np.sqrt(lam) / N_PER_UM
    return axes[..., ::-1], vec[..., ::-1]


def directional_stiffness(C: np.ndarray, F_b: np.ndarray) -> np.ndarray:
    """``L_e = 1/sqrt(f̂ᵀ C_eᵀ C_e f̂)`` [N/µm] (Eq. 14) for ``F_b : (..., 3)``."""
    f = F_b / np.linalg.norm(F_b, axis=-1, keepdims=True)
    return 1.0 / np.linalg.norm(np.einsum("...ij,...j->...i", C, f), axis=-1) / N_PER_UM


def force_arm(z: np.ndarray, o: np.ndarray, p: np.ndarray, F_b: np.ndarray) -> np.ndarray:
    """Lever arm [m] of ``F_b`` about a joint axis (Eq. 15).

    ``|z · ((p − o) × F)| / sqrt(|F|² − (z·F)²)`` with ``z, o`` the joint axis and origin
    and ``p`` the TCP, all ``(..., 3)`` in the base frame. A force along the axis has no
    component to turn about it: its arm is infinite (and S = 0), reported as such.
    """
    moment = np.sum(z * np.cross(p - o, F_b), axis=-1)
    fz = np.sum(z * F_b, axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(moment) / np.sqrt(np.sum(F_b * F_b, axis=-1) - fz**2)


def pose_indices(robot: Robot, q: np.ndarray, force: WeldForce = PAPER_FORCE) -> PoseIndices:
    """All indices of joint configurations ``q : (..., 6)`` [rad] under ``force``.

    The force is constant in the tool frame, so ``F_b = R_tcp · F_t`` (Eq. 13).
    """
    frames = robot.fkine_all(q)
    F_b = np.einsum("...ij,j->...i", frames[..., 6, :3, :3], force.tool_vector)
    return frame_indices(frames, robot.stiffness, F_b)


def frame_indices(frames: np.ndarray, stiffness: np.ndarray, F_b: np.ndarray) -> PoseIndices:
    """Indices from `fkine_all` frames ``(..., 7, 4, 4)`` and a base-frame force ``(..., 3)``."""
    C = compliance(jacob0_from_frames(frames), stiffness)
    L_e = directional_stiffness(C, F_b)
    p = frames[..., 6, :3, 3]
    L_a2 = force_arm(frames[..., 1, :3, 2], frames[..., 1, :3, 3], p, F_b)
    L_a3 = force_arm(frames[..., 2, :3, 2], frames[..., 2, :3, 3], p, F_b)
    L_a = 0.5 * (L_a2 + L_a3)
    return PoseIndices(L_e=L_e, L_a2=L_a2, L_a3=L_a3, L_a=L_a, S=L_e / (1.0 + L_a), F_b=F_b)
