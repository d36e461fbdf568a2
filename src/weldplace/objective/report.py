"""Per-point report of one evaluated placement: a table in user units, written atomically."""

from __future__ import annotations

import math

import numpy as np

from weldplace.cell.collision import TARGET_STRIDE, frame_name, target_name
from weldplace.cell.obstacles import obstacle_names
from weldplace.cell.placement import placement_pose
from weldplace.objective.codes import Failure
from weldplace.objective.problem import Evaluation, Problem
from weldplace.robot.controller import controller_angles, convention
from weldplace.tolerances import CELL_TOL

DEVIATION_COLUMNS = (
    "dev_feed_mm",
    "dev_lateral_mm",
    "dev_plunge_mm",
    "dev_norm_mm",
    "tilt_error_deg",
)
POINT_COLUMNS = (
    "point",
    "s_mm",
    "x_mm",
    "y_mm",
    "z_mm",
    "q1_deg",
    "q2_deg",
    "q3_deg",
    "q4_deg",
    "q5_deg",
    "q6_deg",
    "L_e_N_per_um",
    "L_a2_m",
    "L_a3_m",
    "S",
    # deflection (docs/model.md §9): TCP deviation in the tool frame, its norm, tool-axis tilt error
    *DEVIATION_COLUMNS,
    "ok",
    "reason",
    "q_convention",
)


def point_rows(problem: Problem, P: np.ndarray, ev: Evaluation, k: int = 0) -> list[dict]:
    """One row per seam point of placement ``k`` of ``ev``: position in the base frame [mm],
    arc length [mm], joint angles [°], L_e [N/µm], L_a2, L_a3 [m], S, the deviation under
    the welding wrench (`deviation_row`), ok, the first reason the point fails
    (`point_failures`) and ``q_convention``: ``"controller"`` where the angles follow the
    robot file's direction and zero (`controller_angles`), else ``"model"`` (MDH)."""
    pts = _placed_points(problem, P)
    s = np.concatenate(
        [[0.0], np.cumsum(np.linalg.norm(np.diff(problem.seam.points, axis=0), axis=1))]
    )
    failures = point_failures(problem, P, ev, k)
    # joint angles as the controller shows them when the robot file gives its convention
    q_all = np.rad2deg(controller_angles(problem.robot, ev.q[k]))
    named = convention(problem.robot)
    rows = []
    for i in range(problem.seam.n):
        q = q_all[i]
        row = {"point": i + 1, "s_mm": 1e3 * s[i]}
        row.update({f"{a}_mm": 1e3 * v for a, v in zip("xyz", pts[i], strict=True)})
        row.update({f"q{j + 1}_deg": _num(q[j]) for j in range(6)})
        row.update(
            L_e_N_per_um=_num(ev.L_e[k, i]),
            L_a2_m=_num(ev.L_a2[k, i]),
            L_a3_m=_num(ev.L_a3[k, i]),
            S=_num(ev.S[k, i]),
            **deviation_row(ev, i, k),
            ok=failures[i] is None,
            reason="" if failures[i] is None else failures[i]["text"],
            q_convention=named,
        )
        rows.append(row)
    return rows


def deviation_row(ev: Evaluation, i: int, k: int = 0) -> dict:
    """`DEVIATION_COLUMNS` of seam point ``i`` of placement ``k`` [mm, °] (None: unreachable)."""
    d = ev.deviation_mm[k, i]
    values = (*d, ev.deviation_norm_mm[k, i], ev.tilt_error_deg[k, i])
    return {c: _num(v) for c, v in zip(DEVIATION_COLUMNS, values, strict=True)}


def _placed_points(problem: Problem, P: np.ndarray) -> np.ndarray:
    from weldplace.cell.placement import placement_pose

    Tw = placement_pose(np.asarray(P, dtype=float))
    return problem.seam.points @ Tw[:3, :3].T + Tw[:3, 3]


#: failure code → (key of its amount [°], one-line text)
_JOINT_REASONS = {
    Failure.LIMIT: ("by_deg", "q{j} past its limit by {deg:.2f}°"),
    Failure.JUMP: ("step_deg", "q{j} jumps {deg:.1f}° from the previous point"),
}


