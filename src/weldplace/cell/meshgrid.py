"""Meshes as obstacles, the kernel's side: the compiled trilinear lookup of a mesh's
signed-distance grid (`cell.meshbuild` builds the grids), the flat layout the kernel reads
(`pack_grids`), the capsule clearance and the fixture's intrusion, with a stated error bound.

**Error bound.** The signed distance ``f`` is 1-Lipschitz, and trilinear interpolation at a
point ``x`` of a cell is a convex combination of the corner values, ``Σ w_j f(c_j)`` with
``Σ w_j = 1``; so ``|f(x) − Σ w_j f(c_j)| ≤ Σ w_j |x − c_j| ≤ (√3 / 2) h`` (`MeshGrid.bound`)
where the corners are exact (``|f(x)| ≤ (BAND − √3) h``), and the lookup lies in
``[f − (3√3/2) h, f + (√3/2) h]`` beyond (the corner values are lower bounds within
``√3 h``). Outside the grid the lookup returns the distance to the grid's box plus ``pad``,
a lower bound of the true distance (the mesh lies ``pad`` inside the box).

`segment_clearance` takes the least lookup over points along a capsule's segment, minus its
radius, stepping ``s = h / 2`` where the lookup is near the least value so far and farther
where it cannot be (``f(y) ≥ f(p) − |y − p|``: a step of ``lookup(p) − least`` skips no point
whose true distance is below ``least − bound``). The clearance it reports is never more than
``bound + s / 2 = (√3/2 + 1/4) h`` (`MeshGrid.capsule_bound`) above the true clearance (the
unsafe side of a collision check), and, where the segment lies in the grid, never more than
``bound`` (axis within the band) or ``(3√3/2) h`` (beyond) below it.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from weldplace.cell.distance import segment_box_apart
from weldplace.jitcache import njit

if TYPE_CHECKING:
    from weldplace.cell.meshbuild import MeshGrid

#: the step along a capsule's axis, in grid spacings (`segment_clearance`)
AXIS_STEP = 0.5
#: columns of a mesh's row in `pack_grids`: frame (0 base, 1 workpiece), the rotation (row-major)
#: and translation of the mesh's own frame in that frame, the grid's origin, spacing, pad,
#: shape, offset into the flat values, bounding sphere (centre in the mesh frame, radius),
#: the step along an axis, the first and the number of its vertices in the vertex array, the
#: mesh's bounding box (lo, hi in its own frame), the offset of its probe buckets in the flat
#: values and their number (`BUCKETS`)
ROW_FRAME, ROW_R, ROW_T, ROW_ORIGIN, ROW_H, ROW_PAD, ROW_SHAPE, ROW_OFFSET = (
    0,
    1,
    10,
    13,
    16,
    17,
    18,
    21,
)
ROW_SPHERE, ROW_STEP, ROW_VERTS, ROW_BOX, ROW_BUCKETS, ROW_WIDTH = 22, 26, 27, 29, 35, 37
#: a mesh's probe points (its vertices) are sorted into up to BUCKETS³ buckets of its box;
#: each non-empty one is stored after the mesh's grid values as BUCKET_WIDTH numbers: the
#: first of its points (index into the vertex array), their number, their bounding box
#: (lo, hi in the mesh's frame). `mesh_intrusion` visits only the buckets not apart from
#: the fixture box.
BUCKETS, BUCKET_WIDTH = 8, 8
#: a mesh's frame: the robot base, or the workpiece (it moves with the placement)
BASE, WORKPIECE = 0, 1


# --- the kernel's side: flat layout, lookup, capsule clearance --------------------------------


def pack_grids(items) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rows (m, ROW_WIDTH), values (N,), vertices (V, 3))``: the kernel's layout of
    ``items``, each ``(frame, pose (4, 4), MeshGrid, vertices (k, 3))`` (frame `BASE` or
    `WORKPIECE`; the pose places the mesh's own frame in that frame; the vertices in it)."""
    rows, chunks, verts, offset, nv = [], [], [], 0, 0
    for frame, pose, g, v in items:
        pose = np.asarray(pose, dtype=float)
        v, table = _buckets(np.asarray(v, dtype=float).reshape(-1, 3), g.box, nv)
        row = np.zeros(ROW_WIDTH)
        row[ROW_FRAME] = frame
        row[ROW_R : ROW_R + 9] = pose[:3, :3].reshape(-1)
        row[ROW_T : ROW_T + 3] = pose[:3, 3]
        row[ROW_ORIGIN : ROW_ORIGIN + 3] = g.origin
        row[ROW_H], row[ROW_PAD] = g.h, g.pad
        row[ROW_SHAPE : ROW_SHAPE + 3] = g.values.shape
        row[ROW_OFFSET] = offset
        row[ROW_SPHERE : ROW_SPHERE + 4] = g.sphere
        row[ROW_STEP] = AXIS_STEP * g.h
        row[ROW_VERTS], row[ROW_VERTS + 1] = nv, len(v)
        row[ROW_BOX : ROW_BOX + 6] = g.box.reshape(-1)
        row[ROW_BUCKETS], row[ROW_BUCKETS + 1] = offset + g.values.size, len(table)
        rows.append(row)
        chunks += [np.ascontiguousarray(g.values, dtype=float).reshape(-1), table.reshape(-1)]
        verts.append(v)
        offset += g.values.size + table.size
        nv += len(v)
    values = np.concatenate(chunks) if chunks else np.zeros(0)
    vertices = np.concatenate(verts) if verts else np.zeros((0, 3))
    return np.array(rows, dtype=float).reshape(-1, ROW_WIDTH), values, vertices


