"""A placement's own margins, and the mean S with its spacing (docs/model.md §15).

How far one evaluated placement is from failing each check, in user units: per joint the
smallest margin to its limits along the seam [°]; the reach margin [mm], how far the wrist
centre stays inside the annulus the kernel's IK reaches (§3: its distance from joint 2 in
the arm plane between |a2 − L3| and a2 + L3); the fixture's and seam's clearance to the
keep-out cylinder and above the floor [mm]; and, where the arm and tool are checked, the
smallest capsule clearance to the fixture, the floor and each obstacle [mm]. Computed once
per placement for the outputs (evaluate, result.json, the report), not in the search.
"""

from __future__ import annotations

import math

import numpy as np

from weldplace.cell.keepout import box_axis_distance, box_corners
from weldplace.cell.meshes import MeshObstacle, grid_pad
from weldplace.cell.meshgrid import capsule_clearance
from weldplace.cell.obstacles import Box, obstacle_names
from weldplace.cell.placement import placement_pose
from weldplace.objective import collision_reference as cref


def seam_record(problem) -> dict:
    """``n_points`` and ``spacing_mm`` (the seam's length over its n − 1 gaps)."""
    n = problem.seam.n
    return {"n_points": n, "spacing_mm": 1e3 * problem.seam.length / max(n - 1, 1)}


def spacing_record(problem, S_P: float | None) -> dict:
    """``mean_S`` (S_P / n, None where S_P is) with `seam_record`: S_P compares only at
    equal spacing, the mean S across spacings."""
    n = problem.seam.n
    return {"mean_S": None if S_P is None else float(S_P) / n, **seam_record(problem)}


def reach_margins(robot, q: np.ndarray) -> np.ndarray:
    """``(n,)`` [m]: how far the wrist centre lies inside the reachable annulus at each of
    the joint angles ``q (n, 6)`` [rad] (§3: its distance D from joint 2 in the arm plane,
    ``D² = a2² + L3² + 2 a2 L3 cos β``, β = q3 + offset3 + ψ, within
    ``[|a2 − L3|, a2 + L3]``)."""
    a2, L3 = float(robot.a[2]), math.hypot(robot.a[3], robot.d[3])
    psi = math.atan2(-robot.d[3], robot.a[3])
    cb = np.cos(q[:, 2] + robot.offset[2] + psi)
    D = np.sqrt(np.maximum(a2 * a2 + L3 * L3 + 2 * a2 * L3 * cb, 0.0))
    return np.minimum(a2 + L3 - D, D - abs(a2 - L3))


def capsule_clearances(
    problem, P: np.ndarray, q: np.ndarray, Tw: np.ndarray | None = None
) -> dict[str, tuple[float, int]]:
    """Per target (``"fixture"``, ``"floor"``, each obstacle by name) the smallest clearance
    [m] of the arm and tool capsules over the joint angles ``q (n, 6)`` and the point
    (0-based) where it is; exact (`collision_reference`, each target's search cut off at the
    best found so far), meshes within their grid's bound (`cell.meshgrid`). The workpiece
    frame is placed by ``P``, or given as ``Tw (4, 4)`` (a positioner's, at this pose)."""
    Tw = placement_pose(np.asarray(P, dtype=float)) if Tw is None else np.asarray(Tw, float)
    cell, fixture = problem.cell, problem.seam.fixture
    names = obstacle_names(cell.obstacles)
    best = {"floor": (math.inf, -1)}
    if fixture is not None:
        best["fixture"] = (math.inf, -1)
    best |= {name: (math.inf, -1) for name in names}
    inv_w = np.linalg.inv(Tw)
    if fixture is not None:
        lo, hi = np.asarray(fixture[0]), np.asarray(fixture[1])
    poses = [
        np.linalg.inv(cref.obstacle_pose(o)) if isinstance(o, Box) else None for o in cell.obstacles
    ]
    pad = grid_pad(problem.kernel_input.caps, cell.collision_margin)
    grids = {o.name: o.grid(pad) for o in cell.obstacles if isinstance(o, MeshObstacle)}
    for i in range(len(q)):
        for _, a, b, r in cref.capsule_ends(problem.robot, q[i]):
            c = min(a[2], b[2]) - r
            if c < best["floor"][0]:
                best["floor"] = (c, i)
            if fixture is not None:
                la, lb = inv_w[:3, :3] @ a + inv_w[:3, 3], inv_w[:3, :3] @ b + inv_w[:3, 3]
                d = cref.segment_min(
                    lambda p: cref.box_signed_distance(p, lo, hi), la, lb, best["fixture"][0] + r
                )
                if d - r < best["fixture"][0]:
                    best["fixture"] = (d - r, i)
            for o, name, inv in zip(cell.obstacles, names, poses, strict=True):
                cut = best[name][0] + r
                if isinstance(o, MeshObstacle):  # its kernel grid, within its bound
                    T = np.linalg.inv(o.pose if o.frame == "base" else Tw @ o.pose)
                    la, lb = T[:3, :3] @ a + T[:3, 3], T[:3, :3] @ b + T[:3, 3]
                    d = r + capsule_clearance(grids[name], la, lb, r, best[name][0])
                elif inv is not None:
                    la, lb = inv[:3, :3] @ a + inv[:3, 3], inv[:3, :3] @ b + inv[:3, 3]
                    h = 0.5 * np.array(o.size)
                    d = cref.segment_min(
                        lambda p, h=h: cref.box_signed_distance(p, -h, h), la, lb, cut
                    )
                else:
                    shift = np.array([o.centre[0], o.centre[1], 0.0])
                    d = cref.segment_min(
                        lambda p, o=o: cref.cylinder_signed_distance(
                            p, o.radius, o.base_z, o.base_z + o.height
                        ),
                        a - shift,
                        b - shift,
                        cut,
                    )
                if d - r < best[name][0]:
                    best[name] = (d - r, i)
    return best


