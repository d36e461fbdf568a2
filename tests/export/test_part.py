"""One program for a whole part (docs/multiseam.md, docs/export.md §Parts): the seams in
weld order, each approach → plunge → weld → retract, a joint move between seams; read back
by the parsers of `tests.export.parsers` and checked against the seams themselves: the
forward kinematics of every written joint vector is the seam's pose placed by the run's
placement (or that pose moved back along the tool axis for the approach and retract)."""

from __future__ import annotations

import csv
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from tests.export.test_roundtrip import ANG_TOL_DEG, POS_TOL_MM, angle_deg, decoded
from tests.helpers import assert_clean_error
from weldplace import results
from weldplace.cell.placement import placement_pose
from weldplace.cli.main import cli
from weldplace.export.arm import branch
from weldplace.geometry import inv_pose
from weldplace.robot.controller import model_angles

from .parsers import parse

POSTS = ("kuka-krl", "abb-rapid", "fanuc-tp")
PANEL3 = Path(__file__).parents[2] / "benchmarks" / "data" / "multiseam" / "panel3.toml"
DEPTH, APPROACH, RETRACT = 2.0, 10.0, 12.0
MOVES = ("--approach", APPROACH, "--retract", RETRACT, "--plunge-depth", DEPTH)
MOVES += ("--joint-margin", 1)


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


@pytest.fixture(scope="module")
def part(tmp_path_factory):
    """A run folder of panel3 (three edges of a panel, 100 mm spacing: 5 + 3 + 5 points)."""
    out = tmp_path_factory.mktemp("part") / "run"
    res = run("optimize", "--case", PANEL3, "--spacing", 100, "--budget", 1500,
              "--joint-margin", 3, "--out", out)  # fmt: skip
    assert res.exit_code == 0, res.output
    return out


def export(folder, post, out, *extra):
    res = run("export", folder, "--post", post, "--json", *MOVES, "--out", out, *extra)
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    files = {p.rsplit("/", 1)[-1]: open(p, encoding="utf-8").read() for p in doc["files"]}
    return doc, parse(post, files)


def lifted(T: np.ndarray, mm: float) -> np.ndarray:
    up = np.eye(4)
    up[2, 3] = -1e-3 * mm
    return T @ up


def expected_tcp(res) -> tuple[list[np.ndarray], list[str]]:
    """Per target of the program, the TCP pose [robot base frame] the seams themselves give
    (no exporter code): per seam the approach above point 1, every seam point, the retract
    above the last, each seam pose placed by the run's placement; and the motion of each."""
    T_w = placement_pose(np.array(res.placement, dtype=float))
    poses, motion = [], []
    for p in res.problem.problems:
        seam = T_w @ p.seam.poses
        poses += [lifted(seam[0], DEPTH + APPROACH), *seam, lifted(seam[-1], DEPTH + RETRACT)]
        motion += ["joint", "plunge", *["weld"] * (p.n_points - 1), "retract"]
    return poses, motion


