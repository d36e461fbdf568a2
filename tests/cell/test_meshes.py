"""Mesh obstacles (cell/meshes.py): the case file's [[cell.mesh]], and an STL box in the
kernel against the same [[cell.box]]."""

import json
import math
import re

import numpy as np
import pytest
import trimesh

from weldplace.case.file import Case, case_text, read_case
from weldplace.cell import meshes
from weldplace.cell.cell import Cell
from weldplace.cell.meshes import MeshObstacle
from weldplace.cell.obstacles import Box, obstacle_from_dict, obstacle_to_dict
from weldplace.errors import WeldplaceError
from weldplace.files import sha256_file
from weldplace.objective.problem import Problem
from weldplace.objective.report import point_failures
from weldplace.robot.model import load_robot
from weldplace.seams.builtin import curved_panel

CASE = """
[cell]
[[cell.mesh]]
name = "clamp-2"
file = "clamp.stl"
frame = "workpiece"
xyz_mm = [100.0, -50.0, 250.0]
rpy_deg = [0.0, 0.0, 30.0]
unit = "m"
grid_mm = 8.0
"""


@pytest.fixture(autouse=True)
def grid_cache(tmp_path, monkeypatch):
    """Grids kept on disk in the test's folder, not the user's cache."""
    monkeypatch.setenv("WELDPLACE_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "meshgrids"


@pytest.fixture
def stl(tmp_path):
    trimesh.creation.box((0.1, 0.2, 0.05)).export(tmp_path / "clamp.stl")
    return tmp_path / "clamp.stl"


def test_case_file_mesh_round_trip(tmp_path, stl):
    (tmp_path / "case.toml").write_text(CASE)
    spec = read_case(tmp_path / "case.toml").problem
    (o,) = spec.obstacles
    assert isinstance(o, MeshObstacle)
    assert o.file == str(stl.resolve())  # relative to the case file
    assert (o.frame, o.unit, o.grid_mm) == ("workpiece", "m", 8.0)
    assert o.pose[:3, 3] == pytest.approx([0.1, -0.05, 0.25])
    assert o.pose[:2, 0] == pytest.approx([math.cos(math.pi / 6), math.sin(math.pi / 6)])
    assert obstacle_from_dict(obstacle_to_dict(o)) == o
    text = case_text(Case(spec))
    assert "[[cell.mesh]]" in text
    (tmp_path / "again.toml").write_text(text)
    assert read_case(tmp_path / "again.toml").problem.obstacles == (o,)
    assert o.mesh().extents == pytest.approx([0.1, 0.2, 0.05])


def test_grids_are_kept_on_disk(stl, grid_cache):
    o = MeshObstacle("clamp", str(stl), unit="m", grid_mm=10.0)
    g = o.grid(0.05)
    (cached,) = grid_cache.glob("*.npz")
    meshes._grid.cache_clear()  # a new process: from the file
    again = o.grid(0.05)
    assert again is not g
    np.testing.assert_array_equal(again.values, g.values)
    assert (again.h, again.pad) == (g.h, g.pad)
    cached.write_bytes(b"broken")  # an unreadable file: built again
    meshes._grid.cache_clear()  # (the ray test's sign of points on the surface may differ)
    np.testing.assert_allclose(o.grid(0.05).values, g.values, rtol=0, atol=1e-8)


@pytest.mark.parametrize(
    "change, match",
    [
        (('file = "clamp.stl"', 'file = "none.stl"'), r"\[cell\.mesh 1\] file: no such mesh file"),
        (('unit = "m"', 'unit = "ft"'), r"\[cell\.mesh 1\].*unit must be one of mm, m, inch"),
        (('frame = "workpiece"', 'frame = "tool"'), r"\[cell\.mesh 1\].*frame must be one of"),
        (('grid_mm = 8.0', "grid_mm = 0.0"), r"\[cell\.mesh 1\].*grid_mm must be in"),
        (("xyz_mm = [100.0, -50.0, 250.0]", "xyz_mm = [1.0, 2.0]"), r"\[cell\.mesh 1\] xyz_mm"),
        (('name = "clamp-2"', 'nam = "clamp-2"'), r"\[cell\.mesh 1\] nam: unknown key"),
        (('file = "clamp.stl"', 'file = "open.stl"'),
         r"\[cell\.mesh 1\].*open\.stl: the mesh is not closed"),
        (('file = "clamp.stl"', 'file = "junk.stl"'),
         r"\[cell\.mesh 1\].*junk\.stl: (not a readable|the mesh holds no)"),
    ],
)  # fmt: skip
def test_bad_mesh_entries_get_one_line_naming_file_and_key(tmp_path, stl, change, match):
    open_mesh = trimesh.creation.box((1, 1, 1))
    open_mesh.update_faces(np.arange(len(open_mesh.faces)) > 0)
    open_mesh.export(tmp_path / "open.stl")
    (tmp_path / "junk.stl").write_bytes(b"solid x\nfacet nonsense\n")
    (tmp_path / "case.toml").write_text(CASE.replace(*change))
    with pytest.raises(WeldplaceError) as err:
        read_case(tmp_path / "case.toml")
    msg = str(err.value)
    assert re.search(match, msg) and "\n" not in msg, msg
    assert msg.startswith(str(tmp_path / "case.toml")), msg


def test_stl_box_is_the_box_obstacle(tmp_path):
    """A column as an STL box and as the same [[cell.box]] give the same feasibility and
    cell verdict on 200 random placements, and the same reason (code, link, target) at
    their seam points, wherever the box grown and shrunk by the mesh's error bound agree
    (where the truth lies within the bound of a decision, the mesh may decide either way);
    the collision reasons name the mesh, with clearances within the bound of the box's."""
    robot, seam = load_robot("fsw-heavy"), curved_panel()
    size, centre, h = np.array([0.3, 0.3, 1.2]), (1.6, 0.8, 0.6), 0.01
    trimesh.creation.box(size).export(tmp_path / "column.stl")
    mesh = MeshObstacle(
        "column", str(tmp_path / "column.stl"), xyz_mm=tuple(1e3 * np.array(centre)), unit="m",
        grid_mm=1e3 * h,
    )  # fmt: skip
    d = 1.5 * math.sqrt(3) * h  # the grid's error, either way (cell/meshgrid.py)

    def problem(o):
        return Problem(robot, seam, cell=Cell(obstacles=(o,)))

    rng = np.random.default_rng(0)
    m = 200
    P = np.column_stack(
        [rng.uniform(1.0, 2.4, m), rng.uniform(-0.3, 1.0, m), rng.uniform(0.0, 1.0, m),
         rng.uniform(-180, 180, m), rng.uniform(-30, 30, m), rng.uniform(-30, 30, m)]
    )  # fmt: skip
    ev = {
        "box": problem(Box("column", tuple(size), centre)).evaluate(P),
        "grown": problem(Box("column", tuple(size + 2 * d), centre)).evaluate(P),
        "shrunk": problem(Box("column", tuple(size - 2 * d), centre)).evaluate(P),
        "mesh": problem(mesh).evaluate(P),
    }

    b, e, g, s = ev["box"], ev["mesh"], ev["grown"], ev["shrunk"]
    # placements: feasibility and the cell verdict where grown and shrunk agree
    bad = {k: x.cell_violation > 1e-9 for k, x in ev.items()}
    clear = (g.feasible == s.feasible) & (bad["grown"] == bad["shrunk"])
    assert clear.sum() >= 150 and 0 < b.feasible[clear].sum() < clear.sum()
    np.testing.assert_array_equal(e.feasible[clear], b.feasible[clear])
    np.testing.assert_array_equal(bad["mesh"][clear], bad["box"][clear])
    # points: the reason (code, link, target) where grown and shrunk give the same
    same = (g.reason == s.reason) & (g.reason_joint == s.reason_joint)
    np.testing.assert_array_equal(e.reason[same], b.reason[same])
    np.testing.assert_array_equal(e.reason_joint[same], b.reason_joint[same])
    hits = (b.reason == 4) & (b.reason_joint // 8 == 2) & same
    assert hits.any(axis=1).sum() >= 10  # collisions with the column are tested
    assert np.abs(e.reason_amount[hits] - b.reason_amount[hits]).max() <= d + 1e-9
    k = int(np.flatnonzero(hits.any(axis=1))[0])
    texts = [f["text"] for f in point_failures(problem(mesh), P[k], e, k) if f]
    assert any("with obstacle 'column'" in t for t in texts)


def test_meshes_are_drawn(tmp_path, stl):
    """The 3D view's bodies and the cell figure hold the meshes: a base mesh placed in the
    base frame, a workpiece mesh moving with the workpiece (placed by the placement)."""
    from weldplace.objective.report import obstacle_shapes
    from weldplace.plots.placement import cell_figure
    from weldplace.plots.view3d import WORKPIECE
    from weldplace.report.scene import cell_bodies

    base = MeshObstacle("cabinet", str(stl), unit="m", xyz_mm=(1000.0, 0.0, 500.0))
    held = MeshObstacle("clamp", str(stl), frame="workpiece", unit="m")
    bodies = {b.name: b for b in cell_bodies(Cell(obstacles=(base, held)), np.eye(2))}
    assert bodies["obstacle cabinet"].frame == -1 and bodies["obstacle clamp"].frame == WORKPIECE
    v = bodies["obstacle cabinet"].verts
    assert v.mean(axis=0) == pytest.approx([1.0, 0.0, 0.5])
    assert len(bodies["obstacle clamp"].faces) == 12
    problem = Problem(load_robot("fsw-heavy"), curved_panel(), cell=Cell(obstacles=(base, held)))
    P = np.array([1.5, 0.0, 0.2, 90.0, 0.0, 0.0])
    shapes = {name: geo for kind, name, geo in obstacle_shapes(problem, P) if kind == "mesh"}
    assert shapes["clamp"][0].mean(axis=0) == pytest.approx([1.5, 0.0, 0.2])
    assert [n for _, n, _ in obstacle_shapes(problem)] == ["cabinet"]  # no placement given
    geo = np.zeros((2, 3))
    fig = cell_figure([geo], geo, None, 1.0, 1.5, obstacles=obstacle_shapes(problem, P))
    assert any("clamp" in t.get_text() for t in fig.axes[0].get_legend().get_texts())


def test_grid_spacing_and_its_refusal(tmp_path):
    """Without grid_mm a large mesh gets the default spacing made coarser so that its grid
    stays within the point budget; a grid too fine is refused naming the mesh and file."""
    trimesh.creation.box((0.6, 0.6, 1.8)).export(tmp_path / "cabinet.stl")
    big = MeshObstacle("cabinet", str(tmp_path / "cabinet.stl"), unit="m")
    h = big.spacing(0.46)
    n = math.prod(math.ceil(s / h) + 1 for s in (1.52, 1.52, 2.72))
    assert 5e-3 < h and n <= meshes.AUTO_GRID_POINTS
    assert math.prod(math.ceil(s / (h - 5e-4)) + 1 for s in (1.52, 1.52, 2.72)) > n
    assert MeshObstacle("c", str(tmp_path / "cabinet.stl"), unit="mm").spacing(0.46) == 5e-3
    fine = MeshObstacle("cabinet", str(tmp_path / "cabinet.stl"), unit="m", grid_mm=0.5)
    with pytest.raises(WeldplaceError, match=r"mesh 'cabinet' \(.*cabinet\.stl\): .*exceeds") as e:
        fine.grid(0.46)
    assert "grid_mm" in e.value.hint


def test_a_run_whose_mesh_changed_is_refused(tmp_path):
    """The results record names each mesh file with its SHA-256 (`ProblemSpec.inputs`): a
    command reading the folder refuses it in one line naming the file once the STL has
    changed, and reads it again once it is back."""
    from click.testing import CliRunner

    from tests.helpers import assert_clean_error
    from weldplace.cli.main import cli

    def invoke(*args):
        return CliRunner().invoke(cli, [str(a) for a in args])

    stl = tmp_path / "cabinet.stl"
    trimesh.creation.box((0.2, 0.2, 0.2)).export(stl)
    (tmp_path / "case.toml").write_text(
        '[cell]\n[[cell.mesh]]\nname = "cabinet"\nfile = "cabinet.stl"\nunit = "m"\n'
        "xyz_mm = [-2000.0, -2000.0, 100.0]\ngrid_mm = 25.0\n"
    )
    run = tmp_path / "run"
    res = invoke("optimize", "--case", tmp_path / "case.toml", "--spacing", "40",
                 "--budget", "200", "--out", run, "--json")  # fmt: skip
    assert res.exit_code == 0, res.output
    rec = json.loads((run / "result.json").read_text())["inputs"]["mesh cabinet"]
    assert rec == {"path": str(stl.resolve()), "sha256": sha256_file(stl)}
    assert invoke("view", run, "--json").exit_code == 0
    saved = stl.read_bytes()
    trimesh.creation.box((0.2, 0.2, 0.3)).export(stl)
    line = assert_clean_error(invoke("view", run, "--json"))
    assert f"the mesh cabinet file {stl.resolve()} has changed since the result was" in line
    stl.write_bytes(saved)
    res = invoke("view", run, "--json")
    assert res.exit_code == 0, res.output


def _fixture_as_mesh(tmp_path):
    """curved-panel's fixture box as a workpiece-frame STL (grid spacing ``h`` [m]), and a
    base box and a cylinder beside it: ``(robot, seam, lo, hi, h, mesh, others)``."""
    from weldplace.cell.obstacles import Cylinder

    robot, seam = load_robot("fsw-heavy"), curved_panel(spacing=0.05)
    lo, hi = np.asarray(seam.fixture, dtype=float)
    h = 0.02
    trimesh.creation.box(hi - lo).export(tmp_path / "fixture.stl")
    mesh = MeshObstacle("fixture", str(tmp_path / "fixture.stl"), frame="workpiece", unit="m",
                        xyz_mm=tuple(500.0 * (lo + hi)), grid_mm=1e3 * h)  # fmt: skip
    others = (Box("cabinet", (0.3, 0.3, 0.6), (2.3, 0.55, 0.3)),
              Cylinder("column", 0.2, 1.0, (1.3, -0.75)))  # fmt: skip
    return robot, seam, lo, hi, h, mesh, others


def test_workpiece_mesh_is_the_fixture_box_in_the_cell(tmp_path):
    """A workpiece-frame STL box where the seam's fixture box is (and no fixture box) breaks
    the floor, the keep-out and base boxes and cylinders as the fixture box does: the same
    depths where they are exact (floor) or sampled on its edges, and the same cell verdict
    on random placements wherever the fixture box grown and shrunk by the sampling's error
    agree (`cell.meshcell`)."""
    from weldplace.seams.seam import Seam
    from weldplace.tolerances import CELL_TOL

    robot, seam, lo, hi, h, mesh, others = _fixture_as_mesh(tmp_path)
    bare = Seam(seam.name, seam.points, seam.normals, seam.tangents, seam.tilt, None)
    d = 1.5 * math.sqrt(3) * h  # the sampling's and the grid's error, either way

    def cell(P, fixture=None, grow=0.0):
        s = bare if fixture is None else Seam(seam.name, seam.points, seam.normals,
                                              seam.tangents, seam.tilt, fixture)  # fmt: skip
        obstacles = others if fixture is not None else (*others, mesh)
        if grow:
            s = Seam(s.name, s.points, s.normals, s.tangents, s.tilt, [lo - grow, hi + grow])
        p = Problem(robot, s, cell=Cell(obstacles=obstacles, collision=False))
        return p.evaluate(np.atleast_2d(P))

    box = np.stack([lo, hi])
    for P, depth, tol in (
        ([1.6, 0.0, -0.01, 0.0, 0.0, 0.0], 0.01, 1e-6),  # 10 mm below the floor (STL:
        # float32 vertices)
        ([1.445, 0.0, 0.3, 0.0, 0.0, 0.0], 0.005, 1e-4),  # 5 mm into the keep-out
        ([1.9, 0.0, 0.2, 0.0, 0.0, 0.0], 0.05, 1e-6),  # 50 mm into the cabinet
        ([1.6, -0.15, 0.2, 0.0, 0.0, 0.0], 0.05, 1e-3),  # 50 mm into the column
    ):
        e, b = cell(P), cell(P, box)
        assert b.cell_violation[0] == pytest.approx(depth, abs=1e-9), P
        assert e.cell_violation[0] == pytest.approx(depth, abs=tol), P
        assert not e.feasible[0]
    rng = np.random.default_rng(1)
    m = 300
    P = np.column_stack(
        [rng.uniform(1.2, 2.4, m), rng.uniform(-0.3, 0.3, m), rng.uniform(0.1, 0.8, m),
         rng.uniform(-180, 180, m), rng.uniform(-20, 20, m), rng.uniform(-20, 20, m)]
    )  # fmt: skip
    bad = {k: ev.cell_violation > CELL_TOL for k, ev in (
        ("mesh", cell(P)), ("box", cell(P, box)), ("grown", cell(P, box, d)),
        ("shrunk", cell(P, box, -d)))}  # fmt: skip
    clear = bad["grown"] == bad["shrunk"]
    assert clear.sum() >= 150 and 30 < bad["box"][clear].sum() < clear.sum() - 30
    np.testing.assert_array_equal(bad["mesh"][clear], bad["box"][clear])


def test_workpiece_mesh_cell_against_the_plain_reference(tmp_path):
    """The kernel's workpiece-mesh cell check against the plain reference
    (`objective.reference.cell_violation_reference`, trimesh's exact distances at 2 mm
    samples): the true depths below the floor, in the keep-out, a base box and a cylinder,
    and the same verdict on random placements wherever the fixture box grown and shrunk by
    the sampling's error agree."""
    from weldplace.objective.reference import cell_violation_reference
    from weldplace.seams.seam import Seam
    from weldplace.tolerances import CELL_TOL

    robot, seam, lo, hi, h, mesh, others = _fixture_as_mesh(tmp_path)
    bare = Seam(seam.name, seam.points, seam.normals, seam.tangents, seam.tilt, None)
    p = Problem(robot, bare, cell=Cell(obstacles=(*others, mesh), collision=False))
    for P, depth in (
        ([1.6, 0.0, -0.01, 0.0, 0.0, 0.0], 0.01),  # below the floor
        ([1.445, 0.0, 0.3, 0.0, 0.0, 0.0], 0.005),  # into the keep-out
        ([1.9, 0.0, 0.2, 0.0, 0.0, 0.0], 0.05),  # into the cabinet
        ([1.6, -0.15, 0.2, 0.0, 0.0, 0.0], 0.05),  # into the column
    ):
        ref = cell_violation_reference(p, np.array(P))
        assert ref == pytest.approx(depth, abs=2e-3), P
        assert p.evaluate(np.array(P)).cell_violation[0] == pytest.approx(ref, abs=2e-3), P
    d = 1.5 * math.sqrt(3) * h
    rng = np.random.default_rng(2)
    m = 40
    P = np.column_stack(
        [rng.uniform(1.2, 2.4, m), rng.uniform(-0.3, 0.3, m), rng.uniform(0.1, 0.8, m),
         rng.uniform(-180, 180, m), rng.uniform(-20, 20, m), rng.uniform(-20, 20, m)]
    )  # fmt: skip

    def boxed(grow):
        s = Seam(seam.name, seam.points, seam.normals, seam.tangents, seam.tilt,
                 [lo - grow, hi + grow])  # fmt: skip
        return Problem(robot, s, cell=Cell(obstacles=others, collision=False)).evaluate(P)

    clear = (boxed(d).cell_violation > CELL_TOL) == (boxed(-d).cell_violation > CELL_TOL)
    kernel = p.evaluate(P).cell_violation > CELL_TOL
    ref = np.array([cell_violation_reference(p, x) > CELL_TOL for x in P])
    assert clear.sum() >= 20 and 3 < ref[clear].sum() < clear.sum() - 3
    np.testing.assert_array_equal(kernel[clear], ref[clear])


def test_obstacles_a_workpiece_mesh_reaches_are_not_culled(tmp_path):
    """A workpiece bar reaching 2.6 m from the workpiece origin, far beyond the fixture box,
    meets a column that the fixture could never reach within the bounds: the column stays
    in the cell check (`Problem` culling counts the mesh), and the bar crossing its axis
    intrudes by the column's radius."""
    from weldplace.cell.obstacles import Cylinder

    trimesh.creation.box((0.1, 2.5, 0.1)).export(tmp_path / "bar.stl")
    bar = MeshObstacle("bar", str(tmp_path / "bar.stl"), frame="workpiece", unit="m",
                       xyz_mm=(0.0, 1350.0, 0.0), grid_mm=20.0)  # fmt: skip
    column = Cylinder("column", 0.2, 1.0, (1.5, 2.5))
    p = Problem(load_robot("fsw-heavy"), curved_panel(spacing=0.05),
                cell=Cell(obstacles=(bar, column), collision=False))  # fmt: skip
    ev = p.evaluate(np.array([[1.5, 0.0, 0.3, 0.0, 0.0, 0.0], [1.5, 0.0, 0.3, -90.0, 0.0, 0.0]]))
    assert ev.cell_violation[0] == pytest.approx(0.2, abs=1e-6)  # the bar on the axis
    assert ev.cell_violation[1] == 0.0  # turned along +x: clear of column and keep-out