def _buckets(v: np.ndarray, box: np.ndarray, first: int) -> tuple[np.ndarray, np.ndarray]:
    """The points ``v (k, 3)`` sorted by bucket of ``box (2, 3)`` (`BUCKETS` per axis) and
    the table ``(b, BUCKET_WIDTH)`` of the non-empty buckets (their points' indices counted
    from ``first``)."""
    if len(v) == 0:
        return v, np.zeros((0, BUCKET_WIDTH))
    lo, hi = box[0], box[1]
    cell = np.clip(((v - lo) / np.maximum(hi - lo, 1e-12) * BUCKETS).astype(int), 0, BUCKETS - 1)
    key = (cell[:, 0] * BUCKETS + cell[:, 1]) * BUCKETS + cell[:, 2]
    order = np.argsort(key, kind="stable")
    v, key = v[order], key[order]
    starts = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
    ends = np.r_[starts[1:], len(v)]
    table = np.empty((len(starts), BUCKET_WIDTH))
    for b, (a, e) in enumerate(zip(starts, ends, strict=True)):
        table[b, 0], table[b, 1] = first + a, e - a
        table[b, 2:5], table[b, 5:8] = v[a:e].min(axis=0), v[a:e].max(axis=0)
    return np.ascontiguousarray(v), table


@njit(cache=True, inline="always")
def grid_distance(row, values, x, y, z):
    """Signed distance [m] at the point ``x, y, z`` of the mesh's own frame by trilinear
    interpolation of its grid (``row``, the flat ``values``: `pack_grids`); outside the
    grid, the distance to its box plus its pad (a lower bound). No allocation."""
    h = row[ROW_H]
    nx, ny, nz = int(row[ROW_SHAPE]), int(row[ROW_SHAPE + 1]), int(row[ROW_SHAPE + 2])
    u = (x - row[ROW_ORIGIN]) / h
    v = (y - row[ROW_ORIGIN + 1]) / h
    w = (z - row[ROW_ORIGIN + 2]) / h
    out = 0.0
    if u < 0.0:
        out += u * u
        u = 0.0
    elif u > nx - 1:
        out += (u - (nx - 1)) ** 2
        u = nx - 1.0
    if v < 0.0:
        out += v * v
        v = 0.0
    elif v > ny - 1:
        out += (v - (ny - 1)) ** 2
        v = ny - 1.0
    if w < 0.0:
        out += w * w
        w = 0.0
    elif w > nz - 1:
        out += (w - (nz - 1)) ** 2
        w = nz - 1.0
    if out > 0.0:
        return h * math.sqrt(out) + row[ROW_PAD]
    i, j, k = min(int(u), nx - 2), min(int(v), ny - 2), min(int(w), nz - 2)
    fx, fy, fz = u - i, v - j, w - k
    base = int(row[ROW_OFFSET])
    sj, si = nz, ny * nz
    o = base + i * si + j * sj + k
    c00 = values[o] * (1 - fx) + values[o + si] * fx
    c10 = values[o + sj] * (1 - fx) + values[o + si + sj] * fx
    c01 = values[o + 1] * (1 - fx) + values[o + si + 1] * fx
    c11 = values[o + sj + 1] * (1 - fx) + values[o + si + sj + 1] * fx
    c0 = c00 * (1 - fy) + c10 * fy
    c1 = c01 * (1 - fy) + c11 * fy
    return c0 * (1 - fz) + c1 * fz


