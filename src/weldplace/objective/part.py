"""A whole part: one placement for every seam of a weldment (issue #26, docs/multiseam.md).

A `PartProblem` holds one `Problem` per seam (they share robot, cell, bounds and the
workpiece frame; each has its own seam, tilt, spacing, force and configuration). A
placement is feasible only if it is for every seam, each judged by its own `Problem`
(its IK configuration or ``auto``, continuity along itself, the between-points check,
cell, collisions, tolerance box); the violations add up. The objective combines the
seams (`combine_fitness`): ``sum`` maximises Σ S_P, ``weakest`` the smallest mean S; the
deviation objective minimises the largest lateral deviation over all seams.

It is what the optimizers minimise (`optimize.base.BatchProblem`: ``bounds``,
``fitness``, ``coarse``). A single-seam case stays the plain `Problem` (`ProblemSpec.build`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from weldplace.errors import InputError
from weldplace.objective.problem import STABILITY, Evaluation, Problem
from weldplace.robot.ik import CONFIGURATIONS

#: how several seams combine into one objective (``[objective] combine``)
SUM, WEAKEST = "sum", "weakest"
COMBINES = (SUM, WEAKEST)
#: a seam is split into legs at every point where its feed direction turns by more than
#: this [°] between neighbouring points (`legs`)
LEG_CORNER_DEG = 30.0


def combine_fitness(F: np.ndarray, n: np.ndarray, objective: str, combine: str) -> np.ndarray:
    """Deb's scalar of a part from its seams' ``F (k, m)`` (each seam's own Deb scalar,
    `Problem.fitness`) and point counts ``n (k,)``.

    Feasible (≤ 0) only where every seam is; there ``−Σ S_P`` (sum), ``−min mean S``
    (weakest) or, for the deviation objective, ``−1 / max deviation`` (the seam with the
    largest, whose scalar is the largest). Elsewhere ``1 + Σ`` of the infeasible seams'
    violations.
    """
    F = np.asarray(F, dtype=float)
    feasible = np.all(F <= 0.0, axis=0)
    violation = np.sum(np.where(F > 0.0, F - 1.0, 0.0), axis=0)
    if objective != STABILITY:
        value = np.max(F, axis=0)
    elif combine == SUM:
        value = np.sum(F, axis=0)
    else:
        value = np.max(F / np.asarray(n, dtype=float)[:, None], axis=0)
    return np.where(feasible, value, 1.0 + violation)


@dataclass(frozen=True, eq=False)
class PartEvaluation:
    """A batch of ``m`` placements on every seam of a part: ``seams[i]`` is seam i's
    `Evaluation`; the summaries ``(m,)`` combine them."""

    seams: tuple[Evaluation, ...]
    n_points: tuple[int, ...]
    combine: str = SUM

    @property
    def feasible(self) -> np.ndarray:
        return np.all([e.feasible for e in self.seams], axis=0)

    @property
    def violation(self) -> np.ndarray:
        return np.sum([e.violation for e in self.seams], axis=0)

    @property
    def S_P_sum(self) -> np.ndarray:
        """Σ over the seams of S_P (meaningful where feasible)."""
        return np.sum([e.S_P for e in self.seams], axis=0)

    @property
    def mean_S(self) -> np.ndarray:
        """``(k, m)``: each seam's S_P / n."""
        return np.array([e.S_P / n for e, n in zip(self.seams, self.n_points, strict=True)])

    @property
    def weakest(self) -> np.ndarray:
        """``(m,)`` index of the seam with the smallest mean S."""
        return np.argmin(self.mean_S, axis=0)

    @property
    def S_P(self) -> np.ndarray:
        """The combined objective: Σ S_P (sum) or the smallest mean S (weakest)."""
        return self.S_P_sum if self.combine == SUM else np.min(self.mean_S, axis=0)

    @property
    def max_lateral_deviation_mm(self) -> np.ndarray:
        return np.max([e.max_lateral_deviation_mm for e in self.seams], axis=0)

    @property
    def ik_violations(self) -> np.ndarray:
        return np.sum([e.ik_violations for e in self.seams], axis=0)

    @property
    def jumps(self) -> np.ndarray:
        return np.sum([e.jumps for e in self.seams], axis=0)

    @property
    def collisions(self) -> np.ndarray:
        return np.sum([e.collisions for e in self.seams], axis=0)

    @property
    def cell_violation(self) -> np.ndarray:
        return np.max([e.cell_violation for e in self.seams], axis=0)

    def objective_fitness(self, objective: str = STABILITY) -> np.ndarray:
        F = np.array([e.objective_fitness(objective) for e in self.seams])
        return combine_fitness(F, np.array(self.n_points), objective, self.combine)

    @property
    def fitness(self) -> np.ndarray:
        return self.objective_fitness(STABILITY)

    def configuration_names(self) -> list[str]:
        """Per placement: each seam's configuration, comma-separated in weld order."""
        names = [e.configuration_names() for e in self.seams]
        return [", ".join(col) for col in zip(*names, strict=True)]


