"""Checks before a program is written (docs/export.md §Checks): every finding names the
target (seam point), the joint and the value.

* a configuration change (another IK branch, or other configuration data) between two
  targets of a linear move: the controller would stop or flip mid-path;
* a wrist flip (joint 5 changing sign) between two targets;
* a joint within the joint margin of its limit (the robot file's limits);
* a point near the wrist singularity (joint 5 within the wrist margin of 0° or ±180°);
* configuration data that name more than one of the eight IK branches of a target.

Of a part (several seams, docs/multiseam.md) the linear-move checks run within each seam
(its plunge, weld and retract); the joint move from one seam's retract to the next seam's
approach may change the configuration (each seam has its own), and the targets on both
sides of it pass the per-target checks like every other.
"""

from __future__ import annotations

import math

import numpy as np

from weldplace.export.arm import branch, branch_name
from weldplace.export.path import APPROACH, WeldPath
from weldplace.geometry import wrap_angle
from weldplace.robot.controller import controller_angles

#: default wrist margin [°]
WRIST_MARGIN_DEG = 1.0


def target_name(path: WeldPath, i: int) -> str:
    """``seam point 3``, ``the approach point``, ``the retract point``; of a part (several
    seams) ``seam 2 point 3``, ``the approach point of seam 2``."""
    p = int(path.point[i])
    if path.n_seams < 2:
        return f"seam point {p}" if p else f"the {path.motion[i]} point"
    k = int(path.seam[i])
    return f"seam {k} point {p}" if p else f"the {path.motion[i]} point of seam {k}"


def findings(
    path: WeldPath,
    post,
    limits: np.ndarray,
    joint_margin_deg: float,
    wrist_margin_deg: float = WRIST_MARGIN_DEG,
) -> list[str]:
    """One line per problem of ``path`` for vendor module ``post`` (its ``branch_key``);
    ``limits (6, 2)`` [rad]: the robot file's joint limits."""
    robot, q = path.robot, path.q
    out = []
    k = branch(robot, q)
    keys = [post.branch_key(robot, qi) for qi in q]
    a5 = np.degrees(controller_angles(robot, q)[:, 4])
    for i in range(1, len(q)):
        if path.motion[i] == APPROACH:
            continue
        a, b = target_name(path, i - 1), target_name(path, i)
        if np.sign(a5[i]) != np.sign(a5[i - 1]):
            out.append(
                f"wrist flip in the linear move from {a} to {b}: joint 5 "
                f"{a5[i - 1]:.3f}° → {a5[i]:.3f}°"
            )
        elif k[i] != k[i - 1] or keys[i] != keys[i - 1]:
            out.append(
                f"configuration change in the linear move from {a} to {b}: "
                f"{branch_name(k[i - 1])} ({keys[i - 1]}) → {branch_name(k[i])} "
                f"({keys[i]})"
            )
    m = math.radians(joint_margin_deg)
    for i in range(len(q)):
        for j in range(6):
            lo, hi = limits[j]
            gap = min(q[i, j] - lo, hi - q[i, j])
            if gap < m or gap < 0:
                end = lo if q[i, j] - lo < hi - q[i, j] else hi
                out.append(
                    f"{target_name(path, i)}: joint {j + 1} = {math.degrees(q[i, j]):.3f}° "
                    f"is {math.degrees(gap):.3f}° from its limit {math.degrees(end):g}° "
                    f"(joint margin {joint_margin_deg:g}°)"
                )
    th5 = np.abs(wrap_angle(q[:, 4] + robot.offset[4]))
    near = np.degrees(np.minimum(th5, np.pi - th5))
    for i in np.flatnonzero(near < wrist_margin_deg):
        out.append(
            f"{target_name(path, i)}: joint 5 = {math.degrees(q[i, 4]):.3f}° is "
            f"{near[i]:.3f}° from the wrist singularity (wrist margin "
            f"{wrist_margin_deg:g}°)"
        )
    sol = robot.ikine_a(robot.fkine(q))
    for i in range(len(q)):
        same = [
            c
            for c in range(8)
            if sol.reachable[i, c] and post.branch_key(robot, sol.q[i, c]) == keys[i]
        ]
        if len(same) > 1:
            names = ", ".join(branch_name(c) for c in same)
            out.append(
                f"{target_name(path, i)}: configuration data {keys[i]} name "
                f"{len(same)} IK branches ({names}): the controller may choose another"
            )
    return out
