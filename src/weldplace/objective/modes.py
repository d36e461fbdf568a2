"""Natural frequencies at every point of a placed seam, and their summary document."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from weldplace.errors import InputError
from weldplace.objective.problem import Problem
from weldplace.robot.dynamics import link_inertials
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.robot.modes import (
    HARMONICS,
    RPM_RANGE,
    margin,
    moving_joints,
    natural_modes,
    safe_rpm_bands,
)


@dataclass(frozen=True)
class SeamModes:
    """Modes of one placement along the seam (``n`` points, the lowest ``m`` modes).

    ``f (n, m)`` [Hz] and ``shapes (n, 6, m)`` are NaN at points the robot cannot weld
    (out of reach, past a joint limit or after a jump: `Evaluation.point_ok`);
    ``s_mm (n,)`` is the arc length [mm], ``q (n, 6)`` [rad] the joint angles.
    """

    f: np.ndarray
    shapes: np.ndarray
    q: np.ndarray
    s_mm: np.ndarray
    feasible: bool
    configuration: str


def seam_modes(problem: Problem, P, where: str = "--placement") -> SeamModes:
    """The lowest natural frequencies at each seam point of placement ``P (6,)``.

    Raises `RobotFileError` (naming the joint and field) if the robot file lacks inertial
    data, `InputError` (naming ``where`` the placement came from, and why the points fail)
    if the robot can weld no seam point.
    """
    link_inertials(problem.robot)
    P = np.asarray(P, dtype=float)
    ev = problem.evaluate(P)
    q = np.where(ev.point_ok[0][:, None], ev.q[0], np.nan)  # only points the robot can weld
    if not np.isfinite(q).all(axis=-1).any():
        raise InputError(
            f"{where}: {_why_no_point(problem, P, ev)}: no modes",
            "check it with 'weldplace evaluate --placement ...'",
        )
    return path_modes(problem, q, bool(ev.feasible[0]), CONFIGURATIONS[int(ev.configuration[0])])


#: how `_why_no_point` counts the points of each failure reason of `point_failures`
_FAILING = {"collision": "collide", "jump": "jump", "joint limit": "past a joint limit"}


def _why_no_point(problem: Problem, P: np.ndarray, ev) -> str:
    """Why no seam point of placement ``P`` can be welded, in words: out of reach, or how
    many points collide (and with what), jump or pass a limit, the first such point named."""
    from weldplace.objective.report import point_failures

    failures = [f for f in point_failures(problem, P, ev) if f is not None]
    other = [f for f in failures if f["reason"] in _FAILING]
    if not other:
        return "the robot reaches no seam point in this placement (within its limits)"
    counts = {}
    for f in failures:
        word = _FAILING.get(f["reason"], "out of reach")
        counts[word] = counts.get(word, 0) + 1
    parts = ", ".join(f"{n} {word}" for word, n in counts.items())
    first = other[0]
    return (
        f"no seam point can be welded in this placement: of {problem.seam.n} points {parts} "
        f"(point {first['point']}: {first['text']})"
    )


def path_modes(problem: Problem, q: np.ndarray, feasible: bool, configuration: str) -> SeamModes:
    """The lowest natural frequencies at joint angles ``q (n, 6)`` [rad] along the seam of
    ``problem`` (NaN rows: points without modes), e.g. a positioner's coordinated weld."""
    link_inertials(problem.robot)
    f, shapes = natural_modes(problem.robot, q)
    seg = np.linalg.norm(np.diff(problem.seam.points, axis=0), axis=1)
    s_mm = 1e3 * np.concatenate([[0.0], np.cumsum(seg)])
    return SeamModes(f=f, shapes=shapes, q=q, s_mm=s_mm, feasible=feasible,
                     configuration=configuration)  # fmt: skip


def part_modes(part, P, where: str = "--placement") -> tuple[SeamModes, ...]:
    """`seam_modes` of every seam of ``part`` (a `PartProblem`) at its one placement
    ``P (6,)``; an error names the seam (issue #26)."""
    out = []
    for k, (problem, label) in enumerate(zip(part.problems, part.labels, strict=True), start=1):
        out.append(seam_modes(problem, P, where=f"{where} (seam {k}, {label})"))
    return tuple(out)


