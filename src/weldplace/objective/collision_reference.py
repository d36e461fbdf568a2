"""Plain reference for obstacles and arm/tool collision, one placement at a time.

Independent of the compiled `cell.distance`, `cell.obstacles` and `cell.collision`:
segment distances by dense sampling of the convex distance along the segment, then
repeated finer sampling around the best sample; box–box penetration from the convex hull
of the Minkowski difference (scipy); meshes by trimesh's exact point-to-mesh distance at
dense points; link frames from `robot.kinematics.fkine_all`. Slow; the tests tie the
kernel to it.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from weldplace.cell.meshes import MeshObstacle
from weldplace.cell.obstacles import Box
from weldplace.robot.capsules import TOOL_FRAME

#: samples along a segment, then the refinement: each step samples the bracket around the
#: best sample at `REFINE` + 1 points and keeps the two gaps beside the best (a convex
#: function's minimum lies there), shrinking it 16-fold: 12 steps take a 1 m segment's
#: 1 cm bracket to about 1e-16 m
SAMPLES, REFINE, REFINE_STEPS = 201, 32, 12


def box_signed_distance(p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Signed distance of points ``p (..., 3)`` to the axis-aligned box ``[lo, hi]``: the
    distance to the nearest point of the box outside, minus the depth to the nearest face
    inside."""
    p = np.asarray(p, dtype=float)
    out = np.linalg.norm(p - np.clip(p, lo, hi), axis=-1)
    depth = np.minimum(np.min(p - lo, axis=-1), np.min(hi - p, axis=-1))
    return np.where(out > 0.0, out, -depth)


def cylinder_signed_distance(p: np.ndarray, radius: float, z0: float, z1: float) -> np.ndarray:
    """Signed distance of points ``p (..., 3)`` to the cylinder on the z axis, ``radius``,
    ``z0 ≤ z ≤ z1``."""
    p = np.asarray(p, dtype=float)
    rho = np.hypot(p[..., 0], p[..., 1])
    out = np.hypot(rho - np.minimum(rho, radius), p[..., 2] - np.clip(p[..., 2], z0, z1))
    depth = np.minimum(radius - rho, np.minimum(p[..., 2] - z0, z1 - p[..., 2]))
    return np.where(out > 0.0, out, -depth)


def segment_min(f, a: np.ndarray, b: np.ndarray, cutoff: float = math.inf) -> float:
    """Smallest value of the convex, 1-Lipschitz ``f(points (k, 3))`` on the segment
    ``a → b``: the best of `SAMPLES` samples, then `REFINE_STEPS` finer samplings of the
    bracket around the best. When even the samples' lower bound (best − half the sample
    gap) is ``cutoff`` or more, the best sample is returned as is."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    ts = np.linspace(0.0, 1.0, SAMPLES)
    vals = f(a + ts[:, None] * (b - a))
    k = int(np.argmin(vals))
    if vals[k] - 0.5 * np.linalg.norm(b - a) / (SAMPLES - 1) >= cutoff:
        return float(vals[k])
    best = float(vals[k])
    for _ in range(REFINE_STEPS):
        ts = np.linspace(ts[max(k - 1, 0)], ts[min(k + 1, len(ts) - 1)], REFINE + 1)
        vals = f(a + ts[:, None] * (b - a))
        k = int(np.argmin(vals))
        best = min(best, float(vals[k]))
    return best


def obstacle_pose(o: Box) -> np.ndarray:
    """The 4×4 pose of a box obstacle's own frame in the base frame."""
    c, s = math.cos(math.radians(o.yaw)), math.sin(math.radians(o.yaw))
    T = np.eye(4)
    T[:2, :2] = [[c, -s], [s, c]]
    T[:3, 3] = o.centre
    return T