@dataclass(frozen=True, eq=False)
class PartProblem:
    """One placement for every seam of ``problems`` (weld order), combined by ``combine``."""

    problems: tuple[Problem, ...]
    combine: str = SUM
    labels: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not self.problems:
            raise InputError("a part needs at least one seam")
        if self.combine not in COMBINES:
            raise InputError(f"combine must be one of {', '.join(COMBINES)}, got {self.combine!r}")
        first = self.problems[0]
        for k, p in enumerate(self.problems[1:], start=2):
            if p.objective != first.objective:
                raise InputError(f"seam {k}: its objective differs from seam 1's")
            if not (
                np.array_equal(p.bounds.lo, first.bounds.lo)
                and np.array_equal(p.bounds.hi, first.bounds.hi)
            ):
                raise InputError(f"seam {k}: its bounds differ from seam 1's (one placement)")
        labels = tuple(self.labels) or tuple(f"seam {k + 1}" for k in range(len(self.problems)))
        if len(labels) != len(self.problems):
            raise InputError(f"{len(labels)} labels for {len(self.problems)} seams")
        object.__setattr__(self, "labels", labels)

    # --- what the optimizers and the commands read (`optimize.base.BatchProblem`) ---
    @property
    def bounds(self):
        return self.problems[0].bounds

    @property
    def objective(self) -> str:
        return self.problems[0].objective

    @property
    def robot(self):
        return self.problems[0].robot

    @property
    def cell(self):
        return self.problems[0].cell

    @property
    def n_seams(self) -> int:
        return len(self.problems)

    @property
    def n_points(self) -> int:
        """Seam points of all seams together."""
        return sum(p.n_points for p in self.problems)

    @property
    def robust(self) -> bool:
        return any(p.robust for p in self.problems)

    @property
    def collision_checked(self) -> bool:
        return all(p.collision_checked for p in self.problems)

    @property
    def collision_note(self) -> str | None:
        return next((p.collision_note for p in self.problems if p.collision_note), None)

    def collision_record(self) -> dict:
        out = {"collision_checked": self.collision_checked}
        note = self.collision_note
        return out | ({"collision_checked_note": note} if note else {})

    def coarse(self, count: int) -> PartProblem:
        """Every seam on ``count`` of its points (`Problem.coarse`)."""
        return PartProblem(tuple(p.coarse(count) for p in self.problems), self.combine, self.labels)

    def fitness(self, P: np.ndarray) -> np.ndarray:
        """Deb's scalar of placements ``P (m, 6)``: `combine_fitness` of each seam's
        `Problem.fitness` (its tolerance box included)."""
        F = np.array([p.fitness(P) for p in self.problems])
        n = np.array([p.n_points for p in self.problems])
        return combine_fitness(F, n, self.objective, self.combine)

    def evaluate(self, P: np.ndarray, keep_points: bool = True) -> PartEvaluation:
        """Every seam's `Problem.evaluate` of ``P``, combined."""
        seams = tuple(p.evaluate(P, keep_points) for p in self.problems)
        return PartEvaluation(seams, tuple(p.n_points for p in self.problems), self.combine)


def legs(seam, corner_deg: float = LEG_CORNER_DEG) -> list[tuple[int, int]]:
    """The legs of ``seam`` as ``(first, last)`` 0-based point indices (inclusive): a new
    leg starts after every point where the chord direction turns by more than
    ``corner_deg`` [°] (the corner closes the leg before it). One leg if none does."""
    p = np.asarray(seam.points, dtype=float)
    n = len(p)
    if n < 3:
        return [(0, n - 1)]
    d = np.diff(p, axis=0)
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-15)
    cos = np.clip(np.sum(d[:-1] * d[1:], axis=1), -1.0, 1.0)
    corners = np.flatnonzero(np.degrees(np.arccos(cos)) > corner_deg) + 1  # point indices
    out, start = [], 0
    for c in corners:
        out.append((start, int(c)))
        start = int(c) + 1
    if start <= n - 1:
        out.append((start, n - 1))
    return out


def _num(v) -> float | None:
    v = float(v)
    return v if math.isfinite(v) else None


