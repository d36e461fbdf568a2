"""Robust feasibility (issue #22): tolerance and margin fields, the stencil in the search,
the reach margin's band on joint 3 and the seeded sampling of the tolerance box."""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from weldplace.cli.main import cli
from weldplace.errors import InputError
from weldplace.objective import robust
from weldplace.objective.best_known import KNIFE_EDGE, best_known_table, case_problem
from weldplace.objective.problem import Problem
from weldplace.objective.robust import (
    ALLOWANCE_SCALE,
    RECOMMENDED_TOLERANCE,
    VERTICES,
    box_samples,
    half_widths,
    joint_allowance,
    joint_shortfall,
    sample_box,
    vertex_cell_violation,
    with_reach_margin,
)
from weldplace.objective.spec import FIELD, ProblemSpec
from weldplace.robot.kinematics import fkine_all
from weldplace.robot.model import Robot, load_robot
from weldplace.seams.builtin import curved_panel

#: the knife-edge optimum of curved-panel (docs/best-known.md), q2 at 89.99° of its 90°
KNIFE = np.array(best_known_table()["curved-panel"]["placement"])
TOL = (0.002, 0.2)


@pytest.fixture(scope="module")
def coarse_panel():
    """curved-panel at 20 mm: the knife-edge optimum is feasible there too."""
    return Problem(load_robot(), curved_panel(spacing=0.020))


def interior(problem):
    """A feasible placement drawn in the knife edge's box: on no constraint."""
    X = box_samples(KNIFE, TOL, 50, 9)
    return X[np.argmax(problem.evaluate(X).feasible)]


def test_defaults_are_robust_and_zero_is_the_bare_problem():
    # issue #22: the default search is robust, 2 mm / 0.2° (all six variables), 2° margin
    assert (ProblemSpec().tolerance_mm, ProblemSpec().tolerance_deg) == (2.0, 0.2)
    assert ProblemSpec().build().robust
    assert RECOMMENDED_TOLERANCE == (2.0, 0.2)
    assert not ProblemSpec(**KNIFE_EDGE).build().robust
    spec = ProblemSpec()
    assert (spec.joint_margin_deg, spec.reach_margin_mm, spec.collision_margin_mm) == (2, 0, 10)
    for attr, opt in (("tolerance_mm", "--tolerance-position"), ("reach_margin_mm",
                      "--reach-margin"), ("tolerance_deg", "--tolerance-angle")):  # fmt: skip
        assert FIELD[attr].option == opt
    p = spec.build()
    assert p.tolerance == TOL and p.robust
    assert not Problem(load_robot(), curved_panel()).robust  # the library's Problem: bare


def test_knife_edge_case_reproduces_the_stored_best_known():
    """Zero tolerance and margins give the old problem bit for bit: its fitness equals the
    bare `Problem`'s and the stored best S_P (found before issue #22) is reproduced."""
    knife = ProblemSpec(**KNIFE_EDGE).build()
    bare = Problem(load_robot(), curved_panel())
    X = KNIFE + np.random.default_rng(1).normal(0.0, 0.02, (64, 6))
    assert np.array_equal(knife.fitness(X), bare.fitness(X))
    ev = knife.evaluate(KNIFE)
    assert ev.feasible[0]
    assert ev.S_P[0] == pytest.approx(best_known_table()["curved-panel"]["S_P"], rel=1e-12)
    assert case_problem("curved-panel").tolerance == (0.0, 0.0)
    # the robust default rejects it: q2 is 0.01° from its limit, inside the 2° margin
    assert not ProblemSpec().build().robust_feasible(KNIFE)[0]


