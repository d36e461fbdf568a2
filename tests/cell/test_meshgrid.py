"""Signed-distance grids of meshes (cell/meshbuild.py, cell/meshgrid.py) against trimesh's
exact distance."""

import math

import numpy as np
import pytest
import trimesh

from weldplace.cell import meshbuild, meshgrid
from weldplace.cell.meshbuild import load_mesh, mesh_grid
from weldplace.cell.meshgrid import (
    BASE,
    WORKPIECE,
    capsule_clearance,
    distances,
)
from weldplace.errors import InputError


@pytest.fixture(scope="module")
def part():
    """A thick ring (one closed body): flat faces, edges, curved outer and inner faces and a
    hole, so the distance field has ridges inside and outside."""
    mesh = trimesh.creation.annulus(r_min=0.04, r_max=0.12, height=0.08, sections=48)
    assert mesh.is_watertight
    return mesh


@pytest.fixture(scope="module")
def grid(part):
    return mesh_grid(part, 0.01, pad=0.08)


def exact(mesh, pts):
    return -trimesh.proximity.signed_distance(mesh, pts)  # trimesh: positive inside


def test_lookup_within_its_bound_of_the_exact_distance(part, grid):
    rng = np.random.default_rng(0)
    lo, hi = grid.origin, grid.origin + grid.h * (np.array(grid.values.shape) - 1)
    pts = rng.uniform(lo, hi, (3000, 3))
    ex = exact(part, pts)
    err = distances(grid, pts) - ex
    h = grid.h
    # never above the truth by more than the bound; below it by at most √3 h more (beyond
    # the exact band) and by no more than the bound near the surface
    assert err.max() <= grid.bound + 1e-12
    assert err.min() >= -grid.bound - math.sqrt(3) * h - 1e-12
    near = np.abs(ex) <= (meshbuild.BAND - math.sqrt(3)) * h
    assert near.sum() > 100
    assert np.abs(err[near]).max() <= grid.bound + 1e-12
    assert grid.bound == pytest.approx(0.5 * np.sqrt(3) * 0.01)
    # the bound is not loose by orders of magnitude: near edges the error is a fair share
    assert np.abs(err[near]).max() > 0.05 * grid.bound
    # at grid points near the surface the lookup is the exact value, sign included
    idx = np.argwhere(np.abs(grid.values) < 0.02)[::50]
    at = grid.origin + grid.h * idx
    np.testing.assert_allclose(distances(grid, at), exact(part, at), atol=1e-9)
    assert (distances(grid, at) < 0).any() and (distances(grid, at) > 0).any()


def test_outside_the_grid_a_lower_bound(part, grid):
    rng = np.random.default_rng(1)
    d = rng.normal(size=(200, 3))
    pts = d / np.linalg.norm(d, axis=1, keepdims=True) * rng.uniform(0.3, 2.0, (200, 1))
    got = distances(grid, pts)
    assert np.all(got <= exact(part, pts) + 1e-12) and np.all(got > 0)


def test_capsule_clearance_within_its_bound(part, grid):
    """Random capsules near the part: the clearance against the exact one (the least exact
    distance over 400 points of the segment, minus the radius)."""
    rng = np.random.default_rng(2)
    lo, hi = grid.origin, grid.origin + grid.h * (np.array(grid.values.shape) - 1)
    h, inside = grid.h, 0
    for _ in range(60):
        a = rng.uniform(-0.15, 0.15, 3) * [1, 1, 0.4]
        b = a + rng.normal(size=3) * [0.06, 0.06, 0.02]
        r = rng.uniform(0.005, 0.05)
        s = np.linspace(0.0, 1.0, 400)[:, None]
        true = exact(part, a + s * (b - a)).min() - r
        got = capsule_clearance(grid, a, b, r)
        assert got <= true + grid.capsule_bound + 1e-9  # never much more clearance than true
        if np.all((a >= lo) & (a <= hi) & (b >= lo) & (b <= hi)):
            inside += 1
            assert got >= true - grid.bound - math.sqrt(3) * h - 1e-9
            if true + r <= (meshbuild.BAND - math.sqrt(3)) * h:
                assert abs(got - true) <= grid.capsule_bound + 1e-9
        # with a best so far, only what is nearer is reported: nothing, well below the truth
        assert capsule_clearance(grid, a, b, r, best=got - 0.05) == pytest.approx(
            got - 0.05, abs=1e-12
        )
        assert capsule_clearance(grid, a, b, r, best=got + 0.01) <= got + grid.capsule_bound
    assert inside >= 10


