"""The neutral path every post writes: joint angles, external axes and the program's base
frame at every target, with the process moves around the weld (docs/export.md).

A `WeldPath` is built from a results folder (`from_folder`): a run or compensate folder's
nominal path (its placement evaluated again), the compensated commanded path of one that
has it (``compensated_points.csv``), or a positioner folder's coordinated weld (robot
joints and positioner axes of ``points.csv``). Cartesian targets are never read from a
file: they are the forward kinematics of the recorded joints in the program's base frame.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field

import numpy as np

from weldplace.cell.placement import placement_pose
from weldplace.errors import ExportError
from weldplace.export.arm import branch, branch_name
from weldplace.geometry import inv_pose
from weldplace.objective.part import PartProblem
from weldplace.objective.report import point_failures
from weldplace.positioner.kinematics import workpiece_poses
from weldplace.results import compensate as comp_files
from weldplace.robot.controller import model_angles
from weldplace.robot.model import Robot

APPROACH, PLUNGE, WELD, RETRACT = "approach", "plunge", "weld", "retract"
Q_COLUMNS = tuple(f"q{j}_deg" for j in range(1, 7))


@dataclass(frozen=True)
class Process:
    """The ``[process]`` values of a case [mm/s, mm, s, rpm]."""

    feed_rate_mm_s: float
    plunge_speed_mm_s: float
    plunge_depth_mm: float
    dwell_s: float
    approach_mm: float
    retract_mm: float
    spindle_rpm: float

    @classmethod
    def of(cls, spec) -> Process:
        return cls(**{k: float(getattr(spec, k)) for k in cls.__dataclass_fields__})


@dataclass(frozen=True)
class Coordination:
    """The positioner a coordinated program's base rides on (robot base frame, m, rad)."""

    name: str
    axis_names: tuple[str, ...]
    positioner: object  #: `positioner.model.Positioner`
    T_base: np.ndarray
    mount: np.ndarray


@dataclass(frozen=True)
class WeldPath:
    """Every target of one program, in order: approach (a joint move), the plunge into
    the first seam point, the weld along the seam, the retract; for a part (docs/
    multiseam.md) that block once per seam in weld order, the retract of one seam followed
    by the joint move to the next seam's approach.

    Attributes
    ----------
    q : (m, 6) [rad]
        Model joint angles at each target (`robot.controller` turns them into the
        controller's).
    ext : (m, k) [rad]
        Positioner axes at each target (k = 0 without a positioner).
    frame : (m, 4, 4) [m]
        The program's base frame (the workpiece frame) in the robot base frame at each
        target; fixed without a positioner, riding on its faceplate with one.
    base_data : (4, 4) [m]
        What the program declares as its base: the workpiece frame in the robot base
        frame, or (coordinated) the mount, in the positioner's faceplate frame.
    motion : per target, `APPROACH`, `PLUNGE`, `WELD` or `RETRACT`
    point : (m,) int
        The seam point (1-based) of a target; 0 for the approach and retract.
    seam : (m,) int
        The seam (1-based, weld order) a target belongs to (all 1 for one seam).
    labels : per seam, its label (one entry for one seam)
    moves : per joint move between seams, its clearances (`checks.move_clearances`; empty
        until checked)
    """

    name: str
    robot: Robot
    q: np.ndarray
    ext: np.ndarray
    frame: np.ndarray
    base_data: np.ndarray
    motion: tuple[str, ...]
    point: np.ndarray
    process: Process
    coordination: Coordination | None = None
    source: dict = field(default_factory=dict)
    seam: np.ndarray | None = None
    labels: tuple[str, ...] = ()
    #: per joint move between seams, its collision clearances (`checks.move_clearances`)
    moves: tuple[dict, ...] = ()

    def __post_init__(self) -> None:
        if self.seam is None:
            object.__setattr__(self, "seam", np.ones(len(self.q), dtype=int))

    @property
    def n_seams(self) -> int:
        return int(self.seam.max()) if len(self.seam) else 0

    def seam_targets(self, k: int) -> np.ndarray:
        """Indices of the targets of seam ``k`` (1-based), approach to retract."""
        return np.flatnonzero(self.seam == k)

    @property
    def targets(self) -> np.ndarray:
        """``(m, 4, 4)``: the TCP in the program's base frame, ``frame⁻¹ · fkine(q)`` [m]."""
        return inv_pose(self.frame) @ self.robot.fkine(self.q)

    def speed_mm_s(self, i: int) -> float | None:
        """The path speed of the move into target ``i`` [mm/s] (None: a joint move)."""
        m = self.motion[i]
        if m == APPROACH:
            return None
        return self.process.feed_rate_mm_s if m == WELD else self.process.plunge_speed_mm_s

    def seam_configuration(self, k: int) -> str:
        """The IK branch of seam ``k`` (1-based) at its first seam point."""
        return branch_name(int(branch(self.robot, self.q[self.seam_targets(k)[1]])))

    @property
    def configuration(self) -> str:
        """The IK branch of the weld; of a part, each seam's, comma-separated."""
        return ", ".join(self.seam_configuration(k) for k in range(1, self.n_seams + 1))

    def last_weld(self, i: int) -> bool:
        """Whether target ``i`` is the last seam point of its seam (the move into it ends
        exactly there: its zone is ``fine``)."""
        nxt = self.motion[i + 1] if i + 1 < len(self.motion) else None
        return self.motion[i] in (PLUNGE, WELD) and nxt not in (PLUNGE, WELD)

    def seam_note(self, i: int) -> str:
        """``seam 2 of 3: side`` at the approach of each seam of a part; else empty."""
        if self.n_seams < 2 or self.motion[i] != APPROACH:
            return ""
        k = int(self.seam[i])
        return f"seam {k} of {self.n_seams}: {self.labels[k - 1]}"


