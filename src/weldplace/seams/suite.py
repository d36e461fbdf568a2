"""A suite of varied seams that the default optimizer is held to (benchmarks/bench_default.py).

None of them is the paper's: pipes and helices, saddles, corners and bends, a spiral, long
and short seams, tilted and flat parts, one near the edge of the workspace. Each is a
`Seam` in its workpiece frame with a fixture box, at a 10 mm spacing by default (the
benchmark is about where the optimum lies, not about point density).
"""

from __future__ import annotations

import numpy as np

from weldplace.seams.builtin import _count
from weldplace.seams.seam import Seam, make_seam

SUITE_SPACING = 0.010  # m


def _arc_params(length: float, spacing: float) -> np.ndarray:
    return np.linspace(0.0, 1.0, _count(length, spacing))


def pipe_girth(spacing: float = SUITE_SPACING) -> Seam:
    """Girth weld over the top of a horizontal pipe (radius 0.25 m, axis along workpiece y),
    from 75° on one side to 75° on the other: the tool axis turns through 150°."""
    R, h = 0.25, 0.40
    a = np.deg2rad(-75 + 150 * _arc_params(R * np.deg2rad(150), spacing))
    n = np.stack([np.sin(a), 0 * a, np.cos(a)], 1)
    fixture = np.array([[-R, -0.5, 0.0], [R, 0.5, h]])
    return make_seam("pipe-girth", n * R + [0, 0, h], n, None, 0.0, fixture)


def helix(spacing: float = SUITE_SPACING) -> Seam:
    """Helical seam over a horizontal pipe (radius 0.2 m): half a turn about the axis while
    advancing 0.5 m along it."""
    R, h, adv = 0.20, 0.35, 0.5
    t = _arc_params(np.hypot(np.pi * R, adv), spacing)
    a = np.deg2rad(-90 + 180 * t)
    n = np.stack([np.sin(a), 0 * a, np.cos(a)], 1)
    pts = n * R + np.stack([0 * t, adv * (t - 0.5), 0 * t + h], 1)
    fixture = np.array([[-R, -0.4, 0.0], [R, 0.4, h]])
    return make_seam("helix", pts, n, None, 0.0, fixture)


def wavy_saddle(spacing: float = SUITE_SPACING) -> Seam:
    """A wavy seam on a saddle surface ``z = h + (x² − y²)/(2c)``: y = 0.08 sin(2π x / 0.4)
    over x ∈ [−0.35, 0.35] m."""
    h, c = 0.30, 0.6
    x = np.linspace(-0.35, 0.35, _count(0.80, spacing))
    y = 0.08 * np.sin(2 * np.pi * x / 0.4)
    z = h + (x**2 - y**2) / (2 * c)
    n = np.stack([-x / c, y / c, np.ones_like(x)], 1)
    fixture = np.array([[-0.4, -0.3, 0.0], [0.4, 0.3, h]])
    return make_seam("wavy-saddle", np.stack([x, y, z], 1), n, None, 0.0, fixture)


def l_corner(spacing: float = SUITE_SPACING) -> Seam:
    """An L-shaped seam on a flat plate: 0.45 m along x, a 90° turn of radius 50 mm, then
    0.35 m along y."""
    h, r, L1, L2 = 0.20, 0.05, 0.45, 0.35
    x1 = np.linspace(-L1, 0, _count(L1, spacing))[:-1]
    seg1 = np.stack([x1, np.zeros_like(x1)], 1)
    a = np.linspace(-np.pi / 2, 0, _count(np.pi * r / 2, spacing))[:-1]
    arc = np.stack([r * np.cos(a), r + r * np.sin(a)], 1)
    y2 = np.linspace(r, r + L2, _count(L2, spacing))
    seg2 = np.stack([np.full_like(y2, r), y2], 1)
    xy = np.concatenate([seg1, arc, seg2]) + np.array([L1 / 2, -0.2])
    pts = np.column_stack([xy, np.full(len(xy), h)])
    fixture = np.array([[-0.35, -0.35, 0.0], [0.35, 0.35, h]])
    return make_seam("l-corner", pts, np.tile([0, 0, 1.0], (len(pts), 1)), None, 0.0, fixture)


def bend(spacing: float = SUITE_SPACING) -> Seam:
    """Across a bent plate: 0.3 m flat, a 40° bend of radius 0.15 m, 0.3 m up the slope."""
    h, r, L = 0.15, 0.15, 0.3
    ang = np.deg2rad(40)
    x1 = np.linspace(-L, 0, _count(L, spacing))[:-1]
    p1 = np.stack([x1, 0 * x1 + h], 1)
    n1 = np.tile([0.0, 1.0], (len(x1), 1))
    a = np.linspace(0, ang, _count(r * ang, spacing))[:-1]
    p2 = np.stack([r * np.sin(a), h + r * (1 - np.cos(a))], 1)
    n2 = np.stack([-np.sin(a), np.cos(a)], 1)
    s = np.linspace(0, L, _count(L, spacing))
    p3 = np.stack(
        [r * np.sin(ang) + s * np.cos(ang), h + r * (1 - np.cos(ang)) + s * np.sin(ang)], 1
    )
    n3 = np.tile([-np.sin(ang), np.cos(ang)], (len(s), 1))
    xz, nxz = np.concatenate([p1, p2, p3]), np.concatenate([n1, n2, n3])
    pts = np.column_stack([xz[:, 0] - 0.1, np.zeros(len(xz)), xz[:, 1]])
    nrm = np.column_stack([nxz[:, 0], np.zeros(len(xz)), nxz[:, 1]])
    fixture = np.array([[-0.45, -0.3, 0.0], [0.45, 0.3, h]])
    return make_seam("bend", pts, nrm, None, 0.0, fixture)


