"""Arm and tool collision: capsules on the robot's links against fixture, obstacles, floor.

A capsule is a segment between two points of one link frame (MDH frames 1–6, or the TCP
frame for the spindle housing) and a radius [m]. At every seam point the robot's joint
angles place every capsule; its clearance to the placed fixture box, each obstacle
(`cell.obstacles`) and the floor is the segment's exact signed distance
(`cell.distance`) minus the radius. Below the collision margin the point fails with
reason `COLLISION`: "collision: link N with fixture, −x mm".

Robot files declare the geometry (`robot.capsules`).
"""

from __future__ import annotations

import math

import numpy as np

from weldplace.cell.distance import segment_box, segment_box_apart, segment_cylinder
from weldplace.jitcache import njit
from weldplace.robot.capsules import TOOL_FRAME

#: collision targets in the kernel's code: fixture, floor, then obstacles from here on
FIXTURE, FLOOR, FIRST_OBSTACLE = 0, 1, 2
#: the kernel stores a collision's link frame and target as ``frame + TARGET_STRIDE * target``
TARGET_STRIDE = 8


def frame_name(frame: int) -> str:
    return "tool" if frame == TOOL_FRAME else f"link {frame}"


def target_name(target: int, obstacles: list[str]) -> str:
    if target == FIXTURE:
        return "fixture"
    if target == FLOOR:
        return "floor"
    return f"obstacle {obstacles[target - FIRST_OBSTACLE]!r}"


# Cephes sin and cos on [−π/4, π/4] (S. L. Moshier), after reduction by π/2: branch-free,
# so that the loop over seam points vectorises (libm's sin and cos do not, ~35 ns a pair)
_SIN = (
    1.58962301576546568060e-10,
    -2.50507477628578072866e-8,
    2.75573136213857245213e-6,
    -1.98412698295895385996e-4,
    8.33333333332211858878e-3,
    -1.66666666666666307295e-1,
)
_COS = (
    -1.13585365213876817300e-11,
    2.08757008419747316778e-9,
    -2.75573141792967388112e-7,
    2.48015872888517045348e-5,
    -1.38888888888730564116e-3,
    4.16666666666665929218e-2,
)
_PIO2_HI, _PIO2_LO = 1.5707963267948966, 6.123233995736766e-17


@njit(cache=True, inline="always")
def fast_sincos(x):
    """``(sin x, cos x)`` to ~1e-16 for angles of a few turns (selects only)."""
    k = math.floor(x * (2.0 / math.pi) + 0.5)
    r = (x - k * _PIO2_HI) - k * _PIO2_LO
    z = r * r
    ps = ((((_SIN[0] * z + _SIN[1]) * z + _SIN[2]) * z + _SIN[3]) * z + _SIN[4]) * z + _SIN[5]
    pc = ((((_COS[0] * z + _COS[1]) * z + _COS[2]) * z + _COS[3]) * z + _COS[4]) * z + _COS[5]
    sr = r + r * z * ps
    cr = 1.0 - 0.5 * z + z * z * pc
    q = k - 4.0 * math.floor(0.25 * k)  # the quadrant, exactly, as a float: this vectorises
    s = sr if q == 0.0 else (cr if q == 1.0 else (-sr if q == 2.0 else -cr))
    c = cr if q == 0.0 else (-sr if q == 1.0 else (-cr if q == 2.0 else sr))
    return s, c


@njit(cache=True, inline="always")
def joint_sincos(buf, sq, cq):
    """``sin``, ``cos`` of the joint rows ``buf[0:6] (6, n)`` [rad] into ``sq``, ``cq``."""
    for j in range(6):
        row, srow, crow = buf[j], sq[j], cq[j]
        for i in range(row.shape[0]):  # vectorises
            srow[i], crow[i] = fast_sincos(row[i])