@pytest.mark.parametrize("post", POSTS)
def test_one_program_welds_every_seam_in_order(part, post, tmp_path):
    doc, prog = export(part, post, tmp_path / post)
    res = results.open(part)
    robot, spec, problems = res.problem.robot, res.spec, res.problem.problems
    n = [p.n_points for p in problems]
    want, motion = expected_tcp(res)
    assert len(prog.targets) == len(want) == sum(n) + 2 * len(n)
    # the moves: per seam a joint move, then linear moves only; the seam points' moves
    # (plunge + weld) are as many as the seams' points
    joint_moves = [i for i, t in enumerate(prog.targets) if t.move in ("PTP", "MoveJ", "J")]
    assert joint_moves == [i for i, m in enumerate(motion) if m == "joint"]
    assert len(joint_moves) == len(n)
    assert sum(m in ("plunge", "weld") for m in motion) == sum(n)
    # between two seams: the retract of one, then the joint move to the next's approach
    for i in joint_moves[1:]:
        assert motion[i - 1] == "retract" and prog.targets[i - 1].move in ("LIN", "MoveL", "L")
    speeds = [t.speed_mm_s for t in prog.targets]
    for i, m in enumerate(motion):
        if m == "weld":
            assert speeds[i] == pytest.approx(spec.feed_rate_mm_s)
        elif m in ("plunge", "retract"):
            assert speeds[i] == pytest.approx(spec.plunge_speed_mm_s)
    # every target: FK of the written joints = the seam's own pose (independent of the
    # exporter), = the program's Cartesian target; its configuration data name its branch
    worst = 0.0
    for i, t in enumerate(prog.targets):
        q = model_angles(robot, np.radians(t.joints))
        tcp = robot.fkine(q)
        mm = 1e3 * float(np.linalg.norm(tcp[:3, 3] - want[i][:3, 3]))
        deg = angle_deg(tcp[:3, :3], want[i][:3, :3])
        worst = max(worst, mm)
        assert mm <= POS_TOL_MM and deg <= ANG_TOL_DEG, (i, motion[i], mm, deg)
        T_fk = inv_pose(prog.base) @ tcp @ inv_pose(robot.tool) @ prog.tool
        assert 1e3 * np.linalg.norm(T_fk[:3, 3] - t.T[:3, 3]) <= POS_TOL_MM, i
        picks = decoded(robot, post, prog.base @ t.T, t.config, robot.qlim)
        assert [k for k, _ in picks] == [int(branch(robot, q))], (i, t.config)
    # each seam welds in its own configuration (the run's) and export.json says where
    assert doc["n_seams"] == 3 and [s["points"] for s in doc["seams"]] == n
    for s, rec in zip(doc["seams"], res.record["seams"], strict=True):
        assert s["configuration"] == rec["configuration"] and s["label"] == rec["label"]
    starts = [s["first_target"] for s in doc["seams"]]
    assert starts == joint_moves
    assert [s["last_target"] for s in doc["seams"]] == [i - 1 for i in joint_moves[1:]] + [
        len(motion) - 1
    ]
    assert len(doc["transitions"]) == 2
    for tr in doc["transitions"]:
        a, b = prog.targets[tr["from_target"]], prog.targets[tr["to_target"]]
        np.testing.assert_allclose(
            tr["q_from_deg"], np.degrees(model_angles(robot, np.radians(a.joints))), atol=1e-5
        )
        np.testing.assert_allclose(
            tr["q_to_deg"], np.degrees(model_angles(robot, np.radians(b.joints))), atol=1e-5
        )
    print(f"{post}: part program, largest FK error against the seams {worst:.2e} mm")


def test_each_seam_is_introduced_in_the_program(part, tmp_path):
    doc, _prog = export(part, "kuka-krl", tmp_path / "k")
    src = next(Path(f).read_text() for f in doc["files"] if f.endswith(".src"))
    for k, label in enumerate(("front", "side", "back"), start=1):
        assert f"; seam {k} of 3: {label}" in src
    assert "; seam 3: back (panel3-3, 5 points), configuration" in src


def test_compensated_without_per_seam_paths_is_refused(part, tmp_path):
    line = assert_clean_error(
        run("export", part, "--post", "kuka-krl", "--compensated", "--out", tmp_path / "o"),
        2,
        as_json=False,
    )
    assert "--compensated" in line and "no compensated path per seam" in line
    assert not (tmp_path / "o").exists()


def _copy(part, tmp_path) -> Path:
    folder = tmp_path / "run"
    shutil.copytree(part, folder, ignore=shutil.ignore_patterns("programs"))
    return folder