@njit(cache=True, inline="always")
def to_mesh_frame(row, Rf, tf, p):
    """A base-frame point ``p`` (tuple) in the mesh's own frame: through the workpiece
    frame (``Rf``, ``tf``: the placement) for a `WORKPIECE` mesh."""
    x, y, z = p[0], p[1], p[2]
    if row[ROW_FRAME] == WORKPIECE:
        dx, dy, dz = x - tf[0], y - tf[1], z - tf[2]
        x = Rf[0, 0] * dx + Rf[1, 0] * dy + Rf[2, 0] * dz
        y = Rf[0, 1] * dx + Rf[1, 1] * dy + Rf[2, 1] * dz
        z = Rf[0, 2] * dx + Rf[1, 2] * dy + Rf[2, 2] * dz
    return from_parent(row, x, y, z)


@njit(cache=True, inline="always")
def from_parent(row, x, y, z):
    """A point of the mesh's parent frame (base or workpiece, ``row``'s frame) in the
    mesh's own frame (the inverse of `to_base` for a `BASE` mesh)."""
    dx, dy, dz = x - row[ROW_T], y - row[ROW_T + 1], z - row[ROW_T + 2]
    return (
        row[ROW_R] * dx + row[ROW_R + 3] * dy + row[ROW_R + 6] * dz,
        row[ROW_R + 1] * dx + row[ROW_R + 4] * dy + row[ROW_R + 7] * dz,
        row[ROW_R + 2] * dx + row[ROW_R + 5] * dy + row[ROW_R + 8] * dz,
    )


@njit(cache=True, inline="always")
def segment_clearance(row, values, a, b, r, best):
    """Clearance [m] of the capsule ``a → b`` (tuples in the mesh's own frame), radius
    ``r``, from the mesh, where it is below ``best``; else ``best`` (see the module's
    error bound: the least lookup along the segment, minus ``r``)."""
    cx, cy, cz = row[ROW_SPHERE], row[ROW_SPHERE + 1], row[ROW_SPHERE + 2]
    ex, ey, ez = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    L = math.sqrt(ex * ex + ey * ey + ez * ez)
    mx, my, mz = a[0] + 0.5 * ex - cx, a[1] + 0.5 * ey - cy, a[2] + 0.5 * ez - cz
    if math.sqrt(mx * mx + my * my + mz * mz) - row[ROW_SPHERE + 3] - 0.5 * L - r >= best:
        return best  # the bounding spheres clear by more than the best so far
    least = best + r  # on the distance of the axis
    g = 0.0  # the segment's box against the mesh's: a lower bound of its distance
    for k in range(3):
        lo, hi = row[ROW_BOX + k], row[ROW_BOX + 3 + k]
        d = max(min(a[k], b[k]) - hi, lo - max(a[k], b[k]), 0.0)
        g += d * d
    if g > 0.0 and (least <= 0.0 or g >= least * least):
        return best
    # the segment's exact distance to the mesh's box (in the mesh's frame), a tighter lower
    # bound of its distance to the mesh: apart by the least so far, no lookup at all
    hx = 0.5 * (row[ROW_BOX + 3] - row[ROW_BOX])
    hy = 0.5 * (row[ROW_BOX + 4] - row[ROW_BOX + 1])
    hz = 0.5 * (row[ROW_BOX + 5] - row[ROW_BOX + 2])
    ox, oy, oz = row[ROW_BOX] + hx, row[ROW_BOX + 1] + hy, row[ROW_BOX + 2] + hz
    g = segment_box_apart((a[0] - ox, a[1] - oy, a[2] - oz), (ex, ey, ez), (hx, hy, hz))
    if g > 0.0 and g >= least:
        return best
    step = row[ROW_STEP]
    inv = 1.0 / L if L > 0.0 else 0.0
    s = 0.0
    while True:
        t = min(s, L) * inv
        x, y, z = a[0] + t * ex, a[1] + t * ey, a[2] + t * ez
        # the distance to the mesh's box bounds the mesh's from below: no lookup (a memory
        # access into a large grid) where that already clears the least so far
        dx = max(row[ROW_BOX] - x, x - row[ROW_BOX + 3], 0.0)
        dy = max(row[ROW_BOX + 1] - y, y - row[ROW_BOX + 4], 0.0)
        dz = max(row[ROW_BOX + 2] - z, z - row[ROW_BOX + 5], 0.0)
        db = math.sqrt(dx * dx + dy * dy + dz * dz)
        if db > 0.0 and db >= least:  # outside the box: f ≥ db there, and 1-Lipschitz
            jump = db - max(least, 0.0)  # (never into the box, where f may be below least)
        else:
            f = grid_distance(row, values, x, y, z)
            least = min(least, f)
            jump = f - least
        if s >= L:
            break
        s += max(step, jump)
    return least - r