def test_joint_allowance_is_the_first_order_change_of_the_joints(coarse_panel):
    """The compiled allowance Σ_k |∂q_j/∂P_k| h_k agrees with central differences of the
    kernel's own joint angles over each placement variable (an independent path: IK)."""
    P = interior(coarse_panel)
    ev = coarse_panel.evaluate(P)
    allow = joint_allowance(coarse_panel.robot, P[None], ev.q, coarse_panel.seam.poses, TOL)
    h = np.array([0.002] * 3 + [0.2] * 3)
    fd = np.zeros_like(ev.q[0])
    for k in range(6):
        e = np.zeros(6)
        e[k] = 1e-3 * h[k]
        dq = (coarse_panel.evaluate(P + e).q[0] - coarse_panel.evaluate(P - e).q[0]) / 2e-3
        fd += np.abs(dq)
    assert np.allclose(allow[0], fd, rtol=1e-4, atol=1e-9)


def test_the_shortfall_is_the_allowance_against_the_limits():
    """`joint_shortfall` (pose by pose, compiled) against its formula on `joint_allowance`:
    placements around the knife edge, some of whose points run past a limit over the box
    (q2 at its 90°) and some not, a joint limit pulled in so that many points fail, and a
    singular pose (θ5 = 0: its allowance is infinite and counts 1e3 a joint)."""
    p = ProblemSpec(tolerance_mm=0.0, tolerance_deg=0.0, joint_margin_deg=0.0).build()
    X = KNIFE + np.random.default_rng(3).normal(0.0, [0.01] * 3 + [1.0] * 3, (40, 6))
    ev = p.evaluate(X)
    ok = ev.feasible
    X, q = X[ok], ev.q[ok]
    lo, hi = p.kernel_input.q_lo.copy(), p.kernel_input.q_hi.copy()
    q[0, 5, 4] = 0.0  # a wrist singularity at one point
    seen = set()
    for tol, pull in ((TOL, 0.0), ((0.01, 1.0), 0.0), (TOL, 0.3)):
        hi_j = hi.copy()
        hi_j[0] = min(hi[0], q[:, :, 0].max() + 0.01 - pull)
        allow = ALLOWANCE_SCALE * joint_allowance(p.kernel_robot, X, q, p.seam.poses, tol)
        short = allow - np.minimum(q - lo, hi_j - q)
        over = np.maximum(np.where(np.isfinite(short), short, 1e3), 0.0)
        points, excess = joint_shortfall(p.kernel_robot, X, q, p.seam.poses, tol, lo, hi_j)
        assert np.array_equal(points, (over > 0.0).any(axis=2).sum(axis=1))
        assert np.allclose(excess, over.sum(axis=(1, 2)), rtol=1e-13, atol=0.0)
        seen |= {int(k > 0) for k in points} | {2 * int(k > 10) for k in points}
    assert np.isinf(joint_allowance(p.kernel_robot, X[:1], q[:1], p.seam.poses, TOL)[0, 5, 3])
    assert seen == {0, 1, 2}  # placements with none, some and many points short


def test_the_wrist_blocks_solve_as_the_elimination():
    """The spherical wrist's two 3×3 solves (`robust._wrist_solve`, the search's path) give
    the allowance of the 6×6 Gauss-Jordan elimination (the general path, for robots whose
    wrist axes do not meet) to 1e-12 relative, around the knife edge and at random
    placements; both are infinite at a wrist singularity (θ5 = 0); a wrist offset
    (a4 ≠ 0) takes the general path."""
    p = ProblemSpec(tolerance_mm=0.0, tolerance_deg=0.0, joint_margin_deg=0.0).build()
    rng = np.random.default_rng(7)
    lo, hi = p.bounds.lo, p.bounds.hi
    X = np.vstack([
        KNIFE + rng.normal(0.0, [0.02] * 3 + [2.0] * 3, (60, 6)),
        lo + (hi - lo) * rng.random((400, 6)),
    ])  # fmt: skip
    ev = p.evaluate(X)
    ok = ~np.isnan(ev.q).any(axis=(1, 2))
    X, q = X[ok], ev.q[ok]
    assert len(X) > 20
    q[0, 3, 4] = 0.0
    r, zero = p.kernel_robot, np.zeros(6)
    assert robust.spherical_wrist(r)
    for tol in (TOL, (0.01, 1.0)):
        fast = robust._walk(r, X, q, p.seam.poses, tol, zero, zero, 1.0, True)[0]
        plain = robust._walk(r, X, q, p.seam.poses, tol, zero, zero, 1.0, True, general=True)[0]
        assert np.isinf(fast[0, 3]).all() and np.isinf(plain[0, 3]).all()
        fin = np.isfinite(plain)
        assert np.array_equal(fin, np.isfinite(fast)) and fin.mean() > 0.99
        assert np.allclose(fast[fin], plain[fin], rtol=1e-12, atol=0.0)
    a = np.array(r.a, float)
    a[4] = 0.01
    bent = Robot.from_mdh("bent", r.alpha, a, r.d, r.offset, r.stiffness, r.qlim, r.tool)
    assert not robust.spherical_wrist(bent)


