"""Feasibility between neighbouring seam points, compiled (docs/model.md §15).

The kernel checks joint limits, reach and clearances at the seam points; these functions
extend the checks to the motion between neighbours, so that a finer spacing of the same
seam never turns a feasible placement infeasible. Per segment ``i → i+1`` (both ends
otherwise fine):

- **Joint limits and reach** (`segment_limits`): each joint's path may leave the interval of
  its end values by at most `CURVE` × its largest second difference at the two ends (a path
  of constant curvature leaves it by 1/8 of that: a factor 2 of safety); so may the elbow's
  ``cos β`` (reach: it must stay within ±1, §3), computed from joint 3.
- **Clearance** (`collide`): every capsule point moves from its place at point ``i`` by at
  most ``s·D + dev`` at ``s ∈ [0, 1]`` along the segment (``D`` the largest displacement of a
  capsule end between the points, ``dev`` how far its path may bend away from the straight
  line, from the second differences of the capsule's ends as for the joints: `bend`), so
  the clearance along the segment is at least `segment_clearance` of the end clearances.

`weldplace.objective.between_reference` is the plain version; the tests tie them. The kernel
calls these where ``KernelInput.between_on`` (hooks in `objective.kernel.evaluate_batch`).
"""

from __future__ import annotations

import math

import numpy as np

from weldplace.cell import collision
from weldplace.cell.collision import fast_sincos
from weldplace.cell.meshgrid import mesh_clearance
from weldplace.jitcache import njit
from weldplace.objective.codes import Failure
from weldplace.objective.layout import ROW_DEFICIT, ROW_Q
from weldplace.tolerances import ANGLE_TOL, REACH_TOL

OK, UNREACHABLE, LIMIT, COLLISION = (
    int(c) for c in (Failure.OK, Failure.UNREACHABLE, Failure.LIMIT, Failure.COLLISION)
)
#: the bound on a segment's path curvature, in units of the largest second difference at its
#: ends (which is the curvature of a parabola through three neighbours): a factor 2 of safety
CURVE = 2.0
#: [m] the screen of `seam_keepout`: a distance from the axis this much beyond what could
#: count is left out (far above the round-off of ``sqrt`` against ``hypot``)
SCREEN_M = 1e-9


@njit(cache=True, inline="always")
def _mark(code, joint, amount, i, kind, j, value):
    """Record failure ``kind`` at point ``i`` unless a lower code is already recorded (the
    kernel's rule, `kernel._mark`)."""
    if code[i] == OK or kind < code[i]:
        code[i] = kind
        joint[i] = j
        amount[i] = value


@njit(cache=True, inline="always")
def envelope(a, b, K):
    """Largest value on ``s ∈ [0, 1]`` of a path from ``a`` to ``b`` whose second derivative
    is at most ``K`` in size: ``max_s a + (b − a)·s + K·s(1 − s)/2`` (above ``max(a, b)``
    only where ``|b − a| < K/2``, by at most ``K/8``). The smallest is ``−envelope(−a, −b, K)``."""
    d = b - a
    if K <= 0.0 or abs(d) >= 0.5 * K:
        return max(a, b)
    s = 0.5 + d / K
    return a + d * s + 0.5 * K * s * (1.0 - s)


@njit(cache=True, error_model="numpy")
def _screen(buf, q_lo, q_hi, beta0, wanted):
    """``wanted (n − 1,)``: True for each segment that `segment_limits` must check exactly,
    False where none of its bounds can come near a limit. In loops over the seam that
    vectorise: per joint the slack ``min(hi − max(a, b), min(a, b) − lo) − K/8`` (the
    envelope passes ``max(a, b)`` by at most K/8, `envelope`), with K from second
    differences taken whether or not the neighbours are reachable (an upper bound of the
    exact K, which is 0 there), and for the elbow ``1 − max(|cos β|) − K/8`` with the
    branch-free `collision.fast_sincos`. A segment is left out only
    where every slack is positive, against tolerances of 1e-9 (`ANGLE_TOL`, `REACH_TOL`)
    that dwarf the round-off of the bound (`fast_sincos` is within 2e-15 of libm up to 20
    rad). A NaN at an unreachable neighbour drops out of the larger second difference, as
    the exact check counts 0 there; a NaN at a segment's end marks nothing either way."""
    n = buf.shape[1]
    sd = np.empty(n)
    row = np.empty(n)
    sd[0] = 0.0
    sd[n - 1] = 0.0
    for i in range(n - 1):
        wanted[i] = False
    for j in range(7):
        lo, hi = (q_lo[j], q_hi[j]) if j < 6 else (-1.0, 1.0)
        if j < 6:
            for i in range(n):
                row[i] = buf[ROW_Q + j, i]
        else:
            for i in range(n):  # vectorises
                row[i] = fast_sincos(buf[ROW_Q + 2, i] + beta0)[1]
        for i in range(1, n - 1):
            sd[i] = abs(row[i - 1] - 2.0 * row[i] + row[i + 1])
        for i in range(n - 1):
            a, b = row[i], row[i + 1]
            big = a if a > b else b
            small = b if a > b else a
            k8 = CURVE * (sd[i] if sd[i] > sd[i + 1] else sd[i + 1]) / 8.0
            wanted[i] |= not (min(hi - big, small - lo) - k8 > 0.0)  # NaN: wanted