@njit(cache=True, inline="always")
def mesh_clearance(rows, values, Rf, tf, a, b, r, best, code, f, first):
    """The capsule ``a → b`` (base frame, tuples), radius ``r``, on frame ``f``, against
    every mesh of ``rows``: ``(clearance, code)`` updated where a mesh comes nearer than
    ``best``; the code is ``f + 8 · (first + m)`` for mesh ``m`` (`collision.TARGET_STRIDE`
    is 8: the meshes' targets follow the boxes' and cylinders')."""
    for m in range(rows.shape[0]):
        row = rows[m]
        la, lb = to_mesh_frame(row, Rf, tf, a), to_mesh_frame(row, Rf, tf, b)
        c = segment_clearance(row, values, la, lb, r, best)
        if c < best:
            best, code = c, f + 8 * (first + m)
    return best, code


@njit(cache=True)
def mesh_intrusion(rows, values, vertices, Rf, tf, box, has_box, pts):
    """How deep [m] the placed fixture box (``box (2, 3)`` lo, hi in the workpiece frame,
    placed by ``Rf``, ``tf``; where ``has_box``) and the seam points ``pts (n, 3)`` (base
    frame) reach into the `BASE` meshes, summed over the meshes (0 where apart; workpiece
    meshes hold the part: fixture and seam may touch them). Per mesh the deepest of: a
    seam point inside it; one of its probe points (``vertices``: its vertices and points
    every grid step along its edges, `cell.meshes.probe_points`) inside the box; a point
    along the box's 12 edges (every grid step) inside the mesh. Where two solids overlap,
    an edge of one passes through the other: caught, but for overlaps thinner than the
    step."""
    half, (cx, cy, cz), (gx, gy, gz) = _placed_box(Rf, tf, box)
    hx, hy, hz = half
    reach = math.sqrt(hx * hx + hy * hy + hz * hz)
    total = 0.0
    for m in range(rows.shape[0]):
        row = rows[m]
        if row[ROW_FRAME] != BASE:
            continue
        worst = 0.0
        for i in range(pts.shape[0]):
            x, y, z = to_mesh_frame(row, Rf, tf, (pts[i, 0], pts[i, 1], pts[i, 2]))
            if _in_box(row, x, y, z):  # (outside the mesh's box it is outside the mesh)
                worst = max(worst, -grid_distance(row, values, x, y, z))
        sx, sy, sz = to_base(row, row[ROW_SPHERE], row[ROW_SPHERE + 1], row[ROW_SPHERE + 2])
        gap = math.sqrt((sx - gx) ** 2 + (sy - gy) ** 2 + (sz - gz) ** 2)
        # the mesh's sphere against the fixture box itself (in the box's frame)
        dx, dy, dz = sx - tf[0], sy - tf[1], sz - tf[2]
        qx = abs(Rf[0, 0] * dx + Rf[1, 0] * dy + Rf[2, 0] * dz - cx) - hx
        qy = abs(Rf[0, 1] * dx + Rf[1, 1] * dy + Rf[2, 1] * dz - cy) - hy
        qz = abs(Rf[0, 2] * dx + Rf[1, 2] * dy + Rf[2, 2] * dz - cz) - hz
        out = math.sqrt(max(qx, 0.0) ** 2 + max(qy, 0.0) ** 2 + max(qz, 0.0) ** 2)
        if (
            not has_box
            or gap >= reach + row[ROW_SPHERE + 3]
            or out >= row[ROW_SPHERE + 3]
            or _boxes_apart(row, Rf, (gx, gy, gz), half, 1e-6)
        ):  # no probe point in the fixture box, no point of its edges in the mesh's box
            total += worst
            continue
        # the fixture box's own bounding box in the mesh's frame: a bucket outside it holds
        # no point of the fixture box (a cheap test before the separating axes)
        flo, fhi = np.full(3, np.inf), np.full(3, -np.inf)
        for c in range(8):
            lx = box[c & 1, 0]
            ly = box[(c >> 1) & 1, 1]
            lz = box[(c >> 2) & 1, 2]
            x = Rf[0, 0] * lx + Rf[0, 1] * ly + Rf[0, 2] * lz + tf[0]
            y = Rf[1, 0] * lx + Rf[1, 1] * ly + Rf[1, 2] * lz + tf[1]
            z = Rf[2, 0] * lx + Rf[2, 1] * ly + Rf[2, 2] * lz + tf[2]
            q = to_mesh_frame(row, Rf, tf, (x, y, z))
            for k in range(3):
                flo[k], fhi[k] = min(flo[k], q[k] - 1e-9), max(fhi[k], q[k] + 1e-9)
        b0 = int(row[ROW_BUCKETS])
        for b in range(int(row[ROW_BUCKETS + 1])):  # mesh vertices in the fixture box
            o = b0 + b * BUCKET_WIDTH
            lo = (values[o + 2], values[o + 3], values[o + 4])
            hi = (values[o + 5], values[o + 6], values[o + 7])
            if (
                lo[0] > fhi[0] or lo[1] > fhi[1] or lo[2] > fhi[2]
                or hi[0] < flo[0] or hi[1] < flo[1] or hi[2] < flo[2]
            ):  # fmt: skip
                continue
            if _aabb_apart(row, Rf, (gx, gy, gz), half, lo, hi, 1e-9):
                continue  # no point of the bucket in the fixture box: none raises worst
            first = int(values[o])
            for v in range(first, first + int(values[o + 1])):
                x, y, z = to_base(row, vertices[v, 0], vertices[v, 1], vertices[v, 2])
                dx, dy, dz = x - tf[0], y - tf[1], z - tf[2]
                lx = Rf[0, 0] * dx + Rf[1, 0] * dy + Rf[2, 0] * dz - cx
                ly = Rf[0, 1] * dx + Rf[1, 1] * dy + Rf[2, 1] * dz - cy
                lz = Rf[0, 2] * dx + Rf[1, 2] * dy + Rf[2, 2] * dz - cz
                qx, qy, qz = abs(lx) - hx, abs(ly) - hy, abs(lz) - hz
                worst = max(worst, -max(qx, max(qy, qz)))
        for e in range(12):  # the box's edges in the mesh
            ns = box_edge_steps(half, e, row[ROW_H])
            k0, k1 = _edge_steps_in_box(row, Rf, tf, half, (cx, cy, cz), e, ns)
            for k in range(k0, k1 + 1):
                px, py, pz = _edge_point_in_mesh(row, Rf, tf, half, (cx, cy, cz), e, k, ns)
                if _in_box(row, px, py, pz):
                    worst = max(worst, -grid_distance(row, values, px, py, pz))
        total += worst
    return total


