"""Compiled hot path: placements × seam points → IK, indices, limits, cell, S_P.

One call evaluates a batch of placements, in parallel over placements (numba ``prange``)
and SIMD-vectorised over the seam points of each. The algebra is that of
`weldplace.robot.ik` and `weldplace.stability.indices`, rewritten without matrix products,
without branches and without trigonometry where a closed form exists, so that LLVM can
vectorise the point loop. `weldplace.objective.reference` holds the plain per-pose
version; the tests tie the two together. Beside S each point gets the TCP deflection under
the welding wrench (docs/model.md §9, `tcp_deflection`), from the same joint axes in the same pass.

The kernel is specialised to the analytic-IK robot family (`robot.ik.check_ik_family`). Its
input and output tuples and the rows of its per-point buffer are laid out, in plain Python,
in `weldplace.objective.layout`; its per-point codes are `weldplace.objective.codes.Failure`.
`follow_path` is the entry for a caller with one path of joint angles (the positioner).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import llvmlite.binding as llvm
import numpy as np
from numba import prange

from weldplace.cell import collision
from weldplace.cell.keepout import cell_violation
from weldplace.cell.meshcell import workpiece_mesh_violation
from weldplace.cell.meshgrid import mesh_clearance, mesh_intrusion
from weldplace.cell.obstacles import obstacle_intrusions
from weldplace.jitcache import njit
from weldplace.objective import between
from weldplace.objective.codes import Failure
from weldplace.objective.layout import (
    INDEX_ROWS,
    N_DEV,
    N_ROWS,
    ROW_DEFICIT,
    ROW_DEV,
    ROW_LAT,
    ROW_LE,
    ROW_Q,
    ROW_S,
    ROW_TH5,
)
from weldplace.robot.exact_ik import near_family_origins, refine_points
from weldplace.tolerances import ANGLE_TOL, REACH_TOL, SINGULAR_TOL, TIE_TOL

# The point loop reads 12 seam rows and writes 12 output rows. LLVM's default limit on
# runtime alias checks keeps such a loop scalar; raising it lets the loop vectorise
# (about 3x faster here, see benchmarks/bench_objective.py).
llvm.set_option("", "--vectorize-memory-check-threshold=512")

TWO_PI = 2.0 * math.pi
# the per-point codes the kernel writes, as plain ints (compile-time constants)
OK, UNREACHABLE, LIMIT, JUMP, COLLISION = (
    int(c)
    for c in (Failure.OK, Failure.UNREACHABLE, Failure.LIMIT, Failure.JUMP, Failure.COLLISION)
)

# Cephes atan (S. L. Moshier): rational approximation after range reduction, relative
# error ~1e-16; written with selects only so that it vectorises (libm's atan2 does not,
# and costs ~45 ns a call here).
_T3P8 = 2.41421356237309504880
_MOREBITS = 6.123233995736765886130e-17
_P0, _P1, _P2, _P3, _P4 = (
    -8.750608600031904122785e-1,
    -1.615753718733365076637e1,
    -7.500855792314704667340e1,
    -1.228866684490136173410e2,
    -6.485021904942025371773e1,
)
_Q0, _Q1, _Q2, _Q3, _Q4 = (
    2.485846490142306297962e1,
    1.650270098316988542046e2,
    4.328810604912902668951e2,
    4.853903996359136964868e2,
    1.945506571482613964425e2,
)


@njit(cache=True, inline="always", error_model="numpy")
def fast_atan2(y, x):
    """``atan2(y, x)`` in [−π, π] to ~1e-16 relative, branch-free (selects only)."""
    t = y / x
    at = abs(t)
    big = at > _T3P8
    mid = at > 0.66
    xr = -1.0 / at if big else ((at - 1.0) / (at + 1.0) if mid else at)
    y0 = 0.5 * math.pi if big else (0.25 * math.pi if mid else 0.0)
    ex = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    z = xr * xr
    num = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
    den = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
    r = y0 + (xr * (z * num / den) + xr + ex)
    r = -r if t < 0.0 else r
    r = r + (math.pi if y >= 0.0 else -math.pi) if x < 0.0 else r
    axis = 0.5 * math.pi if y > 0.0 else (-0.5 * math.pi if y < 0.0 else 0.0)
    return axis if x == 0.0 else r


@njit(cache=True, inline="always")
def wrap(x):
    """Wrap an angle within two turns of zero into (−π, π] (selects only)."""
    x = x - TWO_PI if x > math.pi else x
    x = x - TWO_PI if x > math.pi else x
    x = x + TWO_PI if x <= -math.pi else x
    return x + TWO_PI if x <= -math.pi else x


@njit(cache=True, inline="always")
def _column(zx, zy, zz, rx, ry, rz, Fx, Fy, Fz, inv_k):
    """One joint's share of ``C_e F``: with ``J = z × r`` and ``u = J·F``, returns
    ``J u / K`` (3 values) and ``u`` (the moment of F about the axis, Eq. 15)."""
    jx, jy, jz = zy * rz - zz * ry, zz * rx - zx * rz, zx * ry - zy * rx
    u = jx * Fx + jy * Fy + jz * Fz
    g = u * inv_k
    return jx * g, jy * g, jz * g, u


@njit(cache=True, inline="always")
def _share(z, r, F, M, inv_k):
    """One joint's share of ``Δx = J Δθ``: ``Δθ = (J_P·F + z·M) / K`` (Eq. 6) with
    ``J_P = z × r``; returns ``J_P Δθ`` and ``z Δθ``."""
    jx, jy, jz = z[1] * r[2] - z[2] * r[1], z[2] * r[0] - z[0] * r[2], z[0] * r[1] - z[1] * r[0]
    dth = (jx * F[0] + jy * F[1] + jz * F[2] + z[0] * M[0] + z[1] * M[1] + z[2] * M[2]) * inv_k
    return jx * dth, jy * dth, jz * dth, z[0] * dth, z[1] * dth, z[2] * dth


@njit(cache=True, inline="always")
def tcp_deflection(axes, arms, F, tx, ty, tz, torque, inv_k):
    """Linear TCP deflection ``Δx = J K⁻¹ Jᵀ W`` at one pose (docs/model.md §9, Eq. 6–7).

    ``axes``, ``arms``: the six joint axes z_i and TCP offsets ``p − o_i`` [m]; ``F`` the
    force [N], ``tx, ty, tz`` the TCP frame's axes, all 3-tuples in one frame; ``torque``
    [N·m] about ``tz``; ``inv_k (6,)`` joint compliances. Returns the deviation along
    feed, lateral, plunge [m] (the tool frame), its norm [m] and the tilt error of the tool
    axis ``|Δφ × z_tool|`` [rad].
    """
    M = (torque * tz[0], torque * tz[1], torque * tz[2])
    p0, p1, p2, w0, w1, w2 = _share(axes[0], arms[0], F, M, inv_k[0])
    d0, d1, d2, e0, e1, e2 = _share(axes[1], arms[1], F, M, inv_k[1])
    p0, p1, p2, w0, w1, w2 = p0 + d0, p1 + d1, p2 + d2, w0 + e0, w1 + e1, w2 + e2
    d0, d1, d2, e0, e1, e2 = _share(axes[2], arms[2], F, M, inv_k[2])
    p0, p1, p2, w0, w1, w2 = p0 + d0, p1 + d1, p2 + d2, w0 + e0, w1 + e1, w2 + e2
    d0, d1, d2, e0, e1, e2 = _share(axes[3], arms[3], F, M, inv_k[3])
    p0, p1, p2, w0, w1, w2 = p0 + d0, p1 + d1, p2 + d2, w0 + e0, w1 + e1, w2 + e2
    d0, d1, d2, e0, e1, e2 = _share(axes[4], arms[4], F, M, inv_k[4])
    p0, p1, p2, w0, w1, w2 = p0 + d0, p1 + d1, p2 + d2, w0 + e0, w1 + e1, w2 + e2
    d0, d1, d2, e0, e1, e2 = _share(axes[5], arms[5], F, M, inv_k[5])
    p0, p1, p2, w0, w1, w2 = p0 + d0, p1 + d1, p2 + d2, w0 + e0, w1 + e1, w2 + e2
    feed = p0 * tx[0] + p1 * tx[1] + p2 * tx[2]
    lat = p0 * ty[0] + p1 * ty[1] + p2 * ty[2]
    plunge = p0 * tz[0] + p1 * tz[1] + p2 * tz[2]
    phx = w0 * tx[0] + w1 * tx[1] + w2 * tx[2]
    phy = w0 * ty[0] + w1 * ty[1] + w2 * ty[2]
    norm = math.sqrt(feed * feed + lat * lat + plunge * plunge)
    return feed, lat, plunge, norm, math.sqrt(phx * phx + phy * phy)


@njit(cache=True, fastmath={"contract"}, error_model="numpy", noalias=True)
def solve_points(Rw, tw, inp, cfg, out, dfl=True):
    """IK in configuration ``cfg`` and the indices at every seam point of one placement.

    ``Rw (3, 3)``, ``tw (3,)`` place the workpiece; ``inp`` is the `KernelInput`. Fills
    ``out (N_ROWS, n)`` (rows: `ROWS`; the `DEV_ROWS` only with ``dfl``: a runtime flag, not
    a literal, whose two compiled copies took a fifth of the kernel's compile time).
    Unreachable points get a positive reach deficit ``|cos β| − 1`` and meaningless values.
    ``out`` shares no memory with the inputs (``noalias``: `weldplace.jitcache`).
    """
    S = inp.seam
    n = S.shape[1]
    d1, a1, a2, d6, L3 = inp.d1, inp.a1, inp.a2, inp.d6, inp.L3
    psi, cpsi, spsi = inp.psi, inp.cos_psi, inp.sin_psi
    off, invK, tool_R, tool_t, F_t = inp.offset, inp.inv_k, inp.tool_R, inp.tool_t, inp.force
    ssh = -1.0 if cfg // 4 == 1 else 1.0
    selb = -1.0 if (cfg // 2) % 2 == 0 else 1.0
    flip = cfg % 2
    sfl = -1.0 if flip == 1 else 1.0
    pfl = math.pi if flip == 1 else 0.0
    w00, w01, w02, w10, w11, w12, w20, w21, w22 = (
        Rw[0, 0],
        Rw[0, 1],
        Rw[0, 2],
        Rw[1, 0],
        Rw[1, 1],
        Rw[1, 2],
        Rw[2, 0],
        Rw[2, 1],
        Rw[2, 2],
    )
    t00, t01, t02, t10, t11, t12, t20, t21, t22 = (
        tool_R[0, 0],
        tool_R[0, 1],
        tool_R[0, 2],
        tool_R[1, 0],
        tool_R[1, 1],
        tool_R[1, 2],
        tool_R[2, 0],
        tool_R[2, 1],
        tool_R[2, 2],
    )
    tx, ty, tz = tool_t[0], tool_t[1], tool_t[2]
    f0, f1, f2 = F_t[0], F_t[1], F_t[2]
    k0, k1, k2, k3, k4, k5 = invK[0], invK[1], invK[2], invK[3], invK[4], invK[5]
    o0, o1, o2, o3, o4, o5 = off[0], off[1], off[2], off[3], off[4], off[5]
    tau = inp.torque
    for i in range(n):
        # seam pose in base: R = Rw · Ri, p = Rw · pi + tw
        a00, a01, a02 = S[0, i], S[1, i], S[2, i]
        a10, a11, a12 = S[3, i], S[4, i], S[5, i]
        a20, a21, a22 = S[6, i], S[7, i], S[8, i]
        R00 = w00 * a00 + w01 * a10 + w02 * a20
        R01 = w00 * a01 + w01 * a11 + w02 * a21
        R02 = w00 * a02 + w01 * a12 + w02 * a22
        R10 = w10 * a00 + w11 * a10 + w12 * a20
        R11 = w10 * a01 + w11 * a11 + w12 * a21
        R12 = w10 * a02 + w11 * a12 + w12 * a22
        R20 = w20 * a00 + w21 * a10 + w22 * a20
        R21 = w20 * a01 + w21 * a11 + w22 * a21
        R22 = w20 * a02 + w21 * a12 + w22 * a22
        px = w00 * S[9, i] + w01 * S[10, i] + w02 * S[11, i] + tw[0]
        py = w10 * S[9, i] + w11 * S[10, i] + w12 * S[11, i] + tw[1]
        pz = w20 * S[9, i] + w21 * S[10, i] + w22 * S[11, i] + tw[2]
        r00 = R00 * t00 + R01 * t01 + R02 * t02
        r01 = R00 * t10 + R01 * t11 + R02 * t12
        r02 = R00 * t20 + R01 * t21 + R02 * t22
        r10 = R10 * t00 + R11 * t01 + R12 * t02
        r11 = R10 * t10 + R11 * t11 + R12 * t12
        r12 = R10 * t20 + R11 * t21 + R12 * t22
        r20 = R20 * t00 + R21 * t01 + R22 * t02
        r21 = R20 * t10 + R21 * t11 + R22 * t12
        r22 = R20 * t20 + R21 * t21 + R22 * t22
        wx = px - (r00 * tx + r01 * ty + r02 * tz) - d6 * r02
        wy = py - (r10 * tx + r11 * ty + r12 * tz) - d6 * r12
        wz = pz - (r20 * tx + r21 * ty + r22 * tz) - d6 * r22
        rho = math.sqrt(wx * wx + wy * wy)
        tiny = rho <= 1e-15
        inv = 1.0 / (1.0 if tiny else rho)
        c1 = ssh * (1.0 if tiny else wx * inv)
        s1 = ssh * (0.0 if tiny else wy * inv)
        th1 = fast_atan2(s1, c1)
        dr, dh = ssh * rho - a1, wz - d1
        D2 = dr * dr + dh * dh
        cbr = (D2 - a2 * a2 - L3 * L3) / (2.0 * a2 * L3)
        acb = abs(cbr)
        deficit = acb - 1.0 if acb > 1.0 + REACH_TOL else 0.0
        cb = min(1.0, max(-1.0, cbr))
        sbm = math.sqrt(max(0.0, 1.0 - cb * cb))
        sbeta = selb * sbm  # the elbow branch is the sign of beta (docs/model.md §3)
        A, B = a2 + L3 * cb, L3 * sbeta
        iD2 = 1.0 / D2
        c2, s2 = (dr * A + dh * B) * iD2, (dh * A - dr * B) * iD2
        th2 = fast_atan2(s2, c2)
        th3 = fast_atan2(sbeta, cb) - psi
        c3, s3 = cb * cpsi + sbeta * spsi, sbeta * cpsi - cb * spsi
        c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
        e00, e01, e02 = c1 * c23, -c1 * s23, s1
        e10, e11, e12 = s1 * c23, -s1 * s23, -c1
        e20, e21 = s23, c23
        m00 = e00 * r00 + e10 * r10 + e20 * r20
        m01 = e00 * r01 + e10 * r11 + e20 * r21
        m02 = e00 * r02 + e10 * r12 + e20 * r22
        m10 = e02 * r00 + e12 * r10
        m11 = e02 * r01 + e12 * r11
        m12 = e02 * r02 + e12 * r12
        m22 = -(e01 * r02 + e11 * r12 + e21 * r22)
        sb = math.sqrt(m02 * m02 + m12 * m12)
        sing = sb < SINGULAR_TOL
        isb = 1.0 / (1.0 if sing else sb)
        ca = 1.0 if sing else m02 * isb
        sa = 0.0 if sing else m12 * isb
        a = 0.0 if sing else fast_atan2(m12, m02)
        b = fast_atan2(sb, m22)
        c = fast_atan2(ca * m10 - sa * m00, ca * m11 - sa * m01)
        a, b, c = a + pfl, sfl * b, c + pfl
        ca, sa = sfl * ca, sfl * sa
        out[0, i] = wrap(th1 - o0)
        out[1, i] = wrap(th2 - o1)
        out[2, i] = wrap(th3 - o2)
        out[3, i] = wrap(a - o3)
        out[4, i] = wrap(b - o4)
        out[5, i] = wrap(c - o5)
        Fx = R00 * f0 + R01 * f1 + R02 * f2
        Fy = R10 * f0 + R11 * f1 + R12 * f2
        Fz = R20 * f0 + R21 * f1 + R22 * f2
        # J_P column i = z_i × (p − o_i); u_i = J_i·F; C_e F = Σ J_i u_i / K_i (Eq. 8)
        CF0, CF1, CF2, _ = _column(0.0, 0.0, 1.0, px, py, pz, Fx, Fy, Fz, k0)
        o2x, o2y = a1 * c1, a1 * s1
        d0, d1_, d2_, u2 = _column(s1, -c1, 0.0, px - o2x, py - o2y, pz - d1, Fx, Fy, Fz, k1)
        CF0, CF1, CF2 = CF0 + d0, CF1 + d1_, CF2 + d2_
        r3x, r3y, r3z = px - (o2x + a2 * c1 * c2), py - (o2y + a2 * s1 * c2), pz - (d1 + a2 * s2)
        d0, d1_, d2_, u3 = _column(s1, -c1, 0.0, r3x, r3y, r3z, Fx, Fy, Fz, k2)
        CF0, CF1, CF2 = CF0 + d0, CF1 + d1_, CF2 + d2_
        # the wrist axes 4, 5, 6 pass through the wrist centre
        rx, ry, rz = px - wx, py - wy, pz - wz
        d0, d1_, d2_, _ = _column(-e01, -e11, -e21, rx, ry, rz, Fx, Fy, Fz, k3)
        CF0, CF1, CF2 = CF0 + d0, CF1 + d1_, CF2 + d2_
        d0, d1_, d2_, _ = _column(
            -sa * e00 + ca * e02, -sa * e10 + ca * e12, -sa * e20, rx, ry, rz, Fx, Fy, Fz, k4
        )
        CF0, CF1, CF2 = CF0 + d0, CF1 + d1_, CF2 + d2_
        d0, d1_, d2_, _ = _column(r02, r12, r22, rx, ry, rz, Fx, Fy, Fz, k5)
        CF0, CF1, CF2 = CF0 + d0, CF1 + d1_, CF2 + d2_
        FF = Fx * Fx + Fy * Fy + Fz * Fz
        L_e = math.sqrt(FF / (CF0 * CF0 + CF1 * CF1 + CF2 * CF2)) * 1e-6
        fz = s1 * Fx - c1 * Fy
        den = math.sqrt(max(FF - fz * fz, 0.0))
        okd = den > SINGULAR_TOL * math.sqrt(FF)
        iden = 1.0 / (den if okd else 1.0)
        La2 = abs(u2) * iden if okd else 0.0
        La3 = abs(u3) * iden if okd else 0.0
        out[6, i] = L_e
        out[7, i] = La2
        out[8, i] = La3
        out[9, i] = L_e / (1.0 + 0.5 * (La2 + La3))
        out[10, i] = b
        out[11, i] = deficit
        if dfl:
            z5 = (-sa * e00 + ca * e02, -sa * e10 + ca * e12, -sa * e20)
            rw = (rx, ry, rz)
            dev = tcp_deflection(
                (
                    (0.0, 0.0, 1.0),
                    (s1, -c1, 0.0),
                    (s1, -c1, 0.0),
                    (-e01, -e11, -e21),
                    z5,
                    (r02, r12, r22),
                ),
                ((px, py, pz), (px - o2x, py - o2y, pz - d1), (r3x, r3y, r3z), rw, rw, rw),
                (Fx, Fy, Fz),
                (R00, R10, R20),
                (R01, R11, R21),
                (R02, R12, R22),
                tau,
                invK,
            )
            for j in range(N_DEV):
                out[ROW_DEV + j, i] = dev[j]


@njit(cache=True, inline="always")
def _mark(code, joint, amount, i, kind, j, value):
    """Record failure ``kind`` of joint ``j`` at point ``i`` unless an earlier reason
    (a lower code: unreachable, then joint limit, then jump) is already recorded."""
    if code[i] == OK or kind < code[i]:
        code[i] = kind
        joint[i] = j
        amount[i] = value


@njit(cache=True, error_model="numpy")
def follow_joints(buf, qlo, qhi, max_step, code, joint, amount, excess):
    """Follow every joint continuously along the seam and check it against its limits.

    The joint rows of ``buf`` are unwrapped in place and shifted by whole turns so that
    the whole trajectory fits the limits when any shift does (the turn nearest zero at
    the start). Records in ``code``/``joint``/``amount`` the first reason each point fails
    (`LIMIT`: radians beyond the limit; `JUMP`: the step [rad] between neighbouring
    reachable points larger than ``max_step``, a branch change mid-weld) and adds the
    excess [rad] to ``excess``. ``code`` arrives holding `UNREACHABLE` (``excess`` the
    reach deficit) or `OK`.
    """
    n = buf.shape[1]
    u = np.empty(n)
    d = np.empty(n)
    all_ok = True
    for i in range(n):
        all_ok &= code[i] == OK
    for j in range(6):
        row = buf[ROW_Q + j]
        if all_ok:
            u0 = row[0]
            for i in range(1, n):  # vectorises
                d[i] = wrap(row[i] - row[i - 1])
            u[0] = u0
            for i in range(1, n):
                u[i] = u[i - 1] + d[i]
            for i in range(1, n):
                step = abs(d[i])
                if step > max_step:
                    _mark(code, joint, amount, i, JUMP, j, step)
                    excess[i] += step - max_step
        else:
            first = True
            u0 = prev_raw = prev_u = 0.0
            for i in range(n):
                if buf[ROW_DEFICIT, i] > 0.0:
                    continue
                if first:
                    val = row[i]
                    u0 = val
                    first = False
                else:
                    step = wrap(row[i] - prev_raw)
                    if abs(step) > max_step:
                        _mark(code, joint, amount, i, JUMP, j, abs(step))
                        excess[i] += abs(step) - max_step
                    val = prev_u + step
                prev_raw = row[i]
                prev_u = val
                u[i] = val
            if first:
                continue
        umin, umax = np.inf, -np.inf
        for i in range(n):
            if buf[ROW_DEFICIT, i] == 0.0:
                umin = min(umin, u[i])
                umax = max(umax, u[i])
        lo, hi = qlo[j], qhi[j]
        kmin = math.ceil((lo - ANGLE_TOL - umin) / TWO_PI)
        kmax = math.floor((hi + ANGLE_TOL - umax) / TWO_PI)
        if kmin <= kmax:
            k = min(max(round(-u0 / TWO_PI), kmin), kmax)
        else:
            k = round((0.5 * (lo + hi) - 0.5 * (umin + umax)) / TWO_PI)
        shift = TWO_PI * k
        for i in range(n):
            if buf[ROW_DEFICIT, i] > 0.0:
                continue
            val = u[i] + shift
            row[i] = val
            over = max(lo - val, val - hi)
            if over > ANGLE_TOL:
                _mark(code, joint, amount, i, LIMIT, j, over)
                excess[i] += over


def follow_path(q: np.ndarray, qlim: np.ndarray, max_step: float) -> FollowedPath:
    """`follow_joints` on one path of joint angles ``q (n, 6)`` [rad], every point reachable.

    ``qlim (6, 2)`` [rad] are the joint limits, ``max_step`` [rad] the largest step between
    neighbouring points. Returns the joints unwrapped and shifted by whole turns as the
    kernel follows them, and per point its first failure (`Failure.LIMIT` or `JUMP`), the
    joint (0-based, −1 where fine) and the amount [rad], in the kernel's own dtypes.
    """
    q = np.asarray(q, dtype=float)
    n = q.shape[0]
    buf = np.zeros((N_ROWS, n))  # the deficit row 0: every point reachable
    buf[ROW_Q : ROW_Q + 6] = q.T
    qlim = np.asarray(qlim, dtype=float)
    code = np.full(n, OK, np.int8)
    joint = np.full(n, -1, np.int16)
    amount = np.zeros(n)
    follow_joints(
        buf, np.ascontiguousarray(qlim[:, 0]), np.ascontiguousarray(qlim[:, 1]),
        float(max_step), code, joint, amount, np.zeros(n),
    )  # fmt: skip
    return FollowedPath(buf[ROW_Q : ROW_Q + 6].T.copy(), code, joint, amount)


class FollowedPath(NamedTuple):
    """What `follow_path` returns."""

    q: np.ndarray  #: (n, 6) joint angles as followed [rad]
    code: np.ndarray  #: (n,) int8 first failure (`Failure`)
    joint: np.ndarray  #: (n,) int16 joint (0-based) of that failure, −1 where fine
    amount: np.ndarray  #: (n,) [rad] past the limit, or the jump


@njit(cache=True)
def collide(buf, Rf, tf, inp, code, joint, amount, excess):
    """Check the capsules at every point that is otherwise fine (`cell.collision`): a
    clearance below ``inp.margin`` is a `COLLISION` of the nearest capsule (``joint``: its
    frame + `collision.TARGET_STRIDE` × target; ``amount``: the clearance [m]);
    ``excess`` gains the shortfall [m]. ``Rf``, ``tf`` place the fixture in the base frame."""
    n = buf.shape[1]
    ends, spheres, half, centre = collision.capsules_at(
        buf[ROW_Q : ROW_Q + 6], Rf, tf, inp.box, inp.spheres, inp.origins, inp.tool,
        inp.n_frames, inp.base, inp.caps,
    )  # fmt: skip
    br = spheres[0, 4:]  # scratch (its row holds 4 + 11 values)
    first_mesh = collision.FIRST_OBSTACLE + inp.boxes.shape[0] + inp.cyls.shape[0]
    ok = np.empty(n, dtype=np.bool_)
    for i in range(n):
        ok[i] = code[i] == OK
    near = collision.near_targets(
        ends, ok, inp.caps, Rf, tf, half, centre, inp.has_box, inp.boxes, inp.cyls, spheres,
        np.full(inp.caps.shape[0], inp.margin),
    )  # fmt: skip
    for i in range(n):
        if code[i] != OK:
            continue
        c, what = collision.point_clearance(
            ends, i, inp.caps, Rf, tf, half, centre, inp.has_box, inp.boxes, inp.cyls, spheres,
            inp.margin, br, near,
        )  # fmt: skip
        for m in range(inp.caps.shape[0] if inp.meshes.shape[0] > 0 else 0):  # meshes
            pa, pb = collision.ends_at(ends, m, i)
            c, what = mesh_clearance(
                inp.meshes, inp.mesh_values, Rf, tf, pa, pb, inp.caps[m, 7], c, what,
                int(inp.caps[m, 0]), first_mesh,
            )  # fmt: skip
        if c < inp.margin:
            _mark(code, joint, amount, i, COLLISION, what, c)
            excess[i] += inp.margin - c


@njit(cache=True, inline="always")
def _better(k0, k1, b0, b1):
    """Lexicographic ``(k0, k1) < (b0, b1)`` with ties within `TIE_TOL` relative going to the
    earlier configuration (noflip before flip, whose S_P differ only by round-off)."""
    if b0 == np.inf:
        return True
    t0 = TIE_TOL * max(1.0, abs(b0))
    if k0 < b0 - t0:
        return True
    return abs(k0 - b0) <= t0 and k1 < b1 - TIE_TOL * max(1.0, abs(b1))


@njit(cache=True)
def placement_rotation(P):
    """``Rz(A) · Ry(B) · Rx(C)`` and the translation of a placement ``P (6,)`` [m, °]."""
    return rotation_in(P, np.empty((3, 3)), np.empty(3))


@njit(cache=True)
def rotation_in(P, R, t):
    """`placement_rotation` into ``R (3, 3)`` and ``t (3,)``; returns them."""
    deg = math.pi / 180.0
    ca, sa = math.cos(P[3] * deg), math.sin(P[3] * deg)
    cb, sb = math.cos(P[4] * deg), math.sin(P[4] * deg)
    cc, sc = math.cos(P[5] * deg), math.sin(P[5] * deg)
    R[0, 0], R[0, 1], R[0, 2] = ca * cb, ca * sb * sc - sa * cc, ca * sb * cc + sa * sc
    R[1, 0], R[1, 1], R[1, 2] = sa * cb, sa * sb * sc + ca * cc, sa * sb * cc - ca * sc
    R[2, 0], R[2, 1], R[2, 2] = -sb, cb * sc, cb * cc
    t[0], t[1], t[2] = P[0], P[1], P[2]
    return R, t


@njit(cache=True, parallel=True, error_model="numpy")
def evaluate_batch(P, inp, out):
    """Evaluate ``m`` placements ``P (m, 6)`` [m, °] of the problem ``inp`` (`KernelInput`)
    into ``out`` (`KernelOutput`, ``m`` rows).

    For each placement the configurations in ``inp.configs`` are tried and the best is kept:
    the feasible one with the largest S_P, else the one with the smallest violation.
    Per point, ``out`` holds that configuration's joint angles and `INDEX_ROWS` (NaN where
    unreachable) and the first failure reason (see `follow_joints`).
    """
    S = inp.seam
    m, n = P.shape[0], S.shape[1]
    n_ind = len(INDEX_ROWS)
    # outputs by name, outside the parallel loop (numba's parfors lose writes made
    # through a tuple's attribute inside prange)
    S_P, n_fail, n_jump, excess = out.S_P, out.n_fail, out.n_jump, out.excess
    n_collide = out.n_collide
    cell_viol, min_th5, chosen = out.cell_violation, out.min_theta5, out.configuration
    max_lat, dev_out, dfl = out.max_lateral, out.deviation, inp.deflect
    q_out, ind_out = out.q, out.indices
    code_out, joint_out, amount_out = out.code, out.joint, out.amount
    exact = near_family_origins(inp.origins)
    for t in prange(m):
        Rw, tw = placement_rotation(P[t])
        if inp.cell_on:
            pts = np.empty((n, 3))
            for i in range(n):
                for a in range(3):
                    pts[i, a] = (
                        Rw[a, 0] * S[9, i] + Rw[a, 1] * S[10, i] + Rw[a, 2] * S[11, i] + tw[a]
                    )
            cell_viol[t] = cell_violation(Rw, tw, inp.box, inp.has_box, pts, inp.radius, inp.height)
            if inp.between_on:  # the seam's segments too (objective.between)
                cell_viol[t] += between.seam_keepout(pts, inp.radius, inp.height)
            if inp.boxes.shape[0] + inp.cyls.shape[0] > 0:
                intr = np.empty(inp.boxes.shape[0] + inp.cyls.shape[0])
                obstacle_intrusions(Rw, tw, inp.box, inp.has_box, pts, inp.boxes, inp.cyls, intr)
                cell_viol[t] += intr.sum()
            if inp.meshes.shape[0] > 0:  # seam points and fixture in base-frame meshes
                M, V, W = inp.meshes, inp.mesh_values, inp.mesh_vertices
                cell_viol[t] += mesh_intrusion(M, V, W, Rw, tw, inp.box, inp.has_box, pts)
                # workpiece meshes against floor, keep-out, base boxes and cylinders
                r, hk, B, C = inp.radius, inp.height, inp.boxes, inp.cyls
                cell_viol[t] += workpiece_mesh_violation(M, V, W, Rw, tw, r, hk, B, C)
        else:
            cell_viol[t] = 0.0
        Rb, tb = Rw, tw  # the placement in the base frame (cell and capsules)
        if inp.has_base:  # the cell is in the base frame, the IK in MDH frame 0
            Rw, tw = inp.base_R @ Rw, inp.base_R @ tw + inp.base_t
        buf = np.empty((N_ROWS, n))
        code = np.empty(n, dtype=np.int8)
        joint = np.empty(n, dtype=np.int16)
        amount = np.empty(n)
        exc = np.empty(n)
        best0, best1 = np.inf, np.inf
        for c in range(inp.configs.shape[0]):
            solve_points(Rw, tw, inp, inp.configs[c], buf, dfl)
            if exact:  # a robot near the family: Newton on its exact chain (robot.exact_ik)
                o, T, F, K = inp.origins, inp.tool, inp.force, inp.inv_k
                refine_points(Rw, tw, S, o, T, F, K, buf, ROW_Q, ROW_TH5, ROW_DEFICIT)
            for i in range(n):
                exc[i] = buf[ROW_DEFICIT, i]
                code[i] = UNREACHABLE if exc[i] > 0.0 else OK
                joint[i] = -1
                amount[i] = exc[i]
            follow_joints(buf, inp.q_lo, inp.q_hi, inp.max_step, code, joint, amount, exc)
            if inp.between_on:  # between the points (objective.between)
                beta0 = inp.offset[2] + inp.psi
                between.segment_limits(buf, inp.q_lo, inp.q_hi, beta0, code, joint, amount, exc)
            if inp.collide_on and inp.between_on:
                between.collide(buf, Rb, tb, inp, code, joint, amount, exc)
            elif inp.collide_on:
                collide(buf, Rb, tb, inp, code, joint, amount, exc)
            nf = 0
            nj = 0
            nc = 0
            es = 0.0
            total = 0.0
            for i in range(n):
                if code[i] != OK:
                    nf += 1
                    es += exc[i]
                    nj += code[i] == JUMP
                    nc += code[i] == COLLISION
                if buf[ROW_DEFICIT, i] == 0.0:
                    total += buf[ROW_S, i]
            # rank: feasible by -S_P, infeasible by point violations (the cell is shared)
            key0 = 0.0 if nf == 0 else 1.0 + nf + es
            key1 = -total if nf == 0 else 0.0
            if not _better(key0, key1, best0, best1):
                continue
            best0, best1 = key0, key1
            S_P[t] = total
            n_fail[t] = nf
            n_jump[t] = nj
            n_collide[t] = nc
            excess[t] = es
            chosen[t] = inp.configs[c]
            th5 = np.inf
            lat = -1.0
            for i in range(n):
                code_out[t, i] = code[i]
                joint_out[t, i] = joint[i]
                amount_out[t, i] = amount[i]
                reach = buf[ROW_DEFICIT, i] == 0.0
                if reach:
                    th5 = min(th5, abs(buf[ROW_TH5, i]))
                if dfl:
                    lat = max(lat, abs(buf[ROW_LAT, i])) if reach else lat
                    for j in range(N_DEV):
                        dev_out[t, i, j] = buf[ROW_DEV + j, i] if reach else np.nan
                for j in range(6):
                    q_out[t, i, j] = buf[ROW_Q + j, i] if reach else np.nan
                for j in range(n_ind):
                    ind_out[t, i, j] = buf[ROW_LE + j, i] if reach else np.nan
            min_th5[t] = th5
            max_lat[t] = lat if lat >= 0.0 else np.nan
