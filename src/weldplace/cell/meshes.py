"""Mesh obstacles: fixtures, clamps, the part, cell equipment as triangle meshes (STL, OBJ, PLY;
STEP/IGES bodies), in the robot base frame or the workpiece frame (then they move with the
placement), checked in the kernel through their signed-distance grids (`cell.meshgrid`).

A `MeshObstacle` is small and picklable (file, frame, pose, unit, grid spacing): the grid is
built when a problem is packed (`grid`) and kept per process and on disk (`cache_folder`),
keyed by the file's content and the grid's settings.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from weldplace.cell import meshbuild, meshgrid
from weldplace.errors import InputError
from weldplace.files import sha256_file

#: length units of a mesh file [m per unit]
MESH_UNITS = {"mm": 1e-3, "m": 1.0, "inch": 0.0254}
FRAMES = ("base", "workpiece")
#: default grid spacing [mm] (the clearance error bound is (√3/2 + 1/4) of it), made coarser
#: where a grid would pass `AUTO_GRID_POINTS`
DEFAULT_GRID_MM = 5.0
AUTO_GRID_POINTS = 8_000_000
#: how far [m] the grid reaches beyond the largest capsule radius plus the collision margin
PAD_SLACK = 0.1


def _vector(values, what: str) -> tuple[float, float, float]:
    values = tuple(float(v) for v in values)
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise InputError(f"{what} must be 3 finite numbers, got {list(values)}")
    return values


@dataclass(frozen=True)
class MeshObstacle:
    """A closed triangle mesh ``file`` placed by ``xyz_mm`` [mm] and ``rpy_deg`` [°] (rotations
    about x, y, z, applied as ``Rz · Ry · Rx``) in ``frame`` (``base`` or ``workpiece``);
    the file's coordinates are in ``unit``; ``grid_mm`` the spacing of its distance grid
    (None: `DEFAULT_GRID_MM`, or coarser where the grid would pass `AUTO_GRID_POINTS`)."""

    name: str
    file: str
    frame: str = "base"
    xyz_mm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
    unit: str = "mm"
    grid_mm: float | None = None

    def __post_init__(self) -> None:
        who = f"mesh {self.name!r}"
        if self.frame not in FRAMES:
            raise InputError(f"{who}: frame must be one of {', '.join(FRAMES)}, got {self.frame!r}")
        if self.unit not in MESH_UNITS:
            raise InputError(
                f"{who}: unit must be one of {', '.join(MESH_UNITS)}, got {self.unit!r}"
            )
        object.__setattr__(self, "xyz_mm", _vector(self.xyz_mm, f"{who}: xyz_mm"))
        object.__setattr__(self, "rpy_deg", _vector(self.rpy_deg, f"{who}: rpy_deg"))
        if self.grid_mm is not None:
            g = float(self.grid_mm)
            if not (math.isfinite(g) and 0.1 <= g <= 1000.0):
                raise InputError(f"{who}: grid_mm must be in [0.1, 1000] mm, got {self.grid_mm}")
            object.__setattr__(self, "grid_mm", g)
        if not Path(self.file).is_file():
            raise InputError(f"{who}: no such mesh file {self.file}")

    @property
    def pose(self) -> np.ndarray:
        """The mesh's own frame in its frame: ``Trans(xyz) · Rz · Ry · Rx`` (4, 4) [m]."""
        x, y, z = np.radians(self.rpy_deg)
        cx, sx, cy, sy, cz, sz = np.cos(x), np.sin(x), np.cos(y), np.sin(y), np.cos(z), np.sin(z)
        Rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
        Ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
        Rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
        T = np.eye(4)
        T[:3, :3] = Rz @ Ry @ Rx
        T[:3, 3] = np.asarray(self.xyz_mm) * 1e-3
        return T

    @property
    def frame_code(self) -> int:
        return meshgrid.BASE if self.frame == "base" else meshgrid.WORKPIECE

    def mesh(self):
        """The trimesh in metres, in its own frame (`meshbuild.load_mesh`)."""
        return _mesh(str(Path(self.file).resolve()), sha256_file(self.file), self.unit)

    def spacing(self, pad: float) -> float:
        """The grid spacing [m] for a grid reaching ``pad`` [m] beyond the mesh: ``grid_mm``,
        or the default made coarser (by 0.5 mm steps) to stay within `AUTO_GRID_POINTS`."""
        if self.grid_mm is not None:
            return self.grid_mm * 1e-3
        span = np.asarray(self.mesh().extents, dtype=float) + 2.0 * pad
        h = DEFAULT_GRID_MM * 1e-3
        while math.prod(math.ceil(s / h) + 1 for s in span) > AUTO_GRID_POINTS:
            h += 0.5e-3
        return h

    def grid(self, pad: float) -> meshbuild.MeshGrid:
        """Its signed-distance grid reaching ``pad`` [m] beyond the mesh (kept per process
        and on disk); an error names the mesh and its file."""
        key = (str(Path(self.file).resolve()), sha256_file(self.file), self.unit)
        try:
            return _grid(*key, round(self.spacing(pad), 9), round(float(pad), 6))
        except InputError as exc:
            raise InputError(f"mesh {self.name!r} ({self.file}): {exc}", exc.hint) from None

    def base_box(self) -> tuple[np.ndarray, np.ndarray] | None:
        """``(lo, hi)`` (3,) [m]: the box in the base frame around a base-frame mesh (None
        for a workpiece mesh: it moves with the placement)."""
        if self.frame != "base":
            return None
        v = np.asarray(self.mesh().vertices)
        T = self.pose
        w = v @ T[:3, :3].T + T[:3, 3]
        return w.min(axis=0), w.max(axis=0)