@njit(cache=True, inline="always")
def _placed_box(Rf, tf, box):
    """The fixture box ``box (2, 3)`` (lo, hi in the workpiece frame) placed by ``Rf``,
    ``tf``: its half sizes and centre in the workpiece frame, its centre in the base frame
    (tuples)."""
    half = (0.5 * (box[1, 0] - box[0, 0]), 0.5 * (box[1, 1] - box[0, 1]),
            0.5 * (box[1, 2] - box[0, 2]))  # fmt: skip
    cx, cy, cz = (0.5 * (box[1, 0] + box[0, 0]), 0.5 * (box[1, 1] + box[0, 1]),
                  0.5 * (box[1, 2] + box[0, 2]))  # fmt: skip
    g = (
        Rf[0, 0] * cx + Rf[0, 1] * cy + Rf[0, 2] * cz + tf[0],
        Rf[1, 0] * cx + Rf[1, 1] * cy + Rf[1, 2] * cz + tf[1],
        Rf[2, 0] * cx + Rf[2, 1] * cy + Rf[2, 2] * cz + tf[2],
    )
    return half, (cx, cy, cz), g


@njit(cache=True, inline="always")
def _edge_point_in_mesh(row, Rf, tf, half, centre, e, k, ns):
    """Step ``k`` of ``ns`` along edge ``e`` of the placed fixture box, in the `BASE`
    mesh's own frame (a tuple)."""
    lx, ly, lz = box_edge_point(half, e, k, ns)
    lx, ly, lz = lx + centre[0], ly + centre[1], lz + centre[2]
    x = Rf[0, 0] * lx + Rf[0, 1] * ly + Rf[0, 2] * lz + tf[0]
    y = Rf[1, 0] * lx + Rf[1, 1] * ly + Rf[1, 2] * lz + tf[1]
    z = Rf[2, 0] * lx + Rf[2, 1] * ly + Rf[2, 2] * lz + tf[2]
    return to_mesh_frame(row, Rf, tf, (x, y, z))


