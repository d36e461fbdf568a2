"""The placement problem: robot + seam + force + cell → S_P, feasibility, Deb's ranking."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from weldplace.cell.cell import DEFAULT_CELL, Cell
from weldplace.cell.collision import FIRST_OBSTACLE, TARGET_STRIDE
from weldplace.cell.meshes import MeshObstacle
from weldplace.cell.obstacles import capsule_reach, obstacle_names, reachable_obstacles
from weldplace.cell.placement import PAPER_BOUNDS, Bounds
from weldplace.errors import InputError
from weldplace.objective import kernel, layout
from weldplace.objective.codes import Failure
from weldplace.objective.resonance import frequency_violation
from weldplace.objective.robust import CELL_WEIGHT, robust_violation, with_reach_margin
from weldplace.robot.dynamics import link_inertials
from weldplace.robot.ik import (
    CONFIGURATIONS,
    DEFAULT_CONFIGURATION,
    check_ik_family,
    configuration_index,
)
from weldplace.robot.model import Robot
from weldplace.seams.seam import Seam
from weldplace.stability.indices import PAPER_FORCE, TORQUE_LIMIT, WeldForce
from weldplace.threads import kernel_threads
from weldplace.tolerances import CELL_TOL

AUTO = "auto"
#: Violation per metre of cell intrusion: 1 cm weighs as much as one failing seam point
#: (`CELL_WEIGHT`, defined in `objective.robust`, which weighs the tolerance box's too).
#: Largest joint change between neighbouring seam points before it counts as a jump.
DEFAULT_MAX_STEP_DEG = 30.0
#: Bytes of per-point output per placement and seam point (`layout.KernelOutput`).
POINT_BYTES = layout.POINT_BYTES
#: One kernel call fills per-point arrays of at most this many bytes; a larger batch
#: (population × seam points) is evaluated in chunks of placements.
CHUNK_BYTES = 256 * 2**20
#: The largest per-point table `Problem.evaluate` returns; `Problem.fitness` needs none.
MAX_TABLE_BYTES = 2**30
#: Per-point tables up to this size are reused from call to call where none is handed out
#: (`_PointTables`), and the lean paths call the kernel on as many placements as fill one.
REUSED_TABLE_BYTES = 32 * 2**20
#: Placements up to this far [m] outside the bounds' x, y, z still use the obstacles
#: culled for the bounds (`Problem._cull`): a tolerance box around a placement at a bound.
CULL_PAD = 0.05
#: placement objectives (docs/model.md §9): the paper's S_P (maximised), or the largest lateral
#: deviation of the tool from the seam (minimised)
STABILITY, DEVIATION = "stability", "deviation"
OBJECTIVES = (STABILITY, DEVIATION)


@dataclass(frozen=True)
class Evaluation:
    """A batch of ``m`` placements on a seam of ``n`` points.

    Summaries are ``(m,)``; per-point arrays ``(m, n, ...)`` belong to the configuration
    kept for each placement (None where evaluated without ``keep_points``).
    """

    S_P: np.ndarray  #: Σ S_i (Eq. 21); meaningful where feasible
    feasible: np.ndarray  #: bool
    ik_violations: np.ndarray  #: seam points out of reach or past a joint limit
    jumps: np.ndarray  #: seam points whose first failure is a joint jump (> max step)
    collisions: np.ndarray  #: seam points whose first failure is an arm/tool collision
    cell_violation: np.ndarray  #: intrusion into floor, keep-out cylinder, obstacles [m]
    violation: np.ndarray  #: graded violation used by Deb's rules (0 where feasible)
    configuration: np.ndarray  #: index into `CONFIGURATIONS` of the kept configuration
    min_theta5_deg: np.ndarray  #: wrist-singularity margin min |theta5| [°]
    q: np.ndarray  #: (m, n, 6) joint angles, followed along the seam [rad]
    L_e: np.ndarray  #: (m, n) [N/µm]
    L_a2: np.ndarray  #: (m, n) [m]
    L_a3: np.ndarray  #: (m, n) [m]
    S: np.ndarray  #: (m, n)
    reason: np.ndarray  #: (m, n) int8 first failure per point: a `Failure` code
    #: (m, n) the joint (0-based) of a limit or jump (collision: see `layout.KernelOutput`)
    reason_joint: np.ndarray
    #: (m, n) reach deficit |cos β| − 1, [rad] past the limit / jump, clearance [m]
    reason_amount: np.ndarray
    # deflection (docs/model.md §9), of the configuration kept
    max_lateral_deviation_mm: np.ndarray  #: largest |lateral deviation| [mm]; where feasible
    deviation_mm: np.ndarray  #: (m, n, 3) TCP deviation along feed, lateral, plunge [mm]
    deviation_norm_mm: np.ndarray  #: (m, n) its norm [mm]
    tilt_error_deg: np.ndarray  #: (m, n) tool-axis tilt error [°]
    #: (m,) seam points closer than the frequency margin to a spindle harmonic (0 unchecked)
    frequency_violations: np.ndarray | None = None

    @property
    def point_ok(self) -> np.ndarray | None:
        """``(m, n)`` bool: reachable, within limits, no jump (None without per-point arrays)."""
        return None if self.reason is None else self.reason == Failure.OK

    @property
    def fitness(self) -> np.ndarray:
        """Deb's rules as one scalar to minimise: ``−S_P`` if feasible, else ``1 + violation``.

        Any feasible placement (≤ 0) beats any infeasible one (> 1); infeasible ones
        compare by violation.
        """
        return np.where(self.feasible, -self.S_P, 1.0 + self.violation)

    def objective_fitness(self, objective: str = STABILITY) -> np.ndarray:
        """Deb's scalar for ``objective``: `fitness` for stability; for deviation
        ``−1 / max |lateral deviation|`` [1/m] where feasible (≤ 0, smaller for smaller
        deviations, relative changes as the deviation's), else ``1 + violation``."""
        if objective == STABILITY:
            return self.fitness
        dev_m = np.maximum(1e-3 * self.max_lateral_deviation_mm, 1e-15)
        return np.where(
            self.feasible, -1.0 / np.where(self.feasible, dev_m, 1.0), 1.0 + self.violation
        )

    def configuration_names(self) -> list[str]:
        return [CONFIGURATIONS[k] for k in self.configuration]


#: the per-point fields of `Evaluation` (None on the lean path of `Problem.fitness`)
POINT_FIELDS = ("q", "L_e", "L_a2", "L_a3", "S", "reason", "reason_joint", "reason_amount")
POINT_FIELDS += ("deviation_mm", "deviation_norm_mm", "tilt_error_deg")


def _take(value, rows):
    return value if value is None else value[rows]


_FIELDS = tuple(Evaluation.__dataclass_fields__)


class _PointTables:
    """The kernel's per-point arrays, lent from call to call to the paths that hand none
    of them out (`Problem.fitness`, ``evaluate(keep_points=False)``): a fresh table of a
    few MB cost 0.75–1.1 ms a call in page faults on the development machine (a virtual
    one, ~1.25 µs a page), 12–20 % of a search batch's kernel time (docs/speed.md). The
    kernel writes every per-point value it later reads, so a lent table holds nothing of
    the call before. Tables past `REUSED_TABLE_BYTES` are fresh every call. One caller at
    a time: a `Problem` is not shared between threads."""

    def __init__(self):
        self.arrays: tuple | None = None  #: the per-point arrays lent, (rows, n, …) each

    def allocate(self, m: int, n: int, rows: int) -> layout.KernelOutput:
        """`layout.allocate` with the per-point arrays lent where small enough."""
        if rows * n * POINT_BYTES > REUSED_TABLE_BYTES:
            return layout.allocate(m, n, rows)
        held = self.arrays[0].shape if self.arrays is not None else (0, 0)
        if held[0] < rows or held[1] != n:
            self.arrays = layout.allocate(0, n, rows)[len(layout.SUMMARIES) :]
        summaries = layout.allocate(m, n, 0)[: len(layout.SUMMARIES)]
        return layout.KernelOutput(*summaries, *(a[:rows] for a in self.arrays))


@dataclass(frozen=True, eq=False)
class Problem:
    """Where to put ``seam`` in front of ``robot``: maximise S_P subject to feasibility.

    ``configuration`` is one of `CONFIGURATIONS` or ``"auto"`` (best feasible of all 8).
    """

    robot: Robot
    seam: Seam
    force: WeldForce = PAPER_FORCE
    cell: Cell = DEFAULT_CELL
    configuration: str = DEFAULT_CONFIGURATION
    bounds: Bounds = PAPER_BOUNDS
    max_step_deg: float = DEFAULT_MAX_STEP_DEG
    # deflection (docs/model.md §9): spindle reaction torque about the tool axis [N·m], objective
    torque: float = 0.0
    objective: str = STABILITY
    # Resonance (docs/model.md §11, issue #13): with a margin [%], every mode keeps it from every
    # harmonic of spindle_rpm at every seam point of a feasible placement.
    min_frequency_margin_pct: float | None = None
    spindle_rpm: float = 2200.0
    #: check limits, reach and clearance between the seam points too (docs/model.md §15)
    check_between: bool = True
    # Robustness (docs/model.md §15, issue #22): the placement tolerance (δp [m], δθ [°]) — a
    # placement is feasible only if its stencil in that box is (`objective.robust`) — and
    # the reach margin [m] (a band on joint 3, `robust.with_reach_margin`)
    tolerance: tuple = (0.0, 0.0)
    reach_margin: float = 0.0
    _input: layout.KernelInput = field(init=False, repr=False)
    _robot: Robot = field(init=False, repr=False)
    _culled: tuple | None = field(init=False, repr=False)
    _tables: _PointTables = field(init=False, repr=False)

    def __post_init__(self) -> None:
        check_ik_family(self.robot)
        if self.configuration == AUTO:
            configs = np.arange(8, dtype=np.int64)
        else:
            configs = np.array([configuration_index(self.configuration)], dtype=np.int64)
        if not self.max_step_deg > 0:
            raise InputError(f"max_step_deg must be > 0, got {self.max_step_deg}")
        if not (math.isfinite(self.torque) and abs(self.torque) <= TORQUE_LIMIT):
            raise InputError(
                f"torque must be a finite number within ±{TORQUE_LIMIT:g} N·m, got {self.torque}"
            )
        if self.objective not in OBJECTIVES:
            raise InputError(
                f"objective must be one of {', '.join(OBJECTIVES)}, got {self.objective!r}"
            )
        if self.min_frequency_margin_pct is not None:
            link_inertials(self.robot)  # the constraint needs every link's inertia
        tol = tuple(float(t) for t in self.tolerance)
        if len(tol) != 2 or not all(math.isfinite(t) and t >= 0.0 for t in tol):
            raise InputError(f"tolerance must be two numbers >= 0 (m, °), got {self.tolerance}")
        object.__setattr__(self, "tolerance", tol)
        if not (math.isfinite(self.reach_margin) and self.reach_margin >= 0.0):
            raise InputError(f"reach margin must be >= 0 m, got {self.reach_margin}")
        robot = with_reach_margin(self.robot, self.reach_margin, self.configuration)

        def pack(cell: Cell) -> layout.KernelInput:
            return layout.pack(
                robot,
                self.seam,
                self.force.tool_vector,
                cell,
                configs,
                math.radians(self.max_step_deg),
                self.torque,
                between=self.check_between,
            )

        object.__setattr__(self, "_robot", robot)
        object.__setattr__(self, "_input", pack(self.cell))
        object.__setattr__(self, "_culled", self._cull(pack))
        object.__setattr__(self, "_tables", _PointTables())

    def _cull(self, pack):
        """The kernel's input without the obstacles that nothing can touch at a placement
        whose translation lies within the bounds (widened by `CULL_PAD`), and the index of
        each obstacle it keeps among all (`cell.obstacles.obstacle_names` order); None
        where every obstacle may count (issue #28: 2,000 far boxes took 20 × the time)."""
        inp, cell = self._input, self.cell
        if not (cell.enabled and cell.obstacles):
            return None
        reach = -math.inf
        if inp.collide_on:
            reach = capsule_reach(inp.base, inp.origins, inp.tool, inp.caps)
            reach += cell.collision_margin
        radius = float(np.max(np.linalg.norm(self.seam.poses[:, :3, 3], axis=1), initial=0.0))
        if self.seam.fixture is not None:
            corner = np.max(np.abs(np.asarray(self.seam.fixture, dtype=float)), axis=0)
            radius = max(radius, float(np.linalg.norm(corner)))
        for o in cell.obstacles:  # a workpiece mesh moves with the placement, as the fixture
            if isinstance(o, MeshObstacle) and o.frame == "workpiece":
                T, v = o.pose, np.asarray(o.mesh().vertices, dtype=float)
                far = np.linalg.norm(v @ T[:3, :3].T + T[:3, 3], axis=1)
                radius = max(radius, float(far.max(initial=0.0)))
        lo, hi = self.bounds.lo[:3] - CULL_PAD, self.bounds.hi[:3] + CULL_PAD
        kept = reachable_obstacles(cell.obstacles, reach, lo, hi, radius)
        codes = TARGET_STRIDE * (FIRST_OBSTACLE + len(cell.obstacles))
        if len(kept) == len(cell.obstacles) or codes > np.iinfo(np.int16).max:
            return None  # (the kernel's int16 collision codes hold the full index)
        names = obstacle_names(cell.obstacles)
        index = np.array([names.index(n) for n in obstacle_names(kept)], dtype=np.int64)
        return pack(replace(cell, obstacles=kept)), index

    def _inside_cull(self, P: np.ndarray) -> bool:
        """Whether every placement of ``P (m, 6)`` lies where `_cull` holds."""
        lo, hi = self.bounds.lo[:3] - CULL_PAD, self.bounds.hi[:3] + CULL_PAD
        return bool(np.all((P[:, :3] >= lo) & (P[:, :3] <= hi)))

    @property
    def n_points(self) -> int:
        return self.seam.n

    @property
    def robust(self) -> bool:
        """Whether feasibility asks for the whole tolerance box (a tolerance above zero)."""
        return any(t > 0.0 for t in self.tolerance)

    @property
    def q3_bare(self) -> np.ndarray | None:
        """Joint 3's limits [rad] before the reach margin narrowed them (None without one):
        a joint-3 limit failure inside them is the reach margin's."""
        return None if self.reach_margin == 0.0 else np.asarray(self.robot.qlim[2], dtype=float)

    def nominal(self) -> Problem:
        """This problem without the tolerance: feasibility at the placement itself (margins
        kept)."""
        return replace(self, tolerance=(0.0, 0.0)) if self.robust else self

    @property
    def collision_checked(self) -> bool:
        """Whether the arm and tool are checked for collisions (`cell.collision`): the cell
        and its collision check on, and capsules in the robot file (``[collision]``)."""
        return bool(self._input.collide_on)

    def collision_record(self) -> dict:
        """``collision_checked`` and, where off, ``collision_checked_note``: for the JSON."""
        out = {"collision_checked": self.collision_checked}
        return out | (
            {"collision_checked_note": self.collision_note} if self.collision_note else {}
        )

    @property
    def collision_note(self) -> str | None:
        """Why the arm and tool are not checked for collisions (None where they are)."""
        if self.collision_checked:
            return None
        if not self.cell.enabled:
            return "no cell check: the arm and tool are not checked for collisions"
        if not self.cell.collision:
            return "collision check turned off: the arm and tool are not checked for collisions"
        return (
            f"robot {self.robot.name!r} has no collision geometry (no [collision] capsules in "
            "its robot file): the arm and tool are not checked against fixture, obstacles "
            "and floor"
        )

    def coarse(self, count: int) -> Problem:
        """The same problem on ``count`` of the seam's points (ends kept), for a first search.

        The largest joint step allowed between neighbouring points grows with the gap
        (capped at 120°), so smooth motions are not taken for jumps. The checks of a
        placement's neighbourhood are off — between the points (its bound from second
        differences means little at a coarse seam's gaps) and the tolerance box (feasibility
        at the placement itself, `nominal`) —: the full seam has them, and on the seams
        measured the search ends at the same optimum 1.5–2.4× sooner (docs/optimizers.md).
        Feasibility and S_P of the coarse problem only approximate the full one. A seam of
        ``count`` points or fewer is kept whole, with those checks off as well.
        """
        seam, step = self.seam, self.max_step_deg
        if count < seam.n:
            seam = seam.subsample(count)
            step = min(step * ((self.seam.n - 1) / (seam.n - 1)), 120.0)
        return replace(
            self, seam=seam, max_step_deg=step, check_between=False, tolerance=(0.0, 0.0)
        )

    def evaluate(
        self, P: np.ndarray, keep_points: bool = True, deflection: bool = True
    ) -> Evaluation:
        """Evaluate placements ``P : (m, 6)`` or ``(6,)`` [m, m, m, °, °, °].

        Without ``keep_points`` the per-point arrays of the result are None (the lean path
        of `fitness`); either way memory stays bounded (`CHUNK_BYTES`, `MAX_TABLE_BYTES`).
        Without ``deflection`` the kernel skips the deflection (docs/model.md §9): the
        deviation fields are NaN, everything else is the same to the bit.
        """
        return self._evaluate(P, keep_points, deflection, keep_points)

    def _evaluate(
        self, P: np.ndarray, keep_points: bool, deflection: bool, point_fields: bool
    ) -> Evaluation:
        """`evaluate`; with ``keep_points`` but not ``point_fields``, of the per-point
        fields only ``q`` (what the robust check reads: no copies of the others)."""
        P = np.ascontiguousarray(np.atleast_2d(np.asarray(P, dtype=float)))
        if P.ndim != 2 or P.shape[1] != 6:
            raise InputError(f"placements must have shape (m, 6), got {P.shape}")
        if not np.all(np.isfinite(P)):
            raise InputError("placements must be finite numbers")
        rows = self._rows(len(P), keep_points)
        # tables handed out are the caller's; others are lent (`_PointTables`)
        make = layout.allocate if point_fields else self._tables.allocate
        out = make(len(P), self.seam.n, rows)
        if point_fields and not deflection:
            out.deviation.fill(np.nan)  # the kernel leaves it unwritten; the lean path drops it
        freq = (np.zeros(len(P), np.int64), np.zeros(len(P)))
        self._kernel(P, out, keep_points, freq, deflection)
        cellv, n_fail = out.cell_violation, out.n_fail
        cell_bad = cellv > CELL_TOL
        feasible = (n_fail == 0) & ~cell_bad & (freq[0] == 0)
        violation = np.where(
            feasible,
            0.0,
            n_fail + out.excess + CELL_WEIGHT * np.where(cell_bad, cellv, 0.0) + freq[0] + freq[1],
        )
        points = dict.fromkeys(POINT_FIELDS)
        if keep_points and not point_fields:
            points["q"] = out.q
        elif keep_points:
            ind = {name: out.indices[..., k] for k, name in enumerate(layout.INDEX_ROWS)}
            points = {"q": out.q, "L_e": ind["L_e"], "L_a2": ind["L_a2"], "L_a3": ind["L_a3"]}
            points |= {"S": ind["S"], "reason": out.code, "reason_joint": out.joint}
            points |= {"reason_amount": out.amount}
            points |= {
                "deviation_mm": 1e3 * out.deviation[..., :3],
                "deviation_norm_mm": 1e3 * out.deviation[..., 3],
                "tilt_error_deg": np.rad2deg(out.deviation[..., 4]),
            }
        return Evaluation(
            S_P=out.S_P,
            feasible=feasible,
            ik_violations=n_fail - out.n_jump - out.n_collide,
            cell_violation=cellv,
            violation=violation,
            configuration=out.configuration,
            min_theta5_deg=np.rad2deg(out.min_theta5),
            jumps=out.n_jump,
            max_lateral_deviation_mm=1e3 * out.max_lateral,
            collisions=out.n_collide,
            **points,
            frequency_violations=None if self.min_frequency_margin_pct is None else freq[0],
        )

    def fitness(self, P: np.ndarray) -> np.ndarray:
        """Deb's scalar to minimise for placements ``P : (m, 6)`` under this problem's
        objective; see `Evaluation.objective_fitness`.

        Keeps no per-point arrays: memory is one chunk's, whatever the population."""
        if not self.robust:
            lean = self.evaluate(P, keep_points=False, deflection=self.objective == DEVIATION)
            return lean.objective_fitness(self.objective)
        return self._robust(np.atleast_2d(np.asarray(P, dtype=float)))[0]

    def robust_feasible(self, P: np.ndarray) -> np.ndarray:
        """``(m,)`` bool: feasible here and, by the search's check (`objective.robust`),
        over the whole tolerance box; the nominal feasibility where the tolerance is zero."""
        P = np.atleast_2d(np.asarray(P, dtype=float))
        if not self.robust:
            return self.evaluate(P, keep_points=False, deflection=False).feasible
        return self._robust(P)[1]

    @property
    def kernel_input(self) -> layout.KernelInput:
        """The kernel's input (all obstacles)."""
        return self._input

    @property
    def kernel_robot(self) -> Robot:
        """The robot the kernel sees: ``robot`` with joint 3 narrowed by the reach margin."""
        return self._robot

    def _robust(self, P: np.ndarray):
        """Deb's scalar and robust feasibility of ``P (m, 6)``: a placement feasible at itself
        but not over its tolerance box (`robust.robust_violation`) gets 1 + that violation.
        In blocks of placements whose per-point results fit a lent table (`_chunk`) and the
        table limit `MAX_TABLE_BYTES`."""
        f, ok = np.empty(len(P)), np.zeros(len(P), bool)
        n = self.seam.n
        block = min(self._chunk(lean=True), max(1, MAX_TABLE_BYTES // (n * POINT_BYTES)))
        for a in range(0, len(P), block):
            ev = self._evaluate(P[a : a + block], True, self.objective == DEVIATION, False)
            fb = ev.objective_fitness(self.objective)
            good = np.flatnonzero(ev.feasible)
            if good.size:
                sub = Evaluation(**{k: _take(getattr(ev, k), good) for k in _FIELDS})
                with kernel_threads(good.size * n):  # the thread rule for the box's check too
                    v = robust_violation(self, P[a + good], sub)
                fb[good] = np.where(v > 0.0, 1.0 + v, fb[good])
                ok[a + good] = v == 0.0
            f[a : a + len(fb)] = fb
        return f, ok

    def _chunk(self, lean: bool) -> int:
        """Placements per kernel call: per-point arrays under `CHUNK_BYTES` where the
        caller's table holds them all, under `REUSED_TABLE_BYTES` where one table is reused
        (``lean``: then it is lent, `_PointTables`, and no call faults in fresh pages)."""
        size = REUSED_TABLE_BYTES if lean else CHUNK_BYTES
        return max(1, size // (self.seam.n * POINT_BYTES))

    def _rows(self, m: int, keep_points: bool) -> int:
        """Placements the per-point arrays hold: all ``m``, or one chunk's worth (lean)."""
        n = self.seam.n
        if not keep_points:
            return min(m, self._chunk(lean=True))
        need = m * n * POINT_BYTES
        if need > MAX_TABLE_BYTES:
            raise InputError(
                f"{m} placements × {n} seam points need {need / 2**30:.1f} GiB of per-point "
                f"results (limit {MAX_TABLE_BYTES / 2**30:g} GiB)",
                "evaluate fewer placements at once, use Problem.fitness, or a coarser --spacing",
            )
        return m

    def _kernel(
        self, P, out: layout.KernelOutput, keep_points: bool, freq, deflection: bool = True
    ) -> None:
        """The compiled kernel over ``P`` in chunks of placements whose per-point arrays
        stay under `CHUNK_BYTES`; ``out`` holds per-point rows for all, or one chunk reused
        (`_chunk`). With a frequency margin, ``freq`` (count, shortfall) gets its violations."""
        m, n = len(P), self.seam.n
        chunk = self._chunk(lean=not keep_points)
        culled = self._culled if self._culled is not None and self._inside_cull(P) else None
        inp = self._input if culled is None else culled[0]
        if not deflection:
            inp = inp._replace(deflect=False)
        for a in range(0, m, chunk):
            b = min(m, a + chunk)
            rows = slice(a, b) if keep_points else slice(0, b - a)
            with kernel_threads((b - a) * n):  # the one thread rule (weldplace.threads)
                kernel.evaluate_batch(P[a:b], inp, layout.chunk(out, a, b, rows))
            if self.min_frequency_margin_pct is not None:  # resonance (issue #13)
                ok = (out.n_fail[a:b] == 0) & (out.cell_violation[a:b] <= CELL_TOL)
                freq[0][a:b], freq[1][a:b] = frequency_violation(
                    self.robot, out.q[rows], ok, self.spindle_rpm, self.min_frequency_margin_pct
                )
        if culled is not None and keep_points:  # collision targets: the kept → all obstacles
            target = out.joint // TARGET_STRIDE
            hit = (out.code == kernel.COLLISION) & (target >= FIRST_OBSTACLE)
            full = FIRST_OBSTACLE + culled[1][target[hit] - FIRST_OBSTACLE]
            out.joint[hit] = out.joint[hit] % TARGET_STRIDE + TARGET_STRIDE * full