@njit(cache=True)
def capsule_ends(sq, cq, origins, tool, n_frames, base, caps, F, ends):
    """The ends of every capsule at every seam point, base frame [m], into ``ends (k, 6,
    n)`` (rows 0-2 the first end, 3-5 the second), from the joint angles' ``sq``, ``cq (6,
    n)`` (`joint_sincos`): the frames ``T_j = T_{j-1} · origin_j · Rz(q_j)`` (`Joint.origin`,
    ``T_0`` = ``base``, MDH frame 0 in the base frame; 7: the TCP, ``T_6 · tool``), each
    into one of the two buffers of ``F (2, 12, n)`` (rows 0-2, row-major) from the other,
    then the ends of the capsules on it. Point by point within each row, in loops over the
    seam that vectorise (per point as 4×4 products this cost twice as much); every point is
    computed, the kernel reads those it checks."""
    n = sq.shape[1]
    for e in range(12):
        v = base[e // 4, e % 4]
        for i in range(n):
            F[0, e, i] = v
    for j in range(min(n_frames, 6)):
        o00, o01, o02, o03 = origins[j, 0, 0], origins[j, 0, 1], origins[j, 0, 2], origins[j, 0, 3]
        o10, o11, o12, o13 = origins[j, 1, 0], origins[j, 1, 1], origins[j, 1, 2], origins[j, 1, 3]
        o20, o21, o22, o23 = origins[j, 2, 0], origins[j, 2, 1], origins[j, 2, 2], origins[j, 2, 3]
        src, dst, cr, sr = F[j % 2], F[(j + 1) % 2], cq[j], sq[j]
        for i in range(n):  # T_{j+1} = T_j · A, A = origin · Rz(q) (rows 0-2; the last 0 0 0 1)
            c, s = cr[i], sr[i]
            a00, a01 = o00 * c + o01 * s, o01 * c - o00 * s
            a10, a11 = o10 * c + o11 * s, o11 * c - o10 * s
            a20, a21 = o20 * c + o21 * s, o21 * c - o20 * s
            for r in range(3):
                x0, x1, x2 = src[4 * r, i], src[4 * r + 1, i], src[4 * r + 2, i]
                dst[4 * r, i] = x0 * a00 + x1 * a10 + x2 * a20
                dst[4 * r + 1, i] = x0 * a01 + x1 * a11 + x2 * a21
                dst[4 * r + 2, i] = x0 * o02 + x1 * o12 + x2 * o22
                dst[4 * r + 3, i] = x0 * o03 + x1 * o13 + x2 * o23 + src[4 * r + 3, i]
        _ends_on(dst, j + 1, caps, ends)
    if n_frames >= TOOL_FRAME:
        src, dst = F[0], F[1]  # frame 6 is in F[0]
        for r in range(3):
            for c in range(4):
                y0, y1, y2 = tool[0, c], tool[1, c], tool[2, c]
                for i in range(n):
                    v = src[4 * r, i] * y0 + src[4 * r + 1, i] * y1 + src[4 * r + 2, i] * y2
                    dst[4 * r + c, i] = v + src[4 * r + 3, i] if c == 3 else v
        _ends_on(dst, TOOL_FRAME, caps, ends)


@njit(cache=True, inline="always")
def _ends_on(G, frame, caps, ends):
    """`capsule_ends` of the capsules on ``frame``, placed by its rows ``G (12, n)``."""
    for m in range(caps.shape[0]):
        if int(caps[m, 0]) != frame:
            continue
        for e in range(2):
            p0, p1, p2 = caps[m, 1 + 3 * e], caps[m, 2 + 3 * e], caps[m, 3 + 3 * e]
            for r in range(3):
                out, g0, g1 = ends[m, 3 * e + r], G[4 * r], G[4 * r + 1]
                g2, g3 = G[4 * r + 2], G[4 * r + 3]
                for i in range(out.shape[0]):
                    out[i] = (g0[i] * p0 + g1[i] * p1 + g2[i] * p2) + g3[i]


@njit(cache=True)
def capsules_at(q, Rf, tf, box, spheres, origins, tool, n_frames, base, caps):
    """What the clearance checks of the capsules at the seam points need, once per
    placement: ``(ends, spheres, half, centre)``, the capsules' ends at the joint angles
    ``q (6, n)`` [rad] (`capsule_ends`), a copy of the bounding ``spheres`` with the
    fixture's placed by ``(Rf, tf)``, and the fixture ``box``'s half sizes and centre in the
    workpiece frame (tuples). Row 0 of the spheres from column 4 on is the callers' scratch."""
    n = q.shape[1]
    sc = np.empty((2, 6, n))
    joint_sincos(q, sc[0], sc[1])
    ends = np.empty((caps.shape[0], 6, n))
    capsule_ends(sc[0], sc[1], origins, tool, n_frames, base, caps, np.empty((2, 12, n)), ends)
    spheres = spheres.copy()
    lo, hi = box[0], box[1]
    half = (0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), 0.5 * (hi[2] - lo[2]))
    centre = (0.5 * (hi[0] + lo[0]), 0.5 * (hi[1] + lo[1]), 0.5 * (hi[2] + lo[2]))
    for k in range(3):
        spheres[0, k] = Rf[k, 0] * centre[0] + Rf[k, 1] * centre[1] + Rf[k, 2] * centre[2] + tf[k]
    return ends, spheres, half, centre