@njit(cache=True, inline="always")
def _edge_steps_in_box(row, Rf, tf, half, centre, e, ns):
    """``(k0, k1)``: the steps of edge ``e`` of the placed fixture box (``ns`` steps,
    `box_edge_point`) that may lie in the `BASE` mesh's box, a step wider on each side
    (the edge clipped to the box, slab by slab, in the mesh's frame); ``k1 < k0``: none.
    The steps left out lie outside the mesh's box, where `mesh_intrusion` looks nothing up."""
    t0, t1 = 0.0, 1.0
    p0 = _edge_point_in_mesh(row, Rf, tf, half, centre, e, 0, ns)
    p1 = _edge_point_in_mesh(row, Rf, tf, half, centre, e, ns, ns)
    for k in range(3):
        lo, hi = row[ROW_BOX + k] - 1e-9, row[ROW_BOX + 3 + k] + 1e-9
        a, d = p0[k], p1[k] - p0[k]
        if abs(d) < 1e-9:  # along the slab: all in or all out
            if a < lo or a > hi:
                return 0, -1
            continue
        ta, tb = (lo - a) / d, (hi - a) / d
        t0, t1 = max(t0, min(ta, tb)), min(t1, max(ta, tb))
    if t0 > t1:
        return 0, -1
    return max(0, math.floor(t0 * ns) - 1), min(ns, math.ceil(t1 * ns) + 1)


