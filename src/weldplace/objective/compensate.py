"""The compensated path of one placement (docs/model.md §9) as a seam-level transform.

The commanded TCP poses (`stability.compensation`) are expressed in the workpiece frame
as a seam of their own, so that the same kernel checks them as it checks a nominal path:
configuration, joint limits, continuity along the seam, the cell.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from weldplace.cell.placement import placement_pose
from weldplace.errors import InputError, RunError
from weldplace.geometry import inv_pose
from weldplace.objective.problem import Evaluation, Problem
from weldplace.objective.report import point_failures, point_rows
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.seams.seam import Seam
from weldplace.stability.compensation import (
    ANGLE_TOL_RAD,
    MAX_ITERATIONS,
    NOT_CONVERGED,
    POSITION_TOL,
    UNREACHABLE,
    Compensation,
    compensate,
)

#: columns the compensated points file adds to `objective.report.POINT_COLUMNS`
EXTRA_COLUMNS = (
    "target_x_mm",
    "target_y_mm",
    "target_z_mm",
    "cmd_A_deg",
    "cmd_B_deg",
    "cmd_C_deg",
    "nominal_dev_feed_mm",
    "nominal_dev_lateral_mm",
    "nominal_dev_plunge_mm",
    "predicted_dev_feed_mm",
    "predicted_dev_lateral_mm",
    "predicted_dev_plunge_mm",
    "residual_mm",
    "residual_deg",
)


#: how ``max_lateral_before_mm``/``max_lateral_after_mm`` (and the ``nominal_dev_*``,
#: ``predicted_dev_*`` columns) are computed: the deflected pose through full FK, unlike
#: evaluate/optimize's ``max_lateral_deviation_mm`` (the linear model J·Δθ)
LATERAL_MODEL = "fk_deflected"
LATERAL_MODEL_NOTE = (
    "max_lateral_before_mm/max_lateral_after_mm: the deflected pose fk(θ + Δθ) through full "
    "forward kinematics against the target, in the tool frame; evaluate and optimize's "
    "max_lateral_deviation_mm is the linear model J·Δθ (model.md §9), which can differ by ~10 %"
)


@dataclass(frozen=True)
class CompensatedPath:
    problem: Problem  #: the nominal problem
    placement: np.ndarray  #: (6,) [m, °]
    nominal: Evaluation  #: the nominal path
    result: Compensation
    commanded: Problem  #: the problem whose seam is the commanded path
    evaluation: Evaluation  #: the commanded path, checked like a nominal one
    max_iterations: int = MAX_ITERATIONS

    @property
    def feasible(self) -> bool:
        return bool(self.evaluation.feasible[0])

    def failures(self) -> list[dict]:
        return [f for f in point_failures(self.commanded, self.placement, self.evaluation) if f]

    def rows(self) -> list[dict]:
        """`point_rows` of the commanded path (x/y/z_mm: commanded TCP; q: commanded joints;
        dev_*: the linear deflection there) plus `EXTRA_COLUMNS`."""
        from scipy.spatial.transform import Rotation  # here: ~0.3 s to import, every command

        rows = point_rows(self.commanded, self.placement, self.evaluation)
        r = self.result
        T = placement_pose(self.placement) @ self.problem.seam.poses
        abc = np.rad2deg(Rotation.from_matrix(r.commanded[:, :3, :3]).as_euler("ZYX"))
        for i, row in enumerate(rows):
            vals = (
                *(1e3 * T[i, :3, 3]),
                *abc[i],
                *(1e3 * r.deviation_before[i]),
                *(1e3 * r.deviation_after[i]),
                1e3 * r.after[i, 0],
                math.degrees(r.after[i, 1]),
            )
            row.update({c: float(v) for c, v in zip(EXTRA_COLUMNS, vals, strict=True)})
        return rows

    def summary(self) -> dict:
        r = self.result
        return {
            "residual_before_mm": 1e3 * float(np.max(r.before[:, 0])),
            "residual_before_deg": math.degrees(float(np.max(r.before[:, 1]))),
            "residual_after_mm": 1e3 * float(np.max(r.after[:, 0])),
            "residual_after_deg": math.degrees(float(np.max(r.after[:, 1]))),
            "max_lateral_before_mm": 1e3 * float(np.max(np.abs(r.deviation_before[:, 1]))),
            "max_lateral_after_mm": 1e3 * float(np.max(np.abs(r.deviation_after[:, 1]))),
            "lateral_model": LATERAL_MODEL,
            "lateral_model_note": LATERAL_MODEL_NOTE,
            "iterations": r.iterations,
            "feasible": self.feasible,
            "configuration": CONFIGURATIONS[int(self.evaluation.configuration[0])],
            "failures": self.failures(),
            "settings": {
                "max_iterations": self.max_iterations,
                "position_tol_mm": 1e3 * POSITION_TOL,
                "angle_tol_deg": math.degrees(ANGLE_TOL_RAD),
                "torque_Nm": self.problem.torque,
            },
        }


def compensate_placement(
    problem: Problem, P, max_iterations: int = MAX_ITERATIONS
) -> CompensatedPath:
    """Compensate the seam of ``problem`` at placement ``P (6,)`` [m, °].

    Raises `InputError` if the nominal path is infeasible, `RunError` (naming the seam
    points and why) if the iteration does not converge in ``max_iterations``.
    """
    P = np.asarray(P, dtype=float)
    nominal = problem.evaluate(P)
    if not nominal.feasible[0]:
        bad = [f for f in point_failures(problem, P, nominal) if f]
        where = "; ".join(f"point {f['point']}: {f['text']}" for f in bad[:3]) or "the cell"
        raise InputError(
            f"placement {P.tolist()} is infeasible ({where}): nothing to compensate",
            "check it with weldplace evaluate --placement … first",
        )
    k = int(nominal.configuration[0])
    Tw = placement_pose(P)
    T = Tw @ problem.seam.poses
    res = compensate(problem.robot, T, k, problem.force, problem.torque, max_iterations)
    if not res.converged:
        raise RunError(_not_converged(res, nominal, max_iterations))
    local = inv_pose(Tw) @ res.commanded
    seam = problem.seam
    path = Seam(
        f"{seam.name} (compensated)",
        local[:, :3, 3],
        -local[:, :3, 2],
        local[:, :3, 0],
        0.0,
        seam.fixture,
    )
    commanded = replace(problem, seam=path, configuration=CONFIGURATIONS[k])
    return CompensatedPath(
        problem, P, nominal, res, commanded, commanded.evaluate(P), max_iterations
    )


def _not_converged(res: Compensation, nominal: Evaluation, limit: int) -> str:
    bad = np.flatnonzero(res.status != 0)
    parts = []
    for i in bad[:3]:
        th5 = abs(math.degrees(float(nominal.q[0, i, 4])))
        if res.status[i] == UNREACHABLE:
            parts.append(f"point {i + 1}: the commanded pose leaves the arm's reach")
        elif res.status[i] == NOT_CONVERGED:
            rate = float(res.rate[i])
            why = (
                f"still shrinking, ×{rate:.2g} per iteration: allow more with --max-iter"
                if rate < 1.0
                else f"not shrinking (×{rate:.2g} per iteration): the deflection changes as fast "
                f"as the pose, near a singularity (|q5| = {th5:.1f}°)"
            )
            parts.append(
                f"point {i + 1}: residual {1e3 * res.after[i, 0]:.4f} mm, "
                f"{math.degrees(res.after[i, 1]):.2e}° ({why})"
            )
    more = f" and {len(bad) - 3} more" if len(bad) > 3 else ""
    return (
        f"compensation did not converge in {limit} iteration(s) at {len(bad)} of "
        f"{len(res.status)} seam points (nothing written): " + "; ".join(parts) + more
    )


@dataclass(frozen=True)
class PartCompensation:
    """The compensated path of every seam of a part (`objective.part.PartProblem`) at its
    one placement: ``paths[k]`` is seam k's `CompensatedPath`, each by `compensate_placement`
    of that seam's own problem (issue #26)."""

    part: object  #: the `PartProblem`
    placement: np.ndarray  #: (6,) [m, °]
    paths: tuple[CompensatedPath, ...]
    max_iterations: int = MAX_ITERATIONS

    @property
    def feasible(self) -> bool:
        return all(cp.feasible for cp in self.paths)

    def rows(self) -> list[dict]:
        """Every seam's `CompensatedPath.rows`, ``seam`` (1-based) first."""
        return [{"seam": k, **row} for k, cp in enumerate(self.paths, start=1) for row in cp.rows()]

    def summary(self) -> dict:
        """The keys of `CompensatedPath.summary` over the whole part (the largest residual
        and lateral deviation of any seam, the most iterations, feasible only if every
        commanded path is; ``failures`` with their ``seam``), and ``seams``: per seam its
        ``label``, ``seam``, ``n_points`` and own summary."""
        own = [cp.summary() for cp in self.paths]
        out = dict(own[0])
        for key in (
            "residual_before_mm",
            "residual_before_deg",
            "residual_after_mm",
            "residual_after_deg",
            "max_lateral_before_mm",
            "max_lateral_after_mm",
            "iterations",
        ):
            out[key] = max(s[key] for s in own)
        out["feasible"] = self.feasible
        out["configuration"] = ", ".join(s["configuration"] for s in own)
        out["failures"] = [
            {"seam": k, **f} for k, s in enumerate(own, start=1) for f in s["failures"]
        ]
        seams = []
        for label, cp, s in zip(self.part.labels, self.paths, own, strict=True):
            rec = {k: v for k, v in s.items() if k not in ("lateral_model_note", "settings")}
            seams.append(
                {"label": label, "seam": cp.problem.seam.name, "n_points": cp.problem.n_points}
                | rec
            )
        return {**out, "n_seams": len(self.paths), "n_points": self.part.n_points, "seams": seams}


def compensate_part(part, P, max_iterations: int = MAX_ITERATIONS) -> PartCompensation:
    """Compensate every seam of ``part`` (a `PartProblem`) at its one placement ``P (6,)``
    [m, °], each through `compensate_placement`; an error names the seam."""
    P = np.asarray(P, dtype=float)
    paths = []
    for k, (problem, label) in enumerate(zip(part.problems, part.labels, strict=True), start=1):
        try:
            paths.append(compensate_placement(problem, P, max_iterations))
        except (InputError, RunError) as exc:
            raise type(exc)(f"seam {k} ({label}): {exc}", exc.hint) from None
    return PartCompensation(part, P, tuple(paths), max_iterations)