def _refuse(folder, what: str, hint: str = "") -> ExportError:
    hint = hint or "export a feasible result (weldplace evaluate says why each point fails)"
    return ExportError(f"{folder}: {what}", hint)


@dataclass(frozen=True)
class Segment:
    """One seam's weld: joints ``q (n, 6)`` [rad], positioner axes ``ext (n, k)`` [rad] and
    the program's base frame ``frame (n, 4, 4)`` at each of its points."""

    q: np.ndarray
    ext: np.ndarray
    frame: np.ndarray
    label: str
    seam: str


def weld_segments(res, compensated: bool):
    """``(segments, base_data, coordination, what)`` of a results folder
    (`weldplace.results.open`): one `Segment` per seam in weld order (one for a single
    seam), or an `ExportError` saying why the folder has no feasible path to export."""
    problem = res.problem
    part = isinstance(problem, PartProblem)
    problems = problem.problems if part else (problem,)
    labels = problem.labels if part else (problem.seam.name,)
    if res.kind == "positioner":
        if compensated:
            raise _refuse(
                res.folder,
                "--compensated: a positioner folder has no compensated "
                "path (compensate a static placement: weldplace compensate)",
            )
        coord = res.record.get("coordinated", {})
        if not isinstance(coord, dict) or coord.get("S_P") is None:
            raise _refuse(res.folder, "the coordinated weld has no feasible path to export")
        k = res.positioner.n_axes
        ext = np.radians(np.stack([res.cols[f"qp{j}_deg"] for j in range(1, k + 1)], axis=1))
        frame = workpiece_poses(res.positioner, res.T_base, res.mount, ext)
        co = Coordination(
            res.positioner.name, res.positioner.axis_names, res.positioner, res.T_base, res.mount
        )
        rows = _split(np.arange(len(res.q)), problems)
        segs = [
            Segment(res.q[r], ext[r], frame[r], lab, p.seam.name)
            for r, lab, p in zip(rows, labels, problems, strict=True)
        ]
        return segs, res.mount, co, "coordinated weld"
    if res.kind not in ("run", "compensate"):
        raise _refuse(
            res.folder,
            f"a {res.kind} folder holds no single path: export a run, "
            "compensate or positioner folder",
        )
    P = np.array(res.placement, dtype=float)
    T_w = placement_pose(P)
    if compensated:
        qs = _compensated_joints(res, problems, part)
        what = "compensated commanded path"
    else:
        qs = [_nominal_joints(res, p, P, k if part else None) for k, p in enumerate(problems, 1)]
        if res.kind == "run" and not res.record["feasible"]:
            raise _refuse(res.folder, "the placement has no feasible path to export")
        what = "nominal path"
    segs = [
        Segment(
            q, np.zeros((len(q), 0)), np.broadcast_to(T_w, (len(q), 4, 4)).copy(), lab, p.seam.name
        )
        for q, lab, p in zip(qs, labels, problems, strict=True)
    ]
    return segs, T_w, None, what