def test_a_placement_is_feasible_only_over_its_box(coarse_panel):
    """The knife-edge optimum passes the bare check but its box does not (sampled: most of
    it fails), so the robust problem ranks it infeasible; a hair's tolerance leaves a
    feasible placement off the constraints feasible, at its nominal value."""
    robust = Problem(load_robot(), curved_panel(spacing=0.020), tolerance=TOL)
    assert coarse_panel.evaluate(KNIFE).feasible[0]
    assert robust.fitness(KNIFE)[0] > 1.0 and not robust.robust_feasible(KNIFE)[0]
    assert coarse_panel.fitness(KNIFE)[0] < 0.0
    tiny = Problem(load_robot(), curved_panel(spacing=0.020), tolerance=(1e-9, 1e-9))
    inner = interior(coarse_panel)
    assert tiny.fitness(inner)[0] == coarse_panel.fitness(inner)[0] < 0.0


def test_the_vertex_check_sees_the_keep_out():
    """A placement whose fixture clears the keep-out by 1 mm passes at itself and fails
    under a 2 mm tolerance (a vertex moves it 2 mm towards the axis)."""
    p = Problem(load_robot(), curved_panel(spacing=0.020))
    base = np.array([1.6, 0.0, 0.6, 0.0, 0.0, 0.0])
    near = 1.0 + 0.45 + 0.001  # keep-out radius + the fixture's half length + 1 mm
    P = base.copy()
    P[0] = near
    assert vertex_cell_violation(p.kernel_input, P[None], (0.0, 0.0))[0] == 0.0
    v = vertex_cell_violation(p.kernel_input, P[None], (0.002, 0.0))[0]
    assert v == pytest.approx(0.001, abs=1e-6)  # 2 mm in x less the 1 mm clearance


def test_the_vertex_check_is_the_kernels_cell_violation_at_the_64_vertices():
    """The vertex check skips seam points and a fixture that cannot come near the floor or
    keep-out within the box; its value must still be the kernel's own cell violation
    maximised over all 64 vertices, bit for bit: placements around the keep-out's edge and
    the floor, some clear, some breaking it at a vertex only, some at themselves."""
    p = Problem(load_robot(), curved_panel(spacing=0.020))
    rng = np.random.default_rng(5)
    P = np.column_stack([
        rng.uniform(1.44, 1.50, 60), np.zeros(60), rng.uniform(0.25, 0.6, 60),
        rng.uniform(-5, 5, 60), rng.uniform(-5, 5, 60), rng.uniform(-5, 5, 60),
    ])  # fmt: skip
    at_self = p.evaluate(P).cell_violation > 0.0
    for tol in ((0.002, 0.2), (0.010, 1.0)):
        got = vertex_cell_violation(p.kernel_input, P, tol)
        np.testing.assert_array_equal(got, _worst_vertex(p, P, tol))
        # clear over the whole box; broken at a vertex only; broken at the placement itself
        assert (got == 0.0).sum() >= 20 and ((got > 0.0) & ~at_self).sum() >= 3, tol
        assert at_self.sum() >= 10


