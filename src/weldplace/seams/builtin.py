"""Built-in seams: the paper's curved panel (default), a straight seam and a saddle seam."""

from __future__ import annotations

import numpy as np

from weldplace.errors import SeamError
from weldplace.seams.seam import Seam, check_size, make_seam

DEFAULT_SEAM = "curved-panel"
DEFAULT_SPACING = 0.005  # m
#: Fixture of the curved panel: x, y ∈ [−0.45, 0.45] m, z ∈ [0, 0.25] m (docs/model.md §5).
CURVED_PANEL_FIXTURE = np.array([[-0.45, -0.45, 0.0], [0.45, 0.45, 0.25]])


def _count(length: float, spacing: float) -> int:
    if not spacing > 0.0:
        raise SeamError(f"spacing must be > 0 m, got {spacing}")
    count = max(round(length / spacing), 1) + 1
    check_size(count, f"built-in seam at {1e3 * spacing:g} mm spacing")
    return count


def curved_panel(
    spacing: float = DEFAULT_SPACING,
    radius: float = 1.55,
    length: float = 0.79,
    height: float = 0.30,
    tilt: float = 0.0,
) -> Seam:
    """The paper's weldment (Figure 9): a convex circular arc in the workpiece x–z plane.

    ``p = (R sin φ, 0, h + R(cos φ − 1))``, ``φ = s/R``, ``s ∈ [−L/2, L/2]`` [m];
    159 points at the default 5 mm spacing.
    """
    s = np.linspace(-length / 2, length / 2, _count(length, spacing))
    phi = s / radius
    zeros = np.zeros_like(phi)
    points = np.stack([radius * np.sin(phi), zeros, height + radius * (np.cos(phi) - 1)], axis=1)
    tangents = np.stack([np.cos(phi), zeros, -np.sin(phi)], axis=1)
    normals = np.stack([np.sin(phi), zeros, np.cos(phi)], axis=1)
    return Seam("curved-panel", points, normals, tangents, tilt, CURVED_PANEL_FIXTURE)


def straight(
    spacing: float = DEFAULT_SPACING,
    length: float = 0.5,
    height: float = 0.25,
    tilt: float = 0.0,
) -> Seam:
    """A straight seam along workpiece x on a flat plate ``height`` [m] above the origin."""
    x = np.linspace(-length / 2, length / 2, _count(length, spacing))
    points = np.stack([x, np.zeros_like(x), np.full_like(x, height)], axis=1)
    half = length / 2
    fixture = np.array([[-half, -0.2, 0.0], [half, 0.2, height]])
    return make_seam(
        "straight",
        points,
        np.tile([0.0, 0.0, 1.0], (len(x), 1)),
        np.tile([1.0, 0.0, 0.0], (len(x), 1)),
        tilt,
        fixture,
    )


def saddle(
    spacing: float = DEFAULT_SPACING,
    branch_radius: float = 0.15,
    main_radius: float = 0.30,
    height: float = 0.35,
    tilt: float = 0.0,
) -> Seam:
    """Half of the saddle curve where a branch pipe (vertical axis) meets a main pipe.

    The main pipe's axis runs along workpiece x at ``height`` [m] (its fixture box
    encloses the main pipe); the branch of radius
    ``branch_radius`` stands on top. The seam runs half-way round the branch,
    ``t ∈ [0, π]``: ``p = (r cos t, r sin t, h + sqrt(R² − r² sin² t))``, normal outward
    from the main pipe. A non-planar curve whose height and normal both change.
    """
    r, R = branch_radius, main_radius
    if not 0.0 < r < R:
        raise SeamError(f"saddle: need 0 < branch_radius < main_radius, got {r}, {R}")
    t = np.linspace(0.0, np.pi, _count(np.pi * r, spacing))
    y = r * np.sin(t)
    z = np.sqrt(R**2 - y**2)
    points = np.stack([r * np.cos(t), y, height + z], axis=1)
    normals = np.stack([np.zeros_like(t), y, z], axis=1) / R
    dz = -(r**2) * np.sin(t) * np.cos(t) / z
    tangents = np.stack([-r * np.sin(t), r * np.cos(t), dz], axis=1)
    fixture = np.array([[-0.4, -R, 0.0], [0.4, R, height + R]])
    return make_seam("saddle", points, normals, tangents, tilt, fixture)


BUILTIN_SEAMS = {"curved-panel": curved_panel, "straight": straight, "saddle": saddle}