def _columns(path) -> list[str]:
    """The header of a CSV file (empty where it cannot be read: the reader then says why)."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            return next(csv.reader(fh), [])
    except (OSError, UnicodeDecodeError, csv.Error):
        return []


def _split(rows: np.ndarray, problems) -> list[np.ndarray]:
    """``rows`` cut into consecutive pieces of each problem's point count."""
    ends = np.cumsum([p.n_points for p in problems])
    return np.split(rows, ends[:-1])


def _nominal_joints(res, problem, P: np.ndarray, k: int | None) -> np.ndarray:
    """The joints of ``problem``'s seam at placement ``P``, or the refusal naming the first
    failing point (and, of a part, seam ``k``)."""
    ev = problem.evaluate(P[None])
    fails = [f for f in point_failures(problem, P, ev) if f is not None]
    if fails:
        where = f"seam {k}, " if k is not None else ""
        why = f": {where}point {fails[0]['point']}: {fails[0]['text']}"
        raise _refuse(res.folder, f"the placement has no feasible path to export{why}")
    return ev.q[0]


def _compensated_joints(res, problems, part: bool) -> list[np.ndarray]:
    """Per seam the commanded joints of ``compensated_points.csv`` (a part's: one row per
    point of every seam, its ``seam`` column 1-based), or the refusal saying what is missing."""
    total = sum(p.n_points for p in problems)
    doc = comp_files.load_compensation(res.folder)
    if doc is None:
        per = " per seam" if part else ""
        raise _refuse(
            res.folder,
            f"--compensated: the folder has no compensated path{per} ({comp_files.POINTS_FILE})",
            "run weldplace optimize --compensate or weldplace compensate",
        )
    if not doc["feasible"]:
        fails = doc.get("failures") or []
        first = fails[0].get("text", "") if fails and isinstance(fails[0], dict) else ""
        raise _refuse(
            res.folder,
            "the compensated path is not feasible"
            + (f": point {fails[0].get('point')}: {first}" if first else ""),
        )
    points = res.folder / comp_files.POINTS_FILE
    if part and "seam" not in _columns(points):
        raise _refuse(
            res.folder,
            f"--compensated: {comp_files.POINTS_FILE} holds one seam's path, not one per seam "
            f"of this part of {len(problems)} seams",
            "compensate the part's placement into the folder (every seam)",
        )
    comp_files.compensated_points(res.folder, doc, total)  # cross-checked against the record
    shown = comp_files.read_columns(points, Q_COLUMNS, total)
    q = model_angles(problems[0].robot, np.radians(shown))
    if not part:
        return [q]
    seam = comp_files.read_columns(points, ("seam",), total)[:, 0]
    out = []
    for k, p in enumerate(problems, start=1):
        rows = np.flatnonzero(seam == k)
        if len(rows) != p.n_points or (len(rows) and np.any(np.diff(rows) != 1)):
            raise _refuse(
                res.folder,
                f"--compensated: {comp_files.POINTS_FILE}: seam {k} has {len(rows)} "
                f"rows (not one block) for its {p.n_points} points",
                "rerun the compensation into the folder",
            )
        out.append(q[rows])
    return out


def _lifted(robot: Robot, T: np.ndarray, k: int, near: np.ndarray, what: str) -> np.ndarray:
    """Joints of branch ``k`` at TCP pose ``T`` (robot base), each joint the turn nearest
    ``near``; an `ExportError` naming ``what``, the joint and its value where the pose is
    out of reach or past a limit."""
    hint = (
        "shorten the approach or retract distance or the plunge depth ([process]), or "
        "optimise with a joint margin (--joint-margin) so the weld does not start at a limit"
    )
    sol = robot.ikine_a(T)
    q = sol.q[k]
    if not sol.reachable[k]:
        raise ExportError(f"the {what} is out of reach in {branch_name(k)}", hint)
    q = q + 2.0 * np.pi * np.round((near - q) / (2.0 * np.pi))
    lo, hi = robot.qlim[:, 0] - 1e-9, robot.qlim[:, 1] + 1e-9
    for j in np.flatnonzero((q < lo) | (q > hi)):
        end = robot.qlim[j, 0] if q[j] < lo[j] else robot.qlim[j, 1]
        raise ExportError(
            f"the {what} puts joint {j + 1} at {math.degrees(q[j]):.2f}°, past its "
            f"limit {math.degrees(end):.2f}° (in {branch_name(k)})",
            hint,
        )
    return q


