"""The `report.scene.Scene` of each results folder kind: a static placement (run,
study, pareto, compensate), a coordinated weld on a positioner (its points file checked
against forward kinematics) and a workspace map, alone or as a layer over another."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from weldplace.cell.placement import check_placement, placement_pose
from weldplace.errors import InputError, StudyError, WeldplaceError
from weldplace.modes.frequencies import HARMONICS, margin
from weldplace.modes.seam import path_modes, seam_modes
from weldplace.objective.spec import ProblemSpec
from weldplace.objective.workspace import map_problem, read_map
from weldplace.plots.view3d import FACEPLATE, segment_mesh
from weldplace.positioner.export import PLACEMENT_COLUMNS
from weldplace.positioner.files import POINTS_FILE, RESULT_FILE, read_results
from weldplace.positioner.model import Positioner
from weldplace.report import folders as rep
from weldplace.report.deflection import compensation_title
from weldplace.report.positioner import problem_of
from weldplace.report.scene import (
    Body,
    Layer,
    Scene,
    cell_bodies,
    colourings,
    coordinated_points,
    extent_of,
    fixture_body,
    placement_scene,
    robot_bodies,
    robot_frames,
    with_workpiece,
)
from weldplace.robot.controller import model_angles
from weldplace.robot.ik import CONFIGURATIONS

#: a workspace map's file (`weldplace map --out`)
MAP_FILE = "map.json"


def frequency_margin(problem, P=None, q=None, configuration: str = ""):
    """Margin [%] of the nearest mode to a spindle harmonic per seam point (docs/model.md §11), or
    None when the robot file has no inertias or the robot reaches no point."""

    if not problem.robot.has_inertia:
        return None
    try:
        sm = seam_modes(problem, P) if q is None else path_modes(problem, q, True, configuration)
    except WeldplaceError:
        return None
    return margin(sm.f, problem.spindle_rpm, HARMONICS)[0]


def positioner_bodies(T_base: np.ndarray, frame0: np.ndarray) -> list[Body]:
    """A schematic positioner: a pedestal from the floor to its base, the first axis as
    a bar through the base and a faceplate disc on its last frame (its own geometry is
    not modelled, docs/model.md §10)."""
    out = []
    origin = T_base[:3, 3]
    if origin[2] > 0.15:
        v, f = segment_mesh(np.array([*origin[:2], 0.0]), origin - [0, 0, 0.1], 0.25)
        out.append(Body("positioner pedestal", -1, v, f, "#4c72b0", 1.0, "positioner"))
    A = T_base @ frame0
    e = A[:3, 2]
    v, f = segment_mesh(origin - 0.45 * e, origin + 0.45 * e, 0.09, caps=True)
    out.append(Body("positioner axis 1", -1, v, f, "#4c72b0", 1.0, "positioner"))
    v, f = segment_mesh(np.array([0.0, 0.0, -0.06]), np.zeros(3), 0.4)
    out.append(Body("positioner faceplate", FACEPLATE, v, f, "#4c72b0", 0.9, "positioner"))
    return out


#: the drawn TCP may lie this far from the seam point it welds [m] (the points file's
#: angles carry 9 significant digits)
TCP_TOL = 1e-4
_POS = "rerun the weldplace positioner command that wrote the folder"


def _pose_field(path: Path, doc: dict, key: str) -> np.ndarray:
    """A 4 × 4 pose of a results file, finite and rigid, or a `StudyError` naming it."""

    try:
        T = np.array(doc[key], dtype=float)
    except (KeyError, TypeError, ValueError) as exc:
        raise StudyError(f"{path}: damaged: {key}: {exc}", _POS) from None
    ok = T.shape == (4, 4) and np.isfinite(T).all()
    if ok:
        R = T[:3, :3]
        ok = np.allclose(R @ R.T, np.eye(3), atol=1e-6) and np.allclose(T[3], [0, 0, 0, 1])
    if not ok:
        raise StudyError(f"{path}: damaged: {key} is not a 4 × 4 rigid pose", _POS)
    return T


def positioner_scene(folder: Path) -> Scene:
    """The coordinated weld of a positioner results folder: the workpiece moves with the
    positioner from point to point."""

    doc, cols = read_results(folder)
    path = folder / RESULT_FILE
    problem = problem_of(path, doc)
    mount, T_base = _pose_field(path, doc, "mount"), _pose_field(path, doc, "T_base")
    if doc.get("configuration") not in CONFIGURATIONS:
        raise StudyError(f"{path}: damaged: configuration {doc.get('configuration')!r}", _POS)
    try:
        pos = Positioner.from_dict(doc["settings"]["positioner"])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise StudyError(f"{path}: damaged: settings.positioner: {exc}", _POS) from None
    points = folder / POINTS_FILE
    n = len(cols["S"])
    if n != problem.seam.n:
        raise StudyError(f"{points}: {n} rows for a seam of {problem.seam.n} points", _POS)
    shown = np.radians(np.stack([cols[f"q{j}_deg"] for j in range(1, 7)], axis=1))
    P = np.stack([cols[c] for c in PLACEMENT_COLUMNS], axis=1)
    P[:, :3] *= 1e-3
    for i in range(n):
        if not (np.isfinite(shown[i]).all() and np.isfinite(cols["S"][i])):
            raise StudyError(f"{points}: line {i + 2}: q1..q6 and S must be finite", _POS)
        try:
            check_placement(P[i], f"line {i + 2}: the workpiece placement")
        except InputError as exc:
            raise StudyError(f"{points}: {exc}", _POS) from None
    q = model_angles(problem.robot, shown)
    T_w = placement_pose(P)
    frames = with_workpiece(robot_frames(problem.robot, q), T_w)
    frames = np.concatenate([frames, (T_w @ np.linalg.inv(mount))[:, None]], axis=1)
    placed = np.einsum("nij,nj->ni", T_w[:, :3, :3], problem.seam.points) + T_w[:, :3, 3]
    off = np.linalg.norm(frames[:, 7, :3, 3] - placed, axis=1)
    if off.max() > TCP_TOL:  # the joints must put the tool on the placed seam point
        i = int(np.argmax(off))
        raise StudyError(
            f"{points}: line {i + 2}: q1..q6 put the tool {1e3 * off[i]:.1f} mm from seam "
            f"point {i + 1} as the workpiece placement of that line places it: the file was "
            "edited or belongs to another case",
            _POS,
        )
    margin_pct = frequency_margin(problem, q=q, configuration=doc["configuration"])
    points = coordinated_points(problem, q, cols["S"], cols["s_mm"], margin_pct)
    placed = np.einsum("nij,kj->nki", T_w[:, :3, :3], problem.seam.points) + T_w[:, None, :3, 3]
    bodies = robot_bodies(problem.robot)
    bodies += cell_bodies(problem.cell, extent_of(placed, frames[..., :3, 3]))
    bodies += positioner_bodies(T_base, pos.frame0)
    fix = fixture_body(problem.seam)
    if fix is not None:
        bodies.append(fix)
    S = points["S"]
    start = int(np.nanargmin(S)) if np.isfinite(S).any() else 0
    title = f"Coordinated weld of {problem.seam.name} on {doc['positioner']}"
    notes = ["The positioner is drawn schematically: its axes and faceplate, not its body."]
    return Scene(
        title,
        frames,
        bodies,
        problem.seam.points.copy(),
        points,
        colourings(points),
        start,
        notes=notes,
    )


def scene_of(folder: Path) -> Scene:
    """The scene of a results folder: a run, study, compensate, pareto or positioner
    folder (its best or only placement), with the workspace map as a layer where the
    folder holds one (``map.json``), or a map folder alone. Folder kinds are recognised
    as the report recognises them (`report.html.folder_kind`)."""

    folder = Path(folder)
    kind = rep.folder_kind(folder)
    if kind == "positioner":
        scene = positioner_scene(folder)
    elif kind == "study":
        problem, P, title = rep.study_best(folder)
        scene = placement_scene(problem, P, title, frequency_margin(problem, P))
    elif kind == "run":
        record = rep.load_record(folder / "result.json", ("problem", *rep.RUN_KEYS))
        _spec, problem = rep.record_problem(folder / "result.json", record)
        P = record["placement"]
        title = f"{problem.seam.name}: placement by {record['method']}, seed {record['seed']}"
        scene = placement_scene(problem, P, title, frequency_margin(problem, P))
    elif kind == "pareto":
        pdoc = rep.load_record(folder / rep.PARETO, ("problem", "front"), rep.PARETO_HINT)
        best = rep.pareto_best(folder / rep.PARETO, pdoc)
        _spec, problem = rep.record_problem(folder / rep.PARETO, pdoc, rep.PARETO_HINT)
        P = best["placement"]
        title = f"{problem.seam.name}: the most stable placement of the Pareto front"
        scene = placement_scene(problem, P, title, frequency_margin(problem, P))
    elif kind == "compensate":
        comp, problem_doc = compensation_title(folder)
        _spec, problem = rep.record_problem(folder / rep.COMPENSATION, {"problem": problem_doc})
        P = np.array(comp["placement"], dtype=float)
        title = f"{problem.seam.name}: compensated placement"
        scene = placement_scene(problem, P, title, frequency_margin(problem, P))
    elif kind == "map":
        return map_scene(folder)
    else:
        raise InputError(
            f"{folder}: no results to view: neither a run (result.json), study (study.json "
            "and stats.json), pareto (pareto.json), compensate (compensation.json), "
            f"positioner (positioner.json) nor map ({MAP_FILE}) folder"
        )
    if (folder / MAP_FILE).is_file():
        scene.layers.append(map_layer(folder / MAP_FILE))
    return scene


def _bench_text(m) -> str:
    S = m.bench.get("S", {})
    vals = ", ".join(
        f"{f}: {'–' if S.get(f) is None else format(S[f], '.3f')}" for f in ("+x", "-x", "+y", "-y")
    )
    return f"the paper's bench, S {vals}"


def map_layer(path: Path) -> Layer:
    """A map file (`objective.workspace.read_map`) as a translucent layer."""

    m = read_map(path)
    axis = "z" if m.plane == "xy" else "y"
    label = f"S map: feed {m.feed}, tilt {m.tilt_deg:g}°, {axis} = {m.level:g} m"
    return Layer(m.plane, m.level, m.u, m.v, m.S, label, tuple(m.bench["tcp_m"]), _bench_text(m))


def map_scene(folder: Path) -> Scene:
    """A map folder alone: the robot at the map's stiffest cell (the map's feed and tilt,
    the configuration kept there) over the map drawn as a translucent layer."""

    m = read_map(folder / MAP_FILE)
    if not isinstance(m.settings.get("problem"), dict):
        raise StudyError(
            f"{folder / MAP_FILE}: damaged map file: no settings.problem (the case)",
            "rerun weldplace map to write it again",
        )
    try:
        spec = ProblemSpec.from_dict(m.settings["problem"])
    except (KeyError, TypeError, ValueError) as exc:
        raise StudyError(
            f"{folder / MAP_FILE}: damaged map file: settings.problem: {exc}",
            "rerun weldplace map to write it again",
        ) from None
    layer = map_layer(folder / MAP_FILE)
    if np.isfinite(m.S).any():
        i, j = np.unravel_index(np.nanargmax(m.S), m.S.shape)
        spec = replace(spec, configuration=CONFIGURATIONS[int(m.configuration[i, j])])
        tcp = m.tcp(i, j)
        where = ", ".join(f"{1e3 * c:.0f}" for c in tcp)
        title = f"Workspace map, feed {m.feed}: the robot at the largest S, TCP ({where}) mm"
        note = (
            "The map's plane shows S for this tool orientation at every TCP; gaps are "
            "infeasible (out of reach, joint limit, cell or collision: see map.png)."
        )
    else:  # nothing to stand on: the robot at its bench, the map says why in map.png
        tcp = np.array(m.bench.get("tcp_m") or [0.0, -2.1, 0.7], dtype=float)
        title = f"Workspace map, feed {m.feed}: no feasible cell on this plane"
        note = "No cell of this map is feasible (see map.png for why); the robot is not drawn."
    problem = map_problem(spec, m.feed)
    scene = placement_scene(problem, [*tcp, 0.0, 0.0, 0.0], title)
    scene.layers.append(layer)
    scene.notes.append(note)
    return scene