def point_failures(problem: Problem, P: np.ndarray, ev: Evaluation, k: int = 0) -> list:
    """The first reason each seam point of placement ``k`` fails, or None where it is fine.

    In order: ``unreachable`` (the wrist centre is ``by_mm`` out of the arm's reach),
    ``joint limit`` (``joint`` 1–6 past its limit by ``by_deg``), ``jump`` (``joint``
    steps ``step_deg`` from the previous point: a branch change mid-weld), ``cell`` (the
    seam point ``depth_mm`` below the floor, inside the keep-out cylinder or an obstacle),
    ``collision`` (capsule ``link`` 1–6 or ``"tool"`` comes within ``clearance_mm`` of
    ``with``: fixture, floor or an obstacle; below the margin). Each entry also has
    ``point`` (1-based) and a one-line ``text``.
    """
    pts = _placed_points(problem, P)
    depth = _cell_depth(problem, pts) if problem.cell.enabled else np.zeros(len(pts))
    out = []
    for i in range(problem.seam.n):
        code, j = int(ev.reason[k, i]), int(ev.reason_joint[k, i]) + 1
        if code == Failure.UNREACHABLE:
            mm = 1e3 * _reach_gap(problem, P, i, int(ev.configuration[k]))
            item = {"reason": Failure.UNREACHABLE.key, "by_mm": mm}
            item["text"] = f"out of reach by {mm:.1f} mm"
        elif code in _JOINT_REASONS:
            key, text = _JOINT_REASONS[code]
            deg = math.degrees(float(ev.reason_amount[k, i]))
            item = {"reason": Failure(code).key, "joint": j, key: deg}
            item["text"] = text.format(j=j, deg=deg)
        elif code == Failure.COLLISION:
            item = _collision_item(problem, int(ev.reason_joint[k, i]), ev.reason_amount[k, i])
        elif depth[i] > CELL_TOL:
            mm = 1e3 * depth[i]
            item = {
                "reason": Failure.CELL.key,
                "depth_mm": mm,
                "text": f"in the floor, keep-out or an obstacle {mm:.1f} mm",
            }
        else:
            out.append(None)
            continue
        out.append({"point": i + 1, **item})
    return out


def _collision_item(problem: Problem, what: int, clearance: float) -> dict:
    """A `COLLISION` entry from the kernel's frame/target code and clearance [m]."""
    frame, target = what % TARGET_STRIDE, what // TARGET_STRIDE
    link = "tool" if frame_name(frame) == "tool" else frame
    other = target_name(target, obstacle_names(problem.cell.obstacles))
    mm = 1e3 * float(clearance)
    num = f"{mm:.1f}".replace("-", "−")  # typeset on the number: names stay verbatim
    text = f"collision: {frame_name(frame)} with {other}, {num} mm"
    return {
        "reason": Failure.COLLISION.key,
        "link": link,
        "with": other,
        "clearance_mm": mm,
        "text": text,
    }


def _cell_depth(problem: Problem, pts: np.ndarray) -> np.ndarray:
    """How deep each point ``(n, 3)`` [m] is below the floor plus inside the keep-out and
    the obstacles [m]."""
    from weldplace.cell.meshes import MeshObstacle
    from weldplace.cell.obstacles import Box

    c = problem.cell
    floor = np.maximum(0.0, -pts[:, 2])
    inside = (pts[:, 2] >= 0.0) & (pts[:, 2] <= c.keepout_height)
    cyl = np.where(inside, np.maximum(0.0, c.keepout_radius - np.hypot(pts[:, 0], pts[:, 1])), 0.0)
    for o in c.obstacles:
        if isinstance(o, MeshObstacle):  # in a base-frame mesh (trimesh's exact distance)
            if o.frame == "base":
                import trimesh

                mesh = o.mesh().copy()
                mesh.apply_transform(o.pose)
                cyl += np.maximum(0.0, trimesh.proximity.signed_distance(mesh, pts))
        elif isinstance(o, Box):
            y = math.radians(o.yaw)
            d = pts - np.array(o.centre)
            c, sn = math.cos(y), math.sin(y)
            loc = np.stack([c * d[:, 0] + sn * d[:, 1], -sn * d[:, 0] + c * d[:, 1], d[:, 2]], 1)
            cyl += np.maximum(0.0, np.min(0.5 * np.array(o.size) - np.abs(loc), axis=1))
        else:
            z = pts[:, 2] - o.base_z
            r = np.hypot(pts[:, 0] - o.centre[0], pts[:, 1] - o.centre[1])
            cyl += np.where((z >= 0) & (z <= o.height), np.maximum(0.0, o.radius - r), 0.0)
    return floor + cyl