def spiral(spacing: float = SUITE_SPACING) -> Seam:
    """An Archimedean spiral on a flat plate, r from 0.08 to 0.28 m over 1.25 turns: the
    feed heading turns through 450°, so joint 6 must follow it continuously."""
    h = 0.25
    t = np.linspace(0, 1, 400)
    th = 2.5 * np.pi * t
    r = 0.08 + 0.20 * t
    length = float(np.sum(np.hypot(np.diff(r * np.cos(th)), np.diff(r * np.sin(th)))))
    t = np.linspace(0, 1, _count(length, spacing))
    th, r = 2.5 * np.pi * t, 0.08 + 0.20 * t
    pts = np.stack([r * np.cos(th), r * np.sin(th), np.full_like(t, h)], 1)
    fixture = np.array([[-0.32, -0.32, 0.0], [0.32, 0.32, h]])
    return make_seam("spiral", pts, np.tile([0, 0, 1.0], (len(t), 1)), None, 0.0, fixture)


def long_straight(spacing: float = SUITE_SPACING) -> Seam:
    """A 1.6 m straight seam on a low, long plate."""
    h = 0.10
    x = np.linspace(-0.8, 0.8, _count(1.6, spacing))
    pts = np.stack([x, 0 * x, 0 * x + h], 1)
    fixture = np.array([[-0.85, -0.2, 0.0], [0.85, 0.2, h]])
    return make_seam("long-straight", pts, np.tile([0, 0, 1.0], (len(x), 1)), None, 0.0, fixture)


def short_dome(spacing: float = SUITE_SPACING) -> Seam:
    """A short (0.12 m) seam near the top of a dome of radius 0.5 m, off its apex."""
    R, h = 0.5, 0.2
    a = np.deg2rad(10) + np.linspace(0, 0.12 / R, _count(0.12, spacing))
    n = np.stack([np.sin(a), 0 * a, np.cos(a)], 1)
    fixture = np.array([[-0.4, -0.4, 0.0], [0.4, 0.4, h]])
    return make_seam("short-dome", n * R + [0, 0, h], n, None, 0.0, fixture)


def tilted_plate(spacing: float = SUITE_SPACING) -> Seam:
    """A 0.6 m straight seam on a plate inclined 45° about the seam direction, welded with
    the spindle tilted 2° (FSW practice)."""
    h = 0.35
    x = np.linspace(-0.3, 0.3, _count(0.6, spacing))
    c = np.sqrt(0.5)
    pts = np.stack([x, 0 * x, 0 * x + h], 1)
    n = np.tile([0.0, -c, c], (len(x), 1))
    fixture = np.array([[-0.35, -0.25, 0.0], [0.35, 0.25, h]])
    return make_seam("tilted-plate", pts, n, None, np.deg2rad(2.0), fixture)


def dome_meridian(spacing: float = SUITE_SPACING) -> Seam:
    """A meridian over a hemispherical dome (radius 0.35 m) from 60° on one side to 60° on
    the other: the tool axis sweeps 120°, with the spindle tilted 2°."""
    R, h = 0.35, 0.10
    a = np.deg2rad(-60 + 120 * _arc_params(R * np.deg2rad(120), spacing))
    n = np.stack([0 * a, np.sin(a), np.cos(a)], 1)
    fixture = np.array([[-R, -R, 0.0], [R, R, h]])
    return make_seam("dome-meridian", n * R + [0, 0, h], n, None, np.deg2rad(2.0), fixture)


def wide_arc(spacing: float = SUITE_SPACING) -> Seam:
    """A wide, flat arc (radius 1.2 m, 1.4 m long) in plan on a low plate: its ends sit near
    the edge of the workspace for most placements."""
    R, h = 1.2, 0.05
    a = np.linspace(-0.7 / R, 0.7 / R, _count(1.4, spacing))
    pts = np.stack([R * np.sin(a), R * (1 - np.cos(a)), 0 * a + h], 1)
    fixture = np.array([[-0.75, -0.1, 0.0], [0.75, 0.35, h]])
    return make_seam("wide-arc", pts, np.tile([0, 0, 1.0], (len(a), 1)), None, 0.0, fixture)


def s_curve(spacing: float = SUITE_SPACING) -> Seam:
    """An S-curve in plan on a cylindrical panel (radius 0.8 m about workpiece x)."""
    R, h = 0.8, 0.30
    x = np.linspace(-0.35, 0.35, _count(0.85, spacing))
    y = 0.15 * np.tanh(x / 0.1)
    z = h + np.sqrt(R**2 - y**2) - R
    n = np.stack([0 * x, y, np.sqrt(R**2 - y**2)], 1) / R
    fixture = np.array([[-0.4, -0.3, 0.0], [0.4, 0.3, h]])
    return make_seam("s-curve", np.stack([x, y, z], 1), n, None, 0.0, fixture)


SUITE = {
    f().name: f
    for f in (
        pipe_girth,
        helix,
        wavy_saddle,
        l_corner,
        bend,
        spiral,
        long_straight,
        short_dome,
        tilted_plate,
        dome_meridian,
        wide_arc,
        s_curve,
    )
}