def test_placed_meshes_against_trimesh(part, grid):
    """`mesh_clearance` with the mesh posed in the base or the workpiece frame (placed by a
    random rotation and translation) against trimesh on the mesh moved there."""
    rng = np.random.default_rng(3)

    def rot(v):
        k = v / np.linalg.norm(v)
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        t = np.linalg.norm(v)
        return np.eye(3) + math.sin(t) * K + (1 - math.cos(t)) * K @ K

    checked = 0
    for frame in (BASE, WORKPIECE):
        pose = np.eye(4)
        pose[:3, :3], pose[:3, 3] = rot(rng.normal(size=3)), rng.uniform(-0.5, 0.5, 3)
        v = np.asarray(part.vertices)
        rows, values, _ = meshgrid.pack_grids([(frame, pose, grid, v)])
        for _ in range(20):
            Rf, tf = rot(rng.normal(size=3)), rng.uniform(-1, 1, 3)
            T = pose if frame == BASE else np.block([[Rf, tf[:, None]], [0, 0, 0, 1]]) @ pose
            moved = part.copy()
            moved.apply_transform(T)
            centre = T[:3, 3] + rng.normal(size=3) * 0.06
            a, b = centre + rng.normal(size=3) * 0.05, centre + rng.normal(size=3) * 0.05
            r = rng.uniform(0.005, 0.03)
            s = np.linspace(0.0, 1.0, 300)[:, None]
            true = exact(moved, a + s * (b - a)).min() - r
            c, code = meshgrid.mesh_clearance(
                rows, values, Rf, tf, tuple(a), tuple(b), r, np.inf, -1, 3, 5
            )
            assert code == 3 + 8 * 5
            assert true - grid.bound - math.sqrt(3) * grid.h - 1e-9 <= c
            assert c <= true + grid.capsule_bound + 1e-9
            checked += 1
    assert checked == 40


def test_bad_meshes(tmp_path):
    with pytest.raises(InputError, match="no such mesh file"):
        load_mesh(tmp_path / "none.stl")
    (tmp_path / "junk.stl").write_bytes(b"solid x\nfacet nonsense\n")
    with pytest.raises(InputError, match=r"junk\.stl: (not a readable mesh|the mesh holds no)"):
        load_mesh(tmp_path / "junk.stl")
    open_mesh = trimesh.creation.box((1, 1, 1))
    open_mesh.update_faces(np.arange(len(open_mesh.faces)) > 0)
    open_mesh.export(tmp_path / "open.stl")
    with pytest.raises(InputError, match="not closed"):
        load_mesh(tmp_path / "open.stl")
    closed = trimesh.creation.box((1, 1, 1))
    closed.export(tmp_path / "box.stl")
    assert load_mesh(tmp_path / "box.stl").is_watertight
    assert load_mesh(tmp_path / "box.stl", 1e-3).extents == pytest.approx([1e-3] * 3)
    with pytest.raises(InputError, match="exceeds"):
        mesh_grid(closed, 1e-4)


def test_boxes_apart_only_where_no_point_of_one_box_is_in_the_other(part, grid):
    """The fixture-against-mesh skip (`meshgrid._boxes_apart`, separating face normals):
    where it says apart, no point of the fixture box lies in the mesh's bounding box (dense
    samples, both posed at random); where the two share a centre it never does."""
    rng = np.random.default_rng(11)
    said_apart = 0
    for _ in range(300):
        pose = np.eye(4)
        q = rng.normal(size=4)
        pose[:3, :3] = trimesh.transformations.quaternion_matrix(q / np.linalg.norm(q))[:3, :3]
        pose[:3, 3] = rng.uniform(-0.3, 0.3, 3)
        rows, _, _ = meshgrid.pack_grids([(BASE, pose, grid, np.zeros((0, 3)))])
        row = rows[0]
        q = rng.normal(size=4)
        Rf = trimesh.transformations.quaternion_matrix(q / np.linalg.norm(q))[:3, :3]
        half = tuple(rng.uniform(0.02, 0.2, 3))
        g = tuple(rng.uniform(-0.5, 0.5, 3))
        apart = meshgrid._boxes_apart(row, Rf, g, half, 1e-6)
        lo, hi = row[meshgrid.ROW_BOX : meshgrid.ROW_BOX + 3], row[meshgrid.ROW_BOX + 3 :][:3]
        u = rng.uniform(-1.0, 1.0, (4000, 3)) * np.array(half)
        pts = np.array(g) + u @ Rf.T  # points of the fixture box, base frame
        local = (pts - pose[:3, 3]) @ pose[:3, :3]  # in the mesh's frame
        inside = np.all((local >= lo) & (local <= hi), axis=1)
        if apart:
            said_apart += 1
            assert not inside.any()
        mc = tuple(pose[:3, :3] @ (0.5 * (lo + hi)) + pose[:3, 3])
        assert not meshgrid._boxes_apart(row, Rf, mc, half, 1e-6)
    assert 30 < said_apart < 290  # both verdicts among the cases
