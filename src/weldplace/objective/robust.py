"""Robust feasibility: a placement that survives its installation error (docs/model.md §15).

A placement ``P`` is *robustly feasible* for a tolerance (δp [m], δθ [°]) when every placement
``P + Δ`` with ``|Δ_xyz| ≤ δp`` and ``|Δ_ABC| ≤ δθ`` componentwise (all six variables, the
fixed ones included) is feasible with the problem's margins (joint, collision, reach).

The search (`objective.problem.Problem.fitness`) checks, for every candidate feasible at
itself, the first-order joint allowance over the box (`joint_allowance`, taken
`ALLOWANCE_SCALE` times) against each joint's distance to its limits, and the cell at the
box's 64 vertices (`vertex_cell_violation`). `sample_box` is the verification: a seeded
uniform sampling of the whole box, with the share feasible, S_P and mean S percentiles and
the binding constraints ranked (docs/robustness.md).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from numba import prange

from weldplace.cell.collision import fast_sincos
from weldplace.cell.keepout import box_corners, cell_violation, hull_nearest
from weldplace.cell.meshcell import workpiece_mesh_violation
from weldplace.cell.meshgrid import fixture_apart, mesh_intrusion, point_apart
from weldplace.cell.obstacles import obstacle_intrusions
from weldplace.errors import InputError
from weldplace.jitcache import njit
from weldplace.objective.codes import Failure
from weldplace.objective.kernel import placement_rotation, rotation_in
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.robot.model import Robot
from weldplace.tolerances import CELL_TOL

#: Deb's weight of a metre of cell intrusion (as `objective.problem.CELL_WEIGHT`)
CELL_WEIGHT = 100.0
#: default placement tolerance in the search: position [mm] and angle [°] (issue #22, SPEC
#: §13). Zero gives the paper's knife edge (`best_known.KNIFE_EDGE`)
DEFAULT_TOLERANCE_MM = 2.0
DEFAULT_TOLERANCE_DEG = 0.2
#: the tolerance `evaluate --tolerance` samples by default: the default one
RECOMMENDED_TOLERANCE = (DEFAULT_TOLERANCE_MM, DEFAULT_TOLERANCE_DEG)
#: default joint-limit margin [°]
DEFAULT_JOINT_MARGIN_DEG = 2.0
#: the first-order joint allowance is taken this many times: a cushion for the curvature
#: of the inverse kinematics over the box (second order in the tolerance)
ALLOWANCE_SCALE = 1.25
#: the 64 vertices of the six-dimensional unit box, ``(64, 6)`` of ±1
VERTICES = np.array(np.meshgrid(*[[-1.0, 1.0]] * 6, indexing="ij")).reshape(6, -1).T.copy()
#: `sample_box` defaults: samples and seed
SAMPLES, SEED = 2000, 0


def half_widths(tolerance: tuple[float, float]) -> np.ndarray:
    """``(6,)`` half-widths of the tolerance box [m, m, m, °, °, °] of ``(δp [m], δθ [°])``."""
    dp, da = tolerance
    return np.array([dp, dp, dp, da, da, da], dtype=float)


def joint_allowance(robot: Robot, P, q, seam_poses, tolerance) -> np.ndarray:
    """``(m, n, 6)`` [rad]: how far each joint may move, to first order, while the
    placement ranges over its tolerance box: ``Σ_k |∂q_j/∂P_k| h_k`` at every seam point.

    ``P (m, 6)`` placements [m, °], ``q (m, n, 6)`` their joint angles [rad] (reachable),
    ``seam_poses (n, 4, 4)`` in the workpiece frame. A change of placement variable k moves
    the TCP of point i by the twist ``t_k = [v; ω]`` (translation: ``v = e_k``, ω = 0;
    A, B, C: ω their axis in the base frame, ``v = ω × (p_i − t_w)``, per degree), and the
    joints by ``J⁻¹ t_k`` (J the geometric Jacobian at q, Eq. 3; a singular J: infinite).
    """
    return _walk(robot, P, q, seam_poses, tolerance, np.zeros(6), np.zeros(6), 1.0, True)[0]


def joint_shortfall(robot: Robot, P, q, seam_poses, tolerance, q_lo, q_hi):
    """``(points (m,), excess (m,))``: per placement, the seam points at which some joint's
    allowance (`joint_allowance` × `ALLOWANCE_SCALE`) exceeds its distance to the limits
    ``q_lo``, ``q_hi (6,)`` [rad], and the sum of those excesses [rad] (a singular point's
    counts 1e3 a joint); computed pose by pose, without the ``(m, n, 6)`` allowances."""
    lo, hi = np.asarray(q_lo, float), np.asarray(q_hi, float)
    return _walk(robot, P, q, seam_poses, tolerance, lo, hi, ALLOWANCE_SCALE, False)[1:]


def _walk(robot: Robot, P, q, seam_poses, tolerance, lo, hi, scale, keep, general=False):
    """`_allowance` on the robot's MDH parameters and contiguous float arrays; by the
    spherical wrist's two 3×3 blocks where the robot has one (`spherical_wrist`) unless
    ``general`` (the 6×6 elimination, the reference)."""
    wrist = spherical_wrist(robot) and not general
    return _allowance(
        np.ascontiguousarray(P, dtype=float), np.ascontiguousarray(q, dtype=float),
        np.ascontiguousarray(seam_poses[:, :3, 3]), half_widths(tolerance),
        np.asarray(robot.alpha, float), np.asarray(robot.a, float), np.asarray(robot.d, float),
        np.asarray(robot.offset, float), np.ascontiguousarray(robot.base, dtype=float),
        np.ascontiguousarray(lo), np.ascontiguousarray(hi), float(scale), keep, wrist,
    )  # fmt: skip


def spherical_wrist(robot: Robot) -> bool:
    """Whether the axes of joints 4, 5 and 6 meet in one point (MDH ``a4 = d5 = a5 = 0``):
    then the Jacobian about that point is block triangular (`_wrist_solve`)."""
    return robot.a[4] == 0.0 and robot.d[4] == 0.0 and robot.a[5] == 0.0


@njit(cache=True, parallel=True)
def _allowance(P, q, pts, h, alpha, a, d, offset, base, lo, hi, scale, keep, wrist):
    """`joint_allowance` for an MDH robot (Eq. 1): per pose the frames, J and ``J⁻¹ t_k``;
    the joints' sines and cosines and the frames in passes over the seam per placement
    (rows of points: they vectorise; `collision.fast_sincos`, as libm's do not); ``J⁻¹ t_k``
    by `_wrist_solve` where ``wrist``, else by Gauss-Jordan elimination of ``[J | t]``.
    Returns the allowances ``(m, n, 6)`` where ``keep``, else ``(0, 0, 6)`` and
    `joint_shortfall`'s points and excess of ``scale`` × them (0 with ``keep``)."""
    m, n = q.shape[0], q.shape[1]
    out = np.empty((m, n, 6) if keep else (0, 0, 6))
    points, excess = np.zeros(m, np.int64), np.zeros(m)
    deg = math.pi / 180.0
    cal, sal = np.cos(alpha), np.sin(alpha)
    for t in prange(m):
        Fr = np.empty((12, n))  # per point the frame so far, rows 0-2 of T row-major
        ZO = np.empty((6, 6, n))  # per joint and point: its axis z, then its origin
        acc = np.empty((6, n))  # per joint and point: the allowance
        ca, sa = math.cos(P[t, 3] * deg), math.sin(P[t, 3] * deg)
        cb, sb = math.cos(P[t, 4] * deg), math.sin(P[t, 4] * deg)
        cc, sc = math.cos(P[t, 5] * deg), math.sin(P[t, 5] * deg)
        Rw = np.array(
            [
                [ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc],
                [sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc],
                [-sb, cb * sc, cb * cc],
            ]
        )
        axes = np.array([[0.0, 0.0, 1.0], [-sa, ca, 0.0], [ca * cb, sa * cb, -sb]])
        sq, cq = np.empty((6, n)), np.empty((6, n))
        for j in range(6):  # one pass over the seam (vectorises)
            for i in range(n):
                sq[j, i], cq[j, i] = fast_sincos(q[t, i, j] + offset[j])
        for e in range(12):
            v = base[e // 4, e % 4]
            for i in range(n):
                Fr[e, i] = v
        for j in range(6):
            _frame_step(Fr, ZO[j], cq[j], sq[j], cal[j], sal[j], a[j], d[j])
        if wrist:
            _wrist_solve(ZO, P[t], axes * deg, h, acc)
        else:
            _eliminate(ZO, pts, Rw, P[t], axes * deg, h, acc)
        for i in range(n):
            hit = False
            for j in range(6):
                if keep:
                    out[t, i, j] = acc[j, i]
                    continue
                short = scale * acc[j, i] - min(q[t, i, j] - lo[j], hi[j] - q[t, i, j])
                short = short if math.isfinite(short) else 1e3
                if short > 0.0:
                    hit = True
                    excess[t] += short
            points[t] += hit
    return out, points, excess


@njit(cache=True, noalias=True)
def _frame_step(Fr, zo, cq, sq, cj, sj, aj, dj):
    """One joint of `_allowance`'s frames, point by point in each row (vectorises): ``Fr
    (12, n)`` ← ``T · A_j`` with ``A_j = Rx(α) Tx(a) Rz(θ) Tz(d)`` (Eq. 1), column by
    column, rows 0-2 only (row r of the product takes row r of T; the last stays 0 0 0 1);
    the joint's axis and origin into ``zo (6, n)``. ``cq``, ``sq (n,)``: ``cos θ``, ``sin
    θ``. No two arguments share memory (``noalias``, `weldplace.jitcache`)."""
    for i in range(Fr.shape[1]):
        ct, st = cq[i], sq[i]
        for r in range(3):
            t0, t1 = Fr[4 * r, i], Fr[4 * r + 1, i]
            t2, t3 = Fr[4 * r + 2, i], Fr[4 * r + 3, i]
            Fr[4 * r, i] = t0 * ct + t1 * st * cj + t2 * st * sj
            Fr[4 * r + 1, i] = -t0 * st + t1 * ct * cj + t2 * ct * sj
            u2 = -t1 * sj + t2 * cj
            u3 = t0 * aj - t1 * sj * dj + t2 * cj * dj + t3
            Fr[4 * r + 2, i], Fr[4 * r + 3, i] = u2, u3
            zo[r, i], zo[3 + r, i] = u2, u3


@njit(cache=True)
def _eliminate(ZO, pts, Rw, Pt, omega, h, acc):
    """``acc (6, n)``: ``Σ_k |(J⁻¹ t_k)_j| h_k`` per joint and point by Gauss-Jordan
    elimination with partial pivoting of ``[J | t_0 … t_5]`` (6 × 12), J from the joints'
    axes and origins ``ZO (6, 6, n)`` at the TCP (the placed seam point: ``pts (n, 3)`` by
    ``Rw``, ``Pt``); the twists: the translations ``e_k``, then the rotations ``omega (3,
    3)`` (rows: the axes of A, B, C per degree) about the placement's origin. A pivot
    below 1e-12 (singular J): ``inf``."""
    n = ZO.shape[2]
    M = np.empty((6, 12))  # [J | twists]
    arm = np.empty(3)
    p = np.empty(3)
    for i in range(n):
        for k in range(3):
            arm[k] = Rw[k, 0] * pts[i, 0] + Rw[k, 1] * pts[i, 1] + Rw[k, 2] * pts[i, 2]
            p[k] = arm[k] + Pt[k]
        for j in range(6):
            rx, ry, rz = p[0] - ZO[j, 3, i], p[1] - ZO[j, 4, i], p[2] - ZO[j, 5, i]
            zx, zy, zz = ZO[j, 0, i], ZO[j, 1, i], ZO[j, 2, i]
            M[0, j], M[1, j], M[2, j] = zy * rz - zz * ry, zz * rx - zx * rz, zx * ry - zy * rx
            M[3, j], M[4, j], M[5, j] = zx, zy, zz
        for r in range(6):
            for c in range(6, 12):
                M[r, c] = 0.0
        M[0, 6], M[1, 7], M[2, 8] = 1.0, 1.0, 1.0
        for k in range(3):
            wx, wy, wz = omega[k, 0], omega[k, 1], omega[k, 2]
            M[0, 9 + k] = wy * arm[2] - wz * arm[1]
            M[1, 9 + k] = wz * arm[0] - wx * arm[2]
            M[2, 9 + k] = wx * arm[1] - wy * arm[0]
            M[3, 9 + k], M[4, 9 + k], M[5, 9 + k] = wx, wy, wz
        singular = False
        # after pivot c only the columns right of it are read again, so the row
        # operations skip columns 0..c (the same values)
        for c in range(6):
            piv = c
            for r in range(c + 1, 6):
                if abs(M[r, c]) > abs(M[piv, c]):
                    piv = r
            if abs(M[piv, c]) < 1e-12:
                singular = True
                break
            if piv != c:
                for k in range(c, 12):
                    M[c, k], M[piv, k] = M[piv, k], M[c, k]
            inv = 1.0 / M[c, c]
            for k in range(c + 1, 12):
                M[c, k] *= inv
            for r in range(6):
                if r != c:
                    f = M[r, c]
                    if f != 0.0:
                        for k in range(c + 1, 12):
                            M[r, k] -= f * M[c, k]
        for j in range(6):
            s = np.inf
            if not singular:
                s = 0.0
                for k in range(6):
                    s += abs(M[j, 6 + k]) * h[k]
            acc[j, i] = s


@njit(cache=True)
def _cross(a, b):
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


@njit(cache=True)
def _dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@njit(cache=True)
def _rates(v, om, adjA, iA, adjC, iC, z0, z1, z2, h, s):
    """``s`` (6-tuple) plus ``|x| h``, ``x`` the joint rates of the twist ``[v; ω]``
    (`_wrist_solve`)."""
    b0, b1, b2 = adjA
    c0, c1, c2 = adjC
    x0, x1, x2 = _dot(b0, v) * iA, _dot(b1, v) * iA, _dot(b2, v) * iA
    rx = om[0] - (x0 * z0[0] + x1 * z1[0] + x2 * z2[0])
    ry = om[1] - (x0 * z0[1] + x1 * z1[1] + x2 * z2[1])
    rz = om[2] - (x0 * z0[2] + x1 * z1[2] + x2 * z2[2])
    r = (rx, ry, rz)
    x3, x4, x5 = _dot(c0, r) * iC, _dot(c1, r) * iC, _dot(c2, r) * iC
    return (
        s[0] + abs(x0) * h, s[1] + abs(x1) * h, s[2] + abs(x2) * h,
        s[3] + abs(x3) * h, s[4] + abs(x4) * h, s[5] + abs(x5) * h,
    )  # fmt: skip


@njit(cache=True)
def _wrist_solve(ZO, Pt, omega, h, acc):
    """`_eliminate` for a spherical wrist, in a loop over the points that vectorises: about
    the wrist centre ``w`` (joint 4's origin) joints 4-6 do not move it, so ``J x = [v; ω]``
    splits into ``A x₁₋₃ = v − ω × (p − w)`` (columns ``z_i × (w − o_i)``) and
    ``C x₄₋₆ = ω − Σ x_i z_i`` (columns the wrist's axes), each solved by its adjugate.
    A determinant below 1e-12 (singular J): ``inf``."""
    n = ZO.shape[2]
    h0, h1, h2, h3, h4, h5 = h[0], h[1], h[2], h[3], h[4], h[5]
    wA = (omega[0, 0], omega[0, 1], omega[0, 2])
    wB = (omega[1, 0], omega[1, 1], omega[1, 2])
    wC = (omega[2, 0], omega[2, 1], omega[2, 2])
    zero = (0.0, 0.0, 0.0)
    for i in range(n):
        wx, wy, wz = ZO[3, 3, i], ZO[3, 4, i], ZO[3, 5, i]
        z0 = (ZO[0, 0, i], ZO[0, 1, i], ZO[0, 2, i])
        z1 = (ZO[1, 0, i], ZO[1, 1, i], ZO[1, 2, i])
        z2 = (ZO[2, 0, i], ZO[2, 1, i], ZO[2, 2, i])
        z3 = (ZO[3, 0, i], ZO[3, 1, i], ZO[3, 2, i])
        z4 = (ZO[4, 0, i], ZO[4, 1, i], ZO[4, 2, i])
        z5 = (ZO[5, 0, i], ZO[5, 1, i], ZO[5, 2, i])
        a0 = _cross(z0, (wx - ZO[0, 3, i], wy - ZO[0, 4, i], wz - ZO[0, 5, i]))
        a1 = _cross(z1, (wx - ZO[1, 3, i], wy - ZO[1, 4, i], wz - ZO[1, 5, i]))
        a2 = _cross(z2, (wx - ZO[2, 3, i], wy - ZO[2, 4, i], wz - ZO[2, 5, i]))
        # A⁻¹ = adj(A) / det A: its rows the cross products of A's columns
        adjA = (_cross(a1, a2), _cross(a2, a0), _cross(a0, a1))
        detA = _dot(a0, adjA[0])
        adjC = (_cross(z4, z5), _cross(z5, z3), _cross(z3, z4))
        detC = _dot(z3, adjC[0])
        singular = abs(detA) < 1e-12 or abs(detC) < 1e-12
        iA = 1.0 / (1.0 if singular else detA)
        iC = 1.0 / (1.0 if singular else detC)
        # the translations e_k (ω = 0); the rotations ω about the placement's origin t,
        # whose v − ω × (p − w) is ω × (w − t)
        g = (wx - Pt[0], wy - Pt[1], wz - Pt[2])
        s = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        s = _rates((1.0, 0.0, 0.0), zero, adjA, iA, adjC, iC, z0, z1, z2, h0, s)
        s = _rates((0.0, 1.0, 0.0), zero, adjA, iA, adjC, iC, z0, z1, z2, h1, s)
        s = _rates((0.0, 0.0, 1.0), zero, adjA, iA, adjC, iC, z0, z1, z2, h2, s)
        s = _rates(_cross(wA, g), wA, adjA, iA, adjC, iC, z0, z1, z2, h3, s)
        s = _rates(_cross(wB, g), wB, adjA, iA, adjC, iC, z0, z1, z2, h4, s)
        s = _rates(_cross(wC, g), wC, adjA, iA, adjC, iC, z0, z1, z2, h5, s)
        inf = np.inf
        acc[0, i] = inf if singular else s[0]
        acc[1, i] = inf if singular else s[1]
        acc[2, i] = inf if singular else s[2]
        acc[3, i] = inf if singular else s[3]
        acc[4, i] = inf if singular else s[4]
        acc[5, i] = inf if singular else s[5]


@njit(cache=True)
def _near_cell(R, tw, seam, radius, height, dp, rot, keep):
    """Which parts of the fixture and seam may break the floor or keep-out anywhere in a
    tolerance box: ``keep[i]`` for seam point i, the return value for the fixture box.

    At the placement ``(R, tw)`` a point at ``s`` in the workpiece frame moves by at most
    ``dp + rot·|s|`` [m] over the box (``dp`` the translation's length, ``rot`` [rad] the
    sum of the three angle half-widths, which bounds the angle of the rotation between the
    placement's orientation and any in its box). A point or box farther than that from the
    floor and the keep-out cylinder cannot break either there, so leaving it out changes no
    vertex's violation (both are maxima, clipped at 0). Returns the number of points kept."""
    n = seam.shape[1]
    slack = 1e-9
    kept = 0
    for i in range(n):
        s0, s1, s2 = seam[9, i], seam[10, i], seam[11, i]
        move = dp + rot * math.sqrt(s0 * s0 + s1 * s1 + s2 * s2) + slack
        x = R[0, 0] * s0 + R[0, 1] * s1 + R[0, 2] * s2 + tw[0]
        y = R[1, 0] * s0 + R[1, 1] * s1 + R[1, 2] * s2 + tw[1]
        z = R[2, 0] * s0 + R[2, 1] * s1 + R[2, 2] * s2 + tw[2]
        keep[i] = z < move or (z - move <= height and math.sqrt(x * x + y * y) - move < radius)
        kept += keep[i]
    return kept


@njit(cache=True)
def _near_meshes(R, tw, seam, rows, dp, rot, keep):
    """``keep[i]``: whether seam point i may come into a `BASE` mesh's bounding box
    anywhere in the tolerance box (`_near_cell`'s bound on its move,
    `meshgrid.point_apart`); a point left out is outside every one at every vertex, where
    `mesh_intrusion` looks nothing up for it. Returns the number kept."""
    kept = 0
    for i in range(seam.shape[1]):
        s0, s1, s2 = seam[9, i], seam[10, i], seam[11, i]
        move = dp + rot * math.sqrt(s0 * s0 + s1 * s1 + s2 * s2) + 1e-9
        x = R[0, 0] * s0 + R[0, 1] * s1 + R[0, 2] * s2 + tw[0]
        y = R[1, 0] * s0 + R[1, 1] * s1 + R[1, 2] * s2 + tw[1]
        z = R[2, 0] * s0 + R[2, 1] * s1 + R[2, 2] * s2 + tw[2]
        keep[i] = not point_apart(rows, x, y, z, move)
        kept += keep[i]
    return kept


@njit(cache=True)
def _box_move(box, dp, rot):
    """The most [m] a point of the fixture box ``box (2, 3)`` moves over the tolerance box
    (`_near_cell`'s bound ``dp + rot·|s|`` at the farthest corner), plus 1 nm."""
    far = 0.0
    for c in range(8):
        b0, b1, b2 = box[c & 1, 0], box[(c >> 1) & 1, 1], box[(c >> 2) & 1, 2]
        far = max(far, math.sqrt(b0 * b0 + b1 * b1 + b2 * b2))
    return dp + rot * far + 1e-9


@njit(cache=True)
def _box_near_cell(R, tw, box, radius, height, dp, rot):
    """Whether the fixture box at ``(R, tw)`` may break the floor or keep-out anywhere in
    the tolerance box (`_near_cell`'s bound, with the farthest corner's ``|s|``; the box's
    horizontal distance to the axis over its whole height, a 1-Lipschitz lower bound of
    `box_axis_distance`), and the horizontal unit vector towards that distance's nearest
    point (0 where the axis is inside): ``(near, ux, uy)``, the direction of
    `cell_violation`'s bound at the vertices."""
    corners = box_corners(R, tw, box)
    zmin = np.inf
    flat = np.empty((8, 2))
    for c in range(8):
        zmin = min(zmin, corners[c, 2])
        flat[c, 0], flat[c, 1] = corners[c, 0], corners[c, 1]
    move = _box_move(box, dp, rot)
    d, x, y = hull_nearest(flat, 8)
    u = 1.0 / d if d > 0.0 else 0.0  # towards the nearest point: the tightest bound there
    return zmin < move or (zmin - move <= height and d - move < radius), x * u, y * u


@njit(cache=True, inline="always")
def _turn(vertices, v):
    """Which of the 8 sign patterns of A, B, C vertex ``v`` takes (bits 2, 1, 0: + where
    set): its rotation is computed once for the 8 vertices that share it."""
    return (vertices[v, 3] > 0.0) * 4 + (vertices[v, 4] > 0.0) * 2 + (vertices[v, 5] > 0.0)


@njit(cache=True, parallel=True)
def _vertex_cell(P, h, vertices, seam, box, has_box, radius, height, boxes, cyls, meshes,
                 mesh_values, mesh_vertices):  # fmt: skip
    """``(m,)`` the largest cell violation [m] (`cell.keepout.cell_violation` plus the
    obstacles' intrusions, the base meshes' (`cell.meshgrid.mesh_intrusion`) and the
    workpiece meshes' (`cell.meshcell.workpiece_mesh_violation`), as the kernel sums them)
    over the vertices of each placement's tolerance box (the seam's segments against the
    keep-out, `between.seam_keepout`, are checked at the placement only).

    Without obstacles and meshes only the seam points and fixture that may come near the
    floor or keep-out within the box (`_near_cell`) are checked at the vertices: the same
    value, far fewer points. A fixture that stays apart from every base mesh's box by more
    than it can move within the box (`meshgrid.fixture_apart`) is not tested against the
    meshes' probe points at the vertices, which would find none in it, and a seam point
    that stays apart from every base mesh's box (`_near_meshes`) is not looked up in them:
    the same value. Nor is the fixture's exact distance from the keep-out's axis taken at a
    vertex where its corners' bound along the direction of the nearest point at the
    placement (`_box_near_cell`) clears the radius (`cell_violation`'s ``u``)."""
    m, n, nv = P.shape[0], seam.shape[1], vertices.shape[0]
    out = np.zeros(m)
    deg = math.pi / 180.0
    bare = boxes.shape[0] == 0 and cyls.shape[0] == 0 and meshes.shape[0] == 0
    dp = math.sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2])  # the vertices are ±1 (VERTICES)
    rot = (abs(h[3]) + abs(h[4]) + abs(h[5])) * deg
    for t in prange(m):
        R, tw = placement_rotation(P[t])
        n_use, box_on, ux, uy = n, has_box, 0.0, 0.0
        box_meshes = has_box and meshes.shape[0] > 0
        if box_meshes:
            box_meshes = not fixture_apart(meshes, R, tw, box, _box_move(box, dp, rot))
        if not bare:
            idx = np.arange(n)
        else:
            keep = np.empty(n, np.bool_)
            n_use = _near_cell(R, tw, seam, radius, height, dp, rot, keep)
            idx = np.flatnonzero(keep)
            if has_box:
                box_on, ux, uy = _box_near_cell(R, tw, box, radius, height, dp, rot)
            if n_use == 0 and not box_on:
                continue  # nothing can reach the floor or keep-out: 0 at every vertex
        pts = np.empty((n_use, 3))
        mesh_at = np.empty(0, np.int64)  # the rows of pts that may meet a base mesh
        if meshes.shape[0] > 0:  # (then idx holds every point)
            near = np.zeros(n, np.bool_)
            _near_meshes(R, tw, seam, meshes, dp, rot, near)
            mesh_at = np.flatnonzero(near)
        mpts = np.empty((mesh_at.shape[0], 3))
        intr = np.empty(boxes.shape[0] + cyls.shape[0])
        X = np.empty(6)
        Rs = np.empty((8, 3, 3))  # the rotation of each sign pattern of A, B, C (`_turn`)
        for k in range(3):
            X[k] = P[t, k]
        for a in range(8):
            for k in range(3, 6):
                X[k] = P[t, k] + (1.0 if a >> (5 - k) & 1 else -1.0) * h[k]
            rotation_in(X, Rs[a], tw)
        worst = 0.0
        for v in range(nv):
            for k in range(3):
                tw[k] = P[t, k] + vertices[v, k] * h[k]
            R = Rs[_turn(vertices, v)]
            for u in range(n_use):
                i = idx[u]
                for k in range(3):
                    pts[u, k] = (
                        R[k, 0] * seam[9, i] + R[k, 1] * seam[10, i] + R[k, 2] * seam[11, i] + tw[k]
                    )
            c = cell_violation(R, tw, box, box_on, pts, radius, height, ux, uy)
            if intr.shape[0] > 0:
                obstacle_intrusions(R, tw, box, has_box, pts, boxes, cyls, intr)
                c += intr.sum()
            if meshes.shape[0] > 0:  # seam points and fixture in base-frame meshes
                for u in range(mesh_at.shape[0]):
                    for k in range(3):
                        mpts[u, k] = pts[mesh_at[u], k]
                c += mesh_intrusion(meshes, mesh_values, mesh_vertices, R, tw, box, box_meshes,
                                    mpts)  # fmt: skip
                c += workpiece_mesh_violation(meshes, mesh_values, mesh_vertices, R, tw, radius,
                                              height, boxes, cyls)  # fmt: skip
            worst = max(worst, c)
        out[t] = worst
    return out


