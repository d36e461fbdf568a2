"""Compiled exact signed distances of points and segments to boxes and vertical cylinders.

Every function works in the shape's own frame: a box centred at the origin with half
sizes ``h`` [m], a cylinder on the z axis from ``z = 0`` up to its height. Negative
distances are penetration depths. A capsule's clearance is the segment's distance
minus its radius. `weldplace.objective.collision_reference` computes the same numbers
another way (dense sampling and a 1-D search); the tests tie the two.
"""

from __future__ import annotations

import math

from weldplace.jitcache import njit

#: golden-section steps on [0, 1] for the segment–cylinder minimum (0.618^80 ≈ 2e-17)
GOLDEN_STEPS = 80


@njit(cache=True, inline="always")
def point_box(x, y, z, hx, hy, hz):
    """Signed distance [m] of point ``(x, y, z)`` to the box ``|x| ≤ hx, |y| ≤ hy, |z| ≤ hz``."""
    qx, qy, qz = abs(x) - hx, abs(y) - hy, abs(z) - hz
    ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
    return math.sqrt(ox * ox + oy * oy + oz * oz) + min(max(qx, max(qy, qz)), 0.0)


@njit(cache=True, inline="always")
def _box_at(a, d, t, h):
    """`point_box` of the point ``a + t d`` (tuples of 3)."""
    return point_box(a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2], h[0], h[1], h[2])


@njit(cache=True, inline="always")
def _meets(a, d, h):
    """Whether the segment ``a + t d``, ``0 ≤ t ≤ 1``, meets the closed box of half sizes
    ``h`` (slab clipping)."""
    t0, t1 = 0.0, 1.0
    for k in range(3):
        if d[k] == 0.0:
            if abs(a[k]) > h[k]:
                return False
        else:
            u, v = (-h[k] - a[k]) / d[k], (h[k] - a[k]) / d[k]
            if u > v:
                u, v = v, u
            t0, t1 = max(t0, u), min(t1, v)
            if t0 > t1:
                return False
    return True


@njit(cache=True, inline="always")
def _o2(p, h):
    o = max(abs(p) - h, 0.0)
    return o * o


@njit(cache=True, inline="always")
def _out2(a, d, t, h):
    """The squared distance of the point ``a + t d`` to the box, from outside (0 inside)."""
    return (_o2(a[0] + t * d[0], h[0]) + _o2(a[1] + t * d[1], h[1])) + _o2(a[2] + t * d[2], h[2])


@njit(cache=True, inline="always")
def _slope(p, dk, h):
    if p > h:
        return (p - h) * dk
    if p < -h:
        return (p + h) * dk
    return 0.0


@njit(cache=True, inline="always")
def _half_slope(a, d, t, h):
    """Half the derivative in ``t`` of `_out2` (the same sign)."""
    x, y, z = a[0] + t * d[0], a[1] + t * d[1], a[2] + t * d[2]
    return (_slope(x, d[0], h[0]) + _slope(y, d[1], h[1])) + _slope(z, d[2], h[2])


@njit(cache=True, inline="always")
def _bracket(ak, dk, hk, lo, hi, a, d, h):
    """``(lo, hi)`` narrowed by this axis's breakpoints (where ``a + t d`` crosses ±h):
    the largest with a falling `_out2` so far, the smallest with a rising one."""
    if dk != 0.0:
        for v in (-hk, hk):
            s = (v - ak) / dk
            if 0.0 < s < 1.0:
                if _half_slope(a, d, s, h) < 0.0:
                    lo = max(lo, s)
                else:
                    hi = min(hi, s)
    return lo, hi


@njit(cache=True, inline="always")
def segment_box_apart(a, d, h):
    """`segment_box` of the segment ``a → a + d`` where it does not meet the box (the
    kernel's common case); 0 where it does (then a lower bound only).

    Outside the box the squared distance along the segment is convex and piecewise
    quadratic between the breakpoints where a coordinate crosses ±h. Its minimum lies
    between the last breakpoint where it falls and the first where it rises (found by the
    sign of its slope there, no sorting), on one quadratic piece: at that piece's vertex
    or an end. One square root at the end (monotone: the same number as the least of the
    square roots). The same candidates and arithmetic as `segment_box_any`, which the
    tests tie it to bit for bit."""
    if _meets(a, d, h):
        return 0.0
    lo, hi = 0.0, 1.0
    lo, hi = _bracket(a[0], d[0], h[0], lo, hi, a, d, h)
    lo, hi = _bracket(a[1], d[1], h[1], lo, hi, a, d, h)
    lo, hi = _bracket(a[2], d[2], h[2], lo, hi, a, d, h)
    best = min(_out2(a, d, lo, h), _out2(a, d, hi, h))
    tm = 0.5 * (lo + hi)
    num, den = 0.0, 0.0
    for k in range(3):
        p = a[k] + tm * d[k]
        if abs(p) > h[k]:  # outside this slab over the whole piece
            s = 1.0 if p >= 0.0 else -1.0
            num -= (s * a[k] - h[k]) * s * d[k]
            den += d[k] * d[k]
    if den > 0.0:
        best = min(best, _out2(a, d, min(hi, max(lo, num / den)), h))
    return math.sqrt(best)