@njit(cache=True, error_model="numpy")
def segment_limits(buf, q_lo, q_hi, beta0, code, joint, amount, excess, screen=True):
    """Joint limits and reach along every segment whose two ends are otherwise fine.

    ``buf`` holds the joints as `kernel.follow_joints` left them (unwrapped, shifted);
    ``beta0`` [rad] turns joint 3 into the elbow angle, ``β = q3 + beta0`` (its offset plus
    ψ). A joint whose envelope over a segment passes its limit is a `LIMIT` at the end
    nearer to it (``amount`` the excess [rad]); an elbow whose ``cos β`` may pass ±1 an
    `UNREACHABLE` (``amount`` by how much, like the reach deficit). Codes as in the kernel.

    The bound on a segment's curvature is `CURVE` × the larger of the second differences
    ``|x[i−1] − 2 x[i] + x[i+1]|`` at its two ends (0 at a point whose neighbours are not
    all reachable), computed once per point: rows 0-5 the joints, row 6 ``cos β``. No array
    views in the loops (their reference counting cost 7× the arithmetic). With ``screen``
    only the segments `_screen` keeps are checked, in order, and ``cos β`` and the second
    differences are computed only at the points they touch: a segment left out could mark
    nothing, so the marks and sums are those of checking all, bit for bit (the tests check
    both ways).
    """
    n = buf.shape[1]
    wanted = np.ones(max(n - 1, 0), dtype=np.bool_)
    if screen and n > 1:
        _screen(buf, q_lo, q_hi, beta0, wanted)
        if not wanted.any():
            return  # nothing comes near a limit (the common case)
    touched = np.zeros(n, dtype=np.bool_)  # cos β at i − 1 … i + 2 of a segment i kept
    for i in range(n - 1):
        if wanted[i]:
            for k in range(max(i - 1, 0), min(i + 3, n)):
                touched[k] = True
    cb = np.zeros(n)
    for i in range(n):
        if touched[i]:
            cb[i] = math.cos(buf[ROW_Q + 2, i] + beta0)
    sd = np.zeros((7, n))
    for i in range(1, n - 1):
        if not (touched[i - 1] and touched[i] and touched[i + 1]):  # no segment kept
            continue
        if buf[ROW_DEFICIT, i - 1] == 0.0 and buf[ROW_DEFICIT, i] == 0.0:
            if buf[ROW_DEFICIT, i + 1] == 0.0:
                for j in range(6):
                    r = ROW_Q + j
                    sd[j, i] = abs(buf[r, i - 1] - 2.0 * buf[r, i] + buf[r, i + 1])
                sd[6, i] = abs(cb[i - 1] - 2.0 * cb[i] + cb[i + 1])
    for i in range(n - 1):
        if not wanted[i] or code[i] != OK or code[i + 1] != OK:
            continue
        K = CURVE * max(sd[6, i], sd[6, i + 1])
        over = envelope(cb[i], cb[i + 1], K) - 1.0
        under = -1.0 + envelope(-cb[i], -cb[i + 1], K)
        worst = max(over, under)
        if worst > REACH_TOL:
            at = i if (cb[i] > cb[i + 1]) == (over >= under) else i + 1
            _mark(code, joint, amount, at, UNREACHABLE, -1, worst)
            excess[at] += worst
            continue
        for j in range(6):
            qa, qb = buf[ROW_Q + j, i], buf[ROW_Q + j, i + 1]
            K = CURVE * max(sd[j, i], sd[j, i + 1])
            hi = envelope(qa, qb, K) - q_hi[j]
            lo = q_lo[j] + envelope(-qa, -qb, K)
            worst = max(hi, lo)
            if worst > ANGLE_TOL:
                at = i if (qa > qb) == (hi >= lo) else i + 1
                _mark(code, joint, amount, at, LIMIT, j, worst)
                excess[at] += worst
                break


