"""Issue #22: the collision check's state in every command's output (deliverable 7), the mean
S with its spacing (6) and a placement's own margins (4), each tied to an independent
computation."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import weldplace.robot
from weldplace.cli.main import cli
from weldplace.objective.margins import reach_margins
from weldplace.objective.problem import Problem
from weldplace.robot.model import load_robot
from weldplace.seams.builtin import curved_panel

PLACEMENT = ["--placement", "1.6", "0", "0.2", "0", "-35", "0"]
OPTIMUM = ["--placement", "1.5188279004235787", "0", "0.5876349056714718", "6.643494282768472",
           "-40.339069690183685", "-23.41014147937166",
           "--joint-margin", "0"]  # fmt: skip  # the knife edge: feasible with no joint margin
LINE = "collision  not checked: "


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


@pytest.fixture(scope="module")
def bare_robot(tmp_path_factory):
    """fsw-heavy without its [collision] section (as `robot import` writes robot files)."""
    text = (Path(weldplace.robot.__file__).parent / "data" / "fsw-heavy.toml").read_text()
    path = tmp_path_factory.mktemp("robot") / "bare.toml"
    path.write_text(text[: text.index("[collision]")])
    return str(path)


def check_off(res, saved: Path | None = None):
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["collision_checked"] is False
    assert "no collision geometry" in doc["collision_checked_note"]
    if saved is not None:
        rec = json.loads(saved.read_text())
        assert rec["collision_checked"] is False
        assert rec["collision_checked_note"] == doc["collision_checked_note"]
    return doc


def one_line(res) -> None:
    assert res.exit_code == 0, res.output
    assert sum(LINE in ln for ln in res.stdout.splitlines()) == 1


def test_compensate(bare_robot, tmp_path):
    args = ["compensate", "--robot", bare_robot, "--spacing", "40", *OPTIMUM]
    check_off(run(*args, "--out", tmp_path / "c", "--json"), tmp_path / "c" / "compensation.json")
    one_line(run(*args, "--out", tmp_path / "t"))
    on = json.loads(run("compensate", *args[3:], "--out", tmp_path / "on", "--json").stdout)
    assert on["collision_checked"] is True and "collision_checked_note" not in on


def test_modes(bare_robot, tmp_path):
    args = ["modes", "--robot", bare_robot, "--spacing", "40", *PLACEMENT]
    check_off(run(*args, "--out", tmp_path / "m", "--json"), tmp_path / "m" / "modes.json")
    one_line(run(*args))


def test_map(bare_robot, tmp_path):
    args = ["map", "--robot", bare_robot, "--grid", "5"]
    check_off(run(*args, "--out", tmp_path / "m", "--json"), tmp_path / "m" / "map.json")
    one_line(run(*args, "--out", tmp_path / "t"))


def test_positioner(bare_robot, tmp_path):
    args = ["positioner", "--robot", bare_robot, "--spacing", "80", "--grid-step", "30"]
    args += ["--budget", "500", "--base", "1.6", "0", "0.7", "-117.1"]
    out = tmp_path / "p"
    check_off(run(*args, "--out", out, "--json"), out / "positioner.json")
    one_line(run(*args))


def test_study_stats_say_it_and_give_the_mean_S(bare_robot, tmp_path):
    out = tmp_path / "s"
    args = ["study", "--robot", bare_robot, "--methods", "random", "--runs", "2"]
    args += ["--budget", "60", "--spacing", "80", "--jobs", "1", "--yes", "--out", out]
    res = run(*args, "--json")
    doc = check_off(res, out / "stats.json")
    n = doc["n_points"]
    assert n == Problem(load_robot(), curved_panel(spacing=0.08)).n_points
    assert doc["spacing_mm"] == pytest.approx(790 / (n - 1), rel=1e-3)  # chords of the arc
    s = doc["methods"]["random"]
    if s["max"] is not None:
        assert s["mean_S_max"] == pytest.approx(s["max"] / n)
        assert s["mean_S_mean"] == pytest.approx(s["mean"] / n)
    text = run(*args[:-2], "--out", tmp_path / "t")
    one_line(text)
    assert f"n = {n} points" in text.stdout


@pytest.fixture(scope="module")
def optimum():
    res = run("evaluate", *OPTIMUM, "--json")
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_evaluate_mean_S_and_spacing(optimum):
    assert optimum["mean_S"] == pytest.approx(optimum["S_P"] / 159)
    assert optimum["n_points"] == 159 and optimum["spacing_mm"] == pytest.approx(5.0, abs=1e-4)
    fine = json.loads(run("evaluate", *OPTIMUM, "--spacing", "2.5", "--json").stdout)
    assert fine["n_points"] == 317 and fine["spacing_mm"] == pytest.approx(2.5, abs=1e-4)
    assert fine["S_P"] > 1.9 * optimum["S_P"]  # a sum: it grows with the points …
    assert fine["mean_S"] == pytest.approx(optimum["mean_S"], rel=2e-3)  # … the mean does not


def test_evaluate_margins_against_an_independent_check(optimum):
    """Joint margins from the per-point table, the reach margin from the forward
    kinematics (wrist centre to joint 2), the keep-out clearance by sampling the fixture."""
    m = optimum["margins"]
    robot = load_robot()
    pr = Problem(robot, curved_panel())
    P = np.array([float(v) for v in OPTIMUM[1:7]])
    ev = pr.evaluate(P)
    q = ev.q[0]
    lim = np.rad2deg(robot.qlim)
    qd = np.rad2deg(q)
    want = np.minimum(qd - lim[:, 0], lim[:, 1] - qd).min(axis=0)
    np.testing.assert_allclose(m["joint_margin_deg"], want, atol=1e-9)
    assert m["joint_margin_deg"][1] == pytest.approx(90 - qd[:, 1].max())  # q2 at its limit
    # reach: the wrist centre's distance from joint 2's axis origin, by forward kinematics
    frames = [robot.fkine_all(qi) for qi in q]
    a2, L3 = robot.a[2], math.hypot(robot.a[3], robot.d[3])
    D = np.array([np.linalg.norm(f[3][:3, 3] - f[1][:3, 3]) for f in frames])
    want = np.minimum(a2 + L3 - D, D - abs(a2 - L3)).min()
    assert m["reach_margin_mm"] == pytest.approx(1e3 * want, abs=1e-6)
    assert reach_margins(robot, q).min() == pytest.approx(want, abs=1e-9)
    # keep-out: densely sampled fixture faces, horizontal distance to the joint-1 axis
    from weldplace.cell.placement import placement_pose

    T = placement_pose(P)
    lo, hi = np.asarray(pr.seam.fixture)
    g = np.linspace(0, 1, 81)
    pts = []
    for ax in range(3):
        for side in (lo[ax], hi[ax]):
            u, v = np.meshgrid(g, g)
            p = np.empty((u.size, 3))
            others = [k for k in range(3) if k != ax]
            p[:, ax] = side
            p[:, others[0]] = lo[others[0]] + u.ravel() * (hi[others[0]] - lo[others[0]])
            p[:, others[1]] = lo[others[1]] + v.ravel() * (hi[others[1]] - lo[others[1]])
            pts.append(p)
    w = np.concatenate(pts) @ T[:3, :3].T + T[:3, 3]
    w = w[(w[:, 2] >= 0) & (w[:, 2] <= 1.5)]
    sampled = 1e3 * (np.hypot(w[:, 0], w[:, 1]).min() - 1.0)
    assert m["keepout_clearance_mm"] <= sampled + 1e-9
    assert m["keepout_clearance_mm"] == pytest.approx(sampled, abs=12.0)  # the sampling's step
    assert set(m["clearance_mm"]) == {"floor", "fixture"}
    assert all(c >= 10.0 for c in m["clearance_mm"].values())  # feasible: the margin holds
    text = run("evaluate", *OPTIMUM).stdout
    assert "reach margin" in text and "keep-out clearance" in text and "q2 0.002°" in text


def test_result_json_and_report(tmp_path):
    out = tmp_path / "run"
    res = run("optimize", "--spacing", "40", "--budget", "400", "--out", out, "--json")
    assert res.exit_code == 0, res.output
    rec = json.loads((out / "result.json").read_text())
    assert rec["n_points"] == 21 and rec["spacing_mm"] == pytest.approx(39.5, rel=1e-3)
    if rec["S_P"] is not None:
        assert rec["mean_S"] == pytest.approx(rec["S_P"] / 21)
    assert len(rec["margins"]["joint_margin_deg"]) == 6
    rep = run("report", out)
    assert rep.exit_code == 0, rep.output
    html = (out / "report.html").read_text()
    assert "Margins of this placement" in html and "21 points at 39.5 mm" in html