#: a coordinate's stand-in at a point not checked (`near_targets`): finite, so that the
#: extents' loops may assume no infinities
_FAR = 1e300


@njit(cache=True, fastmath={"nnan", "nsz"})
def _extent(ends, m, ok, R, t, c):
    """``(lo, hi)`` (tuples) of the box that holds capsule ``m``'s ends at the points
    ``ok``, in the frame ``(R, t)`` less ``c`` (`_in_frame`), or in the base frame where
    ``R`` is None; in one pass (min and max are exact in any order)."""
    x0 = y0 = z0 = _FAR
    x1 = y1 = z1 = -_FAR
    for i in range(ends.shape[2]):
        f = ok[i]
        ax, ay, az = ends[m, 0, i], ends[m, 1, i], ends[m, 2, i]
        bx, by, bz = ends[m, 3, i], ends[m, 4, i], ends[m, 5, i]
        if R is not None:
            ax, ay, az = _in_frame(R, t, c, (ax, ay, az))
            bx, by, bz = _in_frame(R, t, c, (bx, by, bz))
        x0 = min(x0, min(ax, bx) if f else _FAR)
        x1 = max(x1, max(ax, bx) if f else -_FAR)
        y0 = min(y0, min(ay, by) if f else _FAR)
        y1 = max(y1, max(ay, by) if f else -_FAR)
        z0 = min(z0, min(az, bz) if f else _FAR)
        z1 = max(z1, max(az, bz) if f else -_FAR)
    return (x0, y0, z0), (x1, y1, z1)


@njit(cache=True, inline="always")
def _gap(lo, hi, c, h):
    """Distance [m] between the boxes ``[lo, hi]`` and ``c ± h`` (tuples of 3)."""
    g = 0.0
    for k in range(3):
        d = max(lo[k] - (c[k] + h[k]), (c[k] - h[k]) - hi[k], 0.0)
        g += d * d
    return math.sqrt(g)


@njit(cache=True)
def near_targets(ends, ok, caps, Rf, tf, half, centre, has_box, boxes, cyls, spheres, cut):
    """The broad phase, once per placement: ``near (k, T + 2)`` bool, whether capsule ``m``
    may come within ``cut[m]`` [m] of target ``t`` (columns: the fixture and the obstacles
    in the order of the bounding spheres, then the floor, then any of them) at some point
    ``ok`` of the seam. From the box that holds the capsule's ends at all those points:
    against each obstacle's box and the floor in the base frame, and against the fixture
    box in its own frame (where the base-frame boxes do not already clear it). A target
    not near cannot be nearer than ``cut[m]`` at any of those points, so the point-by-point
    check (`capsule_clearance`) leaves it out with the same result. ``spheres``: those
    `capsules_at` returns (the fixture's placed)."""
    k = caps.shape[0]
    nb, nc = boxes.shape[0], cyls.shape[0]
    T = 1 + nb + nc
    near = np.zeros((k, T + 2), dtype=np.bool_)
    for m in range(k):
        r, want = caps[m, 7], cut[m]
        lo, hi = _extent(ends, m, ok, None, tf, centre)
        if lo[0] > hi[0]:  # no point checked
            continue
        near[m, T] = lo[2] - r < want  # the floor
        if has_box:  # the fixture: its base-frame box first, then in its own frame
            fc = (spheres[0, 0], spheres[0, 1], spheres[0, 2])  # placed (`capsules_at`)
            fh = (
                abs(Rf[0, 0]) * half[0] + abs(Rf[0, 1]) * half[1] + abs(Rf[0, 2]) * half[2],
                abs(Rf[1, 0]) * half[0] + abs(Rf[1, 1]) * half[1] + abs(Rf[1, 2]) * half[2],
                abs(Rf[2, 0]) * half[0] + abs(Rf[2, 1]) * half[1] + abs(Rf[2, 2]) * half[2],
            )
            if _gap(lo, hi, fc, fh) - r < want:
                flo, fhi = _extent(ends, m, ok, Rf, tf, centre)
                near[m, 0] = _gap(flo, fhi, (0.0, 0.0, 0.0), half) - r < want
        for j in range(nb):  # boxes turned about z: their base-frame boxes
            cs, sn = abs(boxes[j, 6]), abs(boxes[j, 7])
            bh = (
                cs * boxes[j, 0] + sn * boxes[j, 1],
                sn * boxes[j, 0] + cs * boxes[j, 1],
                boxes[j, 2],
            )
            bc = (boxes[j, 3], boxes[j, 4], boxes[j, 5])
            near[m, 1 + j] = _gap(lo, hi, bc, bh) - r < want
        for j in range(nc):  # vertical cylinders from their base up
            ch = (cyls[j, 3], cyls[j, 3], 0.5 * cyls[j, 4])
            cc = (cyls[j, 0], cyls[j, 1], cyls[j, 2] + 0.5 * cyls[j, 4])
            near[m, 1 + nb + j] = _gap(lo, hi, cc, ch) - r < want
        for t in range(T + 1):
            near[m, T + 1] |= near[m, t]
    return near