def joined_modes(modes) -> SeamModes:
    """The modes of several seams as one `SeamModes` of all their points in weld order
    (feasible only if every seam is; the configurations comma-separated; ``s_mm`` as each
    seam's own): what the summaries over a whole part are computed from."""
    return SeamModes(
        f=np.concatenate([m.f for m in modes]),
        shapes=np.concatenate([m.shapes for m in modes]),
        q=np.concatenate([m.q for m in modes]),
        s_mm=np.concatenate([m.s_mm for m in modes]),
        feasible=all(m.feasible for m in modes),
        configuration=", ".join(m.configuration for m in modes),
    )


#: [kg] link 6 lighter than this holds no FSW spindle (they weigh some 50–300 kg;
#: fsw-heavy's estimate: flange 20 kg + spindle 180 kg)
SPINDLE_MIN_KG = 50.0


def spindle_note(robot) -> str | None:
    """A note where link 6 is too light to hold an FSW spindle (a URDF's bare flange, as
    `robot import` carries it over): the modes then come out too high. None otherwise."""
    m = robot.joints[5].mass
    if m is None or m >= SPINDLE_MIN_KG:
        return None
    return (
        f"link 6 of robot {robot.name!r} carries {m:g} kg (the robot file's joint 6 mass): "
        f"no FSW spindle in it? (they weigh some {SPINDLE_MIN_KG:g}–300 kg) — the modes are "
        f"those of the bare arm; add the spindle's mass, com and inertia to joint 6 of "
        f"{robot.source or 'the robot file'}"
    )


def modes_doc(
    sm: SeamModes,
    rpm: float,
    margin_pct: float,
    rpm_range: tuple[float, float] = RPM_RANGE,
    harmonics: int = HARMONICS,
) -> dict:
    """The JSON document of `weldplace modes` (model.md §14): per point ``f_hz``, ``margin_pct``
    and the joints each mode moves; the safe spindle-speed bands over the whole seam."""
    pct, mode, k = margin(sm.f, rpm, harmonics)
    points = []
    for i in range(len(sm.f)):
        ok = bool(np.isfinite(sm.f[i]).all())
        points.append(
            {
                "point": i + 1,
                "s_mm": float(sm.s_mm[i]),
                "f_hz": sm.f[i].tolist() if ok else None,
                "margin_pct": float(pct[i]) if ok else None,
                "nearest": {"mode": int(mode[i]) + 1, "harmonic": int(k[i])} if ok else None,
                "joints": [moving_joints(sm.shapes[i, :, m]) for m in range(sm.f.shape[1])]
                if ok
                else None,
                "shapes": np.round(sm.shapes[i].T, 6).tolist() if ok else None,
            }
        )
    bands = safe_rpm_bands(sm.f, margin_pct, rpm_range, harmonics)
    worst = int(np.nanargmin(np.where(np.isnan(pct), np.inf, pct)))
    return {
        "rpm": rpm,
        "spindle_hz": rpm / 60.0,
        "harmonics": harmonics,
        "required_margin_pct": margin_pct,
        "rpm_range": list(rpm_range),
        "feasible": sm.feasible,
        "configuration": sm.configuration,
        "n_points": len(sm.f),
        #: points the robot cannot weld (no modes), and points closer to a harmonic than
        #: the required margin
        "n_without_modes": int((~np.isfinite(sm.f).all(axis=1)).sum()),
        "n_below_margin": int(np.sum(np.where(np.isnan(pct), np.inf, pct) < margin_pct)),
        "f_min_hz": np.nanmin(sm.f, axis=0).tolist(),
        "f_max_hz": np.nanmax(sm.f, axis=0).tolist(),
        "margin_pct_min": float(pct[worst]),
        "worst_point": worst + 1,
        #: the verdict at ``rpm`` itself: its smallest margin, wherever ``rpm_range`` lies
        "rpm_safe": bool(pct[worst] >= margin_pct),
        "safe_rpm": bands,
        "points": points,
    }