def segment_clearances(a, b, radius, Tw, fixture, obstacles, cutoff=math.inf) -> dict:
    """Clearance [m] of the capsule ``a → b`` (base frame), ``radius``, to the fixture box
    (``fixture`` lo/hi in the workpiece frame placed by ``Tw``, or None), each obstacle and
    the floor, keyed ``"fixture"``, ``"floor"`` and the obstacle names; exact below
    ``cutoff`` (`segment_min`)."""
    cut = cutoff + radius
    out = {"floor": min(a[2], b[2]) - radius}
    if fixture is not None:
        inv = np.linalg.inv(Tw)
        la, lb = inv[:3, :3] @ a + inv[:3, 3], inv[:3, :3] @ b + inv[:3, 3]
        lo, hi = np.asarray(fixture[0]), np.asarray(fixture[1])
        out["fixture"] = segment_min(lambda p: box_signed_distance(p, lo, hi), la, lb, cut) - radius
    for o in obstacles:
        if isinstance(o, MeshObstacle):
            out[o.name] = mesh_segment_min(o, Tw, a, b, cut) - radius
            continue
        if isinstance(o, Box):
            inv = np.linalg.inv(obstacle_pose(o))
            la, lb = inv[:3, :3] @ a + inv[:3, 3], inv[:3, :3] @ b + inv[:3, 3]
            h = 0.5 * np.array(o.size)
            d = segment_min(lambda p, h=h: box_signed_distance(p, -h, h), la, lb, cut)
        else:
            shift = np.array([o.centre[0], o.centre[1], 0.0])
            d = segment_min(
                lambda p, o=o: cylinder_signed_distance(p, o.radius, o.base_z, o.base_z + o.height),
                a - shift,
                b - shift,
                cut,
            )
        out[o.name] = d - radius
    return out


#: the spacing [m] of the exact distances along a segment in `mesh_segment_min`
MESH_SAMPLE = 0.002


def mesh_segment_min(o: MeshObstacle, Tw: np.ndarray, a, b, cutoff=math.inf) -> float:
    """Smallest exact signed distance [m] (trimesh) from the segment ``a → b`` (base frame)
    to mesh obstacle ``o`` (placed by ``Tw`` if in the workpiece frame), sampled every
    `MESH_SAMPLE` (so within half of it of the true minimum); ``inf`` where its bounding
    sphere is ``cutoff`` or more away."""
    import trimesh

    mesh = o.mesh().copy()
    mesh.apply_transform(o.pose if o.frame == "base" else Tw @ o.pose)
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    centre = 0.5 * (mesh.bounds[0] + mesh.bounds[1])
    radius = 0.5 * float(np.linalg.norm(mesh.bounds[1] - mesh.bounds[0]))
    L = float(np.linalg.norm(b - a))
    if np.linalg.norm(0.5 * (a + b) - centre) - radius - 0.5 * L >= cutoff:
        return math.inf
    s = np.linspace(0.0, 1.0, max(2, math.ceil(L / MESH_SAMPLE) + 1))[:, None]
    return float(np.min(-trimesh.proximity.signed_distance(mesh, a + s * (b - a))))


def capsule_ends(robot, q: np.ndarray) -> list[tuple[int, np.ndarray, np.ndarray, float]]:
    """``(frame, a, b, radius)`` of every capsule of ``robot`` at joint angles ``q`` [rad],
    ends in the base frame [m]."""
    frames = robot.fkine_all(q)  # frames 1-6, then the TCP
    out = []
    for row in robot.capsules:
        f = int(row[0])
        T = frames[6 if f == TOOL_FRAME else f - 1]
        out.append((f, T[:3, :3] @ row[1:4] + T[:3, 3], T[:3, :3] @ row[4:7] + T[:3, 3], row[7]))
    return out


def point_clearance_reference(problem, q: np.ndarray, Tw: np.ndarray, cutoff=math.inf):
    """Smallest clearance [m] of the robot's capsules at ``q`` and ``(frame, target name)``;
    exact below ``cutoff``."""
    best = (math.inf, None)
    for f, a, b, r in capsule_ends(problem.robot, q):
        cl = segment_clearances(a, b, r, Tw, problem.seam.fixture, problem.cell.obstacles, cutoff)
        for name, c in cl.items():
            if c < best[0]:
                best = (c, (f, name))
    return best


def box_box_depth_reference(corners_a: np.ndarray, corners_b: np.ndarray) -> float:
    """Penetration depth [m] of two boxes given by their corners ``(8, 3)``: the distance
    from the origin to the boundary of the hull of the Minkowski difference; 0 if apart."""
    from scipy.spatial import ConvexHull

    diff = (corners_a[:, None, :] - corners_b[None, :, :]).reshape(-1, 3)
    eq = ConvexHull(diff).equations  # n·x + c ≤ 0 inside, |n| = 1
    return max(0.0, float(np.min(-eq[:, 3])))


def box_corners_of(o: Box) -> np.ndarray:
    h = 0.5 * np.array(o.size)
    local = np.array(list(itertools.product(*zip(-h, h, strict=True))))
    T = obstacle_pose(o)
    return local @ T[:3, :3].T + T[:3, 3]