@njit(cache=True, inline="always")
def segment_clearance(c0, c1, D, dev):
    """Lower bound [m] of the clearance along a segment whose ends clear by ``c0``, ``c1``
    [m], every capsule point moving at most ``s·D + dev`` from its place at the first end
    (and ``(1 − s)·D + dev`` from the second): the smallest over ``s`` of
    ``max(c0 − s·D, c1 − (1 − s)·D) − dev``."""
    if abs(c0 - c1) >= D:
        return min(c0, c1) - dev
    return 0.5 * (c0 + c1 - D) - dev


@njit(cache=True, inline="always")
def kinks(ends, ok, kink):
    """``kink (k, n)``: per capsule and point, the larger ``|p[i−1] − 2 p[i] + p[i+1]|`` [m]
    of the capsule's two ends where the three points are fine, else 0; ``ends (k, 6, n)``
    (rows 0-2 one end, 3-5 the other), ``ok (n,)``. The loop over the points reads every
    row in order and selects instead of branching, so that it vectorises (as one call per
    point and capsule it cost a third of the kernel's time with collisions)."""
    k, n = ends.shape[0], ends.shape[2]
    for m in range(k):
        for i in range(n):
            kink[m, i] = 0.0
        for e in range(2):
            a, b, c = ends[m, 3 * e], ends[m, 3 * e + 1], ends[m, 3 * e + 2]
            for i in range(1, n - 1):
                x = a[i - 1] - 2.0 * a[i] + a[i + 1]
                d = 0.0 + x * x
                x = b[i - 1] - 2.0 * b[i] + b[i + 1]
                d += x * x
                x = c[i - 1] - 2.0 * c[i] + c[i + 1]
                d += x * x
                fine = ok[i - 1] & ok[i] & ok[i + 1]
                kink[m, i] = max(kink[m, i], math.sqrt(d) if fine else 0.0)


@njit(cache=True, inline="always")
def bend(kink, i, m):
    """Bound [m] on how far the points of capsule ``m`` leave the straight lines between
    their places at points ``i`` and ``i+1``: ``K/8`` (the chord deviation of a path whose
    second derivative is at most K), K `CURVE` × the larger second difference of the
    capsule's ends at the segment's two ends (every capsule point is a fixed convex
    combination of its ends, so bends no more than they do); ``kink (k, n)`` holds
    `kinks` per capsule and point (computed once: each point ends two segments)."""
    return CURVE * max(kink[m, i], kink[m, i + 1]) / 8.0


@njit(cache=True, error_model="numpy")
def needs(ends, ok, margin, rows):
    """Per capsule the clearance its segments need: into ``rows (4, k, n)`` per capsule and
    segment ``i → i+1`` (both ends ``ok``) the largest move of its ends ``D`` [m] (row 0)
    and the `bend` (row 1), per point the clearance above the margin its two segments need,
    ``D + 2·bend`` (row 2, 0 elsewhere), the `kinks` (row 3); returns per capsule the
    largest need plus ``margin``: the broad phase's cut (`collide`)."""
    k, n = ends.shape[0], ends.shape[2]
    move, dev, need, kink = rows[0], rows[1], rows[2], rows[3]
    kinks(ends, ok, kink)
    most = np.empty(k)
    sg = np.empty(n)
    for m in range(k):
        mv, dv, nd = move[m], dev[m], need[m]
        for i in range(n - 1):  # vectorises
            da = 0.0 + (ends[m, 0, i + 1] - ends[m, 0, i]) ** 2
            da += (ends[m, 1, i + 1] - ends[m, 1, i]) ** 2
            da += (ends[m, 2, i + 1] - ends[m, 2, i]) ** 2
            db = 0.0 + (ends[m, 3, i + 1] - ends[m, 3, i]) ** 2
            db += (ends[m, 4, i + 1] - ends[m, 4, i]) ** 2
            db += (ends[m, 5, i + 1] - ends[m, 5, i]) ** 2
            seg = ok[i] & ok[i + 1]
            mv[i] = math.sqrt(max(da, db)) if seg else 0.0
            dv[i] = bend(kink, i, m) if seg else 0.0
        sg[n - 1] = 0.0  # per segment what it needs at its ends: D + 2 dev
        for i in range(n - 1):
            sg[i] = mv[i] + 2.0 * dv[i]
        nd[0] = max(0.0, sg[0])
        for i in range(1, n):  # vectorises
            nd[i] = max(max(0.0, sg[i - 1]), sg[i])
        top = 0.0
        for i in range(n):
            top = max(top, nd[i])
        most[m] = top + margin
    return most


