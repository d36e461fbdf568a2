"""The `report.scene.Scene` of each results folder kind: a static placement (run,
study, pareto, compensate), a coordinated weld on a positioner (its points file checked
against forward kinematics) and a workspace map, alone or as a layer over another."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from weldplace import results
from weldplace.errors import WeldplaceError
from weldplace.objective.modes import path_modes, seam_modes
from weldplace.objective.part import PartProblem
from weldplace.objective.workspace import map_problem
from weldplace.plots.view3d import FACEPLATE, segment_mesh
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
from weldplace.results.map import RESULT_FILE as MAP_FILE
from weldplace.results.map import MapFolder, read_map
from weldplace.results.positioner import PositionerFolder
from weldplace.results.run import refuse_part
from weldplace.robot.ik import CONFIGURATIONS
from weldplace.robot.modes import HARMONICS, margin


def frequency_margin(problem, P=None, q=None, configuration: str = ""):
    """Margin [%] of the nearest mode to a spindle harmonic per seam point (docs/model.md §11), or
    None when the robot file has no inertias or the robot reaches no point; of a part,
    every seam's points one after another."""

    if not problem.robot.has_inertia:
        return None
    if isinstance(problem, PartProblem):  # every seam's, one after another (NaN: unknown)
        out = [frequency_margin(p, P) for p in problem.problems]
        if all(m is None for m in out):
            return None
        return np.concatenate(
            [np.full(p.n_points, np.nan) if m is None else m
             for m, p in zip(out, problem.problems, strict=True)]
        )  # fmt: skip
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


def positioner_scene(res: PositionerFolder) -> Scene:
    """The coordinated weld of a positioner folder (checked by `results.positioner`): the
    workpiece moves with the positioner from point to point."""
    problem, q, T_w = res.problem, res.q, res.T_w
    frames = with_workpiece(robot_frames(problem.robot, q), T_w)
    frames = np.concatenate([frames, (T_w @ np.linalg.inv(res.mount))[:, None]], axis=1)
    margin_pct = frequency_margin(problem, q=q, configuration=res.record["configuration"])
    points = coordinated_points(problem, q, res.cols["S"], res.cols["s_mm"], margin_pct)
    placed = np.einsum("nij,kj->nki", T_w[:, :3, :3], problem.seam.points) + T_w[:, None, :3, 3]
    bodies = robot_bodies(problem.robot)
    bodies += cell_bodies(problem.cell, extent_of(placed, frames[..., :3, 3]))
    bodies += positioner_bodies(res.T_base, res.positioner.frame0)
    fix = fixture_body(problem.seam)
    if fix is not None:
        bodies.append(fix)
    S = points["S"]
    start = int(np.nanargmin(S)) if np.isfinite(S).any() else 0
    notes = ["The positioner is drawn schematically: its axes and faceplate, not its body."]
    return Scene(
        res.title,
        frames,
        bodies,
        problem.seam.points.copy(),
        points,
        colourings(points),
        start,
        notes=notes,
    )


def scene_of(res) -> Scene:
    """The scene of a results folder (a path, or one `results.open` read): a run, study,
    compensate or pareto folder at its best or only placement, a positioner folder's
    coordinated weld, with the workspace map as a layer where the folder holds one
    (``map.json``), or a map folder alone."""
    if not hasattr(res, "kind"):
        res = results.open(res)
    if isinstance(res, MapFolder):
        return map_scene(res)
    if isinstance(res, PositionerFolder):
        refuse_part(res, "the 3D view of a positioner")
        scene = positioner_scene(res)
    else:
        P = res.placement
        scene = placement_scene(res.problem, P, res.title, frequency_margin(res.problem, P))
    if (res.folder / MAP_FILE).is_file():
        scene.layers.append(map_layer(read_map(res.folder / MAP_FILE)))
    return scene


def _bench_text(m) -> str:
    S = m.bench.get("S", {})
    vals = ", ".join(
        f"{f}: {'–' if S.get(f) is None else format(S[f], '.3f')}" for f in ("+x", "-x", "+y", "-y")
    )
    return f"the paper's bench, S {vals}"


def map_layer(m) -> Layer:
    """A workspace map (`objective.workspace.WorkspaceMap`, as `results.map.read_map`
    reads it) as a translucent layer."""
    axis = "z" if m.plane == "xy" else "y"
    label = f"S map: feed {m.feed}, tilt {m.tilt_deg:g}°, {axis} = {m.level:g} m"
    return Layer(m.plane, m.level, m.u, m.v, m.S, label, tuple(m.bench["tcp_m"]), _bench_text(m))


def map_scene(res: MapFolder) -> Scene:
    """A map folder alone: the robot at the map's stiffest cell (the map's feed and tilt,
    the configuration kept there) over the map drawn as a translucent layer."""
    m, spec = res.map, res.spec
    layer = map_layer(m)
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