def vertex_cell_violation(inp, P, tolerance) -> np.ndarray:
    """``(m,)`` [m]: the largest cell violation over the 64 vertices of the tolerance box of
    each of ``P (m, 6)``, for the kernel input ``inp`` (`layout.KernelInput`; 0 with the
    cell off). The fixture box and seam points move affinely with the translation and
    nearly so with small rotations, so the vertices bound the box to second order in δθ."""
    P = np.ascontiguousarray(P, dtype=float)
    if not inp.cell_on:
        return np.zeros(len(P))
    return _vertex_cell(
        P, half_widths(tolerance), VERTICES, inp.seam, inp.box, inp.has_box, inp.radius,
        inp.height, inp.boxes, inp.cyls, inp.meshes, inp.mesh_values, inp.mesh_vertices,
    )  # fmt: skip


def robust_violation(problem, P, ev) -> np.ndarray:
    """``(m,)`` ≥ 0: by how much the placements ``P (m, 6)``, feasible at themselves with
    per-point results ``ev`` (`Problem.evaluate`), may break the problem over their
    tolerance boxes — 0 where they hold. Joints: a point whose first-order allowance
    (`joint_allowance` × `ALLOWANCE_SCALE`) exceeds its distance to a limit counts 1 plus
    the excess [rad], as in Deb's violation; the cell: `CELL_WEIGHT` × the worst vertex's
    intrusion [m] (`vertex_cell_violation`)."""
    inp = problem.kernel_input
    points, excess = joint_shortfall(
        problem.kernel_robot, P, ev.q, problem.seam.poses, problem.tolerance, inp.q_lo, inp.q_hi
    )
    v = points + excess
    cell = vertex_cell_violation(inp, P, problem.tolerance)
    return v + np.where(cell > CELL_TOL, CELL_WEIGHT * cell, 0.0)