@njit(cache=True, inline="always")
def ends_at(ends, m, i):
    """The ends (tuples, base frame [m]) of capsule ``m`` at point ``i`` (`capsule_ends`)."""
    a = (ends[m, 0, i], ends[m, 1, i], ends[m, 2, i])
    return a, (ends[m, 3, i], ends[m, 4, i], ends[m, 5, i])


@njit(cache=True, inline="always")
def _aabb_gap(a, b, h):
    """Distance from the bounding box of segment ``a → b`` to the box of half sizes ``h``
    (tuples): a lower bound of the segment's distance to the box, for a cheap skip."""
    lo = (min(a[0], b[0]), min(a[1], b[1]), min(a[2], b[2]))
    hi = (max(a[0], b[0]), max(a[1], b[1]), max(a[2], b[2]))
    return _gap(lo, hi, (0.0, 0.0, 0.0), h)


@njit(cache=True, inline="always")
def _in_frame(R, t, c, p):
    """``Rᵀ (p − t) − c``: a base-frame point ``p`` in the frame ``(R, t)``, less ``c``."""
    x, y, z = p[0] - t[0], p[1] - t[1], p[2] - t[2]
    return (
        R[0, 0] * x + R[1, 0] * y + R[2, 0] * z - c[0],
        R[0, 1] * x + R[1, 1] * y + R[2, 1] * z - c[1],
        R[0, 2] * x + R[1, 2] * y + R[2, 2] * z - c[2],
    )


