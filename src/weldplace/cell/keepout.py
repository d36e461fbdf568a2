"""Compiled cell checks: the placed fixture box and seam against the floor and the robot
base keep-out cylinder (exact, no sampling)."""

from __future__ import annotations

import math

import numpy as np

from weldplace.jitcache import njit

#: [m] how far a lower bound of the fixture's distance from the keep-out's axis must clear
#: its radius for `cell_violation` to leave the exact distance out (round-off is ~1e-15)
AXIS_SLACK = 1e-9


@njit(cache=True, inline="always")
def _turn(H, k, P, i):
    """z of (a − o) × (b − o) for o, a = rows ``k − 2``, ``k − 1`` of ``H`` and b = row ``i``
    of ``P``: > 0 for a left turn (indices, not row views: a view's reference counting
    cost more than the product)."""
    ox, oy, ax, ay = H[k - 2, 0], H[k - 2, 1], H[k - 1, 0], H[k - 1, 1]
    return (ax - ox) * (P[i, 1] - oy) - (ay - oy) * (P[i, 0] - ox)


@njit(cache=True)
def hull_distance(pts, m):
    """Distance [m] from the origin to the convex hull of the first ``m`` 2-D points."""
    return hull_nearest(pts, m)[0]


@njit(cache=True)
def hull_nearest(pts, m):
    """`hull_distance` and the hull's point nearest the origin: ``(d, x, y)`` [m] (the
    origin itself where it lies inside)."""
    P = np.empty((m, 2))  # the points by x + 1e-9·y, insertion-sorted (m ≤ 32: numba's
    key = np.empty(m)  # argsort compiles a quicksort, 15 % of the kernel's compile time)
    for i in range(m):
        k = pts[i, 0] + 1e-9 * pts[i, 1]
        j = i
        while j > 0 and key[j - 1] > k:
            key[j] = key[j - 1]
            P[j, 0], P[j, 1] = P[j - 1, 0], P[j - 1, 1]
            j -= 1
        key[j] = k
        P[j, 0], P[j, 1] = pts[i, 0], pts[i, 1]
    hull = np.empty((2 * m + 1, 2))
    h = 0
    for i in range(m):  # lower hull
        while h >= 2 and _turn(hull, h, P, i) <= 0.0:
            h -= 1
        hull[h, 0], hull[h, 1] = P[i, 0], P[i, 1]  # (an array copy compiles a shape check)
        h += 1
    lower = h + 1
    for i in range(m - 2, -1, -1):  # upper hull
        while h >= lower and _turn(hull, h, P, i) <= 0.0:
            h -= 1
        hull[h, 0], hull[h, 1] = P[i, 0], P[i, 1]  # (an array copy compiles a shape check)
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
            return 0.0, 0.0, 0.0
    best, nx, ny = math.hypot(hull[0, 0], hull[0, 1]), hull[0, 0], hull[0, 1]
    for k in range(h):
        ax, ay = hull[k, 0], hull[k, 1]
        bx, by = hull[(k + 1) % h, 0], hull[(k + 1) % h, 1]
        ex, ey = bx - ax, by - ay
        ee = ex * ex + ey * ey
        t = 0.0 if ee == 0.0 else min(1.0, max(0.0, -(ax * ex + ay * ey) / ee))
        px, py = ax + t * ex, ay + t * ey
        d = math.hypot(px, py)
        if d < best:
            best, nx, ny = d, px, py
    return best, nx, ny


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
    return hull_distance(verts, m)


@njit(cache=True)
def cell_violation(Rw, tw, box, has_box, pts, radius, height, ux=0.0, uy=0.0):
    """Depth [m] by which the placed fixture box and seam points break the cell.

    Floor: how far the lowest box corner or seam point lies below z = 0. Keep-out
    cylinder (``radius``, floor to ``height``): ``radius − d``, with ``d`` the exact
    `box_axis_distance` (and each seam point's own distance to the axis).

    ``(ux, uy)``, a horizontal unit vector or 0, lets the box's exact distance go where
    the corners' least ``u · corner``, a lower bound of it, already clears the radius by
    `AXIS_SLACK` [m] (the box then adds nothing to the keep-out's depth: the same value).
    """
    floor, cyl = 0.0, 0.0
    if has_box:
        corners = box_corners(Rw, tw, box)
        least = np.inf
        for c in range(8):
            floor = max(floor, -corners[c, 2])
            least = min(least, ux * corners[c, 0] + uy * corners[c, 1])
        if not least > radius + AXIS_SLACK:
            cyl = max(cyl, radius - box_axis_distance(corners, height))
    for i in range(pts.shape[0]):
        floor = max(floor, -pts[i, 2])
        if 0.0 <= pts[i, 2] <= height:
            cyl = max(cyl, radius - math.sqrt(pts[i, 0] * pts[i, 0] + pts[i, 1] * pts[i, 1]))
    return floor + cyl
