"""A part of several seams on a positioner (docs/positioner.md §Parts, docs/multiseam.md).

One positioner base for the whole part; the seams are welded in their given order, each
by the machinery of one seam (`seam_weld`): its static baseline (the axes held still for
that seam, searched at the base) and its coordinated weld (the positioner's axes chosen
per point of that seam: grid programme, refinement, whole-path check), anchored at that
seam's held axes. Between two seams the robot retracts and makes a joint move to the next
seam's approach while the positioner turns from the last state of one seam to the first
of the next (`Transition`: its duration at the axes' maximum speeds).

Not a joint optimisation across seams: each seam's axes are chosen for that seam alone
(so each seam's result is the single-seam command's with that base, up to whole turns of
an axis: of the copies a turn apart, the one that starts nearest the previous seam's end,
`nearest_start`), and the transition does not enter the objective. Where the base is not
given it is searched once for the part (`static_baseline` on the `PartProblem`: one held
pose of the positioner for every seam).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace

import numpy as np

from weldplace.objective.part import PartProblem
from weldplace.objective.problem import AUTO, Problem
from weldplace.positioner.model import Positioner
from weldplace.positioner.static import Static, static_baseline
from weldplace.positioner.weld import SPEED_TOL, Coordinated, Linkage, coordinated_weld
from weldplace.robot.ik import CONFIGURATIONS, DEFAULT_CONFIGURATION


@dataclass
class SeamWeld:
    """One seam on the positioner: its static baseline and its coordinated weld."""

    problem: Problem  #: the seam's case
    weld_problem: Problem  #: the same, its configuration named (``auto``: the static's)
    static: Static
    link: Linkage
    coord: Coordinated


def seam_weld(
    problem: Problem,
    pos: Positioner,
    mount: np.ndarray,
    base,
    seed: int,
    budget: int,
    feed_rate: float,
    grid_step,
    callback=None,
    progress=None,
) -> SeamWeld:
    """The static baseline of ``problem`` (``base`` None: base searched too; else only the
    axes, at that base), then its coordinated weld at the static's base, anchored at its
    held axes; ``feed_rate`` [m/s]. ``callback(nfev, best)`` of the static search,
    ``progress(stage, done, total)`` of the weld. Raises `RunError` where no coordinated
    weld is feasible."""
    static = static_baseline(problem, pos, mount, base, seed, budget, callback=callback)
    weld_problem = problem
    if problem.configuration == AUTO:  # the weld keeps the static baseline's configuration
        kept = int(static.evaluation.configuration[0])
        weld_problem = replace(
            problem,
            configuration=CONFIGURATIONS[kept] if static.feasible else DEFAULT_CONFIGURATION,
        )
    link = Linkage(weld_problem, pos, static.base, mount, feed_rate)
    anchor = static.qp if static.feasible else None
    coord = coordinated_weld(link, grid_step, anchor, progress)
    return SeamWeld(problem, weld_problem, static, link, coord)


@dataclass(frozen=True)
class Transition:
    """The positioner's move between two seams (``seam`` → ``seam + 1``, 1-based): from
    the last state ``qp_from (k,)`` of one to the first ``qp_to (k,)`` of the next [rad]."""

    seam: int
    qp_from: np.ndarray
    qp_to: np.ndarray
    max_speed: np.ndarray  #: (k,) [rad/s]

    @property
    def duration_s(self) -> float:
        """The slowest axis's time at its maximum speed [s] (no acceleration)."""
        return float(np.max(np.abs(self.qp_to - self.qp_from) / self.max_speed))

    def record(self) -> dict:
        return {
            "from_seam": self.seam,
            "to_seam": self.seam + 1,
            "qp_from_deg": np.degrees(self.qp_from).tolist(),
            "qp_to_deg": np.degrees(self.qp_to).tolist(),
            "duration_s": self.duration_s,
        }


@dataclass
class PartWeld:
    """Every seam of a part on one positioner base, in weld order."""

    part: PartProblem
    base: tuple[float, float, float, float]
    seams: list[SeamWeld]
    part_static: Static | None  #: the base search (one held pose for all seams), if run

    @property
    def transitions(self) -> list[Transition]:
        out = []
        for k in range(1, len(self.seams)):
            a, b = self.seams[k - 1], self.seams[k]
            pos = a.link.positioner
            out.append(Transition(k, a.coord.qp[-1], b.coord.qp[0], pos.max_speed))
        return out


def part_weld(
    part: PartProblem,
    pos: Positioner,
    mount: np.ndarray,
    base,
    seed: int,
    budget: int,
    feed_rate: float,
    grid_step,
    callback=None,
    progress=None,
) -> PartWeld:
    """The part on the positioner (module text): ``base`` None is searched first by the
    part's static baseline (every seam at one held pose), then every seam by `seam_weld`
    at that base with the same seed and budget."""
    part_static = None
    if base is None:
        part_static = static_baseline(part, pos, mount, None, seed, budget, callback=callback)
        base = part_static.base
    seams = [
        seam_weld(p, pos, mount, base, seed, budget, feed_rate, grid_step, callback, progress)
        for p in part.problems
    ]
    for prev, sw in itertools.pairwise(seams):
        sw.coord.qp = nearest_start(sw.coord.qp, prev.coord.qp[-1], pos)
    return PartWeld(part, tuple(float(v) for v in base), seams, part_static)


def nearest_start(qp: np.ndarray, after: np.ndarray, pos: Positioner) -> np.ndarray:
    """The path ``qp (n, k)`` [rad] with each axis shifted by the whole turns (the same
    poses, the same S) that bring its first state nearest ``after (k,)``, the previous
    seam's last, with the whole path inside the axis's limits: the shortest move between
    seams."""
    qp = qp.copy()
    lo, hi = pos.limits[:, 0], pos.limits[:, 1]
    for j in range(qp.shape[1]):
        best = None
        for m in range(-2, 3):
            shifted = qp[:, j] + 2.0 * np.pi * m
            if shifted.min() < lo[j] - SPEED_TOL or shifted.max() > hi[j] + SPEED_TOL:
                continue
            gap = abs(shifted[0] - after[j])
            if best is None or gap < best[0] - 1e-12:
                best = (gap, shifted)
        qp[:, j] = best[1]
    return qp