def test_the_vertex_check_with_a_mesh_beside_the_fixture(tmp_path, monkeypatch):
    """A base mesh (a column as an STL) beside the fixture: placements whose fixture stays
    apart from it by more than it can move in the box skip the mesh's probe points at the
    vertices (`meshgrid.fixture_apart`); the value is still the kernel's own cell violation
    maximised over all 64 vertices, bit for bit, with the mesh clear, broken at a vertex
    only, and broken at the placement itself."""
    import trimesh

    from weldplace.cell.cell import Cell
    from weldplace.cell.meshes import MeshObstacle
    from weldplace.cell.meshgrid import fixture_apart
    from weldplace.objective.kernel import placement_rotation

    monkeypatch.setenv("WELDPLACE_CACHE_DIR", str(tmp_path / "cache"))
    trimesh.creation.box((0.2, 0.2, 0.8)).export(tmp_path / "column.stl")
    column = MeshObstacle("column", str(tmp_path / "column.stl"), xyz_mm=(1600.0, 450.0, 400.0),
                          unit="m", grid_mm=10.0)  # fmt: skip
    p = Problem(load_robot(), curved_panel(spacing=0.020), cell=Cell(obstacles=(column,)))
    inp = p.kernel_input
    rng = np.random.default_rng(7)
    m = 60  # the fixture's +y face at y + 0.45 m, the column's face at 0.35 m
    P = np.column_stack([
        rng.uniform(1.55, 1.65, m), rng.uniform(-0.35, -0.07, m), rng.uniform(0.3, 0.5, m),
        rng.uniform(-3, 3, m), rng.uniform(-3, 3, m), rng.uniform(-3, 3, m),
    ])  # fmt: skip
    at_self = p.evaluate(P).cell_violation > 0.0
    for tol in ((0.002, 0.2), (0.010, 1.0)):
        got = vertex_cell_violation(inp, P, tol)
        np.testing.assert_array_equal(got, _worst_vertex(p, P, tol))
        h = half_widths(tol)
        far = np.linalg.norm(_corners(inp.box), axis=1).max()
        move = np.linalg.norm(h[:3]) + math.radians(h[3:].sum()) * far + 1e-9
        apart = np.array([fixture_apart(inp.meshes, *placement_rotation(x), inp.box, move)
                          for x in P])  # fmt: skip
        assert apart.sum() >= 10 and (~apart).sum() >= 10, tol  # both paths taken
        assert np.all(got[apart & ~at_self] == 0.0)
        assert ((got > 0.0) & ~at_self).sum() >= 2, tol  # broken at a vertex only
    assert at_self.sum() >= 5


def _worst_vertex(p, P, tol) -> np.ndarray:
    """The plain reference of `vertex_cell_violation`: the kernel's own cell violation at
    each of the 64 vertices of each placement's tolerance box, the largest."""
    corners = (P[:, None, :] + half_widths(tol) * VERTICES).reshape(-1, 6)
    return p.evaluate(corners).cell_violation.reshape(len(P), 64).max(axis=1)


def _corners(box: np.ndarray) -> np.ndarray:
    """The 8 corners ``(8, 3)`` of ``box (2, 3)`` (lo, hi)."""
    return np.array([[box[c & 1, 0], box[(c >> 1) & 1, 1], box[(c >> 2) & 1, 2]] for c in range(8)])


def test_sample_box_counts_what_the_kernel_says(coarse_panel):
    robust = Problem(load_robot(), curved_panel(spacing=0.020), tolerance=TOL)
    box = sample_box(robust, KNIFE, n=300, seed=4)
    X = box_samples(KNIFE, TOL, 300, 4)
    assert np.all(np.abs(X - KNIFE) <= [0.002] * 3 + [0.2] * 3)
    ev = coarse_panel.evaluate(X)
    assert box["share_feasible"] == pytest.approx(ev.feasible.mean())
    assert 0.0 < box["share_feasible"] < 0.5  # the knife edge
    assert box["S_P"]["p5"] <= box["S_P"]["median"] <= box["S_P"]["p95"]
    assert box["S_P"]["p95"] <= ev.S_P[ev.feasible].max()
    assert box["mean_S"]["median"] == pytest.approx(box["S_P"]["median"] / robust.n_points)
    names = [b["constraint"] for b in box["binding"]]
    assert names[0] == "joint 2 limit"  # q2 at its 90° limit binds first (issue #22)
    shares = [b["share"] for b in box["binding"]]
    assert shares == sorted(shares, reverse=True)
    assert sample_box(robust, KNIFE, n=300, seed=4) == box  # seeded
    # a box too small to matter is feasible throughout
    tiny = Problem(load_robot(), curved_panel(spacing=0.020), tolerance=(1e-9, 1e-9))
    assert sample_box(tiny, interior(coarse_panel), n=50)["share_feasible"] == 1.0