@njit(cache=True, fastmath={"nnan", "nsz"})
def need_bound(ends, ok, margin):
    """An upper bound of `needs`' cut per capsule without its square roots: ``margin +
    √3·(1 + CURVE/2)·s`` with ``s`` the largest coordinate step of the capsule's ends over
    the segments whose ends are ``ok`` (a move ``D ≤ √3·s``, a second difference at most
    ``2·√3·s``, a `bend` at most ``CURVE·√3·s/4``), raised by 1e-9 relative for round-off."""
    k, n = ends.shape[0], ends.shape[2]
    cut = np.empty(k)
    for m in range(k):
        s = 0.0
        for i in range(n - 1):  # vectorises (``nnan``: a step not ok is 0 before the max)
            d = abs(ends[m, 0, i + 1] - ends[m, 0, i])
            for r in range(1, 6):
                d = max(d, abs(ends[m, r, i + 1] - ends[m, r, i]))
            s = max(s, d if ok[i] & ok[i + 1] else 0.0)
        cut[m] = margin + math.sqrt(3.0) * (1.0 + 0.5 * CURVE) * s * (1.0 + 1e-9) + 1e-12
    return cut


@njit(cache=True, error_model="numpy")
def collide(buf, Rf, tf, inp, code, joint, amount, excess):
    """`kernel.collide` at the points and along the segments between them, capsule by
    capsule.

    At every point otherwise fine, a clearance below ``inp.margin`` is a `COLLISION` as in
    the kernel; along a segment between two such points, a capsule whose
    `segment_clearance` falls below it is a `COLLISION` at the end where that capsule is
    nearer (``amount`` the bound [m]). The capsules' ends are placed once for the whole seam
    (`collision.capsules_at`); each capsule's clearance (`collision.capsule_clearance`) is
    wanted only below the margin plus what its segments need (`needs`): its search stops
    there. Without meshes the broad phase runs first at `need_bound`: where it finds no
    target near, none is near at the needs either (a smaller cut), and the needs are not
    computed.
    """
    n = buf.shape[1]
    k = inp.caps.shape[0]
    ends, spheres, half, centre = collision.capsules_at(
        buf[ROW_Q : ROW_Q + 6], Rf, tf, inp.box, inp.spheres, inp.origins, inp.tool,
        inp.n_frames, inp.base, inp.caps,
    )  # fmt: skip
    br = spheres[0, 4:]
    ok = np.empty(n, dtype=np.bool_)
    for i in range(n):
        ok[i] = code[i] == OK
    first_mesh = collision.FIRST_OBSTACLE + inp.boxes.shape[0] + inp.cyls.shape[0]
    anything = spheres.shape[0] + 1
    meshes = inp.meshes.shape[0] > 0
    if not meshes:  # the broad phase at a bound of the needs first: no square roots
        near = collision.near_targets(
            ends, ok, inp.caps, Rf, tf, half, centre, inp.has_box, inp.boxes, inp.cyls,
            spheres, need_bound(ends, ok, inp.margin),
        )  # fmt: skip
        if not near[:, anything].any():
            return  # nothing is near even at the bound: nor at the needs themselves
    # per capsule and segment i → i+1 (both ends fine): D and dev [m]; per capsule and
    # point the clearance above the margin needed (0 elsewhere): in rows over the seam
    rows = np.empty((4, k, n))  # one allocation (a placement of a coarse seam pays for each)
    move, dev, need = rows[0], rows[1], rows[2]
    most = needs(ends, ok, inp.margin, rows)
    near = collision.near_targets(
        ends, ok, inp.caps, Rf, tf, half, centre, inp.has_box, inp.boxes, inp.cyls,
        spheres, most,
    )  # fmt: skip
    # the capsules checked point by point: those near a target (or any, with meshes); a
    # capsule near none clears the margin at its points and along its segments (its need
    # covers them), so it can neither mark a point nor be the nearest where one is marked
    if not meshes and not near[:, anything].any():
        return
    clear = np.empty((k, n))
    what = np.full((k, n), -1, dtype=np.int64)
    for i in range(n):
        if code[i] != OK:
            continue
        best, bw = np.inf, -1
        for m in range(k):
            if not (meshes or near[m, anything]):
                continue
            cut = inp.margin + need[m, i]
            pa, pb = collision.ends_at(ends, m, i)
            c, w = cut, -1
            if near[m, anything]:
                c, w = collision.capsule_clearance(
                    pa, pb, inp.caps[m, 7], int(inp.caps[m, 0]), Rf, tf, half, centre,
                    inp.has_box, inp.boxes, inp.cyls, spheres, cut, -1, br, near, m,
                )  # fmt: skip
            if meshes:  # mesh obstacles (cell.meshgrid)
                c, w = mesh_clearance(
                    inp.meshes, inp.mesh_values, Rf, tf, pa, pb, inp.caps[m, 7], c, w,
                    int(inp.caps[m, 0]), first_mesh,
                )  # fmt: skip
            clear[m, i] = c
            what[m, i] = w
            if c < best:
                best, bw = c, w
        if best < inp.margin:
            _mark(code, joint, amount, i, COLLISION, bw, best)
            excess[i] += inp.margin - best
    for i in range(n - 1):
        if not (ok[i] and ok[i + 1]) or code[i] != OK or code[i + 1] != OK:
            continue
        best, at, bw = np.inf, -1, -1
        for m in range(k):
            if not (meshes or near[m, anything]):
                continue
            c = segment_clearance(clear[m, i], clear[m, i + 1], move[m, i], dev[m, i])
            if c < best:
                nearer = i if clear[m, i] <= clear[m, i + 1] else i + 1
                best, at, bw = c, nearer, what[m, nearer]
        if best < inp.margin:
            _mark(code, joint, amount, at, COLLISION, bw, best)
            excess[at] += inp.margin - best