def placement_margins(problem, P: np.ndarray, ev, row: int = 0) -> dict:
    """The margins of placement ``P (6,)`` evaluated as ``ev`` (`Problem.evaluate`, its
    ``row``), for JSON: None where a check does not apply (no reachable point, the cell or
    the collision check off). Points are 1-based as in the per-point table."""
    robot = problem.robot
    q = ev.q[row]
    ok = np.all(np.isfinite(q), axis=1)
    out: dict = {"reachable_points": int(ok.sum())}
    if ok.any():
        qq = q[ok]
        idx = np.flatnonzero(ok)
        lo, hi = robot.qlim[:, 0], robot.qlim[:, 1]
        m = np.minimum(qq - lo, hi - qq)
        k = np.argmin(m, axis=0)
        out["joint_margin_deg"] = [float(np.rad2deg(m[k[j], j])) for j in range(6)]
        out["joint_margin_point"] = [int(idx[k[j]]) + 1 for j in range(6)]
        r = reach_margins(robot, qq)
        out["reach_margin_mm"] = float(1e3 * r.min())
        out["reach_margin_point"] = int(idx[int(np.argmin(r))]) + 1
    else:
        out |= dict.fromkeys(
            ("joint_margin_deg", "joint_margin_point", "reach_margin_mm", "reach_margin_point")
        )
    cell = problem.cell
    if cell.enabled:
        Tw = placement_pose(np.asarray(P, dtype=float))
        pts = problem.seam.points @ Tw[:3, :3].T + Tw[:3, 3]
        H, R = cell.keepout_height, cell.keepout_radius
        inside = (pts[:, 2] >= 0) & (pts[:, 2] <= H)
        d = float(np.min(np.hypot(pts[inside, 0], pts[inside, 1]), initial=math.inf))
        floor = float(pts[:, 2].min())
        if problem.seam.fixture is not None:
            box = np.ascontiguousarray(problem.seam.fixture, dtype=float)
            corners = box_corners(
                np.ascontiguousarray(Tw[:3, :3]), np.ascontiguousarray(Tw[:3, 3]), box
            )
            d = min(d, float(box_axis_distance(corners, H)))
            floor = min(floor, float(corners[:, 2].min()))
        out["keepout_clearance_mm"] = 1e3 * (d - R) if math.isfinite(d) else None
        out["floor_clearance_mm"] = 1e3 * floor
    else:
        out["keepout_clearance_mm"] = out["floor_clearance_mm"] = None
    if problem.collision_checked and ok.any():
        cl = capsule_clearances(problem, P, q[ok])
        idx = np.flatnonzero(ok)
        out["clearance_mm"] = {name: 1e3 * c for name, (c, _) in cl.items()}
        out["clearance_point"] = {name: int(idx[i]) + 1 for name, (_, i) in cl.items()}
    else:
        out["clearance_mm"] = out["clearance_point"] = None
    return out


def margins_lines(m: dict, names: list[str]) -> list[str]:
    """The margins as text lines for the terminal and the report (``names``: the joints)."""
    lines = []
    if m["joint_margin_deg"] is not None:
        parts = ", ".join(
            f"{n} {v:.3f}° (point {p})"
            for n, v, p in zip(names, m["joint_margin_deg"], m["joint_margin_point"], strict=True)
        )
        lines.append(f"joint margin to the limits: {parts}")
        lines.append(
            f"reach margin {m['reach_margin_mm']:.1f} mm (wrist centre inside the arm's "
            f"annulus, point {m['reach_margin_point']})"
        )
    if m["keepout_clearance_mm"] is not None:
        lines.append(f"keep-out clearance {m['keepout_clearance_mm']:.1f} mm (fixture and seam)")
    if m["floor_clearance_mm"] is not None:
        lines.append(f"above the floor {m['floor_clearance_mm']:.1f} mm (fixture and seam)")
    if m["clearance_mm"]:
        parts = ", ".join(
            f"{k} {v:.1f} mm (point {m['clearance_point'][k]})"
            for k, v in m["clearance_mm"].items()
        )
        lines.append(f"arm/tool clearance: {parts}")
    return lines
