"""The workspace stability map (issue #14): S over a grid of TCP positions, one tool
orientation, before any optimisation.

Each grid cell is a placement ``(x, y, z, 0, 0, 0)`` of a one-point seam (the point at the
workpiece origin, normal +z so the tool axis points down, tangent the feed, the given
tilt, no fixture), evaluated in one batch by the compiled kernel — the trick the
positioner uses per seam point (`positioner.weld.Linkage.point_problems`). So IK, joint
limits, configuration, the cell (floor, keep-out, obstacles) and the arm/tool collision
check of a cell are exactly those of a placement. The reason codes are the `Failure`
codes of the placement landscape (`objective.landscape.failure_reasons`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from weldplace.cell.obstacles import obstacle_to_dict
from weldplace.errors import InputError
from weldplace.objective.codes import Failure
from weldplace.objective.landscape import failure_reasons
from weldplace.objective.problem import AUTO, Problem
from weldplace.objective.spec import ProblemSpec
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.robot.model import Robot, load_robot
from weldplace.seams.seam import Seam
from weldplace.stability.directions import BENCH_TCP, FEEDS, feed_directions
from weldplace.stability.indices import WeldForce

PLANES = ("xy", "xz")
#: reason code (`Failure`) → key, shared by map.json, map.csv, the figure and the command
REASONS = {int(code): code.key for code in Failure}
#: the longer names, for a legend
REASON_TEXT = {int(code): code.label for code in Failure}
OK_CODE = int(Failure.OK)
DEFAULT_GRID = 200
GRID_RANGE = (2, 1000)
#: the default xy plane's height and xz plane's y [m]: through the paper's bench
DEFAULT_LEVEL = {"xy": BENCH_TCP[2], "xz": BENCH_TCP[1]}
#: margin on the robot's reach for the default grid (relative)
REACH_MARGIN = 0.10
#: grid cells per kernel call (bounds the per-point arrays to a few MB)
CHUNK_CELLS = 65_536


@dataclass(frozen=True, eq=False)
class WorkspaceMap:
    """S over a grid of TCP positions in the robot base frame for one tool orientation.

    ``plane`` "xy" (``v`` is y, the plane at z = ``level``) or "xz" (``v`` is z, the plane
    at y = ``level``); ``u (nu,)`` x [m], ``v (nv,)`` [m]; ``S (nv, nu)`` (NaN where
    infeasible), ``reason (nv, nu)`` int8 codes of `REASONS`, ``configuration (nv, nu)``
    int8 index into `CONFIGURATIONS` of the configuration kept; ``bench`` the paper's
    four-direction bench (`bench_doc`); ``settings`` as map.json records them.
    """

    plane: str
    level: float
    feed: str
    tilt_deg: float
    u: np.ndarray
    v: np.ndarray
    S: np.ndarray
    reason: np.ndarray
    configuration: np.ndarray
    bench: dict
    settings: dict = field(default_factory=dict)

    @property
    def axes(self) -> tuple[str, str]:
        return ("x", "y") if self.plane == "xy" else ("x", "z")

    def tcp(self, i: int, j: int) -> np.ndarray:
        """TCP ``(3,)`` [m] of grid cell ``S[i, j]`` (row ``i`` of ``v``, column ``j`` of ``u``)."""
        u, v = float(self.u[j]), float(self.v[i])
        return np.array([u, v, self.level] if self.plane == "xy" else [u, self.level, v])

    def tcps(self) -> np.ndarray:
        """TCPs ``(nv, nu, 3)`` [m] of every grid cell."""
        U, V = np.meshgrid(self.u, self.v)
        L = np.full_like(U, self.level)
        return np.stack([U, V, L] if self.plane == "xy" else [U, L, V], axis=-1)

    def summary(self) -> dict:
        """Feasible fraction, the largest S and its TCP [m] (None where nothing is feasible)."""
        ok = np.isfinite(self.S)
        if not ok.any():
            return {"feasible_fraction": 0.0, "S_max": None, "S_max_tcp_m": None}
        i, j = np.unravel_index(np.nanargmax(self.S), self.S.shape)
        return {
            "feasible_fraction": float(ok.mean()),
            "S_max": float(self.S[i, j]),
            "S_max_tcp_m": self.tcp(i, j).tolist(),
        }


def point_seam(feed: str, tilt_deg: float) -> Seam:
    """One seam point at the workpiece origin, normal +z (tool axis down), tangent ``feed``."""
    if feed not in FEEDS:
        raise InputError(f"feed must be one of {', '.join(FEEDS)}, got {feed!r}")
    if not (math.isfinite(tilt_deg) and abs(tilt_deg) <= 45.0):
        raise InputError(f"tilt must be a finite number within ±45°, got {tilt_deg}")
    return Seam(
        f"workspace point, feed {feed}",
        [[0.0, 0.0, 0.0]],
        [[0.0, 0.0, 1.0]],
        [FEEDS[feed]],
        math.radians(tilt_deg),
    )


def map_problem(spec: ProblemSpec, feed: str, robot: Robot | None = None) -> Problem:
    """The one-point `Problem` of the map: ``spec``'s robot, force, torque, cell,
    configuration and joint-step rule (its seam and bounds do not enter)."""
    return Problem(
        robot=load_robot(spec.robot) if robot is None else robot,
        seam=point_seam(feed, spec.tilt_deg),
        force=WeldForce(spec.F_d, spec.F_r, spec.F_l),
        cell=spec.make_cell(),
        configuration=spec.configuration,
        max_step_deg=spec.max_step_deg,
        torque=spec.torque_Nm,
    )


def default_ranges(robot: Robot, plane: str, tilt_deg: float = 0.0) -> tuple[tuple, tuple]:
    """Grid ranges [m] that cover the robot's reach around joint 1's axis.

    Horizontal reach of the TCP: a1 + a2 + hypot(a3, d4) to the wrist centre, plus the
    flange and tool offsets the tilted tool axis turns sideways, plus `REACH_MARGIN`; the
    xz plane's z runs from the floor (0) to the shoulder height d1 plus that reach.
    """
    a, d = robot.a, robot.d
    tool = robot.tool[:3, 3]
    along = abs(d[5]) + abs(tool[2])  # along the tool axis, vertical at tilt 0
    reach = a[1] + a[2] + math.hypot(a[3], d[3]) + math.hypot(tool[0], tool[1])
    reach = (1.0 + REACH_MARGIN) * (reach + along * math.sin(math.radians(abs(tilt_deg))))
    x0, y0, z0 = robot.base[:3, 3]
    u = (x0 - reach, x0 + reach)
    if plane == "xy":
        return u, (y0 - reach, y0 + reach)
    return u, (0.0, z0 + d[0] + reach)


def _check_range(rng, name: str) -> tuple[float, float]:
    lo, hi = (float(x) for x in rng)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise InputError(f"{name} must be two finite numbers LO < HI [m], got [{lo}, {hi}]")
    if max(abs(lo), abs(hi)) > 1e3:
        raise InputError(f"{name} must lie within ±1000 m, got [{lo}, {hi}]")
    return lo, hi


def workspace_map(
    spec: ProblemSpec,
    *,
    plane: str = "xy",
    level: float | None = None,
    feed: str = "+x",
    u_range: tuple[float, float] | None = None,
    v_range: tuple[float, float] | None = None,
    n: int = DEFAULT_GRID,
    progress=None,
) -> WorkspaceMap:
    """S over an ``n × n`` grid of TCP positions on ``plane`` at ``level`` [m].

    ``spec`` gives robot, force, torque, tilt, cell and configuration ("auto": the best
    feasible of the 8 at each cell). ``u_range`` (x) and ``v_range`` (y for "xy", z for
    "xz") [m] default to `default_ranges`; ``level`` to `DEFAULT_LEVEL`. ``progress(done,
    total)`` is called after each batch of grid rows.
    """
    if plane not in PLANES:
        raise InputError(f"plane must be one of {', '.join(PLANES)}, got {plane!r}")
    if not (isinstance(n, int | np.integer) and GRID_RANGE[0] <= n <= GRID_RANGE[1]):
        raise InputError(f"grid must be an integer in [{GRID_RANGE[0]}, {GRID_RANGE[1]}], got {n}")
    level = DEFAULT_LEVEL[plane] if level is None else float(level)
    if not (math.isfinite(level) and abs(level) <= 1e3):
        raise InputError(f"plane level must be a finite number within ±1000 m, got {level}")
    robot = load_robot(spec.robot)
    problem = map_problem(spec, feed, robot)
    du, dv = default_ranges(robot, plane, spec.tilt_deg)
    u = np.linspace(*_check_range(u_range or du, "u range (x)"), n)
    v = np.linspace(*_check_range(v_range or dv, f"v range ({plane[1]})"), n)
    m = WorkspaceMap(
        plane=plane,
        level=level,
        feed=feed,
        tilt_deg=float(spec.tilt_deg),
        u=u,
        v=v,
        S=np.full((n, n), np.nan),
        reason=np.zeros((n, n), np.int8),
        configuration=np.zeros((n, n), np.int8),
        bench={},
        settings=_settings(spec, robot, plane, level, feed, n, u, v),
    )
    P = np.zeros((n * n, 6))
    P[:, :3] = m.tcps().reshape(-1, 3)
    S, reason, config = m.S.reshape(-1), m.reason.reshape(-1), m.configuration.reshape(-1)
    rows = max(1, CHUNK_CELLS // n)
    for r0 in range(0, n, rows):
        a, b = r0 * n, min(n, r0 + rows) * n
        ev = problem.evaluate(P[a:b])
        S[a:b] = np.where(ev.feasible, ev.S_P, np.nan)
        reason[a:b] = failure_reasons(ev)
        config[a:b] = ev.configuration
        if progress is not None:
            progress(b // n, n)
    m.bench.update(bench_doc(m, robot, problem.force, spec.configuration))
    return m


def bench_S(
    robot: Robot, force: WeldForce, tilt_deg: float, configuration: str
) -> dict[str, float | None]:
    """S at the paper's bench `BENCH_TCP` for the four feeds (`feed_directions`; robot only,
    no cell); None where out of reach or past a joint limit. "auto": the best of the 8."""
    names = CONFIGURATIONS if configuration == AUTO else (configuration,)
    out: dict[str, float | None] = dict.fromkeys(FEEDS)
    for name in names:
        try:
            results = feed_directions(robot, BENCH_TCP, math.radians(tilt_deg), force, name)
        except InputError:  # out of reach in this configuration
            continue
        for r in results:
            S = float(r.indices.S)
            if r.within_limits and (out[r.feed] is None or S > out[r.feed]):
                out[r.feed] = S
    return out


def bench_doc(m: WorkspaceMap, robot: Robot, force: WeldForce, configuration: str) -> dict:
    """The bench on the map: its TCP [m], S of the four feeds (`bench_S`) and ``on_plane``:
    the plane passes within half a grid step of it and it lies inside the grid."""
    half = 0.5 * min(m.u[1] - m.u[0], m.v[1] - m.v[0])
    normal, in_v = (2, 1) if m.plane == "xy" else (1, 2)
    inside = m.u[0] - half <= BENCH_TCP[0] <= m.u[-1] + half
    inside &= m.v[0] - half <= BENCH_TCP[in_v] <= m.v[-1] + half
    return {
        "tcp_m": list(BENCH_TCP),
        "S": bench_S(robot, force, m.tilt_deg, configuration),
        "on_plane": bool(abs(m.level - BENCH_TCP[normal]) < half and inside),
    }


def _settings(spec: ProblemSpec, robot: Robot, plane, level, feed, n, u, v) -> dict:
    return {
        "plane": plane,
        "level_m": level,
        "feed": feed,
        "tilt_deg": float(spec.tilt_deg),
        "n": int(n),
        "u_range_m": [float(u[0]), float(u[-1])],
        "v_range_m": [float(v[0]), float(v[-1])],
        "configuration": spec.configuration,
        "robot": spec.robot,
        "robot_name": robot.name,
        "force_N": [spec.F_d, spec.F_r, spec.F_l],
        "torque_Nm": spec.torque_Nm,
        "cell": {
            "cell": spec.cell,
            "keepout_radius": spec.keepout_radius,
            "keepout_height": spec.keepout_height,
            "obstacles": [obstacle_to_dict(o) for o in spec.obstacles],
            "collision": spec.collision,
            "collision_margin_mm": spec.collision_margin_mm,
        },
        "max_step_deg": spec.max_step_deg,
        "problem": spec.to_dict(),  # the whole case, so the map can be redrawn (view)
    }