@functools.lru_cache(maxsize=16)
def _mesh(path: str, sha: str, unit: str):
    cad = Path(path).suffix.lower() in (".step", ".stp", ".iges", ".igs")
    return meshbuild.load_mesh(path, 1e-3 if cad else MESH_UNITS[unit])  # OCP reads mm


@functools.lru_cache(maxsize=16)
def _grid(path: str, sha: str, unit: str, h: float, pad: float) -> meshbuild.MeshGrid:
    """The grid, from the disk cache where it holds this one (`cache_folder`), else built
    and stored there."""
    folder = cache_folder()
    name = f"{sha[:32]}-{unit}-{h * 1e3:g}mm-pad{pad * 1e3:g}mm-v{meshbuild.GRID_VERSION}.npz"
    if folder is not None and (folder / name).is_file():
        try:
            with np.load(folder / name) as z:
                return meshbuild.MeshGrid(z["origin"], float(z["h"]), z["values"],
                                         float(z["pad"]), z["sphere"])  # fmt: skip
        except (OSError, KeyError, ValueError):
            pass  # unreadable: built again
    grid = meshbuild.mesh_grid(_mesh(path, sha, unit), h, pad)
    if folder is not None:
        try:
            folder.mkdir(parents=True, exist_ok=True)
            tmp = folder / f".{name}.{os.getpid()}.tmp.npz"
            np.savez(tmp, origin=grid.origin, h=grid.h, values=grid.values, pad=grid.pad,
                     sphere=grid.sphere)  # fmt: skip
            os.replace(tmp, folder / name)
        except OSError:
            pass  # no cache: the next run builds it again
    return grid


def cache_folder() -> Path | None:
    """Where built grids are kept, keyed by the mesh file's SHA-256 and the grid's settings:
    ``$WELDPLACE_CACHE_DIR/meshgrids``, else ``~/.cache/weldplace/meshgrids``; None where
    ``WELDPLACE_CACHE_DIR`` is empty (no disk cache)."""
    root = os.environ.get("WELDPLACE_CACHE_DIR")
    if root == "":
        return None
    return (Path(root) if root else Path.home() / ".cache" / "weldplace") / "meshgrids"


def grid_pad(caps, margin: float) -> float:
    """How far [m] the grids must reach beyond their meshes: the largest capsule radius
    plus the collision margin plus `PAD_SLACK`, so that a capsule outside a grid clears its
    mesh by more than the margin (the lookup there is a lower bound)."""
    caps = np.asarray(caps, dtype=float).reshape(-1, 8)
    r = float(caps[:, 7].max()) if len(caps) else 0.0
    return r + margin + PAD_SLACK


def mesh_arrays(obstacles, pad: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The kernel's ``(rows, values, vertices)`` for the `MeshObstacle` among
    ``obstacles``, in their order (`meshgrid.pack_grids`)."""
    items = [
        (o.frame_code, o.pose, o.grid(pad), probe_points(o.mesh(), o.spacing(pad)))
        for o in obstacles
        if isinstance(o, MeshObstacle)
    ]
    return meshgrid.pack_grids(items)


def probe_points(mesh, step: float) -> np.ndarray:
    """``(k, 3)`` [m]: the mesh's vertices and points every ``step`` along its edges, which
    the fixture box must not hold (`meshgrid.mesh_intrusion`)."""
    v = np.asarray(mesh.vertices, dtype=float)
    out = [v]
    for a, b in np.asarray(mesh.edges_unique):
        k = math.ceil(np.linalg.norm(v[b] - v[a]) / step)
        if k > 1:
            s = np.arange(1, k)[:, None] / k
            out.append(v[a] + s * (v[b] - v[a]))
    return np.concatenate(out)
