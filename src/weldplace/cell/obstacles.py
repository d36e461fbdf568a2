"""Obstacles in the cell: boxes and vertical cylinders in the robot base frame [m], and
triangle meshes (`cell.meshes`).

The placed fixture box and the seam points must stay out of them, exactly as they stay
out of the robot base keep-out (`cell.keepout`): the intrusion of a box obstacle into the
fixture is their penetration depth (separating axes), that of a cylinder the radial depth
of the fixture's part inside the cylinder's height (`keepout.box_axis_distance`); a seam
point's intrusion is its depth inside the obstacle. The arm and tool capsules
(`cell.collision`) are checked against them too.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from weldplace.cell.distance import point_box
from weldplace.cell.keepout import box_axis_distance, box_corners
from weldplace.cell.meshes import MeshObstacle
from weldplace.errors import InputError
from weldplace.jitcache import njit

#: obstacle sizes beyond this are a unit mistake [m]
MAX_SIZE_M = 1000.0


def _positive(value, what: str) -> float:
    value = float(value)
    if not (math.isfinite(value) and 0.0 < value <= MAX_SIZE_M):
        raise InputError(f"{what} must be > 0 and at most {MAX_SIZE_M:g} m, got {value:g}")
    return value


def _finite(values, n: int, what: str) -> tuple[float, ...]:
    values = tuple(float(v) for v in values)
    if len(values) != n or not all(math.isfinite(v) for v in values):
        raise InputError(f"{what} must be {n} finite numbers, got {list(values)}")
    return values


@dataclass(frozen=True)
class Box:
    """A box obstacle: ``size`` (x, y, z) [m] centred at ``centre`` [m], turned by ``yaw``
    [°] about the vertical axis."""

    name: str
    size: tuple[float, float, float]
    centre: tuple[float, float, float]
    yaw: float = 0.0

    def __post_init__(self) -> None:
        size = _finite(self.size, 3, f"obstacle {self.name!r}: size")
        for k, v in zip("xyz", size, strict=True):
            _positive(v, f"obstacle {self.name!r}: size {k}")
        object.__setattr__(self, "size", size)
        object.__setattr__(
            self, "centre", _finite(self.centre, 3, f"obstacle {self.name!r}: centre")
        )
        object.__setattr__(self, "yaw", _finite([self.yaw], 1, f"obstacle {self.name!r}: yaw")[0])

    def row(self) -> list[float]:
        """Half sizes, centre, cos and sin of the yaw: the kernel's row."""
        y = math.radians(self.yaw)
        return [*(0.5 * s for s in self.size), *self.centre, math.cos(y), math.sin(y)]


@dataclass(frozen=True)
class Cylinder:
    """A vertical cylinder obstacle: ``radius``, ``height`` [m], axis through ``centre``
    (x, y) [m], bottom at ``base_z`` [m]."""

    name: str
    radius: float
    height: float
    centre: tuple[float, float]
    base_z: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "radius", _positive(self.radius, f"obstacle {self.name!r}: radius")
        )
        object.__setattr__(
            self, "height", _positive(self.height, f"obstacle {self.name!r}: height")
        )
        object.__setattr__(
            self, "centre", _finite(self.centre, 2, f"obstacle {self.name!r}: centre")
        )
        object.__setattr__(
            self, "base_z", _finite([self.base_z], 1, f"obstacle {self.name!r}: base_z")[0]
        )

    def row(self) -> list[float]:
        """Centre x, y, base z, radius, height: the kernel's row."""
        return [*self.centre, self.base_z, self.radius, self.height]


def obstacle_arrays(obstacles) -> tuple[np.ndarray, np.ndarray]:
    """``(nb, 8)`` box rows and ``(nc, 5)`` cylinder rows (`Box.row`, `Cylinder.row`)."""
    boxes = [o.row() for o in obstacles if isinstance(o, Box)]
    cyls = [o.row() for o in obstacles if isinstance(o, Cylinder)]
    return np.array(boxes, dtype=float).reshape(-1, 8), np.array(cyls, dtype=float).reshape(-1, 5)


def obstacle_names(obstacles) -> list[str]:
    """Names in kernel order: boxes first, then cylinders (as `obstacle_arrays`), then
    meshes (as `cell.meshes.mesh_arrays`)."""
    return [o.name for kind in (Box, Cylinder, MeshObstacle) for o in obstacles
            if isinstance(o, kind)]  # fmt: skip


