"""Compiled hot path: placements × seam points → IK, indices, limits, cell, S_P.

One call evaluates a batch of placements in parallel (numba ``prange`` over placements),
every seam point of each. The algebra is the same as `weldplace.robot.ik` and
`weldplace.stability.indices` but written without matrix products or trigonometry where
a closed form exists; `weldplace.objective.reference` holds the plain per-pose version
and the tests tie the two together.

The kernel is specialised to the analytic-IK robot family (`robot.ik.check_ik_family`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

TWO_PI = 2.0 * math.pi
LIMIT_TOL = 1e-9
# geo layout: d1, a1, a2, a3, d4, d6, L3, psi, cos psi, sin psi
N_GEO = 10


@njit(cache=True, inline="always")
def _wrap(x):
    """Wrap an angle within a few turns of zero into (−π, π] (no fmod: this is hot)."""
    while x > math.pi:
        x -= TWO_PI
    while x <= -math.pi:
        x += TWO_PI
    return x


# Cephes atan (S. L. Moshier): rational approximation after range reduction, relative
# error ~1e-16. libm's atan2 costs ~45 ns here and the kernel needs six per seam point.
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


@njit(cache=True, inline="always")
def _atan(x):
    neg = x < 0.0
    if neg:
        x = -x
    if x > _T3P8:
        y, extra, x = 0.5 * math.pi, _MOREBITS, -1.0 / x
    elif x <= 0.66:
        y, extra = 0.0, 0.0
    else:
        y, extra, x = 0.25 * math.pi, 0.5 * _MOREBITS, (x - 1.0) / (x + 1.0)
    z = x * x
    num = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
    den = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
    y = y + (x * (z * num / den) + x + extra)
    return -y if neg else y


@njit(cache=True, inline="always")
def fast_atan2(y, x):
    """``atan2(y, x)`` in [−π, π], to ~1e-16 relative, several times faster than libm here."""
    if x == 0.0:
        if y > 0.0:
            return 0.5 * math.pi
        if y < 0.0:
            return -0.5 * math.pi
        return 0.0
    z = _atan(y / x)
    if x < 0.0:
        z = z + math.pi if y >= 0.0 else z - math.pi
    return z


@njit(cache=True, inline="always")
def _solve_point(R, p, geo, off, invK, tool_R, tool_t, F_t, cfg, q, ind, i):
    """IK in one configuration and the indices at one TCP pose ``(R, p)``.

    Writes ``q[i, :6]`` [rad] and ``ind[i, :5] = L_e [N/µm], L_a2, L_a3 [m], S, theta5``.
    Returns 0.0 if reachable, else the reach deficit ``|cos β| − 1 > 0``.
    Scalars only: no allocation in the innermost loop.
    """
    d1, a1, a2, d6, L3, psi, cpsi, spsi = (
        geo[0],
        geo[1],
        geo[2],
        geo[5],
        geo[6],
        geo[7],
        geo[8],
        geo[9],
    )
    shoulder, elbow, flip = cfg // 4, (cfg // 2) % 2, cfg % 2
    # flange rotation R6 = R · tool_Rᵀ
    r00 = R[0, 0] * tool_R[0, 0] + R[0, 1] * tool_R[0, 1] + R[0, 2] * tool_R[0, 2]
    r01 = R[0, 0] * tool_R[1, 0] + R[0, 1] * tool_R[1, 1] + R[0, 2] * tool_R[1, 2]
    r02 = R[0, 0] * tool_R[2, 0] + R[0, 1] * tool_R[2, 1] + R[0, 2] * tool_R[2, 2]
    r10 = R[1, 0] * tool_R[0, 0] + R[1, 1] * tool_R[0, 1] + R[1, 2] * tool_R[0, 2]
    r11 = R[1, 0] * tool_R[1, 0] + R[1, 1] * tool_R[1, 1] + R[1, 2] * tool_R[1, 2]
    r12 = R[1, 0] * tool_R[2, 0] + R[1, 1] * tool_R[2, 1] + R[1, 2] * tool_R[2, 2]
    r20 = R[2, 0] * tool_R[0, 0] + R[2, 1] * tool_R[0, 1] + R[2, 2] * tool_R[0, 2]
    r21 = R[2, 0] * tool_R[1, 0] + R[2, 1] * tool_R[1, 1] + R[2, 2] * tool_R[1, 2]
    r22 = R[2, 0] * tool_R[2, 0] + R[2, 1] * tool_R[2, 1] + R[2, 2] * tool_R[2, 2]
    tx, ty, tz = tool_t[0], tool_t[1], tool_t[2]
    px, py, pz = p[0], p[1], p[2]
    wx = px - (r00 * tx + r01 * ty + r02 * tz) - d6 * r02
    wy = py - (r10 * tx + r11 * ty + r12 * tz) - d6 * r12
    wz = pz - (r20 * tx + r21 * ty + r22 * tz) - d6 * r22
    rho = math.sqrt(wx * wx + wy * wy)
    if rho > 1e-15:
        c1, s1 = wx / rho, wy / rho
    else:
        c1, s1 = 1.0, 0.0
    th1 = fast_atan2(s1, c1)
    r = rho
    if shoulder == 1:
        c1, s1, r = -c1, -s1, -rho
        th1 = th1 + math.pi
    dr, dh = r - a1, wz - d1
    D2 = dr * dr + dh * dh
    cb = (D2 - a2 * a2 - L3 * L3) / (2.0 * a2 * L3)
    if abs(cb) > 1.0 + 1e-9:
        return abs(cb) - 1.0
    cb = min(1.0, max(-1.0, cb))
    sbm = math.sqrt(max(0.0, 1.0 - cb * cb))
    sgn = 1.0 if dr >= 0.0 else -1.0
    # sin(beta) of sign -sgn(dr) puts the elbow above the shoulder-wrist line ("up")
    sbeta = -sgn * sbm if elbow == 0 else sgn * sbm
    A, B = a2 + L3 * cb, L3 * sbeta
    c2, s2 = (dr * A + dh * B) / D2, (dh * A - dr * B) / D2
    th2 = fast_atan2(s2, c2)
    th3 = fast_atan2(sbeta, cb) - psi
    c3, s3 = cb * cpsi + sbeta * spsi, sbeta * cpsi - cb * spsi
    c23, s23 = c2 * c3 - s2 * s3, s2 * c3 + c2 * s3
    # R03 = Rz(th1) Rx(90°) Rz(th2 + th3), columns e0, e1, e2
    e00, e01, e02 = c1 * c23, -c1 * s23, s1
    e10, e11, e12 = s1 * c23, -s1 * s23, -c1
    e20, e21 = s23, c23
    # M = Rx(90°)ᵀ R03ᵀ R6 = Rz(th4) Ry(th5) Rz(th6); rows 0, 2, -1 of N = R03ᵀ R6
    m00 = e00 * r00 + e10 * r10 + e20 * r20
    m01 = e00 * r01 + e10 * r11 + e20 * r21
    m02 = e00 * r02 + e10 * r12 + e20 * r22
    m10 = e02 * r00 + e12 * r10
    m11 = e02 * r01 + e12 * r11
    m12 = e02 * r02 + e12 * r12
    m22 = -(e01 * r02 + e11 * r12 + e21 * r22)
    sb = math.sqrt(m02 * m02 + m12 * m12)
    if sb < 1e-12:
        ca, sa, a = 1.0, 0.0, 0.0
    else:
        ca, sa = m02 / sb, m12 / sb
        a = fast_atan2(m12, m02)
    b = fast_atan2(sb, m22)
    c = fast_atan2(ca * m10 - sa * m00, ca * m11 - sa * m01)
    if flip == 1:
        a, b, c = a + math.pi, -b, c + math.pi
        ca, sa = -ca, -sa
    q[i, 0] = _wrap(th1 - off[0])
    q[i, 1] = _wrap(th2 - off[1])
    q[i, 2] = _wrap(th3 - off[2])
    q[i, 3] = _wrap(a - off[3])
    q[i, 4] = _wrap(b - off[4])
    q[i, 5] = _wrap(c - off[5])
    # force in the base frame (Eq. 13)
    Fx = R[0, 0] * F_t[0] + R[0, 1] * F_t[1] + R[0, 2] * F_t[2]
    Fy = R[1, 0] * F_t[0] + R[1, 1] * F_t[1] + R[1, 2] * F_t[2]
    Fz = R[2, 0] * F_t[0] + R[2, 1] * F_t[1] + R[2, 2] * F_t[2]
    # J_P columns j_i = z_i × (p − o_i); u_i = j_i · F; C_e F = Σ j_i u_i / K_i (Eq. 8)
    # joint 1: z = (0, 0, 1) through the origin
    jx, jy = -py, px
    u = jx * Fx + jy * Fy
    g = u * invK[0]
    CF0, CF1, CF2 = jx * g, jy * g, 0.0
    # joints 2 and 3: z = (s1, -c1, 0) through o2 and the elbow o3
    o2x, o2y = a1 * c1, a1 * s1
    u2 = u3 = 0.0
    for k in range(2):
        if k == 0:
            rx, ry, rz = px - o2x, py - o2y, pz - d1
        else:
            rx = px - (o2x + a2 * c1 * c2)
            ry = py - (o2y + a2 * s1 * c2)
            rz = pz - (d1 + a2 * s2)
        jx, jy, jz = -c1 * rz, -s1 * rz, s1 * ry + c1 * rx
        u = jx * Fx + jy * Fy + jz * Fz
        if k == 0:
            u2 = u
        else:
            u3 = u
        g = u * invK[1 + k]
        CF0 += jx * g
        CF1 += jy * g
        CF2 += jz * g
    # wrist joints 4, 5, 6 through the wrist centre
    rx, ry, rz = px - wx, py - wy, pz - wz
    for k in range(3):
        if k == 0:
            zx, zy, zz = -e01, -e11, -e21
        elif k == 1:
            zx, zy, zz = -sa * e00 + ca * e02, -sa * e10 + ca * e12, -sa * e20
        else:
            zx, zy, zz = r02, r12, r22
        jx = zy * rz - zz * ry
        jy = zz * rx - zx * rz
        jz = zx * ry - zy * rx
        u = jx * Fx + jy * Fy + jz * Fz
        g = u * invK[3 + k]
        CF0 += jx * g
        CF1 += jy * g
        CF2 += jz * g
    FF = Fx * Fx + Fy * Fy + Fz * Fz
    L_e = math.sqrt(FF / (CF0 * CF0 + CF1 * CF1 + CF2 * CF2)) * 1e-6
    # Eq. 15: the moment z·((p − o) × F) equals j_i · F = u_i; joints 2 and 3 are parallel
    fz = s1 * Fx - c1 * Fy
    den = math.sqrt(max(FF - fz * fz, 0.0))
    if den > 1e-12 * math.sqrt(FF):
        La2, La3 = abs(u2) / den, abs(u3) / den
    else:
        La2, La3 = 0.0, 0.0
    ind[i, 0] = L_e
    ind[i, 1] = La2
    ind[i, 2] = La3
    ind[i, 3] = L_e / (1.0 + 0.5 * (La2 + La3))
    ind[i, 4] = b
    return 0.0


@njit(cache=True)
def _follow_joints(q, ok, qlo, qhi, max_step, fail, excess):
    """Follow every joint continuously along the seam and check it against its limits.

    ``q (n, 6)`` is unwrapped in place and shifted by whole turns so that the whole
    trajectory fits the limits when any shift does (the turn nearest zero at the start).
    Marks ``fail[i]`` and adds to ``excess[i]`` [rad] for limit breaches and for steps
    between neighbouring points larger than ``max_step`` (a branch jump mid-weld).
    """
    n = q.shape[0]
    u = np.empty(n)
    for j in range(6):
        first = True
        u0 = prev_raw = prev_u = 0.0
        for i in range(n):
            if not ok[i]:
                continue
            if first:
                val = q[i, j]
                u0 = val
                first = False
            else:
                d = _wrap(q[i, j] - prev_raw)
                if abs(d) > max_step:
                    fail[i] = True
                    excess[i] += abs(d) - max_step
                val = prev_u + d
            prev_raw = q[i, j]
            prev_u = val
            u[i] = val
        if first:
            continue
        umin, umax = np.inf, -np.inf
        for i in range(n):
            if ok[i]:
                umin = min(umin, u[i])
                umax = max(umax, u[i])
        lo, hi = qlo[j], qhi[j]
        kmin = math.ceil((lo - LIMIT_TOL - umin) / TWO_PI)
        kmax = math.floor((hi + LIMIT_TOL - umax) / TWO_PI)
        if kmin <= kmax:
            k = min(max(round(-u0 / TWO_PI), kmin), kmax)
        else:
            k = round((0.5 * (lo + hi) - 0.5 * (umin + umax)) / TWO_PI)
        for i in range(n):
            if not ok[i]:
                continue
            val = u[i] + TWO_PI * k
            q[i, j] = val
            over = max(lo - val, val - hi)
            if over > LIMIT_TOL:
                fail[i] = True
                excess[i] += over


@njit(cache=True)
def _hull_distance(pts, m):
    """Distance [m] from the origin to the convex hull of the first ``m`` 2-D points."""
    order = np.argsort(pts[:m, 0] + 1e-9 * pts[:m, 1])
    P = pts[:m][order]
    hull = np.empty((2 * m + 1, 2))
    h = 0
    for i in range(m):  # lower hull
        while (
            h >= 2
            and (
                (hull[h - 1, 0] - hull[h - 2, 0]) * (P[i, 1] - hull[h - 2, 1])
                - (hull[h - 1, 1] - hull[h - 2, 1]) * (P[i, 0] - hull[h - 2, 0])
            )
            <= 0.0
        ):
            h -= 1
        hull[h] = P[i]
        h += 1
    lower = h + 1
    for i in range(m - 2, -1, -1):  # upper hull
        while (
            h >= lower
            and (
                (hull[h - 1, 0] - hull[h - 2, 0]) * (P[i, 1] - hull[h - 2, 1])
                - (hull[h - 1, 1] - hull[h - 2, 1]) * (P[i, 0] - hull[h - 2, 0])
            )
            <= 0.0
        ):
            h -= 1
        hull[h] = P[i]
        h += 1
    h = max(h - 1, 1)  # last point repeats the first
    if h >= 3:
        inside = True
        for k in range(h):
            ax, ay = hull[k, 0], hull[k, 1]
            bx, by = hull[(k + 1) % h, 0], hull[(k + 1) % h, 1]
            if (bx - ax) * (-ay) - (by - ay) * (-ax) < 0.0:
                inside = False
                break
        if inside:
            return 0.0
    best = math.hypot(hull[0, 0], hull[0, 1])
    for k in range(h):
        ax, ay = hull[k, 0], hull[k, 1]
        bx, by = hull[(k + 1) % h, 0], hull[(k + 1) % h, 1]
        ex, ey = bx - ax, by - ay
        ee = ex * ex + ey * ey
        t = 0.0 if ee == 0.0 else min(1.0, max(0.0, -(ax * ex + ay * ey) / ee))
        best = min(best, math.hypot(ax + t * ex, ay + t * ey))
    return best


@njit(cache=True)
def box_corners(Rw, tw, box):
    """The 8 corners ``(8, 3)`` of an axis-aligned box ``[lo, hi]`` placed by ``(Rw, tw)``;
    corner c takes lo or hi in axis k by bit k of c."""
    corners = np.empty((8, 3))
    for c in range(8):
        loc0 = box[(c >> 0) & 1, 0]
        loc1 = box[(c >> 1) & 1, 1]
        loc2 = box[(c >> 2) & 1, 2]
        for k in range(3):
            corners[c, k] = Rw[k, 0] * loc0 + Rw[k, 1] * loc1 + Rw[k, 2] * loc2 + tw[k]
    return corners


@njit(cache=True)
def box_axis_distance(corners, height):
    """Exact horizontal distance [m] from the z axis to the part of a box with
    ``0 ≤ z ≤ height``; ``inf`` if the box misses that range.

    The projection of box ∩ slab is the convex hull of the box corners inside the slab
    and the points where box edges cross the slab planes.
    """
    verts = np.empty((32, 2))
    m = 0
    for c in range(8):
        if 0.0 <= corners[c, 2] <= height:
            verts[m, 0], verts[m, 1] = corners[c, 0], corners[c, 1]
            m += 1
    for bit in (1, 2, 4):
        for c in range(8):
            if c & bit:
                continue
            za, zb = corners[c, 2], corners[c | bit, 2]
            for z0 in (0.0, height):
                if (za - z0) * (zb - z0) < 0.0:
                    t = (z0 - za) / (zb - za)
                    verts[m, 0] = corners[c, 0] + t * (corners[c | bit, 0] - corners[c, 0])
                    verts[m, 1] = corners[c, 1] + t * (corners[c | bit, 1] - corners[c, 1])
                    m += 1
    if m == 0:
        return np.inf
    return _hull_distance(verts, m)


@njit(cache=True)
def cell_violation(Rw, tw, box, has_box, pts, radius, height):
    """Depth [m] by which the placed fixture box and seam points break the cell.

    Floor: how far the lowest box corner or seam point lies below z = 0. Keep-out
    cylinder (``radius``, floor to ``height``): ``radius − d``, with ``d`` the exact
    `box_axis_distance` (and each seam point's own distance to the axis).
    """
    floor, cyl = 0.0, 0.0
    if has_box:
        corners = box_corners(Rw, tw, box)
        for c in range(8):
            floor = max(floor, -corners[c, 2])
        cyl = max(cyl, radius - box_axis_distance(corners, height))
    for i in range(pts.shape[0]):
        floor = max(floor, -pts[i, 2])
        if 0.0 <= pts[i, 2] <= height:
            cyl = max(cyl, radius - math.sqrt(pts[i, 0] * pts[i, 0] + pts[i, 1] * pts[i, 1]))
    return floor + cyl


@njit(cache=True)
def _placement(
    Rw,
    tw,
    seam_R,
    seam_p,
    geo,
    off,
    invK,
    qlo,
    qhi,
    tool_R,
    tool_t,
    F_t,
    cfg,
    max_step,
    q,
    ind,
    ok,
    fail,
    excess,
):
    """One placement in one configuration; fills the per-point arrays, returns S_P."""
    n = seam_p.shape[0]
    R = np.empty((3, 3))
    p = np.empty(3)
    for i in range(n):
        for a in range(3):
            p[a] = Rw[a, 0] * seam_p[i, 0] + Rw[a, 1] * seam_p[i, 1] + Rw[a, 2] * seam_p[i, 2]
            p[a] += tw[a]
            for b in range(3):
                R[a, b] = (
                    Rw[a, 0] * seam_R[i, 0, b]
                    + Rw[a, 1] * seam_R[i, 1, b]
                    + Rw[a, 2] * seam_R[i, 2, b]
                )
        deficit = _solve_point(R, p, geo, off, invK, tool_R, tool_t, F_t, cfg, q, ind, i)
        ok[i] = deficit == 0.0
        fail[i] = not ok[i]
        excess[i] = deficit
        if not ok[i]:
            for j in range(6):
                q[i, j] = np.nan
            for j in range(5):
                ind[i, j] = np.nan
    _follow_joints(q, ok, qlo, qhi, max_step, fail, excess)
    total = 0.0
    for i in range(n):
        if ok[i]:
            total += ind[i, 3]
    return total


@njit(cache=True, inline="always")
def _better(k0, k1, b0, b1):
    """Lexicographic ``(k0, k1) < (b0, b1)`` with ties within 1e-9 relative going to the
    earlier configuration (noflip before flip, whose S_P differ only by round-off)."""
    if b0 == np.inf:
        return True
    t0 = 1e-9 * max(1.0, abs(b0))
    if k0 < b0 - t0:
        return True
    return abs(k0 - b0) <= t0 and k1 < b1 - 1e-9 * max(1.0, abs(b1))


@njit(cache=True, parallel=True)
def evaluate_batch(
    Tw,
    seam_R,
    seam_p,
    geo,
    off,
    invK,
    qlo,
    qhi,
    tool_R,
    tool_t,
    F_t,
    configs,
    max_step,
    cell_on,
    box,
    has_box,
    radius,
    height,
    S_P,
    n_fail,
    excess_sum,
    cell_viol,
    min_th5,
    chosen,
    q_out,
    ind_out,
    ok_out,
    fail_out,
):
    """Evaluate ``m`` placements ``Tw (m, 4, 4)`` on a seam of ``n`` poses.

    For each placement the configurations in ``configs`` are tried and the best is kept:
    the feasible one with the largest S_P, else the one with the smallest violation.
    Outputs are ``(m,)`` summaries and ``(m, n, ...)`` per-point arrays of that choice.
    """
    m, n = Tw.shape[0], seam_p.shape[0]
    for t in prange(m):
        Rw = Tw[t, :3, :3]
        tw = Tw[t, :3, 3]
        pts = np.empty((n, 3))
        for i in range(n):
            for a in range(3):
                pts[i, a] = (
                    Rw[a, 0] * seam_p[i, 0]
                    + Rw[a, 1] * seam_p[i, 1]
                    + Rw[a, 2] * seam_p[i, 2]
                    + tw[a]
                )
        cell_viol[t] = cell_violation(Rw, tw, box, has_box, pts, radius, height) if cell_on else 0.0
        q = np.empty((n, 6))
        ind = np.empty((n, 5))
        ok = np.empty(n, dtype=np.bool_)
        fail = np.empty(n, dtype=np.bool_)
        exc = np.empty(n)
        best_key0, best_key1 = np.inf, np.inf
        for c in range(configs.shape[0]):
            total = _placement(
                Rw,
                tw,
                seam_R,
                seam_p,
                geo,
                off,
                invK,
                qlo,
                qhi,
                tool_R,
                tool_t,
                F_t,
                configs[c],
                max_step,
                q,
                ind,
                ok,
                fail,
                exc,
            )
            nf = 0
            es = 0.0
            for i in range(n):
                if fail[i]:
                    nf += 1
                    es += exc[i]
            # rank: feasible by -S_P, infeasible by point violations (the cell is shared)
            key0 = 0.0 if nf == 0 else 1.0 + nf + es
            key1 = -total if nf == 0 else 0.0
            if _better(key0, key1, best_key0, best_key1):
                best_key0, best_key1 = key0, key1
                S_P[t] = total
                n_fail[t] = nf
                excess_sum[t] = es
                chosen[t] = configs[c]
                th5 = np.inf
                for i in range(n):
                    if ok[i]:
                        th5 = min(th5, abs(ind[i, 4]))
                    ok_out[t, i] = ok[i]
                    fail_out[t, i] = fail[i]
                    for j in range(6):
                        q_out[t, i, j] = q[i, j]
                    for j in range(5):
                        ind_out[t, i, j] = ind[i, j]
                min_th5[t] = th5
