"""The coordinated weld (docs/model.md §10): positioner axes at every seam point maximising Σ S_i.

Per seam point the objective's compiled kernel evaluates every candidate positioner state
at once: a one-point seam whose placement batch is the workpiece pose at each state
(`Linkage.evaluate_points`), so IK, limits, indices and the cell (fixture and point) are
exactly those of a static placement. The search is global over a grid of states
(`ladder.grid_dp`, the speed limit as a window), then refined coarse-to-fine in a tube
around the path (`ladder.explicit_dp` on ±2 steps per axis, the step halved each round).
The chosen path is finally checked whole (`Linkage.check_path`): joints followed along the
seam by the kernel's own `follow_path` (one configuration, no step over the limit,
wrist turns inside their limits) plus the positioner's limits and speeds.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from weldplace.errors import InputError, RunError
from weldplace.objective.codes import Failure
from weldplace.objective.kernel import follow_path
from weldplace.objective.problem import AUTO, Problem
from weldplace.positioner import ladder
from weldplace.positioner.kinematics import base_pose, placement_of, workpiece_poses
from weldplace.positioner.model import Positioner
from weldplace.positioner.serial import serial_below
from weldplace.seams.seam import Seam

#: The paper's feed rate [m/s] (2 mm/s).
PAPER_FEED_RATE = 2e-3
#: Default grid step of every positioner axis [°].
DEFAULT_GRID_STEP_DEG = 5.0
#: Refinement stops when the tube step falls below this [°].
REFINE_TOL_DEG = 0.01
#: Largest memory the grid tables may take (values, joints, back pointers) [bytes].
MAX_GRID_BYTES = 2 * 2**30
#: Slack on the speed limit [rad]: round-off of grid steps must not reject a legal move.
SPEED_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class Linkage:
    """A placement problem whose workpiece rides on a positioner.

    ``base = (x, y, z, A)`` [m, °] places the positioner (``T_base = Trans · Rz(A)``),
    ``mount (4, 4)`` [m] the fixture on its last frame, ``feed_rate`` [m/s].
    """

    problem: Problem
    positioner: Positioner
    base: tuple[float, float, float, float]
    mount: np.ndarray = field(default_factory=lambda: np.eye(4))
    feed_rate: float = PAPER_FEED_RATE

    def __post_init__(self) -> None:
        if self.problem.configuration == AUTO:
            raise InputError(
                "a coordinated weld keeps one configuration: name it (the command keeps "
                "the static baseline's for --config auto)"
            )
        if not (math.isfinite(self.feed_rate) and self.feed_rate > 0):
            raise InputError(f"feed rate must be > 0 mm/s, got {1e3 * self.feed_rate:g}")
        object.__setattr__(self, "base", tuple(float(v) for v in self.base))

    @property
    def n(self) -> int:
        return self.problem.seam.n

    @property
    def max_step(self) -> float:
        """Largest robot joint step between neighbouring points [rad]."""
        return math.radians(self.problem.max_step_deg)

    @property
    def T_base(self) -> np.ndarray:
        return base_pose(self.base)

    def placements(self, qp: np.ndarray) -> np.ndarray:
        """Placements ``(..., 6)`` [m, °] of the workpiece at axis values ``qp (..., k)`` [rad]."""
        return placement_of(workpiece_poses(self.positioner, self.T_base, self.mount, qp))

    @cached_property
    def step_limits(self) -> np.ndarray:
        """``(n − 1, k)`` largest move of each axis between neighbouring points [rad]:
        ``v_max · segment length / feed rate``."""
        seg = np.linalg.norm(np.diff(self.problem.seam.points, axis=0), axis=1)
        return seg[:, None] * self.positioner.max_speed[None, :] / self.feed_rate

    @cached_property
    def point_problems(self) -> list[Problem]:
        """One one-point problem per seam point (same robot, force, cell, configuration)."""
        s = self.problem.seam
        return [
            replace(
                self.problem,
                seam=Seam(
                    s.name,
                    s.points[i : i + 1],
                    s.normals[i : i + 1],
                    s.tangents[i : i + 1],
                    s.tilt,
                    s.fixture,
                ),
            )
            for i in range(s.n)
        ]

    def evaluate_points(self, qp: np.ndarray, progress=None) -> dict:
        """Per-point evaluation of candidate states ``qp (n, m, k)`` [rad] (or ``(m, k)``, the
        same states at every point) with the compiled kernel.

        Returns ``S (n, m)`` (−inf where infeasible), ``q (n, m, 6)`` [rad], ``ok (n, m)``,
        ``code (n, m)`` (the kernel's `Failure` code; `Failure.CELL` where the point is fine
        but the fixture or the point is in the cell).
        """
        qp = np.asarray(qp, dtype=float)
        same = qp.ndim == 2
        m = qp.shape[-2]
        P_same = self.placements(qp) if same else None
        S = np.empty((self.n, m))
        q = np.empty((self.n, m, 6))
        code = np.empty((self.n, m), np.int8)
        with serial_below(m):
            for i, prob in enumerate(self.point_problems):
                P = P_same if same else self.placements(qp[i])
                self._fill(prob.evaluate(P), i, S, q, code)
                if progress is not None:
                    progress(i + 1, self.n)
        return {"S": S, "q": q, "ok": np.isfinite(S), "code": code}

    @staticmethod
    def _fill(ev, i, S, q, code) -> None:
        """Row ``i`` of the per-point tables from a one-point evaluation ``ev``."""
        S[i] = np.where(ev.feasible, ev.S[:, 0], -np.inf)
        q[i] = ev.q[:, 0]
        code[i] = np.where(
            ev.reason[:, 0] != Failure.OK,
            ev.reason[:, 0],
            np.where(ev.feasible, Failure.OK, Failure.CELL),
        )

    def check_path(self, qp: np.ndarray) -> dict:
        """Check a whole path ``qp (n, k)`` [rad] by every rule and evaluate it.

        Returns ``S (n,)``, ``q (n, 6)`` followed along the seam [rad], ``feasible`` and
        ``problems``: one text per rule broken (empty when feasible).
        """
        qp = np.asarray(qp, dtype=float)
        pos = self.positioner
        problems = []
        lo, hi = pos.limits[:, 0], pos.limits[:, 1]
        for i, j in zip(*np.nonzero((qp < lo - SPEED_TOL) | (qp > hi + SPEED_TOL)), strict=True):
            problems.append(f"point {i + 1}: positioner axis {pos.axis_names[j]} past its limit")
        fast = np.abs(np.diff(qp, axis=0)) > self.step_limits + SPEED_TOL
        for i, j in zip(*np.nonzero(fast), strict=True):
            problems.append(
                f"point {i + 2}: positioner axis {pos.axis_names[j]} faster than "
                f"{math.degrees(pos.max_speed[j]):g} °/s"
            )
        ev = self.evaluate_points(qp[:, None, :])
        S, q, code = ev["S"][:, 0], ev["q"][:, 0].copy(), ev["code"][:, 0].copy()
        for i in np.nonzero(code != Failure.OK)[0]:
            problems.append(f"point {i + 1}: {Failure(int(code[i])).label}")
        if not problems:
            # the kernel's own continuity and limit check, on the path (one configuration)
            path = follow_path(q, self.problem.robot.qlim, self.max_step)
            q = path.q
            for i in np.nonzero(path.code != Failure.OK)[0]:
                problems.append(
                    f"point {i + 1}: {Failure(int(path.code[i])).label} of q{path.joint[i] + 1} "
                    f"({math.degrees(path.amount[i]):.1f}°)"
                )
        return {"S": S, "q": q, "feasible": not problems, "problems": problems}


@dataclass(frozen=True)
class Grid:
    """A regular grid of positioner states: per axis ``anchor + step · j`` inside the limits."""

    axes: tuple[np.ndarray, ...]  #: values per axis [rad]
    step: np.ndarray  #: (k,) [rad]

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(a) for a in self.axes)

    @property
    def states(self) -> np.ndarray:
        """``(G, k)`` [rad], C order."""
        mesh = np.meshgrid(*self.axes, indexing="ij")
        return np.stack([m.ravel() for m in mesh], axis=-1)

    def distinct(self) -> tuple[np.ndarray, np.ndarray]:
        """Distinct physical states (axis values a whole turn apart coincide) and, for each
        grid state, its distinct one: ``(U, k)`` [rad] and ``(G,)``."""
        X = self.states
        key = np.round(np.mod(np.rad2deg(X), 360.0) * 1e6).astype(np.int64) % 360_000_000
        _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
        return X[first], inverse.ravel()


def make_grid(pos: Positioner, step_deg, anchor=None) -> Grid:
    """The grid of step ``step_deg`` (one value or one per axis) [°] through ``anchor``
    [rad] (default: the middle of each axis range)."""
    step = np.broadcast_to(np.radians(np.asarray(step_deg, float)), (pos.n_axes,)).copy()
    if not np.all(step > 0):
        raise InputError(f"grid step must be > 0°, got {np.rad2deg(step).tolist()}")
    lo, hi = pos.limits[:, 0], pos.limits[:, 1]
    anchor = (lo + hi) / 2 if anchor is None else np.asarray(anchor, float)
    axes = []
    for a, h, low, high in zip(anchor, step, lo, hi, strict=True):
        j0 = math.ceil((low - a) / h - 1e-9)
        j1 = math.floor((high - a) / h + 1e-9)
        axes.append(np.clip(a + h * np.arange(j0, j1 + 1), low, high))
    return Grid(tuple(axes), step)


def check_grid_size(grid: Grid, n: int, step_deg) -> None:
    """Refuse, before any work, a grid whose tables would not fit `MAX_GRID_BYTES`."""
    G = int(np.prod(grid.shape))
    need = n * (G * 8 + G // 2 * 7 * 8)  # back pointers; S and q of the distinct states
    if need > MAX_GRID_BYTES:
        raise InputError(
            f"--grid-step {step_deg:g}°: {G:,} states × {n} points need about "
            f"{need / 2**30:.1f} GiB (at most {MAX_GRID_BYTES / 2**30:g} GiB)",
            "use a coarser --grid-step (the refinement reaches 0.01° from any grid)",
        )


@dataclass
class Coordinated:
    """The coordinated weld: axes per point, its evaluation and how it was found."""

    qp: np.ndarray  #: (n, k) positioner axes [rad]
    S: np.ndarray  #: (n,)
    q: np.ndarray  #: (n, 6) robot joints followed along the seam [rad]
    grid_shape: tuple[int, ...]
    grid_step_deg: list[float]
    grid_S_P: float  #: Σ S_i of the grid optimum before refinement
    distinct_states: int
    fallback: int  #: states whose window maximum failed the joint test
    refine_rounds: int
    timings: dict = field(default_factory=dict)

    @property
    def S_P(self) -> float:
        return float(np.sum(self.S))

    @property
    def S_min(self) -> float:
        return float(np.min(self.S))


def coordinated_weld(
    link: Linkage, step_deg=DEFAULT_GRID_STEP_DEG, anchor=None, progress=None
) -> Coordinated:
    """Global grid DP, tube refinement and the whole-path check (module text).

    ``anchor`` [rad]: a state the grid passes through (the static baseline's, so that
    holding still is one of the paths searched). ``progress(stage, done, total)``.

    Raises
    ------
    RunError
        "no feasible coordinated weld: …" with the reason per point.
    """
    t0 = time.perf_counter()
    grid = make_grid(link.positioner, step_deg, anchor)
    check_grid_size(grid, link.n, step_deg)
    U, rep = grid.distinct()
    ev = link.evaluate_points(
        U, None if progress is None else (lambda d, t: progress("positioner grid", d, t))
    )
    t1 = time.perf_counter()
    # states an axis may move between neighbours; a window wider than the grid is the grid
    reach = np.minimum(link.step_limits / grid.step, np.asarray(grid.shape, dtype=float))
    windows = np.floor(reach + 1e-9).astype(np.int64)
    max_step = link.max_step
    res = ladder.grid_dp(ev["S"], ev["q"], rep, grid.shape, windows, max_step)
    t2 = time.perf_counter()
    if res.dead_at >= 0:
        raise RunError(_no_path_message(link, ev, res.dead_at, len(U)))
    qp = grid.states[res.path]
    qp, rounds = _refine(link, qp, grid.step, progress)
    lo, hi = link.positioner.limits[:, 0], link.positioner.limits[:, 1]
    qp = _nearest_turn(qp, (lo + hi) / 2 if anchor is None else np.asarray(anchor), lo, hi)
    t3 = time.perf_counter()
    check = link.check_path(qp)
    if not check["feasible"]:
        raise RunError(
            "no feasible coordinated weld: the refined path fails the whole-seam check: "
            + "; ".join(check["problems"][:5])
        )
    return Coordinated(
        qp=qp,
        S=check["S"],
        q=check["q"],
        grid_shape=grid.shape,
        grid_step_deg=np.rad2deg(grid.step).tolist(),
        grid_S_P=res.total,
        distinct_states=len(U),
        fallback=res.fallback,
        refine_rounds=rounds,
        timings={
            "grid_eval_s": t1 - t0,
            "dp_s": t2 - t1,
            "refine_s": t3 - t2,
            "kernel_evals": int(len(U) * link.n),
        },
    )


def _refine(link: Linkage, qp: np.ndarray, step: np.ndarray, progress=None):
    """Coarse-to-fine: the explicit programme on ±2 steps per axis around the path, the step
    halved each round from ``step / 2`` to `REFINE_TOL_DEG`. Never worse: the path itself
    (offset 0) is in the tube. Returns the path and the number of rounds."""
    offsets = np.array(list(np.ndindex(*(5,) * link.positioner.n_axes))) - 2
    lo, hi = link.positioner.limits[:, 0], link.positioner.limits[:, 1]
    tol = math.radians(REFINE_TOL_DEG)
    n_rounds = max(1, math.ceil(math.log2(float(np.max(step)) / tol)))
    h = step / 2
    rounds = 0
    while np.max(h) >= tol * 0.999:
        cand = qp[:, None, :] + offsets[None] * h
        inside = np.all((cand >= lo) & (cand <= hi), axis=-1)
        cand = np.clip(cand, lo, hi)
        e = link.evaluate_points(cand)
        S = np.where(inside, e["S"], -np.inf)
        r = ladder.explicit_dp(S, cand, e["q"], link.step_limits + SPEED_TOL, link.max_step)
        if r.dead_at < 0:
            qp = cand[np.arange(link.n), r.path]
        h = h / 2
        rounds += 1
        if progress is not None:
            progress("refinement", rounds, n_rounds)
    return qp, rounds


def _nearest_turn(qp: np.ndarray, target, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The path with each axis shifted by the whole turns (same poses, same S) that bring
    its mean nearest ``target`` [rad] within the limits: of the copies a turn apart that
    tie, the one a reader expects (next to the static baseline's)."""
    qp = qp.copy()
    for j in range(qp.shape[1]):
        best = None
        for k in range(-2, 3):
            shifted = qp[:, j] + 2 * math.pi * k
            if shifted.min() < lo[j] - SPEED_TOL or shifted.max() > hi[j] + SPEED_TOL:
                continue
            cost = abs(shifted.mean() - target[j])
            if best is None or cost < best[0]:
                best = (cost, shifted)
        qp[:, j] = best[1]
    return qp


def _no_path_message(link: Linkage, ev: dict, dead_at: int, n_states: int) -> str:
    """One line: per point with no feasible state, the reasons and how many states each."""
    parts = []
    for i in range(link.n):
        if ev["ok"][i].any():
            continue
        codes, counts = np.unique(ev["code"][i], return_counts=True)
        why = ", ".join(
            f"{Failure(int(c)).label} at {k}"
            for c, k in sorted(zip(codes, counts, strict=True), key=lambda t: -t[1])
        )
        parts.append(f"point {i + 1}: no state of {n_states} feasible ({why})")
    if not parts:
        parts.append(
            f"point {dead_at + 1}: no feasible state reachable from point {dead_at} within the "
            f"positioner speed and the {link.problem.max_step_deg:g}° joint step"
        )
    more = f"; … {len(parts) - 4} more points" if len(parts) > 4 else ""
    return "no feasible coordinated weld: " + "; ".join(parts[:4]) + more