def _reach_gap(problem: Problem, P: np.ndarray, i: int, config: int) -> float:
    """How far [m] the wrist centre at seam point ``i`` lies outside the annulus that the
    upper arm and the forearm link can reach, in the arm plane of the configuration."""
    from weldplace.cell.placement import placement_pose
    from weldplace.robot.ik import wrist_centre

    r = problem.robot
    w = wrist_centre(r, placement_pose(np.asarray(P, dtype=float)) @ problem.seam.poses[i])
    radial = math.hypot(w[0], w[1]) * (1.0 if config // 4 == 0 else -1.0)
    D = math.hypot(radial - r.a[1], w[2] - r.d[0])
    a2, L3 = r.a[2], math.hypot(r.a[3], r.d[3])
    return max(D - (a2 + L3), abs(a2 - L3) - D, 0.0)


def _num(v: float) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def ellipsoid_at(problem: Problem, ev: Evaluation, i: int, k: int = 0) -> dict:
    """Stiffness ellipsoid (Eq. 10–12) at seam point ``i`` of placement ``k`` of ``ev``:
    semi-axes [N/µm] weakest first, their directions (columns), the unit force direction
    in the base frame and L_e [N/µm] along it."""
    from weldplace.robot.kinematics import jacob0_from_frames
    from weldplace.stability.indices import compliance, directional_stiffness, stiffness_ellipsoid

    q = ev.q[k, i]
    if np.any(np.isnan(q)):
        raise ValueError(f"seam point {i + 1} is out of reach: no ellipsoid")
    frames = problem.robot.fkine_all(q)
    C = compliance(jacob0_from_frames(frames), problem.robot.stiffness)
    axes, dirs = stiffness_ellipsoid(C)
    F_b = frames[6, :3, :3] @ problem.force.tool_vector
    return {
        "point": i + 1,
        "axes": axes,
        "directions": dirs,
        "force_dir": F_b / np.linalg.norm(F_b),
        "L_e": float(directional_stiffness(C, F_b)),
        "tcp": frames[6, :3, 3],
    }


def robot_chains(problem: Problem, ev: Evaluation, points, k: int = 0) -> list[np.ndarray]:
    """Joint origins and TCP ``(8, 3)`` [m] of the robot at each seam point in ``points``
    (base origin first), for drawing the arm."""
    out = []
    for i in points:
        q = ev.q[k, i]
        if np.any(np.isnan(q)):
            continue
        frames = problem.robot.fkine_all(q)
        out.append(np.vstack([np.zeros(3), frames[:, :3, 3]]))
    return out


def placed_geometry(problem: Problem, P: np.ndarray) -> dict:
    """Seam points ``(n, 3)`` and fixture box corners ``(8, 3)`` (or None) in the base frame."""
    from weldplace.cell.placement import placement_pose

    T = placement_pose(np.asarray(P, dtype=float))
    out = {"seam": problem.seam.points @ T[:3, :3].T + T[:3, 3], "box": None}
    if problem.seam.fixture is not None:
        lo, hi = problem.seam.fixture
        corners = np.array([[(lo, hi)[(c >> a) & 1][a] for a in range(3)] for c in range(8)])
        out["box"] = corners @ T[:3, :3].T + T[:3, 3]
    return out


def obstacle_shapes(problem: Problem, P=None) -> list:
    """What `plots.placement.cell_figure` draws of each obstacle: ``("box", name, corners
    (8, 3))``, ``("cylinder", name, (x, y, base_z, radius, height))`` or ``("mesh", name,
    (vertices (V, 3), faces (F, 3)))`` [m], base frame; a mesh in the workpiece frame only
    with the placement ``P (6,)`` [m, °] that places it."""
    from weldplace.cell.meshes import MeshObstacle
    from weldplace.cell.obstacles import Box

    out = []
    for o in problem.cell.obstacles:
        if isinstance(o, MeshObstacle):
            if o.frame == "workpiece" and P is None:
                continue
            mesh = o.mesh()
            T = o.pose if o.frame == "base" else placement_pose(np.asarray(P, float)) @ o.pose
            v = np.asarray(mesh.vertices) @ T[:3, :3].T + T[:3, 3]
            out.append(("mesh", o.name, (v, np.asarray(mesh.faces))))
        elif isinstance(o, Box):
            c, s = math.cos(math.radians(o.yaw)), math.sin(math.radians(o.yaw))
            h = 0.5 * np.array(o.size)
            local = np.array([[(-h[a], h[a])[(k >> a) & 1] for a in range(3)] for k in range(8)])
            R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            out.append(("box", o.name, local @ R.T + np.array(o.centre)))
        else:
            out.append(("cylinder", o.name, (*o.centre, o.base_z, o.radius, o.height)))
    return out
