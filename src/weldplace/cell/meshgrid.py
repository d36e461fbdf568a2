"""Meshes as obstacles, the library side: a signed-distance grid per mesh and its compiled
trilinear lookup, with a stated error bound.

`mesh_grid` samples the signed distance ``f`` of a closed triangle mesh (negative inside) on
a regular grid of spacing ``h`` that reaches ``pad`` beyond the mesh's bounding box: exact
within `BAND` · h of the surface (`_band`: each triangle's box widened by that is scanned
with an exact point–triangle distance), the sign from trimesh's ray test
(`Trimesh.contains`, as `trimesh.proximity.signed_distance` takes it) at the grid points
within ``h`` of the surface and once per connected region of the others (two neighbouring
points farther than ``h`` from the surface lie on the same side). Beyond the band, lower
bounds: with ``D`` the grid distance to the band and ``B`` its width, ``f ≥ D + B − √3 h``
outside and ``−f ≤ D + B`` inside (the nearest surface point is reached through the level
set ``|f| = B − (√3/2) h``, which the band's grid points cover to ``(√3/2) h``), each within
``√3 h`` of the truth. `grid_distance` (compiled) interpolates trilinearly from the flat
layout the kernel reads (`pack_grids`).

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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.cell.distance import segment_box_apart
from weldplace.errors import InputError
from weldplace.jitcache import njit

#: the most grid points one mesh may take (memory: 8 bytes each)
MAX_GRID_POINTS = 20_000_000
#: the version of `mesh_grid`'s output: grids cached on disk by another are built again
GRID_VERSION = 1
#: the step along a capsule's axis, in grid spacings (`segment_clearance`)
AXIS_STEP = 0.5
#: columns of a mesh's row in `pack_grids`: frame (0 base, 1 workpiece), the rotation (row-major)
#: and translation of the mesh's own frame in that frame, the grid's origin, spacing, pad,
#: shape, offset into the flat values, bounding sphere (centre in the mesh frame, radius),
#: the step along an axis, the first and the number of its vertices in the vertex array, the
#: mesh's bounding box (lo, hi in its own frame)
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
ROW_SPHERE, ROW_STEP, ROW_VERTS, ROW_BOX, ROW_WIDTH = 22, 26, 27, 29, 35
#: a mesh's frame: the robot base, or the workpiece (it moves with the placement)
BASE, WORKPIECE = 0, 1


@dataclass(frozen=True, eq=False)
class MeshGrid:
    """A signed-distance grid of one mesh, SI units, in the mesh's own frame.

    Attributes
    ----------
    origin : (3,) [m]
        The grid's lowest corner (the point of index (0, 0, 0)).
    h : float [m]
        Grid spacing.
    values : (nx, ny, nz) [m]
        Signed distance at the grid points, negative inside the mesh.
    pad : float [m]
        How far the grid reaches beyond the mesh's bounding box.
    sphere : (4,) [m]
        The mesh's bounding sphere: centre, radius.
    """

    origin: np.ndarray
    h: float
    values: np.ndarray
    pad: float
    sphere: np.ndarray

    @property
    def box(self) -> np.ndarray:
        """``(2, 3)`` [m]: the mesh's bounding box (the grid's less ``pad``)."""
        hi = self.origin + self.h * (np.array(self.values.shape) - 1)
        return np.stack([self.origin + self.pad, hi - self.pad])

    @property
    def bound(self) -> float:
        """The interpolation error bound inside the grid, ``(√3 / 2) h`` [m]."""
        return 0.5 * math.sqrt(3.0) * self.h

    @property
    def capsule_bound(self) -> float:
        """The error bound of `segment_clearance`, ``bound + AXIS_STEP · h / 2`` [m]."""
        return self.bound + 0.5 * AXIS_STEP * self.h


def load_mesh(path: str | Path, scale: float = 1.0, where: str = ""):
    """A closed triangle mesh (STL, OBJ, PLY, … as trimesh reads them; STEP/IGES bodies
    tessellated with OpenCASCADE), its coordinates times ``scale`` (file unit → m).

    Raises
    ------
    InputError
        The file is missing, unreadable, holds no triangles or is not closed (a signed
        distance needs an inside); the message starts with ``where`` (e.g. the case key).
    """
    import trimesh

    path = Path(path)
    head = f"{where}: " if where else ""
    if not path.is_file():
        raise InputError(f"{head}{path}: no such mesh file")
    try:
        if path.suffix.lower() in (".step", ".stp", ".iges", ".igs"):
            mesh = _cad_mesh(path)
        else:
            mesh = trimesh.load(path, force="mesh")
    except InputError:
        raise
    except Exception as exc:  # trimesh raises many kinds on broken files
        raise InputError(f"{head}{path}: not a readable mesh ({type(exc).__name__})") from None
    if len(getattr(mesh, "faces", ())) == 0:
        raise InputError(f"{head}{path}: the mesh holds no triangles")
    if not mesh.is_watertight:
        raise InputError(
            f"{head}{path}: the mesh is not closed (watertight): it has no inside for a "
            "signed distance",
            "close the holes in CAD or export the solid",
        )
    if scale != 1.0:
        mesh = mesh.copy()
        mesh.apply_scale(scale)
    return mesh


def _cad_mesh(path: Path):
    """The solids of a STEP or IGES file as one trimesh [mm, as OpenCASCADE reads them],
    tessellated to 0.1 mm chordal deviation."""
    import trimesh
    from OCP.BRep import BRep_Tool
    from OCP.BRepMesh import BRepMesh_IncrementalMesh
    from OCP.IFSelect import IFSelect_RetDone
    from OCP.IGESControl import IGESControl_Reader
    from OCP.STEPControl import STEPControl_Reader
    from OCP.TopAbs import TopAbs_FACE, TopAbs_REVERSED
    from OCP.TopExp import TopExp_Explorer
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS

    step = path.suffix.lower() in (".step", ".stp")
    reader = STEPControl_Reader() if step else IGESControl_Reader()
    if reader.ReadFile(str(path)) != IFSelect_RetDone:
        raise InputError(f"{path}: not a readable {'STEP' if step else 'IGES'} file")
    reader.TransferRoots()
    shape = reader.OneShape()
    BRepMesh_IncrementalMesh(shape, 0.1, False, 0.5, True)
    verts, faces = [], []
    exp = TopExp_Explorer(shape, TopAbs_FACE)
    while exp.More():
        face = (getattr(TopoDS, "Face_s", None) or TopoDS.Face)(exp.Current())
        loc = TopLoc_Location()
        tri = BRep_Tool.Triangulation_s(face, loc)
        if tri is not None:
            T = loc.Transformation()
            base = sum(len(v) for v in verts)
            pts = []
            for i in range(1, tri.NbNodes() + 1):
                p = tri.Node(i).Transformed(T)
                pts.append((p.X(), p.Y(), p.Z()))
            verts.append(pts)
            flip = face.Orientation() == TopAbs_REVERSED
            for i in range(1, tri.NbTriangles() + 1):
                a, b, c = tri.Triangle(i).Get()
                faces.append((base + a - 1, base + c - 1, base + b - 1) if flip else
                             (base + a - 1, base + b - 1, base + c - 1))  # fmt: skip
        exp.Next()
    if not faces:
        return trimesh.Trimesh()
    v = np.concatenate([np.asarray(x, float) for x in verts])
    return trimesh.Trimesh(v, np.asarray(faces, np.int64), process=True)


# --- exact point-to-mesh distance: a bounding-volume hierarchy, compiled ---------------------


@njit(cache=True, inline="always")
def _triangle_distance2(p, tri):
    """Squared distance from ``p (3,)`` to the triangle ``tri (3, 3)`` (rows: corners)
    (Ericson, Real-Time Collision Detection §5.1.5: the closest point by Voronoi regions)."""
    ax, ay, az = tri[0, 0], tri[0, 1], tri[0, 2]
    abx, aby, abz = tri[1, 0] - ax, tri[1, 1] - ay, tri[1, 2] - az
    acx, acy, acz = tri[2, 0] - ax, tri[2, 1] - ay, tri[2, 2] - az
    apx, apy, apz = p[0] - ax, p[1] - ay, p[2] - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return apx * apx + apy * apy + apz * apz  # vertex a
    bpx, bpy, bpz = apx - abx, apy - aby, apz - abz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bpx * bpx + bpy * bpy + bpz * bpz  # vertex b
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:  # edge ab
        v = d1 / (d1 - d3)
        qx, qy, qz = apx - v * abx, apy - v * aby, apz - v * abz
        return qx * qx + qy * qy + qz * qz
    cpx, cpy, cpz = apx - acx, apy - acy, apz - acz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cpx * cpx + cpy * cpy + cpz * cpz  # vertex c
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:  # edge ac
        w = d2 / (d2 - d6)
        qx, qy, qz = apx - w * acx, apy - w * acy, apz - w * acz
        return qx * qx + qy * qy + qz * qz
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:  # edge bc
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        qx = bpx - w * (acx - abx)
        qy = bpy - w * (acy - aby)
        qz = bpz - w * (acz - abz)
        return qx * qx + qy * qy + qz * qz
    den = 1.0 / (va + vb + vc)  # inside the face
    v, w = vb * den, vc * den
    qx, qy, qz = apx - v * abx - w * acx, apy - v * aby - w * acy, apz - v * abz - w * acz
    return qx * qx + qy * qy + qz * qz


@njit(cache=True)
def _band(tris, origin, h, shape, B):
    """Squared distance from every grid point ``origin + h · (i, j, k)`` (flat) to the
    triangles ``tris (T, 3, 3)`` where it is at most ``B`` [m] (exact there: the nearest
    triangle's box widened by ``B`` holds the point), ``inf`` elsewhere."""
    nx, ny, nz = shape[0], shape[1], shape[2]
    out = np.full(nx * ny * nz, np.inf)
    p = np.empty(3)
    lim = np.empty((3, 2), dtype=np.int64)
    for t in range(tris.shape[0]):
        for k in range(3):
            lo = min(tris[t, 0, k], tris[t, 1, k], tris[t, 2, k]) - B
            hi = max(tris[t, 0, k], tris[t, 1, k], tris[t, 2, k]) + B
            lim[k, 0] = max(0, math.ceil((lo - origin[k]) / h))
            lim[k, 1] = min(shape[k] - 1, math.floor((hi - origin[k]) / h))
        tri = tris[t]
        for i in range(lim[0, 0], lim[0, 1] + 1):
            p[0] = origin[0] + h * i
            for j in range(lim[1, 0], lim[1, 1] + 1):
                p[1] = origin[1] + h * j
                row = (i * ny + j) * nz
                for k in range(lim[2, 0], lim[2, 1] + 1):
                    p[2] = origin[2] + h * k
                    d2 = _triangle_distance2(p, tri)
                    if d2 < out[row + k]:
                        out[row + k] = d2
    return out


#: the band [grid spacings] about the surface where the grid holds exact distances
BAND = 3.0


def mesh_grid(mesh, h: float, pad: float | None = None) -> MeshGrid:
    """The signed-distance grid of ``mesh`` (a closed trimesh) at spacing ``h`` [m],
    reaching ``pad`` [m] (default ``2 h``) beyond its bounding box."""
    from scipy import ndimage

    if not h > 0.0:
        raise InputError(f"mesh grid spacing must be > 0 m, got {h}")
    pad = 2.0 * h if pad is None else float(pad)
    lo, hi = np.asarray(mesh.bounds[0]) - pad, np.asarray(mesh.bounds[1]) + pad
    shape = tuple(math.ceil((hi[k] - lo[k]) / h) + 1 for k in range(3))
    if math.prod(shape) > MAX_GRID_POINTS:
        raise InputError(
            f"a mesh grid of {shape[0]} × {shape[1]} × {shape[2]} points at {h * 1e3:g} mm "
            f"exceeds {MAX_GRID_POINTS:,} points",
            "use a coarser grid spacing (grid_mm)",
        )
    tris = np.ascontiguousarray(mesh.triangles, dtype=float)
    B = BAND * h
    d2 = _band(tris, lo, float(h), np.array(shape, dtype=np.int64), B).reshape(shape)
    band = d2 <= B * B
    d = np.sqrt(np.where(band, d2, 0.0))
    inside = np.zeros(shape, dtype=bool)
    near = band & (d <= h)  # within a spacing of the surface: the ray test at each
    idx = np.argwhere(near)
    if len(idx):
        inside[near] = mesh.contains(lo + h * idx)
    labels, count = ndimage.label(~near)  # the others: one ray test per connected region
    if count:
        first = ndimage.minimum(np.arange(labels.size).reshape(shape), labels,
                                np.arange(1, count + 1)).astype(np.int64)  # fmt: skip
        at = np.stack(np.unravel_index(first, shape), axis=1)
        side = np.concatenate([[False], mesh.contains(lo + h * at)])
        inside |= side[labels] & ~near
    if not band.all():  # beyond the band: lower bounds from the distance to it (docstring)
        far = ndimage.distance_transform_edt(~band, sampling=h)
        d = np.where(band, d, np.where(inside, far + B, far + B - math.sqrt(3.0) * h))
    values = np.where(inside, -d, d)
    centre = 0.5 * (np.asarray(mesh.bounds[0]) + np.asarray(mesh.bounds[1]))
    radius = float(np.max(np.linalg.norm(np.asarray(mesh.vertices) - centre, axis=1)))
    return MeshGrid(lo, float(h), values, pad, np.array([*centre, radius]))


# --- the kernel's side: flat layout, lookup, capsule clearance --------------------------------


def pack_grids(items) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rows (m, ROW_WIDTH), values (N,), vertices (V, 3))``: the kernel's layout of
    ``items``, each ``(frame, pose (4, 4), MeshGrid, vertices (k, 3))`` (frame `BASE` or
    `WORKPIECE`; the pose places the mesh's own frame in that frame; the vertices in it)."""
    rows, chunks, verts, offset, nv = [], [], [], 0, 0
    for frame, pose, g, v in items:
        pose = np.asarray(pose, dtype=float)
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
        rows.append(row)
        chunks.append(np.ascontiguousarray(g.values, dtype=float).reshape(-1))
        verts.append(np.asarray(v, dtype=float).reshape(-1, 3))
        offset += g.values.size
        nv += len(v)
    values = np.concatenate(chunks) if chunks else np.zeros(0)
    vertices = np.concatenate(verts) if verts else np.zeros((0, 3))
    return np.array(rows, dtype=float).reshape(-1, ROW_WIDTH), values, vertices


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
    hx, hy, hz = (
        0.5 * (box[1, 0] - box[0, 0]),
        0.5 * (box[1, 1] - box[0, 1]),
        0.5 * (box[1, 2] - box[0, 2]),
    )
    cx, cy, cz = (
        0.5 * (box[1, 0] + box[0, 0]),
        0.5 * (box[1, 1] + box[0, 1]),
        0.5 * (box[1, 2] + box[0, 2]),
    )
    half = (hx, hy, hz)
    gx = Rf[0, 0] * cx + Rf[0, 1] * cy + Rf[0, 2] * cz + tf[0]
    gy = Rf[1, 0] * cx + Rf[1, 1] * cy + Rf[1, 2] * cz + tf[1]
    gz = Rf[2, 0] * cx + Rf[2, 1] * cy + Rf[2, 2] * cz + tf[2]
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
            or _boxes_apart(row, Rf, (gx, gy, gz), half)
        ):  # no probe point in the fixture box, no point of its edges in the mesh's box
            total += worst
            continue
        first, count = int(row[ROW_VERTS]), int(row[ROW_VERTS + 1])
        for v in range(first, first + count):  # mesh vertices in the fixture box
            x, y, z = to_base(row, vertices[v, 0], vertices[v, 1], vertices[v, 2])
            dx, dy, dz = x - tf[0], y - tf[1], z - tf[2]
            lx = Rf[0, 0] * dx + Rf[1, 0] * dy + Rf[2, 0] * dz - cx
            ly = Rf[0, 1] * dx + Rf[1, 1] * dy + Rf[2, 1] * dz - cy
            lz = Rf[0, 2] * dx + Rf[1, 2] * dy + Rf[2, 2] * dz - cz
            qx, qy, qz = abs(lx) - hx, abs(ly) - hy, abs(lz) - hz
            worst = max(worst, -max(qx, max(qy, qz)))
        step = row[ROW_H]
        for e in range(12):  # the box's edges in the mesh
            ax = e // 4  # the edge runs along this axis; the other two at ± their half size
            s1 = 1.0 if e % 2 == 1 else -1.0
            s2 = 1.0 if (e // 2) % 2 == 1 else -1.0
            L = 2.0 * half[ax]
            ns = max(1, math.ceil(L / step))
            for k in range(ns + 1):
                u = -half[ax] + L * k / ns
                if ax == 0:
                    lx, ly, lz = u, s1 * hy, s2 * hz
                elif ax == 1:
                    lx, ly, lz = s1 * hx, u, s2 * hz
                else:
                    lx, ly, lz = s1 * hx, s2 * hy, u
                lx, ly, lz = lx + cx, ly + cy, lz + cz
                x = Rf[0, 0] * lx + Rf[0, 1] * ly + Rf[0, 2] * lz + tf[0]
                y = Rf[1, 0] * lx + Rf[1, 1] * ly + Rf[1, 2] * lz + tf[1]
                z = Rf[2, 0] * lx + Rf[2, 1] * ly + Rf[2, 2] * lz + tf[2]
                px, py, pz = to_mesh_frame(row, Rf, tf, (x, y, z))
                if _in_box(row, px, py, pz):
                    worst = max(worst, -grid_distance(row, values, px, py, pz))
        total += worst
    return total


@njit(cache=True, inline="always")
def _boxes_apart(row, Rf, g, half):
    """Whether a `BASE` mesh's bounding box (its own frame) and the fixture box (centre
    ``g`` and half sizes ``half``, tuples; axes the columns of ``Rf``) are apart, by more
    than 1 µm along one of their six face normals (separating axes; a conservative test:
    False where it cannot tell)."""
    hm = (
        0.5 * (row[ROW_BOX + 3] - row[ROW_BOX]),
        0.5 * (row[ROW_BOX + 4] - row[ROW_BOX + 1]),
        0.5 * (row[ROW_BOX + 5] - row[ROW_BOX + 2]),
    )
    mx, my, mz = to_base(
        row, row[ROW_BOX] + hm[0], row[ROW_BOX + 1] + hm[1], row[ROW_BOX + 2] + hm[2]
    )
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
            if abs(u[0] * d[0] + u[1] * d[1] + u[2] * d[2]) > ra + rb + 1e-6:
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