def _write_compensation(folder: Path, rows: list[dict], with_seam: bool) -> None:
    """A compensated path in the folder: ``rows`` (the run's points.csv rows, whose joints
    stand for the commanded ones) with the columns the compensated file holds, and a
    ``compensation.json`` whose figures match them."""
    cols = ["seam"] if with_seam else []
    q = [f"q{j}_deg" for j in range(1, 7)]
    extra = ["s_mm", *(f"{w}_dev_{c}_mm" for w in ("nominal", "predicted")
                       for c in ("feed", "lateral", "plunge")), "residual_mm"]  # fmt: skip
    with open(folder / "compensated_points.csv", "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow([*cols, *q, *extra])
        for r in rows:
            w.writerow([*(r[c] for c in cols), *(r[c] for c in q), *(["0.5"] * len(extra))])
    doc = json.loads((folder / "result.json").read_text())
    rec = {
        "placement": doc["placement"],
        "residual_before_mm": 0.5,
        "residual_before_deg": 0.0,
        "residual_after_mm": 0.5,
        "residual_after_deg": 0.0,
        "max_lateral_before_mm": 0.5,
        "max_lateral_after_mm": 0.5,
        "iterations": 1,
        "feasible": True,
    }
    (folder / "compensation.json").write_text(json.dumps(rec))


def _rows(folder: Path) -> list[dict]:
    with open(folder / "points.csv", newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def test_compensated_per_seam_paths_are_the_programs_joints(part, tmp_path):
    """A compensated path with a ``seam`` column (one block of rows per seam): the program
    writes exactly those joints at the seam points; one without it is refused."""
    folder = _copy(part, tmp_path)
    rows = _rows(folder)
    shift = 0.01  # [°] on joint 1: the program must follow the file, not re-solve the IK
    for r in rows:
        r["q1_deg"] = repr(float(r["q1_deg"]) + shift)
    _write_compensation(folder, rows, with_seam=True)
    doc, prog = export(folder, "abb-rapid", tmp_path / "a", "--compensated")
    assert doc["source"]["path"] == "compensated commanded path"
    welded = [t for t, m in zip(prog.targets, expected_tcp(results.open(folder))[1],
                                strict=True) if m in ("plunge", "weld")]  # fmt: skip
    got = np.array([t.joints for t in welded])
    want = np.array([[float(r[f"q{j}_deg"]) for j in range(1, 7)] for r in rows])
    np.testing.assert_allclose(got, want, atol=1e-5)

    _write_compensation(folder, rows, with_seam=False)
    line = assert_clean_error(
        run("export", folder, "--post", "abb-rapid", "--compensated", "--json"), 2
    )
    assert "holds one seam's path, not one per seam" in line


def test_the_joint_moves_between_seams_are_checked_for_collisions(part, tmp_path):
    """export.json gives each joint move's clearances; they agree with an independent,
    finer sampling of the move (the plain reference's clearances at 401 points) within
    half the sampling bound; an obstacle put where the arm passes mid-move is a finding
    naming the move and the obstacle."""
    from dataclasses import replace

    from weldplace.cell.obstacles import Box
    from weldplace.export import build, checks
    from weldplace.objective.collision_reference import capsule_ends
    from weldplace.objective.margins import capsule_clearances

    doc, _prog = export(part, "kuka-krl", tmp_path / "k")
    res = results.open(part)
    one = res.problem.problems[0]
    P = np.array(res.placement, dtype=float)
    path, _texts, found = build(res, "kuka-krl", joint_margin_deg=1, warn=True)
    assert not [f for f in found if "joint move" in f]
    for tr in doc["transitions"]:
        assert tr["collision_checked"] and tr["samples"] >= 9
        assert set(tr["clearance_mm"]) == {"floor", "fixture"}
        assert min(tr["clearance_mm"].values()) >= 1e3 * one.cell.collision_margin
    assert len(path.moves) == 2  # the case's own process moves here
    for mv in path.moves:
        a, b = path.q[mv["from_target"]], path.q[mv["to_target"]]
        fine = capsule_clearances(one, P, a + np.linspace(0, 1, 401)[:, None] * (b - a))
        for name, mm in mv["clearance_mm"].items():
            assert abs(1e3 * fine[name][0] - mm) <= checks.MOVE_SAMPLE_MM / 2, name
    # a post where the last capsule (the wrist, the tool) passes halfway through the move
    a, b = path.q[path.moves[0]["from_target"]], path.q[path.moves[0]["to_target"]]
    _, e0, e1, _r = capsule_ends(one.robot, 0.5 * (a + b))[-1]
    post = Box("post", (0.05, 0.05, 0.05), tuple(0.5 * (e0 + e1)))
    blocked = replace(one, cell=replace(one.cell, obstacles=(post,)))
    moves = checks.move_clearances(blocked, P, path)
    lines = checks.move_findings(path, moves, one.cell.collision_margin)
    assert len(lines) == 1 and moves[0]["clearance_mm"]["post"] < 0
    assert (
        lines[0].startswith(
            "the joint move from the retract point of seam 1 to the approach point of seam 2: "
            "the arm comes within -"
        )
        and "mm of post (" in lines[0]
    )
