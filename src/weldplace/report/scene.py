"""What the interactive cell view draws (`plots.view3d`), gathered from a results folder.

A `Scene` holds, per seam point, the poses of every moving frame (the robot's joint
frames and TCP, the workpiece and, for a coordinated weld, the positioner's faceplate),
the bodies attached to those frames as meshes in frame coordinates, the static cell
(floor, keep-out cylinder, obstacles) and the per-point numbers a hover shows. Drawing
then only transforms meshes: the page moves the robot along the seam in the browser
(`report/view.js`) from these frames, without recomputing anything.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from weldplace.cell.meshes import MeshObstacle
from weldplace.cell.obstacles import Box
from weldplace.cell.placement import placement_pose
from weldplace.objective.part import PartProblem
from weldplace.objective.report import point_rows
from weldplace.plots.view3d import WORKPIECE, box_mesh, lathe_mesh, segment_mesh, transform
from weldplace.robot.capsules import TOOL_FRAME
from weldplace.robot.controller import controller_angles
from weldplace.stability.deflection import pose_deflection
from weldplace.stability.indices import pose_indices

#: radius of the link skeleton drawn between joint origins [m]
SKELETON_RADIUS = 0.035
ROBOT_COLOUR = "#e8850c"
SKELETON_COLOUR = "#555555"


@dataclass(frozen=True)
class Body:
    """A mesh fixed in frame ``frame`` (an index into `Scene.frames`, −1: the base frame,
    static): vertices ``verts (V, 3)`` [m] in that frame, triangles ``faces (F, 3)``."""

    name: str
    frame: int
    verts: np.ndarray
    faces: np.ndarray
    colour: str
    opacity: float = 1.0
    group: str = ""


@dataclass(frozen=True)
class Layer:
    """A workspace stability map (`objective.workspace.WorkspaceMap`) shown as a
    translucent plane, and the paper's bench on it."""

    plane: str
    level: float
    u: np.ndarray
    v: np.ndarray
    S: np.ndarray
    label: str
    bench_tcp: tuple | None = None
    bench_text: str = ""


@dataclass
class Scene:
    """Everything `plots.view3d.view_figure` draws; ``n`` seam points (n ≥ 1)."""

    title: str
    #: (n, F, 4, 4) poses of the moving frames per seam point [m]; NaN where the robot
    #: cannot reach the point
    frames: np.ndarray
    bodies: list[Body]
    #: (n, 3) seam points in the workpiece frame [m] (empty: no seam, a map alone)
    seam: np.ndarray
    #: per point: ``s_mm``, ``S``, ``L_e``, ``L_a2``, ``L_a3``, ``dev_lateral_mm``,
    #: ``dev_norm_mm``, ``margin_pct`` (each (n,), NaN where unknown), ``q_deg (n, 6)``
    #: as the controller shows them, ``reason`` (n,) text ("" where the point is fine)
    points: dict
    #: key → (label, values (n,), higher is better); the first colours the seam at start
    colourings: dict
    start: int = 0
    layers: list[Layer] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    #: static frames drawn as axis triads: ``(label, T (4, 4) in the robot base frame [m])``
    #: (an exported program's base and tool, `report.programs`)
    triads: list = field(default_factory=list)
    #: the seams of a part in weld order, ``(label, first point, points)`` each, the
    #: points of all of them one after another (empty: one seam; issue #26)
    seams: list = field(default_factory=list)

    @property
    def n(self) -> int:
        return len(self.frames)

    @property
    def tcp(self) -> np.ndarray:
        """(n, 3) the seam point under the tool at each slider position [m]."""
        W = self.frames[:, WORKPIECE]
        return np.einsum("nij,nj->ni", W[:, :3, :3], self.seam) + W[:, :3, 3]


def robot_bodies(robot) -> list[Body]:
    """The arm as solids: the robot file's collision capsules (orange) and a thin
    skeleton from each joint origin to the next (grey), each in its link frame.

    In the MDH convention the next joint's origin is fixed in the previous frame, so the
    skeleton needs no joint angles; it is read from the pose at q = 0.
    """
    F = np.concatenate([robot.base[None], robot.fkine_all(np.zeros(6))])
    out = []
    for i in range(7):
        rel = np.linalg.solve(F[i], F[i + 1])[:3, 3]
        if np.linalg.norm(rel) > 1e-6:
            v, f = segment_mesh(np.zeros(3), rel, SKELETON_RADIUS)
            out.append(Body(f"link {i}", i, v, f, SKELETON_COLOUR, 1.0, "robot"))
    if robot.capsules is None:  # the legend must not promise collision capsules
        return [replace(b, group="skeleton") for b in out]
    for row in robot.capsules:
        frame = int(row[0])
        name = "spindle housing" if frame == TOOL_FRAME else f"link {frame}"
        v, f = segment_mesh(row[1:4], row[4:7], row[7], caps=True)
        colour = "#9aa0a6" if frame == TOOL_FRAME else ROBOT_COLOUR
        out.append(Body(name, frame, v, f, colour, 1.0, "robot"))
    return out