@njit(cache=True, inline="always")
def segment_box(a, b, h, br):
    """Smallest signed distance [m] from the segment ``a → b`` to the box of half sizes
    ``h``, exactly (``a``, ``b``, ``h``: tuples of 3); ``br`` (≥ 11 values) is scratch.
    Tuples and one scratch array: no allocation and no array views (reference counting)
    in what runs per seam point and capsule.

    Along the segment the distance is convex and piecewise simple between the parameters
    where a coordinate crosses −h, 0 or +h: outside the box the square root of a quadratic
    (minimum at its vertex), inside the largest of three linear face terms (minimum where
    two cross). The minimum is therefore at an end, a breakpoint, a vertex or a crossing:
    all are evaluated.
    """
    d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
    br[0], br[1] = 0.0, 1.0
    m = 2
    for k in range(3):
        if d[k] != 0.0:
            for v in (-h[k], 0.0, h[k]):
                t = (v - a[k]) / d[k]
                if 0.0 < t < 1.0:
                    br[m] = t
                    m += 1
    for i in range(1, m):  # insertion sort of the breakpoints
        x = br[i]
        j = i - 1
        while j >= 0 and br[j] > x:
            br[j + 1] = br[j]
            j -= 1
        br[j + 1] = x
    best = min(_box_at(a, d, 0.0, h), _box_at(a, d, 1.0, h))
    for j in range(m - 1):
        t0, t1 = br[j], br[j + 1]
        best = min(best, _box_at(a, d, t0, h))
        tm = 0.5 * (t0 + t1)
        num, den = 0.0, 0.0
        s0 = 1.0 if a[0] + tm * d[0] >= 0.0 else -1.0
        s1 = 1.0 if a[1] + tm * d[1] >= 0.0 else -1.0
        s2 = 1.0 if a[2] + tm * d[2] >= 0.0 else -1.0
        s = (s0, s1, s2)
        for k in range(3):
            if abs(a[k] + tm * d[k]) > h[k]:  # outside this slab over the whole interval
                num -= (s[k] * a[k] - h[k]) * s[k] * d[k]
                den += d[k] * d[k]
        if den > 0.0:
            best = min(best, _box_at(a, d, min(t1, max(t0, num / den)), h))
        for k in range(3):  # crossings of the face terms s_k p_k − h_k
            for kk in range(k + 1, 3):
                den2 = s[k] * d[k] - s[kk] * d[kk]
                if den2 != 0.0:
                    t = (h[k] - h[kk] - s[k] * a[k] + s[kk] * a[kk]) / den2
                    if t0 < t < t1:
                        best = min(best, _box_at(a, d, t, h))
    return best


@njit(cache=True, inline="always")
def point_cylinder(x, y, z, radius, height):
    """Signed distance [m] of a point to the cylinder ``x² + y² ≤ radius², 0 ≤ z ≤ height``."""
    r = math.sqrt(x * x + y * y) - radius
    q = abs(z - 0.5 * height) - 0.5 * height
    return min(max(r, q), 0.0) + math.sqrt(max(r, 0.0) ** 2 + max(q, 0.0) ** 2)


@njit(cache=True, inline="always")
def segment_cylinder(a, b, radius, height):
    """Smallest signed distance [m] from the segment ``a → b`` (tuples of 3) to the
    vertical cylinder: golden-section search of the convex distance along the segment
    (`GOLDEN_STEPS`)."""
    g = 0.5 * (math.sqrt(5.0) - 1.0)
    lo, hi = 0.0, 1.0
    d0, d1, d2 = b[0] - a[0], b[1] - a[1], b[2] - a[2]
    x1, x2 = hi - g * (hi - lo), lo + g * (hi - lo)
    f1 = point_cylinder(a[0] + x1 * d0, a[1] + x1 * d1, a[2] + x1 * d2, radius, height)
    f2 = point_cylinder(a[0] + x2 * d0, a[1] + x2 * d1, a[2] + x2 * d2, radius, height)
    for _ in range(GOLDEN_STEPS):
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - g * (hi - lo)
            f1 = point_cylinder(a[0] + x1 * d0, a[1] + x1 * d1, a[2] + x1 * d2, radius, height)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + g * (hi - lo)
            f2 = point_cylinder(a[0] + x2 * d0, a[1] + x2 * d1, a[2] + x2 * d2, radius, height)
    ends = min(
        point_cylinder(a[0], a[1], a[2], radius, height),
        point_cylinder(b[0], b[1], b[2], radius, height),
    )
    return min(ends, f1, f2)