@njit(cache=True, inline="always")
def _segment_axis_distance(a, b, height):
    """Horizontal distance [m] from the z axis to the part of segment ``a → b`` (rows of
    ``(n, 3)`` arrays) with ``0 ≤ z ≤ height``; ``inf`` if none of it is in that range."""
    t0, t1 = 0.0, 1.0
    dz = b[2] - a[2]
    if dz == 0.0:
        if a[2] < 0.0 or a[2] > height:
            return np.inf
    else:
        u, v = (0.0 - a[2]) / dz, (height - a[2]) / dz
        t0, t1 = max(t0, min(u, v)), min(t1, max(u, v))
        if t0 > t1:
            return np.inf
    x0, y0 = a[0] + t0 * (b[0] - a[0]), a[1] + t0 * (b[1] - a[1])
    x1, y1 = a[0] + t1 * (b[0] - a[0]), a[1] + t1 * (b[1] - a[1])
    ex, ey = x1 - x0, y1 - y0
    ee = ex * ex + ey * ey
    t = 0.0 if ee == 0.0 else min(1.0, max(0.0, -(x0 * ex + y0 * ey) / ee))
    return math.hypot(x0 + t * ex, y0 + t * ey)


@njit(cache=True)
def seam_keepout(pts, radius, height, screen=True):
    """How much deeper [m] the straight segments between the placed seam points ``pts (n, 3)``
    (base frame) reach into the keep-out cylinder (``radius``, floor to ``height``) than the
    points themselves (0 where they do not): the cell check of `cell.keepout` along the
    segments. (The floor needs none: a segment between two points above it stays above.)

    With ``screen`` the exact distances are taken only where they can count: a point's
    where it lies within `SCREEN_M` of the radius or inside, a segment's where half its
    length brings it that near the depth reached at the points (every point of a segment
    lies within half its length of an end); bit for bit the same value (the tests check
    both ways)."""
    n = pts.shape[0]
    r = np.empty(n)  # per point its distance from the axis, then per segment its bound
    for i in range(n):  # vectorises
        r[i] = math.sqrt(pts[i, 0] * pts[i, 0] + pts[i, 1] * pts[i, 1])
    at_points = 0.0
    for i in range(n):
        if 0.0 <= pts[i, 2] <= height and (r[i] < radius + SCREEN_M or not screen):
            at_points = max(at_points, radius - math.hypot(pts[i, 0], pts[i, 1]))
    for i in range(n - 1):  # vectorises
        dx, dy = pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1]
        r[i] = min(r[i], r[i + 1]) - 0.5 * math.sqrt(dx * dx + dy * dy)
    reach = radius - at_points + SCREEN_M
    along = 0.0
    for i in range(n - 1):
        if r[i] <= reach or not screen:
            along = max(along, radius - _segment_axis_distance(pts[i], pts[i + 1], height))
    return max(0.0, along - at_points)