@njit(cache=True, inline="always")
def box_edge_steps(half, e, step):
    """The steps along edge ``e`` (0–11) of the box of half sizes ``half`` (a tuple): one at
    least, each at most ``step``."""
    return max(1, math.ceil(2.0 * half[e // 4] / step))


@njit(cache=True, inline="always")
def box_edge_point(half, e, k, ns):
    """Point ``k`` of the ``ns`` steps along edge ``e`` of the box of half sizes ``half``
    centred at 0: the edge runs along axis ``e // 4``, the other two at ± their half size."""
    ax = e // 4
    s1 = 1.0 if e % 2 == 1 else -1.0
    s2 = 1.0 if (e // 2) % 2 == 1 else -1.0
    L = 2.0 * half[ax]
    u = -half[ax] + L * k / ns
    if ax == 0:
        return u, s1 * half[1], s2 * half[2]
    if ax == 1:
        return s1 * half[0], u, s2 * half[2]
    return s1 * half[0], s2 * half[1], u


@njit(cache=True)
def fixture_apart(rows, Rf, tf, box, slack):
    """Whether the fixture box (``box (2, 3)`` lo, hi in the workpiece frame, placed by
    ``Rf``, ``tf``) lies farther than ``slack`` [m] from every `BASE` mesh's bounding box
    along one of their face normals (`_boxes_apart`). A fixture each of whose points moves
    by at most ``slack`` then stays apart from every base mesh: `mesh_intrusion` finds no
    probe point in it and no point of its edges in a mesh's box."""
    half, _, g = _placed_box(Rf, tf, box)
    for m in range(rows.shape[0]):
        if rows[m, ROW_FRAME] == BASE and not _boxes_apart(rows[m], Rf, g, half, slack):
            return False
    return True


@njit(cache=True)
def point_apart(rows, x, y, z, slack):
    """Whether the base-frame point ``x, y, z`` lies farther than ``slack`` [m] from every
    `BASE` mesh's bounding box. A point that moves by at most ``slack`` then stays out of
    every one: `mesh_intrusion` looks nothing up for it."""
    for m in range(rows.shape[0]):
        row = rows[m]
        if row[ROW_FRAME] != BASE:
            continue
        u, v, w = from_parent(row, x, y, z)
        du = max(row[ROW_BOX] - u, 0.0, u - row[ROW_BOX + 3])
        dv = max(row[ROW_BOX + 1] - v, 0.0, v - row[ROW_BOX + 4])
        dw = max(row[ROW_BOX + 2] - w, 0.0, w - row[ROW_BOX + 5])
        if du * du + dv * dv + dw * dw <= slack * slack:
            return False
    return True


@njit(cache=True, inline="always")
def _boxes_apart(row, Rf, g, half, slack):
    """Whether a `BASE` mesh's bounding box (its own frame) and the fixture box (centre
    ``g`` and half sizes ``half``, tuples; axes the columns of ``Rf``) are apart, by more
    than ``slack`` [m] along one of their six face normals (separating axes; a conservative
    test: False where it cannot tell)."""
    lo = (row[ROW_BOX], row[ROW_BOX + 1], row[ROW_BOX + 2])
    hi = (row[ROW_BOX + 3], row[ROW_BOX + 4], row[ROW_BOX + 5])
    return _aabb_apart(row, Rf, g, half, lo, hi, slack)


@njit(cache=True, inline="always")
def _aabb_apart(row, Rf, g, half, lo, hi, slack):
    """`_boxes_apart` for the box ``lo``–``hi`` (tuples) of the `BASE` mesh's own frame."""
    hm = (0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), 0.5 * (hi[2] - lo[2]))
    mx, my, mz = to_base(row, lo[0] + hm[0], lo[1] + hm[1], lo[2] + hm[2])
    d = (mx - g[0], my - g[1], mz - g[2])
    for which in range(2):
        for k in range(3):
            if which == 0:  # a face normal of the fixture
                u = (Rf[0, k], Rf[1, k], Rf[2, k])
            else:  # of the mesh's box: column k of its rotation into the base frame
                u = (row[ROW_R + k], row[ROW_R + 3 + k], row[ROW_R + 6 + k])
            ra, rb = 0.0, 0.0
            for j in range(3):
                ra += half[j] * abs(u[0] * Rf[0, j] + u[1] * Rf[1, j] + u[2] * Rf[2, j])
                mj = (row[ROW_R + j], row[ROW_R + 3 + j], row[ROW_R + 6 + j])
                rb += hm[j] * abs(u[0] * mj[0] + u[1] * mj[1] + u[2] * mj[2])
            if abs(u[0] * d[0] + u[1] * d[1] + u[2] * d[2]) > ra + rb + slack:
                return True
    return False


@njit(cache=True, inline="always")
def _in_box(row, x, y, z):
    """Whether ``x, y, z`` (the mesh's frame) lies in the mesh's bounding box."""
    return (
        row[ROW_BOX] <= x <= row[ROW_BOX + 3]
        and row[ROW_BOX + 1] <= y <= row[ROW_BOX + 4]
        and row[ROW_BOX + 2] <= z <= row[ROW_BOX + 5]
    )


@njit(cache=True, inline="always")
def to_base(row, x, y, z):
    """A point of a `BASE` mesh's own frame in the base frame."""
    return (
        row[ROW_R] * x + row[ROW_R + 1] * y + row[ROW_R + 2] * z + row[ROW_T],
        row[ROW_R + 3] * x + row[ROW_R + 4] * y + row[ROW_R + 5] * z + row[ROW_T + 1],
        row[ROW_R + 6] * x + row[ROW_R + 7] * y + row[ROW_R + 8] * z + row[ROW_T + 2],
    )


def distances(grid: MeshGrid, points: np.ndarray) -> np.ndarray:
    """`grid_distance` at every point of ``points (k, 3)`` [m] (the mesh's own frame)."""
    rows, values, _ = pack_grids([(BASE, np.eye(4), grid, np.zeros((0, 3)))])
    pts = np.asarray(points, dtype=float).reshape(-1, 3)
    return np.array([grid_distance(rows[0], values, *p) for p in pts])


def capsule_clearance(grid: MeshGrid, a, b, r: float, best: float = math.inf) -> float:
    """`segment_clearance` of the capsule ``a → b`` (3,), radius ``r`` [m] (mesh frame)."""
    rows, values, _ = pack_grids([(BASE, np.eye(4), grid, np.zeros((0, 3)))])
    a, b = tuple(map(float, a)), tuple(map(float, b))
    return segment_clearance(rows[0], values, a, b, r, best)