def _lift(T: np.ndarray, mm: float) -> np.ndarray:
    """``T`` moved ``mm`` back along its own tool axis (z points into the workpiece)."""
    up = np.eye(4)
    up[2, 3] = -1e-3 * mm
    return T @ up


def from_folder(res, process: Process, name: str, compensated: bool = False) -> WeldPath:
    """The `WeldPath` of results folder ``res`` (`weldplace.results.open`): approach,
    plunge, weld, retract, with the ``process`` distances and speeds; of a part, that
    block per seam in weld order (the retract to the retract height, then the joint move
    to the next seam's approach, in that seam's configuration)."""
    segs, base_data, coord, what = weld_segments(res, compensated)
    robot = res.problem.robot
    part = len(segs) > 1
    blocks = [
        _seam_block(res, robot, s, process, k if part else None) for k, s in enumerate(segs, 1)
    ]
    n = [len(s.q) for s in segs]
    source = {
        "folder": str(res.folder),
        "kind": res.kind,
        "path": what,
        "seam": f"part of {len(segs)} seams" if part else segs[0].seam,
        "robot": robot.name,
        "points": sum(n),
    }
    if part:
        source["seams"] = [{"label": s.label, "seam": s.seam, "points": len(s.q)} for s in segs]
    return WeldPath(
        name=name,
        robot=robot,
        q=np.vstack([b["q"] for b in blocks]),
        ext=np.vstack([b["ext"] for b in blocks]),
        frame=np.concatenate([b["frame"] for b in blocks]),
        base_data=np.asarray(base_data, dtype=float),
        motion=tuple(m for b in blocks for m in b["motion"]),
        point=np.concatenate([b["point"] for b in blocks]),
        process=process,
        coordination=coord,
        source=source,
        seam=np.concatenate([np.full(len(b["q"]), k) for k, b in enumerate(blocks, 1)]),
        labels=tuple(s.label for s in segs),
    )


def _seam_block(res, robot: Robot, seg: Segment, process: Process, k: int | None) -> dict:
    """One seam's targets: approach (joint move), plunge, weld, retract; ``k`` the seam's
    number in a part (None: the only seam), named in a refusal."""
    q, ext, frame = seg.q, seg.ext, seg.frame
    of = "" if k is None else f" of seam {k}"
    k0, k1 = int(branch(robot, q[0])), int(branch(robot, q[-1]))
    if k0 < 0 or k1 < 0:
        raise _refuse(
            res.folder,
            f"the {'first' if k0 < 0 else 'last'} seam point{of} is at a "
            "singular pose: its configuration is undefined",
        )
    fk = robot.fkine(q[[0, -1]])
    up_a = process.plunge_depth_mm + process.approach_mm
    up_r = process.plunge_depth_mm + process.retract_mm
    try:
        qa = _lifted(
            robot,
            _lift(fk[0], up_a),
            k0,
            q[0],
            f"{APPROACH} point{of} ({up_a:g} mm above seam point 1 along the tool axis)",
        )
        qr = _lifted(
            robot,
            _lift(fk[1], up_r),
            k1,
            q[-1],
            f"{RETRACT} point{of} ({up_r:g} mm above seam point {len(q)})",
        )
    except ExportError as exc:
        raise ExportError(f"{res.folder}: {exc}", exc.hint) from None
    n = len(q)
    return {
        "q": np.vstack([qa, q, qr]),
        "ext": np.vstack([ext[:1], ext, ext[-1:]]),
        "frame": np.concatenate([frame[:1], frame, frame[-1:]]),
        "motion": (APPROACH, PLUNGE, *([WELD] * (n - 1)), RETRACT),
        "point": np.array([0, *range(1, n + 1), 0]),
    }


def degrees(x) -> float:
    return math.degrees(float(x))