def box_samples(P, tolerance: tuple[float, float], n: int = SAMPLES, seed: int = SEED):
    """``(n, 6)`` placements uniform in the tolerance box of ``P (6,)``, seeded."""
    rng = np.random.default_rng(seed)
    return np.asarray(P, dtype=float) + half_widths(tolerance) * rng.uniform(-1.0, 1.0, (n, 6))


def _reach_band(robot: Robot, margin: float, elbow: str) -> tuple[float, float]:
    """The joint-3 interval [rad] (before the limits) on which the wrist centre lies at
    least ``margin`` [m] inside the annulus about joint 2 that the arm reaches, in ``elbow``
    ("up": β ≤ 0, "down": β > 0, docs/model.md §3). β = q3 + offset3 + ψ and the distance
    from joint 2 to the wrist centre is D² = a2² + L3² + 2 a2 L3 cos β."""
    a2, L3 = robot.a[2], math.hypot(robot.a[3], robot.d[3])
    psi = math.atan2(-robot.d[3], robot.a[3])
    d_lo, d_hi = abs(a2 - L3) + margin, a2 + L3 - margin
    if not d_lo < d_hi:
        raise InputError(
            f"reach margin {1e3 * margin:g} mm leaves no reach to robot {robot.name} "
            f"(annulus {1e3 * abs(a2 - L3):g} to {1e3 * (a2 + L3):g} mm)"
        )

    def beta(D):
        return math.acos(min(1.0, max(-1.0, (D * D - a2 * a2 - L3 * L3) / (2.0 * a2 * L3))))

    b_small, b_large = beta(d_hi), beta(d_lo)  # |β| grows as the arm folds
    lo, hi = (-b_large, -b_small) if elbow == "up" else (b_small, b_large)
    shift = -psi - robot.offset[2]
    return lo + shift, hi + shift


