"""Natural frequencies and mode shapes ``K v = ω² M(q) v``, margins to the spindle.

The flexible-joint model (rigid links, joint stiffness ``K = diag(K_theta)``, Eq. 4) at pose
``q`` vibrates at ``ω² = eig(K, M(q))``. The spindle excites ``k · rpm / 60`` Hz
(k = 1…`HARMONICS`); a mode's margin to it is ``|k·f_s − f| / f``.
"""

from __future__ import annotations

import numba
import numpy as np

from weldplace.robot import eigen
from weldplace.robot.dynamics import link_inertials, mass_matrix
from weldplace.robot.model import Robot

#: Modes reported and checked: the lowest three.
N_MODES = 3
#: Spindle harmonics k = 1…5 checked.
HARMONICS = 5
#: A joint "moves" in a mode when its share of the mode shape is at least this.
MOVES = 0.3
#: The paper's spindle speed [rpm].
PAPER_RPM = 2200.0
#: Default spindle-speed range of FSW for the safe bands and the Campbell chart [rpm].
RPM_RANGE = (500.0, 3000.0)


def natural_modes(robot: Robot, q: np.ndarray, n: int = N_MODES):
    """The lowest ``n`` natural frequencies and mode shapes at poses ``q : (..., 6)`` [rad].

    Returns ``f (..., n)`` [Hz], ascending, and ``shapes (..., 6, n)``: each column the
    joint motion of one mode scaled so its largest component is +1. NaN where ``q`` is.
    """
    q = np.asarray(q, dtype=float)
    bad = ~np.all(np.isfinite(q), axis=-1)
    M = mass_matrix(robot, np.where(bad[..., None], 0.0, q))
    L = np.linalg.cholesky(M)  # M = L Lᵀ: K v = ω² M v ⇔ (L⁻¹ K L⁻ᵀ) y = ω² y, v = L⁻ᵀ y
    Linv = np.linalg.inv(L)
    A = Linv * robot.stiffness[None, :] @ np.swapaxes(Linv, -1, -2)
    w2, Y = np.linalg.eigh(0.5 * (A + np.swapaxes(A, -1, -2)))
    V = np.swapaxes(Linv, -1, -2) @ Y[..., :n]
    peak = np.take_along_axis(V, np.abs(V).argmax(axis=-2)[..., None, :], axis=-2)
    shapes = V / peak
    f = np.sqrt(np.maximum(w2[..., :n], 0.0)) / (2.0 * np.pi)
    f[bad] = np.nan
    shapes[bad] = np.nan
    return f, shapes


def natural_frequencies(robot: Robot, q: np.ndarray, n: int = N_MODES) -> np.ndarray:
    """The lowest ``n`` natural frequencies ``f (..., n)`` [Hz], ascending, at poses
    ``q : (..., 6)`` [rad], compiled (`robot.eigen`): `natural_modes`' frequencies without
    the mode shapes, ~50× faster. NaN where ``q`` is not finite."""
    q = np.asarray(q, dtype=float)
    flat = np.ascontiguousarray(q.reshape(-1, q.shape[-1]))
    f = eigen.lowest_frequencies(flat, *_compiled_robot(robot), n)
    return f.reshape(*q.shape[:-1], n)


def frequency_margins(
    robot: Robot, q: np.ndarray, rpm: float, least: float, harmonics: int = HARMONICS,
    n: int = N_MODES,
) -> np.ndarray:  # fmt: skip
    """`margin` ``[0]`` of `natural_frequencies` at poses ``q : (..., 6)`` [rad], bit for bit,
    but +inf where the margin is certified to be at least ``least`` [%] without solving for
    the frequencies (`robot.eigen.margin_pcts`: a Sturm count, ~3× cheaper). What the
    resonance constraint needs: which points break ``least``, and by how much."""
    q = np.asarray(q, dtype=float)
    flat = np.ascontiguousarray(q.reshape(-1, q.shape[-1]))
    pct = eigen.margin_pcts(flat, *_compiled_robot(robot), n, float(rpm), int(harmonics),
                            float(least), 4 * numba.get_num_threads())  # fmt: skip
    return pct.reshape(q.shape[:-1])


def _compiled_robot(robot: Robot) -> tuple[np.ndarray, ...]:
    """The robot's arrays as `robot.eigen` takes them: stiffness, base, joint origins and
    axes, link masses, centres of mass and the Cholesky factors of the inertias."""
    mass, com, inertia = link_inertials(robot)
    return (
        np.ascontiguousarray(robot.stiffness, dtype=float),
        np.ascontiguousarray(robot.base, dtype=float),
        np.ascontiguousarray([j.origin for j in robot.joints], dtype=float),
        np.ascontiguousarray([j.axis for j in robot.joints], dtype=float),
        np.ascontiguousarray(mass, dtype=float),
        np.ascontiguousarray(com, dtype=float),
        np.ascontiguousarray(np.linalg.cholesky(inertia)),
    )


def moving_joints(shape: np.ndarray) -> list[int]:
    """Joints (1-based) that move in a mode ``shape (6,)``: ``|v_j| ≥ MOVES · max |v|``."""
    a = np.abs(shape)
    return [int(j) + 1 for j in np.flatnonzero(a >= MOVES * a.max())]


def margin(f: np.ndarray, rpm: float, harmonics: int = HARMONICS):
    """Smallest margin [%] of modes ``f (..., n)`` [Hz] to the harmonics of ``rpm``.

    Returns ``(margin_pct (...), mode (...), harmonic (...))``: the margin
    ``min |k·rpm/60 − f_j| / f_j · 100`` and the (0-based) mode and the harmonic k that set it.
    """
    f = np.asarray(f, dtype=float)
    k = np.arange(1, harmonics + 1)
    rel = np.abs(k * rpm / 60.0 - f[..., None]) / f[..., None] * 100.0  # (..., n, K)
    flat = rel.reshape(*rel.shape[:-2], -1)
    idx = np.nanargmin(np.where(np.isnan(flat), np.inf, flat), axis=-1)
    pct = np.take_along_axis(flat, idx[..., None], axis=-1)[..., 0]
    return pct, idx // harmonics, idx % harmonics + 1


def safe_rpm_bands(
    f: np.ndarray,
    margin_pct: float,
    rpm_range: tuple[float, float] = RPM_RANGE,
    harmonics: int = HARMONICS,
) -> list[list[float]]:
    """Spindle speeds [rpm] in ``rpm_range`` at which every harmonic k = 1…``harmonics``
    keeps ``margin_pct`` from every mode in ``f (...)`` [Hz] (NaN ignored).

    Mode ``f`` and harmonic ``k`` forbid ``rpm ∈ (60 f (1 − p) / k, 60 f (1 + p) / k)``;
    the bands are what the union of these leaves of the range, as ``[[lo, hi], …]``.
    """
    f = np.asarray(f, dtype=float).ravel()
    f = f[np.isfinite(f)]
    p = margin_pct / 100.0
    k = np.arange(1, harmonics + 1)[:, None]
    lo = (60.0 * f * (1.0 - p) / k).ravel()
    hi = (60.0 * f * (1.0 + p) / k).ravel()
    bands, start = [], rpm_range[0]
    for a, b in sorted(zip(lo, hi, strict=True)):
        if b <= start:
            continue
        if a > start:
            bands.append([start, min(a, rpm_range[1])])
        start = max(start, b)
        if start >= rpm_range[1]:
            break
    if start < rpm_range[1]:
        bands.append([start, rpm_range[1]])
    return [[float(a), float(b)] for a, b in bands if b > a]