def cell_bodies(cell, extent: np.ndarray) -> list[Body]:
    """Floor (a square under ``extent (2, 2)`` x/y [m]), keep-out cylinder, obstacles (mesh
    obstacles as their triangles; those in the workpiece frame move with it)."""

    (x0, y0), (x1, y1) = extent
    floor = np.array([[x, y, z] for z in (-0.002, 0.0) for y in (y0, y1) for x in (x0, x1)])
    v, f = box_mesh(floor)
    out = [Body("floor", -1, v, f, "#c8c8c8", 0.35, "cell")]
    if not cell.enabled:
        return out
    if cell.keepout_radius > 0 and cell.keepout_height > 0:
        r = cell.keepout_radius
        v, f = lathe_mesh([(0.0, r), (cell.keepout_height, r)], np.zeros(3), np.array([0, 0, 1.0]))
        out.append(Body("keep-out cylinder", -1, v, f, "#d62728", 0.12, "cell"))
    for o in cell.obstacles:
        if isinstance(o, Box):
            c, s = np.cos(np.radians(o.yaw)), np.sin(np.radians(o.yaw))
            h = 0.5 * np.array(o.size)
            local = np.array([[(-h[a], h[a])[(k >> a) & 1] for a in range(3)] for k in range(8)])
            R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
            v, f = box_mesh(local @ R.T + np.array(o.centre))
        elif isinstance(o, MeshObstacle):  # in its frame: a workpiece mesh moves with it
            mesh = o.mesh()
            v = transform(o.pose, np.asarray(mesh.vertices))
            frame, group = (-1, "cell") if o.frame == "base" else (WORKPIECE, "workpiece")
            f = np.asarray(mesh.faces)
            out.append(Body(f"obstacle {o.name}", frame, v, f, "#7b4fa0", 0.45, group))
            continue
        else:
            a = np.array([*o.centre, o.base_z])
            profile = [(0.0, 0.0), (0.0, o.radius), (o.height, o.radius), (o.height, 0.0)]
            v, f = lathe_mesh(profile, a, np.array([0, 0, 1.0]))
        out.append(Body(f"obstacle {o.name}", -1, v, f, "#7b4fa0", 0.45, "cell"))
    return out


def fixture_body(seam) -> Body | None:
    """The seam's fixture box in the workpiece frame, or None."""
    if seam.fixture is None:
        return None
    lo, hi = seam.fixture
    corners = np.array([[(lo, hi)[(c >> a) & 1][a] for a in range(3)] for c in range(8)])
    v, f = box_mesh(corners)
    return Body("fixture", WORKPIECE, v, f, "#8c564b", 0.35, "workpiece")


def robot_frames(robot, q: np.ndarray) -> np.ndarray:
    """``(n, 8, 4, 4)``: robot base, joint frames 1–6 and TCP for joint angles ``q (n, 6)``
    [rad] (NaN rows stay NaN)."""
    F = robot.fkine_all(np.nan_to_num(q))
    F[~np.isfinite(q).all(axis=1)] = np.nan
    base = np.broadcast_to(robot.base, (len(q), 1, 4, 4))
    return np.concatenate([base, F], axis=1)


def with_workpiece(frames: np.ndarray, T_w: np.ndarray) -> np.ndarray:
    """Append the workpiece pose ``T_w (4, 4)`` or ``(n, 4, 4)`` to every point's frames."""
    T_w = np.broadcast_to(T_w, (len(frames), 4, 4))
    return np.concatenate([frames, T_w[:, None]], axis=1)


def extent_of(*points: np.ndarray, margin: float = 0.5) -> np.ndarray:
    """x/y bounds ``(2, 2)`` [m] of the given point sets and the robot base, plus ``margin``."""
    allp = np.vstack([np.zeros((1, 3)), *(p.reshape(-1, 3) for p in points)])
    allp = allp[np.isfinite(allp).all(axis=1)]
    return np.stack([allp[:, :2].min(axis=0) - margin, allp[:, :2].max(axis=0) + margin])


