"""Compiled cell check of the workpiece-frame meshes: like the fixture box
(`cell.keepout.cell_violation`, `cell.obstacles.obstacle_intrusions`), a mesh that moves
with the placement must stay above the floor, out of the robot base keep-out cylinder and
out of the base-frame boxes and cylinders.

Sampled, not exact: the mesh's probe points (its vertices and points every grid step along
its edges, `cell.meshes.probe_points`, placed by the placement) are tested exactly against
the floor, the keep-out cylinder and each obstacle; and points every grid step along the
obstacle's edges (a box's 12 edges; a cylinder's axis and its two rims, the keep-out's
too) are looked up in the mesh's signed-distance grid (`cell.meshgrid.grid_distance`,
within its stated bound). Where two solids overlap, an edge of one passes through the
other: caught, but for overlaps thinner than the step. The floor is exact (a mesh's lowest
point is a vertex).
"""

from __future__ import annotations

import math

from weldplace.cell.distance import point_box
from weldplace.cell.meshgrid import (
    ROW_BOX,
    ROW_FRAME,
    ROW_H,
    ROW_R,
    ROW_SPHERE,
    ROW_T,
    ROW_VERTS,
    WORKPIECE,
    box_edge_point,
    box_edge_steps,
    grid_distance,
    to_mesh_frame,
)
from weldplace.cell.obstacles import to_box_frame
from weldplace.jitcache import njit


@njit(cache=True, inline="always")
def _placed(row, Rf, tf, x, y, z):
    """A point of a `WORKPIECE` mesh's own frame in the base frame (its pose, then the
    placement ``Rf``, ``tf``)."""
    wx = row[ROW_R] * x + row[ROW_R + 1] * y + row[ROW_R + 2] * z + row[ROW_T]
    wy = row[ROW_R + 3] * x + row[ROW_R + 4] * y + row[ROW_R + 5] * z + row[ROW_T + 1]
    wz = row[ROW_R + 6] * x + row[ROW_R + 7] * y + row[ROW_R + 8] * z + row[ROW_T + 2]
    return (
        Rf[0, 0] * wx + Rf[0, 1] * wy + Rf[0, 2] * wz + tf[0],
        Rf[1, 0] * wx + Rf[1, 1] * wy + Rf[1, 2] * wz + tf[1],
        Rf[2, 0] * wx + Rf[2, 1] * wy + Rf[2, 2] * wz + tf[2],
    )


@njit(cache=True, inline="always")
def _depth_at(row, values, Rf, tf, x, y, z):
    """How deep [m] the base-frame point ``x, y, z`` lies in the mesh (0 outside), by the
    grid's lookup; no lookup outside the mesh's bounding box."""
    px, py, pz = to_mesh_frame(row, Rf, tf, (x, y, z))
    if not (
        row[ROW_BOX] <= px <= row[ROW_BOX + 3]
        and row[ROW_BOX + 1] <= py <= row[ROW_BOX + 4]
        and row[ROW_BOX + 2] <= pz <= row[ROW_BOX + 5]
    ):
        return 0.0
    return max(0.0, -grid_distance(row, values, px, py, pz))


@njit(cache=True)
def _cylinder_in_mesh(row, values, Rf, tf, cx, cy, z0, r, H):
    """How deep [m] the vertical cylinder (axis ``cx, cy``, ``z0`` to ``z0 + H``, radius
    ``r``) reaches into the mesh, seen from the cylinder: ``r`` where a point of its axis
    (every grid step) lies in the mesh (the mesh then reaches the axis), else the deepest
    point of its two rims (every grid step) in the mesh (a lower bound)."""
    step = row[ROW_H]
    na = max(1, math.ceil(H / step))
    for k in range(na + 1):
        if _depth_at(row, values, Rf, tf, cx, cy, z0 + H * k / na) > 0.0:
            return r
    worst = 0.0
    nr = max(8, math.ceil(2.0 * math.pi * r / step))
    for k in range(nr):
        a = 2.0 * math.pi * k / nr
        x, y = cx + r * math.cos(a), cy + r * math.sin(a)
        worst = max(worst, _depth_at(row, values, Rf, tf, x, y, z0))
        worst = max(worst, _depth_at(row, values, Rf, tf, x, y, z0 + H))
    return worst


@njit(cache=True)
def _box_in_mesh(row, values, Rf, tf, ob):
    """The deepest point [m] of box obstacle ``ob``'s 12 edges (`Box.row`; every grid
    step) in the mesh."""
    half = (ob[0], ob[1], ob[2])
    c, s = ob[6], ob[7]
    step = row[ROW_H]
    worst = 0.0
    for e in range(12):
        ns = box_edge_steps(half, e, step)
        for k in range(ns + 1):
            lx, ly, lz = box_edge_point(half, e, k, ns)
            x, y, z = c * lx - s * ly + ob[3], s * lx + c * ly + ob[4], lz + ob[5]
            worst = max(worst, _depth_at(row, values, Rf, tf, x, y, z))
    return worst


