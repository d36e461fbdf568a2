"""The compiled kernel's data layout: its input and output tuples, the per-point buffer rows.

`weldplace.objective.kernel` holds the compiled code that reads and writes these; this module
is plain Python (no numba), so that callers can pack a problem, allocate outputs and name
rows without reading the kernel. ``POINT_BYTES`` is derived from `allocate`, so that it
follows any change of the output fields.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from weldplace.cell import collision
from weldplace.cell.meshes import grid_pad, mesh_arrays
from weldplace.cell.obstacles import obstacle_arrays

#: rows of the per-point buffer, by name: joint angles [rad], L_e [N/µm], L_a2, L_a3 [m],
#: S, theta5 [rad], reach deficit |cos β| − 1 (0 where reachable)
ROWS = ("q1", "q2", "q3", "q4", "q5", "q6", "L_e", "L_a2", "L_a3", "S", "theta5", "deficit")
# deflection (docs/model.md §9): TCP deviation in the tool frame [m], its norm [m], tilt error [rad]
DEV_ROWS = ("dev_feed", "dev_lateral", "dev_plunge", "dev_norm", "tilt_error")
ROWS = ROWS + DEV_ROWS
ROW = {name: i for i, name in enumerate(ROWS)}
ROW_Q, ROW_LE, ROW_S = ROW["q1"], ROW["L_e"], ROW["S"]
ROW_TH5, ROW_DEFICIT = ROW["theta5"], ROW["deficit"]
ROW_DEV, ROW_LAT, N_DEV = ROW["dev_feed"], ROW["dev_lateral"], len(DEV_ROWS)
N_ROWS = len(ROWS)
#: the rows copied out per point besides q, in this order, into `KernelOutput.indices`
INDEX_ROWS = ROWS[ROW_LE : ROW_TH5 + 1]


class KernelInput(NamedTuple):
    """Everything the kernel reads about one problem, by name; built by `pack`.

    Lengths in m, angles in rad, stiffness in N·m/rad. The robot enters through the
    quantities its analytic IK needs (``robot.ik``: ``L3``, ``psi`` from a3 and d4).
    """

    seam: np.ndarray  #: (12, n) seam poses in the workpiece frame: rotation row-major, position
    d1: float  #: MDH d of joint 1 (shoulder height)
    a1: float  #: MDH a of link 1 (shoulder offset)
    a2: float  #: upper arm length
    d6: float  #: MDH d of joint 6 (flange offset)
    L3: float  #: joint 3 → wrist centre length, hypot(a3, d4)
    psi: float  #: its fixed angle atan2(−d4, a3)
    cos_psi: float
    sin_psi: float
    offset: np.ndarray  #: (6,) joint zero offsets
    inv_k: np.ndarray  #: (6,) joint compliances 1/K_theta
    q_lo: np.ndarray  #: (6,) lower joint limits
    q_hi: np.ndarray  #: (6,) upper joint limits
    tool_R: np.ndarray  #: (3, 3) tool rotation in the flange frame
    tool_t: np.ndarray  #: (3,) tool translation in the flange frame
    force: np.ndarray  #: (3,) welding force in the tool frame [N]
    configs: np.ndarray  #: (c,) int64 configurations to try (indices into CONFIGURATIONS)
    max_step: float  #: largest joint step between neighbouring seam points
    cell_on: bool  #: check floor and keep-out
    box: np.ndarray  #: (2, 3) fixture box lo, hi in the workpiece frame (zeros if none)
    has_box: bool
    radius: float  #: keep-out cylinder radius
    height: float  #: keep-out cylinder height
    has_base: bool  #: the robot has a base transform (else MDH frame 0 = base frame)
    base_R: np.ndarray  #: (3, 3) rotation of the base frame in MDH frame 0 (inverse base)
    base_t: np.ndarray  #: (3,) its translation
    torque: float  #: spindle reaction torque about the tool axis [N·m] (docs/model.md §9)
    #: compute the deflection rows; off only to time the kernel without them (then
    #: `KernelOutput.deviation` is left unwritten and `max_lateral` is NaN)
    deflect: bool
    # obstacles and arm/tool collision (`cell.obstacles`, `cell.collision`), base frame
    boxes: np.ndarray  #: (nb, 8) box obstacles (`Box.row`)
    cyls: np.ndarray  #: (nc, 5) cylinder obstacles (`Cylinder.row`)
    collide_on: bool  #: check the capsules (cell on, collision on, robot has capsules)
    caps: np.ndarray  #: (k, 8) capsules: frame (1-6, 7 = TCP), a, b in that frame, radius
    n_frames: int  #: frames the capsules need (7: the TCP)
    origins: np.ndarray  #: (6, 4, 4) joint origins (`Joint.origin`): T_i = T_{i-1} O_i Rz(q_i)
    base: np.ndarray  #: (4, 4) MDH frame 0 in the base frame
    tool: np.ndarray  #: (4, 4) TCP in frame 6
    spheres: np.ndarray  #: bounding spheres of fixture (workpiece frame) and obstacles
    margin: float  #: smallest clearance allowed
    # between the points (docs/model.md §15, `objective.between`)
    between_on: bool  #: check limits, reach and clearance along the segments too
    # mesh obstacles (`cell.meshes`, `cell.meshgrid`): their targets follow the cylinders'
    meshes: np.ndarray  #: (nm, meshgrid.ROW_WIDTH) one row per mesh (`meshgrid.pack_grids`)
    mesh_values: np.ndarray  #: (N,) their signed-distance grids, flat
    mesh_vertices: np.ndarray  #: (V, 3) their vertices, each in its mesh's own frame


class KernelOutput(NamedTuple):
    """What the kernel writes: ``(m,)`` summaries, then the per-point arrays of the
    configuration kept (``(m, n, ...)``; see `evaluate_batch`)."""

    S_P: np.ndarray  #: Σ S_i over reachable points
    n_fail: np.ndarray  #: int64 points failing anything
    n_jump: np.ndarray  #: int64 points whose first failure is a jump
    n_collide: np.ndarray  #: int64 points whose first failure is a collision
    excess: np.ndarray  #: summed reach deficit and excess [rad] of the failing points
    cell_violation: np.ndarray  #: [m]
    min_theta5: np.ndarray  #: min |theta5| over reachable points [rad]
    configuration: np.ndarray  #: int64 the configuration kept
    max_lateral: np.ndarray  #: largest |lateral deviation| over reachable points [m]
    q: np.ndarray  #: (m, n, 6) joint angles followed along the seam [rad]
    indices: np.ndarray  #: (m, n, len(INDEX_ROWS)) the rows `INDEX_ROWS`
    code: np.ndarray  #: (m, n) int8 first failure, a `codes.Failure` (`OK` … `COLLISION`)
    #: (m, n) int16 joint (0-based) of a limit or jump; for a collision the capsule's frame
    #: plus `collision.TARGET_STRIDE` × its target; else −1
    joint: np.ndarray
    amount: np.ndarray  #: (m, n) reach deficit, [rad] past the limit / the jump, clearance [m]
    deviation: np.ndarray  #: (m, n, N_DEV) the rows `DEV_ROWS` (NaN where unreachable)


#: the fields of `KernelOutput` that hold one value per placement
SUMMARIES = KernelOutput._fields[: KernelOutput._fields.index("q")]


def pack(
    robot,
    seam,
    force,
    cell,
    configs,
    max_step: float,
    torque: float = 0.0,
    deflect: bool = True,
    between: bool = True,
) -> KernelInput:
    """The kernel's input for ``robot`` (analytic-IK family), ``seam`` (``poses (n, 4, 4)``,
    ``fixture`` box or None), the tool-frame ``force`` vector [N], ``cell``, the
    configurations ``configs`` to try, the joint step limit ``max_step`` [rad], the spindle
    ``torque`` about the tool axis [N·m], whether to compute the deflection and whether to
    check between the points (`objective.between`)."""
    L3 = math.hypot(robot.a[3], robot.d[3])
    poses = seam.poses
    rows = np.concatenate([poses[:, :3, :3].reshape(-1, 9).T, poses[:, :3, 3].T], axis=0)
    has_box = seam.fixture is not None
    inv_base = np.linalg.inv(robot.base)
    box = np.array(seam.fixture if has_box else np.zeros((2, 3)), dtype=float)
    boxes, cyls = obstacle_arrays(cell.obstacles if cell.enabled else ())
    caps = getattr(robot, "capsules", None)
    caps = np.zeros((0, 8)) if caps is None else np.array(caps, dtype=float)  # writable copies:
    pad = grid_pad(caps, cell.collision_margin)
    meshes, mesh_values, mesh_vertices = mesh_arrays(cell.obstacles if cell.enabled else (), pad)
    return KernelInput(
        seam=np.ascontiguousarray(rows),
        d1=float(robot.d[0]),
        a1=float(robot.a[1]),
        a2=float(robot.a[2]),
        d6=float(robot.d[5]),
        L3=L3,
        psi=math.atan2(-robot.d[3], robot.a[3]),
        cos_psi=robot.a[3] / L3,
        sin_psi=-robot.d[3] / L3,
        offset=np.array(robot.offset, dtype=float),
        inv_k=1.0 / np.array(robot.stiffness, dtype=float),
        q_lo=np.array(robot.qlim[:, 0], dtype=float),
        q_hi=np.array(robot.qlim[:, 1], dtype=float),
        tool_R=np.ascontiguousarray(robot.tool[:3, :3], dtype=float),
        tool_t=np.array(robot.tool[:3, 3], dtype=float),
        force=np.array(force, dtype=float),
        configs=np.asarray(configs, dtype=np.int64),
        max_step=float(max_step),
        cell_on=bool(cell.enabled),
        box=box,
        has_box=has_box,
        radius=float(cell.keepout_radius),
        height=float(cell.keepout_height),
        has_base=not np.array_equal(robot.base, np.eye(4)),
        base_R=np.ascontiguousarray(inv_base[:3, :3]),
        base_t=np.ascontiguousarray(inv_base[:3, 3]),
        torque=float(torque),
        deflect=bool(deflect),
        boxes=boxes,
        cyls=cyls,
        collide_on=bool(cell.enabled and cell.collision and len(caps)),
        caps=caps,  # one numba signature, whatever the robot (read-only arrays are another)
        n_frames=int(caps[:, 0].max()) if len(caps) else 0,
        origins=np.ascontiguousarray([j.origin for j in robot.joints], dtype=float),
        base=np.array(robot.base, dtype=float),
        tool=np.array(robot.tool, dtype=float),
        spheres=collision.bounding_spheres(box, boxes, cyls),
        margin=float(cell.collision_margin),
        between_on=bool(between),
        meshes=meshes,
        mesh_values=mesh_values,
        mesh_vertices=mesh_vertices,
    )


def allocate(m: int, n: int, rows: int) -> KernelOutput:
    """Outputs for ``m`` placements on ``n`` points, per-point arrays for ``rows`` of them."""
    return KernelOutput(
        S_P=np.empty(m),
        n_fail=np.empty(m, np.int64),
        n_jump=np.empty(m, np.int64),
        n_collide=np.empty(m, np.int64),
        excess=np.empty(m),
        cell_violation=np.empty(m),
        min_theta5=np.empty(m),
        configuration=np.empty(m, np.int64),
        max_lateral=np.empty(m),
        q=np.empty((rows, n, 6)),
        indices=np.empty((rows, n, len(INDEX_ROWS))),
        code=np.empty((rows, n), np.int8),
        joint=np.empty((rows, n), np.int16),
        amount=np.empty((rows, n)),
        deviation=np.empty((rows, n, N_DEV)),
    )


def chunk(out: KernelOutput, a: int, b: int, rows: slice) -> KernelOutput:
    """Views of ``out`` for placements ``a:b``: summaries sliced ``a:b``, per-point ``rows``."""
    n_sum = len(SUMMARIES)
    return KernelOutput(*(x[a:b] if k < n_sum else x[rows] for k, x in enumerate(out)))


#: bytes per placement and seam point of the per-point fields of `KernelOutput`
POINT_BYTES = sum(x.nbytes for x in allocate(0, 1, 1)[len(SUMMARIES) :])