def with_reach_margin(robot: Robot, margin: float, configuration: str) -> Robot:
    """``robot`` with joint 3's limits narrowed to the band where the wrist centre is at
    least ``margin`` [m] inside its reachable annulus (no kernel change: the kernel sees a
    narrower joint 3). The band depends on the elbow, so ``configuration`` must name one."""
    if margin == 0.0:
        return robot
    if configuration not in CONFIGURATIONS:
        raise InputError(
            "a reach margin needs a named configuration (its band on joint 3 depends on the "
            "elbow): give --config front/up/noflip or similar, or --reach-margin 0"
        )
    elbow = configuration.split("/")[1]
    band = _reach_band(robot, margin, elbow)
    j = robot.joints[2]
    lo, hi = float(j.limits[0]), float(j.limits[1])
    best = None
    for k in (-1, 0, 1):  # the band modulo a turn, each piece inside the limits
        a, b = max(lo, band[0] + 2 * math.pi * k), min(hi, band[1] + 2 * math.pi * k)
        if a < b and (best is None or b - a > best[1] - best[0]):
            best = (a, b)
    if best is None:
        raise InputError(
            f"reach margin {1e3 * margin:g} mm leaves joint 3 of {robot.name} no range in "
            f"configuration {configuration}"
        )
    joints = list(robot.joints)
    joints[2] = replace(j, limits=np.array(best))
    return replace(robot, joints=tuple(joints))