def colourings(points: dict) -> dict:
    """The seam colourings the points have: S always, |lateral deviation| and the
    frequency margin where known."""
    out = {"S": ("S = L_e / (1 + L_a)", points["S"], True)}
    lat = np.abs(points["dev_lateral_mm"])
    if np.isfinite(lat).any():
        out["deviation"] = ("|lateral deviation| [mm]", lat, False)
    if np.isfinite(points["margin_pct"]).any():
        out["margin"] = ("frequency margin [%]", points["margin_pct"], True)
    return out


def placement_scene(problem, P, title: str, margin_pct=None) -> Scene:
    """The scene of one static placement ``P (6,)`` [m, °] of ``problem``; the slider
    starts at the weakest point. ``margin_pct (n,)``: frequency margins where known.

    Of a part (`PartProblem`) the points of every seam one after another in weld order,
    each seam's robot in its own configuration; `Scene.seams` says where each begins."""

    P = np.asarray(P, dtype=float)
    part = isinstance(problem, PartProblem)
    problems = problem.problems if part else (problem,)
    T_w = placement_pose(P)
    frames, rows, seams = [], [], []
    for label, p in zip(problem.labels if part else ("",), problems, strict=True):
        ev = p.evaluate(P)
        q = np.where(np.isfinite(ev.q[0]).all(axis=1, keepdims=True), ev.q[0], np.nan)
        frames.append(with_workpiece(robot_frames(p.robot, q), T_w))
        seams.append((label, len(rows), p.n_points))
        rows += point_rows(p, P, ev)
    frames = np.concatenate(frames)
    seam = np.concatenate([p.seam.points for p in problems])
    points = rows_to_points(rows, problem.robot, margin_pct)
    bodies = robot_bodies(problem.robot)
    placed = seam @ T_w[:3, :3].T + T_w[:3, 3]
    bodies += cell_bodies(problem.cell, extent_of(placed, frames[..., :3, 3]))
    fixtures = []
    for p in problems:  # the seams of a part share their fixture: drawn once
        fix = fixture_body(p.seam)
        if fix is not None and not any(np.array_equal(fix.verts, f.verts) for f in fixtures):
            fixtures.append(fix)
    bodies += fixtures
    S = points["S"]
    start = int(np.nanargmin(S)) if np.isfinite(S).any() else 0
    scene = Scene(title, frames, bodies, seam, points, colourings(points), start)
    if part:
        scene.seams = seams
        names = ", ".join(f"{k} {label}" for k, (label, _s, _n) in enumerate(seams, start=1))
        scene.notes.append(
            f"A part of {len(seams)} seams: the slider walks them in weld order ({names}), "
            "the robot in each seam's own configuration; the moves between seams are not drawn."
        )
    return scene


def rows_to_points(rows: list[dict], robot, margin_pct=None) -> dict:
    """`Scene.points` from `objective.report.point_rows` rows (None → NaN)."""

    def col(key):
        return np.array([np.nan if r.get(key) is None else r[key] for r in rows], dtype=float)

    n = len(rows)
    return {
        "s_mm": col("s_mm"),
        "S": col("S"),
        "L_e": col("L_e_N_per_um"),
        "L_a2": col("L_a2_m"),
        "L_a3": col("L_a3_m"),
        "dev_lateral_mm": col("dev_lateral_mm"),
        "dev_norm_mm": col("dev_norm_mm"),
        "margin_pct": np.full(n, np.nan) if margin_pct is None else np.asarray(margin_pct, float),
        "q_deg": np.stack([col(f"q{j}_deg") for j in range(1, 7)], axis=1),
        "reason": [r.get("reason", "") for r in rows],
    }


def coordinated_points(problem, q: np.ndarray, S: np.ndarray, s_mm: np.ndarray, margin_pct):
    """`Scene.points` of a coordinated weld: S from the points file, the indices and the
    deviation of its joint angles ``q (n, 6)`` [rad] recomputed (they are pure functions
    of the pose)."""

    ok = np.isfinite(q).all(axis=1)
    qz = np.nan_to_num(q)
    ind = pose_indices(problem.robot, qz, problem.force)
    dev = pose_deflection(problem.robot, qz, problem.force, problem.torque)

    def masked(a):
        return np.where(ok, a, np.nan)

    n = len(q)
    return {
        "s_mm": s_mm,
        "S": S,
        "L_e": masked(ind.L_e),
        "L_a2": masked(ind.L_a2),
        "L_a3": masked(ind.L_a3),
        "dev_lateral_mm": masked(1e3 * dev.tool[:, 1]),
        "dev_norm_mm": masked(1e3 * dev.norm),
        "margin_pct": np.full(n, np.nan) if margin_pct is None else np.asarray(margin_pct, float),
        "q_deg": np.where(ok[:, None], np.degrees(controller_angles(problem.robot, qz)), np.nan),
        "reason": ["" if k else "not welded" for k in ok],
    }