#: slack [m] added to every reach in `reachable_obstacles`: rounding never culls a touch
CULL_SLACK = 1e-3


def bounding_box(o) -> tuple[np.ndarray, np.ndarray] | None:
    """``(lo, hi)`` (3,) [m]: the axis-aligned box in the base frame around obstacle ``o``
    (None for a mesh in the workpiece frame: it moves with the placement)."""
    if isinstance(o, MeshObstacle):
        return o.base_box()
    if isinstance(o, Box):
        c, s = abs(math.cos(math.radians(o.yaw))), abs(math.sin(math.radians(o.yaw)))
        hx, hy, hz = (0.5 * v for v in o.size)
        h = np.array([c * hx + s * hy, s * hx + c * hy, hz])
        return np.array(o.centre) - h, np.array(o.centre) + h
    lo = np.array([o.centre[0] - o.radius, o.centre[1] - o.radius, o.base_z])
    return lo, lo + np.array([2 * o.radius, 2 * o.radius, o.height])


def _box_gap(alo, ahi, blo, bhi) -> float:
    """Distance [m] between two axis-aligned boxes (0 where they overlap)."""
    return float(np.linalg.norm(np.maximum(0.0, np.maximum(alo - bhi, blo - ahi))))


def capsule_reach(base, origins, tool, caps) -> float:
    """Radius [m] about the base frame's origin that holds every capsule ``caps (k, 8)``
    (`cell.collision`) at any joint angles: the frames' origins move at most the lengths
    of the joint origins' translations (``T_j = T_{j-1} · origins[j] · Rz(q_j)``; ``base``
    is MDH frame 0, ``tool`` the TCP in frame 6), a capsule's points at most their own
    length from their frame's origin. −inf without capsules."""
    t = [float(np.linalg.norm(base[:3, 3]))]
    for j in range(6):
        t.append(t[-1] + float(np.linalg.norm(origins[j][:3, 3])))
    t.append(t[6] + float(np.linalg.norm(tool[:3, 3])))  # frame 7: the TCP
    reach = -math.inf
    for cap in np.asarray(caps, dtype=float).reshape(-1, 8):
        ends = max(np.linalg.norm(cap[1:4]), np.linalg.norm(cap[4:7]))
        reach = max(reach, t[int(cap[0])] + float(ends) + float(cap[7]))
    return reach


def reachable_obstacles(obstacles, reach: float, lo, hi, radius: float) -> tuple:
    """The obstacles that may count in the cell check (`obstacle_intrusions`,
    `collision.point_clearance`), in their order; the others are out of reach for every
    placement whose translation lies in ``lo``, ``hi`` (3,) [m].

    ``reach`` [m]: radius about the base origin that holds the arm and tool capsules plus
    the collision margin (−inf: no capsules checked); ``radius`` [m]: the farthest
    fixture corner or seam point from the workpiece origin, so that fixture and seam lie
    within that distance of the placement's translation whatever its angles. Conservative:
    the obstacles' bounding boxes stand for them and `CULL_SLACK` is added."""
    lo, hi, zero = np.asarray(lo, float), np.asarray(hi, float), np.zeros(3)
    keep = []
    for o in obstacles:
        box = bounding_box(o)
        if box is None:
            keep.append(o)
            continue
        olo, ohi = box
        near_arm = _box_gap(olo, ohi, zero, zero) <= reach + CULL_SLACK
        if near_arm or _box_gap(olo, ohi, lo, hi) <= radius + CULL_SLACK:
            keep.append(o)
    return tuple(keep)


def obstacle_to_dict(o) -> dict:
    if isinstance(o, MeshObstacle):
        return {"kind": "mesh", **asdict(o), "xyz_mm": list(o.xyz_mm), "rpy_deg": list(o.rpy_deg)}
    if isinstance(o, Box):
        return {
            "kind": "box",
            "name": o.name,
            "size": list(o.size),
            "centre": list(o.centre),
            "yaw": o.yaw,
        }
    return {
        "kind": "cylinder",
        "name": o.name,
        "radius": o.radius,
        "height": o.height,
        "centre": list(o.centre),
        "base_z": o.base_z,
    }


def obstacle_from_dict(d: dict):
    d = dict(d)
    kind = d.pop("kind")
    return {"box": Box, "cylinder": Cylinder, "mesh": MeshObstacle}[kind](**d)


