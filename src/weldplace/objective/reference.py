"""Plain, obviously-correct evaluation of one placement, pose by pose.

Uses the numpy IK (`robot.ik.ikine_a`), forward kinematics and the textbook indices
(`stability.indices.pose_indices`) and brute-force geometry for the cell. Slow; it exists
so the tests can hold the compiled kernel (`objective.kernel`) to it.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from weldplace.cell.placement import placement_pose
from weldplace.geometry import wrap_angle
from weldplace.objective import between_reference
from weldplace.objective import collision_reference as cref
from weldplace.objective.codes import Failure
from weldplace.objective.problem import AUTO, CELL_WEIGHT, Problem
from weldplace.robot.ik import configuration_index, wrist_centre
from weldplace.stability.deflection import pose_deflection
from weldplace.stability.indices import pose_indices
from weldplace.tolerances import ANGLE_TOL, CELL_TOL, TIE_TOL


@dataclass
class ReferenceResult:
    S_P: float
    feasible: bool
    ik_violations: int
    jumps: int
    collisions: int
    cell_violation: float
    violation: float
    configuration: int
    min_theta5_deg: float
    q: np.ndarray  #: (n, 6) [rad], followed along the seam
    S: np.ndarray  #: (n,)
    indices: np.ndarray  #: (n, 5) L_e [N/µm], L_a2, L_a3 [m], S, |theta5| [rad] (NaN: unreachable)
    excess: float  #: summed reach deficit and excess [rad] of the failing points
    reason: np.ndarray  #: (n,) first failure code per point (a `Failure`)
    reason_joint: np.ndarray  #: (n,) joint index of a limit or jump, else −1
    reason_amount: np.ndarray  #: (n,) reach deficit, [rad] past the limit / jump, clearance [m]
    #: (n, 5) deviation along feed, lateral, plunge, its norm [m], tilt error [rad] (model.md §9)
    deviation: np.ndarray
    max_lateral: float  #: largest |lateral deviation| over reachable points [m] (NaN: none)

    @property
    def point_ok(self) -> np.ndarray:
        return self.reason == Failure.OK


def reference_evaluate(problem: Problem, P: np.ndarray) -> ReferenceResult:
    """Evaluate one placement ``P : (6,)`` [m, °] the slow way."""
    seam = problem.seam
    T = placement_pose(np.asarray(P, dtype=float)) @ seam.poses
    configs = (
        range(8) if problem.configuration == AUTO else [configuration_index(problem.configuration)]
    )
    cell = cell_violation_reference(problem, P) if problem.cell.enabled else 0.0
    best = None
    for k in configs:
        res = _one_configuration(problem, T, k, P)
        key = (0.0, -res[0]) if res[1] == 0 else (1.0 + res[1] + res[2], 0.0)
        if best is None or _better(key, best[0]):
            best = (key, k, res)
    _, k, (S_P, n_fail, excess, q, ind, why, th5, dev) = best
    cell_bad = cell > CELL_TOL
    feasible = n_fail == 0 and not cell_bad
    violation = 0.0 if feasible else n_fail + excess + (CELL_WEIGHT * cell if cell_bad else 0.0)
    jumps = int(np.sum(why[0] == Failure.JUMP))
    collisions = int(np.sum(why[0] == Failure.COLLISION))
    return ReferenceResult(
        S_P=S_P,
        feasible=feasible,
        ik_violations=n_fail - jumps - collisions,
        jumps=jumps,
        collisions=collisions,
        cell_violation=cell,
        violation=violation,
        configuration=k,
        min_theta5_deg=th5,
        q=q,
        S=ind[:, 3],
        indices=ind,
        excess=excess,
        reason=why[0],
        reason_joint=why[1],
        reason_amount=why[2],
        deviation=dev,
        max_lateral=float(np.nanmax(np.abs(dev[:, 1]))) if np.isfinite(dev).any() else math.nan,
    )


def _better(key, best) -> bool:
    """``key < best`` with ties within `TIE_TOL` relative kept by the earlier configuration."""
    t0 = TIE_TOL * max(1.0, abs(best[0]))
    if key[0] < best[0] - t0:
        return True
    return abs(key[0] - best[0]) <= t0 and key[1] < best[1] - TIE_TOL * max(1.0, abs(best[1]))


def _one_configuration(problem: Problem, T: np.ndarray, k: int, P: np.ndarray):
    robot = problem.robot
    n = len(T)
    q = np.full((n, 6), np.nan)
    ind = np.full((n, 5), np.nan)
    dev = np.full((n, 5), np.nan)
    reach = np.zeros(n, dtype=bool)
    excess = np.zeros(n)
    theta5 = []
    for i in range(n):
        sol = robot.ikine_a(T[i])
        if sol.reachable[k]:
            reach[i] = True
            q[i] = sol.q[k]
            pi = pose_indices(robot, q[i], problem.force)
            ind[i, :4] = pi.L_e, pi.L_a2, pi.L_a3, pi.S
            ind[i, 4] = abs(wrap_angle(q[i, 4] + robot.offset[4]))
            theta5.append(ind[i, 4])
            d = pose_deflection(robot, q[i], problem.force, problem.torque)
            dev[i] = *d.tool, d.norm, d.tilt
        else:
            excess[i] = _reach_deficit(problem, T[i], shoulder=k // 4)
    why = (
        np.where(reach, Failure.OK, Failure.UNREACHABLE).astype(np.int8),
        np.full(n, -1, dtype=np.int8),
        excess.copy(),
    )
    _follow(q, reach, robot.qlim, math.radians(problem.max_step_deg), why, excess)
    if problem.check_between:  # between the points (objective.between_reference)
        between_reference.segment_limits(problem, q, reach, why, excess)
        if _collision_on(problem):
            Tw = placement_pose(np.asarray(P, dtype=float))
            between_reference.collide(problem, Tw, q, reach, why, excess)
    else:
        _collide(problem, P, q, why, excess)
    fail = why[0] != Failure.OK
    S_P = float(np.sum(ind[reach, 3]))
    th5 = math.degrees(min(theta5)) if theta5 else math.inf
    return S_P, int(fail.sum()), float(excess[fail].sum()), q, ind, why, th5, dev


def _collide(problem: Problem, P: np.ndarray, q, why, excess) -> None:
    """Capsule clearance below the margin at points that are otherwise fine: `COLLISION`
    (joint: frame + 8 × target: 0 fixture, 1 floor, 2 + k obstacle k in kernel order)."""
    from weldplace.cell.obstacles import obstacle_names

    cell = problem.cell
    if not _collision_on(problem):
        return
    names = obstacle_names(cell.obstacles)
    Tw = placement_pose(np.asarray(P, dtype=float))
    for i in np.flatnonzero(why[0] == Failure.OK):
        c, (frame, name) = cref.point_clearance_reference(problem, q[i], Tw, cell.collision_margin)
        if c < cell.collision_margin:
            target = {"fixture": 0, "floor": 1}.get(name, None)
            target = 2 + names.index(name) if target is None else target
            why[0][i], why[1][i], why[2][i] = Failure.COLLISION, frame + 8 * target, c
            excess[i] += cell.collision_margin - c


def _collision_on(problem: Problem) -> bool:
    cell = problem.cell
    return bool(cell.enabled and cell.collision and problem.robot.capsules is not None)


def _reach_deficit(problem: Problem, T: np.ndarray, shoulder: int) -> float:
    """``|cos β| − 1`` of the elbow triangle: how far the wrist centre is out of reach."""
    r = problem.robot
    w = wrist_centre(r, T)
    d1, a1, a2, L3 = r.d[0], r.a[1], r.a[2], math.hypot(r.a[3], r.d[3])
    radial = math.hypot(w[0], w[1]) * (1.0 if shoulder == 0 else -1.0)
    cb = ((radial - a1) ** 2 + (w[2] - d1) ** 2 - a2**2 - L3**2) / (2 * a2 * L3)
    return abs(cb) - 1.0


def _follow(q, ok, qlim, max_step, why, excess) -> None:
    """Unwrap each joint along the seam, shift by whole turns into the limits, flag jumps.

    ``why = (code, joint, amount)`` keeps the first reason each point fails: unreachable
    before a joint limit before a jump, and the lowest joint among equals.
    """

    def mark(i, kind, j, value):
        if why[0][i] == Failure.OK or kind < why[0][i]:
            why[0][i], why[1][i], why[2][i] = kind, j, value

    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return
    for j in range(6):
        raw = q[idx, j]
        steps = [
            (raw[t] - raw[t - 1] + math.pi) % (2 * math.pi) - math.pi for t in range(1, len(raw))
        ]
        u = np.concatenate([[raw[0]], raw[0] + np.cumsum(steps)])
        for t, d in enumerate(steps, start=1):
            if abs(d) > max_step:
                mark(idx[t], Failure.JUMP, j, abs(d))
                excess[idx[t]] += abs(d) - max_step
        lo, hi = qlim[j]
        shifts = [
            kk
            for kk in range(-3, 4)
            if u.min() + 2 * math.pi * kk >= lo - ANGLE_TOL
            and u.max() + 2 * math.pi * kk <= hi + ANGLE_TOL
        ]
        if shifts:
            kk = min(shifts, key=lambda s: (abs(u[0] + 2 * math.pi * s), s))
        else:
            kk = round((0.5 * (lo + hi) - 0.5 * (u.min() + u.max())) / (2 * math.pi))
        val = u + 2 * math.pi * kk
        q[idx, j] = val
        over = np.maximum(lo - val, val - hi)
        for t in np.flatnonzero(over > ANGLE_TOL):
            mark(idx[t], Failure.LIMIT, j, over[t])
            excess[idx[t]] += over[t]


def cell_violation_reference(problem: Problem, P: np.ndarray) -> float:
    """Floor depth + keep-out depth [m], by brute force over the box ∩ slab vertices."""
    cell, seam = problem.cell, problem.seam
    Tw = placement_pose(np.asarray(P, dtype=float))
    pts = seam.points @ Tw[:3, :3].T + Tw[:3, 3]
    floor = max(0.0, float(-pts[:, 2].min()))
    H, R = cell.keepout_height, cell.keepout_radius
    inside = (pts[:, 2] >= 0) & (pts[:, 2] <= H)
    cyl = max([0.0, *(R - np.hypot(pts[inside, 0], pts[inside, 1]))])
    corners = world = None
    if seam.fixture is not None:
        lo, hi = seam.fixture
        corners = np.array(list(itertools.product(*zip(lo, hi, strict=True))))
        world = corners @ Tw[:3, :3].T + Tw[:3, 3]
        floor = max(floor, float(-world[:, 2].min()))
        cyl = max(cyl, R - _slab_distance(corners, world, H))
    extra = 0.0
    if problem.check_between:  # the seam's segments too (objective.between_reference)
        extra = between_reference.seam_keepout(pts, R, H)
    depths = sum(_obstacle_depths(cell.obstacles, corners, world, pts))
    return floor + cyl + extra + depths + _workpiece_mesh_depths(cell, Tw)


#: the spacing [m] of the reference's samples along edges, axes and rims
SAMPLE_STEP = 0.002


def _workpiece_mesh_depths(cell, Tw) -> float:
    """The cell violation [m] of the workpiece-frame meshes placed by ``Tw``, as
    `cell.meshcell.workpiece_mesh_violation` defines it, by trimesh's exact distances at
    denser samples (`SAMPLE_STEP`): the floor depth (the lowest vertex), the keep-out depth
    and each box and cylinder obstacle's, each the deepest over the meshes of: the mesh's
    vertices and edge points in the shape; the shape's edges (a box's 12; a cylinder's axis,
    which counts its radius, and its two rims) in the mesh."""
    import trimesh

    from weldplace.cell.meshes import MeshObstacle, probe_points
    from weldplace.cell.obstacles import Box

    meshes = []
    for o in cell.obstacles:
        if isinstance(o, MeshObstacle) and o.frame == "workpiece":
            m = o.mesh().copy()
            m.apply_transform(Tw @ o.pose)
            meshes.append((m, probe_points(m, SAMPLE_STEP)))
    if not meshes:
        return 0.0

    def inside(points) -> float:  # the deepest of ``points`` in any mesh (0 outside)
        d = [trimesh.proximity.signed_distance(m, points).max(initial=0.0) for m, _ in meshes]
        return max(0.0, *d)

    def cylinder(centre, z0, r, H) -> float:  # the vertices and edges in it, it in the mesh
        depth = 0.0
        for _, v in meshes:
            p = v - np.array([centre[0], centre[1], z0])
            held = (p[:, 2] >= 0.0) & (p[:, 2] <= H)
            depth = max(depth, *(r - np.hypot(p[held, 0], p[held, 1])))
        z = np.linspace(z0, z0 + H, max(2, math.ceil(H / SAMPLE_STEP) + 1))
        if inside(np.column_stack([np.full_like(z, centre[0]), np.full_like(z, centre[1]), z])) > 0:
            return r
        a = np.linspace(0.0, 2.0 * math.pi, max(8, math.ceil(2 * math.pi * r / SAMPLE_STEP)))
        rim = np.column_stack([centre[0] + r * np.cos(a), centre[1] + r * np.sin(a)])
        for h in (z0, z0 + H):
            depth = max(depth, inside(np.column_stack([rim, np.full(len(a), h)])))
        return depth

    floor = max(0.0, *(-float(v[:, 2].min()) for _, v in meshes))
    total = floor + cylinder((0.0, 0.0), 0.0, cell.keepout_radius, cell.keepout_height)
    for o in cell.obstacles:
        if isinstance(o, MeshObstacle):
            continue
        if isinstance(o, Box):
            T = cref.obstacle_pose(o)
            h = 0.5 * np.array(o.size)
            inv = np.linalg.inv(T)
            depth = 0.0
            for _, v in meshes:
                local = v @ inv[:3, :3].T + inv[:3, 3]
                depth = max(depth, *(-cref.box_signed_distance(local, -h, h)))
            c = cref.box_corners_of(o)
            for a, b in itertools.combinations(range(8), 2):
                local = (np.array([c[a], c[b]]) - T[:3, 3]) @ T[:3, :3]
                if np.count_nonzero(np.abs(local[0] - local[1]) > 1e-12) == 1:  # an edge
                    k = max(2, math.ceil(np.linalg.norm(c[b] - c[a]) / SAMPLE_STEP) + 1)
                    s = np.linspace(0.0, 1.0, k)[:, None]
                    depth = max(depth, inside(c[a] + s * (c[b] - c[a])))
        else:
            depth = cylinder(o.centre, o.base_z, o.radius, o.height)
        total += depth
    return total


def _obstacle_depths(obstacles, corners, world, pts) -> list[float]:
    """Intrusion [m] of the placed fixture (``corners`` local, ``world`` placed; None if no
    box) and seam points ``pts`` into each obstacle."""
    from weldplace.cell.meshes import MeshObstacle
    from weldplace.cell.obstacles import Box

    out = []
    for o in obstacles:
        if isinstance(o, MeshObstacle):
            out.append(_mesh_depth(o, corners, world, pts))
            continue
        if isinstance(o, Box):
            T = cref.obstacle_pose(o)
            h = 0.5 * np.array(o.size)
            inv = np.linalg.inv(T)
            local = pts @ inv[:3, :3].T + inv[:3, 3]
            depth = max([0.0, *(-cref.box_signed_distance(p, -h, h) for p in local)])
            if world is not None:
                depth = max(depth, cref.box_box_depth_reference(world, cref.box_corners_of(o)))
        else:
            shift = np.array([o.centre[0], o.centre[1], o.base_z])
            p = pts - shift
            inside = (p[:, 2] >= 0) & (p[:, 2] <= o.height)
            depth = max([0.0, *(o.radius - np.hypot(p[inside, 0], p[inside, 1]))])
            if world is not None:
                depth = max(depth, o.radius - _slab_distance(corners, world - shift, o.height))
        out.append(depth)
    return out


def _mesh_depth(o, corners, world, pts) -> float:
    """Intrusion [m] of the placed fixture and the seam points into a base-frame mesh, as
    `cell.meshgrid.mesh_intrusion` defines it, by trimesh's exact distance: the deepest seam
    point, mesh vertex inside the box and point of the box's edges (every 2 mm) inside the
    mesh; 0 for a workpiece mesh."""
    import trimesh

    if o.frame != "base":
        return 0.0
    mesh = o.mesh().copy()
    mesh.apply_transform(o.pose)
    probe = [pts]
    depth = 0.0
    if world is not None:
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        R, t = _box_frame(corners, world)
        local = (np.asarray(mesh.vertices) - t) @ R
        depth = max([0.0, *(-cref.box_signed_distance(local, lo, hi))])
        for a, b in itertools.combinations(range(8), 2):
            if np.count_nonzero(corners[a] != corners[b]) == 1:  # an edge of the box
                k = max(2, math.ceil(np.linalg.norm(world[b] - world[a]) / 0.002) + 1)
                s = np.linspace(0.0, 1.0, k)[:, None]
                probe.append(world[a] + s * (world[b] - world[a]))
    inside = trimesh.proximity.signed_distance(mesh, np.concatenate(probe))  # + inside
    return max(depth, float(inside.max(initial=0.0)))


def _box_frame(corners, world):
    """``(R, t)`` with ``world = corners @ R.T + t`` (a rigid map of the box's corners)."""
    c0, w0 = corners.mean(axis=0), world.mean(axis=0)
    U, _, Vt = np.linalg.svd((world - w0).T @ (corners - c0))
    R = U @ Vt
    return R, w0 - R @ c0


def _slab_distance(corners, world, H) -> float:
    """Distance from the z axis to the part of the placed box with ``0 ≤ z ≤ H`` (inf if
    none): brute force over corners in the slab and edge crossings of its planes."""
    verts = [c for c in world if 0.0 <= c[2] <= H]
    for a, b in itertools.combinations(range(8), 2):
        if np.count_nonzero(corners[a] != corners[b]) != 1:
            continue  # not an edge of the box
        for z0 in (0.0, H):
            za, zb = world[a, 2], world[b, 2]
            if (za - z0) * (zb - z0) < 0:
                verts.append(world[a] + (z0 - za) / (zb - za) * (world[b] - world[a]))
    return _distance_to_hull_2d(np.array(verts)[:, :2]) if verts else math.inf


def _cross(u, v) -> float:
    return float(u[0] * v[1] - u[1] * v[0])


def _distance_to_hull_2d(Q: np.ndarray) -> float:
    """Distance from the origin to conv(Q): 0 inside a triangle of Q, else the nearest segment."""
    n = len(Q)
    for a, b, c in itertools.combinations(range(n), 3):
        d1 = _cross(Q[b] - Q[a], -Q[a])
        d2 = _cross(Q[c] - Q[b], -Q[b])
        d3 = _cross(Q[a] - Q[c], -Q[c])
        area = abs(_cross(Q[b] - Q[a], Q[c] - Q[a]))
        if area > 1e-18 and (
            (d1 >= 0 and d2 >= 0 and d3 >= 0) or (d1 <= 0 and d2 <= 0 and d3 <= 0)
        ):
            return 0.0
    best = min(float(np.hypot(*q)) for q in Q)
    for a, b in itertools.combinations(range(n), 2):
        e = Q[b] - Q[a]
        t = np.clip(-(Q[a] @ e) / (e @ e), 0.0, 1.0) if e @ e > 0 else 0.0
        best = min(best, float(np.hypot(*(Q[a] + t * e))))
    return best
