"""Meshes as obstacles, the build side: a closed triangle mesh read (`load_mesh`) and its
signed-distance grid (`mesh_grid`, `MeshGrid`), which `cell.meshes` keeps per process and
on disk; `cell.meshgrid` holds the compiled lookups the kernel reads and their error bound.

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
``√3 h`` of the truth. `cell.meshgrid.grid_distance` (compiled) interpolates trilinearly
from the flat layout the kernel reads (`cell.meshgrid.pack_grids`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.cell.meshgrid import AXIS_STEP
from weldplace.errors import InputError
from weldplace.jitcache import njit

#: the most grid points one mesh may take (memory: 8 bytes each)
MAX_GRID_POINTS = 20_000_000
#: the version of `mesh_grid`'s output: grids cached on disk by another are built again
GRID_VERSION = 1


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