def test_reach_margin_is_a_band_on_joint_3():
    """With a 50 mm reach margin joint 3 of fsw-heavy stops where the wrist centre is 50 mm
    inside the outer edge of its reach about joint 2 (measured by forward kinematics)."""
    robot = load_robot()
    narrowed = with_reach_margin(robot, 0.050, "front/up/noflip")
    lo, hi = narrowed.qlim[2]
    assert robot.qlim[2, 0] < lo < hi < robot.qlim[2, 1]  # both edges of the annulus bind
    a2, L3 = robot.a[2], math.hypot(robot.a[3], robot.d[3])
    for q3, want in ((hi, a2 + L3 - 0.050), (lo, abs(a2 - L3) + 0.050)):
        F = fkine_all(robot, np.array([0.0, 0.3, q3, 0.0, 0.4, 0.0]))
        reach = math.dist(F[1, :3, 3], F[3, :3, 3])  # joint 2 origin → wrist centre (frame 4)
        assert reach == pytest.approx(want, abs=1e-9)
    down = with_reach_margin(robot, 0.050, "front/down/noflip").qlim[2]
    assert down[1] <= lo  # the other elbow: the other side of the folded arm
    assert with_reach_margin(robot, 0.0, "auto") is robot
    with pytest.raises(InputError, match="named configuration"):
        with_reach_margin(robot, 0.01, "auto")
    # a reach margin the arm cannot give is one clear error
    with pytest.raises(InputError, match="leaves no reach"):
        with_reach_margin(robot, 5.0, "front/up/noflip")


def test_evaluate_tolerance_in_json_and_text():
    args = ["evaluate", "--seam", "straight", "--spacing", "50", "--placement"]
    args += ["1.3795", "0", "0.4548", "-4.20", "-35.36", "-16.91"]
    res = CliRunner().invoke(cli, [*args, "--tolerance", "--samples", "40", "--json"])
    assert res.exit_code == 0, res.output
    box = json.loads(res.stdout)["tolerance"]
    assert box["samples"] == 40 and box["tolerance_mm"] == 2.0 and box["tolerance_deg"] == 0.2
    p = ProblemSpec(seam="straight", spacing_mm=50, tolerance_mm=2.0, tolerance_deg=0.2).build()
    X = box_samples([1.3795, 0, 0.4548, -4.20, -35.36, -16.91], p.tolerance, 40, 0)
    assert box["share_feasible"] == pytest.approx(p.evaluate(X).feasible.mean())
    text = CliRunner().invoke(cli, [*args, "--tolerance", "--samples", "40"])
    assert text.exit_code == 0 and "tolerance  ±2 mm, ±0.2°" in text.output
    assert "tolerance" not in json.loads(CliRunner().invoke(cli, [*args, "--json"]).stdout)