@njit(cache=True, inline="always")
def capsule_clearance(
    a, b, r, f, Rf, tf, half, centre_f, has_box, boxes, cyls, spheres, best, code, br, near, m
):
    """``(best, code)`` updated with the clearance [m] of one capsule (ends ``a``, ``b``:
    tuples in the base frame, radius ``r``, link frame ``f``) to the fixture, the obstacles
    and the floor, where below ``best``; arguments as `point_clearance`'s. A target whose
    bounding sphere or box clears the capsule by ``best`` or more is skipped, and so is
    one that row ``m`` of ``near`` (`near_targets`) says is not near this capsule."""
    nb = boxes.shape[0]
    c = min(a[2], b[2]) - r  # floor
    if c < best and near[m, spheres.shape[0]]:
        best, code = c, f + TARGET_STRIDE * FLOOR
    mx, my, mz = 0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])
    reach = 0.5 * math.sqrt((b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2 + (b[2] - a[2]) ** 2) + r
    for t in range(spheres.shape[0]):
        if not near[m, t]:
            continue
        gap = math.sqrt(
            (mx - spheres[t, 0]) ** 2 + (my - spheres[t, 1]) ** 2 + (mz - spheres[t, 2]) ** 2
        )
        if gap - spheres[t, 3] - reach >= best:
            continue
        if t == 0:
            if not has_box:
                continue
            la, lb, h = _in_frame(Rf, tf, centre_f, a), _in_frame(Rf, tf, centre_f, b), half
        elif t - 1 < nb:
            j = t - 1
            cs, sn = boxes[j, 6], boxes[j, 7]
            R = ((cs, -sn, 0.0), (sn, cs, 0.0), (0.0, 0.0, 1.0))
            o = (boxes[j, 3], boxes[j, 4], boxes[j, 5])
            la, lb = _rotated(R, o, a), _rotated(R, o, b)
            h = (boxes[j, 0], boxes[j, 1], boxes[j, 2])
        else:
            j = t - 1 - nb
            la = (a[0] - cyls[j, 0], a[1] - cyls[j, 1], a[2] - cyls[j, 2])
            lb = (b[0] - cyls[j, 0], b[1] - cyls[j, 1], b[2] - cyls[j, 2])
            c = segment_cylinder(la, lb, cyls[j, 3], cyls[j, 4]) - r
            if c < best:
                best, code = c, f + TARGET_STRIDE * (FIRST_OBSTACLE + t - 1)
            continue
        if _aabb_gap(la, lb, h) - r >= best:
            continue
        # apart from the box (the common case) the cheaper exact distance, the same bits
        g = segment_box_apart(la, (lb[0] - la[0], lb[1] - la[1], lb[2] - la[2]), h)
        c = (g if g > 0.0 else segment_box(la, lb, h, br)) - r
        if c < best:
            best, code = c, f + TARGET_STRIDE * (FIXTURE if t == 0 else FIRST_OBSTACLE + t - 1)
    return best, code


@njit(cache=True, inline="always")
def point_clearance(
    ends, i, caps, Rf, tf, half, centre_f, has_box, boxes, cyls, spheres, cutoff, br, near
):
    """Smallest clearance [m] at point ``i`` of the capsules ``caps`` (their ``ends`` from
    `capsule_ends`) to the fixture
    box (``Rf``, ``tf`` its base-frame pose, ``half`` its half sizes, ``centre_f`` its
    centre in the workpiece frame: tuples), the obstacles and the floor; returns
    ``(clearance, code)`` with code ``frame + TARGET_STRIDE · target``; a clearance of
    ``cutoff`` or more is returned as ``(cutoff, -1)`` (the kernel needs only those below
    the margin). ``br`` (≥ 11 values) is scratch; no array views in here (their reference
    counting costs more than the geometry).

    ``spheres (1 + nb + nc, 4)``: bounding spheres (centre, radius) of fixture and
    obstacles in the base frame; a capsule whose own sphere clears one by more than the
    best clearance so far cannot be nearer, and is skipped; so is a box whose distance to
    the capsule's bounding box already is (`capsule_clearance`); ``near`` is
    `near_targets` for ``cutoff``.
    """
    best, code = cutoff, -1
    anything = spheres.shape[0] + 1
    for k in range(caps.shape[0]):
        if not near[k, anything]:
            continue
        a, b = ends_at(ends, k, i)
        best, code = capsule_clearance(
            a, b, caps[k, 7], int(caps[k, 0]), Rf, tf, half, centre_f, has_box, boxes, cyls,
            spheres, best, code, br, near, k,
        )  # fmt: skip
    return best, code


@njit(cache=True, inline="always")
def _rotated(R, o, p):
    """``Rᵀ (p − o)`` with ``R``, ``o`` and ``p`` tuples."""
    x, y, z = p[0] - o[0], p[1] - o[1], p[2] - o[2]
    return (
        R[0][0] * x + R[1][0] * y + R[2][0] * z,
        R[0][1] * x + R[1][1] * y + R[2][1] * z,
        R[0][2] * x + R[1][2] * y + R[2][2] * z,
    )


def bounding_spheres(box, boxes, cyls) -> np.ndarray:
    """``(1 + nb + nc, 15)``: the fixture's sphere in the workpiece frame (centre, radius;
    placed per placement by the kernel), then the obstacles' in the base frame; columns
    4-14 are the kernel's scratch."""
    rows = [[*(0.5 * (box[0] + box[1])), 0.5 * float(np.linalg.norm(box[1] - box[0]))]]
    for ob in boxes:
        rows.append([ob[3], ob[4], ob[5], float(np.linalg.norm(ob[:3]))])
    for cy in cyls:
        rows.append([cy[0], cy[1], cy[2] + 0.5 * cy[4], math.hypot(cy[3], 0.5 * cy[4])])
    return np.hstack([np.array(rows, dtype=float), np.zeros((len(rows), 11))])