@njit(cache=True)
def workpiece_mesh_violation(rows, values, vertices, Rf, tf, radius, height, boxes, cyls):
    """How deep [m] the `WORKPIECE` meshes of ``rows`` (`meshgrid.pack_grids`; probe points
    ``vertices`` in each mesh's own frame), placed by ``Rf``, ``tf``, break the cell: the
    floor depth plus the keep-out depth (cylinder ``radius``, floor to ``height``) plus
    each box and cylinder obstacle's intrusion (``boxes``, ``cyls``: `obstacle_arrays`),
    each the deepest over the meshes, as `cell_violation` and `obstacle_intrusions` add
    the fixture box's (see the module for what is sampled). 0 without workpiece meshes."""
    floor, keep = 0.0, 0.0
    obst = 0.0
    for m in range(rows.shape[0]):
        row = rows[m]
        if row[ROW_FRAME] != WORKPIECE:
            continue
        sx, sy, sz = _placed(row, Rf, tf, row[ROW_SPHERE], row[ROW_SPHERE + 1], row[ROW_SPHERE + 2])
        sr = row[ROW_SPHERE + 3]
        low = sz - sr < 0.0
        near = math.hypot(sx, sy) - sr < radius and sz - sr <= height and sz + sr >= 0.0
        if not (low or near):
            continue
        first, count = int(row[ROW_VERTS]), int(row[ROW_VERTS + 1])
        for v in range(first, first + count):
            x, y, z = _placed(row, Rf, tf, vertices[v, 0], vertices[v, 1], vertices[v, 2])
            floor = max(floor, -z)
            if near and 0.0 <= z <= height:
                keep = max(keep, radius - math.sqrt(x * x + y * y))
        if near:
            keep = max(keep, _cylinder_in_mesh(row, values, Rf, tf, 0.0, 0.0, 0.0, radius, height))
    for j in range(boxes.shape[0]):
        ob = boxes[j]
        worst = 0.0
        for m in range(rows.shape[0]):
            row = rows[m]
            if row[ROW_FRAME] != WORKPIECE:
                continue
            sp = _placed(row, Rf, tf, row[ROW_SPHERE], row[ROW_SPHERE + 1], row[ROW_SPHERE + 2])
            bx, by, bz = to_box_frame(ob, sp[0], sp[1], sp[2])
            if point_box(bx, by, bz, ob[0], ob[1], ob[2]) >= row[ROW_SPHERE + 3]:
                continue  # the mesh's bounding sphere clears the box
            first, count = int(row[ROW_VERTS]), int(row[ROW_VERTS + 1])
            for v in range(first, first + count):
                x, y, z = _placed(row, Rf, tf, vertices[v, 0], vertices[v, 1], vertices[v, 2])
                bx, by, bz = to_box_frame(ob, x, y, z)
                worst = max(worst, -point_box(bx, by, bz, ob[0], ob[1], ob[2]))
            worst = max(worst, _box_in_mesh(row, values, Rf, tf, ob))
        obst += worst
    for j in range(cyls.shape[0]):
        cy = cyls[j]
        worst = 0.0
        for m in range(rows.shape[0]):
            row = rows[m]
            if row[ROW_FRAME] != WORKPIECE:
                continue
            sp = _placed(row, Rf, tf, row[ROW_SPHERE], row[ROW_SPHERE + 1], row[ROW_SPHERE + 2])
            sr = row[ROW_SPHERE + 3]
            dz = sp[2] - cy[2]
            if math.hypot(sp[0] - cy[0], sp[1] - cy[1]) - sr >= cy[3] or dz + sr < 0.0:
                continue  # the mesh's bounding sphere clears the cylinder
            if dz - sr > cy[4]:
                continue
            first, count = int(row[ROW_VERTS]), int(row[ROW_VERTS + 1])
            for v in range(first, first + count):
                x, y, z = _placed(row, Rf, tf, vertices[v, 0], vertices[v, 1], vertices[v, 2])
                if 0.0 <= z - cy[2] <= cy[4]:
                    worst = max(worst, cy[3] - math.hypot(x - cy[0], y - cy[1]))
            worst = max(worst, _cylinder_in_mesh(row, values, Rf, tf, cy[0], cy[1], cy[2],
                                                 cy[3], cy[4]))  # fmt: skip
        obst += worst
    return floor + keep + obst
