"""The resonance constraint of the placement search (``optimize --min-frequency-margin``).

Every one of the lowest `N_MODES` natural frequencies must keep ``margin_pct`` from every
spindle harmonic k = 1…`HARMONICS` at ``rpm``, at every seam point. Evaluated on the
kernel's joint angles of the placements it found feasible, batched over placements and
points. The margins are compiled (`robot.modes.frequency_margins`: a point whose margin a
Sturm count certifies skips the frequencies); the plain reference is
`robot.modes.natural_modes` and `robot.modes.margin`.
"""

from __future__ import annotations

import numpy as np

from weldplace.robot.model import Robot
from weldplace.robot.modes import HARMONICS, frequency_margins
from weldplace.threads import kernel_threads


def frequency_violation(
    robot: Robot,
    q: np.ndarray,
    check: np.ndarray,
    rpm: float,
    margin_pct: float,
    harmonics: int = HARMONICS,
) -> tuple[np.ndarray, np.ndarray]:
    """Seam points that break the margin, per placement.

    Parameters
    ----------
    q : (m, n, 6) [rad]
        Joint angles along the seam of ``m`` placements.
    check : (m,) bool
        The placements to check (the others get 0).

    Returns
    -------
    count : (m,) int
        Points whose smallest margin is below ``margin_pct``.
    shortfall : (m,) float
        Σ over those points of ``(margin_pct − margin) / margin_pct`` (each in (0, 1]): a
        graded violation for Deb's rules.
    """
    m = len(q)
    count, shortfall = np.zeros(m, np.int64), np.zeros(m)
    rows = np.flatnonzero(check)
    if len(rows) == 0 or margin_pct <= 0:
        return count, shortfall
    with kernel_threads(q[rows].shape[0] * q.shape[1]):  # the thread rule (weldplace.threads)
        pct = frequency_margins(robot, q[rows], rpm, margin_pct, harmonics)  # robot.eigen
    bad = pct < margin_pct
    count[rows] = bad.sum(axis=1)
    shortfall[rows] = np.where(bad, (margin_pct - pct) / margin_pct, 0.0).sum(axis=1)
    return count, shortfall