@njit(cache=True, inline="always")
def to_box_frame(ob, x, y, z):
    """A base-frame point in the frame of box row ``ob`` (`Box.row`)."""
    dx, dy = x - ob[3], y - ob[4]
    return ob[6] * dx + ob[7] * dy, -ob[7] * dx + ob[6] * dy, z - ob[5]


@njit(cache=True)
def box_box_depth(corners, Rw, half_f, ob):
    """Penetration depth [m] of the placed fixture box (``corners (8, 3)``, axes the
    columns of ``Rw``, half sizes ``half_f``) into box obstacle ``ob``; 0 when apart.

    Separating-axis test over the 3 + 3 face normals and their 9 cross products: the
    smallest overlap of the two projections is the depth of two convex polyhedra."""
    c, s = ob[6], ob[7]
    ox = (c, s, 0.0)
    oy = (-s, c, 0.0)
    oz = (0.0, 0.0, 1.0)
    cf = np.zeros(3)
    for k in range(8):
        for i in range(3):
            cf[i] += corners[k, i] / 8.0
    axes = np.empty((15, 3))
    for i in range(3):
        axes[i, 0], axes[i, 1], axes[i, 2] = Rw[0, i], Rw[1, i], Rw[2, i]
    axes[3], axes[4], axes[5] = ox, oy, oz
    n = 6
    for i in range(3):
        for j in range(3):
            u, v = axes[i], axes[3 + j]
            axes[n, 0] = u[1] * v[2] - u[2] * v[1]
            axes[n, 1] = u[2] * v[0] - u[0] * v[2]
            axes[n, 2] = u[0] * v[1] - u[1] * v[0]
            n += 1
    depth = np.inf
    for k in range(15):
        ax = axes[k]
        norm = math.sqrt(ax[0] ** 2 + ax[1] ** 2 + ax[2] ** 2)
        if norm < 1e-9:
            continue  # parallel edges: covered by the face normals
        u0, u1, u2 = ax[0] / norm, ax[1] / norm, ax[2] / norm
        rf = 0.0
        for i in range(3):
            rf += half_f[i] * abs(Rw[0, i] * u0 + Rw[1, i] * u1 + Rw[2, i] * u2)
        ro = (
            ob[0] * abs(ox[0] * u0 + ox[1] * u1)
            + ob[1] * abs(oy[0] * u0 + oy[1] * u1)
            + ob[2] * abs(u2)
        )
        dc = abs((cf[0] - ob[3]) * u0 + (cf[1] - ob[4]) * u1 + (cf[2] - ob[5]) * u2)
        overlap = rf + ro - dc
        if overlap <= 0.0:
            return 0.0
        depth = min(depth, overlap)
    return depth


@njit(cache=True)
def obstacle_intrusions(Rw, tw, box, has_box, pts, boxes, cyls, out):
    """Intrusion [m] of the placed fixture box and seam points ``pts (n, 3)`` into each
    obstacle, written to ``out (nb + nc,)`` (boxes first)."""
    nb = boxes.shape[0]
    corners = box_corners(Rw, tw, box)
    half = np.empty(3)
    for k in range(3):
        half[k] = 0.5 * (box[1, k] - box[0, k])
    shifted = np.empty((8, 3))
    for j in range(nb):
        ob = boxes[j]
        worst = box_box_depth(corners, Rw, half, ob) if has_box else 0.0
        for i in range(pts.shape[0]):
            x, y, z = to_box_frame(ob, pts[i, 0], pts[i, 1], pts[i, 2])
            worst = max(worst, -point_box(x, y, z, ob[0], ob[1], ob[2]))
        out[j] = worst
    for j in range(cyls.shape[0]):
        cy = cyls[j]
        worst = 0.0
        if has_box:
            for k in range(8):
                shifted[k, 0] = corners[k, 0] - cy[0]
                shifted[k, 1] = corners[k, 1] - cy[1]
                shifted[k, 2] = corners[k, 2] - cy[2]
            worst = max(worst, cy[3] - box_axis_distance(shifted, cy[4]))
        for i in range(pts.shape[0]):
            z = pts[i, 2] - cy[2]
            if 0.0 <= z <= cy[4]:
                r = math.hypot(pts[i, 0] - cy[0], pts[i, 1] - cy[1])
                worst = max(worst, cy[3] - r)
        out[nb + j] = worst
