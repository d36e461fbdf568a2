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
sides of it pass the per-target checks like every other. That joint move is checked for
collisions (`move_clearances`): a synchronised joint move is a straight line in joint
space (and in the positioner's axes), sampled so that no capsule end moves more than
`MOVE_SAMPLE_MM` between two samples; the arm and tool capsules closer than the cell's
collision margin to the fixture, the floor or an obstacle at a sample are a finding.
"""

from __future__ import annotations

import math

import numpy as np

from weldplace.export.arm import branch, branch_name
from weldplace.export.path import APPROACH, WeldPath
from weldplace.geometry import wrap_angle
from weldplace.objective.collision_reference import capsule_ends
from weldplace.objective.margins import capsule_clearances
from weldplace.positioner.kinematics import workpiece_poses
from weldplace.robot.controller import controller_angles

#: default wrist margin [°]
WRIST_MARGIN_DEG = 1.0
#: the most a capsule end moves [mm] between two samples of a joint move between seams
MOVE_SAMPLE_MM = 10.0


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


def move_samples(robot, a: np.ndarray, b: np.ndarray, step_mm: float = MOVE_SAMPLE_MM):
    """Fractions ``t`` of the joint move ``a → b`` (straight in joint space) at which no
    capsule end of ``robot`` moves more than ``step_mm`` between two neighbours (doubling
    from 8 intervals, at most 4,096)."""
    n = 8
    while True:
        t = np.linspace(0.0, 1.0, n + 1)
        ends = np.array(
            [[p for _, e0, e1, _ in capsule_ends(robot, a + ti * (b - a)) for p in (e0, e1)]
             for ti in t]
        )  # fmt: skip
        step = 1e3 * np.linalg.norm(np.diff(ends, axis=0), axis=-1).max() if ends.size else 0.0
        if step <= step_mm or n >= 4096:
            return t
        n *= 2


def move_clearances(problem, placement, path: WeldPath) -> list[dict]:
    """Per joint move between two seams of ``path`` (a part's program), the arm and tool
    capsules' smallest clearance [mm] along it to each target (fixture, floor, obstacles):
    ``{"from_target", "to_target", "samples", "clearance_mm": {name: mm}, "at": {name:
    share of the move}}``, or ``clearance_mm`` None where ``problem`` checks no collisions
    (no capsules, no cell). ``placement (6,)`` places the workpiece, or None with a
    positioner (``path.coordination``: the workpiece rides on its axes, interpolated
    with the joints)."""
    out = []
    robot, co = path.robot, path.coordination
    for i in range(1, len(path.q)):
        if path.motion[i] != APPROACH:
            continue
        rec = {"from_target": i - 1, "to_target": i, "samples": 0, "clearance_mm": None,
               "at": None}  # fmt: skip
        out.append(rec)
        if not problem.collision_checked:
            continue
        a, b = path.q[i - 1], path.q[i]
        t = move_samples(robot, a, b)
        qs = a + t[:, None] * (b - a)
        if co is None:
            best = capsule_clearances(problem, placement, qs)
        else:
            ext = path.ext[i - 1] + t[:, None] * (path.ext[i] - path.ext[i - 1])
            Tws = workpiece_poses(co.positioner, co.T_base, co.mount, ext)
            best = {}
            for k in range(len(t)):
                for name, (c, _) in capsule_clearances(
                    problem, None, qs[k : k + 1], Tws[k]
                ).items():
                    if name not in best or c < best[name][0]:
                        best[name] = (c, k)
        rec["samples"] = len(t)
        rec["clearance_mm"] = {name: 1e3 * c for name, (c, _) in best.items()}
        rec["at"] = {name: float(t[k]) for name, (_, k) in best.items()}
    return out


def move_findings(path: WeldPath, moves: list[dict], margin_m: float) -> list[str]:
    """One line per target that a joint move between seams (`move_clearances`) comes
    closer to than the collision margin ``margin_m`` [m]."""
    out = []
    for mv in moves:
        for name, c in (mv["clearance_mm"] or {}).items():
            if c < 1e3 * margin_m:
                out.append(
                    f"the joint move from {target_name(path, mv['from_target'])} to "
                    f"{target_name(path, mv['to_target'])}: the arm comes within {c:.1f} mm "
                    f"of {name} ({100 * mv['at'][name]:.0f} % of the way; collision margin "
                    f"{1e3 * margin_m:g} mm)"
                )
    return out