def test_the_vertex_check_sees_base_meshes(tmp_path, monkeypatch):
    """A clamp 1 mm beyond the fixture's end, as an STL in the base frame: the placement is
    feasible at itself and without tolerance, and robust-infeasible under 2 mm (a vertex
    moves the fixture 2 mm into it: 1 mm deep, the clamp's vertices in the box, exact), as
    with the same clamp as a [[cell.box]]."""
    import trimesh

    from weldplace.cell.cell import Cell
    from weldplace.cell.meshes import MeshObstacle
    from weldplace.cell.obstacles import Box

    monkeypatch.setenv("WELDPLACE_CACHE_DIR", str(tmp_path / "cache"))
    P = np.array([1.6, 0.0, 0.3, 0.0, 0.0, 0.0])  # the fixture: x 1.15 … 2.05 m
    size, centre = np.array([0.1, 0.2, 0.15]), (2.05 + 0.001 + 0.05, 0.0, 0.425)
    trimesh.creation.box(size).export(tmp_path / "clamp.stl")
    clamps = {
        "mesh": MeshObstacle("clamp", str(tmp_path / "clamp.stl"), unit="m", grid_mm=10.0,
                             xyz_mm=tuple(1e3 * np.array(centre))),
        "box": Box("clamp", tuple(size), centre),
    }  # fmt: skip
    for kind, clamp in clamps.items():
        bare = Problem(load_robot(), curved_panel(spacing=0.020), cell=Cell(obstacles=(clamp,)))
        robust = Problem(load_robot(), curved_panel(spacing=0.020),
                         cell=Cell(obstacles=(clamp,)), tolerance=(0.002, 0.0))  # fmt: skip
        ev = bare.evaluate(P)
        assert ev.feasible[0] and ev.cell_violation[0] == 0.0, kind
        assert bare.robust_feasible(P)[0], kind
        assert not robust.robust_feasible(P)[0], kind
        assert robust.fitness(P)[0] > 0.0 > bare.fitness(P)[0], kind
        v = vertex_cell_violation(robust.kernel_input, P[None], robust.tolerance)[0]
        assert v == pytest.approx(0.001, abs=1e-9), kind  # 2 mm in x less the 1 mm gap


def test_the_vertex_check_with_a_mesh_over_the_seam(tmp_path, monkeypatch):
    """A base mesh (a 16 mm cube as an STL) just over a seam point: the seam points that
    stay apart from its box by more than they move in the tolerance box are not looked up
    in it at the vertices (`robust._near_meshes`); the value is still the kernel's own cell
    violation maximised over all 64 vertices, bit for bit, with both paths taken and the
    cube broken into at a vertex only."""
    import trimesh

    from weldplace.cell.cell import Cell
    from weldplace.cell.meshes import MeshObstacle
    from weldplace.objective.kernel import placement_rotation
    from weldplace.objective.robust import _near_meshes

    monkeypatch.setenv("WELDPLACE_CACHE_DIR", str(tmp_path / "cache"))
    seam = curved_panel(spacing=0.020)
    P0 = np.array([1.526, 0.0, 0.574, 6.07, -37.88, -23.06])
    R, t = placement_rotation(P0)
    i = seam.n // 2
    centre = R @ (seam.poses[i, :3, 3] - 0.015 * seam.poses[i, :3, 2]) + t  # 15 mm above it
    trimesh.creation.box((0.016, 0.016, 0.016)).export(tmp_path / "cube.stl")
    cube = MeshObstacle("cube", str(tmp_path / "cube.stl"), xyz_mm=tuple(1e3 * centre),
                        unit="m")  # fmt: skip
    p = Problem(load_robot(), seam, cell=Cell(obstacles=(cube,)))
    inp = p.kernel_input
    rng = np.random.default_rng(8)
    m = 80
    P = P0 + rng.uniform(-1.0, 1.0, (m, 6)) * [0.004, 0.004, 0.004, 0.3, 0.3, 0.3]
    at_self = p.evaluate(P).cell_violation > 0.0
    for tol in ((0.002, 0.2), (0.008, 0.5)):
        got = vertex_cell_violation(inp, P, tol)
        np.testing.assert_array_equal(got, _worst_vertex(p, P, tol))
        h = half_widths(tol)
        dp, rot = np.linalg.norm(h[:3]), math.radians(h[3:].sum())
        keep = np.zeros(seam.n, bool)
        kept = np.array([_near_meshes(*placement_rotation(x), inp.seam, inp.meshes, dp, rot, keep)
                         for x in P])  # fmt: skip
        assert kept.max() < seam.n / 4, tol  # most points are skipped
        assert (kept > 0).sum() >= 10, tol  # and some looked up
        assert ((got > 0.0) & ~at_self).sum() >= 10, tol  # broken at a vertex only