def leg_records(problem: Problem, ev: Evaluation, row: int = 0) -> list[dict]:
    """Per leg (`legs`) of ``problem``'s seam at placement ``row`` of ``ev`` (with its
    per-point arrays): points (1-based, inclusive), length [mm], mean and least S and the
    largest |lateral deviation| [mm] over its points that the robot welds (None where none)."""
    seam = problem.seam
    s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(seam.points, axis=0), axis=1))])
    ok = ev.point_ok[row]
    out = []
    for k, (a, b) in enumerate(legs(seam), start=1):
        good = ok[a : b + 1]
        S = ev.S[row, a : b + 1][good]
        lat = np.abs(ev.deviation_mm[row, a : b + 1, 1])[good]
        out.append(
            {
                "leg": k,
                "first_point": a + 1,
                "last_point": b + 1,
                "n_points": b - a + 1,
                "length_mm": 1e3 * float(s[b] - s[a]),
                "welded_points": int(good.sum()),
                "mean_S": _num(S.mean()) if S.size else None,
                "S_min": _num(S.min()) if S.size else None,
                "max_lateral_deviation_mm": _num(lat.max()) if lat.size else None,
            }
        )
    return out


def seam_record(problem: Problem, label: str, ev: Evaluation, row: int = 0) -> dict:
    """One seam of a part at placement ``row`` of ``ev`` (its per-point arrays kept)."""
    feasible = bool(ev.feasible[row])
    n = problem.n_points
    S = ev.S[row]
    finite = np.isfinite(S) & ev.point_ok[row]
    return {
        "label": label,
        "seam": problem.seam.name,
        "n_points": n,
        "length_mm": 1e3 * problem.seam.length,
        "spacing_mm": 1e3 * problem.seam.length / max(n - 1, 1),
        "tilt_deg": math.degrees(problem.seam.tilt),
        "feasible": feasible,
        "S_P": float(ev.S_P[row]) if feasible else None,
        "S_P_reachable": float(ev.S_P[row]),
        "mean_S": float(ev.S_P[row]) / n if feasible else None,
        "S_min": float(np.min(S[finite])) if finite.any() else None,
        "configuration": CONFIGURATIONS[int(ev.configuration[row])],
        "max_lateral_deviation_mm": float(ev.max_lateral_deviation_mm[row]) if feasible else None,
        "ik_violations": int(ev.ik_violations[row]),
        "jumps": int(ev.jumps[row]),
        "collisions": int(ev.collisions[row]),
        "cell_violation": float(ev.cell_violation[row]),
        "violation": float(ev.violation[row]),
        "weakest": False,
        "legs": leg_records(problem, ev, row),
    }


def part_record(part: PartProblem, ev: PartEvaluation, row: int = 0) -> dict:
    """The part at placement ``row``: ``combine``, ``n_seams``, ``S_P_sum``,
    ``weakest_seam`` (1-based, the smallest mean S; None unless every seam is feasible),
    ``weakest_mean_S``, the combined ``value`` and ``seams`` (`seam_record` each, the
    weakest marked)."""
    seams = [
        seam_record(p, label, e, row)
        for p, label, e in zip(part.problems, part.labels, ev.seams, strict=True)
    ]
    feasible = bool(ev.feasible[row])
    weakest = int(ev.weakest[row]) if feasible else None
    if weakest is not None:
        seams[weakest]["weakest"] = True
    return {
        "combine": part.combine,
        "n_seams": part.n_seams,
        "feasible": feasible,
        "S_P_sum": float(ev.S_P_sum[row]) if feasible else None,
        "weakest_seam": None if weakest is None else weakest + 1,
        "weakest_mean_S": float(ev.mean_S[weakest, row]) if feasible else None,
        "value": float(ev.S_P[row]) if feasible else None,
        "max_lateral_deviation_mm": float(ev.max_lateral_deviation_mm[row]) if feasible else None,
        "seams": seams,
    }


def part_lines(rec: dict) -> list[str]:
    """The text lines of `part_record`: one per seam (the weakest marked), one per leg
    where a seam has more than one."""
    out = []
    for k, s in enumerate(rec["seams"], start=1):
        mark = "  <- weakest" if s["weakest"] else ""
        if s["feasible"]:
            what = (
                f"S_P {s['S_P']:.2f}, mean S {s['mean_S']:.4f}, {s['n_points']} points, "
                f"feasible, {s['configuration']}, lateral {s['max_lateral_deviation_mm']:.3f} mm"
            )
        else:
            what = (
                f"{s['n_points']} points, INFEASIBLE ({s['ik_violations']} points fail, "
                f"cell intrusion {1e3 * s['cell_violation']:.0f} mm)"
            )
        out.append(f"seam {k}     {s['label']} ({s['seam']}): {what}{mark}")
        if len(s["legs"]) > 1:
            for leg in s["legs"]:
                out.append("           " + leg_text(leg))
    return out


def leg_text(leg: dict) -> str:
    """One leg of `leg_records` in words."""
    where = f"leg {leg['leg']}: points {leg['first_point']}-{leg['last_point']}"
    where += f" ({leg['length_mm']:.0f} mm)"
    if leg["mean_S"] is None:
        return f"{where}: no point welded"
    return (
        f"{where}: mean S {leg['mean_S']:.4f}, min S {leg['S_min']:.4f}, "
        f"lateral {leg['max_lateral_deviation_mm']:.3f} mm"
    )