def _constraint_names(problem, ev, k: int) -> set[str]:
    """The constraints sample ``k`` of the evaluation ``ev`` breaks, by name: "joint j
    limit", "reach", "reach margin", "joint j jump", "collision", "cell"."""
    names = set()
    code, joint = ev.reason[k], ev.reason_joint[k]
    band3 = problem.q3_bare
    for i in np.flatnonzero(code != Failure.OK):
        c = Failure(int(code[i]))
        if c == Failure.UNREACHABLE:
            names.add("reach")
        elif c == Failure.LIMIT:
            j = int(joint[i])
            if j == 2 and band3 is not None and band3[0] <= ev.q[k, i, 2] <= band3[1]:
                names.add("reach margin")
            else:
                names.add(f"joint {j + 1} limit")
        elif c == Failure.JUMP:
            names.add(f"joint {int(joint[i]) + 1} jump")
        elif c == Failure.COLLISION:
            names.add("collision")
    if ev.cell_violation[k] > CELL_TOL:
        names.add("cell (floor, keep-out, obstacles)")
    return names


def sample_box(problem, P, n: int = SAMPLES, seed: int = SEED, chunk: int = 250) -> dict:
    """A seeded uniform sampling of the tolerance box of placement ``P (6,)`` [m, °] through
    the kernel, with the problem's margins (``problem.tolerance`` sets the box).

    Returns ``{"samples", "seed", "tolerance_mm", "tolerance_deg", "share_feasible",
    "S_P": {p5, median, p95}, "mean_S": {…}, "binding": [{"constraint", "share"}, …]}``:
    S_P and mean S over the feasible samples (None if none), the constraints ranked by the
    share of samples that break them.
    """
    if n < 1:
        raise InputError(f"samples must be at least 1, got {n}")
    X = box_samples(P, problem.tolerance, n, seed)
    feas, sp, counts = [], [], {}
    for a in range(0, n, chunk):
        ev = problem.evaluate(X[a : a + chunk])  # each sample as a placement of its own
        feas.append(ev.feasible)
        sp.append(ev.S_P[ev.feasible])
        for k in np.flatnonzero(~ev.feasible):
            for name in _constraint_names(problem, ev, k):
                counts[name] = counts.get(name, 0) + 1
    feas, sp = np.concatenate(feas), np.concatenate(sp)

    def pct(v):
        if len(v) == 0:
            return None
        p5, p50, p95 = np.percentile(v, [5, 50, 95])
        return {"p5": float(p5), "median": float(p50), "p95": float(p95)}

    ranked = sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))
    return {
        "samples": n,
        "seed": seed,
        "tolerance_mm": 1e3 * problem.tolerance[0],
        "tolerance_deg": problem.tolerance[1],
        "share_feasible": float(feas.mean()),
        "S_P": pct(sp),
        "mean_S": pct(sp / problem.n_points),
        "binding": [{"constraint": k, "share": v / n} for k, v in ranked],
    }


def tolerance_lines(box: dict) -> list[str]:
    """The text lines of a `sample_box` result, for the command line and the report."""
    lines = [
        f"tolerance  ±{box['tolerance_mm']:g} mm, ±{box['tolerance_deg']:g}°: "
        f"{100 * box['share_feasible']:.1f} % of {box['samples']} placements feasible "
        f"(seed {box['seed']})"
    ]
    if box["S_P"] is not None:
        sp, ms = box["S_P"], box["mean_S"]
        lines.append(
            f"           S_P p5/median/p95 {sp['p5']:.2f} / {sp['median']:.2f} / {sp['p95']:.2f}"
            f", mean S {ms['p5']:.4f} / {ms['median']:.4f} / {ms['p95']:.4f}"
        )
    if box["binding"]:
        ranked = ", ".join(f"{b['constraint']} {100 * b['share']:.1f} %" for b in box["binding"])
        lines.append(f"           binding: {ranked} of the placements")
    return lines
