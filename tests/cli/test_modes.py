import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner

from tests.helpers import assert_clean_error
from weldplace.cli.main import cli
from weldplace.objective.best_known import best_known_table
from weldplace.robot.modes import margin, natural_modes, safe_rpm_bands

GOOD = ["--placement", "1.8", "0", "0.3", "0", "0", "0", "--spacing", "40"]


def run(*args):
    return CliRunner().invoke(cli, ["modes", *args])


def test_json_contract_and_files(tmp_path, robot):
    res = run(*GOOD, "--rpm", "1500", "--out", str(tmp_path), "--json")
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["n_points"] == len(doc["points"]) == 21
    assert doc["rpm"] == 1500 and doc["spindle_hz"] == pytest.approx(25.0)
    p = doc["points"][0]
    assert len(p["f_hz"]) == 3 and p["f_hz"] == sorted(p["f_hz"])
    k = np.arange(1, 6)
    f = np.array(p["f_hz"])
    assert p["margin_pct"] == pytest.approx(
        (np.abs(k * 25.0 - f[:, None]) / f[:, None]).min() * 100
    )
    all_f = np.array([q["f_hz"] for q in doc["points"]])
    assert doc["safe_rpm"] == safe_rpm_bands(all_f, 10.0)
    assert doc["rpm_safe"] == any(lo <= 1500 <= hi for lo, hi in doc["safe_rpm"])
    for lo, hi in doc["safe_rpm"]:
        assert (margin(all_f, 0.5 * (lo + hi))[0] >= 10.0 - 1e-9).all()
    assert all(isinstance(j, int) for j in p["joints"][0])
    rows = list(csv.DictReader((tmp_path / "modes.csv").open()))
    assert len(rows) == 21 and float(rows[0]["f1_hz"]) == pytest.approx(p["f_hz"][0], rel=1e-8)
    saved = json.loads((tmp_path / "modes.json").read_text())
    assert saved["problem"]["spacing_mm"] == 40 and saved["version"]
    assert (tmp_path / "modes_campbell.png").stat().st_size > 0
    assert (tmp_path / "modes_along_seam.svg").stat().st_size > 0


def test_default_optimum_matches_a_plain_solve(robot):
    best = best_known_table()["curved-panel"]
    args = ["--placement", *map(str, best["placement"])]
    doc = json.loads(run(*args, "--json").stdout)
    assert doc["feasible"] and doc["n_without_modes"] == 0 and doc["rpm"] == 2200
    from weldplace.objective.spec import ProblemSpec

    problem = ProblemSpec().build()
    q = problem.evaluate(np.array(best["placement"])).q[0]
    f, _ = natural_modes(robot, q[77])
    np.testing.assert_allclose(doc["points"][77]["f_hz"], f, rtol=1e-12)


def test_text_output():
    res = run(*GOOD)
    assert res.exit_code == 0, res.output
    assert "safe spindle speeds" in res.stdout and "f3" in res.stdout


@pytest.mark.parametrize(
    "args, where",
    [
        (["--rpm", "0"], "--rpm"),
        (["--rpm-range", "3000", "500"], "--rpm-range"),
        (["--margin", "-1"], "--margin"),
    ],
)
def test_bad_options(args, where):
    msg = assert_clean_error(run(*GOOD, *args, "--json"), 2)
    assert where in msg


def test_robot_without_inertia_names_joint_and_field(tmp_path):
    from tests.robot.test_model import robot_text

    path = tmp_path / "arm.toml"
    path.write_text(robot_text())
    msg = assert_clean_error(run(*GOOD, "--robot", str(path), "--json"), 2)
    assert "joint 1.mass (link 1): missing" in msg and str(path) in msg


def test_unreachable_placement_is_refused():
    msg = assert_clean_error(run("--placement", "2.9", "0", "2", "0", "0", "0", "--json"), 2)
    assert "reaches no seam point" in msg


def test_failing_points_have_no_modes():
    doc = json.loads(
        run("--placement", "2.5", "0", "0.3", "0", "0", "0", "--spacing", "20", "--json").stdout
    )
    assert not doc["feasible"] and 0 < doc["n_without_modes"] < doc["n_points"]
    missing = [p for p in doc["points"] if p["f_hz"] is None]
    assert len(missing) == doc["n_without_modes"] and all(p["margin_pct"] is None for p in missing)
